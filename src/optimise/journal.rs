//! The optimisation journal: JSON lines, a header then one entry per evaluation, flushed as it
//! goes, so that a killed run can resume (`tirelab study FILE --resume`) and give the same
//! result as an uninterrupted one.
//!
//! A resume appends: the file is cut after its last complete entry (a line half-written by a
//! killed run is dropped) and new entries follow, so killing a resume at any point loses nothing
//! that was journaled. The header names every input that changes a result, each
//! with a hash of its content, so that a resume after any of them changed is refused with the
//! name of what changed. Every line carries a checksum ([`crate::checksum`]): a line edited
//! or damaged after it was written is refused, not replayed.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::checksum::Unsealed;
use crate::error::{Error, InputError};

/// The journal format this tirelab reads and writes (2: per-input content hashes; 3: a
/// checksum on every line).
pub const JOURNAL_VERSION: u32 = 3;

/// One input of a run and the hash of its content.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputHash {
    /// What the input is: `study file`, `vehicle file`, `tire file`, `reference tire file`,
    /// `model file`, `simulation settings`, `tirelab version`.
    pub input: String,
    /// Where it came from (a path as the study names it, a built-in's name, the CLI flags).
    pub source: String,
    /// FNV-1a 64 of its content (resolved values included), hex.
    pub hash: String,
}

/// What a journal belongs to.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JournalHeader {
    /// The journal format version, [`JOURNAL_VERSION`]; the first key of the header line.
    pub tirelab_journal: u32,
    /// Name of the study.
    pub study: String,
    /// Name of the run within the study.
    pub run: String,
    /// The run's optimiser.
    pub optimiser: String,
    /// The run's seed.
    pub seed: u64,
    /// Fingerprint of the run's resolved problem (design space, constraints, objective, budget).
    pub fingerprint: String,
    /// Every input that changes a result, by content.
    pub inputs: Vec<InputHash>,
}

/// One evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JournalEntry {
    /// Position of the evaluation in the run, from 0.
    pub index: usize,
    /// The optimiser's point (normalised).
    pub proposed: Vec<f64>,
    /// The simulated point: `proposed` projected onto the feasible set.
    pub projected: Vec<f64>,
    /// Distance from `proposed` to `projected` (normalised metric).
    pub projection_distance: f64,
    /// `null` for a failed simulation (an infinite cost).
    pub objective: Option<f64>,
    /// Mean γRMS of the first load case (m/s²), when simulated.
    pub mean_gamma_rms_ms2: Option<f64>,
    /// γRMS per speed of the first load case (m/s²).
    pub gamma_rms_ms2: Vec<f64>,
    /// Why the simulation failed, when it did.
    pub failed: Option<String>,
    /// Wall-clock time of the projection and evaluation (s).
    pub time_s: f64,
    /// Total constraint violation of the simulated design (absent: feasible, or a journal
    /// written before black-box constraints).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub violation: Option<f64>,
    /// The constraints that failed (absent when none did).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed_constraints: Option<Vec<String>>,
    /// Every black-box-checked constraint (name, value, limit, margin), for the surrogate's
    /// constraint models; absent for problems without constraints.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraints: Option<Vec<crate::constraints::envelope::ConstraintValue>>,
    /// The named objectives of a multi-objective problem, as measured (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objectives: Option<Vec<f64>>,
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

/// A journal read back for resuming.
#[derive(Debug, Clone, Default)]
pub struct Replay {
    /// The complete entries, in order.
    pub entries: Vec<JournalEntry>,
    /// Byte offset of the end of the header line (`ends[0]`) and of each entry's line
    /// (`ends[i + 1]`): where the file is cut to keep the first `i` entries.
    pub ends: Vec<u64>,
}

