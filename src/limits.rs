//! Plausible ranges of every numeric input, in one place, each with its reason [issue #8 §2-3].
//!
//! A value outside its range is bad input (exit 2, naming the field); it must never surface
//! later as "integrator step size underflow" or "diverged". Where a value is legal but
//! suspicious, the caller warns on standard error (see [`Limit::warn_outside`]).

use crate::error::InputError;

/// A closed range `[lo, hi]` with its unit and why it is what it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    pub lo: f64,
    pub hi: f64,
    pub unit: &'static str,
    /// Why: the physical or computational reason for the bounds.
    pub reason: &'static str,
    /// Optional "usual" range: inside the limit but outside this, a warning is printed.
    pub usual: Option<(f64, f64)>,
}

impl Limit {
    /// `value` if it is finite and inside `[lo, hi]`, else an error naming `field`.
    pub fn check(&self, field: &str, value: f64) -> Result<f64, InputError> {
        if !value.is_finite() {
            return Err(InputError::new(field, value, "must be a finite number"));
        }
        if value < self.lo || value > self.hi {
            return Err(InputError::new(
                field,
                value,
                format!(
                    "must be in [{}, {}] {} ({})",
                    self.lo, self.hi, self.unit, self.reason
                ),
            ));
        }
        Ok(value)
    }

    /// A warning line when `value` is legal but outside the usual range.
    pub fn warn_outside(&self, field: &str, value: f64) -> Option<String> {
        let (lo, hi) = self.usual?;
        (value < lo || value > hi).then(|| {
            format!(
                "warning: {field} = {value} {} is outside the usual range [{lo}, {hi}] ({})",
                self.unit, self.reason
            )
        })
    }
}

/// Travel speed of a run (km/h). Below 0.5 km/h a run lasts minutes of simulated time for
/// nothing (the record is the crossing time plus 2 s); above 30 km/h the model (no tire slip,
/// forklift truck) does not apply.
pub const SPEED_KMH: Limit = Limit {
    lo: 0.5,
    hi: 30.0,
    unit: "km/h",
    reason: "a forklift truck's travel speeds; the model has no tire slip",
    usual: None,
};
