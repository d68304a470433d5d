//! The reference checks of docs/model.md#reference-figures as functions that return
//! `Err(what disagreed)` instead of panicking, so that the same check runs on the nominal truck
//! (tests/reference.rs: it must pass) and on deliberately wrong trucks (tests/mutants.rs: it
//! must fail). `#[path = "common/reference.rs"] mod reference;` in each test binary.
//!
//! The tolerances are the agreement achieved plus the rounding of the printed reference
//! (docs/testing/tolerances.md gives the measured figures):
//! - the reference prints γRMS to 3 decimals, so a printed figure is the exact one within
//!   0.0005 m/s² (0.06 % of the smallest, 0.813; 0.076 % of 0.660);
//! - the reference is converged to < 0.01 % (docs/model.md#reference-figures), tirelab's default
//!   integrator to 0.02 % (tests/convergence.rs holds the step convergence to 0.05 %).
//!
//! A check passes when |tirelab − reference| ≤ 0.0005 + rel · reference: half a unit of the last
//! printed digit, plus a relative margin for the two integrators.

// Each test binary uses some of these.
#![allow(dead_code)]

use tirelab::criteria::GammaRmsSettings;
use tirelab::sim::{Equilibrium, SimParams};
use tirelab::tire::TireSet;
use tirelab::truck::{default_speeds, Truck};
use tirelab::vehicle::Vehicle;
use tirelab::SweepResult;

/// Half a unit of the reference's last printed digit for γRMS (3 decimals, m/s²).
pub const GAMMA_ROUNDING_MS2: f64 = 0.0005;

/// Per-speed relative margin beyond the rounding: the reference's own convergence, 0.01 %
/// (docs/model.md#reference-figures). Achieved: every pneumatic speed lies within the rounding
/// plus 0.0015 % (7 km/h, 4.39457 against 4.394); tirelab's default integrator is within
/// 0.008 % of its converged answer on these runs (tests/convergence.rs).
pub const PER_SPEED_REL: f64 = 1e-4;

/// Mean relative margin beyond the rounding, the same 0.01 %. Achieved on the 27 unladen means
/// (the three sets, damping, the chapter-5 study): within the rounding plus 0.0042 %
/// (C 5000, 1.84742 against 1.848); laden, plus 0.0059 % (mixed, 2.63635 against 2.637).
pub const MEAN_REL: f64 = 1e-4;

/// Laden maximum γRMS margin beyond the rounding, 0.05 %. With the rear wheels nearly unloaded
/// the contact switches on and off, the runs are not smooth, and both integrators are less
/// accurate: tirelab's default is within 0.07 % of its converged answer laden (0.008 % unladen,
/// tests/convergence.rs), and a fixed-step RK4 (the reference's method) scatters by 0.07 %
/// between 2 ms and 0.125 ms on the solid laden run at 11 km/h. Achieved: within the rounding
/// plus 0.034 % (mixed, 3.44831 against 3.450).
pub const LADEN_MAX_REL: f64 = 5e-4;

/// The pneumatic set's γRMS at 2, 3, …, 15 km/h (m/s²), docs/model.md#reference-figures.
pub const PNEUMATIC_PER_SPEED: [f64; 14] = [
    0.813, 0.660, 1.396, 2.771, 3.660, 4.394, 3.289, 4.403, 4.549, 3.028, 2.635, 3.532, 4.132,
    4.129,
];

/// (set, mean γRMS, critical speed km/h) of the three built-in sets.
pub const SET_MEANS: [(&str, f64, f64); 3] = [
    ("pneumatic", 3.099, 10.0),
    ("solid", 3.435, 12.0),
    ("mixed", 2.828, 11.0),
];

/// The pneumatic static equilibrium: wheel loads FL/FR/RL/RR (N), heave (mm), pitch and roll
/// (mrad), ground deflections (cm).
pub const STATIC_LOADS_N: [f64; 4] = [8673.0, 7452.0, 9246.0, 8180.0];
pub const STATIC_POSE: [f64; 3] = [-12.83, 1.159, -1.621];
pub const STATIC_DEFLECTIONS_CM: [f64; 4] = [1.256, 1.099, 1.448, 1.295];

/// The FD20 on a built-in tire set.
pub fn truck(set: &str) -> Truck {
    Truck::new(Vehicle::fd20(), TireSet::builtin(set).unwrap()).unwrap()
}

/// The 2–15 km/h sweep with the default integrator and γRMS settings.
pub fn sweep(t: &Truck) -> SweepResult {
    t.sweep(
        &default_speeds(),
        &SimParams::default(),
        &GammaRmsSettings::default(),
    )
    .unwrap()
}

/// `got` agrees with the printed `want` within half a unit of its last digit plus `rel`.
pub fn within(got: f64, want: f64, rounding: f64, rel: f64) -> bool {
    (got - want).abs() <= rounding + rel * want.abs()
}

