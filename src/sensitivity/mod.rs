//! Global sensitivity of an objective over a box of its inputs: Sobol first-order and total
//! indices with bootstrap intervals, and Morris screening.
//!
//! The analysis works on the unit cube `[0, 1)ᵈ` and any function `f(u) -> Result<f64, String>`
//! (pure, called in parallel; `Err` is a failed evaluation with its reason). [`analyse`] draws
//! the sample design ([`sampling`]), evaluates every point in parallel with rayon, collected in
//! order so that the result does not depend on the thread count, and reduces it sequentially
//! ([`sobol`], [`morris`]). [`problem`] feeds it a tire design problem (an optimisation study's
//! design variables, projection and objective) and [`output`] writes `sensitivity.json`, the bar
//! chart and the text table.
//!
//! Failed evaluations are never a silent NaN: for Sobol, a row (A_j, B_j and every A_B^(i)_j)
//! with a failed evaluation is left out of every estimator and counted; for Morris, an
//! elementary effect that needs a failed point is left out and counted. When fewer than half of
//! the rows (or fewer than two effects of a variable) are left, the analysis is an error naming
//! the first failed point.
//!
//! References: A. Saltelli et al., "Variance based sensitivity analysis of model output. Design
//! and estimator for the total sensitivity index", Comput. Phys. Commun. 181 (2010) 259–270;
//! M. J. W. Jansen, "Analysis of variance designs for model output", Comput. Phys. Commun. 117
//! (1999) 35–43; M. D. Morris, "Factorial sampling plans for preliminary computational
//! experiments", Technometrics 33 (1991) 161–174; F. Campolongo et al., "An effective screening
//! design for sensitivity analysis of large models", Environ. Model. Softw. 22 (2007) 1509–1518.

pub mod morris;
pub mod output;
pub mod problem;
pub mod sampling;
pub mod sobol;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

// The analysis error lives with the crate errors (so that `error` depends on no analysis).
pub use crate::error::SensitivityError;
use crate::error::{Error, InputError};
use crate::limits::{
    MORRIS_LEVELS, MORRIS_TRAJECTORIES, SENSITIVITY_BOOTSTRAP, SENSITIVITY_SAMPLES,
    SENSITIVITY_SEED,
};

/// Confidence level of every interval.
pub const CONFIDENCE: f64 = 0.95;

/// At most this many failed points are listed (all are counted).
pub const LISTED_FAILURES: usize = 10;

/// The estimators, as reported.
pub const FIRST_ORDER_ESTIMATOR: &str =
    "Saltelli et al. 2010 (Table 2 b), f(B) centred by the sample mean";
pub const TOTAL_ESTIMATOR: &str = "Jansen 1999 (Saltelli et al. 2010 Table 2 f)";

/// Which analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    Sobol,
    Morris,
}

impl Method {
    pub fn parse(field: &str, text: &str) -> Result<Method, InputError> {
        match text {
            "sobol" => Ok(Method::Sobol),
            "morris" => Ok(Method::Morris),
            _ => Err(InputError::new(field, text, "expected sobol or morris")),
        }
    }
}

/// The knobs of an analysis (defaults: Sobol, N = 64, seed 1, 1000 bootstrap replicates,
/// Morris 10 trajectories on 4 levels). Ranges: [`crate::limits`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    pub method: Method,
    /// Sobol: base samples N (a power of two); N (d + 2) evaluations.
    pub samples: usize,
    /// Scrambles the Sobol sequence, draws the Morris trajectories and the bootstrap.
    pub seed: u32,
    /// Bootstrap replicates of every interval.
    pub bootstrap: usize,
    /// Morris: trajectories r; r (d + 1) evaluations.
    pub trajectories: usize,
    /// Morris: grid levels p (even).
    pub levels: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            method: Method::Sobol,
            samples: 64,
            seed: 1,
            bootstrap: 1000,
            trajectories: 10,
            levels: 4,
        }
    }
}

