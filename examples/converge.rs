use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::{Method, SimParams};
use tirelab::*;
fn run(truck: &Truck, m: Method) -> (Vec<f64>, u64, std::time::Duration) {
    let params = SimParams {
        method: m,
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let s = truck
        .sweep(
            &truck::default_speeds(),
            &params,
            &GammaRmsSettings::default(),
        )
        .unwrap();
    (s.gamma_rms_ms2, s.rhs_evals, t0.elapsed())
}
fn main() {
    for name in ["pneumatic", "solid", "mixed"] {
        let truck = Truck::new(
            vehicle::Vehicle::fd20(),
            tire::TireSet::builtin(name).unwrap(),
        )
        .unwrap();
        let (truth, _, _) = run(
            &truck,
            Method::Dopri5 {
                tolerance: 1e-11,
                max_step_s: 0.005,
                exact_output: true,
            },
        );
        let mut cases = vec![];
        for h in [10e-3, 5e-3, 3.5e-3, 2e-3, 1e-3, 0.5e-3] {
            cases.push(Method::Rk4 { step_s: h });
        }
        for tol in [1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6, 1e-7] {
            for ex in [false, true] {
                cases.push(Method::Dopri5 {
                    tolerance: tol,
                    max_step_s: 0.02,
                    exact_output: ex,
                });
            }
        }
        for m in cases {
            let (g, rhs, el) = run(&truck, m);
            let err = g
                .iter()
                .zip(&truth)
                .map(|(a, b)| (a / b - 1.0).abs())
                .fold(0.0, f64::max);
            let mean_err = (g.iter().sum::<f64>() / truth.iter().sum::<f64>() - 1.0).abs();
            println!(
                "{name:9} {m:?}: max err {:.5}% mean err {:.5}% rhs {rhs} {:?}",
                err * 100.0,
                mean_err * 100.0,
                el
            );
        }
    }
}
