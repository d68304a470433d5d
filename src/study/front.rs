//! The Pareto front of a multi-objective optimisation study [issue 10 §1]: every feasible
//! evaluation of every run (feasible = every constraint holds at the design's own equilibria
//! and sweeps), their non-dominated set, its hypervolume after each evaluation of each run
//! against a stated reference point, the knee, and the tire file of every Pareto design.
//! The selection itself (domination, hypervolume, knee) is [`crate::pareto`]'s.

use std::collections::BTreeMap;

use serde::Serialize;

use super::optimise::{OptimiseStudy, Run};
use crate::constraints::envelope::{certified_range_cm, ConstraintValue};
use crate::design::Design;
use crate::error::{Error, InputError};
use crate::objective::{NamedObjective, Sense};
use crate::optimise::JournalEntry;
use crate::pareto;
use crate::tire::TireSet;

/// How much worse than the reference truck the default reference point lies (fraction of the
/// reference truck's value): every design at least 10 % better than the reference truck's
/// worst admissible value in each objective counts.
pub const REFERENCE_MARGIN: f64 = 0.10;

/// The rule of the default reference point, for the report.
pub const REFERENCE_RULE: &str = "per objective, the study file's `reference` if given, else the \
    reference truck's own value made 10 % worse (× 1.1 for a minimised objective, × 0.9 for a \
    maximised one)";

/// One design of the front.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoDesign {
    /// `RUN-EVALUATION` (the evaluation's index in the run's journal).
    pub name: String,
    /// Exported tire set (relative to the output folder); `--tire` accepts it.
    pub tire_file: String,
    /// Every named objective's value, as measured (not negated).
    pub objectives: BTreeMap<String, f64>,
    pub run: String,
    pub evaluation: usize,
    /// The recommended compromise ([`pareto::KNEE_RULE`]).
    pub knee: bool,
    pub design: Design,
    /// Certified stiffness range of each axle (cm), exported.
    pub certified_range_cm: [f64; 2],
    /// Every constraint at the design's own equilibria and sweeps (all satisfied).
    pub constraints: Vec<ConstraintValue>,
}

/// The hypervolume of one run's feasible non-dominated set after each of its evaluations.
#[derive(Debug, Clone, Serialize)]
pub struct RunHypervolume {
    pub run: String,
    pub final_value: f64,
    pub per_evaluation: Vec<f64>,
}

/// The hypervolume of the study's front and of each run's, with the reference point.
#[derive(Debug, Clone, Serialize)]
pub struct Hypervolume {
    /// Of the study's front (every run's feasible designs together), in the objectives' own
    /// units multiplied (maximised objectives negated: the volume is the same).
    pub value: f64,
    pub reference_point: BTreeMap<String, f64>,
    pub reference_rule: String,
    /// The reference truck's objective values the default point is built from.
    pub reference_truck: BTreeMap<String, f64>,
    pub runs: Vec<RunHypervolume>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Knee {
    pub name: String,
    pub rule: String,
}

/// Everything the front adds to `results.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Front {
    pub objectives: Vec<NamedObjective>,
    pub pareto: Vec<ParetoDesign>,
    pub hypervolume: Hypervolume,
    pub knee: Option<Knee>,
}

fn named(objectives: &[NamedObjective], v: &[f64]) -> BTreeMap<String, f64> {
    objectives
        .iter()
        .zip(v)
        .map(|(o, v)| (o.name.clone(), *v))
        .collect()
}

/// Exported tire sets: (path relative to the output folder, set).
pub type TireFiles = Vec<(String, TireSet)>;

