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
    /// The run whose search found this design, when it is not this run's own: a robust run
    /// recommends the best design the study put through its sample ([`pool_robust`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_from: Option<String>,
    /// With `design_from`: the robust statistic of this run's own search's best design (absent
    /// when its search found no feasible design).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub own_search_objective: Option<f64>,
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

/// How the nominal and robust runs of a robust study compare on the robust statistic, against
/// the spread the seed alone gives (docs/guide/robust.md).
#[derive(Debug, Clone, Serialize)]
pub struct RobustComparison {
    /// What the robust runs minimise over the sample: `mean` or `quantile 0.9`.
    pub statistic: String,
    /// Every run that scores designs under the sample alike, in the study's order.
    pub runs: Vec<RobustRun>,
    /// Mean over the nominal runs of their own designs' statistic, less the same over the robust
    /// runs' own searches (positive: the robust searches found better designs for the sample).
    pub difference: Option<f64>,
    /// The larger range (max − min) of the statistic over the seeds of one kind of run: what the
    /// seed alone changes. Absent with fewer than two runs of each kind.
    pub seed_spread: Option<f64>,
    /// `|difference| ≤ seed_spread`: the seed changes the answer as much as the objective does.
    pub within_seed_spread: Option<bool>,
    /// The comparison in one sentence, as the reports print it.
    pub verdict: String,
}

/// One run in a [`RobustComparison`].
#[derive(Debug, Clone, Serialize)]
pub struct RobustRun {
    pub name: String,
    pub seed: u64,
    /// Whether the run minimised the robust statistic (else the nominal objective).
    pub robust_objective: bool,
    /// The statistic of the design its own search recommends (absent: none feasible).
    pub own_value: Option<f64>,
    /// The statistic of the design the study recommends for the run (a robust run's may be
    /// another run's design: `design_from`).
    pub recommended_value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub design_from: Option<String>,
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
    /// A study with robust runs: how they compare with its nominal runs under the sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust_comparison: Option<RobustComparison>,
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
    if let Some(from) = &rec.design_from {
        set.description.push_str(&format!(
            "; the design of run {from}, the study's best under run {}'s sample",
            run.name
        ));
    }
    set
}

/// The statistic a run's robust objective takes of a design's robust figures (None: the run
/// has no robust sample).
fn statistic_of(run: &Run, rec: &Recommended) -> Option<f64> {
    let r = run.problem.robust.as_ref()?;
    rec.robust.as_ref().map(|st| r.objective(st))
}

/// Whether `run` minimises the robust statistic over its sample (a single objective).
fn is_robust(run: &Run) -> bool {
    run.problem.robust_objective && run.problem.objectives.is_empty()
}

/// A robust run recommends the best design, on its own statistic, of those the study put through
/// its sample: its own search's and every feasible recommendation of a run that scores designs
/// alike ([`Run::sample_key`]), the nominal optima included. A search of a few hundred
/// evaluations over a noisy, flat statistic can end worse than a nominal optimum; the study's
/// answer for the sample must not. Ties keep the run's own design. `own` are the runs' own
/// searches' recommendations (the items' before pooling). Reads only the runs' results, so a
/// merge of shards pools exactly as a whole run does.
pub fn pool_robust(study: &OptimiseStudy, own: &[Option<Recommended>], items: &mut [RunItem]) {
    for (i, run) in study.runs.iter().enumerate() {
        if !is_robust(run) {
            continue;
        }
        let mut best: Option<(f64, usize)> = own[i]
            .as_ref()
            .and_then(|r| statistic_of(run, r))
            .map(|v| (v, i));
        for (j, other) in study.runs.iter().enumerate() {
            let Some(rec) = own[j].as_ref().filter(|r| r.feasible) else {
                continue;
            };
            if j == i || other.sample_key != run.sample_key {
                continue;
            }
            if let Some(v) = statistic_of(run, rec) {
                if best.is_none_or(|(b, _)| v < b) {
                    best = Some((v, j));
                }
            }
        }
        let Some((value, j)) = best.filter(|&(_, j)| j != i) else {
            continue;
        };
        let mut rec = own[j].clone().expect("a candidate has a recommendation");
        rec.own_search_objective = own[i].as_ref().map(|r| r.objective);
        rec.design_from = Some(study.runs[j].name.clone());
        rec.name = run.name.clone();
        rec.optimiser = run.optimiser.clone();
        rec.seed = run.seed;
        rec.tire_file = format!("tires/{}.toml", run.name);
        rec.seat_file = rec.seat_file.map(|_| format!("seats/{}.toml", run.name));
        rec.objective = value;
        rec.evaluations = items[i].evaluations;
        rec.failed_evaluations = own[i].as_ref().map_or(0, |r| r.failed_evaluations);
        items[i].recommended = Some(rec);
    }
}

