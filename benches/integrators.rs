//! The integrator choice, measured: the choice is justified by measurement
//! (docs/model.md#integrator).
//!
//! For each built-in tire set, the 14-speed γRMS sweep with fixed-step RK4 and with event-aware
//! DOPRI5 at several settings, against a converged reference (DOPRI5, tolerance 1e-11): the
//! worst per-speed relative error, right-hand-side evaluations per sweep and wall time on one
//! thread. Run with `cargo bench --bench integrators`.

use std::time::{Duration, Instant};

use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::{Method, SimParams};
use tirelab::tire::TireSet;
use tirelab::truck::{default_speeds, Truck};
use tirelab::vehicle::Vehicle;

fn run(truck: &Truck, m: Method) -> (Vec<f64>, u64, Duration) {
    let params = SimParams {
        method: m,
        contact_stats: false,
        ..Default::default()
    };
    let mut best = Duration::MAX;
    let mut out = None;
    for _ in 0..5 {
        let t0 = Instant::now();
        let s = truck
            .sweep(&default_speeds(), &params, &GammaRmsSettings::default())
            .unwrap();
        best = best.min(t0.elapsed());
        out = Some((s.gamma_rms_ms2, s.rhs_evals));
    }
    let (g, n) = out.unwrap();
    (g, n, best)
}

fn main() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        println!(
            "{:<10} {:<44} {:>12} {:>10} {:>10}",
            "tire set", "method", "max err %", "RHS/sweep", "ms/sweep"
        );
        for name in ["pneumatic", "solid", "mixed"] {
            let truck = Truck::new(Vehicle::fd20(), TireSet::builtin(name).unwrap()).unwrap();
            let (truth, _, _) = run(
                &truck,
                Method::Dopri5 {
                    tolerance: 1e-11,
                    max_step_s: 0.005,
                    exact_output: true,
                },
            );
            let mut cases: Vec<Method> = [10e-3, 5e-3, 3.5e-3, 2e-3, 1e-3]
                .into_iter()
                .map(|h| Method::Rk4 { step_s: h })
                .collect();
            for tol in [1e-3, 1e-4, 3e-5, 1e-5, 1e-6] {
                cases.push(Method::Dopri5 {
                    tolerance: tol,
                    max_step_s: 0.05,
                    exact_output: false,
                });
            }
            for m in cases {
                let (g, rhs, el) = run(&truck, m);
                let err = g
                    .iter()
                    .zip(&truth)
                    .map(|(a, b)| (a / b - 1.0).abs())
                    .fold(0.0, f64::max);
                let label = match m {
                    Method::Rk4 { step_s } => format!("RK4 h = {} ms", step_s * 1e3),
                    Method::Dopri5 { tolerance, .. } => {
                        let d = if m == Method::DEFAULT {
                            " (default)"
                        } else {
                            ""
                        };
                        format!("DOPRI5 + events, tol = {tolerance:e}{d}")
                    }
                };
                println!(
                    "{name:<10} {label:<44} {:>12.4} {rhs:>10} {:>10.2}",
                    err * 100.0,
                    el.as_secs_f64() * 1e3
                );
            }
        }
    });
}
