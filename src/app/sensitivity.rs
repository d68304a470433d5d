//! Global sensitivity of an optimisation study's objective (`tirelab sensitivity`,
//! `tirelab.sensitivity`): Sobol indices or Morris screening, whole or as one shard.

use std::path::PathBuf;

use crate::error::{Error, InputError};
use crate::fsutil;
use crate::limits::{self, Limit};
use crate::sensitivity::{self, problem, Method, Settings};
use crate::shard::Target;
use crate::study::optimise::OptimiseStudy;
use crate::study::AnyStudy;

use super::study::{ShardRequest, StudyOutcome};
use super::{Front, Numerics};

/// `tirelab sensitivity STUDY`.
#[derive(Debug, Clone)]
pub struct SensitivityRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// The optimisation study: its design variables, bounds, constraints and objective
    /// (docs/guide/sensitivity.md#what-is-analysed): `STUDY` / Python's `path`.
    pub file: PathBuf,
    /// Sobol indices or Morris elementary effects (docs/guide/sensitivity.md#the-methods):
    /// `--method` / `method`.
    pub method: Method,
    /// Sobol: base samples N, a power of two: `--samples` / `samples`. Signed, as the front
    /// ends pass it, so that a negative count is refused here with the limit it breaks.
    pub samples: i64,
    /// Seed of the Sobol scramble, the Morris trajectories and the bootstrap: `--seed` / `seed`.
    pub seed: i64,
    /// Bootstrap replicates of the 95 % intervals: `--bootstrap` / `bootstrap`.
    pub bootstrap: i64,
    /// Morris: trajectories r: `--trajectories` / `trajectories`.
    pub trajectories: i64,
    /// Morris: grid levels p (even): `--levels` / `levels`.
    pub levels: i64,
    /// The centre of a neighbourhood (`reference`, `centre`, a tire set;
    /// docs/guide/sensitivity.md#around-a-design); `None`: the whole box: `--around` / `around`.
    pub around: Option<String>,
    /// Half-width of the neighbourhood, a fraction of each variable's range: `--radius` /
    /// `radius`.
    pub radius: Option<f64>,
    /// The study run whose problem is analysed (default: the first): `--run` / `run`.
    pub run: Option<String>,
    /// Output folder (default `results/sensitivity-<study>/`; a shard's default is its shard
    /// folder): `--out` / `out`.
    pub out: Option<PathBuf>,
    /// Which shard of the analysis's sample blocks to run, if any
    /// (docs/guide/clusters.md#sensitivity-analyses): `--shard`, `--shard-count` / `shard`,
    /// `shard_count`.
    pub shard: ShardRequest,
    /// Only `threads` is used (`--threads` / `threads`): the analysis simulates with the
    /// study's own settings.
    pub numerics: Numerics,
    /// Show a progress bar on standard error when it is a terminal: off with `--quiet`;
    /// Python's `progress`.
    pub progress: bool,
}

impl SensitivityRequest {
    /// The default analysis (Sobol, N = 64, seed 1, 1000 replicates) of `file`'s first run.
    pub fn new(front: Front, file: impl Into<PathBuf>) -> Self {
        let d = Settings::default();
        SensitivityRequest {
            front,
            file: file.into(),
            method: d.method,
            samples: d.samples as i64,
            seed: d.seed as i64,
            bootstrap: d.bootstrap as i64,
            trajectories: d.trajectories as i64,
            levels: d.levels as i64,
            around: None,
            radius: None,
            run: None,
            out: None,
            shard: ShardRequest::default(),
            numerics: Numerics::default(),
            progress: false,
        }
    }

    fn settings(&self) -> Result<Settings, Error> {
        let f = self.front;
        Ok(Settings {
            method: self.method,
            samples: count(f, "samples", self.samples, &limits::SENSITIVITY_SAMPLES)?,
            seed: count(f, "seed", self.seed, &limits::SENSITIVITY_SEED)? as u32,
            bootstrap: count(
                f,
                "bootstrap",
                self.bootstrap,
                &limits::SENSITIVITY_BOOTSTRAP,
            )?,
            trajectories: count(
                f,
                "trajectories",
                self.trajectories,
                &limits::MORRIS_TRAJECTORIES,
            )?,
            levels: count(f, "levels", self.levels, &limits::MORRIS_LEVELS)?,
        })
    }
}

