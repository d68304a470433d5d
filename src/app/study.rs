//! Study files (`tirelab study`, `tirelab.run_study`): validate, run whole or as one shard of
//! a batch array, resume, and merge shard folders (`tirelab merge`, `tirelab.merge`).

use std::path::{Path, PathBuf};

use crate::error::{Error, InputError};
use crate::fsutil;
use crate::shard::{self, Merged, Shard, ShardRun, Target};
use crate::study::optimise::OptimiseResults;
use crate::study::run::{RunOptions, StudyResults};
use crate::study::{AnyStudy, Study};

use super::{Front, Numerics};

/// How a request picks its shard.
#[derive(Debug, Clone, PartialEq)]
pub enum ShardArg {
    /// `--shard I/N` as written.
    Text(String),
    /// `shard=(i, n)`.
    Pair(i64, i64),
}

/// The shard options of a request: an explicit shard, the shard count of a Kubernetes Indexed
/// Job, and whether the scheduler's environment is read.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ShardRequest {
    /// The shard to run (else the batch task's own, from the environment).
    pub shard: Option<ShardArg>,
    /// The shard count N that goes with `JOB_COMPLETION_INDEX`.
    pub shard_count: Option<i64>,
}

/// The scheduler variables that make a run a shard.
pub const SCHEDULER_VARIABLES: [&str; 2] = ["SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"];

impl ShardRequest {
    /// The shard this run is, and where it came from (`None`: the whole study). Warnings go
    /// to `warnings` (an explicit shard inside a batch task that has its own index).
    pub fn resolve(
        &self,
        front: Front,
        warnings: &mut Vec<String>,
    ) -> Result<Option<(Shard, String)>, Error> {
        let text = match &self.shard {
            None => None,
            Some(ShardArg::Text(t)) => Some(t.clone()),
            Some(ShardArg::Pair(i, n)) => Some(format!("{i}/{n}")),
        };
        let count = match self.shard_count {
            None => None,
            Some(c) if c < 0 => {
                return Err(front.bad("shard_count", c, crate::limits::SHARD_COUNT.expected()))
            }
            Some(c) => Some(c as usize),
        };
        let env = |k: &str| std::env::var(k).ok();
        let r = shard::Shard::resolve(text.as_deref(), count, &env).map_err(|e| {
            let e = match (&self.shard, e.field.as_str()) {
                (Some(ShardArg::Pair(i, n)), "--shard") => InputError {
                    value: format!("({i}, {n})"),
                    ..e
                },
                _ => e,
            };
            flag_named(front, e)
        })?;
        if let (Some(_), Some((s, _))) = (&self.shard, &r) {
            for v in SCHEDULER_VARIABLES {
                if let Ok(val) = std::env::var(v) {
                    warnings.push(format!(
                        "{} {s} replaces the batch task's own index ({v} = {val})",
                        front.arg("shard")
                    ));
                }
            }
        }
        Ok(r)
    }
}

/// An error the library named with a CLI flag (`--shard-count`), in the front end's spelling.
fn flag_named(front: Front, e: InputError) -> Error {
    match e.field.strip_prefix("--") {
        Some(key) if e.source.is_empty() => front.rename(&key.replace('-', "_"), e),
        _ => e.into(),
    }
}

/// `tirelab study FILE`: run, check or shard a study file.
#[derive(Debug, Clone)]
pub struct StudyRequest {
    /// The front end the request comes from: how its fields are named in errors ([`Front`]).
    pub front: Front,
    /// The study file (docs/reference/study-files.md): `FILE` / Python's `path`.
    pub file: PathBuf,
    /// Output folder (default `results/<study name>/`, or `results/<study>-shard-I-of-N/`):
    /// `--out` / `out`.
    pub out: Option<PathBuf>,
    /// Validate only: `--check` (Python always runs).
    pub check: bool,
    /// Optimisation studies: continue from the journals in the output folder: `--resume` /
    /// `resume`.
    pub resume: bool,
    /// Which shard to run, if any (docs/guide/clusters.md): `--shard`, `--shard-count` /
    /// `shard`, `shard_count`.
    pub shard: ShardRequest,
    /// The integrator of every simulation, and threads: `--method`, `--tolerance`,
    /// `--step-ms`, `--threads` / the same keywords.
    pub numerics: Numerics,
    /// A progress bar on a terminal: off with `--quiet`; Python's `progress`.
    pub progress: bool,
}