/// The difference beyond the printed rounding, relative to `want` (0 inside the rounding):
/// what the tolerance `rel` has to cover.
pub fn beyond_rounding(got: f64, want: f64, rounding: f64) -> f64 {
    ((got - want).abs() - rounding).max(0.0) / want.abs()
}

/// Every per-speed γRMS of `s` against `reference` (2–15 km/h). The error lists each speed that
/// disagrees.
pub fn check_per_speed(s: &SweepResult, reference: &[f64; 14]) -> Result<(), String> {
    if s.gamma_rms_ms2.len() != reference.len() {
        return Err(format!("{} speeds, not 14", s.gamma_rms_ms2.len()));
    }
    let bad: Vec<String> = s
        .speeds_kmh
        .iter()
        .zip(&s.gamma_rms_ms2)
        .zip(reference)
        .filter(|((_, &got), &want)| !within(got, want, GAMMA_ROUNDING_MS2, PER_SPEED_REL))
        .map(|((v, got), want)| {
            format!(
                "{v} km/h {got:.5} vs {want} ({:+.3} %)",
                100.0 * (got / want - 1.0)
            )
        })
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!("per-speed γRMS: {}", bad.join("; ")))
    }
}

/// One γRMS figure (`label`: "mean", "max") against its printed reference, within the rounding
/// plus `rel`.
fn check_gamma(what: &str, label: &str, got: f64, want: f64, rel: f64) -> Result<(), String> {
    if within(got, want, GAMMA_ROUNDING_MS2, rel) {
        Ok(())
    } else {
        Err(format!(
            "{what}: {label} γRMS {got:.5} vs {want} ({:+.3} %)",
            100.0 * (got / want - 1.0)
        ))
    }
}

/// The mean γRMS of `s` against the printed reference mean.
pub fn check_mean(what: &str, s: &SweepResult, want: f64) -> Result<(), String> {
    check_gamma(what, "mean", s.mean_gamma_rms_ms2, want, MEAN_REL)
}

/// The highest γRMS of `s` against the printed reference, within the rounding plus `rel`.
pub fn check_max(what: &str, s: &SweepResult, want: f64, rel: f64) -> Result<(), String> {
    check_gamma(what, "max", s.max_gamma_rms_ms2, want, rel)
}

/// The speed of the highest γRMS, exactly.
pub fn check_critical_speed(what: &str, s: &SweepResult, want: f64) -> Result<(), String> {
    if s.critical_speed_kmh == want {
        Ok(())
    } else {
        Err(format!(
            "{what}: critical speed {} km/h vs {want}",
            s.critical_speed_kmh
        ))
    }
}

/// Wheel loads (N) against reference loads printed to 1 N: within the 0.5 N rounding plus
/// 1e-5 relative (0.25 N on the heaviest wheel) for the last digits of a Newton solve. Achieved:
/// every static load of docs/model.md#reference-figures rounds to the printed figure.
pub fn check_loads(what: &str, got: &[f64; 4], want: &[f64; 4]) -> Result<(), String> {
    let bad: Vec<String> = got
        .iter()
        .zip(want)
        .zip(["FL", "FR", "RL", "RR"])
        .filter(|((g, w), _)| !within(**g, **w, 0.5, 1e-5))
        .map(|((g, w), wheel)| format!("{wheel} {g:.2} N vs {w}"))
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!("{what} loads: {}", bad.join("; ")))
    }
}

/// The pneumatic static equilibrium against the reference, to the printed digits: the loads as
/// [`check_loads`], the pose (0.01 mm, 0.001 mrad) and the deflections (0.001 cm) within half a
/// unit of the last digit. Achieved: every figure rounds to the printed one (the closest, the FL
/// deflection 1.25551 cm against 1.256).
pub fn check_static(eq: &Equilibrium) -> Result<(), String> {
    let mut bad = Vec::new();
    if let Err(e) = check_loads("static", &eq.wheel_loads_n, &STATIC_LOADS_N) {
        bad.push(e);
    }
    let pose = [eq.heave_m * 1e3, eq.pitch_rad * 1e3, eq.roll_rad * 1e3];
    for ((name, got), (want, half)) in ["heave mm", "pitch mrad", "roll mrad"]
        .iter()
        .zip(pose)
        .zip(STATIC_POSE.iter().zip([0.005, 0.0005, 0.0005]))
    {
        if (got - want).abs() > half + 1e-9 {
            bad.push(format!("{name} {got:.5} vs {want}"));
        }
    }
    for (i, (got, want)) in eq
        .deflections_m
        .iter()
        .zip(STATIC_DEFLECTIONS_CM)
        .enumerate()
    {
        let got = got * 100.0;
        if (got - want).abs() > 0.0005 + 1e-9 {
            bad.push(format!("deflection {i} {got:.5} cm vs {want}"));
        }
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!("static equilibrium: {}", bad.join("; ")))
    }
}
