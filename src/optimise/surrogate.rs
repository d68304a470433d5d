//! Surrogate optimisation: a Gaussian-process (kriging) model of the objective with expected
//! improvement, batch proposals by the kriging believer (each proposal is added to the model at
//! its predicted mean before the next is chosen), so a batch keeps both cores busy.
//!
//! Black-box constraints: one GP per constraint on its relative margin (≥ 0 is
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
//! Why it lost to Nelder–Mead and CMA-ES before, measured on
//! `studies/optimiser-benchmark.toml` (5 seeds, median best after 50 / 100 evaluations):
//! 1. the model lived on the *projected* points while EI was maximised over *proposals*: the
//!    chosen proposals lay 0.3–0.4 (normalised) outside the feasible set, so the point that was
//!    simulated was not the one EI had scored. Modelling f(P(x)) + λ d(x) at the proposal x:
//!    1.548 / 1.310 → 1.193 / 0.910;
//! 2. the optimum sits on the box (c2 at its floor, damping at its top) and on two active
//!    constraints, where uniform candidates never land and the model must resolve 1 %: the log
//!    of the objective, candidates on the box faces and a shrinking local polish of the EI
//!    maximiser: → 0.960 / 0.875 (0.886 with the faster model below; CMA-ES 0.867);
//! 3. that optimum is a *vertex* (per axle: c2's floor, damping's top, the static deflection
//!    and the stiffness floor), and inside the box only the vertex itself projects onto it: the
//!    other active constraints' normals push c2 below its floor too. CMA-ES got there from
//!    proposals 0.8–1.5 beyond it; the surrogate's late proposals (evaluations 50–100) stayed
//!    near the incumbent (0.08–0.13 from it, 0.06–0.26 outside the feasible set) and their
//!    projections 0.03–0.12 short of c2's face, because with λ d(x) the vertex is a kink that a
//!    smooth model cannot resolve. Proposals over [−1, 2]ⁿ ([`BEYOND_BOX`]) and the model of
//!    ln f(P(x)) without the penalty (flat over the cone that projects onto the vertex):
//!    → 0.879 / 0.845 on seeds 1–5 (every seed on the vertex, 0.8454), 0.943 / 0.845 on 6–10.
//!    Either change alone does not do it (seeds 1–5, 6–10): the margin with the penalty 1.015 /
//!    0.878, 1.135 / 0.891; the model without the penalty inside the box 1.172 / 0.902, 1.189 /
//!    0.966.
//!
//! Tried and not kept (no better on the same seeds, before 3.): a TuRBO-style trust region
//! (1.000 / 0.888), a smaller initial design (1.281 / 0.885), λ = 0.3 or 3 in the model, a
//! greedy (minimum-mean) second point per batch (1.069 / 0.872); with the faster model below,
//! on seeds 1–5 and 6–10: a greedy second point in the later half of the budget (1.073 / 0.917,
//! 1.194 / 0.902) and the projected designs of the 10 best evaluations as observations at their
//! exact cost (1.441 / 1.126, 1.440 / 1.184).
//!
//! Its own time, in instructions (callgrind) on the benchmark's 100-evaluation
//! run `surrogate-1`: 99 M per batch of two at first, 45 M now (1.86 G over 41 batches), 23 M
//! per proposal, against 43 M per simulation with its projection (85 M per batch of two). The
//! length scales are searched every `REFIT` batches only, and the EI search skips candidates
//! whose O(n) bound on EI is below the best so far ([`Gp::expected_improvement_above`]).

use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::gp::{probability_of_feasibility, Gp};
use super::random::latin_hypercube;
use super::{Driver, Optimiser, Stop, FAILED_COST};

/// Gaussian-process optimisation over `dim` variables, `batch` proposals per iteration.
pub struct Surrogate {
    dim: usize,
    batch: usize,
}

