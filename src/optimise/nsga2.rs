//! NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002) on the driver: a population
//! ranked by non-dominated sorting and crowding distance ([`crate::pareto`]), binary
//! tournaments, simulated binary crossover (SBX) and polynomial mutation within [0, 1]^n, and
//! (μ + λ) survival. Black-box constraints by constrained domination (Deb 2000): a feasible
//! design dominates an infeasible one, two infeasible ones are compared by total violation,
//! and a failed simulation is worse than any of them.
//!
//! The genome of a member is the point the driver simulated (its projection onto the convex
//! feasible set, a Lamarckian repair), so offspring start from buildable designs.

use rand::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::random::latin_hypercube;
use super::{Driver, Optimiser, Stop};
use crate::pareto;

/// Crossover probability per pair and the distribution indices of SBX and of the polynomial
/// mutation: the values of Deb et al. 2002 (p_c = 0.9, η_c = 15 here, η_m = 20; mutation
/// probability 1/n per variable).
const CROSSOVER_PROBABILITY: f64 = 0.9;
const ETA_CROSSOVER: f64 = 15.0;
const ETA_MUTATION: f64 = 20.0;

/// Default population: 4 per design variable, within 12..=40, even (pairs of offspring).
pub fn default_population(dim: usize) -> usize {
    let n = (4 * dim).clamp(12, 40);
    n + n % 2
}

/// NSGA-II with a fixed population.
pub struct Nsga2 {
    population: usize,
}

impl Nsga2 {
    /// NSGA-II with `population` members (at least 4).
    pub fn new(population: usize) -> Self {
        Nsga2 {
            population: population.max(4),
        }
    }
}

/// One evaluated member.
#[derive(Debug, Clone)]
struct Member {
    x: Vec<f64>,
    /// Minimised objectives; `None` for a failed simulation.
    f: Option<Vec<f64>>,
    violation: f64,
}

impl Member {
    /// 0 feasible, 1 infeasible, 2 failed.
    fn class(&self) -> u8 {
        match &self.f {
            None => 2,
            Some(_) if self.violation > 0.0 => 1,
            Some(_) => 0,
        }
    }
}

/// Constrained domination (Deb 2000).
fn dominates(a: &Member, b: &Member) -> bool {
    match (a.class(), b.class()) {
        (0, 0) => pareto::dominates(
            a.f.as_deref().unwrap_or_default(),
            b.f.as_deref().unwrap_or_default(),
        ),
        (1, 1) => a.violation < b.violation,
        (ca, cb) => ca < cb,
    }
}

/// Rank (front number) and crowding distance of every member.
fn rank_and_crowd(pop: &[Member]) -> (Vec<Vec<usize>>, Vec<usize>, Vec<f64>) {
    let fronts = pareto::sort_by(pop.len(), |i, j| dominates(&pop[i], &pop[j]));
    let mut rank = vec![0; pop.len()];
    let mut crowd = vec![0.0; pop.len()];
    for (r, front) in fronts.iter().enumerate() {
        for &i in front {
            rank[i] = r;
        }
        crowding_into(pop, front, &mut crowd);
    }
    (fronts, rank, crowd)
}

/// Crowding distances of a front's members with objectives (failed ones keep 0).
fn crowding_into(pop: &[Member], front: &[usize], crowd: &mut [f64]) {
    let with: Vec<usize> = front
        .iter()
        .copied()
        .filter(|&i| pop[i].f.is_some())
        .collect();
    let pts: Vec<Vec<f64>> = with
        .iter()
        .map(|&i| pop[i].f.clone().unwrap_or_default())
        .collect();
    let idx: Vec<usize> = (0..pts.len()).collect();
    for (k, d) in pareto::crowding_distance(&pts, &idx)
        .into_iter()
        .enumerate()
    {
        crowd[with[k]] = d;
    }
}

/// Simulated binary crossover of two parents within [0, 1] (Deb & Agrawal 1995, the bounded
/// form of Deb's reference code).
fn sbx(a: &[f64], b: &[f64], rng: &mut Xoshiro256PlusPlus) -> (Vec<f64>, Vec<f64>) {
    let (mut c1, mut c2) = (a.to_vec(), b.to_vec());
    if rng.random::<f64>() > CROSSOVER_PROBABILITY {
        return (c1, c2);
    }
    let e = ETA_CROSSOVER + 1.0;
    for k in 0..a.len() {
        let u: f64 = rng.random();
        let swap: f64 = rng.random();
        let take: f64 = rng.random();
        if take > 0.5 || (a[k] - b[k]).abs() <= 1e-14 {
            continue;
        }
        let (y1, y2) = (a[k].min(b[k]), a[k].max(b[k]));
        let spread = |beta: f64| {
            let alpha = 2.0 - beta.powf(-e);
            if u <= 1.0 / alpha {
                (u * alpha).powf(1.0 / e)
            } else {
                (1.0 / (2.0 - u * alpha)).powf(1.0 / e)
            }
        };
        let bq1 = spread(1.0 + 2.0 * y1 / (y2 - y1));
        let bq2 = spread(1.0 + 2.0 * (1.0 - y2) / (y2 - y1));
        let mut v1 = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(0.0, 1.0);
        let mut v2 = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(0.0, 1.0);
        if swap < 0.5 {
            std::mem::swap(&mut v1, &mut v2);
        }
        c1[k] = v1;
        c2[k] = v2;
    }
    (c1, c2)
}

