//! The browser report of a finished results folder (`tirelab report DIR`, `tirelab.report`):
//! `report.html` made again from the folder's files, without simulating (src/report/html).

use std::path::{Path, PathBuf};

use crate::error::{Error, InputError};

use super::Front;

/// Write `dir/report.html` from the results folder `dir` (a study's, a merge's, a sensitivity
/// analysis's, a discrepancy run's or a calibration check's); returns its path.
pub fn report(front: Front, dir: &Path) -> Result<PathBuf, Error> {
    let field = match front {
        Front::Cli => "DIR",
        Front::Python => "dir",
    };
    if !dir.is_dir() {
        let why = if dir.exists() {
            "expected a results folder, not a file"
        } else {
            "no such folder; expected a results folder"
        };
        return Err(front.named(InputError::new(field, dir.display(), why)));
    }
    // Not while a run writes the folder: its results and journals would be half-way. (A folder
    // without results gets no lock file: the page's own check refuses it.)
    let results = ["results.json", "sensitivity.json", "calibration.json"];
    let _lock = if results.iter().any(|f| dir.join(f).is_file()) {
        Some(crate::fsutil::lock_dir(dir)?)
    } else {
        None
    };
    crate::report::write_page(dir).map_err(|e| match e {
        Error::Input(i) if i.field == "DIR" && i.source.is_empty() => front.named(InputError {
            field: field.into(),
            ..i
        }),
        e => e,
    })
}
