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
use crate::optimise::{self, InputHash, JournalHeader, RunOutcome, JOURNAL_VERSION, OPTIMISERS};
use crate::sim::{Method, SimParams};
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
    /// The simulation settings of every run and of the reference sweep ([`Self::set_sim`]).
    pub sim: SimParams,
    /// Every file the study names (the study file once loaded, tire, vehicle and model
    /// files), by content: a journal written with other contents is not resumed.
    pub inputs: Vec<InputHash>,
}

/// FNV-1a 64, hex: a content hash to notice a changed input (not a defence against forgery).
fn fnv(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// The hash of an input file: its bytes and the values resolved from it (which cover the files
/// it names in turn, such as a model file's tire and vehicle files).
fn file_input(input: &str, path: &Path, resolved: &str) -> Result<InputHash, InputError> {
    let mut bytes =
        std::fs::read(path).map_err(|e| InputError::new(input, path.display(), e.to_string()))?;
    bytes.extend_from_slice(resolved.as_bytes());
    Ok(InputHash {
        input: input.into(),
        source: path.display().to_string(),
        hash: fnv(&bytes),
    })
}

/// The optimisation studies' simulation settings by default: the production integrator, no
/// contact statistics (not reported).
fn default_sim() -> SimParams {
    SimParams {
        contact_stats: false,
        ..Default::default()
    }
}

fn load_tires(v: &str, dir: &Path, field: &str) -> Result<TireSet, InputError> {
    let src = if BUILTIN_TIRE_SETS.contains(&v) {
        v.to_string()
    } else {
        let p = dir.join(v);
        if !p.exists() {
            return Err(InputError::new(
                field,
                v,
                format!(
                    "not a built-in ({}) and no such file",
                    BUILTIN_TIRE_SETS.join(", ")
                ),
            ));
        }
        p.display().to_string()
    };
    TireSet::load(&src).map_err(|e| InputError::new(field, v, e.to_string()))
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
                    crate::model_file::load(&path)
                        .map_err(|e| InputError::new("problem.model", m, e.to_string()))?,
                )
            }
        };
        let mut inputs = vec![];
        if let (Some(t), Some(m)) = (&model_truck, &p.model) {
            inputs.push(file_input(
                "model file",
                &dir.join(m),
                &format!("{:?}{:?}{:?}", t.vehicle, t.tires, t.effects),
            )?);
        }
        let vehicle = match (&model_truck, p.vehicle.as_deref()) {
            (Some(t), _) => t.vehicle.clone(),
            (None, None | Some("fd20")) => Vehicle::fd20(),
            (None, Some(v)) => {
                let path = dir.join(v);
                let vehicle = Vehicle::load(&path.display().to_string())
                    .map_err(|e| InputError::new("problem.vehicle", v, e.to_string()))?;
                inputs.push(file_input("vehicle file", &path, &format!("{vehicle:?}"))?);
                vehicle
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
        if model_truck.is_none() && !BUILTIN_TIRE_SETS.contains(&base_name.as_str()) {
            inputs.push(file_input(
                "tire file",
                &dir.join(&base_name),
                &format!("{base:?}"),
            )?);
        }
        if let Some(r) = p.reference.as_deref() {
            if !BUILTIN_TIRE_SETS.contains(&r) {
                let t = load_tires(r, dir, "problem.reference")?;
                inputs.push(file_input(
                    "reference tire file",
                    &dir.join(r),
                    &format!("{t:?}"),
                )?);
            }
        }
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
            .equilibrium()
            .map_err(|e| InputError::new("problem.reference", &reference_name, e.to_string()))?;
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
            if r.budget == 0 {
                return Err(InputError::new(format!("{f}.budget"), 0, "must be >= 1"));
            }
            let batch = r.batch.unwrap_or(2);
            if batch == 0 {
                return Err(InputError::new(format!("{f}.batch"), 0, "must be >= 1"));
            }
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
            let fingerprint = fnv(format!(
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
            )
            .as_bytes());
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
                    sim: default_sim(),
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
            sim: default_sim(),
            inputs,
        })
    }

    /// Record the study file it was read from (`text`: its content, part of every journal's
    /// fingerprint).
    pub fn set_source(&mut self, path: &Path, text: &str) {
        self.path = Some(path.to_path_buf());
        self.inputs.retain(|i| i.input != "study file");
        self.inputs.insert(
            0,
            InputHash {
                input: "study file".into(),
                source: path.display().to_string(),
                hash: fnv(text.as_bytes()),
            },
        );
    }

    /// Simulate every run and the reference with `sim` (the CLI's `--method`, `--tolerance`,
    /// `--step-ms`), already validated; contact statistics stay off (not reported).
    pub fn set_sim(&mut self, sim: SimParams) {
        self.sim = SimParams {
            contact_stats: false,
            ..sim
        };
        for r in &mut self.runs {
            r.problem.sim = self.sim;
        }
    }

    /// The header of run `run`'s journal: the run, its resolved problem's fingerprint and every
    /// input by content, the simulation settings and the tirelab version included.
    pub fn journal_header(&self, run: &Run) -> JournalHeader {
        let mut inputs = self.inputs.clone();
        let gamma = run.problem.gamma;
        inputs.push(InputHash {
            input: "simulation settings".into(),
            source: format!(
                "(--method, --tolerance, --step-ms: now {})",
                method_text(&self.sim.method)
            ),
            hash: fnv(format!("{:?}{gamma:?}", self.sim).as_bytes()),
        });
        let version = env!("CARGO_PKG_VERSION");
        inputs.push(InputHash {
            input: "tirelab version".into(),
            source: version.into(),
            hash: fnv(version.as_bytes()),
        });
        JournalHeader {
            tirelab_journal: JOURNAL_VERSION,
            study: self.name.clone(),
            run: run.name.clone(),
            optimiser: run.optimiser.clone(),
            seed: run.seed,
            fingerprint: run.fingerprint.clone(),
            inputs,
        }
    }

    pub fn evaluations(&self) -> usize {
        self.runs.iter().map(|r| r.budget).sum()
    }
}

