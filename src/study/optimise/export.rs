//! The files an optimisation study exports beside its results: each recommended or front
//! design's tire set, and its seat when the design sets seat parameters (docs/model.md#seat).

use super::study::Run;
use crate::design::Design;
use crate::error::{Error, InputError};
use crate::tire::TireSet;

/// A file an optimisation study exports: a design's tire set, or the seat its seat variables
/// set (docs/model.md#seat).
#[derive(Debug, Clone)]
pub enum Export {
    /// A tire-set file (`tires/...`).
    Tires(Box<TireSet>),
    /// A seat file (`seats/...`).
    Seat(crate::seat::Seat),
}

impl Export {
    /// The file's text.
    pub fn to_toml(&self) -> String {
        match self {
            Export::Tires(t) => t.to_toml(),
            Export::Seat(s) => s.to_toml(),
        }
    }
}

/// Exported files: (path relative to the output folder, what it holds).
pub type Exports = Vec<(String, Export)>;

/// The seat of a design that sets seat parameters, named `name`.
pub(super) fn exported_seat(
    run: &Run,
    design: &Design,
    name: String,
) -> Result<crate::seat::Seat, Error> {
    let mut seat = run
        .problem
        .seat(&design.seat)
        .map_err(|e| InputError::new(format!("runs.{}", run.name), "seat", e))?;
    seat.name = name;
    Ok(seat)
}
