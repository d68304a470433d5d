//! Optimisation studies (`kind = "optimise"`): a design problem (design space, constraints,
//! objective) and one or more optimisation runs (optimiser, seed, budget), each of which may
//! override parts of the problem. The outcome: the recommended tire laws with their certificates.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::constraints::clarabel::check_feasible;
use crate::constraints::{Certificate, RawConstraints};
use crate::criteria::{GammaRmsSettings, WeightedValues};
use crate::design::{Design, RawDesign};
use crate::error::{Error, InputError};
use crate::objective::{ObjectiveKind, Problem};
use crate::optimise::{self, JournalHeader, RunOutcome, OPTIMISERS};
use crate::sim::SimParams;
use crate::tire::{TireSet, BUILTIN_TIRE_SETS};
use crate::truck::{default_speeds, Truck};
use crate::vehicle::Vehicle;

#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawOptimiseStudy {
    pub schema_version: u32,
    pub name: String,
    pub kind: String,
    #[serde(default)]
    pub description: String,
    pub problem: RawProblem,
    pub runs: Vec<RawRun>,
}

#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawProblem {
    /// A model file (a truck with model extensions): its vehicle, tires (shape factors, shock
    /// advances) and effects are the problem's; the reference defaults to it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<String>,
    /// Base tire set: shape factors and shock advances are kept from it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tire: Option<String>,
    /// The nominal truck the optimum is compared with (default: the base tire set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speeds_kmh: Option<toml::Value>,
    /// mean | max | weighted | en13059 (default mean).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<Vec<f64>>,
    #[serde(default)]
    pub design: RawDesign,
    #[serde(default)]
    pub constraints: RawConstraints,
}

#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawRun {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    pub budget: usize,
    /// Points per parallel batch (default 2: both cores).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub batch: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    #[serde(default)]
    pub design: RawDesign,
    #[serde(default)]
    pub constraints: RawConstraints,
}

/// One validated run.
#[derive(Debug, Clone)]
pub struct Run {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    pub budget: usize,
    pub batch: usize,
    pub problem: Problem,
    /// Fingerprint of the resolved problem and run settings (journal ownership).
    pub fingerprint: String,
}

#[derive(Debug, Clone)]
pub struct OptimiseStudy {
    pub path: Option<PathBuf>,
    pub raw: RawOptimiseStudy,
    pub name: String,
    pub reference: Truck,
    pub reference_name: String,
    pub runs: Vec<Run>,
}

fn fnv(text: &str) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

fn load_tires(v: &str, dir: &Path, field: &str) -> Result<TireSet, InputError> {
    let src = if BUILTIN_TIRE_SETS.contains(&v) {
        v.to_string()
    } else {
        let p = dir.join(v);
        if let Err(e) = std::fs::metadata(&p) {
            return Err(InputError::new(
                field,
                v,
                format!(
                    "not a built-in ({}) and {} (looked for {})",
                    BUILTIN_TIRE_SETS.join(", "),
                    crate::error::os_reason(&e),
                    p.display()
                ),
            ));
        }
        p.display().to_string()
    };
    TireSet::load_as(&src, field).map_err(|e| match e {
        Error::Input(i) => i,
        other => InputError::new(field, v, other.to_string()),
    })
}

