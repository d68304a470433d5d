//! The Pareto front of a multi-objective optimisation study: every feasible
//! evaluation of every run (feasible = every constraint holds at the design's own equilibria
//! and sweeps), their non-dominated set, its hypervolume after each evaluation of each run
//! against a stated reference point, the knee, and the tire file of every Pareto design.
//! The selection itself (domination, hypervolume, knee) is [`crate::pareto`]'s.

use std::collections::BTreeMap;

use serde::Serialize;

use super::export::{exported_seat, Export, Exports};
use super::study::{OptimiseStudy, Run};
use crate::constraints::envelope::{certified_range_cm, ConstraintValue};
use crate::design::Design;
use crate::error::{Error, InputError};
use crate::objective::{NamedObjective, Sense};
use crate::optimise::JournalEntry;
use crate::pareto;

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
    /// Exported seat when the design sets seat parameters; a shift study's `seat` accepts it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seat_file: Option<String>,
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

/// A design of a group's front (its tire file is exported as the study front's are).
#[derive(Debug, Clone, Serialize)]
pub struct GroupDesign {
    pub name: String,
    pub tire_file: String,
    pub run: String,
    pub evaluation: usize,
    pub objectives: BTreeMap<String, f64>,
    /// Whether it is also on the study's front (no other group's design dominates it).
    pub in_study_front: bool,
}

/// How many designs of another group's front this group's front dominates.
#[derive(Debug, Clone, Serialize)]
pub struct Domination {
    pub group: String,
    pub count: usize,
    /// The size of that group's front.
    pub of: usize,
}

/// The front of one group of runs (a design family, say): the non-dominated set of the feasible
/// evaluations of its runs, with the study's reference point.
#[derive(Debug, Clone, Serialize)]
pub struct GroupFront {
    pub name: String,
    pub runs: Vec<String>,
    pub feasible_evaluations: usize,
    pub hypervolume: f64,
    /// The best value of each objective on the group's front (absent: an empty front).
    pub ideal: BTreeMap<String, f64>,
    /// How many of the group's front designs are on the study's front.
    pub in_study_front: usize,
    pub dominates: Vec<Domination>,
    pub pareto: Vec<GroupDesign>,
}

/// Everything the front adds to `results.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Front {
    pub objectives: Vec<NamedObjective>,
    pub pareto: Vec<ParetoDesign>,
    pub hypervolume: Hypervolume,
    pub knee: Option<Knee>,
    /// One front per group of runs, in the order the groups first appear in the study file
    /// (empty, and absent from `results.json`, when the runs name no groups).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<GroupFront>,
}

fn named(objectives: &[NamedObjective], v: &[f64]) -> BTreeMap<String, f64> {
    objectives
        .iter()
        .zip(v)
        .map(|(o, v)| (o.name.clone(), *v))
        .collect()
}

/// The front of a finished study (`None` for a single-objective study) and the tire sets of
/// its designs.
pub fn select(
    study: &OptimiseStudy,
    outcomes: &[(&Run, Vec<JournalEntry>)],
) -> Result<Option<(Front, Exports)>, Error> {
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
    // The design of feasible evaluation `i` (an index into `all`) and its tire set.
    let export = |i: usize| {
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
        let mut files = vec![(tire_file.clone(), Export::Tires(Box::new(set)))];
        let seat_file = if design.seat.is_empty() {
            None
        } else {
            let f = format!("seats/pareto/{name}.toml");
            let seat = exported_seat(run, &design, format!("{}-{}", study.name, name))?;
            files.push((f.clone(), Export::Seat(seat)));
            Some(f)
        };
        Ok::<_, Error>((
            ParetoDesign {
                name,
                tire_file: tire_file.clone(),
                seat_file,
                objectives: named(&objectives, v),
                run: run.name.clone(),
                evaluation: *index,
                knee: knee == Some(i),
                design,
                certified_range_cm: range,
                constraints: e.constraints.clone().unwrap_or_default(),
            },
            files,
        ))
    };
    let mut designs = vec![];
    let mut tires = vec![];
    for &i in &front {
        let (d, t) = export(i)?;
        tires.extend(t);
        designs.push(d);
    }
    // Fronts per group: the groups in the order of their first run, and each group's front
    // from the same feasible evaluations (read from the journals, so a merge of shards gives
    // the same fronts). A group design off the study's front is exported too.
    let mut names: Vec<&str> = vec![];
    for (run, _) in outcomes {
        if let Some(g) = run.group.as_deref() {
            if !names.contains(&g) {
                names.push(g);
            }
        }
    }
    let of_run: Vec<usize> = outcomes
        .iter()
        .map(|(run, _)| {
            run.group
                .as_deref()
                .and_then(|g| names.iter().position(|n| *n == g))
                .unwrap_or(names.len())
        })
        .collect();
    let member: Vec<usize> = all.iter().map(|a| of_run[a.0]).collect();
    let stats = pareto::group_fronts(&pts, &member, names.len(), &reference);
    let mut groups = vec![];
    for (g, st) in stats.iter().enumerate() {
        let mut members = vec![];
        for &i in &st.front {
            let (d, t) = export(i)?;
            let on_study = front.contains(&i);
            if !on_study {
                tires.extend(t);
            }
            members.push(GroupDesign {
                name: d.name,
                tire_file: d.tire_file,
                run: d.run,
                evaluation: d.evaluation,
                objectives: d.objectives,
                in_study_front: on_study,
            });
        }
        let ideal = match st.front.is_empty() {
            true => BTreeMap::new(),
            false => objectives
                .iter()
                .enumerate()
                .map(|(k, o)| {
                    let best = st
                        .front
                        .iter()
                        .map(|&i| pts[i][k])
                        .fold(f64::INFINITY, f64::min);
                    (o.name.clone(), o.sense.minimised(best))
                })
                .collect(),
        };
        groups.push(GroupFront {
            name: names[g].to_string(),
            runs: outcomes
                .iter()
                .zip(&of_run)
                .filter(|(_, &k)| k == g)
                .map(|((run, _), _)| run.name.clone())
                .collect(),
            feasible_evaluations: member.iter().filter(|&&k| k == g).count(),
            hypervolume: st.hypervolume,
            ideal,
            in_study_front: members.iter().filter(|d| d.in_study_front).count(),
            dominates: names
                .iter()
                .enumerate()
                .filter(|(h, _)| *h != g)
                .map(|(h, n)| Domination {
                    group: n.to_string(),
                    count: st.dominates[h],
                    of: stats[h].front.len(),
                })
                .collect(),
            pareto: members,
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
            groups,
        },
        tires,
    )))
}
