//! The sample designs of the two methods, on the unit cube `[0, 1)ᵈ` (the caller maps it onto
//! its region):
//! * Saltelli's matrices A, B and A_B^(i) [Saltelli et al. 2010, §3]: A and B are the first and
//!   second halves of one 2d-dimensional Owen-scrambled Sobol sequence (sobol_burley, seeded),
//!   A_B^(i) is A with its column i taken from B.
//! * Morris's trajectories [Morris 1991]: r random one-at-a-time paths on a p-level grid, each
//!   variable moved once by ±Δ, Δ = p / (2 (p − 1)).

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Saltelli's base matrices: `n` rows of `dim` columns each.
#[derive(Debug, Clone, PartialEq)]
pub struct Saltelli {
    pub dim: usize,
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
}

impl Saltelli {
    /// The first `n` points of the seeded 2·dim-dimensional sequence (`n` a power of two keeps
    /// the stratification of the net; `n` ≤ 2^16 and 2·dim ≤ 256, sobol_burley's limits,
    /// checked by [`super::Settings::validate`]).
    pub fn new(dim: usize, n: usize, seed: u32) -> Self {
        let row = |j: usize, offset: usize| -> Vec<f64> {
            (0..dim)
                .map(|i| f64::from(sobol_burley::sample(j as u32, (offset + i) as u32, seed)))
                .collect()
        };
        Saltelli {
            dim,
            a: (0..n).map(|j| row(j, 0)).collect(),
            b: (0..n).map(|j| row(j, dim)).collect(),
        }
    }

    pub fn rows(&self) -> usize {
        self.a.len()
    }

    /// Points evaluated per row: A_j, B_j and the d points A_B^(i)_j.
    pub fn per_row(&self) -> usize {
        self.dim + 2
    }

    /// Row `j` of A_B^(i): A_j with column `i` from B_j.
    pub fn ab(&self, i: usize, j: usize) -> Vec<f64> {
        let mut x = self.a[j].clone();
        x[i] = self.b[j][i];
        x
    }

    /// Every point in evaluation order: row by row, A_j, B_j, A_B^(1)_j, ..., A_B^(d)_j.
    pub fn points(&self) -> Vec<Vec<f64>> {
        let mut out = Vec::with_capacity(self.rows() * self.per_row());
        for j in 0..self.rows() {
            out.push(self.a[j].clone());
            out.push(self.b[j].clone());
            for i in 0..self.dim {
                out.push(self.ab(i, j));
            }
        }
        out
    }
}

/// One Morris trajectory: `dim + 1` points; step k moves variable `order[k]` by `step[k]`
/// (±Δ) from point k to point k + 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub points: Vec<Vec<f64>>,
    pub order: Vec<usize>,
    pub step: Vec<f64>,
}

/// The Morris grid step Δ = p / (2 (p − 1)) for `levels` = p (even): every move of Δ from a
/// grid level lands on a grid level, and all levels are visited with equal probability
/// [Morris 1991; Saltelli et al. 2008, §3.3].
pub fn morris_delta(levels: usize) -> f64 {
    levels as f64 / (2.0 * (levels as f64 - 1.0))
}

/// `r` random trajectories on the `levels`-level grid of `[0, 1]ᵈ`, from `seed`. Each starts at
/// a random grid point chosen so that its moves stay inside, moves the variables in a random
/// order, each once, up or down at random.
pub fn morris(dim: usize, r: usize, levels: usize, seed: u64) -> Vec<Trajectory> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let delta = morris_delta(levels);
    let grid = |k: usize| k as f64 / (levels as f64 - 1.0);
    let half = levels / 2;
    (0..r)
        .map(|_| {
            let up: Vec<bool> = (0..dim).map(|_| rng.random_bool(0.5)).collect();
            // A move up by Δ (p/2 grid steps) needs a start among the lower p/2 levels; a move
            // down one among the upper p/2.
            let mut x: Vec<f64> = up
                .iter()
                .map(|&u| {
                    let k = rng.random_range(0..half);
                    grid(if u { k } else { k + half })
                })
                .collect();
            let mut order: Vec<usize> = (0..dim).collect();
            order.shuffle(&mut rng);
            let mut points = vec![x.clone()];
            let mut step = Vec::with_capacity(dim);
            for &i in &order {
                let s = if up[i] { delta } else { -delta };
                // Snap to the grid: Δ is p/2 grid steps exactly.
                let k = ((x[i] + s) * (levels as f64 - 1.0)).round() as usize;
                x[i] = grid(k);
                step.push(s);
                points.push(x.clone());
            }
            Trajectory {
                points,
                order,
                step,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saltelli_rows_share_a_and_b_columns() {
        let s = Saltelli::new(3, 8, 7);
        assert_eq!(s.points().len(), 8 * 5);
        for j in 0..8 {
            for i in 0..3 {
                let ab = s.ab(i, j);
                for k in 0..3 {
                    assert_eq!(ab[k], if k == i { s.b[j][k] } else { s.a[j][k] });
                }
            }
        }
        // A (0,m,s)-net: each of the 8 points of a column falls in its own eighth of [0, 1).
        for c in 0..3 {
            let mut cells: Vec<usize> = s.a.iter().map(|r| (r[c] * 8.0) as usize).collect();
            cells.sort();
            assert_eq!(cells, (0..8).collect::<Vec<_>>());
        }
        assert_ne!(Saltelli::new(3, 8, 8), s, "the seed scrambles");
        assert_eq!(Saltelli::new(3, 8, 7), s, "the same seed, the same points");
    }

    #[test]
    fn morris_trajectories_move_each_variable_once_on_the_grid() {
        for levels in [2, 4, 6] {
            let d = morris_delta(levels);
            for t in morris(5, 20, levels, 3) {
                assert_eq!(t.points.len(), 6);
                let mut seen = t.order.clone();
                seen.sort();
                assert_eq!(seen, vec![0, 1, 2, 3, 4]);
                for (k, &i) in t.order.iter().enumerate() {
                    let (p, q) = (&t.points[k], &t.points[k + 1]);
                    assert!((q[i] - p[i] - t.step[k]).abs() < 1e-12);
                    assert!((t.step[k].abs() - d).abs() < 1e-12);
                    for v in 0..5 {
                        assert!((0.0..=1.0).contains(&q[v]));
                        let g = q[v] * (levels as f64 - 1.0);
                        assert!((g - g.round()).abs() < 1e-9, "on the grid");
                        if v != i {
                            assert_eq!(p[v], q[v]);
                        }
                    }
                }
            }
        }
    }
}
