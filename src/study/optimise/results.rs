//! What an optimisation study computes, as `results.json` holds it: the reference truck's
//! figures, each run's report and recommended design, and a multi-objective study's front; and
//! their assembly from the reference and one [`RunItem`] per run (a whole run's, or a merge of
//! shards').

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::export::{exported_seat, Export, Exports};
use super::schema::RawOptimiseStudy;
use super::study::{OptimiseStudy, Run};
use crate::constraints::envelope::ConstraintValue;
use crate::constraints::Certificate;
use crate::criteria::WeightedValues;
use crate::design::Design;
use crate::error::Error;
use crate::sim::Method;
use crate::study::results::Timing;
use crate::tire::TireSet;

/// A recommended design with everything a tire maker needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Recommended {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    /// Exported tire set (relative to the output folder); `--tire` accepts it.
    pub tire_file: String,
    /// Exported seat (relative to the output folder) when the design sets seat parameters; a
    /// shift study's `seat` accepts it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat_file: Option<String>,
    pub objective: f64,
    pub mean_gamma_rms_ms2: f64,
    pub gamma_rms_ms2: Vec<f64>,
    pub speeds_kmh: Vec<f64>,
    pub evaluations: usize,
    pub failed_evaluations: usize,
    pub design: Design,
    pub certificate: Certificate,
    pub en13059: WeightedValues,
    /// Improvement of the mean γRMS over the reference truck (fraction, positive = better).
    pub improvement: f64,
    /// Mean γRMS laden (the first laden load case, else the rated load in travel).
    pub laden_mean_gamma_rms_ms2: Option<f64>,
    pub laden_improvement: Option<f64>,
    /// Every constraint at the design's own equilibria and sweeps.
    pub constraints: Vec<ConstraintValue>,
    /// No constraint violated (Deb's best is infeasible when the run found no feasible design).
    pub feasible: bool,
    /// Certified stiffness range of each axle (cm): k ≥ k_min on [0, range]; exported.
    pub certified_range_cm: [f64; 2],
    /// Mean γRMS of each load case.
    pub load_cases: Vec<CaseResult>,
    /// The stability table (rated load; raised 3.0 m; docs/model.md#stability); empty if it
    /// has none.
    pub stability: Vec<crate::statics::StabilityCase>,
    /// Under the study's `[problem.robust]` conditions: the objective at each, their mean and
    /// quantile, and the nominal objective.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<crate::robust::RobustStats>,
    /// Its day on the study's `[problem.shift]` (docs/model.md#shift), when it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shift: Option<crate::objective::ShiftFigures>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseResult {
    pub name: String,
    pub payload_kg: f64,
    pub weight: f64,
    pub mean_gamma_rms_ms2: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReferenceResult {
    pub name: String,
    pub speeds_kmh: Vec<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    pub mean_gamma_rms_ms2: f64,
    pub en13059: WeightedValues,
    /// Laden (as [`Recommended::laden_mean_gamma_rms_ms2`]) and its payload.
    pub laden_mean_gamma_rms_ms2: Option<f64>,
    pub laden_payload_kg: f64,
    pub stability: Vec<crate::statics::StabilityCase>,
    /// Its day on the study's `[problem.shift]`, when it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shift: Option<crate::objective::ShiftFigures>,
}

#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    pub budget: usize,
    pub family: crate::design::Family,
    pub split: crate::design::Split,
    pub constraints: crate::constraints::Constraints,
    pub variables: Vec<crate::design::Variable>,
    pub evaluations: usize,
    pub replayed: usize,
    pub best_objective: Option<f64>,
    pub best_so_far: Vec<Option<f64>>,
    pub mean_projection_distance: f64,
    /// Evaluations that satisfied every constraint; 0 means no design is recommended.
    pub feasible_evaluations: usize,
    /// The smallest total violation seen when none was feasible.
    pub best_violation: Option<f64>,
    pub journal: String,
    pub wall_time_s: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct OptimiseResults {
    pub study: String,
    pub kind: String,
    pub description: String,
    pub study_file: Option<String>,
    pub tirelab_version: &'static str,
    pub git_revision: &'static str,
    pub inputs: RawOptimiseStudy,
    /// The integrator of every run (`--method`, `--tolerance`, `--step-ms`).
    pub method: Method,
    pub sample_rate_hz: f64,
    pub reference: ReferenceResult,
    pub recommended: Vec<Recommended>,
    pub runs: Vec<RunReport>,
    /// A multi-objective study's `objectives`, `pareto` front, `hypervolume` and `knee`.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub front: Option<super::front::Front>,
    pub timing: Timing,
}

