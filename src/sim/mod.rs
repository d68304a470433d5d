//! Simulation: model (state, right-hand side), static equilibrium, integrators, runs, modes;
//! runs on a random floor, in the time domain and linearised in the frequency domain.

pub mod equilibrium;
pub mod floor;
pub mod integrate;
pub mod lanes;
pub mod mast;
pub mod model;
pub mod modes;
pub mod run;
pub mod spectral;

pub use equilibrium::Equilibrium;
pub use integrate::{IntegrationStats, Method};
pub use model::TruckModel;
pub use run::{simulate, simulate_from, Response, RhsCalls, SimParams, TAIL_TOLERANCE_FACTOR};

/// The cases of the tests that hold a run's AVX2 compilation to the baseline's bits
/// (`run`, `mast`): each built-in tire set's truck with its equilibrium, each at low, middle and
/// high speed. Empty on a CPU without AVX2 (said on stderr): only the baseline then runs.
#[cfg(all(test, target_arch = "x86_64"))]
pub(crate) fn avx2_bit_cases() -> Vec<(String, TruckModel, Equilibrium)> {
    use crate::road::Course;
    use crate::tire::TireSet;
    use crate::vehicle::Vehicle;
    if !std::is_x86_feature_detected!("avx2") {
        eprintln!("this CPU has no AVX2: only the baseline compilation runs");
        return vec![];
    }
    // The truck and its payload as one rigid body, as `Truck::model` builds it (the simulator
    // sits below the truck: it does not import it).
    let vehicle = Vehicle::fd20().combined();
    let mut cases = vec![];
    for name in ["pneumatic", "solid", "mixed"] {
        let tires = TireSet::builtin(name).unwrap();
        let eq = equilibrium::solve(&TruckModel::new(
            &vehicle,
            &tires,
            &Course::flat(),
            1.0 / 3.6,
        ))
        .unwrap();
        for v in [2.0, 7.0, 15.0] {
            cases.push((
                format!("{name} at {v} km/h"),
                TruckModel::new(&vehicle, &tires, &Course::single_obstacle(), v / 3.6),
                eq,
            ));
        }
    }
    cases
}
