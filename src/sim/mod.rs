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
