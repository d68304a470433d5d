//! Crate errors.
//!
//! Two families, following the style notes (Clarabel: "infeasible is a status, not an error"):
//! * [`InputError`]: bad user input (a file, a field, a value). Fatal, reported before any work,
//!   always naming where the bad value came from, the field and the value.
//! * [`SimError`]: a simulation that could not be carried out (no static equilibrium, divergence).
//!   It carries the physics: speed, time and wheel where known.
//!
//! Beside them, [`SensitivityError`]: a sensitivity analysis that could not give indices.

use std::fmt;
use std::path::PathBuf;

/// A bad input value: `<source>: <field> = <value>: <reason>`.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// Where the value came from (a file path, `--speeds`, `built-in`...).
    pub source: String,
    /// Dotted field path, e.g. `front.law.c1_n_per_cm`.
    pub field: String,
    /// The offending value as the user wrote it (or as parsed).
    pub value: String,
    /// Why it is rejected, with the valid range where there is one.
    pub reason: String,
}

impl InputError {
    /// An error on `field` holding `value`, with the reason it is rejected. The source is left
    /// empty, for the caller that knows it to attach with [`InputError::in_source`].
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        InputError {
            source: String::new(),
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Attach the source (file) if none was set yet.
    pub fn in_source(mut self, source: impl Into<String>) -> Self {
        if self.source.is_empty() {
            self.source = source.into();
        }
        self
    }

    /// Prefix the field path (`front` + `radius_m` -> `front.radius_m`).
    pub fn under(mut self, prefix: &str) -> Self {
        if self.field.is_empty() {
            self.field = prefix.to_string();
        } else if self.field.starts_with('[') {
            self.field = format!("{prefix}{}", self.field);
        } else if !prefix.is_empty() {
            self.field = format!("{prefix}.{}", self.field);
        }
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !self.source.is_empty() {
            write!(f, "{}: ", self.source)?;
        }
        if self.field.is_empty() {
            write!(f, "{}: {}", self.value, self.reason)
        } else if self.value.is_empty() {
            write!(f, "{}: {}", self.field, self.reason)
        } else {
            write!(f, "{} = {}: {}", self.field, self.value, self.reason)
        }
    }
}

impl std::error::Error for InputError {}

/// A simulation that could not be completed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The static problem has no solution with all four tires loaded (tire bottoms out, law too
    /// soft, negative stiffness...). Raised before any time integration.
    #[error("no static equilibrium: {reason}")]
    NoEquilibrium {
        /// What failed, in words (which tire bottoms out, "falls over"...): the message's tail.
        reason: String,
    },
    /// The state left the physical domain or became non-finite.
    #[error("simulation diverged at {speed_kmh} km/h, t = {time_s:.4} s{}: {reason}", wheel_suffix(.wheel))]
    Diverged {
        /// Forward speed of the run, km/h.
        speed_kmh: f64,
        /// Simulated time at which the state was found bad, s from the start of the record.
        time_s: f64,
        /// The wheel (`FL`, `FR`, `RL`, `RR`) whose contact went wrong, when one is to blame.
        wheel: Option<&'static str>,
        /// What was found (a non-finite state, a tire past its radius...).
        reason: String,
    },
    /// The adaptive integrator could not meet its tolerance.
    #[error("integrator step size underflow at {speed_kmh} km/h, t = {time_s:.6} s (step {step_s:.3e} s)")]
    StepSizeTooSmall {
        /// Forward speed of the run, km/h.
        speed_kmh: f64,
        /// Simulated time where the integrator stalled, s.
        time_s: f64,
        /// The step it had shrunk to, s (below the smallest step the controller allows).
        step_s: f64,
    },
}

fn wheel_suffix(w: &Option<&'static str>) -> String {
    match w {
        Some(w) => format!(", wheel {w}"),
        None => String::new(),
    }
}

/// A sensitivity analysis that could not give indices ([`crate::sensitivity`]; re-exported
/// there as `sensitivity::SensitivityError`). It lives here, beside the other error families,
/// so that this module depends on no analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// So many evaluations failed (simulations that did not complete) that too few rows or
    /// elementary effects are left to estimate the indices from.
    #[error("{failed} of {evaluations} evaluations failed, leaving {kept} {unit} (at least {needed} needed); first failure at u = {point:?}: {reason}")]
    TooManyFailures {
        /// How many evaluations failed.
        failed: usize,
        /// How many evaluations the design asked for.
        evaluations: usize,
        /// How many units (`unit`) survived the failures.
        kept: usize,
        /// The fewest units the estimator needs.
        needed: usize,
        /// What `kept` and `needed` count: Sobol "rows", or a Morris variable's "elementary
        /// effects of a variable".
        unit: &'static str,
        /// The first failed point, in the unit cube of the design variables (each in [0, 1]).
        point: Vec<f64>,
        /// Why that first evaluation failed.
        reason: String,
    },
    /// Every evaluation gave the same objective value: the variance is zero and the indices,
    /// which are fractions of it, are undefined.
    #[error("the objective does not vary over the region ({evaluations} evaluations, mean {mean}): no sensitivity index is defined")]
    NoVariance {
        /// How many evaluations were made.
        evaluations: usize,
        /// The one value they all gave, in the objective's unit.
        mean: f64,
    },
}

