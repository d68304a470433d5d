//! ParEGO (Knowles 2006) on the driver: each iteration draws a weight vector λ
//! uniformly from the simplex, scalarises every observation by the augmented Tchebycheff
//! function f_λ = max_j λ_j f̂_j + ρ Σ_j λ_j f̂_j (objectives normalised to [0, 1] by the range
//! observed so far, ρ = 0.05), and proposes a batch by expected improvement on a Gaussian
//! process of f_λ, times the probability of feasibility of the black-box constraints — the
//! surrogate's GP, constraint models and kriging-believer batches ([`super::surrogate`]).

use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::gp::Gp;
use super::random::latin_hypercube;
use super::surrogate::{believer_batch, constraint_models, site};
use super::{Driver, Optimiser, Stop};

/// Weight of the linear term of the augmented Tchebycheff scalarisation (Knowles 2006).
const RHO: f64 = 0.05;

/// ParEGO over `dim` variables, proposing `batch` points per iteration.
pub struct ParEgo {
    dim: usize,
    batch: usize,
}

impl ParEgo {
    /// ParEGO for `dim` variables and batches of `batch` points (at least 1).
    pub fn new(dim: usize, batch: usize) -> Self {
        ParEgo {
            dim,
            batch: batch.max(1),
        }
    }
}

/// A weight vector uniform on the simplex (normalised exponential draws: Dirichlet(1, …, 1)).
fn simplex_weights(m: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<f64> {
    let e: Vec<f64> = (0..m).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
    let s: f64 = e.iter().sum();
    e.into_iter().map(|v| v / s).collect()
}

/// The augmented Tchebycheff scalarisation of normalised objectives.
fn tchebycheff(f: &[f64], lambda: &[f64]) -> f64 {
    let terms = f.iter().zip(lambda).map(|(a, l)| a * l);
    terms.clone().fold(f64::NEG_INFINITY, f64::max) + RHO * terms.sum::<f64>()
}

impl Optimiser for ParEgo {
    fn name(&self) -> &'static str {
        "parego"
    }

    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop> {
        let d = self.dim;
        let m = driver.senses().len();
        let n0 = (2 * d + 2).max(10).min(driver.remaining());
        driver.evaluate(&latin_hypercube(n0, d, rng))?;
        let mut ls: Option<Vec<f64>> = None;
        let mut cons_ls: Vec<(String, Vec<f64>)> = vec![];
        let mut iter = 0usize;
        loop {
            let entries = driver.entries();
            let f: Vec<Option<Vec<f64>>> =
                (0..entries.len()).map(|i| driver.minimised(i)).collect();
            // Normalise by the range every simulated design spans.
            let lo: Vec<f64> = (0..m)
                .map(|k| {
                    f.iter()
                        .flatten()
                        .map(|v| v[k])
                        .fold(f64::INFINITY, f64::min)
                })
                .collect();
            let hi: Vec<f64> = (0..m)
                .map(|k| {
                    f.iter()
                        .flatten()
                        .map(|v| v[k])
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .collect();
            let lambda = simplex_weights(m, rng);
            let scal: Vec<Option<f64>> = f
                .iter()
                .map(|v| {
                    v.as_ref().map(|v| {
                        let n: Vec<f64> = (0..m)
                            .map(|k| {
                                if hi[k] > lo[k] {
                                    (v[k] - lo[k]) / (hi[k] - lo[k])
                                } else {
                                    0.0
                                }
                            })
                            .collect();
                        tchebycheff(&n, &lambda)
                    })
                })
                .collect();
            // A failed simulation is the worst scalarised value seen, so the model stays finite.
            let worst = scal.iter().flatten().cloned().fold(1.0 + RHO, f64::max);
            // Learned at the proposals, with the projection penalty, as the surrogate does
            // ([`site`]): the acquisition is maximised over proposals, so the model must
            // score the point that gets simulated.
            let mut x: Vec<Vec<f64>> = entries.iter().map(site).collect();
            let mut y: Vec<f64> = scal
                .iter()
                .zip(entries)
                .map(|(v, e)| {
                    v.map_or(worst, |v| {
                        v + super::PROJECTION_PENALTY * e.projection_distance
                    })
                })
                .collect();
            let best = entries
                .iter()
                .zip(&scal)
                .zip(&y)
                .filter(|((e, v), _)| e.feasible() && v.is_some())
                .map(|(_, y)| *y)
                .fold(f64::INFINITY, f64::min);
            let cons = constraint_models(entries, iter % 5 == 0, &mut cons_ls);
            // λ changes every iteration: refit the length scales every 5, reuse them between.
            let refit = iter % 5 == 0 || ls.is_none();
            let gp = match Gp::fit_ml(&x, &y, if refit { None } else { ls.as_deref() }) {
                Some(g) => g,
                None => Gp::fit_ml(&x, &y, None).ok_or(Stop::Budget)?,
            };
            ls = Some(gp.ls.clone());
            let key = |i: usize| {
                entries.get(i).map(|e| match scal[i] {
                    None => (2, 0.0),
                    Some(_) if e.violation() > 0.0 => (1, e.violation()),
                    Some(v) => (0, v),
                })
            };
            let n = self.batch.min(driver.remaining());
            // The incumbent of this weighting: the feasible proposal with the lowest value.
            let centre = (0..entries.len())
                .filter(|&i| matches!(key(i), Some((0, _))))
                .min_by(|&a, &b| y[a].partial_cmp(&y[b]).unwrap_or(std::cmp::Ordering::Equal))
                .map(|i| x[i].clone());
            let batch = believer_batch(
                &mut x,
                &mut y,
                &key,
                best,
                &cons,
                gp,
                n,
                centre.as_deref(),
                0.0,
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
    use rand::SeedableRng;

    #[test]
    fn weights_lie_on_the_simplex_and_the_scalarisation_is_tchebycheff() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        for m in [2, 3, 4] {
            let w = simplex_weights(m, &mut rng);
            assert!(w.iter().all(|v| *v > 0.0) && (w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        // max(0.25·0.4, 0.75·0.8) + 0.05·(0.1 + 0.6) = 0.6 + 0.035.
        assert!((tchebycheff(&[0.4, 0.8], &[0.25, 0.75]) - 0.635).abs() < 1e-12);
    }
}
