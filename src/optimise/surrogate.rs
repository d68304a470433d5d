//! Surrogate optimisation: a Gaussian-process (kriging) model of the objective with expected
//! improvement, batch proposals by the kriging believer (each proposal is added to the model at
//! its predicted mean before the next is chosen), so a batch keeps both cores busy.
//!
//! Black-box constraints [issue 9]: one GP per constraint on its relative margin (≥ 0 is
//! feasible), and the acquisition is EI × the probability of feasibility Π Φ(μ_i/σ_i), with EI
//! measured from the best *feasible* objective; before any feasible point, the probability of
//! feasibility alone. Only constraints that some evaluation violated are modelled: the others
//! (those the projection guarantees) have probability one, and fitting them cost 20× the
//! surrogate's time on the 8-variable study.
//!
//! Written on nalgebra rather than egobox: egobox brings ~150 crates and minutes of build time,
//! and the model needed here is small (≤ a few hundred points, ≤ 8 dimensions): a Matérn-5/2
//! kernel with one length scale per dimension, fitted by maximising the log marginal likelihood
//! (coordinate search in log space), a Cholesky solve, and EI maximised over random and local
//! candidates.
//!
//! Why it lost to Nelder–Mead and CMA-ES before [issue 10], measured on
//! `studies/optimiser-benchmark.toml` (5 seeds, median best after 50 / 100 evaluations):
//! 1. the model lived on the *projected* points while EI was maximised over *proposals*: the
//!    chosen proposals lay 0.3–0.4 (normalised) outside the feasible set, so the point that was
//!    simulated was not the one EI had scored. Modelling f(P(x)) + λ d(x) at the proposal x:
//!    1.548 / 1.310 → 1.193 / 0.910;
//! 2. the optimum sits on the box (c2 at its floor, damping at its top) and on two active
//!    constraints, where uniform candidates never land and the model must resolve 1 %: the log
//!    of the objective, candidates on the box faces and a shrinking local polish of the EI
//!    maximiser: → 0.960 / 0.875.
//!
//! Tried and not kept (no better on the same seeds): a TuRBO-style trust region (1.000 /
//! 0.888), a smaller initial design (1.281 / 0.885), λ = 0.3 or 3 in the model, no penalty
//! (1.201 / 0.965), a greedy (minimum-mean) second point per batch (1.069 / 0.872); with the
//! faster model below, on seeds 1–5 and 6–10: a greedy second point in the later half of the
//! budget (1.073 / 0.917, 1.194 / 0.902) and the projected designs of the 10 best evaluations
//! as observations at their exact cost (1.441 / 1.126, 1.440 / 1.184). Where it still loses at
//! 100 (seeds 1–5: 0.886 against CMA-ES 0.867) is the penalty: every proposal it can score lies
//! on or outside the curved boundary, and λ d(x) costs as much as the last 3 % of objective.
//!
//! Its own time [issue 10 §5], in instructions on the benchmark's 100-evaluation run: 99 M per
//! batch of two before, 43 M now, against 47 M per simulation (with its projection). The length
//! scales are searched every [`REFIT`] batches only, and the EI search skips candidates whose
//! O(n) bound on EI is below the best so far ([`Gp::expected_improvement_above`]).

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::random::latin_hypercube;
use super::{Driver, Optimiser, Stop, FAILED_COST};

pub struct Surrogate {
    dim: usize,
    batch: usize,
}

impl Surrogate {
    pub fn new(dim: usize, batch: usize) -> Self {
        Surrogate {
            dim,
            batch: batch.max(1),
        }
    }
}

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

/// A GP per constraint that some observation violated; a failed simulation counts as the worst
/// margin observed.
pub(super) fn constraint_models(
    entries: &[super::JournalEntry],
    refit: bool,
    ls: &mut Vec<(String, Vec<f64>)>,
) -> Vec<Gp> {
    let mut names: Vec<String> = vec![];
    for e in entries {
        for c in e.constraints.iter().flatten() {
            if c.violated() && !names.contains(&c.name) {
                names.push(c.name.clone());
            }
        }
    }
    let mut out = vec![];
    for name in names {
        let margins: Vec<Option<f64>> = entries
            .iter()
            .map(|e| {
                e.constraints
                    .iter()
                    .flatten()
                    .find(|c| c.name == name)
                    .map(|c| c.margin.clamp(-10.0, 10.0))
            })
            .collect();
        let worst = margins
            .iter()
            .flatten()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        let x: Vec<Vec<f64>> = entries.iter().map(site).collect();
        let y: Vec<f64> = margins.iter().map(|m| m.unwrap_or(worst)).collect();
        let prev = ls.iter().find(|(n, _)| *n == name).map(|(_, l)| l.clone());
        let gp = match (&prev, refit) {
            (Some(l), false) => Gp::fit(&x, &y, l).map(|g| g.0),
            _ => None,
        }
        .or_else(|| Gp::fit_ml(&x, &y, None));
        if let Some(g) = gp {
            match ls.iter_mut().find(|(n, _)| *n == name) {
                Some(slot) => slot.1 = g.ls.clone(),
                None => ls.push((name, g.ls.clone())),
            }
            out.push(g);
        }
    }
    out
}