/// The crate error.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad user input; exit code 2.
    #[error("{0}")]
    Input(#[from] InputError),
    /// A simulation that could not be carried out.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A file or folder that could not be read (missing, unreadable); counted as bad input.
    #[error("{path}: {source}")]
    Io {
        /// The path that was being read.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// An output file could not be written (full disk, permissions...). Written atomically
    /// ([`crate::fsutil::write_atomic`]): the previous file, if any, is untouched.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The file that was being written.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// An output path whose parent (or itself, for a folder) is a file.
    #[error("{path}: is not a folder (a file of that name exists)")]
    NotAFolder {
        /// The path that should have been a folder.
        path: PathBuf,
    },
    /// Another tirelab run holds the output folder's lock ([`crate::fsutil::DirLock`]).
    #[error("{dir}: another tirelab run is writing into this folder (it holds {lock}); wait for it to finish or choose another --out")]
    Locked {
        /// The output folder.
        dir: PathBuf,
        /// The lock file inside it that the other run holds.
        lock: PathBuf,
    },
    /// Standard output could not be written (other than a closed pipe).
    #[error("standard output: cannot write: {0}")]
    Stdout(#[source] std::io::Error),
    /// Standard output is a closed pipe (`tirelab ... | head -1`): the reader wants no more;
    /// the CLI ends quietly with exit code 0.
    #[error("standard output: broken pipe")]
    BrokenPipe,
    /// A plot could not be drawn (the plotting back end failed).
    #[error("plot {path}: {reason}")]
    Plot {
        /// The image file being drawn.
        path: PathBuf,
        /// The back end's message.
        reason: String,
    },
    /// A simulation of a batch (study) failed; `context` names the file and the variant.
    #[error("{context}: {error}")]
    Run {
        /// The study file and the variant (configuration, speed) whose run failed.
        context: String,
        /// Why the run failed.
        error: SimError,
    },
    /// A sensitivity analysis that could not give indices (too many failed simulations, an
    /// objective that does not vary).
    #[error("sensitivity: {0}")]
    Sensitivity(#[from] SensitivityError),
    /// The user asked the run to stop (Ctrl-C); see [`crate::cancel`].
    #[error("interrupted: {what} stopped{}", resume_suffix(.resume))]
    Interrupted {
        /// The interrupted work, in words ("the discrepancy run", a study's name...).
        what: String,
        /// How to continue it, when it can be resumed (appended after "; "); `None` prints
        /// "(nothing was written)".
        resume: Option<String>,
    },
}

fn resume_suffix(r: &Option<String>) -> String {
    match r {
        Some(r) => format!("; {r}"),
        None => " (nothing was written)".into(),
    }
}

impl Error {
    /// Process exit code: 2 for bad input, 130 for an interrupt, 0 for a closed output pipe,
    /// 1 for everything else (a failed write, a failed simulation).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) => 2,
            Error::Sim(SimError::NoEquilibrium { .. }) => 2,
            // A file that cannot be read is bad input too.
            Error::Io { .. } => 2,
            Error::NotAFolder { .. } | Error::Locked { .. } => 2,
            Error::BrokenPipe => 0,
            // The conventional code of a process ended by SIGINT (128 + 2).
            Error::Interrupted { .. } => 130,
            _ => 1,
        }
    }

    /// A failed write of `path`.
    pub fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Write {
            path: path.into(),
            source,
        }
    }

    /// A failed read of `path` (reported as bad input, exit code 2).
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// The crate's result type; the error defaults to [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The OS's reason for an I/O error, without the "(os error N)" suffix and in lower case:
/// "no such file or directory", "file name too long", "not a directory"...
pub fn os_reason(e: &std::io::Error) -> String {
    let s = e.to_string();
    let s = match s.find(" (os error") {
        Some(i) => &s[..i],
        None => &s[..],
    };
    // Lower-case the first letter: the reason follows a colon in a one-line message.
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_lowercase().chain(c).collect(),
        None => String::new(),
    }
}

/// Whether a command-line argument names a file rather than a built-in (a tire set, `fd20`):
/// it has a path separator or ends in `.toml`.
pub fn looks_like_path(arg: &str) -> bool {
    arg.contains('/') || arg.contains(std::path::MAIN_SEPARATOR) || arg.ends_with(".toml")
}

/// Check a value is finite and strictly positive.
pub fn require_positive(field: &str, value: f64) -> Result<f64, InputError> {
    if !value.is_finite() {
        return Err(InputError::new(field, value, "must be a finite number"));
    }
    if value <= 0.0 {
        return Err(InputError::new(field, value, "must be > 0"));
    }
    Ok(value)
}

/// Check a value is finite and >= 0.
pub fn require_nonnegative(field: &str, value: f64) -> Result<f64, InputError> {
    if !value.is_finite() {
        return Err(InputError::new(field, value, "must be a finite number"));
    }
    if value < 0.0 {
        return Err(InputError::new(field, value, "must be >= 0"));
    }
    Ok(value)
}

/// Check a value is finite.
pub fn require_finite(field: &str, value: f64) -> Result<f64, InputError> {
    if !value.is_finite() {
        return Err(InputError::new(field, value, "must be a finite number"));
    }
    Ok(value)
}
