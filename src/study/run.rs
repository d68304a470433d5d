//! Running a study: every (configuration, speed) simulation and every configuration's
//! EN 13059 run as one parallel batch, with a progress bar; the outcome is [`StudyResults`].

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use super::results::{ConfigResult, StudyResults, Timing};
use super::statements::evaluate;
use super::Study;
use crate::criteria::{self, GammaRmsSettings, WeightedValues};
use crate::error::{Error, SimError};
use crate::road::Course;
use crate::sim::{Equilibrium, SimParams};
use crate::truck::EN13059_SPEED_KMH;

/// How to run a study.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub sim: SimParams,
    pub gamma: GammaRmsSettings,
    /// Show a progress bar on standard error.
    pub progress: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            sim: SimParams {
                contact_stats: false,
                ..Default::default()
            },
            gamma: GammaRmsSettings::default(),
            progress: false,
        }
    }
}

/// One independent simulation of a study: a configuration at one speed, or a configuration's
/// EN 13059 run. The unit of work that [`crate::shard`] deals to shards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Job {
    /// (configuration index, speed index).
    Speed(usize, usize),
    /// Configuration index.
    En13059(usize),
}

/// What one [`Job`] computed (journaled by a shard, read back by the merge).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum JobOut {
    Speed {
        gamma_rms_ms2: f64,
        max_deflection_m: [f64; 4],
        min_deflection_m: [f64; 4],
        rhs_evals: u64,
    },
    En13059 {
        values: WeightedValues,
        rhs_evals: u64,
    },
}

/// Every job of `study`, laid out configuration by configuration: its speeds in order, then its
/// EN 13059 run (the order [`assemble`] reads them in).
pub fn jobs(study: &Study) -> Vec<Job> {
    let mut jobs = vec![];
    for (ci, c) in study.configurations.iter().enumerate() {
        for si in 0..c.speeds_kmh.len() {
            jobs.push(Job::Speed(ci, si));
        }
        jobs.push(Job::En13059(ci));
    }
    jobs
}

/// The canonical key of a job: `speed|<variant>|<km/h>` or `en13059|<variant>`. Variant names
/// are unique and a speed has no `|`, so keys are unique; they name the job, not its place in
/// the file, so [`crate::shard`] deals them the same whatever the order of the variants.
pub fn job_key(study: &Study, job: Job) -> String {
    match job {
        Job::Speed(ci, si) => {
            let c = &study.configurations[ci];
            format!("speed|{}|{}", c.name, c.speeds_kmh[si])
        }
        Job::En13059(ci) => format!("en13059|{}", study.configurations[ci].name),
    }
}

/// The static equilibrium of every configuration (the start of each of its runs).
pub fn equilibria(study: &Study) -> Result<Vec<Equilibrium>, Error> {
    Ok(study
        .configurations
        .iter()
        .map(|c| c.truck.equilibrium())
        .collect::<Result<_, SimError>>()?)
}

/// Run one job from its configuration's equilibrium `eq`.
pub fn run_job(
    study: &Study,
    job: Job,
    eq: &Equilibrium,
    opts: &RunOptions,
) -> Result<JobOut, Error> {
    Ok(match job {
        Job::Speed(ci, si) => {
            let c = &study.configurations[ci];
            let v = c.speeds_kmh[si];
            let r = c
                .truck
                .simulate(&Course::single_obstacle(), v, eq, &opts.sim)
                .map_err(|e| fail(study, ci, e))?;
            let (g, _) = criteria::gamma_rms(&r.seat_accel_ms2, r.dt_s, &opts.gamma);
            JobOut::Speed {
                gamma_rms_ms2: g,
                max_deflection_m: r.max_deflection_m,
                min_deflection_m: r.min_deflection_m,
                rhs_evals: r.stats.rhs_evals,
            }
        }
        Job::En13059(ci) => {
            let c = &study.configurations[ci];
            let r = c
                .truck
                .simulate(&Course::en13059(), EN13059_SPEED_KMH, eq, &opts.sim)
                .map_err(|e| fail(study, ci, e))?;
            let (w, _) = criteria::iso2631_evaluate(&r.seat_accel_ms2, r.dt_s);
            JobOut::En13059 {
                values: w,
                rhs_evals: r.stats.rhs_evals,
            }
        }
    })
}