/// The nominal and robust runs of the study's first robust sample, compared on its statistic
/// against the seed spread; `own` are the runs' own searches' recommendations (before
/// [`pool_robust`]), `items` the pooled ones.
fn robust_comparison(
    study: &OptimiseStudy,
    own: &[Option<Recommended>],
    items: &[RunItem],
) -> Option<RobustComparison> {
    let first = study.runs.iter().find(|r| is_robust(r))?;
    let rb = first.problem.robust.as_ref()?;
    let statistic = match rb.statistic {
        crate::robust::Statistic::Mean => "mean".to_string(),
        crate::robust::Statistic::Quantile => format!("quantile {}", rb.quantile),
    };
    let runs: Vec<RobustRun> = study
        .runs
        .iter()
        .zip(own.iter().zip(items))
        .filter(|(r, _)| r.sample_key == first.sample_key && r.problem.objectives.is_empty())
        .map(|(r, (o, item))| RobustRun {
            name: r.name.clone(),
            seed: r.seed,
            robust_objective: is_robust(r),
            own_value: o.as_ref().and_then(|x| statistic_of(r, x)),
            recommended_value: item.recommended.as_ref().and_then(|x| statistic_of(r, x)),
            design_from: item
                .recommended
                .as_ref()
                .and_then(|x| x.design_from.clone()),
        })
        .collect();
    let kind = |robust: bool| -> Vec<f64> {
        runs.iter()
            .filter(|r| r.robust_objective == robust)
            .filter_map(|r| r.own_value)
            .collect()
    };
    let (nominal, robust) = (kind(false), kind(true));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let range = |v: &[f64]| {
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let difference =
        (!nominal.is_empty() && !robust.is_empty()).then(|| mean(&nominal) - mean(&robust));
    let seed_spread =
        (nominal.len() >= 2 && robust.len() >= 2).then(|| range(&nominal).max(range(&robust)));
    let within = difference.zip(seed_spread).map(|(d, s)| d.abs() <= s);
    let sig = |x: f64| crate::limits::fmt_significant(x, 3);
    let better_or_worse = |d: f64| {
        if d > 0.0 {
            format!("score better by {}", sig(d))
        } else if d < 0.0 {
            format!("score worse by {}", sig(-d))
        } else {
            "score no better and no worse".to_string()
        }
    };
    let pooled: Vec<String> = runs
        .iter()
        .filter_map(|r| {
            r.design_from
                .as_ref()
                .map(|f| format!("{} recommends {f}'s design", r.name))
        })
        .collect();
    let mut verdict = match (difference, seed_spread) {
        (None, _) => format!(
            "No nominal and robust run both found a feasible design to compare on the sample {statistic}."
        ),
        (Some(d), None) => format!(
            "The robust searches' designs {} on the sample {statistic} than the nominal runs'; with fewer than two seeds of each kind the seed's own spread is unknown, so this difference may be the seed's: run more seeds.",
            better_or_worse(d)
        ),
        (Some(d), Some(sp)) if d.abs() <= sp => format!(
            "The robust searches' designs {} on the sample {statistic} than the nominal runs', within the {} the seed alone changes it: on this sample and budget the robust objective does not tell its designs from the nominal ones.",
            better_or_worse(d),
            sig(sp)
        ),
        (Some(d), Some(sp)) => format!(
            "The robust searches' designs {} on the sample {statistic} than the nominal runs', beyond the {} the seed alone changes it.",
            better_or_worse(d),
            sig(sp)
        ),
    };
    if !pooled.is_empty() {
        verdict.push_str(&format!(
            " A robust search ended worse on the sample than another run's design, so {}.",
            pooled.join("; ")
        ));
    }
    Some(RobustComparison {
        statistic,
        runs,
        difference,
        seed_spread,
        within_seed_spread: within,
        verdict,
    })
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
    let own: Vec<Option<Recommended>> = items.iter().map(|i| i.recommended.clone()).collect();
    let mut items = items;
    pool_robust(study, &own, &mut items);
    let robust_comparison = robust_comparison(study, &own, &items);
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
            robust_comparison,
            timing,
        },
        tires,
    ))
}