impl Settings {
    /// Check every knob against its range ([`crate::limits`]) for a `dim`-variable problem;
    /// errors name the command-line flag.
    pub fn validate(&self, dim: usize) -> Result<(), InputError> {
        SENSITIVITY_SAMPLES.check_count("--samples", self.samples as u64)?;
        if !self.samples.is_power_of_two() {
            return Err(InputError::new(
                "--samples",
                self.samples,
                format!(
                    "must be a power of two (the Sobol net's stratification), e.g. {} or {}",
                    self.samples.next_power_of_two() / 2,
                    self.samples.next_power_of_two()
                ),
            ));
        }
        SENSITIVITY_SEED.check_count("--seed", u64::from(self.seed))?;
        SENSITIVITY_BOOTSTRAP.check_count("--bootstrap", self.bootstrap as u64)?;
        MORRIS_TRAJECTORIES.check_count("--trajectories", self.trajectories as u64)?;
        MORRIS_LEVELS.check_count("--levels", self.levels as u64)?;
        if self.levels % 2 != 0 {
            return Err(InputError::new(
                "--levels",
                self.levels,
                "must be even (a step of p/(2(p-1)) then lands on the grid)",
            ));
        }
        // Saltelli's A and B take 2d dimensions of sobol_burley's 256.
        if dim == 0 || 2 * dim > sobol_burley::NUM_DIMENSIONS as usize {
            return Err(InputError::new(
                "design",
                format!("{dim} variables"),
                "sensitivity needs 1 to 128 design variables",
            ));
        }
        Ok(())
    }

    /// Evaluations the analysis of a `dim`-variable problem takes.
    pub fn evaluations(&self, dim: usize) -> usize {
        match self.method {
            Method::Sobol => self.samples * (dim + 2),
            Method::Morris => self.trajectories * (dim + 1),
        }
    }
}

/// A failed evaluation: its point (unit cube) and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    pub u: Vec<f64>,
    pub reason: String,
}

/// Sobol indices with their intervals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolIndices {
    pub first_order_estimator: &'static str,
    pub total_estimator: &'static str,
    pub samples: usize,
    /// Rows used by the estimators (the samples less the rows with a failed evaluation).
    pub rows_used: usize,
    #[serde(rename = "S1")]
    pub s1: Vec<f64>,
    #[serde(rename = "S1_ci")]
    pub s1_ci: Vec<[f64; 2]>,
    #[serde(rename = "ST")]
    pub st: Vec<f64>,
    #[serde(rename = "ST_ci")]
    pub st_ci: Vec<[f64; 2]>,
    /// Σ S1 (≤ 1 up to sampling error; 1 − Σ S1 is the share of interactions).
    pub sum_s1: f64,
    /// Bootstrap replicates left out of the intervals (no variance among their rows).
    pub degenerate_replicates: usize,
}

/// Morris measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MorrisIndices {
    pub trajectories: usize,
    pub levels: usize,
    /// The step, as a fraction of each variable's range in the region.
    pub delta: f64,
    pub mu: Vec<f64>,
    pub mu_star: Vec<f64>,
    pub mu_star_ci: Vec<[f64; 2]>,
    pub sigma: Vec<f64>,
    /// Elementary effects per variable (the trajectories less those left out).
    pub effects: Vec<usize>,
}

/// The outcome of an analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    pub method: Method,
    pub evaluations: usize,
    pub failed_evaluations: usize,
    /// Sobol: rows left out; Morris: elementary effects left out.
    pub excluded: usize,
    /// The first [`LISTED_FAILURES`] failed points.
    pub failures: Vec<Failure>,
    /// Mean and variance of the objective over the sample (the A and B rows for Sobol, every
    /// successful point for Morris).
    pub mean: f64,
    pub variance: f64,
    pub confidence: f64,
    pub sobol: Option<SobolIndices>,
    pub morris: Option<MorrisIndices>,
}

