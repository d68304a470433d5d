//! Running a study: every (configuration, speed) simulation and every configuration's
//! EN 13059 run as one parallel batch, with a progress bar; the outcome is [`StudyResults`].

use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

use super::statements::{evaluate, StatementResult};
use super::{RawStudy, Study};
use crate::criteria::{self, GammaRmsSettings, WeightedValues};
use crate::error::{Error, SimError};
use crate::road::Course;
use crate::sim::{Equilibrium, Method, SimParams};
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

/// Everything computed for one configuration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfigResult {
    pub name: String,
    pub speeds_kmh: Vec<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    pub mean_gamma_rms_ms2: f64,
    pub max_gamma_rms_ms2: f64,
    pub critical_speed_kmh: f64,
    /// EN 13059: Wk-weighted values at 10 km/h over two obstacles.
    pub en13059: WeightedValues,
    /// Max / min ground deflection per run (FL, FR, RL, RR), m.
    pub max_deflection_m: Vec<[f64; 4]>,
    pub min_deflection_m: Vec<[f64; 4]>,
    /// The resolved inputs.
    pub front_law_cm: [f64; 3],
    pub rear_law_cm: [f64; 3],
    pub damping_n_s_per_m: [f64; 2],
    pub shock_advance_m: [f64; 2],
    pub vehicle: String,
    pub tire: String,
    /// Payload carried in travel (kg) [conv §9]; 0: unladen.
    pub payload_kg: f64,
    pub equilibrium: Equilibrium,
    pub rhs_evals: u64,
}

/// Timing and machine facts: the only part of `results.json` that may change between two runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    pub wall_time_s: f64,
    pub threads: usize,
}

/// The outcome of a study.
#[derive(Debug, Clone, Serialize)]
pub struct StudyResults {
    pub study: String,
    pub kind: String,
    pub description: String,
    pub study_file: Option<String>,
    pub tirelab_version: &'static str,
    pub git_revision: &'static str,
    /// Parametric studies draw no random numbers.
    pub seed: Option<u64>,
    pub method: Method,
    pub sample_rate_hz: f64,
    pub gamma: GammaRmsSettings,
    /// The study file as parsed.
    pub inputs: RawStudy,
    pub runs: usize,
    pub configurations: Vec<ConfigResult>,
    pub statements: Vec<StatementResult>,
    pub timing: Timing,
}

enum Job {
    Speed(usize, usize),
    En13059(usize),
}

enum JobOut {
    Speed {
        gamma: f64,
        max_d: [f64; 4],
        min_d: [f64; 4],
        rhs: u64,
    },
    En13059(WeightedValues, u64),
}

/// Run every simulation of `study` in one parallel batch on the current rayon pool.
pub fn run(study: &Study, opts: &RunOptions) -> Result<StudyResults, Error> {
    let t0 = Instant::now();
    let eqs: Vec<Equilibrium> = study
        .configurations
        .iter()
        .map(|c| c.truck.equilibrium())
        .collect::<Result<_, SimError>>()?;
    let mut jobs = vec![];
    for (ci, c) in study.configurations.iter().enumerate() {
        for si in 0..c.speeds_kmh.len() {
            jobs.push(Job::Speed(ci, si));
        }
        jobs.push(Job::En13059(ci));
    }
    let bar = if opts.progress {
        ProgressBar::with_draw_target(Some(jobs.len() as u64), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(study.name.clone());
    let outs: Vec<JobOut> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|job| {
            let out = match *job {
                Job::Speed(ci, si) => {
                    let c = &study.configurations[ci];
                    let v = c.speeds_kmh[si];
                    let r = c
                        .truck
                        .simulate(&Course::single_obstacle(), v, &eqs[ci], &opts.sim)
                        .map_err(|e| fail(study, ci, e))?;
                    let (g, _) = criteria::gamma_rms(&r.seat_accel_ms2, r.dt_s, &opts.gamma);
                    JobOut::Speed {
                        gamma: g,
                        max_d: r.max_deflection_m,
                        min_d: r.min_deflection_m,
                        rhs: r.stats.rhs_evals,
                    }
                }
                Job::En13059(ci) => {
                    let c = &study.configurations[ci];
                    let r = c
                        .truck
                        .simulate(&Course::en13059(), EN13059_SPEED_KMH, &eqs[ci], &opts.sim)
                        .map_err(|e| fail(study, ci, e))?;
                    let (w, _) = criteria::iso2631_evaluate(&r.seat_accel_ms2, r.dt_s);
                    JobOut::En13059(w, r.stats.rhs_evals)
                }
            };
            bar.inc(1);
            Ok(out)
        })
        .collect::<Result<_, Error>>()?;
    bar.finish_and_clear();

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
                    gamma,
                    max_d,
                    min_d,
                    rhs: r,
                }) => {
                    g.push(gamma);
                    maxd.push(max_d);
                    mind.push(min_d);
                    rhs += r;
                }
                _ => unreachable!("jobs are laid out speed runs first, then the EN 13059 run"),
            }
        }
        let Some(JobOut::En13059(en, r)) = outs.next() else {
            unreachable!("one EN 13059 run per configuration")
        };
        rhs += r;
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
        runs: jobs.len(),
        configurations,
        statements,
        timing: Timing {
            wall_time_s: t0.elapsed().as_secs_f64(),
            threads: rayon::current_num_threads(),
        },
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
