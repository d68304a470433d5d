//! Optimisation studies (`kind = "optimise"`): a design problem (design space, constraints,
//! objective) and one or more optimisation runs (optimiser, seed, budget), each of which may
//! override parts of the problem. The outcome: the recommended tire laws with their certificates.
//!
//! One way through the files: the study file as written (`schema.rs`) is validated
//! (`validation.rs`) into an [`OptimiseStudy`] (`study.rs`); running it (`run.rs`) gives the
//! reference's figures and one [`RunItem`] per run, which [`assemble`] (`results.rs`) turns into
//! the [`OptimiseResults`], with a multi-objective study's Pareto front ([`front`]) and the
//! files it exports (`export.rs`).

mod export;
pub mod front;
mod results;
mod run;
mod schema;
mod study;
mod validation;

pub use export::{Export, Exports};
pub use results::{
    assemble, pool_robust, CaseResult, OptimiseResults, Recommended, ReferenceResult,
    RobustComparison, RobustRun, RunItem, RunReport,
};
pub use run::{reference, run, run_one, truck_stability};
pub use schema::{RawObjective, RawOptimiseStudy, RawProblem, RawRun};
pub(crate) use study::fnv;
pub use study::{OptimiseStudy, Run};
pub use validation::{validate_load_cases, validate_objectives, MAX_OBJECTIVES};
