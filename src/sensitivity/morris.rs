//! Morris screening [Morris 1991]: the elementary effect of variable i along a trajectory is
//! `EE_i = (f(x + Δ_i e_i) − f(x)) / Δ_i`, in objective units per unit of the (normalised)
//! variable, i.e. per full width of its range in the region. Per variable: μ (mean EE), μ* (mean
//! |EE|, Campolongo et al. 2007: the ranking measure, immune to effects of opposite sign
//! cancelling), σ (sample standard deviation of the EEs: non-linearity or interactions).

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::sampling::Trajectory;
use super::sobol::percentile;

/// The Morris measures of every variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Measures {
    pub mu: Vec<f64>,
    pub mu_star: Vec<f64>,
    pub sigma: Vec<f64>,
    /// Bootstrap percentile interval of μ* (elementary effects resampled per variable).
    pub mu_star_ci: Vec<[f64; 2]>,
    /// Elementary effects per variable (fewer than the trajectories when a simulation failed).
    pub effects: Vec<usize>,
}

/// The elementary effects of each variable; `values[t][k]` is f at point k of trajectory t
/// (`None`: the simulation failed, and the effects that need it are left out).
pub fn elementary_effects(
    trajectories: &[Trajectory],
    values: &[Vec<Option<f64>>],
) -> Vec<Vec<f64>> {
    let dim = trajectories.first().map_or(0, |t| t.order.len());
    let mut ee = vec![vec![]; dim];
    for (t, v) in trajectories.iter().zip(values) {
        for (k, &i) in t.order.iter().enumerate() {
            if let (Some(a), Some(b)) = (v[k], v[k + 1]) {
                ee[i].push((b - a) / t.step[k]);
            }
        }
    }
    ee
}

/// μ, μ*, σ and a bootstrap interval of μ* at `confidence` (`b` replicates, seeded) from the
/// elementary effects of each variable (each with at least two effects).
pub fn measures(ee: &[Vec<f64>], b: usize, seed: u64, confidence: f64) -> Measures {
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let tail = (1.0 - confidence) / 2.0;
    let mut out = Measures {
        mu: vec![],
        mu_star: vec![],
        sigma: vec![],
        mu_star_ci: vec![],
        effects: vec![],
    };
    for e in ee {
        let mu = mean(e);
        let abs: Vec<f64> = e.iter().map(|v| v.abs()).collect();
        let var = e.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (e.len() as f64 - 1.0);
        let mut reps: Vec<f64> = (0..b)
            .map(|_| {
                (0..abs.len())
                    .map(|_| abs[rng.random_range(0..abs.len())])
                    .sum::<f64>()
                    / abs.len() as f64
            })
            .collect();
        reps.sort_by(f64::total_cmp);
        out.mu.push(mu);
        out.mu_star.push(mean(&abs));
        out.sigma.push(var.max(0.0).sqrt());
        out.mu_star_ci
            .push([percentile(&reps, tail), percentile(&reps, 1.0 - tail)]);
        out.effects.push(e.len());
    }
    out
}
