//! Parameter intervals of the named model: a cluster bootstrap (each speed's runs
//! resampled with replacement, γRMS rows and traces alike) refitted from the best point by two
//! Gauss–Newton steps on the Jacobian there (one model evaluation per resample), inflated by
//! √(χ²/ν) where the fit is worse than the noise; never narrower than the Fisher-information
//! σ of the noise model.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::Serialize;

use super::calibrate::{fitted_params, on_limit, Calibration};
use super::data::{Data, Term};
use super::local::{jacobian, moved, residuals, step};
use crate::error::SimError;

/// The factor every σ is widened by, so that the 90 % interval value ± 1.645 σ covers the
/// truth 90 % of the time on sets drawn from the prior (docs/guide/discrepancy.md#confidence):
/// the 90th percentile of |value − truth| / σ over the named effects' parameters of seed 1's
/// sets, divided by 1.645 (`tirelab discrepancy-calibration --seed 1 --sets 200 --fit`: 1.5586
/// over 233 parameters; checked on seed 2 by tests/discrepancy_confidence.rs). The bootstrap
/// and Fisher σ see the scatter of the runs; they do not see what the prior adds beyond it
/// (speed jitter the second pass leaves, low-frequency sensor noise, a sparse grid), and the
/// fits' bias under them.
pub const SIGMA_SCALE: f64 = 1.559;

/// One reported parameter: value, σ and the 95 % interval value ± 1.96 σ.
#[derive(Debug, Clone, Serialize)]
pub struct ParamValue {
    pub name: String,
    pub value: f64,
    pub sigma: f64,
    pub lo: f64,
    pub hi: f64,
    /// The fitted value sits on a limit of the box it was fitted in: the calibration box, or
    /// (when `widened`) the parameter's plausible range. The value is then a bound, not an
    /// estimate, and the interval is one-sided at best.
    pub on_bound: bool,
    /// The fit stopped on the calibration box's edge and was refitted in the plausible range.
    pub widened: bool,
}

impl ParamValue {
    pub(crate) fn point(name: &str, value: f64) -> ParamValue {
        ParamValue {
            name: name.to_string(),
            value,
            sigma: f64::NAN,
            lo: f64::NAN,
            hi: f64::NAN,
            on_bound: false,
            widened: false,
        }
    }
}

/// A bootstrap resample's weights: per speed, its γRMS rows drawn with replacement as many
/// times as there are, and its traces likewise; each term weighs the count of its run.
pub(crate) fn resample(data: &Data, terms: &[(Term, f64)], seed: u64) -> DVector<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut row_w = vec![0.0; data.rows.len()];
    let mut trace_w = vec![0.0; data.traces.len()];
    for i in 0..data.speeds.len() {
        let rows: Vec<usize> = (0..data.rows.len())
            .filter(|&r| data.rows[r].0 == i)
            .collect();
        for _ in 0..rows.len() {
            row_w[rows[rng.random_range(0..rows.len())]] += 1.0;
        }
        let traces: Vec<usize> = (0..data.traces.len())
            .filter(|&t| data.traces[t].0 == i)
            .collect();
        for _ in 0..traces.len() {
            trace_w[traces[rng.random_range(0..traces.len())]] += 1.0;
        }
    }
    DVector::from_iterator(
        terms.len(),
        terms.iter().map(|(t, _)| match t {
            Term::Row(r) => row_w[*r],
            Term::Trace(t) => trace_w[*t],
        }),
    )
}

/// The seed of resample `b` of a stream: independent of the thread that draws it.
pub(crate) fn resample_seed(seed: u64, stream: u64, b: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add(stream.wrapping_mul(1_000_003))
        .wrapping_add(b as u64)
}

/// The intervals of every parameter of `cal` at its fit `x`, and the Jacobian there (for the
/// identifiability check).
pub(crate) struct Intervals {
    /// (effect, parameter) in `cal.names` order.
    pub(crate) params: Vec<(String, ParamValue)>,
    pub(crate) jacobian: DMatrix<f64>,
    /// √(χ²/ν) when above 1, else 1.
    pub(crate) inflation: f64,
}

/// Bootstrap intervals of `cal`'s parameters at `x` from `resamples` seeded resamples.
pub(crate) fn intervals(
    cal: &Calibration,
    x: &[f64],
    seed: u64,
    resamples: usize,
) -> Result<Intervals, SimError> {
    let r0 = residuals(cal, x)?;
    let j = jacobian(cal, x, &r0)?;
    let k = x.len();
    let n = r0.len();
    let chi2: f64 = r0.iter().map(|t| t.1 * t.1).sum();
    let nu = n.saturating_sub(k).max(1) as f64;
    let inflation = (chi2 / nu).max(1.0).sqrt();
    let rv = DVector::from_iterator(n, r0.iter().map(|t| t.1));
    // The Fisher-information σ of the noise model: (JᵀJ)⁻¹ (pseudo-inverse if singular).
    let fisher = (j.transpose() * &j).pseudo_inverse(1e-12).ok();
    let draws: Vec<Vec<f64>> = (0..resamples)
        .into_par_iter()
        .with_max_len(1)
        .map(|b| {
            let w = resample(cal.data, &r0, resample_seed(seed, 1, b));
            let Some(d1) = step(&j, &rv, &w, 0.0) else {
                return Ok(x.to_vec());
            };
            let x1 = moved(cal, x, &d1);
            let r1 = residuals(cal, &x1)?;
            let r1v = DVector::from_iterator(n, r1.iter().map(|t| t.1));
            Ok(match step(&j, &r1v, &w, 0.0) {
                Some(d2) => moved(cal, &x1, &d2),
                None => x1,
            })
        })
        .collect::<Result<_, SimError>>()?;
    // With m runs per speed the bootstrap variance of a mean is (m − 1)/m of the sample's.
    let per_speed = cal.data.rows.len() as f64 / cal.data.speeds.len().max(1) as f64;
    let small = if per_speed > 1.0 {
        (per_speed / (per_speed - 1.0)).sqrt()
    } else {
        1.0
    };
    let bounds = cal.bounds();
    let mut out = vec![];
    let mut c = 0;
    for name in &cal.names {
        for p in fitted_params(name, cal.flexible) {
            let m = draws.iter().map(|d| d[c]).sum::<f64>() / draws.len().max(1) as f64;
            let var = draws.iter().map(|d| (d[c] - m).powi(2)).sum::<f64>()
                / (draws.len().max(2) - 1) as f64;
            let sigma_boot = var.sqrt() * small;
            let sigma_fisher = fisher
                .as_ref()
                .map_or(f64::INFINITY, |f| f[(c, c)].max(0.0).sqrt());
            let sigma_x = sigma_boot.max(sigma_fisher) * inflation * SIGMA_SCALE;
            let span = p.hi - p.lo;
            let value = p.lo + x[c] * span;
            let sigma = sigma_x * span;
            out.push((
                name.to_string(),
                ParamValue {
                    name: p.name.to_string(),
                    value,
                    sigma,
                    lo: value - 1.96 * sigma,
                    hi: value + 1.96 * sigma,
                    on_bound: on_limit(x[c], bounds[c]),
                    widened: cal.wide,
                },
            ));
            c += 1;
        }
    }
    Ok(Intervals {
        params: out,
        jacobian: j,
        inflation,
    })
}
