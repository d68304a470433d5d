//! Layered checks against the independent reference implementation of the model
//! (docs/model.md#reference-figures) and against the report's own statements.
//!
//! The reference checks live in tests/common/reference.rs as functions returning
//! `Result<(), String>`: here they must pass on the nominal truck, and tests/mutants.rs runs the
//! same checks on deliberately wrong trucks, where they must fail. Tolerances are the printed
//! rounding plus the agreement achieved (docs/testing/tolerances.md).

#[path = "common/reference.rs"]
mod reference;

use reference::*;
use tirelab::criteria::GammaRmsSettings;
use tirelab::road::Course;
use tirelab::sim::{simulate, SimParams};
use tirelab::tire::TireSet;
use tirelab::truck::Truck;
use tirelab::vehicle::Vehicle;

/// docs/model.md#vehicle: the pneumatic wheel loads, pose and deflections, each to the printed
/// digit (`check_static`), and the loads sum to m g (1e-9 relative: Newton's residual is 1e-11 m g).
#[test]
fn static_equilibrium_matches_the_conventions() {
    let eq = truck("pneumatic").equilibrium().unwrap();
    check_static(&eq).unwrap();
    let w = Vehicle::fd20().weight_n();
    let sum: f64 = eq.wheel_loads_n.iter().sum();
    assert!((sum / w - 1.0).abs() < 1e-9, "sum {sum} vs m g {w}");
}

/// The reference per-speed γRMS of the pneumatic set (docs/model.md#reference-figures): each within
/// 0.0005 m/s² (the printed rounding) + 0.01 %, and the critical speed 10 km/h.
#[test]
fn pneumatic_sweep_matches_the_reference_table() {
    let s = sweep(&truck("pneumatic"));
    check_per_speed(&s, &PNEUMATIC_PER_SPEED).unwrap();
    check_critical_speed("pneumatic", &s, 10.0).unwrap();
}

/// The reference mean γRMS of the three built-in sets (docs/model.md#reference-figures), each within
/// the printed rounding + 0.01 %, and their critical speeds.
#[test]
fn mean_gamma_rms_of_the_three_sets() {
    for (name, mean, critical) in SET_MEANS {
        let s = sweep(&truck(name));
        check_mean(name, &s, mean).unwrap();
        check_critical_speed(name, &s, critical).unwrap();
    }
}

/// [R §III-3]: "considering the overall range of speeds, the best behaviour was achieved with
/// mixed tires" — reproduced on the mean.
#[test]
fn mixed_has_the_lowest_mean() {
    let m = |n| sweep(&truck(n)).mean_gamma_rms_ms2;
    let (p, s, x) = (m("pneumatic"), m("solid"), m("mixed"));
    assert!(x < p && x < s, "mixed {x}, pneumatic {p}, solid {s}");
}

/// [R §V-2]: damping "has a real effect on the vibration reduction for each value of the
/// velocity": 1000 > 1600 > 3000 > 5000 N s/m at every speed; the reference means
/// (docs/model.md#reference-figures) within the printed rounding + 0.01 %.
#[test]
fn more_damping_lowers_gamma_rms_at_every_speed() {
    let base = TireSet::builtin("pneumatic").unwrap();
    let mut prev: Option<Vec<f64>> = None;
    for (c, mean) in [
        (1000.0, 3.536),
        (1600.0, 3.099),
        (3000.0, 2.399),
        (5000.0, 1.848),
    ] {
        let t = Truck::new(Vehicle::fd20(), base.clone().with_damping(c, c)).unwrap();
        let s = sweep(&t);
        check_mean(&format!("C = {c}"), &s, mean).unwrap();
        if let Some(p) = &prev {
            for (i, (lo, hi)) in s.gamma_rms_ms2.iter().zip(p).enumerate() {
                assert!(lo < hi, "C = {c} at {} km/h: {lo} !< {hi}", s.speeds_kmh[i]);
            }
        }
        prev = Some(s.gamma_rms_ms2);
    }
}

/// With no obstacle the truck, started at its static equilibrium, stays there: the seat
/// acceleration is zero to round-off over the whole record, integrated from t = 0 (no
/// rest-phase skipping).
#[test]
fn flat_road_gives_zero_acceleration() {
    let t = truck("pneumatic");
    let eq = t.equilibrium().unwrap();
    for v in [2.0, 10.0, 15.0] {
        let model = t.model(&Course::flat(), v);
        let params = SimParams {
            skip_rest: false,
            ..Default::default()
        };
        let r = simulate(&model, &eq, &params).unwrap();
        assert_eq!(r.integration_start_s, 0.0);
        assert!(r.stats.steps > 10);
        let peak = r.seat_accel_ms2.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        assert!(peak < 1e-9, "{v} km/h: peak {peak}");
        for i in 0..4 {
            assert!((r.max_deflection_m[i] - eq.deflections_m[i]).abs() < 1e-12);
        }
    }
}

/// Skipping the rest phase is exact: same γRMS as integrating from t = 0, up to the
/// integrator's own error (a different step sequence; 0.02 %, well inside the 0.1 % budget).
#[test]
fn skipping_the_rest_phase_changes_nothing() {
    let t = truck("mixed");
    let eq = t.equilibrium().unwrap();
    for v in [3.0, 12.0] {
        let model = t.model(&Course::single_obstacle(), v);
        let g = |skip| {
            let r = simulate(
                &model,
                &eq,
                &SimParams {
                    skip_rest: skip,
                    ..Default::default()
                },
            )
            .unwrap();
            tirelab::criteria::gamma_rms(&r.seat_accel_ms2, r.dt_s, &GammaRmsSettings::default()).0
        };
        let (a, b) = (g(true), g(false));
        assert!((a / b - 1.0).abs() < 2e-4, "{v} km/h: {a} vs {b}");
    }
}

/// docs/model.md#payload: the vibration model's laden static loads (rated 2000 kg in travel, the
/// level statics of docs/model.md#vehicle) to the printed newton, the laden mean γRMS within the
/// printed rounding + 0.01 %, the laden maximum within the rounding + 0.05 % (`LADEN_MAX_REL`:
/// the laden runs are not smooth), and the critical speed.
#[test]
fn laden_loads_and_laden_sweeps_match_conv_9() {
    use tirelab::vehicle::Payload;
    let cases = [
        (
            "pneumatic",
            [24134.0, 22737.0, 3592.0, 2706.0],
            2.337,
            3.143,
            13.0,
        ),
        (
            "solid",
            [24302.0, 22570.0, 3421.0, 2878.0],
            3.520,
            5.920,
            11.0,
        ),
        (
            "mixed",
            [24291.0, 22581.0, 3431.0, 2867.0],
            2.637,
            3.450,
            13.0,
        ),
    ];
    for (name, loads, mean, max, critical) in cases {
        let vehicle = Vehicle::fd20().with_payload(Some(Payload::travel(Payload::RATED_KG)));
        let t = Truck::new(vehicle, TireSet::builtin(name).unwrap()).unwrap();
        let eq = t.equilibrium().unwrap();
        check_loads(&format!("{name} laden"), &eq.wheel_loads_n, &loads).unwrap();
        let s = sweep(&t);
        check_mean(&format!("{name} laden"), &s, mean).unwrap();
        check_max(&format!("{name} laden"), &s, max, LADEN_MAX_REL).unwrap();
        check_critical_speed(&format!("{name} laden"), &s, critical).unwrap();
    }
}
