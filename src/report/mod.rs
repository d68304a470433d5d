//! Study reports: `results.json` (every number with its inputs and provenance), CSV tables, SVG
//! figures, a human-readable `report.md` that shows them and `report.html`, the same results to
//! explore in a browser ([`html`]). One file per study kind
//! (parametric studies, optimisations and their operating envelope, shift studies, the discrepancy
//! workflow);
//! the helpers they share live here.

mod discrepancy;
mod envelope;
pub mod html;
mod optimise;
mod parametric;
mod pareto;
mod shift;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Error;

pub use discrepancy::write_discrepancy;
pub use html::write_page;
pub use optimise::write_optimise;
pub use parametric::{results_json, runs_csv, summary_csv, write_study};
pub use shift::{shift_csv, write_shift};

/// Every report file is written atomically: a failed rerun leaves the previous one intact.
pub(crate) fn write_file(path: &Path, text: &str) -> Result<(), Error> {
    crate::fsutil::write_atomic(path, text.as_bytes())
}

/// Write `text` atomically to `dir/name` and list the file in `files` (the outputs a run
/// claims in its folder).
pub(crate) fn put(
    dir: &Path,
    files: &mut Vec<PathBuf>,
    name: &str,
    text: &str,
) -> Result<(), Error> {
    let p = dir.join(name);
    write_file(&p, text)?;
    files.push(p);
    Ok(())
}

/// A load law `c1 z + c2 z² + c3 z³` as text (z in cm, F in N).
pub(crate) fn law_text(l: &[f64; 3]) -> String {
    let mut t = format!("{:.0} z", l[0]);
    for (c, p) in [(l[1], "z²"), (l[2], "z³")] {
        if c != 0.0 {
            let _ = write!(t, " {} {:.0} {p}", if c < 0.0 { "−" } else { "+" }, c.abs());
        }
    }
    t
}
