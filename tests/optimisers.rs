//! Every optimiser of `tirelab::optimise::OPTIMISERS` on functions whose optimum is known, run
//! through the driver the studies use (`optimise::optimise`: budget, batches of 2, projection
//! onto the feasible set, the projection penalty in the cost): each must reach the optimum
//! within a tolerance that the Latin-hypercube baseline (`random`) at the same budget misses on
//! every seed. What each test holds, its budgets and the measured margins are in
//! docs/testing/optimisers.md.

use tirelab::error::Error;
use tirelab::objective::{Evaluation, Sense};
use tirelab::optimise::random::latin_hypercube;
use tirelab::optimise::{optimise, Objective, RunOutcome};

/// An analytic problem in the normalised box [0, 1]ⁿ, optionally cut by the half-space
/// Σ x ≤ `sum_max` (a convex constraint the driver projects onto, as Clarabel does for a tire's
/// static deflection).
struct Analytic {
    dim: usize,
    f: fn(&[f64]) -> f64,
    sum_max: Option<f64>,
    /// Second objective (bi-objective problems).
    g: Option<fn(&[f64]) -> f64>,
}

/// The Euclidean projection of `x` onto {y ∈ [0, 1]ⁿ : Σ y ≤ s}: clamp(x − τ, 0, 1) with the
/// smallest τ ≥ 0 that meets the sum (bisection; exact to 1e-15).
fn project_capped(x: &[f64], s: Option<f64>) -> Vec<f64> {
    let at = |t: f64| -> Vec<f64> { x.iter().map(|v| (v - t).clamp(0.0, 1.0)).collect() };
    let sum = |t: f64| at(t).iter().sum::<f64>();
    match s {
        Some(s) if sum(0.0) > s => {
            let (mut lo, mut hi) = (0.0, x.iter().cloned().fold(0.0, f64::max) + 1.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if sum(mid) > s {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            at(hi)
        }
        _ => at(0.0),
    }
}

impl Objective for Analytic {
    fn dim(&self) -> usize {
        self.dim
    }
    fn project(&self, x: &[f64]) -> Result<(Vec<f64>, f64), Error> {
        let p = project_capped(x, self.sum_max);
        let d = p.iter().zip(x).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        Ok((p, d.sqrt()))
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let f = (self.f)(x);
        Evaluation {
            objective: Some(f),
            mean_gamma_rms_ms2: Some(f),
            objectives: self.g.map(|g| vec![f, g(x)]).unwrap_or_default(),
            ..Default::default()
        }
    }
    fn senses(&self) -> Vec<Sense> {
        if self.g.is_some() {
            vec![Sense::Min, Sense::Min]
        } else {
            vec![]
        }
    }
}

/// Centre of the shifted sphere (off the box's centre, where Nelder–Mead and CMA-ES start).
const SPHERE_CENTRE: [f64; 5] = [0.31, 0.72, 0.55, 0.18, 0.83];

/// 1 + 10 |x − c|²: minimum 1 at c. Every objective is offset to a positive minimum because the
/// surrogate learns ln f (every tirelab objective is a positive acceleration).
fn sphere(x: &[f64]) -> f64 {
    1.0 + 10.0
        * x.iter()
            .zip(SPHERE_CENTRE)
            .map(|(a, c)| (a - c).powi(2))
            .sum::<f64>()
}

/// Rosenbrock's valley on u = 4x − 2 ∈ [−2, 2]ⁿ, + 1: minimum 1 at x = 0.75 (u = 1).
fn rosenbrock(x: &[f64]) -> f64 {
    let u: Vec<f64> = x.iter().map(|v| 4.0 * v - 2.0).collect();
    1.0 + u
        .windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum::<f64>()
}

/// The constrained problem's unconstrained centre: outside the box (first coordinate) and
/// outside the half-space Σ x ≤ 2.2.
const CONSTRAINED_CENTRE: [f64; 4] = [1.3, 0.8, 0.6, 0.3];
const CONSTRAINED_SUM: f64 = 2.2;

/// 1 + |x − c|² under x ∈ [0, 1]⁴, Σ x ≤ 2.2: the optimum is the projection of c, on the
/// x₁ = 1 face and the half-space's boundary (a vertex-like optimum, as the tire benchmark's):
/// x* = (1, 0.8 − τ, 0.6 − τ, 0.3 − τ) with 1 + 1.7 − 3τ = 2.2, τ = 1/6; f* = 1 + 0.09 + 3/36.
fn constrained(x: &[f64]) -> f64 {
    1.0 + x
        .iter()
        .zip(CONSTRAINED_CENTRE)
        .map(|(a, c)| (a - c).powi(2))
        .sum::<f64>()
}

fn constrained_optimum() -> (Vec<f64>, f64) {
    let t = 1.0 / 6.0;
    let x = vec![1.0, 0.8 - t, 0.6 - t, 0.3 - t];
    (x.clone(), constrained(&x))
}

/// ZDT1 (Zitzler, Deb & Thiele 2000): f1 = x1, g = 1 + 9 Σ_{i≥2} x_i / (n − 1),
/// f2 = g (1 − √(f1 / g)); the Pareto front is g = 1 (x_i = 0 for i ≥ 2), f2 = 1 − √f1.
fn zdt1_f1(x: &[f64]) -> f64 {
    x[0]
}

fn zdt1_f2(x: &[f64]) -> f64 {
    let n = x.len();
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (n - 1) as f64;
    g * (1.0 - (x[0] / g).sqrt())
}

fn zdt1_problem(dim: usize) -> Analytic {
    Analytic {
        dim,
        f: zdt1_f1,
        sum_max: None,
        g: Some(zdt1_f2),
    }
}

/// Reference point of the hypervolumes.
const ZDT1_REFERENCE: [f64; 2] = [1.1, 1.1];

/// The true front's hypervolume against (1.1, 1.1): ∫₀¹ (1.1 − (1 − √f)) df + 0.1 × 1.1
/// = 0.1 + 2/3 + 0.11.
const ZDT1_HV: f64 = 0.1 + 2.0 / 3.0 + 0.11;

/// Hypervolume of every evaluation of a run (the dominated ones add nothing).
fn front_hypervolume(o: &RunOutcome) -> f64 {
    let pts: Vec<Vec<f64>> = o
        .entries
        .iter()
        .filter_map(|e| e.objectives.clone())
        .collect();
    tirelab::pareto::hypervolume(&pts, &ZDT1_REFERENCE)
}

fn run(p: &Analytic, opt: &str, seed: u64, budget: usize) -> RunOutcome {
    optimise(p, opt, seed, budget, 2, None, false, None).unwrap()
}

const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

fn sphere_problem() -> Analytic {
    Analytic {
        dim: 5,
        f: sphere,
        sum_max: None,
        g: None,
    }
}

fn rosenbrock_problem(dim: usize) -> Analytic {
    Analytic {
        dim,
        f: rosenbrock,
        sum_max: None,
        g: None,
    }
}

fn constrained_problem() -> Analytic {
    Analytic {
        dim: 4,
        f: constrained,
        sum_max: Some(CONSTRAINED_SUM),
        g: None,
    }
}

/// The gaps f(x_best) − f* of `optimiser` on `p` over [`SEEDS`] at `budget`, with f =
/// `score` (the problem's own function, except in the test of the tests).
fn gaps(
    p: &Analytic,
    score: fn(&[f64]) -> f64,
    optimiser: &str,
    budget: usize,
    f_star: f64,
) -> Vec<f64> {
    SEEDS
        .iter()
        .map(|&s| {
            let o = run(p, optimiser, s, budget);
            assert_eq!(o.evaluations, budget, "{optimiser} seed {s}");
            let best = &o.entries[o.best_index.unwrap()];
            assert_eq!(best.objective, Some((p.f)(&best.projected)));
            score(&best.projected) - f_star
        })
        .collect()
}

/// `optimiser` reaches f* + `tol` on at least `min_seeds` of the five seeds at `budget`, and the
/// Latin-hypercube baseline at the same budget on none: the tolerance separates an optimiser
/// from blind sampling. `Err` says which half failed (the test of the tests runs this check
/// on broken inputs and wants an `Err`).
#[allow(clippy::too_many_arguments)]
fn reaches(
    what: &str,
    p: &Analytic,
    optimiser: &str,
    budget: usize,
    f_star: f64,
    tol: f64,
    min_seeds: usize,
) -> Result<(), String> {
    reaches_scored(what, p, p.f, optimiser, budget, f_star, tol, min_seeds)
}

/// [`reaches`] with the gaps scored by `score`.
#[allow(clippy::too_many_arguments)]
fn reaches_scored(
    what: &str,
    p: &Analytic,
    score: fn(&[f64]) -> f64,
    optimiser: &str,
    budget: usize,
    f_star: f64,
    tol: f64,
    min_seeds: usize,
) -> Result<(), String> {
    let g = gaps(p, score, optimiser, budget, f_star);
    let within = g.iter().filter(|&&v| v <= tol).count();
    let fmt = |g: &[f64]| {
        g.iter()
            .map(|v| format!("{v:.2e}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    if within < min_seeds {
        return Err(format!(
            "{what}: {optimiser} at {budget} evaluations is within {tol:e} of the optimum on {within} of 5 seeds (wanted {min_seeds}): gaps {}",
            fmt(&g)
        ));
    }
    let r = gaps(p, score, "random", budget, f_star);
    if r.iter().any(|&v| v <= tol) {
        return Err(format!(
            "{what}: random search at {budget} evaluations reaches the tolerance {tol:e} too (gaps {}): it does not tell {optimiser} from blind sampling",
            fmt(&r)
        ));
    }
    Ok(())
}

/// The constrained problem's optimum is the projection of its centre onto the feasible set
/// (the nearest feasible point to c minimises |x − c|²), on the x₁ = 1 face and the
/// half-space's boundary.
#[test]
fn the_constrained_optimum_is_the_projection_of_the_centre() {
    let (x, f) = constrained_optimum();
    let p = project_capped(&CONSTRAINED_CENTRE, Some(CONSTRAINED_SUM));
    for (a, b) in p.iter().zip(&x) {
        assert!((a - b).abs() < 1e-12, "{p:?} against {x:?}");
    }
    assert_eq!(x[0], 1.0);
    assert!((x.iter().sum::<f64>() - CONSTRAINED_SUM).abs() < 1e-12);
    assert!((f - (1.0 + 0.09 + 3.0 / 36.0)).abs() < 1e-12);
}

/// Nelder–Mead (argmin's, with restarts), one test per problem. Measured gaps f − f* on seeds
/// 1–5 (random search at the same budget: its smallest gap):
/// * shifted sphere, 5-D, 400 evaluations: 1.8e-9 … 2.4e-8 (random 0.135): tolerance 1e-7;
/// * Rosenbrock 2-D, 400: 1.2e-9 … 6.4e-9 (random 8.8e-3): 2e-8;
/// * Rosenbrock 4-D, 400: 6.8e-9 … 9.4e-8 (random 5.2): 3e-7;
/// * constrained 4-D (optimum on a box face and the half-space), 1000: 4.4e-11 … 2.5e-7
///   (random 6.4e-3): 1e-6.
#[test]
fn nelder_mead_reaches_known_optima() {
    let cf = constrained_optimum().1;
    let checks = [
        reaches(
            "sphere 5-D",
            &sphere_problem(),
            "nelder-mead",
            400,
            1.0,
            1e-7,
            5,
        ),
        reaches(
            "Rosenbrock 2-D",
            &rosenbrock_problem(2),
            "nelder-mead",
            400,
            1.0,
            2e-8,
            5,
        ),
        reaches(
            "Rosenbrock 4-D",
            &rosenbrock_problem(4),
            "nelder-mead",
            400,
            1.0,
            3e-7,
            5,
        ),
        reaches(
            "constrained 4-D",
            &constrained_problem(),
            "nelder-mead",
            1000,
            cf,
            1e-6,
            5,
        ),
    ];
    for c in checks {
        c.unwrap();
    }
}

/// CMA-ES (IPOP). Measured gaps on seeds 1–5:
/// * sphere 5-D, 1000 evaluations: 3.1e-12 … 1.2e-11 (random 5.7e-2): tolerance 1e-10;
/// * Rosenbrock 2-D, 1000: 3.6e-14 … 6.0e-12 (random 1.5e-3): 3e-11;
/// * Rosenbrock 4-D, 2000: 2.2e-12 … 5.9e-12 (random 3.2): 3e-11 (at 1000 evaluations two
///   seeds are still in the valley, 8e-2 and 1e-1);
/// * constrained 4-D, 2000: 1.4e-10 … 5.1e-7 (seed 3 stalls at 5.1e-7 from 1000 evaluations
///   on; random 2.4e-2): 1e-6.
#[test]
fn cmaes_reaches_known_optima() {
    let cf = constrained_optimum().1;
    let checks = [
        reaches(
            "sphere 5-D",
            &sphere_problem(),
            "cmaes",
            1000,
            1.0,
            1e-10,
            5,
        ),
        reaches(
            "Rosenbrock 2-D",
            &rosenbrock_problem(2),
            "cmaes",
            1000,
            1.0,
            3e-11,
            5,
        ),
        reaches(
            "Rosenbrock 4-D",
            &rosenbrock_problem(4),
            "cmaes",
            2000,
            1.0,
            3e-11,
            5,
        ),
        reaches(
            "constrained 4-D",
            &constrained_problem(),
            "cmaes",
            2000,
            cf,
            1e-6,
            5,
        ),
    ];
    for c in checks {
        c.unwrap();
    }
}

/// The particle swarm (argmin's). Measured gaps on seeds 1–5 at 2000 evaluations:
/// * sphere 5-D: 8.4e-12 … 2.6e-10 on seeds 2–5 (random 0.117): tolerance 1e-9 on 4 of 5 seeds.
///   Seed 1 stalls at 0.324 from 400 evaluations on: the swarm collapses onto the x₄ = 0 face
///   (the optimum has x₄ = 0.18) because argmin clamps a particle to the box without zeroing its
///   velocity, and with every personal best on the face no pull leaves it;
/// * Rosenbrock 2-D: 1.4e-8 … 2.7e-6 (random 1.9e-3): 1e-5;
/// * constrained 4-D: 2.3e-7 … 5.2e-5 (random 2.4e-2): 1e-4.
///
/// On Rosenbrock 4-D it does not converge in 2000 evaluations (7.7e-2 … 3.8; random 3.2 … 10):
/// not asserted.
#[test]
fn particle_swarm_reaches_known_optima() {
    let cf = constrained_optimum().1;
    let checks = [
        reaches(
            "sphere 5-D",
            &sphere_problem(),
            "particle-swarm",
            2000,
            1.0,
            1e-9,
            4,
        ),
        reaches(
            "Rosenbrock 2-D",
            &rosenbrock_problem(2),
            "particle-swarm",
            2000,
            1.0,
            1e-5,
            5,
        ),
        reaches(
            "constrained 4-D",
            &constrained_problem(),
            "particle-swarm",
            2000,
            cf,
            1e-4,
            5,
        ),
    ];
    for c in checks {
        c.unwrap();
    }
}

/// The surrogate (GP + EI) at 80 evaluations, its working budget (the model's cost grows as
/// n³). Measured gaps on seeds 1–5 (random at 80: its smallest gap):
/// * constrained 4-D: 2.0e-5, 2.0e-3, 2.0e-5, 2.1e-2, 1.0e-3 (random 3.1e-2): tolerance 2.5e-3
///   on 4 of 5 seeds;
/// * Rosenbrock 4-D: 2.1 … 4.2 (random 13 … 86): tolerance 5 on every seed, i.e. every seed
///   below every random one (none reaches the valley's floor in 80);
/// * sphere 5-D: 1.0e-3, 1.8e-3, 3.2e-3 on seeds 1, 3, 4 (random 0.39): tolerance 1e-2 on
///   3 of 5. Seeds 2 and 5 stall (0.29 and 0.96): 58 and 68 of their 68 proposals after the
///   initial design lie outside the box, most near the corners of [−1, 2]⁵ (`BEYOND_BOX`, one
///   box width beyond each face, chosen for the tire benchmark's vertex optimum,
///   docs/lab/optimiser-benchmark.md), where the projection lands on a corner of the box.
///
/// On Rosenbrock 2-D at 80 it is no better than random (0.046 … 0.92 against 0.10 … 1.1): not
/// asserted.
#[test]
fn the_surrogate_reaches_known_optima() {
    let cf = constrained_optimum().1;
    let checks = [
        reaches(
            "constrained 4-D",
            &constrained_problem(),
            "surrogate",
            80,
            cf,
            2.5e-3,
            4,
        ),
        reaches(
            "Rosenbrock 4-D",
            &rosenbrock_problem(4),
            "surrogate",
            80,
            1.0,
            5.0,
            5,
        ),
        reaches(
            "sphere 5-D",
            &sphere_problem(),
            "surrogate",
            80,
            1.0,
            1e-2,
            3,
        ),
    ];
    for c in checks {
        c.unwrap();
    }
}

/// The sphere with its centre moved by 0.01 along x₁.
fn sphere_moved(x: &[f64]) -> f64 {
    let mut y = x.to_vec();
    y[0] -= 0.01;
    sphere(&y)
}

/// The test of the tests: the check fails when an optimiser converges 0.01 away from the
/// optimum (Nelder–Mead on a sphere whose centre moved by 0.01, checked against the old one:
/// gap 10 × 0.01² = 1e-3, against the tolerance 1e-7), and when the optimiser is blind
/// (random search checked as the optimiser, with the tolerance random misses).
#[test]
fn the_known_optimum_check_fails_on_a_wrong_optimum_and_on_blind_search() {
    let moved = Analytic {
        dim: 5,
        f: sphere_moved,
        sum_max: None,
        g: None,
    };
    let e = reaches_scored(
        "moved sphere",
        &moved,
        sphere,
        "nelder-mead",
        400,
        1.0,
        1e-7,
        5,
    )
    .unwrap_err();
    assert!(e.contains("on 0 of 5 seeds"), "{e}");
    let e = reaches("sphere 5-D", &sphere_problem(), "random", 400, 1.0, 1e-7, 5).unwrap_err();
    assert!(e.contains("random at 400 evaluations"), "{e}");
    // A tolerance that random search meets is refused too.
    let e = reaches(
        "sphere 5-D",
        &sphere_problem(),
        "nelder-mead",
        400,
        1.0,
        1.0,
        5,
    )
    .unwrap_err();
    assert!(
        e.contains("random search at 400 evaluations reaches"),
        "{e}"
    );
}

/// Whether every one of the n strata [k/n, (k+1)/n) of every dimension holds exactly one point.
fn stratified(pts: &[Vec<f64>]) -> bool {
    let n = pts.len();
    let dim = pts.first().map_or(0, Vec::len);
    (0..dim).all(|d| {
        let mut seen = vec![false; n];
        pts.iter().all(|p| {
            let v = p[d];
            let k = (v * n as f64).floor();
            if !(0.0..n as f64).contains(&k) || seen[k as usize] {
                return false;
            }
            seen[k as usize] = true;
            true
        })
    })
}

/// The largest gap between consecutive coordinates (and the box's ends) along any dimension.
fn largest_gap(pts: &[Vec<f64>]) -> f64 {
    let dim = pts[0].len();
    (0..dim)
        .map(|d| {
            let mut v: Vec<f64> = pts.iter().map(|p| p[d]).collect();
            v.sort_by(f64::total_cmp);
            let inner = v.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
            inner.max(v[0]).max(1.0 - v[v.len() - 1])
        })
        .fold(0.0, f64::max)
}

/// The Latin hypercube: each of the n strata of every dimension holds exactly one point, so no
/// gap along a dimension exceeds 2/n (coverage); different seeds give different designs. The
/// check is not hollow: i.i.d. uniform points of the same seeds fail both the stratification
/// (on every seed) and, for n = 100, the 2/n gap (i.i.d. gaps run to ~ln(n)/n: 0.046 … 0.07
/// measured, against 0.02).
#[test]
fn the_latin_hypercube_has_one_point_per_stratum_and_dimension() {
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;
    for (n, dim) in [(1, 1), (2, 3), (7, 5), (50, 8), (100, 8), (300, 2)] {
        let mut designs = vec![];
        for seed in SEEDS {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let pts = latin_hypercube(n, dim, &mut rng);
            assert_eq!(pts.len(), n);
            assert!(pts.iter().all(|p| p.len() == dim));
            assert!(stratified(&pts), "n = {n}, dim = {dim}, seed {seed}");
            assert!(largest_gap(&pts) <= 2.0 / n as f64, "n = {n}, seed {seed}");
            designs.push(pts);
            if n >= 50 {
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
                let iid: Vec<Vec<f64>> = (0..n)
                    .map(|_| (0..dim).map(|_| rng.random::<f64>()).collect())
                    .collect();
                assert!(
                    !stratified(&iid),
                    "i.i.d. points pass as stratified, seed {seed}"
                );
                if n == 100 {
                    assert!(largest_gap(&iid) > 2.0 / n as f64, "seed {seed}");
                }
            }
        }
        if n > 1 {
            designs.dedup();
            assert_eq!(
                designs.len(),
                SEEDS.len(),
                "n = {n}: seeds give the same design"
            );
        }
    }
}

/// `random` through the driver is one Latin hypercube over the whole budget, evaluated in
/// batches: the proposals of a 60-evaluation run are stratified in 60 strata, and those of the
/// first 30 are not a 30-point hypercube (the budget is not split into smaller designs).
#[test]
fn random_search_samples_one_hypercube_over_the_budget() {
    for seed in SEEDS {
        let o = run(&sphere_problem(), "random", seed, 60);
        let proposed: Vec<Vec<f64>> = o.entries.iter().map(|e| e.proposed.clone()).collect();
        assert_eq!(proposed.len(), 60);
        assert!(stratified(&proposed), "seed {seed}");
        assert!(!stratified(&proposed[..30]), "seed {seed}");
    }
}

/// NSGA-II (population 20, the default for 5 variables) on ZDT1 with 5 variables, 3000
/// evaluations: the hypervolume of its evaluations against (1.1, 1.1) is 0.8738 … 0.8745 on
/// seeds 1–5, 0.25–0.33 % below the true front's 0.8767 (a 20-member population samples the
/// front, so it cannot close the gap); random search at 3000: 0.156 … 0.249. Tolerance 0.5 %
/// (at 2000 evaluations seeds 2 and 4 are 6.3 % and 3.4 % short).
#[test]
fn nsga2_approaches_the_zdt1_front() {
    let p = zdt1_problem(5);
    for seed in SEEDS {
        let hv = front_hypervolume(&run(&p, "nsga2", seed, 3000));
        assert!(
            hv >= (1.0 - 0.005) * ZDT1_HV,
            "seed {seed}: hypervolume {hv:.4} is more than 0.5 % below the front's {ZDT1_HV:.4}"
        );
        let r = front_hypervolume(&run(&p, "random", seed, 3000));
        assert!(r < (1.0 - 0.005) * ZDT1_HV, "seed {seed}: random {r:.4}");
    }
}

/// ParEGO on ZDT1 with 3 variables, 40 evaluations: hypervolume 0.798 … 0.832 on seeds 1–5,
/// 5.1–8.9 % below the front's 0.8767; random search at 40: 0 … 0.289. Tolerance 10 %.
#[test]
fn parego_approaches_the_zdt1_front() {
    let p = zdt1_problem(3);
    for seed in SEEDS {
        let hv = front_hypervolume(&run(&p, "parego", seed, 40));
        assert!(
            hv >= 0.90 * ZDT1_HV,
            "seed {seed}: hypervolume {hv:.4} is more than 10 % below the front's {ZDT1_HV:.4}"
        );
        let r = front_hypervolume(&run(&p, "random", seed, 40));
        assert!(r < 0.90 * ZDT1_HV, "seed {seed}: random {r:.4}");
    }
}

/// Every optimiser the CLI accepts is held by a test of this file (a new one must join them).
#[test]
fn every_optimiser_has_a_known_optimum_test() {
    let tested = [
        "random",
        "nelder-mead",
        "particle-swarm",
        "cmaes",
        "surrogate",
        "nsga2",
        "parego",
    ];
    assert_eq!(tirelab::optimise::OPTIMISERS, tested);
}