/// An open journal being written.
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    /// Start a fresh journal at `path` with `header` (an existing one is replaced).
    pub fn create(path: &Path, header: &JournalHeader) -> Result<Journal, Error> {
        crate::fsutil::ensure_dir(path.parent().unwrap_or(Path::new("")))?;
        let mut file = File::create(path).map_err(|e| Error::write(path, e))?;
        let text =
            crate::checksum::seal(&serde_json::to_string(header).expect("serialisable")) + "\n";
        file.write_all(text.as_bytes())
            .and_then(|_| file.flush())
            .map_err(|e| Error::write(path, e))?;
        Ok(Journal {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Continue the journal at `path` after its first `keep` bytes (the end of its last
    /// complete entry, [`Replay::ends`]); what follows (a truncated line) is cut off.
    pub fn append_after(path: &Path, keep: u64) -> Result<Journal, Error> {
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::write(path, e))?;
        let mut j = Journal {
            path: path.to_path_buf(),
            file,
        };
        j.truncate(keep)?;
        Ok(j)
    }

    /// Cut the journal to its first `len` bytes (appends go on from there).
    pub fn truncate(&mut self, len: u64) -> Result<(), Error> {
        self.file
            .set_len(len)
            .and_then(|_| self.file.sync_data())
            .map_err(|e| Error::write(&self.path, e))
    }

    /// Append one entry as a JSON line, flushed at once (a killed run loses at most the line being
    /// written, which resuming cuts off).
    pub fn append(&mut self, e: &JournalEntry) -> Result<(), Error> {
        let line = crate::checksum::seal(&serde_json::to_string(e).expect("serialisable")) + "\n";
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|err| Error::write(&self.path, err))
    }
}

/// Why `found` (a journal's header) does not belong to `expected`, naming what changed.
fn mismatch(found: &JournalHeader, expected: &JournalHeader) -> Option<InputError> {
    if (&found.study, &found.run, &found.optimiser, found.seed)
        != (
            &expected.study,
            &expected.run,
            &expected.optimiser,
            expected.seed,
        )
    {
        return Some(InputError::new(
            "header",
            format!("study {} run {} ({}, seed {})", found.study, found.run, found.optimiser, found.seed),
            format!(
                "this journal belongs to another study or run (expected study {} run {} ({}, seed {}))",
                expected.study, expected.run, expected.optimiser, expected.seed
            ),
        ));
    }
    for want in &expected.inputs {
        let same = found
            .inputs
            .iter()
            .find(|i| i.input == want.input)
            .is_some_and(|i| i.hash == want.hash);
        if !same {
            let what = if want.input == "tirelab version" {
                format!("the tirelab version ({})", want.source)
            } else if want.source.is_empty() {
                format!("the {}", want.input)
            } else {
                format!("the {} {}", want.input, want.source)
            };
            return Some(InputError::new(
                "header",
                "",
                format!("{what} changed since this journal was written; run without --resume to start afresh"),
            ));
        }
    }
    if let Some(gone) = found
        .inputs
        .iter()
        .find(|i| !expected.inputs.iter().any(|w| w.input == i.input))
    {
        return Some(InputError::new(
            "header",
            "",
            format!(
                "the study no longer names the {} {} it was journaled with; run without --resume to start afresh",
                gone.input, gone.source
            ),
        ));
    }
    (found.fingerprint != expected.fingerprint).then(|| {
        InputError::new(
            "header",
            "",
            format!(
                "the problem of run {} (design space, constraints, objective, budget) changed since this journal was written; run without --resume to start afresh",
                expected.run
            ),
        )
    })
}

/// The evaluation a journal line holds (`evaluation 7`), as far as it can be read.
fn entry_of(line: &str) -> String {
    serde_json::from_str::<serde_json::Value>(line.trim_end())
        .ok()
        .and_then(|v| v.get("index").and_then(|k| k.as_u64()))
        .map_or("an evaluation whose index cannot be read".into(), |k| {
            format!("evaluation {k}")
        })
}

/// Read a journal for resuming: the header must match `expected` (else an error naming what
/// changed); a truncated last line is dropped with a warning on standard error; any other bad
/// line is an error naming the line. A missing journal is an empty one (`None`).
pub fn read(path: &Path, expected: &JournalHeader) -> Result<Option<Replay>, Error> {
    read_with(path, expected, "run without --resume to start afresh")
}

/// [`read`], saying `redo` (how to start afresh) when a line's checksum fails: a merge reads a
/// shard's journals, which only a rerun of the shard can mend.
pub fn read_with(
    path: &Path,
    expected: &JournalHeader,
    redo: &str,
) -> Result<Option<Replay>, Error> {
    let src = path.display().to_string();
    let raw = match std::fs::read(path) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io(path, e)),
    };
    let bad = |line: usize, reason: String| -> Error {
        InputError::new(format!("line {line}"), "", reason)
            .in_source(&src)
            .into()
    };
    // Lines with the offset of their end (after the newline; the file's end for a last line
    // without one).
    let mut lines = vec![];
    let mut start = 0usize;
    while start < raw.len() {
        let end = raw[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(raw.len(), |p| start + p + 1);
        lines.push((&raw[start..end], end as u64, raw[end - 1] == b'\n'));
        start = end;
    }
    let Some(&(first, header_end, header_complete)) = lines.first() else {
        return Err(bad(1, "empty journal: no header".into()));
    };
    if !header_complete {
        // Killed while writing its header: nothing was journaled yet.
        crate::console::note(&format!(
            "warning: {src}: line 1: truncated header, the journal starts afresh"
        ));
        return Ok(None);
    }
    let first = String::from_utf8_lossy(first);
    // The format first: an older journal's header has other fields (and format 2 no checksum).
    let value: serde_json::Value = match crate::checksum::unseal(&first) {
        Unsealed::Valid(t) => serde_json::from_str(&t)
            .map_err(|e| bad(1, format!("not a tirelab journal header: {e}")))?,
        other => match serde_json::from_str::<serde_json::Value>(first.trim_end()) {
            Ok(v)
                if v.get("tirelab_journal").and_then(|v| v.as_u64())
                    != Some(u64::from(expected.tirelab_journal)) =>
            {
                v
            }
            Ok(_) => return Err(crate::checksum::refused(&src, 1, other, "the header", redo)),
            Err(e) => return Err(bad(1, format!("not a tirelab journal header: {e}"))),
        },
    };
    let version = value.get("tirelab_journal").and_then(|v| v.as_u64());
    if version != Some(u64::from(expected.tirelab_journal)) {
        return Err(InputError::new(
            "tirelab_journal",
            version.map_or("none".into(), |v| v.to_string()),
            format!(
                "this tirelab resumes journal format {} only; run without --resume to start afresh",
                expected.tirelab_journal
            ),
        )
        .in_source(&src)
        .into());
    }
    let header: JournalHeader = serde_json::from_value(value)
        .map_err(|e| bad(1, format!("not a tirelab journal header: {e}")))?;
    if let Some(e) = mismatch(&header, expected) {
        return Err(e.in_source(&src).into());
    }
    let mut replay = Replay {
        entries: vec![],
        ends: vec![header_end],
    };
    for (i, &(bytes, end, complete)) in lines.iter().enumerate().skip(1) {
        let text = std::str::from_utf8(bytes).map_err(|e| e.to_string());
        // A complete line must carry its checksum; a torn last one is dropped below.
        let text = match text {
            Ok(t) if complete => match crate::checksum::unseal(t) {
                Unsealed::Valid(c) => Ok(c),
                other => {
                    let what = match &other {
                        Unsealed::Wrong { canonical, .. } => entry_of(canonical),
                        _ => entry_of(t),
                    };
                    return Err(crate::checksum::refused(&src, i + 1, other, &what, redo));
                }
            },
            Ok(t) => Ok(t.to_string()),
            Err(e) => Err(e),
        };
        let parsed = text.and_then(|t| {
            serde_json::from_str::<JournalEntry>(t.trim_end()).map_err(|e| e.to_string())
        });
        match parsed {
            Ok(e) if e.index == replay.entries.len() && complete => {
                replay.entries.push(e);
                replay.ends.push(end);
            }
            // A line without its newline (only the last can be one): what a killed run leaves.
            _ if !complete => {
                crate::console::note(&format!(
                    "warning: {src}: line {}: truncated last entry dropped",
                    i + 1
                ));
                break;
            }
            Ok(e) => {
                return Err(InputError::new(
                    format!("line {}", i + 1),
                    e.index,
                    format!(
                        "entry index out of sequence (expected {})",
                        replay.entries.len()
                    ),
                )
                .in_source(&src)
                .into())
            }
            Err(err) => return Err(bad(i + 1, format!("bad journal entry: {err}"))),
        }
    }
    Ok(Some(replay))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> JournalHeader {
        JournalHeader {
            tirelab_journal: JOURNAL_VERSION,
            study: "s".into(),
            run: "r".into(),
            optimiser: "cmaes".into(),
            seed: 1,
            fingerprint: "f".into(),
            inputs: vec![InputHash {
                input: "vehicle file".into(),
                source: "studies/v.toml".into(),
                hash: "1".into(),
            }],
        }
    }

    #[test]
    fn an_older_format_and_a_changed_input_are_named() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("j.jsonl");
        std::fs::write(
            &p,
            "{\"tirelab_journal\":1,\"study\":\"s\",\"run\":\"r\",\"optimiser\":\"cmaes\",\"seed\":1,\"fingerprint\":\"f\"}\n",
        )
        .unwrap();
        let e = read(&p, &header()).unwrap_err().to_string();
        assert!(
            e.contains("tirelab_journal = 1") && e.contains("format 3 only"),
            "{e}"
        );
        Journal::create(&p, &header()).unwrap();
        assert_eq!(read(&p, &header()).unwrap().unwrap().ends.len(), 1);
        let mut changed = header();
        changed.inputs[0].hash = "2".into();
        let e = read(&p, &changed).unwrap_err().to_string();
        assert!(
            e.contains("the vehicle file studies/v.toml changed since this journal was written"),
            "{e}"
        );
        // A header cut short by a kill: nothing was journaled, the run starts afresh.
        std::fs::write(&p, "{\"tirelab_journal\":2,\"stu").unwrap();
        assert!(read(&p, &header()).unwrap().is_none());
    }
}
