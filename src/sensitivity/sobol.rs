//! Sobol indices from Saltelli's matrices [Saltelli et al. 2010, Table 2]:
//! * first order, Saltelli 2010's estimator (Table 2 (b)):
//!   `S_i = (1/N) Σ_j (f(B)_j − f̄) (f(A_B^(i))_j − f(A)_j) / V`, with f(B) centred by the
//!   sample mean f̄: the expectation is unchanged (E[f(A_B^(i)) − f(A)] = 0) and the f̄² term
//!   leaves the estimator's variance (the objective's mean, 3.4 m/s², is five times its
//!   spread: uncentred, N = 64 gave Σ S1 = 1.46 on the 8-variable study).
//! * total, Jansen's estimator [Jansen 1999] (Table 2 (f)):
//!   `ST_i = (1/2N) Σ_j (f(A)_j − f(A_B^(i))_j)² / V`;
//!
//! with `V` the variance of the 2N values f(A), f(B) (population form, 1/2N). Confidence
//! intervals: bootstrap over the rows (row j keeps its f(A)_j, f(B)_j and every f(A_B^(i))_j
//! together), percentile intervals.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

/// The objective values of a Saltelli design, by row (only the rows kept: every value finite).
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    pub fa: Vec<f64>,
    pub fb: Vec<f64>,
    /// `fab[j][i]` = f(A_B^(i))_j.
    pub fab: Vec<Vec<f64>>,
}

/// First-order and total indices of every variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub s1: Vec<f64>,
    pub st: Vec<f64>,
    pub mean: f64,
    pub variance: f64,
}

/// The estimators over the rows `rows` (indices into `v`, repeats allowed: a bootstrap
/// replicate). `None` when the objective does not vary over those rows (no index is defined).
pub fn estimate(v: &Values, rows: &[usize]) -> Option<Estimate> {
    let n = rows.len() as f64;
    let dim = v.fab.first().map_or(0, Vec::len);
    if rows.is_empty() {
        return None;
    }
    let mean = rows.iter().map(|&j| v.fa[j] + v.fb[j]).sum::<f64>() / (2.0 * n);
    let variance = rows
        .iter()
        .map(|&j| (v.fa[j] - mean).powi(2) + (v.fb[j] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n);
    // A constant objective (to round-off) has no variance to apportion.
    if !(variance > 1e-300 && variance > (1e-12 * mean).powi(2)) {
        return None;
    }
    let mut s1 = vec![0.0; dim];
    let mut st = vec![0.0; dim];
    for &j in rows {
        for i in 0..dim {
            let d = v.fab[j][i] - v.fa[j];
            s1[i] += (v.fb[j] - mean) * d;
            st[i] += d * d;
        }
    }
    Some(Estimate {
        s1: s1.iter().map(|s| s / (n * variance)).collect(),
        st: st.iter().map(|s| s / (2.0 * n * variance)).collect(),
        mean,
        variance,
    })
}

/// The percentile `q` ∈ [0, 1] of sorted `x`, interpolated linearly between order statistics
/// (the "linear" rule: position q (n − 1)).
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    sorted[lo] + (pos - lo as f64) * (sorted[hi] - sorted[lo])
}

/// S1 intervals, ST intervals, and the replicates left out (no variance among their rows).
pub type Intervals = (Vec<[f64; 2]>, Vec<[f64; 2]>, usize);

/// Percentile intervals at `confidence` of each index from `b` bootstrap replicates (rows
/// resampled with replacement), seeded. Each replicate draws from its own generator seeded by
/// a sequence drawn from `seed`, so the replicates run in parallel and give the same intervals
/// on any thread count.
pub fn bootstrap(v: &Values, b: usize, seed: u64, confidence: f64) -> Intervals {
    let n = v.fa.len();
    let dim = v.fab.first().map_or(0, Vec::len);
    let mut master = Xoshiro256PlusPlus::seed_from_u64(seed);
    let seeds: Vec<u64> = (0..b).map(|_| master.random()).collect();
    let reps: Vec<Option<Estimate>> = seeds
        .par_iter()
        .map(|&s| {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(s);
            let rows: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            estimate(v, &rows)
        })
        .collect();
    let good: Vec<&Estimate> = reps.iter().flatten().collect();
    let degenerate = reps.len() - good.len();
    let tail = (1.0 - confidence) / 2.0;
    let interval = |pick: &dyn Fn(&Estimate) -> f64| -> [f64; 2] {
        let mut x: Vec<f64> = good.iter().map(|e| pick(e)).collect();
        if x.is_empty() {
            return [f64::NAN; 2];
        }
        x.sort_by(f64::total_cmp);
        [percentile(&x, tail), percentile(&x, 1.0 - tail)]
    };
    let s1 = (0..dim).map(|i| interval(&|e| e.s1[i])).collect();
    let st = (0..dim).map(|i| interval(&|e| e.st[i])).collect();
    (s1, st, degenerate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_additive_function_ranks_by_its_coefficients_and_a_constant_has_no_index() {
        // f = x0 + 2 x1 on columns drawn by hand: with A_B^(i) built from them, the estimators
        // are exact for f(A_B^(i)) - f(A) = c_i (b_i - a_i).
        let a = [[0.1, 0.7], [0.4, 0.2], [0.9, 0.5], [0.6, 0.95]];
        let b = [[0.8, 0.3], [0.2, 0.6], [0.5, 0.1], [0.35, 0.85]];
        let f = |x: &[f64]| x[0] + 2.0 * x[1];
        let ab = |i: usize, j: usize| {
            let mut x = a[j];
            x[i] = b[j][i];
            x
        };
        let v = Values {
            fa: a.iter().map(|x| f(x)).collect(),
            fb: b.iter().map(|x| f(x)).collect(),
            fab: (0..4)
                .map(|j| (0..2).map(|i| f(&ab(i, j))).collect())
                .collect(),
        };
        let e = estimate(&v, &[0, 1, 2, 3]).unwrap();
        assert!(e.st.iter().all(|s| s.is_finite() && *s > 0.0));
        // No interaction: Jansen's ST_i is Σ c_i² (b_i − a_i)² / 2NV, the first-order one is
        // the same up to sampling noise (not exact at N = 4): only check the ranking.
        assert!(e.st[1] > e.st[0] && e.s1[1] > e.s1[0]);
        let constant = Values {
            fa: vec![1.0; 4],
            fb: vec![1.0; 4],
            fab: vec![vec![1.0; 2]; 4],
        };
        assert!(estimate(&constant, &[0, 1, 2, 3]).is_none());
    }

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&x, 0.0), 1.0);
        assert_eq!(percentile(&x, 1.0), 5.0);
        assert_eq!(percentile(&x, 0.5), 3.0);
        assert!((percentile(&x, 0.125) - 1.5).abs() < 1e-12);
    }
}
