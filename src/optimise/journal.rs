//! The optimisation journal: JSON lines, a header then one entry per evaluation, flushed as it
//! goes, so that a killed run can resume (`tirelab study FILE --resume`) and give the same
//! result as an uninterrupted one.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, InputError};

/// What a journal belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JournalHeader {
    pub tirelab_journal: u32,
    pub study: String,
    pub run: String,
    pub optimiser: String,
    pub seed: u64,
    /// Fingerprint of the run's resolved problem (design space, constraints, objective, budget).
    pub fingerprint: String,
}

/// One evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JournalEntry {
    pub index: usize,
    /// The optimiser's point (normalised).
    pub proposed: Vec<f64>,
    /// The simulated point: `proposed` projected onto the feasible set.
    pub projected: Vec<f64>,
    pub projection_distance: f64,
    /// `null` for a failed simulation (an infinite cost).
    pub objective: Option<f64>,
    pub mean_gamma_rms_ms2: Option<f64>,
    pub gamma_rms_ms2: Vec<f64>,
    pub failed: Option<String>,
    pub time_s: f64,
    /// Total constraint violation of the simulated design (absent: feasible, or a journal
    /// written before black-box constraints) [issue 9].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub violation: Option<f64>,
    /// The constraints that failed (absent when none did).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed_constraints: Option<Vec<String>>,
    /// Every black-box-checked constraint (name, value, limit, margin), for the surrogate's
    /// constraint models; absent for problems without constraints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraints: Option<Vec<crate::constraints::envelope::ConstraintValue>>,
}

impl JournalEntry {
    /// Total violation (0 when feasible).
    pub fn violation(&self) -> f64 {
        self.violation.unwrap_or(0.0)
    }

    /// Whether this evaluation is feasible (simulated, no constraint violated).
    pub fn feasible(&self) -> bool {
        self.objective.is_some() && self.violation() <= 0.0
    }
}

/// An open journal being written.
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    /// Start the journal at `path` with `header` (entries are appended as they are evaluated
    /// or replayed).
    pub fn create(path: &Path, header: &JournalHeader) -> Result<Journal, Error> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let mut file = File::create(path).map_err(|e| Error::io(path, e))?;
        let text = serde_json::to_string(header).expect("serialisable") + "\n";
        file.write_all(text.as_bytes())
            .map_err(|e| Error::io(path, e))?;
        Ok(Journal {
            path: path.to_path_buf(),
            file,
        })
    }

    pub fn append(&mut self, e: &JournalEntry) -> Result<(), Error> {
        let line = serde_json::to_string(e).expect("serialisable") + "\n";
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|err| Error::io(&self.path, err))
    }
}

/// Read a journal for resuming: the header must match; a truncated last line is dropped with a
/// warning on standard error; any other bad line is an error naming the line. A missing journal
/// is an empty one.
pub fn read(path: &Path, expected: &JournalHeader) -> Result<Vec<JournalEntry>, Error> {
    let src = path.display().to_string();
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(vec![]),
        Err(e) => return Err(Error::io(path, e)),
    };
    let text = {
        let mut s = String::new();
        for line in BufReader::new(file).lines() {
            s += &line.map_err(|e| Error::io(path, e))?;
            s.push('\n');
        }
        s
    };
    let raw = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let complete_last = raw.last() == Some(&b'\n');
    let lines: Vec<&str> = text.lines().collect();
    let Some(first) = lines.first() else {
        return Err(InputError::new("line 1", "", "empty journal: no header")
            .in_source(&src)
            .into());
    };
    let header: JournalHeader = serde_json::from_str(first).map_err(|e| {
        InputError::new("line 1", "", format!("not a tirelab journal header: {e}")).in_source(&src)
    })?;
    if &header != expected {
        return Err(InputError::new(
            "header",
            format!("study {} run {} ({}, seed {})", header.study, header.run, header.optimiser, header.seed),
            format!(
                "this journal belongs to another study or run (expected study {} run {} ({}, seed {}), same problem)",
                expected.study, expected.run, expected.optimiser, expected.seed
            ),
        )
        .in_source(&src)
        .into());
    }
    let mut entries = vec![];
    for (i, line) in lines.iter().enumerate().skip(1) {
        match serde_json::from_str::<JournalEntry>(line) {
            Ok(e) if e.index == entries.len() => entries.push(e),
            Ok(e) => {
                return Err(InputError::new(
                    format!("line {}", i + 1),
                    e.index,
                    format!("entry index out of sequence (expected {})", entries.len()),
                )
                .in_source(&src)
                .into())
            }
            Err(err) => {
                let last = i + 1 == lines.len();
                if last && (!complete_last || err.is_eof()) {
                    eprintln!(
                        "warning: {src}: line {}: truncated last entry dropped",
                        i + 1
                    );
                    break;
                }
                return Err(InputError::new(
                    format!("line {}", i + 1),
                    "",
                    format!("bad journal entry: {err}"),
                )
                .in_source(&src)
                .into());
            }
        }
    }
    Ok(entries)
}
