//! Local least-squares machinery on a calibration's normalised box: the residual vector, its
//! forward-difference Jacobian, a Levenberg–Marquardt polish from a given point (the joint
//! refits of the forward selection and the backward check start from the fitted values) and
//! the weighted Gauss–Newton step the bootstrap and the inclusion probabilities use.

use nalgebra::{DMatrix, DVector};

use super::calibrate::Calibration;
use super::data::Term;
use crate::error::SimError;

/// Forward-difference step in the normalised box: large enough that the simulator's
/// discretisation does not dominate the difference, small against the box.
const H: f64 = 0.01;

/// The residuals of `cal` at `x` over the terms it fits (the fitted speeds, or all speeds),
/// with the run each comes from.
pub(crate) fn residuals(cal: &Calibration, x: &[f64]) -> Result<Vec<(Term, f64)>, SimError> {
    let (_, _, pred) = cal.chi2_at(x)?;
    let mut r = cal.data.residuals(&pred, true);
    if !cal.fit_only {
        r.extend(cal.data.residuals(&pred, false));
    }
    Ok(r)
}

fn values(r: &[(Term, f64)]) -> DVector<f64> {
    DVector::from_iterator(r.len(), r.iter().map(|t| t.1))
}

/// The Jacobian of the residuals at `x` (rows: terms, columns: parameters), by forward
/// differences (backward at the upper limit of the calibration's box): one model evaluation
/// per parameter.
pub(crate) fn jacobian(
    cal: &Calibration,
    x: &[f64],
    r0: &[(Term, f64)],
) -> Result<DMatrix<f64>, SimError> {
    let k = x.len();
    let mut j = DMatrix::zeros(r0.len(), k);
    let bounds = cal.bounds();
    for c in 0..k {
        let mut xp = x.to_vec();
        let h = if x[c] + H <= bounds[c].1 { H } else { -H };
        xp[c] += h;
        let rp = residuals(cal, &xp)?;
        for (t, (a, b)) in rp.iter().zip(r0).enumerate() {
            j[(t, c)] = (a.1 - b.1) / h;
        }
    }
    Ok(j)
}

/// A polished fit.
pub(crate) struct Polished {
    pub(crate) x: Vec<f64>,
    pub(crate) chi2: f64,
    pub(crate) evaluations: usize,
}

/// The weighted Gauss–Newton step from residuals `r` with Jacobian `j` and per-term weights
/// `w` (a bootstrap resample's counts; all ones for the data themselves), damped by `lambda`
/// (Marquardt's scaling by the diagonal). `None` when the system is singular.
pub(crate) fn step(
    j: &DMatrix<f64>,
    r: &DVector<f64>,
    w: &DVector<f64>,
    lambda: f64,
) -> Option<DVector<f64>> {
    let jw = DMatrix::from_fn(j.nrows(), j.ncols(), |a, b| j[(a, b)] * w[a]);
    let mut a = jw.transpose() * j;
    let g = jw.transpose() * r;
    for d in 0..a.nrows() {
        a[(d, d)] += lambda * a[(d, d)] + 1e-12;
    }
    a.cholesky().map(|c| -c.solve(&g))
}

/// The step `x + d`, clamped into the calibration's box.
pub(crate) fn moved(cal: &Calibration, x: &[f64], d: &DVector<f64>) -> Vec<f64> {
    let raw: Vec<f64> = x.iter().zip(d.iter()).map(|(a, b)| a + b).collect();
    cal.clamp(&raw)
}

/// Levenberg–Marquardt from `x0` within the box, at most `iterations` Jacobians; stops when an
/// iteration improves χ² by less than 0.01 (far below the Δχ² = 1 of one standard deviation).
pub(crate) fn polish(
    cal: &Calibration,
    x0: &[f64],
    iterations: usize,
) -> Result<Polished, SimError> {
    let mut x = x0.to_vec();
    let mut r = residuals(cal, &x)?;
    let mut chi2: f64 = r.iter().map(|t| t.1 * t.1).sum();
    let mut evaluations = 1;
    let ones = DVector::from_element(r.len(), 1.0);
    let mut lambda = 1e-2;
    for _ in 0..iterations {
        let j = jacobian(cal, &x, &r)?;
        evaluations += x.len();
        let rv = values(&r);
        let mut improved = None;
        for _ in 0..4 {
            let Some(d) = step(&j, &rv, &ones, lambda) else {
                lambda *= 10.0;
                continue;
            };
            let xn = moved(cal, &x, &d);
            let rn = residuals(cal, &xn)?;
            evaluations += 1;
            let cn: f64 = rn.iter().map(|t| t.1 * t.1).sum();
            if cn < chi2 {
                improved = Some((xn, rn, cn));
                lambda = (lambda / 3.0).max(1e-6);
                break;
            }
            lambda *= 10.0;
        }
        let Some((xn, rn, cn)) = improved else {
            break;
        };
        let gain = chi2 - cn;
        (x, r, chi2) = (xn, rn, cn);
        if gain < 0.01 {
            break;
        }
    }
    Ok(Polished {
        x,
        chi2,
        evaluations,
    })
}
