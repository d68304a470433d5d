//! Step convergence: halving the step changes each γRMS by less than 0.1 %
//! (docs/model.md#integrator), for the fixed-step reference method and for the production adaptive
//! method, unladen and laden (rated load in travel). Tolerances sit near the agreement achieved
//! (docs/testing/tolerances.md).

use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::{Method, SimParams};
use tirelab::tire::TireSet;
use tirelab::truck::{default_speeds, Truck};
use tirelab::vehicle::{Payload, Vehicle};

fn gammas(set: &str, laden: bool, method: Method) -> Vec<f64> {
    let payload = laden.then(|| Payload::travel(Payload::RATED_KG));
    let vehicle = Vehicle::fd20().with_payload(payload);
    let t = Truck::new(vehicle, TireSet::builtin(set).unwrap()).unwrap();
    let p = SimParams {
        method,
        ..Default::default()
    };
    t.sweep(&default_speeds(), &p, &GammaRmsSettings::default())
        .unwrap()
        .gamma_rms_ms2
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x / y - 1.0).abs())
        .fold(0.0, f64::max)
}

const SETS: [&str; 3] = ["pneumatic", "solid", "mixed"];

/// The documented claim, 0.1 %. Achieved, 2 ms → 1 ms: 0.024 / 0.041 / 0.075 % unladen
/// (pneumatic / solid / mixed), 0.054 / 0.068 / 0.084 % laden. RK4's error does not shrink
/// smoothly here: the contact switches on and off, so the claim is held at its own figure.
#[test]
fn rk4_halving_the_step_moves_each_gamma_rms_less_than_0_1_percent() {
    for laden in [false, true] {
        for set in SETS {
            let coarse = gammas(set, laden, Method::Rk4 { step_s: 2e-3 });
            let fine = gammas(set, laden, Method::Rk4 { step_s: 1e-3 });
            let d = max_rel(&coarse, &fine);
            assert!(d < 1e-3, "{set} (laden {laden}): {d}");
        }
    }
}

/// For a 5th-order method "halving the step" is dividing the tolerance by 2⁵ = 32 (and the
/// largest step by 2). Achieved: 0.0075–0.0078 % unladen on the three sets, tolerance 0.02 %;
/// laden 0.055 / 0.040 / 0.066 %, held to the documented 0.1 % (the laden rear wheels unload
/// and the contact is not smooth; see docs/testing/tolerances.md).
#[test]
fn dopri5_default_is_converged_to_0_1_percent() {
    let Method::Dopri5 {
        tolerance,
        max_step_s,
        exact_output,
    } = Method::DEFAULT
    else {
        panic!("default is DOPRI5")
    };
    for (laden, tol) in [(false, 2e-4), (true, 1e-3)] {
        for set in SETS {
            let base = gammas(set, laden, Method::DEFAULT);
            let tight = gammas(
                set,
                laden,
                Method::Dopri5 {
                    tolerance: tolerance / 32.0,
                    max_step_s: max_step_s / 2.0,
                    exact_output,
                },
            );
            let d = max_rel(&base, &tight);
            assert!(d < tol, "{set} (laden {laden}): {d}");
        }
    }
}

/// The two methods converge to the same answer (independent integrators): RK4 at 0.5 ms
/// against the default DOPRI5, achieved 0.0097 % on the pneumatic set; tolerance 0.02 %.
#[test]
fn rk4_and_dopri5_agree() {
    let a = gammas("pneumatic", false, Method::Rk4 { step_s: 0.5e-3 });
    let b = gammas("pneumatic", false, Method::DEFAULT);
    let d = max_rel(&a, &b);
    assert!(d < 2e-4, "{d}");
}
