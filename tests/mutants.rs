//! A test of the tests: trucks that are wrong by a small, plausible amount (a parameter 2 % off,
//! the accelerometer 2 cm away, a shape factor or a shock advance slightly perturbed) must each
//! fail a γRMS reference check of tests/common/reference.rs, the same checks tests/reference.rs
//! passes on the nominal truck. The reference figures would then catch an implementation that
//! got the model this wrong (docs/testing/tolerances.md#mutants).
//!
//! Each mutant is built through public parameters (`Vehicle`, `TireSet` fields), and the test
//! asserts which checks catch it: the per-speed table must, and a change in which checks catch a
//! mutant (a tolerance loosened, a check made hollow) fails the test. Cost: one pneumatic sweep
//! (14 runs) per mutant.
//!
//! Run: `cargo test --release --test mutants -- --nocapture` (prints each mutant's γRMS change).

#[path = "common/reference.rs"]
mod reference;

use reference::*;
use tirelab::tire::{ShapeFactor, Tire, TireSet};
use tirelab::truck::Truck;
use tirelab::vehicle::Vehicle;

/// The reference checks of the pneumatic truck.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Check {
    /// The 14 per-speed γRMS (`check_per_speed`).
    PerSpeed,
    /// The mean γRMS 3.099 (`check_mean`).
    Mean,
    /// The critical speed 10 km/h (`check_critical_speed`).
    Critical,
    /// The static loads, pose and deflections (`check_static`): a tripwire, not a γRMS check.
    Static,
}
use Check::*;

/// The checks that fail on this truck, with its sweep.
fn failing(t: &Truck) -> (Vec<Check>, tirelab::SweepResult) {
    let s = sweep(t);
    let mut failed = Vec::new();
    if check_per_speed(&s, &PNEUMATIC_PER_SPEED).is_err() {
        failed.push(PerSpeed);
    }
    if check_mean("pneumatic", &s, SET_MEANS[0].1).is_err() {
        failed.push(Mean);
    }
    if check_critical_speed("pneumatic", &s, 10.0).is_err() {
        failed.push(Critical);
    }
    if check_static(&s.equilibrium).is_err() {
        failed.push(Static);
    }
    (failed, s)
}

fn scaled(shape: &ShapeFactor, k: f64) -> ShapeFactor {
    let c: Vec<f64> = shape.coefficients().iter().map(|a| a * k).collect();
    ShapeFactor::new(&c).unwrap()
}

/// The nominal truck with `f` applied to its vehicle and tire set.
fn mutant(f: impl Fn(&mut Vehicle, &mut TireSet)) -> Truck {
    let mut v = Vehicle::fd20();
    let mut t = TireSet::builtin("pneumatic").unwrap();
    f(&mut v, &mut t);
    Truck::new(v, t).unwrap()
}

type Mutation = fn(&mut Vehicle, &mut TireSet);

fn front(t: &mut TireSet) -> &mut Tire {
    &mut t.front
}

fn rear(t: &mut TireSet) -> &mut Tire {
    &mut t.rear
}