/// The front of a finished study (`None` for a single-objective study) and the tire sets of
/// its designs.
pub fn select(
    study: &OptimiseStudy,
    outcomes: &[(&Run, Vec<JournalEntry>)],
) -> Result<Option<(Front, TireFiles)>, Error> {
    let Some((first, _)) = outcomes.first() else {
        return Ok(None);
    };
    let objectives = first.problem.objectives.clone();
    if objectives.is_empty() {
        return Ok(None);
    }
    let senses: Vec<Sense> = objectives.iter().map(|o| o.sense).collect();
    let min = |v: &[f64]| -> Vec<f64> {
        v.iter()
            .zip(&senses)
            .map(|(v, s)| s.minimised(*v))
            .collect()
    };
    let truck = first
        .problem
        .objective_values(&study.reference)
        .map_err(|e| InputError::new("problem.reference", &study.reference_name, e))?;
    let point: Vec<f64> = objectives
        .iter()
        .zip(&truck)
        .map(|(o, v)| {
            o.reference.unwrap_or(match o.sense {
                Sense::Min => v + REFERENCE_MARGIN * v.abs(),
                Sense::Max => v - REFERENCE_MARGIN * v.abs(),
            })
        })
        .collect();
    let reference = min(&point);
    // Every feasible evaluation with its objectives: (run, index, measured values).
    let mut all: Vec<(usize, usize, Vec<f64>)> = vec![];
    let mut runs = vec![];
    for (r, (run, entries)) in outcomes.iter().enumerate() {
        let mut front: Vec<Vec<f64>> = vec![];
        let mut hv = 0.0;
        let mut per = Vec::with_capacity(entries.len());
        for e in entries {
            if let (true, Some(v)) = (e.feasible(), &e.objectives) {
                all.push((r, e.index, v.clone()));
                let m = min(v);
                if !front.iter().any(|f| pareto::dominates(f, &m) || *f == m) {
                    front.retain(|f| !pareto::dominates(&m, f));
                    front.push(m);
                    hv = pareto::hypervolume(&front, &reference);
                }
            }
            per.push(hv);
        }
        runs.push(RunHypervolume {
            run: run.name.clone(),
            final_value: hv,
            per_evaluation: per,
        });
    }
    // The study's front: non-dominated over every run, one design per objective vector.
    let pts: Vec<Vec<f64>> = all.iter().map(|a| min(&a.2)).collect();
    let mut front: Vec<usize> = vec![];
    for i in pareto::non_dominated(&pts) {
        if !front.iter().any(|&j| pts[j] == pts[i]) {
            front.push(i);
        }
    }
    front.sort_by(|&a, &b| pts[a][0].total_cmp(&pts[b][0]));
    let knee = pareto::knee(&pts, &front);
    let value = pareto::hypervolume(
        &front.iter().map(|&i| pts[i].clone()).collect::<Vec<_>>(),
        &reference,
    );
    let mut designs = vec![];
    let mut tires = vec![];
    for &i in &front {
        let (r, index, v) = &all[i];
        let (run, entries) = &outcomes[*r];
        let e = &entries[*index];
        let design = run.problem.space.decode(&e.projected);
        let kmin = run.problem.constraints.min_stiffness_n_per_cm;
        let range = [design.front_cm, design.rear_cm].map(|c| certified_range_cm(&c, kmin));
        let name = format!("{}-{:04}", run.name, index);
        let mut set = run.problem.tires(&design);
        set.front.certified_range_cm = Some(range[0]);
        set.rear.certified_range_cm = Some(range[1]);
        set.name = format!("{}-{}", study.name, name);
        let values: Vec<String> = objectives
            .iter()
            .zip(v)
            .map(|(o, v)| format!("{} {v:.4}", o.name))
            .collect();
        set.description = format!(
            "tirelab {} Pareto design of study {} (run {}, {}, seed {}, evaluation {index}): {}",
            env!("CARGO_PKG_VERSION"),
            study.name,
            run.name,
            run.optimiser,
            run.seed,
            values.join(", ")
        );
        let tire_file = format!("tires/pareto/{name}.toml");
        tires.push((tire_file.clone(), set));
        designs.push(ParetoDesign {
            name,
            tire_file,
            objectives: named(&objectives, v),
            run: run.name.clone(),
            evaluation: *index,
            knee: knee == Some(i),
            design,
            certified_range_cm: range,
            constraints: e.constraints.clone().unwrap_or_default(),
        });
    }
    let knee = designs.iter().find(|d| d.knee).map(|d| Knee {
        name: d.name.clone(),
        rule: pareto::KNEE_RULE.into(),
    });
    Ok(Some((
        Front {
            hypervolume: Hypervolume {
                value,
                reference_point: named(&objectives, &point),
                reference_rule: REFERENCE_RULE.into(),
                reference_truck: named(&objectives, &truck),
                runs,
            },
            objectives,
            pareto: designs,
            knee,
        },
        tires,
    )))
}