/// Where the model places an evaluation: at the point the optimiser proposed. The driver
/// projects every proposal onto the feasible set, and the acquisition is maximised over
/// proposals; a model over the projected points would score a candidate at a place other than
/// the one that gets simulated (on the optimiser benchmark the EI maximisers lay 0.3–0.4
/// (normalised) outside the feasible set, and their projections landed elsewhere). The
/// objective seen from the proposal, f(P(x)) + λ d(x), is what the other optimisers see too.
pub(super) fn site(e: &super::JournalEntry) -> Vec<f64> {
    e.proposed.clone()
}

/// The value the model learns for an evaluation at its [`site`]: the log of the objective plus
/// the projection penalty, ln(f(P(x)) + λ d(x)). The log (every objective here is a positive
/// acceleration) evens out the scale between the 3–4 m/s² of the box's corners and the ~0.9
/// near the optimum, where the search has to resolve differences of 1 %.
fn seen(e: &super::JournalEntry) -> Option<f64> {
    e.objective.map(|o| {
        (o + super::PROJECTION_PENALTY * e.projection_distance)
            .max(1e-9)
            .ln()
    })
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

/// A batch of `n` proposals by expected improvement below `best` (× the probability of
/// feasibility of `cons`; before any feasible point, that probability alone), with the kriging
/// believer: each proposal joins `x`, `y` at the model's mean before the next is chosen. The
/// acquisition is maximised over random candidates, candidates on the box faces (around
/// `centre`, the incumbent, and snapped random ones), perturbations of the 5 best points, and
/// then polished by shrinking steps. `key(i)`: the rank of observation `i` (Deb's rules,
/// [`super::feasibility::rank`]); `None` for a believer point (ranked by its `y`). Shared by
/// the surrogate and ParEGO.
#[allow(clippy::too_many_arguments)]
pub(super) fn believer_batch(
    x: &mut Vec<Vec<f64>>,
    y: &mut Vec<f64>,
    key: &dyn Fn(usize) -> Option<(u8, f64)>,
    best: f64,
    cons: &[Gp],
    mut gp: Gp,
    n: usize,
    centre: Option<&[f64]>,
    rng: &mut Xoshiro256PlusPlus,
) -> Vec<Vec<f64>> {
    let d = x[0].len();
    let mut batch = vec![];
    for _ in 0..n {
        // Candidates: random points and perturbations of the best points.
        let mut cands: Vec<Vec<f64>> = (0..1000)
            .map(|_| (0..d).map(|_| rng.random::<f64>()).collect())
            .collect();
        // Design optima often lie on the box (the damping the maker can build, the
        // curvature the box allows): candidates with coordinates on its faces — the
        // incumbent with one coordinate at either face, and random candidates with each
        // coordinate snapped to a random face with probability 1/d.
        if let Some(c) = centre {
            for k in 0..d {
                for face in [0.0, 1.0] {
                    let mut p = c.to_vec();
                    p[k] = face;
                    cands.push(p);
                }
            }
        }
        for i in 0..200 {
            let mut p = cands[i].clone();
            for v in p.iter_mut() {
                if rng.random::<f64>() < 1.0 / d as f64 {
                    *v = if rng.random::<bool>() { 1.0 } else { 0.0 };
                }
            }
            cands.push(p);
        }
        let mut idx: Vec<usize> = (0..x.len()).collect();
        // Perturb the best points by Deb's rules (feasible first).
        let rank = |i: usize| key(i).unwrap_or((0, y[i]));
        idx.sort_by(|&a, &b| {
            rank(a)
                .partial_cmp(&rank(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        for &i in idx.iter().take(5) {
            for s in [0.02, 0.05, 0.1] {
                for _ in 0..20 {
                    cands.push(
                        x[i].iter()
                            .map(|v| (v + s * super::cmaes::normal(rng)).clamp(0.0, 1.0))
                            .collect(),
                    );
                }
            }
        }
        // The acquisition at `c`, or `NEG_INFINITY` where it certainly does not exceed `floor`
        // (the probability of feasibility is at most 1, so EI alone bounds EI × PoF): the
        // same choices as evaluating it everywhere, at a fraction of the O(n²) variances.
        let acq = |c: &[f64], floor: f64| {
            if best.is_finite() {
                match gp.expected_improvement_above(c, best, floor) {
                    Some(ei) if ei > floor => ei * probability_of_feasibility(cons, c),
                    _ => f64::NEG_INFINITY,
                }
            } else {
                probability_of_feasibility(cons, c)
            }
        };
        let (pick, mut top) =
            cands
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, c)| {
                    let v = acq(c, bv);
                    if v > bv {
                        (i, v)
                    } else {
                        (bi, bv)
                    }
                });
        let mut p = cands.swap_remove(pick);
        // Polish the pick: shrinking Gaussian steps (clamped to the box, so faces
        // are reachable), keeping improvements of the acquisition.
        let mut scale = 0.05;
        for _ in 0..5 {
            for _ in 0..20 {
                let q: Vec<f64> = p
                    .iter()
                    .map(|v| (v + scale * super::cmaes::normal(rng)).clamp(0.0, 1.0))
                    .collect();
                let a = acq(&q, top);
                if a > top {
                    top = a;
                    p = q;
                }
            }
            scale *= 0.5;
        }
        // Kriging believer: pretend the model's mean was observed there.
        let (mu, _) = gp.predict(&p);
        x.push(p.clone());
        y.push(mu);
        batch.push(p);
        // The next pick needs the believer in the model; after the last one it is not used.
        if batch.len() < n {
            if let Some((g, _)) = Gp::fit(x, y, &gp.ls) {
                gp = g;
            }
        }
    }
    batch
}

/// Iterations between two length-scale searches of the objective's model.
const REFIT: usize = 5;

impl Optimiser for Surrogate {
    fn name(&self) -> &'static str {
        "surrogate"
    }

    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop> {
        let d = self.dim;
        let n0 = (2 * d + 2).max(10).min(driver.remaining());
        let init = latin_hypercube(n0, d, rng);
        driver.evaluate(&init)?;
        let mut ls: Option<Vec<f64>> = None;
        let mut cons_ls: Vec<(String, Vec<f64>)> = vec![];
        let mut iter = 0usize;
        loop {
            // Train on the simulated (projected) points and their objectives; a failure is the
            // worst value seen so far, so the model stays finite.
            let entries = driver.entries();
            let worst = entries
                .iter()
                .filter_map(seen)
                .fold(f64::NEG_INFINITY, f64::max);
            let mut x: Vec<Vec<f64>> = entries.iter().map(site).collect();
            let mut y: Vec<f64> = entries
                .iter()
                .map(|e| {
                    seen(e).unwrap_or(if worst.is_finite() {
                        worst
                    } else {
                        FAILED_COST
                    })
                })
                .collect();
            // EI from the best feasible objective; none yet: search for feasibility alone.
            let best = entries
                .iter()
                .filter(|e| e.feasible())
                .filter_map(seen)
                .fold(f64::INFINITY, f64::min);
            let centre: Option<Vec<f64>> = entries
                .iter()
                .filter(|e| e.feasible())
                .min_by(|a, b| {
                    seen(a)
                        .partial_cmp(&seen(b))
                        .unwrap_or(std::cmp::Ordering::Equal)
                })
                .map(site);
            let cons = constraint_models(entries, iter % 5 == 0, &mut cons_ls);
            // Refit the length scales every REFIT iterations, by the likelihood search warm-started
            // from the last ones; in between, keep them (one factorisation instead of the search's
            // 33, which were half of the surrogate's time).
            let refit = iter % REFIT == 0 || ls.is_none();
            let kept = match (&ls, refit) {
                (Some(l), false) => Gp::fit(&x, &y, l).map(|g| g.0),
                _ => None,
            };
            let searched = || match &ls {
                Some(l) => Gp::refit(&x, &y, l),
                None => Gp::fit_ml(&x, &y, None),
            };
            let gp = match kept.or_else(searched) {
                Some(g) => g,
                None => Gp::fit_ml(&x, &y, None).ok_or(Stop::Budget)?,
            };
            ls = Some(gp.ls.clone());
            let key = |i: usize| {
                entries
                    .get(i)
                    .map(|e| super::feasibility::rank(e.objective, e.violation()))
            };
            let n = self.batch.min(driver.remaining());
            let batch = believer_batch(
                &mut x,
                &mut y,
                &key,
                best,
                &cons,
                gp,
                n,
                centre.as_deref(),
                rng,
            );
            driver.evaluate(&batch)?;
            iter += 1;
        }
    }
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