impl OptimiseStudy {
    pub fn validate(raw: RawOptimiseStudy, dir: &Path) -> Result<OptimiseStudy, InputError> {
        if raw.schema_version != super::SCHEMA_VERSION {
            return Err(InputError::new(
                "schema_version",
                raw.schema_version,
                format!(
                    "this tirelab reads schema version {}",
                    super::SCHEMA_VERSION
                ),
            ));
        }
        let name = super::validate_name("name", &raw.name)?;
        if raw.runs.is_empty() {
            return Err(InputError::new(
                "runs",
                "[]",
                "empty list: an optimisation study needs at least one run",
            ));
        }
        let p = &raw.problem;
        let model_truck = match &p.model {
            None => None,
            Some(m) => {
                if p.vehicle.is_some() || p.tire.is_some() {
                    return Err(InputError::new(
                        "problem.model",
                        m,
                        "a model file replaces vehicle and tire: give one or the other",
                    ));
                }
                let path = dir.join(m);
                Some(
                    crate::discrepancy::model_file::load(&path)
                        .map_err(|e| InputError::new("problem.model", m, e.to_string()))?,
                )
            }
        };
        let vehicle = match (&model_truck, p.vehicle.as_deref()) {
            (Some(t), _) => t.vehicle.clone(),
            (None, None | Some("fd20")) => Vehicle::fd20(),
            (None, Some(v)) => {
                let path = dir.join(v);
                Vehicle::load(&path.display().to_string())
                    .map_err(|e| InputError::new("problem.vehicle", v, e.to_string()))?
            }
        };
        let base_name = p.tire.clone().unwrap_or_else(|| {
            if model_truck.is_some() {
                "model".into()
            } else {
                "pneumatic".into()
            }
        });
        let base = match &model_truck {
            Some(t) => t.tires.clone(),
            None => load_tires(&base_name, dir, "problem.tire")?,
        };
        let effects = model_truck
            .as_ref()
            .map(|t| t.effects.clone())
            .unwrap_or_default();
        let (reference_name, reference) = match (&p.reference, &model_truck) {
            (Some(r), _) => (
                r.clone(),
                Truck::new(vehicle.clone(), load_tires(r, dir, "problem.reference")?)?,
            ),
            (None, Some(t)) => (
                format!("model {}", p.model.clone().unwrap_or_default()),
                t.clone(),
            ),
            (None, None) => (
                base_name.clone(),
                Truck::new(vehicle.clone(), base.clone())?,
            ),
        };
        let speeds_kmh = match &p.speeds_kmh {
            None => default_speeds(),
            Some(v) => super::parse_speed_value(v, "problem.speeds_kmh")?,
        };
        // Design wheel loads: the most loaded wheel of each axle in the reference truck's
        // static equilibrium (the axle loads are statically determinate; the left/right split
        // depends weakly on the laws, and every reported design is re-certified at its own
        // equilibrium).
        let eq = reference
            .checked_equilibrium(
                &format!("problem.reference {reference_name}"),
                &format!("problem.vehicle {}", p.vehicle.as_deref().unwrap_or("fd20")),
            )
            .map_err(|e| {
                let src = e.source.clone();
                InputError {
                    source: String::new(),
                    reason: format!("{} (with {src})", e.reason),
                    ..e
                }
            })?;
        let w = [
            eq.wheel_loads_n[0].max(eq.wheel_loads_n[1]),
            eq.wheel_loads_n[2].max(eq.wheel_loads_n[3]),
        ];
        let pb = [
            base.front.lower_shape.eval(1.0),
            base.rear.lower_shape.eval(1.0),
        ];
        let mut runs = vec![];
        for (i, r) in raw.runs.iter().enumerate() {
            let f = format!("runs[{i}]");
            if raw.runs[..i].iter().any(|o| o.name == r.name) {
                return Err(InputError::new(
                    format!("{f}.name"),
                    &r.name,
                    "duplicate run name",
                ));
            }
            super::validate_name(&format!("{f}.name"), &r.name)?;
            if !OPTIMISERS.contains(&r.optimiser.as_str()) {
                return Err(InputError::new(
                    format!("{f}.optimiser"),
                    &r.optimiser,
                    format!(
                        "unknown optimiser: expected one of {}",
                        OPTIMISERS.join(", ")
                    ),
                ));
            }
            crate::limits::BUDGET.check_count(&format!("{f}.budget"), r.budget as u64)?;
            let batch = r.batch.unwrap_or(2);
            crate::limits::BATCH.check_count(&format!("{f}.batch"), batch as u64)?;
            let design = p.design.merged(&r.design);
            let space = design.resolve().map_err(|e| e.under(&f))?;
            let cons = p
                .constraints
                .merged(&r.constraints)
                .resolve(w, pb)
                .map_err(|e| e.under(&f))?;
            let objective_name = r
                .objective
                .clone()
                .or_else(|| p.objective.clone())
                .unwrap_or_else(|| "mean".into());
            let objective =
                ObjectiveKind::parse(&objective_name, p.weights.as_deref(), speeds_kmh.len())
                    .map_err(|e| e.under(&f))?;
            if let Err((status, culprits)) = check_feasible(&space, &cons) {
                return Err(InputError::new(
                    format!("{f}.constraints"),
                    format!("Clarabel status {status}"),
                    if culprits.is_empty() {
                        "the constraint set is empty within the design bounds".to_string()
                    } else {
                        format!("no design within the bounds satisfies the constraints; relaxing any of [{}] makes it feasible", culprits.join("; "))
                    },
                ));
            }
            let fingerprint = fnv(&format!(
                "{}|{}|{:?}|{:?}|{:?}|{:?}|{}|{}|{}|{}",
                env!("CARGO_PKG_VERSION"),
                raw.name,
                serde_json::to_string(&design).unwrap_or_default(),
                serde_json::to_string(&cons).unwrap_or_default(),
                objective,
                speeds_kmh,
                r.optimiser,
                r.seed,
                r.budget,
                batch
            ));
            runs.push(Run {
                name: r.name.clone(),
                optimiser: r.optimiser.clone(),
                seed: r.seed,
                budget: r.budget,
                batch,
                problem: Problem {
                    vehicle: vehicle.clone(),
                    base: base.clone(),
                    space,
                    constraints: cons,
                    speeds_kmh: speeds_kmh.clone(),
                    objective,
                    sim: SimParams {
                        contact_stats: false,
                        ..Default::default()
                    },
                    gamma: GammaRmsSettings::default(),
                    effects: effects.clone(),
                },
                fingerprint,
            });
        }
        Ok(OptimiseStudy {
            path: None,
            raw,
            name,
            reference,
            reference_name,
            runs,
        })
    }

    pub fn evaluations(&self) -> usize {
        self.runs.iter().map(|r| r.budget).sum()
    }
}

