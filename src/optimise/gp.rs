//! The Gaussian process (kriging) model shared by the surrogate and ParEGO: a Matérn-5/2
//! kernel with one length scale per dimension, fitted by maximising the log marginal likelihood
//! (coordinate search in log space), a Cholesky solve, expected improvement and the probability
//! of feasibility.

use nalgebra::{DMatrix, DVector};

/// A fitted Gaussian process on standardised outputs.
pub struct Gp {
    /// The inputs divided by the length scales, row after row (n × d): the kernel then needs
    /// no division, and a prediction walks one contiguous block.
    xs: Vec<f64>,
    alpha: DVector<f64>,
    /// The Cholesky factor's lower triangle packed row after row (row i: L[i][0..=i]): a
    /// prediction's forward substitution is then one contiguous dot product per row, where
    /// nalgebra's generic column sweep was 40 % of the surrogate's own instructions.
    rows: Vec<f64>,
    pub(super) ls: Vec<f64>,
    mean: f64,
    scale: f64,
}

/// The Matérn-5/2 kernel of two points already divided by the length scales.
fn matern52_scaled(a: &[f64], b: &[f64]) -> f64 {
    let r2: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let r = (5.0 * r2).sqrt();
    (1.0 + r + 5.0 / 3.0 * r2) * (-r).exp()
}

fn scaled(p: &[f64], ls: &[f64]) -> Vec<f64> {
    p.iter().zip(ls).map(|(v, l)| v / l).collect()
}

const NUGGET: f64 = 1e-6;

/// The isotropic length scales a likelihood search starts from (inputs normalised to [0, 1]).
const ISOTROPIC: [f64; 5] = [0.1, 0.2, 0.35, 0.6, 1.0];

impl Gp {
    /// Fit with given length scales; `None` if the kernel matrix is not positive definite.
    pub(super) fn fit(x: &[Vec<f64>], y: &[f64], ls: &[f64]) -> Option<(Gp, f64)> {
        let n = x.len();
        let mean = y.iter().sum::<f64>() / n as f64;
        let var = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        let scale = var.sqrt().max(1e-12);
        let ys = DVector::from_iterator(n, y.iter().map(|v| (v - mean) / scale));
        let d = ls.len();
        let xs: Vec<f64> = x.iter().flat_map(|p| scaled(p, ls)).collect();
        let row = |i: usize| &xs[i * d..(i + 1) * d];
        let k = DMatrix::from_fn(n, n, |i, j| {
            matern52_scaled(row(i), row(j)) + if i == j { NUGGET } else { 0.0 }
        });
        let chol = k.cholesky()?;
        let alpha = chol.solve(&ys);
        let l = chol.l_dirty();
        let logdet: f64 = (0..n).map(|i| l[(i, i)].ln()).sum::<f64>() * 2.0;
        let rows: Vec<f64> = (0..n)
            .flat_map(|i| (0..=i).map(move |j| l[(i, j)]))
            .collect();
        let lml = -0.5 * ys.dot(&alpha) - 0.5 * logdet;
        Some((
            Gp {
                xs,
                alpha,
                rows,
                ls: ls.to_vec(),
                mean,
                scale,
            },
            lml,
        ))
    }

    /// Fit, choosing the length scales by maximum marginal likelihood.
    pub fn fit_ml(x: &[Vec<f64>], y: &[f64], start: Option<&[f64]>) -> Option<Gp> {
        let d = x[0].len();
        let mut best: Option<(Gp, f64)> = None;
        let consider = |ls: Vec<f64>, best: &mut Option<(Gp, f64)>| {
            if let Some((g, l)) = Gp::fit(x, y, &ls) {
                if best.as_ref().is_none_or(|b| l > b.1) {
                    *best = Some((g, l));
                }
            }
        };
        match start {
            Some(s) => consider(s.to_vec(), &mut best),
            None => {
                for l in ISOTROPIC {
                    consider(vec![l; d], &mut best);
                }
            }
        }
        Gp::search(x, y, best)
    }

    /// [`Gp::fit_ml`] from the isotropic starts *and* `warm` (the last fit's length scales): a
    /// warm start alone can stay in a poorer optimum of the likelihood than the fresh starts
    /// find, and the reverse.
    pub fn refit(x: &[Vec<f64>], y: &[f64], warm: &[f64]) -> Option<Gp> {
        let d = x[0].len();
        let mut best: Option<(Gp, f64)> = None;
        for ls in std::iter::once(warm.to_vec()).chain(ISOTROPIC.iter().map(|&l| vec![l; d])) {
            if let Some((g, l)) = Gp::fit(x, y, &ls) {
                if best.as_ref().is_none_or(|b| l > b.1) {
                    best = Some((g, l));
                }
            }
        }
        Gp::search(x, y, best)
    }

