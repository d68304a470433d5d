//! The command line's standard output and standard error, never panicking: a full or closed pipe
//! must not crash a run.
//!
//! `print!` panics when standard output is full or closed, and `eprintln!` when standard error
//! is. Every line the CLI prints goes through [`out`], which returns [`Error::BrokenPipe`] for a
//! closed pipe (`tirelab ... | head -1`: the CLI then ends quietly) and [`Error::Stdout`] for any
//! other failure (`> /dev/full`: one line on standard error, exit 1). Messages and warnings go
//! through [`note`], which drops what cannot be written: there is nowhere left to report it.

use std::io::Write;

use crate::error::Error;

/// Write `text` to standard output and flush it.
pub fn out(text: &str) -> Result<(), Error> {
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|_| o.flush())
        .map_err(stdout_error)
}

/// Map a standard-output write error.
pub fn stdout_error(e: std::io::Error) -> Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        Error::BrokenPipe
    } else {
        Error::Stdout(e)
    }
}

/// One line on standard error (a message or a warning); never panics.
pub fn note(line: &str) {
    let mut e = std::io::stderr().lock();
    let _ = writeln!(e, "{line}");
}
