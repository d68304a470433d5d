//! Nelder–Mead and particle swarm from argmin, run through the driver: argmin's solver proposes,
//! the driver projects, evaluates (in parallel batches for the swarm), journals and counts.

use std::sync::Mutex;

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead as ArgminNm;
use argmin::solver::particleswarm::ParticleSwarm as ArgminPso;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Driver, Optimiser, Stop};

/// argmin's view of the driver.
struct Cost<'d, 'p, 's> {
    driver: Mutex<&'d mut Driver<'p>>,
    stop: &'s Mutex<Option<Stop>>,
}

impl Cost<'_, '_, '_> {
    fn batch(&self, params: &[Vec<f64>]) -> Result<Vec<f64>, argmin::core::Error> {
        let mut d = self.driver.lock().expect("driver lock");
        match d.evaluate(params) {
            Ok(c) if c.len() == params.len() => Ok(c),
            Ok(_) | Err(Stop::Budget) => {
                *self.stop.lock().expect("stop lock") = Some(Stop::Budget);
                Err(argmin::core::Error::msg("evaluation budget spent"))
            }
            Err(e) => {
                *self.stop.lock().expect("stop lock") = Some(e);
                Err(argmin::core::Error::msg("evaluation failed"))
            }
        }
    }
}

impl CostFunction for Cost<'_, '_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        self.batch(std::slice::from_ref(p)).map(|v| v[0])
    }

    /// One driver batch (deterministic order; the driver parallelises the simulations).
    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, argmin::core::Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
    {
        let v: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        self.batch(&v)
    }
}

fn finish(stop: Mutex<Option<Stop>>, res: Result<(), argmin::core::Error>) -> Result<(), Stop> {
    if let Some(s) = stop.into_inner().expect("stop lock") {
        return Err(s);
    }
    res.map_err(|e| {
        Stop::Error(crate::error::InputError::new("optimiser", "argmin", e.to_string()).into())
    })
}

/// Nelder–Mead with restarts from the best point (smaller simplex) until the budget is spent.
pub struct NelderMead;

impl Optimiser for NelderMead {
    fn name(&self) -> &'static str {
        "nelder-mead"
    }

    /// The first simplex is drawn from the seed: its centre uniform in [0.2, 0.8]ⁿ
    /// and each edge along one axis with a random sign, so that seeds are independent runs (a
    /// fixed centre made every seed the same run). Restarts shrink the simplex around the best
    /// point, with fresh signs.
    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop> {
        let n = driver.dim();
        let mut centre: Vec<f64> = (0..n).map(|_| 0.2 + 0.6 * rng.random::<f64>()).collect();
        let mut size = 0.25;
        loop {
            let mut simplex = vec![centre.clone()];
            for i in 0..n {
                let mut p = centre.clone();
                let up = rng.random::<bool>();
                // Stay in the box: flip the edge when it would leave it.
                p[i] += match (up, p[i] + size <= 1.0, p[i] - size >= 0.0) {
                    (true, true, _) | (false, true, false) => size,
                    _ => -size,
                };
                simplex.push(p);
            }
            // argmin evaluates the whole initial simplex at once and panics when the budget
            // runs out inside it: with too little budget left, spend it on the vertices.
            if driver.remaining() < simplex.len() {
                let left = driver.remaining();
                driver.evaluate(&simplex[..left])?;
                return Err(Stop::Budget);
            }
            let solver = ArgminNm::new(simplex)
                .with_sd_tolerance(1e-8)
                .map_err(|e| {
                    Stop::Error(
                        crate::error::InputError::new("nelder-mead", "", e.to_string()).into(),
                    )
                })?;
            let stop = Mutex::new(None);
            let cost = Cost {
                driver: Mutex::new(&mut *driver),
                stop: &stop,
            };
            let res = Executor::new(cost, solver)
                .configure(|s| s.max_iters(10_000))
                .run()
                .map(|_| ());
            finish(stop, res)?;
            if let Some((i, _)) = driver.best() {
                centre = driver.entries()[i].projected.clone();
            }
            size = (size * 0.5).max(0.02);
        }
    }
}

/// argmin's particle swarm, seeded from the run's generator; the swarm is one batch.
pub struct ParticleSwarm {
    /// Swarm size: 10 + 2 n, at least the batch.
    pub particles: usize,
}

impl Optimiser for ParticleSwarm {
    fn name(&self) -> &'static str {
        "particle-swarm"
    }

    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop> {
        let n = driver.dim();
        let seed = rng.random::<u64>();
        let solver = ArgminPso::new((vec![0.0; n], vec![1.0; n]), self.particles)
            .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
        let stop = Mutex::new(None);
        let cost = Cost {
            driver: Mutex::new(driver),
            stop: &stop,
        };
        let res = Executor::new(cost, solver)
            .configure(|s| s.max_iters(100_000))
            .run()
            .map(|_| ());
        finish(stop, res)
    }
}