    /// Coordinate search in log length scale from `best` (a fit and its log likelihood).
    fn search(x: &[Vec<f64>], y: &[f64], mut best: Option<(Gp, f64)>) -> Option<Gp> {
        let d = x[0].len();
        let consider = |ls: Vec<f64>, best: &mut Option<(Gp, f64)>| {
            if let Some((g, l)) = Gp::fit(x, y, &ls) {
                if best.as_ref().is_none_or(|b| l > b.1) {
                    *best = Some((g, l));
                }
            }
        };
        // Coordinate search in log length scale.
        for step in [2.0f64, 1.4] {
            for k in 0..d {
                let cur = best.as_ref()?.0.ls.clone();
                for f in [step, 1.0 / step] {
                    let mut ls = cur.clone();
                    ls[k] = (ls[k] * f).clamp(0.02, 5.0);
                    consider(ls, &mut best);
                }
            }
        }
        best.map(|b| b.0)
    }

    /// The kernel vector k(X, p) and the posterior mean (original units): O(n).
    fn kernel_and_mean(&self, p: &[f64]) -> (Vec<f64>, f64) {
        let q = scaled(p, &self.ls);
        let d = q.len();
        let k: Vec<f64> = self
            .xs
            .chunks_exact(d)
            .map(|xi| matern52_scaled(xi, &q))
            .collect();
        let mu = dot(&k, self.alpha.as_slice());
        (k, self.mean + self.scale * mu)
    }

    /// Posterior mean and standard deviation (original units).
    pub fn predict(&self, p: &[f64]) -> (f64, f64) {
        let (v, mu) = self.kernel_and_mean(p);
        (mu, self.sd(v))
    }

    /// The posterior standard deviation from the kernel vector (consumed: v ← L⁻¹ k by forward
    /// substitution, in place).
    fn sd(&self, mut v: Vec<f64>) -> f64 {
        let mut start = 0;
        for i in 0..v.len() {
            let row = &self.rows[start..start + i + 1];
            v[i] = (v[i] - dot(&row[..i], &v[..i])) / row[i];
            start += i + 1;
        }
        let var = (1.0 + NUGGET - dot(&v, &v)).max(1e-12);
        self.scale * var.sqrt()
    }

    /// The expected improvement below `best` at `p`, or `None` when it is certainly at most
    /// `floor`. The bound costs O(n) where the exact value costs O(n²): kᵀK⁻¹k ≥ k_i²/K_ii for
    /// every i (Cauchy–Schwarz in the K⁻¹ inner product), so σ² ≤ 1 + ν − max k_i²/(1 + ν),
    /// and EI grows with σ. Most candidates of a search fall below the best one's EI.
    pub fn expected_improvement_above(&self, p: &[f64], best: f64, floor: f64) -> Option<f64> {
        let (k, mu) = self.kernel_and_mean(p);
        let kmax = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let bound = self.scale
            * (1.0 + NUGGET - kmax * kmax / (1.0 + NUGGET))
                .max(1e-12)
                .sqrt();
        // A margin for the erfc approximation's 1e-7 (EI's monotonicity in σ is exact only
        // for the exact normal CDF).
        if expected_improvement(mu, bound, best) * (1.0 + 1e-6) + 1e-300 < floor {
            return None;
        }
        Some(expected_improvement(mu, self.sd(k), best))
    }
}

/// A dot product with four partial sums (the loop vectorises; the order is fixed, so the
/// result is the same on every run).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (s[0] + s[1]) + (s[2] + s[3]) + tail
}

fn norm_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

fn norm_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Complementary error function (Numerical Recipes' erfcc, relative error < 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Expected improvement below `best` (minimisation).
pub fn expected_improvement(mu: f64, sd: f64, best: f64) -> f64 {
    if sd <= 0.0 {
        return (best - mu).max(0.0);
    }
    let z = (best - mu) / sd;
    (best - mu) * norm_cdf(z) + sd * norm_pdf(z)
}

/// Probability that every modelled margin is ≥ 0 (independent GPs).
pub fn probability_of_feasibility(models: &[Gp], p: &[f64]) -> f64 {
    models
        .iter()
        .map(|g| {
            let (mu, sd) = g.predict(p);
            norm_cdf(mu / sd.max(1e-12))
        })
        .product()
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gp_interpolates_and_ei_is_sane() {
        let x: Vec<Vec<f64>> = (0..12).map(|i| vec![i as f64 / 11.0]).collect();
        let y: Vec<f64> = x.iter().map(|p| (6.0 * p[0]).sin()).collect();
        let gp = Gp::fit_ml(&x, &y, None).unwrap();
        for (p, v) in x.iter().zip(&y) {
            let (mu, sd) = gp.predict(p);
            assert!((mu - v).abs() < 1e-2 && sd < 0.05, "{mu} {v} {sd}");
        }
        let (mu, _) = gp.predict(&[0.5 / 11.0]);
        assert!((mu - (6.0f64 * 0.5 / 11.0).sin()).abs() < 0.05);
        assert!((norm_cdf(0.0) - 0.5).abs() < 1e-7 && (norm_cdf(1.96) - 0.975).abs() < 1e-4);
        assert!(
            expected_improvement(0.0, 1.0, 0.0) > 0.39
                && expected_improvement(0.0, 1.0, 0.0) < 0.40
        );
    }
}