/// Seeds of the sub-streams, from the one seed (the Sobol scramble takes it as is).
fn stream(seed: u32, k: u64) -> u64 {
    (u64::from(seed) << 8) ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// Evaluate `points` in parallel, in order (a non-finite value is a failure); Ctrl-C stops at
/// the next point.
pub fn evaluate<F>(
    points: &[Vec<f64>],
    f: &F,
    label: &str,
    progress: bool,
) -> Result<Vec<Result<f64, String>>, Error>
where
    F: Fn(&[f64]) -> Result<f64, String> + Sync,
{
    let bar = crate::progress::bar(points.len() as u64, label, "evaluations", progress);
    let out = points
        .par_iter()
        .map(|u| {
            crate::cancel::check(label, None)?;
            let r = match f(u) {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(v) => Err(format!("non-finite objective {v}")),
                Err(e) => Err(e),
            };
            bar.inc(1);
            Ok(r)
        })
        .collect::<Result<Vec<_>, Error>>();
    match &out {
        Ok(_) => bar.finish_and_clear(),
        Err(_) => bar.abandon(),
    }
    out
}

fn failures(points: &[Vec<f64>], values: &[Result<f64, String>]) -> (usize, Vec<Failure>) {
    let failed: Vec<Failure> = points
        .iter()
        .zip(values)
        .filter_map(|(u, v)| {
            v.as_ref().err().map(|r| Failure {
                u: u.clone(),
                reason: r.clone(),
            })
        })
        .collect();
    let n = failed.len();
    (n, failed.into_iter().take(LISTED_FAILURES).collect())
}

/// Rows of the Saltelli design per sample block (the unit a sharded analysis deals, [`Design::blocks`]):
/// 4 rows, 4 (d + 2) evaluations. Every `--samples` (a power of two, at least 4) is a whole number
/// of blocks, and the block of a row never depends on N, so keys stay canonical.
pub const SOBOL_BLOCK_ROWS: usize = 4;

/// Morris trajectories per sample block: one, d + 1 evaluations (a trajectory's elementary
/// effects need all its points, so it is never split).
pub const MORRIS_BLOCK_TRAJECTORIES: usize = 1;

/// The sample design of an analysis: every point of the unit cube in evaluation order (Sobol:
/// row by row, A_j, B_j, A_B^(1)_j, ..., A_B^(d)_j; Morris: trajectory by trajectory).
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub dim: usize,
    pub settings: Settings,
    pub points: Vec<Vec<f64>>,
    trajectories: Vec<sampling::Trajectory>,
}

/// A block of the design: its canonical key (`rows|0-3`, `trajectory|5`) and its points.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Block {
    pub key: String,
    pub points: std::ops::Range<usize>,
}

impl Design {
    /// The design of `settings` (validated here) for a `dim`-variable problem.
    pub fn new(dim: usize, settings: &Settings) -> Result<Design, InputError> {
        settings.validate(dim)?;
        Ok(match settings.method {
            Method::Sobol => Design {
                dim,
                settings: *settings,
                points: sampling::Saltelli::new(dim, settings.samples, settings.seed).points(),
                trajectories: vec![],
            },
            Method::Morris => {
                let trajectories = sampling::morris(
                    dim,
                    settings.trajectories,
                    settings.levels,
                    stream(settings.seed, 2),
                );
                Design {
                    dim,
                    settings: *settings,
                    points: trajectories
                        .iter()
                        .flat_map(|t| t.points.iter().cloned())
                        .collect(),
                    trajectories,
                }
            }
        })
    }

    /// The sample blocks, in design order: [`SOBOL_BLOCK_ROWS`] rows or
    /// [`MORRIS_BLOCK_TRAJECTORIES`] trajectories each, the last one possibly shorter.
    pub fn blocks(&self) -> Vec<Block> {
        let (units, size, per, name) = match self.settings.method {
            Method::Sobol => (
                self.settings.samples,
                SOBOL_BLOCK_ROWS,
                self.dim + 2,
                "rows",
            ),
            Method::Morris => (
                self.settings.trajectories,
                MORRIS_BLOCK_TRAJECTORIES,
                self.dim + 1,
                "trajectory",
            ),
        };
        (0..units)
            .step_by(size)
            .map(|a| {
                let b = (a + size).min(units);
                Block {
                    key: if b - a == 1 {
                        format!("{name}|{a}")
                    } else {
                        format!("{name}|{a}-{}", b - 1)
                    },
                    points: a * per..b * per,
                }
            })
            .collect()
    }
}

/// Sobol or Morris indices of `f` over `[0, 1)^dim` with `settings` (validated here). `label`
/// names the work in the progress bar (shown when `progress` and standard error is a terminal)
/// and in the message of a Ctrl-C.
pub fn analyse<F>(
    dim: usize,
    settings: &Settings,
    f: F,
    label: &str,
    progress: bool,
) -> Result<Analysis, Error>
where
    F: Fn(&[f64]) -> Result<f64, String> + Sync,
{
    let design = Design::new(dim, settings)?;
    let values = evaluate(&design.points, &f, label, progress)?;
    reduce(&design, &values)
}