fn method_text(m: &Method) -> String {
    match *m {
        Method::Rk4 { step_s } => format!("rk4, step {} ms", step_s * 1e3),
        Method::Dopri5 { tolerance, .. } => format!("dopri5, tolerance {tolerance:e}"),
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
    /// The integrator of every run (`--method`, `--tolerance`, `--step-ms`).
    pub method: Method,
    pub sample_rate_hz: f64,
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
    let params = study.sim;
    let gamma = GammaRmsSettings::default();
    // Ctrl-C: the journals hold every finished evaluation; say how to go on from them.
    let resume_hint = format!(
        "the journals in {} are intact: resume with `tirelab study {} --out {} --resume`",
        dir.join("journals").display(),
        study
            .path
            .as_ref()
            .map_or("FILE".into(), |p| p.display().to_string()),
        dir.display()
    );
    let interrupted = |e: Error, what: String| match e {
        Error::Interrupted { .. } => Error::Interrupted {
            what,
            resume: Some(resume_hint.clone()),
        },
        e => e,
    };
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
        let header: JournalHeader = study.journal_header(run);
        crate::cancel::check("", None)
            .map_err(|e| interrupted(e, format!("study {}", study.name)))?;
        let out: RunOutcome = optimise::optimise(
            &run.problem,
            &run.optimiser,
            run.seed,
            run.budget,
            run.batch,
            Some((journal.clone(), header)),
            resume,
            progress.then(|| format!("{}/{}", study.name, run.name)),
        )
        .map_err(|e| interrupted(e, format!("study {} run {}", study.name, run.name)))?;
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
            method: params.method,
            sample_rate_hz: params.sample_rate_hz,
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