/// (name, mutation, the checks that must catch it). The expected lists are the measured ones
/// (docs/testing/tolerances.md#mutants); every list holds `PerSpeed`.
const MUTANTS: [(&str, Mutation, &[Check]); 18] = [
    (
        "front damping +2 %",
        |_, t| front(t).damping_n_s_per_m *= 1.02,
        &[PerSpeed, Mean],
    ),
    (
        "front damping -2 %",
        |_, t| front(t).damping_n_s_per_m *= 0.98,
        &[PerSpeed, Mean],
    ),
    (
        "rear damping +2 %",
        |_, t| rear(t).damping_n_s_per_m *= 1.02,
        &[PerSpeed, Mean],
    ),
    (
        "rear damping -2 %",
        |_, t| rear(t).damping_n_s_per_m *= 0.98,
        &[PerSpeed, Mean],
    ),
    (
        "seat 2 cm left",
        |v, _| v.seat_left_of_cog_m += 0.02,
        &[PerSpeed, Mean],
    ),
    (
        "seat 2 cm right",
        |v, _| v.seat_left_of_cog_m -= 0.02,
        &[PerSpeed, Mean],
    ),
    (
        "seat 2 cm forward",
        |v, _| v.seat_forward_of_cog_m += 0.02,
        &[PerSpeed, Mean],
    ),
    (
        "seat 2 cm back",
        |v, _| v.seat_forward_of_cog_m -= 0.02,
        &[PerSpeed],
    ),
    (
        "front upper shape factor x0.98",
        |_, t| front(t).upper_shape = scaled(&front(t).upper_shape, 0.98),
        &[PerSpeed, Mean],
    ),
    (
        "rear upper shape factor x0.98",
        |_, t| rear(t).upper_shape = scaled(&rear(t).upper_shape, 0.98),
        &[PerSpeed, Mean],
    ),
    (
        "front shock advance +2 %",
        |_, t| front(t).shock_advance_m *= 1.02,
        &[PerSpeed, Mean],
    ),
    (
        "rear shock advance +2 %",
        |_, t| rear(t).shock_advance_m *= 1.02,
        &[PerSpeed, Mean],
    ),
    (
        "pitch inertia +2 %",
        |v, _| v.pitch_inertia_kg_m2 *= 1.02,
        &[PerSpeed, Mean],
    ),
    (
        "pitch inertia -2 %",
        |v, _| v.pitch_inertia_kg_m2 *= 0.98,
        &[PerSpeed, Mean],
    ),
    (
        "roll inertia +2 %",
        |v, _| v.roll_inertia_kg_m2 *= 1.02,
        &[PerSpeed, Mean],
    ),
    (
        "roll inertia -2 %",
        |v, _| v.roll_inertia_kg_m2 *= 0.98,
        &[PerSpeed, Mean],
    ),
    (
        "mass +2 %",
        |v, _| v.mass_kg *= 1.02,
        &[PerSpeed, Mean, Static],
    ),
    (
        "mass -2 %",
        |v, _| v.mass_kg *= 0.98,
        &[PerSpeed, Mean, Static],
    ),
];

/// The control: the nominal truck passes every check, so a failure below is the mutation's.
#[test]
fn the_nominal_truck_passes_every_check() {
    let (failed, _) = failing(&truck("pneumatic"));
    assert!(failed.is_empty(), "nominal truck fails {failed:?}");
}

#[test]
fn every_mutant_fails_a_gamma_rms_reference_check() {
    let nominal = sweep(&truck("pneumatic"));
    let mut wrong = Vec::new();
    println!("mutant | Δmean % | Δworst % (km/h) | caught by | caught at the former 3 % / 1 %");
    for (name, mutation, expected) in MUTANTS {
        let (failed, s) = failing(&mutant(mutation));
        let d_mean = 100.0 * (s.mean_gamma_rms_ms2 / nominal.mean_gamma_rms_ms2 - 1.0);
        let (d_worst, at) = s
            .gamma_rms_ms2
            .iter()
            .zip(&nominal.gamma_rms_ms2)
            .zip(&s.speeds_kmh)
            .map(|((m, n), v)| (100.0 * (m / n - 1.0), *v))
            .fold(
                (0.0f64, 0.0),
                |a, b| if b.0.abs() > a.0.abs() { b } else { a },
            );
        // For the record (docs/testing/tolerances.md#mutants): would the former tolerances, 3 %
        // per speed and 1 % on the mean, have caught it?
        let former = s
            .gamma_rms_ms2
            .iter()
            .zip(PNEUMATIC_PER_SPEED)
            .any(|(g, r)| (g / r - 1.0).abs() > 0.03)
            || (s.mean_gamma_rms_ms2 / SET_MEANS[0].1 - 1.0).abs() > 0.01;
        println!("{name} | {d_mean:+.3} | {d_worst:+.3} ({at}) | {failed:?} | {former}");
        if !failed.contains(&PerSpeed) || failed != expected {
            wrong.push(format!(
                "{name}: caught by {failed:?}, expected {expected:?}"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
