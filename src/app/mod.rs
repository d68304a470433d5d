//! The application layer: one function per workflow, under every front end.
//!
//! The command line (`src/cli/`) and the Python binding (`python/src/lib.rs`) only translate
//! their arguments into the requests of this module and print or convert what comes back. Every
//! check of a request — paths, threads and `RAYON_NUM_THREADS`, integrator settings, the RK4
//! step against the truck's fastest mode, speeds, shards and the scheduler's environment —
//! happens here, once, so that whatever one front end accepts, refuses or computes, the other
//! accepts, refuses or computes the same way.
//!
//! | workflow | function | request |
//! |---|---|---|
//! | one run at one speed | [`simulate::simulate`] | [`simulate::SimulateRequest`] |
//! | a speed sweep | [`simulate::sweep`] | [`simulate::SweepRequest`] |
//! | modes of the linearised truck | [`statics::modes`] | [`truck::TruckRequest`] |
//! | tilt-table stability | [`statics::stability`] | [`statics::StabilityRequest`] |
//! | tire and vehicle templates | [`statics::tire_show`], [`statics::tire_list`], [`statics::tire_linearise`], [`statics::vehicle_show`] | names |
//! | a study file (with shards, resume, lock) | [`study::study`] | [`study::StudyRequest`] |
//! | merging shard folders | [`study::merge`] | folders |
//! | the design problem of a study run | [`problem::load`], [`problem::score`] | [`problem::ProblemRequest`] |
//! | global sensitivity | [`sensitivity::sensitivity`] | [`sensitivity::SensitivityRequest`] |
//! | the browser report of a results folder | [`report::report`] | a folder |
//! | model discrepancy, synthetic sets, the benchmark | [`discrepancy::discrepancy`], [`discrepancy::synth`], [`discrepancy::benchmark`] | their requests |
//!
//! A request names its fields the way its front end spells them ([`Front`]): an error about
//! `step_ms` reads `command line: --step-ms = 0: ...` from the CLI and `step_ms = 0: ...` from
//! Python.
//!
//! ```
//! use tirelab::app::{self, Front};
//!
//! // The pneumatic truck at 10 km/h, as `tirelab simulate --speed 10` runs it.
//! let req = app::simulate::SimulateRequest::new(Front::Python, "pneumatic", 10.0);
//! let out = app::simulate::simulate(&req).unwrap();
//! assert!(out.report.criteria.gamma_rms_ms2 > 4.0 && out.report.criteria.gamma_rms_ms2 < 5.0);
//! ```

pub mod discrepancy;
pub mod numerics;
pub mod problem;
pub mod report;
pub mod sensitivity;
pub mod simulate;
pub mod statics;
pub mod study;
pub mod truck;

use std::path::{Path, PathBuf};

use crate::error::{Error, InputError};

pub use numerics::{Integrator, Numerics};

/// Which front end a request comes from: it decides only how fields are named in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Front {
    /// `tirelab` on the command line: fields are flags (`--step-ms`), the source is
    /// `command line`.
    Cli,
    /// The Python package: fields are keyword arguments (`step_ms`), no source prefix.
    Python,
}

impl Front {
    /// A request field (`step_ms`, `payload_kg`) as this front end spells it.
    pub fn arg(self, key: &str) -> String {
        match self {
            Front::Cli => format!("--{}", key.replace('_', "-")),
            Front::Python => key.to_string(),
        }
    }

    /// Where a bad argument is said to come from.
    pub fn source(self) -> &'static str {
        match self {
            Front::Cli => "command line",
            Front::Python => "",
        }
    }

    /// A bad value of the request field `key`.
    pub fn bad(self, key: &str, value: impl std::fmt::Display, reason: impl Into<String>) -> Error {
        self.named(InputError::new(self.arg(key), value, reason))
    }

    /// An error about an argument, given the front end's source.
    pub fn named(self, e: InputError) -> Error {
        e.in_source(self.source()).into()
    }

    /// An error the library raised under the key `key` (a check that names its field with a
    /// placeholder), renamed to the request field.
    pub fn rename(self, key: &str, e: InputError) -> Error {
        self.named(InputError {
            field: self.arg(key),
            ..e
        })
    }
}

/// Lock the output folder `dir` and claim it for an output of `kind`
/// ([`crate::fsutil::lock_output`]), a refusal naming the request's field (`--out`, `out`).
pub(crate) fn lock_output(
    front: Front,
    dir: &Path,
    kind: crate::fsutil::OutputKind,
) -> Result<(crate::fsutil::DirLock, crate::fsutil::Claim), Error> {
    crate::fsutil::lock_output(dir, kind).map_err(|e| match e {
        Error::Input(i) if i.field == "--out" && i.source.is_empty() => front.rename("out", i),
        e => e,
    })
}

/// The output folder of a run: the request's, else `results/<default>`.
pub fn out_dir(out: Option<&Path>, default: impl AsRef<Path>) -> PathBuf {
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("results").join(default))
}