/// Polynomial mutation within [0, 1] (Deb & Goyal 1996, the bounded form), each variable with
/// probability 1/n.
fn mutate(x: &mut [f64], rng: &mut Xoshiro256PlusPlus) {
    let pm = 1.0 / x.len() as f64;
    let e = ETA_MUTATION + 1.0;
    for v in x.iter_mut() {
        let hit: f64 = rng.random();
        let u: f64 = rng.random();
        if hit >= pm {
            continue;
        }
        let dq = if u < 0.5 {
            let xy = 1.0 - *v;
            (2.0 * u + (1.0 - 2.0 * u) * xy.powf(e)).powf(1.0 / e) - 1.0
        } else {
            let xy = *v;
            1.0 - (2.0 * (1.0 - u) + 2.0 * (u - 0.5) * xy.powf(e)).powf(1.0 / e)
        };
        *v = (*v + dq).clamp(0.0, 1.0);
    }
}

/// The members the driver added since entry `from`.
fn members(driver: &Driver, from: usize) -> Vec<Member> {
    (from..driver.entries().len())
        .map(|i| {
            let e = &driver.entries()[i];
            Member {
                x: e.projected.clone(),
                f: driver.minimised(i),
                violation: e.violation(),
            }
        })
        .collect()
}

impl Optimiser for Nsga2 {
    fn name(&self) -> &'static str {
        "nsga2"
    }

    fn run(&mut self, driver: &mut Driver, rng: &mut Xoshiro256PlusPlus) -> Result<(), Stop> {
        let n = self.population;
        let d = driver.dim();
        let start = driver.entries().len();
        driver.evaluate(&latin_hypercube(n, d, rng))?;
        let mut pop = members(driver, start);
        loop {
            let (_, rank, crowd) = rank_and_crowd(&pop);
            // Binary tournament: lower rank, then larger crowding distance.
            let pick = |rng: &mut Xoshiro256PlusPlus| {
                let i = rng.random_range(0..pop.len());
                let j = rng.random_range(0..pop.len());
                if (rank[j], -crowd[j]) < (rank[i], -crowd[i]) {
                    j
                } else {
                    i
                }
            };
            let mut offspring = Vec::with_capacity(n);
            while offspring.len() < n {
                let (a, b) = (pick(rng), pick(rng));
                let (mut c1, mut c2) = sbx(&pop[a].x, &pop[b].x, rng);
                mutate(&mut c1, rng);
                mutate(&mut c2, rng);
                offspring.push(c1);
                if offspring.len() < n {
                    offspring.push(c2);
                }
            }
            let from = driver.entries().len();
            driver.evaluate(&offspring)?;
            pop.extend(members(driver, from));
            // (μ + λ) survival: whole fronts, the last one cut by crowding distance.
            let (fronts, _, crowd) = rank_and_crowd(&pop);
            let mut keep = Vec::with_capacity(n);
            for f in fronts {
                if keep.len() + f.len() <= n {
                    keep.extend(f);
                } else {
                    let mut f = f;
                    f.sort_by(|&a, &b| crowd[b].total_cmp(&crowd[a]));
                    keep.extend(f.into_iter().take(n - keep.len()));
                }
                if keep.len() == n {
                    break;
                }
            }
            pop = keep.into_iter().map(|i| pop[i].clone()).collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn member(f: Option<&[f64]>, violation: f64) -> Member {
        Member {
            x: vec![],
            f: f.map(|v| v.to_vec()),
            violation,
        }
    }

    #[test]
    fn constrained_domination_follows_debs_rules() {
        let feas = member(Some(&[5.0, 5.0]), 0.0);
        let infeas = member(Some(&[0.0, 0.0]), 0.1);
        let worse = member(Some(&[0.0, 0.0]), 0.2);
        let failed = member(None, 0.0);
        assert!(dominates(&feas, &infeas) && !dominates(&infeas, &feas));
        assert!(dominates(&infeas, &worse) && !dominates(&worse, &infeas));
        assert!(dominates(&worse, &failed) && !dominates(&failed, &worse));
        assert!(dominates(&member(Some(&[1.0, 5.0]), 0.0), &feas));
        assert!(!dominates(&member(Some(&[1.0, 6.0]), 0.0), &feas));
    }

    #[test]
    fn variation_stays_in_the_box_and_is_seeded() {
        use rand::SeedableRng;
        let mut r1 = Xoshiro256PlusPlus::seed_from_u64(3);
        let mut r2 = Xoshiro256PlusPlus::seed_from_u64(3);
        let (a, b) = (vec![0.0, 0.3, 1.0, 0.9], vec![0.01, 0.8, 1.0, 0.1]);
        for _ in 0..200 {
            let (mut c1, c2) = sbx(&a, &b, &mut r1);
            mutate(&mut c1, &mut r1);
            assert!(c1.iter().chain(&c2).all(|v| (0.0..=1.0).contains(v)));
            let (mut d1, d2) = sbx(&a, &b, &mut r2);
            mutate(&mut d1, &mut r2);
            assert_eq!((c1, c2), (d1, d2));
        }
        // Equal parents stay put under crossover.
        let (c1, c2) = sbx(&a, &a, &mut r1);
        assert_eq!((c1.as_slice(), c2.as_slice()), (a.as_slice(), a.as_slice()));
    }
}
