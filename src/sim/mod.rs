//! Simulation: model (state, right-hand side), static equilibrium, integrators, runs, modes.

pub mod equilibrium;
pub mod integrate;
pub mod lanes;
pub mod mast;
pub mod model;
pub mod modes;
pub mod run;

pub use equilibrium::Equilibrium;
pub use integrate::{IntegrationStats, Method};
pub use model::TruckModel;
pub use run::{simulate, simulate_from, Response, SimParams, TAIL_TOLERANCE_FACTOR};