impl Surrogate {
    /// A surrogate for `dim` variables and batches of `batch` points (at least 1).
    pub fn new(dim: usize, batch: usize) -> Self {
        Surrogate {
            dim,
            batch: batch.max(1),
        }
    }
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
/// (normalised) outside the feasible set, and their projections landed elsewhere). So the model
/// is of the function a proposal actually yields, x ↦ f(P(x)).
pub(super) fn site(e: &super::JournalEntry) -> Vec<f64> {
    e.proposed.clone()
}

/// The value the model learns for an evaluation at its [`site`]: ln f(P(x)), the log of the
/// projected design's own objective, which is the number the run reports. The log (every
/// objective here is a positive acceleration) evens out the scale between the 3–4 m/s² of the
/// box's corners and the ~0.9 near the optimum, where the search has to resolve 1 %.
///
/// No projection penalty (the λ d(x) of [`super::feasibility::cost`]): an
/// optimum at a vertex of the feasible set (the benchmark's: two box faces and two active
/// constraints per axle) is the projection of a whole cone of proposals beyond it, where
/// f(P(x)) is flat at the optimum's value; the penalty turns that cone into a slope up from the
/// vertex, so the vertex itself is the only minimiser, and a smooth model cannot resolve its
/// kink (the late proposals stopped 0.03–0.12 short of the faces, 2–7 % above the optimum).
fn seen(e: &super::JournalEntry) -> Option<f64> {
    e.objective.map(|o| o.max(1e-9).ln())
}

/// How far beyond the unit box (per coordinate, normalised) the surrogate proposes: the domain
/// of its candidates is [−m, 1 + m]ⁿ. A vertex of the feasible set on a box face is the
/// projection only of proposals beyond that face, since the normals of the other active
/// constraints push the same coordinate outward too; inside the box that set has measure zero.
/// One box width: CMA-ES's best proposals on the benchmark lay 0.8–1.5 from their projections.
/// (Measured with 0.3 / 0.5 / 0.7 / 1.0, median after 50 evaluations, seeds 1–5: 1.259 / 1.041
/// / 0.899 / 0.879; seeds 6–10: 1.429 / 0.850 / 0.862 / 0.943; after 100: 0.845 for all but 0.3
/// on seeds 6–10, 0.849.)
pub const BEYOND_BOX: f64 = 1.0;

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
    margin: f64,
    rng: &mut Xoshiro256PlusPlus,
) -> Vec<Vec<f64>> {
    let d = x[0].len();
    let (lo, hi) = (-margin, 1.0 + margin);
    let draw = |rng: &mut Xoshiro256PlusPlus| lo + (hi - lo) * rng.random::<f64>();
    let mut batch = vec![];
    for _ in 0..n {
        // Candidates: random points and perturbations of the best points.
        let mut cands: Vec<Vec<f64>> = (0..1000)
            .map(|_| (0..d).map(|_| draw(rng)).collect())
            .collect();
        // Design optima often lie on the box (the damping the maker can build, the
        // curvature the box allows): candidates with coordinates on its faces — the
        // incumbent with one coordinate at either face, and random candidates with each
        // coordinate snapped to a random face with probability 1/d.
        if let Some(c) = centre {
            for k in 0..d {
                for face in [lo, hi] {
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
                    *v = if rng.random::<bool>() { hi } else { lo };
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
                            .map(|v| (v + s * super::cmaes::normal(rng)).clamp(lo, hi))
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
                    .map(|v| (v + scale * super::cmaes::normal(rng)).clamp(lo, hi))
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
                BEYOND_BOX,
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

    fn entry(objective: f64, distance: f64) -> crate::optimise::JournalEntry {
        crate::optimise::JournalEntry {
            index: 0,
            proposed: vec![1.5],
            projected: vec![1.0],
            projection_distance: distance,
            objective: Some(objective),
            mean_gamma_rms_ms2: Some(objective),
            gamma_rms_ms2: vec![],
            failed: None,
            time_s: 0.0,
            violation: None,
            failed_constraints: None,
            constraints: None,
            objectives: None,
        }
    }

    #[test]
    fn the_model_learns_the_projected_objective_without_the_penalty() {
        // The same projected design from two proposals: the model sees one value.
        let (near, far) = (entry(2.0, 0.1), entry(2.0, 0.9));
        assert_eq!(seen(&near), Some(2.0f64.ln()));
        assert_eq!(seen(&near), seen(&far));
        assert_eq!(site(&far), vec![1.5]);
    }

    /// A model of a cost that falls towards the face x = 1: with the domain extended beyond the
    /// box, the acquisition's pick lies past the face (where the projection would land on the
    /// face); with no margin it stays in the box. Either way within [−m, 1 + m].
    #[test]
    fn candidates_reach_beyond_the_box_by_the_margin_and_no_further() {
        use rand::SeedableRng;
        let x0: Vec<Vec<f64>> = (0..8).map(|i| vec![i as f64 / 10.0]).collect();
        let y0: Vec<f64> = x0.iter().map(|p| 1.0 - p[0]).collect();
        let best = y0.iter().cloned().fold(f64::INFINITY, f64::min);
        for (margin, beyond) in [(0.0, false), (BEYOND_BOX, true)] {
            let (mut x, mut y) = (x0.clone(), y0.clone());
            let gp = Gp::fit_ml(&x, &y, None).unwrap();
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
            let key = |_: usize| None;
            let centre = [0.7];
            let b = believer_batch(
                &mut x,
                &mut y,
                &key,
                best,
                &[],
                gp,
                2,
                Some(&centre[..]),
                margin,
                &mut rng,
            );
            assert_eq!(b.len(), 2);
            for p in &b {
                assert!(p[0] >= -margin && p[0] <= 1.0 + margin, "{margin}: {p:?}");
            }
            assert_eq!(b[0][0] > 1.0, beyond, "{margin}: {b:?}");
        }
    }
}
