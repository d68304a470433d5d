//! Cooperative cancellation (Ctrl-C). The CLI installs a signal handler that calls
//! [`request`]; long-running library loops (study batches, optimisation drivers, discrepancy
//! calibrations) call [`check`] between work items and stop with [`Error::Interrupted`], so
//! that journals stay consistent and no partial output file is written. The library never
//! installs a handler itself: a Python host or another program keeps its own signal policy
//! and may call [`request`] from its own handler.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::Error;

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Ask every running loop to stop at its next check.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Clear a previous request (a host that runs several jobs in one process).
pub fn reset() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// `Err(Error::Interrupted)` once a stop was requested. `what` names the interrupted work;
/// `resume` says how to continue it, if it can be resumed.
pub fn check(what: &str, resume: Option<&str>) -> Result<(), Error> {
    if requested() {
        Err(Error::Interrupted {
            what: what.to_string(),
            resume: resume.map(str::to_string),
        })
    } else {
        Ok(())
    }
}
