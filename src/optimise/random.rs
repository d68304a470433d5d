//! The baseline: a Latin hypercube over the whole budget, evaluated in batches.

use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Driver, Optimiser, Stop};

/// `n` points of a Latin hypercube in [0, 1]^dim (one point per stratum and dimension).
pub fn latin_hypercube(n: usize, dim: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<Vec<f64>> {
    let mut pts = vec![vec![0.0; dim]; n];
    for d in 0..dim {
        let mut perm: Vec<usize> = (0..n).collect();
        // Fisher–Yates with the seeded generator.
        for i in (1..n).rev() {
            let j = rng.random_range(0..=i);
            perm.swap(i, j);
        }
        for (i, p) in pts.iter_mut().enumerate() {
            p[d] = (perm[i] as f64 + rng.random::<f64>()) / n as f64;
        }
    }
    pts
}

/// Latin-hypercube sampling of the whole budget.
pub struct LatinHypercube {
    /// Points evaluated per batch.
    pub batch: usize,
}

impl Optimiser for LatinHypercube {
    fn name(&self) -> &'static str {
        "random"
    }

    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop> {
        let pts = latin_hypercube(driver.remaining(), driver.dim(), rng);
        for chunk in pts.chunks(self.batch.max(1) * 4) {
            driver.evaluate(chunk)?;
        }
        Ok(())
    }
}