impl StudyRequest {
    /// Run `file` whole into its default folder, default numerics.
    pub fn new(front: Front, file: impl Into<PathBuf>) -> Self {
        StudyRequest {
            front,
            file: file.into(),
            out: None,
            check: false,
            resume: false,
            shard: ShardRequest::default(),
            numerics: Numerics::default(),
            progress: false,
        }
    }
}

/// What a study request did.
#[derive(Debug)]
pub enum StudyOutcome {
    /// `check`: the file is valid.
    Checked {
        /// The study, loaded and validated.
        study: AnyStudy,
        /// The shard, its item count and the study's.
        shard: Option<(Shard, usize, usize)>,
    },
    /// A parametric study ran; its files are in `dir`.
    Parametric {
        /// The study as loaded.
        study: Box<Study>,
        /// Every run's criteria, as `results.json` holds them
        /// (docs/reference/outputs.md#parametric-studies).
        results: Box<StudyResults>,
        /// Every file written, under `dir`.
        files: Vec<PathBuf>,
        /// The output folder (the request's `out` or `results/<study name>/`).
        dir: PathBuf,
    },
    /// An optimisation study ran; its files (and exported tires) are in `dir`.
    Optimise {
        /// The reference and every run's report, as `results.json` holds them
        /// (docs/reference/outputs.md#optimisation-studies).
        results: Box<OptimiseResults>,
        /// Each run's recommended tire set and its file, relative to `dir` (`tires/...`).
        tires: crate::study::optimise::Exports,
        /// Every file written, under `dir` (the journals are not listed).
        files: Vec<PathBuf>,
        /// The output folder (the request's `out` or `results/<study name>/`).
        dir: PathBuf,
    },
    /// A shift study ran; its files are in `dir`.
    Shift {
        /// Every design's day, as `results.json` holds it (docs/reference/outputs.md#shift-studies).
        results: Box<crate::study::shift::ShiftResults>,
        /// Every file written, under `dir`.
        files: Vec<PathBuf>,
        /// The output folder (the request's `out` or `results/<study name>/`).
        dir: PathBuf,
    },
    /// One shard ran into `dir`.
    Shard {
        /// What was sharded: the study (or analysis) and its simulation settings.
        target: Box<Target>,
        /// What the shard ran and skipped, and its journal.
        run: ShardRun,
        /// Where the shard came from (`--shard`, the scheduler's variables).
        from: String,
        /// The shard folder (the request's `out` or the target's default shard folder).
        dir: PathBuf,
    },
}