/// The indices from the values of every point of `design` (in its order), however they were
/// computed (at once, or block by block in shards): sequential, so the same values give the
/// same bits.
pub fn reduce(design: &Design, values: &[Result<f64, String>]) -> Result<Analysis, Error> {
    assert_eq!(values.len(), design.points.len(), "one value per point");
    match design.settings.method {
        Method::Sobol => reduce_sobol(design, values),
        Method::Morris => reduce_morris(design, values),
    }
}

fn reduce_sobol(design: &Design, values: &[Result<f64, String>]) -> Result<Analysis, Error> {
    let (s, points) = (&design.settings, &design.points);
    let (failed, listed) = failures(points, values);
    let per = design.dim + 2;
    let mut v = sobol::Values {
        fa: vec![],
        fb: vec![],
        fab: vec![],
    };
    for row in values.chunks(per) {
        // Row j is kept whole or not at all: every estimator pairs its values.
        let ok: Option<Vec<f64>> = row.iter().map(|r| r.as_ref().ok().copied()).collect();
        if let Some(r) = ok {
            v.fa.push(r[0]);
            v.fb.push(r[1]);
            v.fab.push(r[2..].to_vec());
        }
    }
    let kept = v.fa.len();
    let needed = (s.samples / 2).max(2);
    if kept < needed {
        let first = listed.first().cloned().unwrap_or(Failure {
            u: vec![],
            reason: String::new(),
        });
        return Err(Error::Sensitivity(SensitivityError::TooManyFailures {
            failed,
            evaluations: points.len(),
            kept,
            needed,
            unit: "rows",
            point: first.u,
            reason: first.reason,
        }));
    }
    let rows: Vec<usize> = (0..kept).collect();
    let e = sobol::estimate(&v, &rows).ok_or_else(|| {
        Error::Sensitivity(SensitivityError::NoVariance {
            evaluations: points.len(),
            mean: v.fa.first().copied().unwrap_or(f64::NAN),
        })
    })?;
    let (s1_ci, st_ci, degenerate) =
        sobol::bootstrap(&v, s.bootstrap, stream(s.seed, 1), CONFIDENCE);
    Ok(Analysis {
        method: Method::Sobol,
        evaluations: points.len(),
        failed_evaluations: failed,
        excluded: s.samples - kept,
        failures: listed,
        mean: e.mean,
        variance: e.variance,
        confidence: CONFIDENCE,
        sobol: Some(SobolIndices {
            first_order_estimator: FIRST_ORDER_ESTIMATOR,
            total_estimator: TOTAL_ESTIMATOR,
            samples: s.samples,
            rows_used: kept,
            sum_s1: e.s1.iter().sum(),
            s1: e.s1,
            s1_ci,
            st: e.st,
            st_ci,
            degenerate_replicates: degenerate,
        }),
        morris: None,
    })
}

fn reduce_morris(design: &Design, values: &[Result<f64, String>]) -> Result<Analysis, Error> {
    let (s, points, dim) = (&design.settings, &design.points, design.dim);
    let trajectories = &design.trajectories;
    let (failed, listed) = failures(points, values);
    let by_trajectory: Vec<Vec<Option<f64>>> = values
        .chunks(dim + 1)
        .map(|c| c.iter().map(|r| r.as_ref().ok().copied()).collect())
        .collect();
    let ee = morris::elementary_effects(trajectories, &by_trajectory);
    let fewest = ee.iter().map(Vec::len).min().unwrap_or(0);
    if fewest < 2 {
        let first = listed.first().cloned().unwrap_or(Failure {
            u: vec![],
            reason: String::new(),
        });
        return Err(Error::Sensitivity(SensitivityError::TooManyFailures {
            failed,
            evaluations: points.len(),
            kept: fewest,
            needed: 2,
            unit: "elementary effects of a variable",
            point: first.u,
            reason: first.reason,
        }));
    }
    let ok: Vec<f64> = values
        .iter()
        .filter_map(|r| r.as_ref().ok().copied())
        .collect();
    let mean = ok.iter().sum::<f64>() / ok.len() as f64;
    let variance = ok.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / ok.len() as f64;
    let m = morris::measures(&ee, s.bootstrap, stream(s.seed, 3), CONFIDENCE);
    Ok(Analysis {
        method: Method::Morris,
        evaluations: points.len(),
        failed_evaluations: failed,
        excluded: s.trajectories * dim - ee.iter().map(Vec::len).sum::<usize>(),
        failures: listed,
        mean,
        variance,
        confidence: CONFIDENCE,
        sobol: None,
        morris: Some(MorrisIndices {
            trajectories: s.trajectories,
            levels: s.levels,
            delta: sampling::morris_delta(s.levels),
            mu: m.mu,
            mu_star: m.mu_star,
            mu_star_ci: m.mu_star_ci,
            sigma: m.sigma,
            effects: m.effects,
        }),
    })
}