/// A whole number of a request within `limit`.
fn count(front: Front, key: &str, v: i64, limit: &Limit) -> Result<usize, Error> {
    let name = front.arg(key);
    if v < 0 {
        limit.check(&name, v as f64).map_err(|e| front.named(e))?;
    }
    limit
        .check_count(&name, v as u64)
        .map_err(|e| front.named(e))
}

/// A sensitivity analysis's outcome: the report (and its files), or the shard that ran.
#[derive(Debug)]
pub enum SensitivityOutcome {
    /// The whole analysis; `sensitivity.json` and its figure are in `dir`.
    Report {
        /// The indices and their intervals, as `sensitivity.json` holds them
        /// (docs/reference/outputs.md#tirelab-sensitivity).
        report: Box<problem::Report>,
        /// Every file written, under `dir`.
        files: Vec<PathBuf>,
        /// The output folder (the request's `out` or its default).
        dir: PathBuf,
        /// Wall time of the analysis (s).
        wall_time_s: f64,
        /// Worker threads the analysis ran on.
        threads: usize,
    },
    /// One shard of the analysis (a [`StudyOutcome::Shard`]).
    Shard(StudyOutcome),
}

/// Run the request's analysis (or its shard); warnings go to `warnings`.
pub fn sensitivity(
    req: &SensitivityRequest,
    warnings: &mut Vec<String>,
) -> Result<SensitivityOutcome, Error> {
    let front = req.front;
    let settings = req.settings()?;
    let radius = match req.radius {
        None => None,
        Some(v) => Some(
            limits::SENSITIVITY_RADIUS
                .check(&front.arg("radius"), v)
                .map_err(|e| front.named(e))?,
        ),
    };
    req.numerics.threads(front)?;
    let study = optimise_study(&req.file)?;
    let opts = problem::Options {
        settings,
        run: req.run.clone(),
        around: req.around.clone(),
        radius,
        progress: req.progress,
    };
    let shard = req.shard.resolve(front, warnings)?;
    if let Some((s, from)) = shard {
        let p = problem::Prepared::new(&study, &opts).map_err(|e| library_named(front, e))?;
        let target = Target::Sensitivity(Box::new(p));
        let out = super::study::run_shard(
            req.out.as_deref(),
            target,
            s,
            from,
            &req.numerics,
            front,
            req.progress,
        )?;
        return Ok(SensitivityOutcome::Shard(out));
    }
    // Every setting is checked before the output folder is touched.
    problem::Prepared::new(&study, &opts).map_err(|e| library_named(front, e))?;
    let dir = req
        .out
        .clone()
        .unwrap_or_else(|| problem::default_dir(&study));
    let (_lock, claim) = super::lock_output(front, &dir, fsutil::SENSITIVITY_OUTPUT)?;
    let (res, threads) = req
        .numerics
        .with_pool(front, || problem::run(&study, &opts))?;
    let (report, wall) = res?;
    // Indices made undefined rather than noise are worth a line on stderr too.
    if !report.pinned_variables.is_empty() {
        warnings.push(problem::pinned_note(&report.pinned_variables));
    }
    let mut files = sensitivity::output::write(&report, &dir)?;
    files.push(crate::report::write_page(&dir)?);
    claim.replace(&files)?;
    Ok(SensitivityOutcome::Report {
        report: Box::new(report),
        files,
        dir,
        wall_time_s: wall,
        threads,
    })
}

/// The optimisation study of `file`, or bad input saying a parametric one has no variables.
pub fn optimise_study(file: &std::path::Path) -> Result<OptimiseStudy, Error> {
    match AnyStudy::load(file)? {
        AnyStudy::Optimise(s) => Ok(*s),
        AnyStudy::Parametric(s) => Err(InputError::new(
            "kind",
            "parametric",
            format!(
                "study {} has no design variables: sensitivity needs an optimisation study (kind = \"optimise\")",
                s.name
            ),
        )
        .in_source(file.display().to_string())
        .into()),
        AnyStudy::Shift(s) => Err(InputError::new(
            "kind",
            "shift",
            format!(
                "study {} has no design variables: sensitivity needs an optimisation study (kind = \"optimise\")",
                s.raw.name
            ),
        )
        .in_source(file.display().to_string())
        .into()),
    }
}

/// A library error that names a CLI flag (`--run`, `--radius`), in the front end's spelling.
fn library_named(front: Front, e: Error) -> Error {
    match e {
        Error::Input(i) if i.source.is_empty() && i.field.starts_with("--") => {
            let key = i.field[2..].replace('-', "_");
            front.rename(&key, i)
        }
        other => other,
    }
}