/// What one optimisation run computed: the run's report (less what the study says about it) and
/// its recommended design, if any. The unit of work that [`crate::shard`] deals to shards.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunItem {
    pub name: String,
    pub evaluations: usize,
    pub replayed: usize,
    pub best_objective: Option<f64>,
    pub best_so_far: Vec<Option<f64>>,
    pub mean_projection_distance: f64,
    pub feasible_evaluations: usize,
    pub best_violation: Option<f64>,
    pub wall_time_s: f64,
    pub recommended: Option<Recommended>,
}

/// The exported tire set of a recommended design (`tires/<run>.toml`): the design's laws with
/// their certified ranges.
fn recommended_tires(study: &OptimiseStudy, run: &Run, rec: &Recommended) -> TireSet {
    let mut set = run.problem.truck(&rec.design).tires;
    set.front.certified_range_cm = Some(rec.certified_range_cm[0]);
    set.rear.certified_range_cm = Some(rec.certified_range_cm[1]);
    set.name = format!("{}-{}", study.name, run.name);
    set.description = format!(
        "tirelab {} optimum of study {} run {} ({}, seed {}): mean γRMS {:.4} m/s² over {} speeds",
        env!("CARGO_PKG_VERSION"),
        study.name,
        run.name,
        run.optimiser,
        run.seed,
        rec.mean_gamma_rms_ms2,
        rec.speeds_kmh.len()
    );
    set
}

/// The results of `study` from its reference and one [`RunItem`] per run, in the study's order
/// (a whole run's, or a merge of shards'); with the exported tire sets.
///
/// A multi-objective study's front is selected from every run's evaluations, read back from
/// `dir/journals/` (where a whole run writes them and a merge copies them), so that a merge of
/// shards selects from the very entries an unsharded run holds.
pub fn assemble(
    study: &OptimiseStudy,
    reference: ReferenceResult,
    items: Vec<RunItem>,
    timing: Timing,
    dir: &Path,
) -> Result<(OptimiseResults, Exports), Error> {
    let params = study.sim;
    let mut recommended = vec![];
    let mut reports = vec![];
    let mut tires = vec![];
    for (run, item) in study.runs.iter().zip(items) {
        if let Some(mut rec) = item.recommended {
            rec.improvement = 1.0 - rec.mean_gamma_rms_ms2 / reference.mean_gamma_rms_ms2;
            rec.laden_improvement = rec
                .laden_mean_gamma_rms_ms2
                .zip(reference.laden_mean_gamma_rms_ms2)
                .map(|(a, b)| 1.0 - a / b);
            tires.push((
                rec.tire_file.clone(),
                Export::Tires(Box::new(recommended_tires(study, run, &rec))),
            ));
            if let Some(f) = &rec.seat_file {
                let seat = exported_seat(run, &rec.design, format!("{}-{}", study.name, run.name))?;
                tires.push((f.clone(), Export::Seat(seat)));
            }
            recommended.push(rec);
        }
        reports.push(RunReport {
            name: run.name.clone(),
            optimiser: run.optimiser.clone(),
            seed: run.seed,
            budget: run.budget,
            family: run.problem.space.family,
            split: run.problem.space.split,
            constraints: run.problem.constraints.clone(),
            variables: run.problem.space.variables.clone(),
            evaluations: item.evaluations,
            replayed: item.replayed,
            best_objective: item.best_objective,
            best_so_far: item.best_so_far,
            mean_projection_distance: item.mean_projection_distance,
            feasible_evaluations: item.feasible_evaluations,
            best_violation: item.best_violation,
            journal: format!("journals/{}.jsonl", run.name),
            wall_time_s: item.wall_time_s,
        });
    }
    let front = if study.runs.iter().any(|r| !r.problem.objectives.is_empty()) {
        let mut outcomes = vec![];
        for run in &study.runs {
            let path = dir.join("journals").join(format!("{}.jsonl", run.name));
            let entries = crate::optimise::journal::read(&path, &study.journal_header(run))?
                .map(|r| r.entries)
                .unwrap_or_default();
            outcomes.push((run, entries));
        }
        match super::front::select(study, &outcomes)? {
            Some((f, t)) => {
                tires.extend(t);
                Some(f)
            }
            None => None,
        }
    } else {
        None
    };
    Ok((
        OptimiseResults {
            study: study.name.clone(),
            kind: "optimise".into(),
            description: study.raw.description.clone(),
            study_file: study.path.as_ref().map(|p| p.display().to_string()),
            tirelab_version: env!("CARGO_PKG_VERSION"),
            git_revision: crate::output::GIT_REVISION,
            inputs: study.raw.clone(),
            method: params.method,
            sample_rate_hz: params.sample_rate_hz,
            reference,
            recommended,
            runs: reports,
            front,
            timing,
        },
        tires,
    ))
}