/// Mark the indices of the variables `pinned` undefined (NaN, written `null` in JSON): their
/// projected values never changed ([`problem::PINNED_SPREAD`]), so whatever the estimators give
/// for them is noise. Σ S1 is over the other variables.
pub fn undefine(a: &mut Analysis, pinned: &[usize]) {
    if pinned.is_empty() {
        return;
    }
    let nan = f64::NAN;
    if let Some(so) = &mut a.sobol {
        for &i in pinned {
            so.s1[i] = nan;
            so.st[i] = nan;
            so.s1_ci[i] = [nan, nan];
            so.st_ci[i] = [nan, nan];
        }
        so.sum_s1 = so.s1.iter().filter(|v| !v.is_nan()).sum();
    }
    if let Some(m) = &mut a.morris {
        for &i in pinned {
            m.mu[i] = nan;
            m.mu_star[i] = nan;
            m.mu_star_ci[i] = [nan, nan];
            m.sigma[i] = nan;
        }
    }
}

/// A whole number for a count flag (`--samples 64`) checked against `limit`: one-line errors
/// naming the flag, the value and the range.
pub fn parse_count(
    flag: &str,
    text: &str,
    limit: &crate::limits::Limit,
) -> Result<u64, InputError> {
    let t = text.trim();
    match t.parse::<u64>() {
        Ok(n) => limit.check_count(flag, n).map(|n| n as u64),
        Err(_) => match t.parse::<f64>() {
            Ok(v) if v.is_finite() && v.fract() == 0.0 && v >= 0.0 => {
                limit.check_count(flag, v as u64).map(|n| n as u64)
            }
            Ok(v) if v.is_finite() => {
                limit.check(flag, v)?;
                Err(InputError::new(
                    flag,
                    t,
                    format!("not a whole number: {}", limit.expected()),
                ))
            }
            _ => Err(InputError::new(
                flag,
                t,
                format!("not a whole number: {}", limit.expected()),
            )),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cover_the_design_once_in_order_with_canonical_keys() {
        for (settings, dim, first, last) in [
            (
                Settings {
                    samples: 16,
                    ..Default::default()
                },
                3,
                "rows|0-3",
                "rows|12-15",
            ),
            (
                Settings {
                    method: Method::Morris,
                    trajectories: 5,
                    ..Default::default()
                },
                2,
                "trajectory|0",
                "trajectory|4",
            ),
        ] {
            let d = Design::new(dim, &settings).unwrap();
            let b = d.blocks();
            assert_eq!(b.first().unwrap().key, first);
            assert_eq!(b.last().unwrap().key, last);
            let mut next = 0;
            for blk in &b {
                assert_eq!(blk.points.start, next);
                next = blk.points.end;
            }
            assert_eq!(next, d.points.len());
            // A row's block does not depend on N: the first blocks of N = 32 are N = 16's.
            let mut more = settings;
            more.samples *= 2;
            more.trajectories *= 2;
            let d2 = Design::new(dim, &more).unwrap();
            for (x, y) in b.iter().zip(d2.blocks()) {
                assert_eq!(x.key, y.key);
                if settings.method == Method::Sobol {
                    assert_eq!(d.points[x.points.clone()], d2.points[y.points.clone()]);
                }
            }
        }
    }

    #[test]
    fn reducing_joined_blocks_is_the_whole_analysis() {
        let f = |u: &[f64]| Ok(u[0] + 2.0 * u[1] * u[1] + u[0] * u[2]);
        let s = Settings {
            samples: 32,
            bootstrap: 200,
            ..Default::default()
        };
        let whole = analyse(3, &s, f, "test", false).unwrap();
        let d = Design::new(3, &s).unwrap();
        let mut values = vec![];
        for b in d.blocks().iter().rev() {
            let v = evaluate(&d.points[b.points.clone()], &f, "test", false).unwrap();
            values.splice(0..0, v);
        }
        assert_eq!(reduce(&d, &values).unwrap(), whole);
    }
}