/// Run every simulation of `study` in one parallel batch on the current rayon pool.
pub fn run(study: &Study, opts: &RunOptions) -> Result<StudyResults, Error> {
    let t0 = Instant::now();
    let eqs = equilibria(study)?;
    let jobs = jobs(study);
    let bar = crate::progress::bar(jobs.len() as u64, &study.name, "runs", opts.progress);
    let what = format!("study {}", study.name);
    let outs: Vec<JobOut> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|&job| {
            // Ctrl-C: the jobs not started yet stop here; nothing is written.
            crate::cancel::check(&what, None)?;
            let ci = match job {
                Job::Speed(ci, _) | Job::En13059(ci) => ci,
            };
            let out = run_job(study, job, &eqs[ci], opts)?;
            bar.inc(1);
            Ok(out)
        })
        .collect::<Result<_, Error>>()
        .inspect_err(|_| bar.abandon())?;
    bar.finish_and_clear();
    let timing = Timing {
        wall_time_s: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    };
    assemble(study, opts, outs, timing)
}

/// The results of `study` from the outputs of its [`jobs`], in their order (a whole run's, or a
/// merge of shards'): the same outputs give the same results, byte for byte, whatever ran them.
pub fn assemble(
    study: &Study,
    opts: &RunOptions,
    outs: Vec<JobOut>,
    timing: Timing,
) -> Result<StudyResults, Error> {
    let eqs = equilibria(study)?;
    let runs = outs.len();
    let mut outs = outs.into_iter();
    let mut configurations = vec![];
    for (ci, c) in study.configurations.iter().enumerate() {
        let mut g = vec![];
        let mut maxd = vec![];
        let mut mind = vec![];
        let mut rhs = 0;
        for _ in 0..c.speeds_kmh.len() {
            match outs.next() {
                Some(JobOut::Speed {
                    gamma_rms_ms2,
                    max_deflection_m,
                    min_deflection_m,
                    rhs_evals,
                }) => {
                    g.push(gamma_rms_ms2);
                    maxd.push(max_deflection_m);
                    mind.push(min_deflection_m);
                    rhs += rhs_evals;
                }
                _ => unreachable!("jobs are laid out speed runs first, then the EN 13059 run"),
            }
        }
        let Some(JobOut::En13059 {
            values: en,
            rhs_evals,
        }) = outs.next()
        else {
            unreachable!("one EN 13059 run per configuration")
        };
        rhs += rhs_evals;
        let (mean, gmax, critical) = crate::truck::summarise(&c.speeds_kmh, &g);
        let t = &c.truck.tires;
        configurations.push(ConfigResult {
            name: c.name.clone(),
            speeds_kmh: c.speeds_kmh.clone(),
            mean_gamma_rms_ms2: mean,
            max_gamma_rms_ms2: gmax,
            critical_speed_kmh: critical,
            gamma_rms_ms2: g,
            en13059: en,
            max_deflection_m: maxd,
            min_deflection_m: mind,
            front_law_cm: t.front.law.cm_coefficients(),
            rear_law_cm: t.rear.law.cm_coefficients(),
            damping_n_s_per_m: [t.front.damping_n_s_per_m, t.rear.damping_n_s_per_m],
            shock_advance_m: [t.front.shock_advance_m, t.rear.shock_advance_m],
            vehicle: c.vehicle_source.clone(),
            tire: c.tire_source.clone(),
            payload_kg: c.truck.vehicle.payload.map_or(0.0, |p| p.mass_kg),
            equilibrium: eqs[ci],
            rhs_evals: rhs,
        });
    }
    let statements = study
        .statements
        .iter()
        .map(|s| evaluate(s, &configurations))
        .collect();
    Ok(StudyResults {
        study: study.name.clone(),
        kind: study.raw.kind.clone(),
        description: study.description.clone(),
        study_file: study.path.as_ref().map(|p| p.display().to_string()),
        tirelab_version: env!("CARGO_PKG_VERSION"),
        git_revision: crate::output::GIT_REVISION,
        seed: None,
        method: opts.sim.method,
        sample_rate_hz: opts.sim.sample_rate_hz,
        gamma: opts.gamma,
        inputs: study.raw.clone(),
        runs,
        configurations,
        statements,
        timing,
    })
}

fn fail(study: &Study, ci: usize, e: SimError) -> Error {
    let file = study
        .path
        .as_ref()
        .map_or("study".into(), |p| p.display().to_string());
    Error::Run {
        context: format!("{file}: variants[{ci}] '{}'", study.configurations[ci].name),
        error: e,
    }
}
