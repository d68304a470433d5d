//! Step convergence: halving the step changes each γRMS by less than 0.1 %
//! (docs/model.md#integrator), for the fixed-step reference method and for the production adaptive
//! method.

use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::{Method, SimParams};
use tirelab::tire::TireSet;
use tirelab::truck::{default_speeds, Truck};
use tirelab::vehicle::Vehicle;

fn gammas(set: &str, method: Method) -> Vec<f64> {
    let t = Truck::new(Vehicle::fd20(), TireSet::builtin(set).unwrap()).unwrap();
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

#[test]
fn rk4_halving_the_step_moves_each_gamma_rms_less_than_0_1_percent() {
    for set in ["pneumatic", "solid", "mixed"] {
        let coarse = gammas(set, Method::Rk4 { step_s: 2e-3 });
        let fine = gammas(set, Method::Rk4 { step_s: 1e-3 });
        let d = max_rel(&coarse, &fine);
        assert!(d < 1e-3, "{set}: {d}");
    }
}

/// For a 5th-order method "halving the step" is dividing the tolerance by 2⁵ = 32.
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
    for set in ["pneumatic", "solid", "mixed"] {
        let base = gammas(set, Method::DEFAULT);
        let tight = gammas(
            set,
            Method::Dopri5 {
                tolerance: tolerance / 32.0,
                max_step_s: max_step_s / 2.0,
                exact_output,
            },
        );
        let d = max_rel(&base, &tight);
        assert!(d < 1e-3, "{set}: {d}");
    }
}

/// The two methods converge to the same answer (independent integrators, 0.05 %).
#[test]
fn rk4_and_dopri5_agree() {
    let a = gammas("pneumatic", Method::Rk4 { step_s: 0.5e-3 });
    let b = gammas("pneumatic", Method::DEFAULT);
    let d = max_rel(&a, &b);
    assert!(d < 5e-4, "{d}");
}