/// A recommended design with everything a tire maker needs.
#[derive(Debug, Clone, Serialize)]
pub struct Recommended {
    pub name: String,
    pub optimiser: String,
    pub seed: u64,
    /// Exported tire set (relative to the output folder); `--tire` accepts it.
    pub tire_file: String,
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
}

#[derive(Debug, Clone, Serialize)]
pub struct ReferenceResult {
    pub name: String,
    pub speeds_kmh: Vec<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    pub mean_gamma_rms_ms2: f64,
    pub en13059: WeightedValues,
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
    pub reference: ReferenceResult,
    pub recommended: Vec<Recommended>,
    pub runs: Vec<RunReport>,
    pub timing: super::run::Timing,
}

/// Run every optimisation of the study; journals go to `dir/journals/`.
pub fn run(
    study: &OptimiseStudy,
    dir: &Path,
    resume: bool,
    progress: bool,
) -> Result<(OptimiseResults, Vec<(String, TireSet)>), Error> {
    let t0 = Instant::now();
    let params = SimParams {
        contact_stats: false,
        ..Default::default()
    };
    let gamma = GammaRmsSettings::default();
    let speeds = study.runs[0].problem.speeds_kmh.clone();
    let rs = study.reference.sweep(&speeds, &params, &gamma)?;
    let reference = ReferenceResult {
        name: study.reference_name.clone(),
        speeds_kmh: rs.speeds_kmh.clone(),
        gamma_rms_ms2: rs.gamma_rms_ms2.clone(),
        mean_gamma_rms_ms2: rs.mean_gamma_rms_ms2,
        en13059: study.reference.en13059(&rs.equilibrium, &params)?,
    };
    let mut recommended = vec![];
    let mut reports = vec![];
    let mut tires = vec![];
    for run in &study.runs {
        let tr = Instant::now();
        let journal = dir.join("journals").join(format!("{}.jsonl", run.name));
        let header = JournalHeader {
            tirelab_journal: 1,
            study: study.name.clone(),
            run: run.name.clone(),
            optimiser: run.optimiser.clone(),
            seed: run.seed,
            fingerprint: run.fingerprint.clone(),
        };
        let out: RunOutcome = optimise::optimise(
            &run.problem,
            &run.optimiser,
            run.seed,
            run.budget,
            run.batch,
            Some((journal.clone(), header)),
            resume,
            progress.then(|| format!("{}/{}", study.name, run.name)),
        )?;
        let wall = tr.elapsed().as_secs_f64();
        let mean_dist = out
            .entries
            .iter()
            .map(|e| e.projection_distance)
            .sum::<f64>()
            / out.entries.len().max(1) as f64;
        if let Some(bi) = out.best_index {
            let e = &out.entries[bi];
            let design = run.problem.space.decode(&e.projected);
            let truck = run.problem.truck(&design);
            let eq = truck.equilibrium()?;
            let sweep = truck.sweep(&speeds, &params, &gamma)?;
            let en = truck.en13059(&eq, &params)?;
            let certificate =
                run.problem
                    .constraints
                    .certify(&design, eq.deflections_m, eq.stiffness_n_per_m);
            let mut set = truck.tires.clone();
            set.name = format!("{}-{}", study.name, run.name);
            set.description = format!(
                "tirelab {} optimum of study {} run {} ({}, seed {}): mean γRMS {:.4} m/s² over {} speeds",
                env!("CARGO_PKG_VERSION"), study.name, run.name, run.optimiser, run.seed, sweep.mean_gamma_rms_ms2, speeds.len()
            );
            let tire_file = format!("tires/{}.toml", run.name);
            tires.push((tire_file.clone(), set));
            recommended.push(Recommended {
                name: run.name.clone(),
                optimiser: run.optimiser.clone(),
                seed: run.seed,
                tire_file,
                objective: e.objective.unwrap_or(f64::INFINITY),
                mean_gamma_rms_ms2: sweep.mean_gamma_rms_ms2,
                gamma_rms_ms2: sweep.gamma_rms_ms2.clone(),
                speeds_kmh: speeds.clone(),
                evaluations: out.evaluations,
                failed_evaluations: out.failed_evaluations,
                design,
                certificate,
                en13059: en,
                improvement: 1.0 - sweep.mean_gamma_rms_ms2 / reference.mean_gamma_rms_ms2,
            });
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
            evaluations: out.evaluations,
            replayed: out.replayed,
            best_objective: out.best_objective,
            best_so_far: out.best_so_far,
            mean_projection_distance: mean_dist,
            journal: format!("journals/{}.jsonl", run.name),
            wall_time_s: wall,
        });
    }
    Ok((
        OptimiseResults {
            study: study.name.clone(),
            kind: "optimise".into(),
            description: study.raw.description.clone(),
            study_file: study.path.as_ref().map(|p| p.display().to_string()),
            tirelab_version: env!("CARGO_PKG_VERSION"),
            git_revision: crate::output::GIT_REVISION,
            inputs: study.raw.clone(),
            reference,
            recommended,
            runs: reports,
            timing: super::run::Timing {
                wall_time_s: t0.elapsed().as_secs_f64(),
                threads: rayon::current_num_threads(),
            },
        },
        tires,
    ))
}
