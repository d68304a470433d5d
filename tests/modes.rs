//! The modal view against the time simulation: a linear tire on flat ground, released from a
//! heave-mode displacement, decays exactly as the mode `tirelab modes` predicts.

use tirelab::road::Course;
use tirelab::sim::{simulate_from, Method, SimParams};
use tirelab::tire::{LoadLaw, ShapeFactor, TireSet};
use tirelab::truck::Truck;
use tirelab::vehicle::Vehicle;

/// Linear tires (6000 N/cm, C = 1600 N s/m, P_b ≡ 1): K and C are then proportional
/// (C = (c/k) K), so the undamped mode shapes are exact modes of the damped truck and a
/// displacement along one of them decays as a single damped sinusoid.
fn linear_truck() -> Truck {
    let mut set = TireSet::builtin("pneumatic").unwrap();
    for t in [&mut set.front, &mut set.rear] {
        t.law = LoadLaw::linear_n_per_cm(6000.0);
        t.lower_shape = ShapeFactor::new(&[1.0]).unwrap();
        t.upper_shape = ShapeFactor::new(&[0.0]).unwrap();
        t.damping_n_s_per_m = 1600.0;
    }
    Truck::new(Vehicle::fd20(), set).unwrap()
}

#[test]
fn released_heave_mode_decays_at_the_predicted_frequency_and_damping() {
    let truck = linear_truck();
    let modal = truck.modes().unwrap();
    assert_eq!(modal.modes.len(), 3);
    for name in ["heave", "pitch", "roll"] {
        assert!(
            modal.modes.iter().any(|m| m.name == name),
            "{name} missing: {:?}",
            modal.modes
        );
    }
    let eq = modal.equilibrium;
    let model = truck.model(&Course::flat(), 10.0);
    let params = SimParams {
        method: Method::Dopri5 {
            tolerance: 1e-8,
            max_step_s: 0.01,
            exact_output: false,
        },
        record_wheels: true,
        ..Default::default()
    };
    for mode in &modal.modes {
        let amp = 2e-3; // largest component: 2 mm or 2 mrad
        let mut y0 = eq.state();
        for (yj, sj) in y0.iter_mut().zip(mode.shape) {
            *yj += amp * sj;
        }
        let r = simulate_from(&model, y0, &params).unwrap();
        let w = r.wheels.as_ref().unwrap();
        let wn = 2.0 * std::f64::consts::PI * mode.natural_hz;
        let z = mode.damping_ratio;
        let wd = wn * (1.0 - z * z).sqrt();
        let mut worst: f64 = 0.0;
        for (k, d) in w.deflection_m.iter().enumerate() {
            let t = k as f64 * r.dt_s;
            let decay =
                (-z * wn * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin());
            for (i, wheel) in tirelab::vehicle::Wheel::ALL.iter().enumerate() {
                let (a, b) = truck.vehicle.wheel_position_m(*wheel);
                let s = mode.shape[0] + a * mode.shape[1] + b * mode.shape[2];
                let predicted = eq.deflections_m[i] - amp * s * decay;
                worst = worst.max((d[i] - predicted).abs());
            }
        }
        // Within 0.5 % of the initial amplitude over the whole record (≈ 3 s, ~10 periods).
        assert!(
            worst < 5e-3 * amp,
            "{} mode: worst deviation {worst:.3e} m",
            mode.name
        );
    }
}

#[test]
fn modes_of_the_pneumatic_truck_are_ordered_and_lightly_damped() {
    let truck = Truck::new(Vehicle::fd20(), TireSet::builtin("pneumatic").unwrap()).unwrap();
    let m = truck.modes().unwrap();
    let names: Vec<&str> = m.modes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["roll", "pitch", "heave"]);
    // A 1-DOF estimate of the heave mode from the static stiffnesses, sqrt(Σk / m) / 2π.
    let k: f64 = m.equilibrium.stiffness_n_per_m.iter().sum();
    let f_heave_1dof = (k / 3420.0).sqrt() / (2.0 * std::f64::consts::PI);
    let heave = &m.modes[2];
    assert!(
        (heave.natural_hz / f_heave_1dof - 1.0).abs() < 0.05,
        "{} vs {f_heave_1dof}",
        heave.natural_hz
    );
    for md in &m.modes {
        assert!(md.damping_ratio > 0.0 && md.damping_ratio < 0.1, "{md:?}");
        let share: f64 = md.participation.iter().sum();
        assert!((share - 1.0).abs() < 1e-9);
        // Of each conjugate pair the eigenvalue with Im λ > 0 is kept: the damped frequency is
        // positive and ω_d = ω_n √(1 − ζ²) for λ = −ζ ω_n ± i ω_d.
        let want = md.natural_hz * (1.0 - md.damping_ratio.powi(2)).sqrt();
        assert!(
            md.damped_hz > 0.0 && (md.damped_hz - want).abs() < 1e-9 * want,
            "{md:?}"
        );
    }
}