/// Run (or check) the request's study; warnings to show the user go to `warnings`.
pub fn study(req: &StudyRequest, warnings: &mut Vec<String>) -> Result<StudyOutcome, Error> {
    let front = req.front;
    let any = AnyStudy::load(&req.file)?;
    // The numeric settings are checked by `check` too (they would be at the start of the run).
    let sim = req.numerics.batch_params(front)?;
    req.numerics.threads(front)?;
    let shard = req.shard.resolve(front, warnings)?;
    if shard.is_some() && req.resume {
        return Err(front.bad(
            "resume",
            true,
            "a shard always resumes from its journal: leave it out",
        ));
    }
    if let AnyStudy::Parametric(study) = &any {
        for c in &study.configurations {
            req.numerics
                .check_step(front, &c.truck, &sim)
                .map_err(|e| InputError::new(&c.name, "", e.to_string()))?;
        }
    }
    if req.check {
        let shard = shard.map(|(s, _)| {
            let target = Target::Study {
                study: any.clone(),
                sim,
            };
            let (mine, all) = shard::count(&target, s);
            (s, mine, all)
        });
        return Ok(StudyOutcome::Checked { study: any, shard });
    }
    if let Some((s, from)) = shard {
        let target = Target::Study { study: any, sim };
        return run_shard(
            req.out.as_deref(),
            target,
            s,
            from,
            &req.numerics,
            front,
            req.progress,
        );
    }
    let dir = super::out_dir(req.out.as_deref(), any.name());
    // One run at a time per output folder, for the whole run (journals included); the folder
    // holds this study's outputs alone (a resume reuses its own).
    let (_lock, claim) = super::lock_output(front, &dir, fsutil::STUDY_OUTPUT)?;
    match any {
        AnyStudy::Parametric(study) => {
            if req.resume {
                warnings.push(format!(
                    "{}: a parametric study has no journal: {} has no effect",
                    req.file.display(),
                    front.arg("resume")
                ));
            }
            let opts = RunOptions {
                sim,
                progress: req.progress,
                ..Default::default()
            };
            let (res, _) = req
                .numerics
                .with_pool(front, || crate::study::run::run(&study, &opts))?;
            let res = res?;
            let files = crate::report::write_study(&study, &res, &dir)?;
            claim.replace(&files)?;
            Ok(StudyOutcome::Parametric {
                study,
                results: Box::new(res),
                files,
                dir,
            })
        }
        AnyStudy::Shift(study) => {
            if req.resume {
                warnings.push(format!(
                    "{}: a shift study has no journal: {} has no effect (run it as shards to resume)",
                    req.file.display(),
                    front.arg("resume")
                ));
            }
            let (res, _) = req.numerics.with_pool(front, || {
                crate::study::shift::run(&study, &sim, req.progress)
            })?;
            let res = res?;
            let files = crate::report::write_shift(&res, &dir)?;
            claim.replace(&files)?;
            Ok(StudyOutcome::Shift {
                results: Box::new(res),
                files,
                dir,
            })
        }
        AnyStudy::Optimise(mut study) => {
            study.set_sim(sim);
            let (res, _) = req.numerics.with_pool(front, || {
                crate::study::optimise::run(&study, &dir, req.resume, req.progress)
            })?;
            let (res, tires) = res?;
            let files = crate::report::write_optimise(&res, &tires, &dir)?;
            // The run's journals are outputs too (`journals/RUN.jsonl`).
            let journals = study
                .runs
                .iter()
                .map(|r| dir.join("journals").join(format!("{}.jsonl", r.name)));
            claim.replace(&files.iter().cloned().chain(journals).collect::<Vec<_>>())?;
            Ok(StudyOutcome::Optimise {
                results: Box::new(res),
                tires,
                files,
                dir,
            })
        }
    }
}

/// One shard of a study or a sensitivity analysis into `out` (default: the target's shard
/// folder), under that folder's lock.
pub(crate) fn run_shard(
    out: Option<&Path>,
    target: Target,
    s: Shard,
    from: String,
    numerics: &Numerics,
    front: Front,
    progress: bool,
) -> Result<StudyOutcome, Error> {
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| target.default_dir(s));
    // A rerun continues the shard its folder holds: nothing is replaced.
    let (_lock, _) = super::lock_output(front, &dir, fsutil::SHARD_OUTPUT)?;
    let (r, _) = numerics.with_pool(front, || shard::run_shard(&target, s, &dir, progress))?;
    Ok(StudyOutcome::Shard {
        target: Box::new(target),
        run: r?,
        from,
        dir,
    })
}

/// The study files of a folder, each loaded (or the reason it is invalid).
pub fn list(dir: &Path) -> Result<Vec<crate::study::Listed>, Error> {
    crate::study::list(dir)
}

/// Merge shard folders into `out`: the outputs of the unsharded run.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged, Error> {
    shard::merge(dirs, out)
}
