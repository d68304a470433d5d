//! Output files that survive faults and each other: a killed run or two runs at once never
//! leave a half-written or mixed file.
//!
//! * Every file tirelab writes goes through [`write_atomic`] (or [`write_atomic_with`] for a
//!   writer that needs a path, such as the PNG encoder): the bytes go to a temporary file in the
//!   same folder, which is renamed over the target only once complete. On any error (full disk,
//!   interrupt) the temporary file is removed and an existing file of that name is untouched.
//! * A run that writes a whole folder (study, discrepancy, synth) holds a [`DirLock`] on it for
//!   its whole length, so that a second run into the same folder fails at once instead of
//!   interleaving its journal and outputs with the first.
//! * An output folder holds one run's outputs and nothing else ([`claim`]): it must be absent,
//!   empty, or hold a previous tirelab output of the same kind ([`OutputKind`], recognised by
//!   its own file: `results.json` with tirelab's fields, a journal header); that previous
//!   output is replaced whole ([`Claim::replace`]: the files of the old run that the new one
//!   does not write go). Any other file refuses the run, so that no foreign file ends up beside
//!   the new results looking like one of them (docs/reference/outputs.md#output-folders).

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, InputError};

/// The lock file a run holds in its output folder.
pub const LOCK_FILE: &str = ".tirelab.lock";

/// Prefix of the temporary files (`.tirelab-XXXXXX.ext`), removed on every error.
const TEMP_PREFIX: &str = ".tirelab-";

/// Create `dir` and its parents. A path component that is a file gives
/// [`Error::NotAFolder`] naming it (not the system's "File exists").
pub fn ensure_dir(dir: &Path) -> Result<(), Error> {
    if dir.as_os_str().is_empty() || dir.is_dir() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        match dir.ancestors().find(|a| a.exists() && !a.is_dir()) {
            Some(file) => Error::NotAFolder {
                path: file.to_path_buf(),
            },
            None => Error::write(dir, e),
        }
    })
}

/// The folder `path` is written into (`.` for a bare file name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

fn temp_in(path: &Path) -> Result<tempfile::NamedTempFile, Error> {
    let dir = parent_of(path);
    ensure_dir(dir)?;
    // The extension is kept so that writers that pick the format by it (the PNG encoder) see
    // the target's.
    let suffix = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let mut b = tempfile::Builder::new();
    b.prefix(TEMP_PREFIX).suffix(&suffix);
    // tempfile creates 0600 files; outputs get the usual 0666 less the umask.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir).map_err(|e| Error::write(path, e))
}

/// What a write of `path` replaces: the file a symbolic link points to (the link is kept), or
/// `None` for something that is not a file or a folder (`/dev/stdout`, a named pipe, a device),
/// which is written in place: it cannot be replaced, and must not be.
fn target_of(path: &Path) -> Option<PathBuf> {
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() && !m.is_dir() => None,
        Ok(_) if path.is_symlink() => std::fs::canonicalize(path).ok(),
        _ => Some(path.to_path_buf()),
    }
}

/// Write `bytes` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over `path`. Parent folders are created.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let Some(target) = target_of(path) else {
        return OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|mut f| f.write_all(bytes).and_then(|_| f.flush()))
            .map_err(|e| Error::write(path, e));
    };
    let path = target.as_path();
    let mut tmp = temp_in(path)?;
    tmp.write_all(bytes)
        .and_then(|_| tmp.flush())
        .and_then(|_| tmp.as_file().sync_data())
        .map_err(|e| Error::write(path, e))?;
    tmp.persist(path).map_err(|e| Error::write(path, e.error))?;
    Ok(())
}

/// [`write_atomic`] for a writer that needs a path: `write` fills a temporary path (same folder,
/// same extension), which is renamed over `path` if it succeeds and removed otherwise.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<(), Error> {
    let Some(target) = target_of(path) else {
        return write(path);
    };
    let path = target.as_path();
    let tmp = temp_in(path)?.into_temp_path();
    write(&tmp)?;
    File::open(&tmp)
        .and_then(|f| f.sync_data())
        .map_err(|e| Error::write(path, e))?;
    tmp.persist(path).map_err(|e| Error::write(path, e.error))?;
    Ok(())
}

/// An exclusive lock on an output folder, held until dropped (or the process ends, whatever
/// way it ends: the operating system releases `flock` locks with the file). A run that wrote
/// nothing (bad input found late, Ctrl-C) leaves nothing behind: on drop, a folder holding only
/// the lock file loses it, and is removed if the lock created it.
#[derive(Debug)]
pub struct DirLock {
    _file: File,
    /// The lock file inside the folder.
    pub path: PathBuf,
    dir: PathBuf,
    created: bool,
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let only_lock = std::fs::read_dir(&self.dir).is_ok_and(|entries| {
            entries
                .filter_map(|e| e.ok())
                .all(|e| e.file_name() == LOCK_FILE)
        });
        if only_lock {
            // Removed while still held: a run that opened it meanwhile fails its try_lock.
            let _ = std::fs::remove_file(&self.path);
            if self.created {
                let _ = std::fs::remove_dir(&self.dir);
            }
        }
    }
}

/// Take the lock of `dir` (created if needed) without waiting: [`Error::Locked`] if another
/// run holds it.
pub fn lock_dir(dir: &Path) -> Result<DirLock, Error> {
    let created = !dir.exists();
    ensure_dir(dir)?;
    let path = dir.join(LOCK_FILE);
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| Error::write(&path, e))?;
    match fs4::FileExt::try_lock(&file) {
        Ok(()) => Ok(DirLock {
            _file: file,
            path,
            dir: dir.to_path_buf(),
            created,
        }),
        Err(fs4::TryLockError::WouldBlock) => Err(Error::Locked {
            dir: dir.to_path_buf(),
            lock: path,
        }),
        Err(fs4::TryLockError::Error(e)) => Err(Error::write(&path, e)),
    }
}

/// A kind of tirelab output folder: how a previous one is recognised, and which files and
/// folders in it are its own (by name: what the writers of that kind write).
#[derive(Debug, Clone, Copy)]
pub struct OutputKind {
    /// What the output is, for messages (`study`, `sensitivity analysis`).
    pub what: &'static str,
    /// Whether `dir` holds such an output: its own file, with tirelab's fields.
    recognise: fn(&Path) -> bool,
    /// Whether the file at `rel` (`/`-separated, relative to the folder) is one of its own.
    owns: fn(&str) -> bool,
    /// The sub-folders its writers make.
    folders: &'static [&'static str],
}

/// Whether `path` holds a JSON object with every one of `fields`.
fn json_with(path: &Path, fields: &[&str]) -> bool {
    std::fs::read(path)
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .is_some_and(|v| fields.iter().all(|f| v.get(f).is_some()))
}

/// Whether the first line of `path` is a JSON object with the field `field`.
fn first_line_with(path: &Path, field: &str) -> bool {
    use std::io::BufRead;
    let Ok(f) = File::open(path) else {
        return false;
    };
    let mut line = String::new();
    let _ = std::io::BufReader::new(f).read_line(&mut line);
    // The checksum's suffix does not matter here: a header of any format is tirelab's.
    let end = line.find(",\"checksum\":").unwrap_or(line.trim_end().len());
    let head = format!("{}}}", line[..end].trim_end().trim_end_matches('}'));
    serde_json::from_str::<serde_json::Value>(&head).is_ok_and(|v| v.get(field).is_some())
}

/// Whether `rel` is `folder/NAME.ext` (one level, no deeper).
fn in_folder(rel: &str, folder: &str, ext: &str) -> bool {
    rel.strip_prefix(folder)
        .and_then(|r| r.strip_prefix('/'))
        .is_some_and(|n| !n.contains('/') && n.ends_with(ext) && n.len() > ext.len())
}

/// A top-level `NAME.svg` (the figures of a study or an analysis).
fn figure(rel: &str) -> bool {
    !rel.contains('/') && rel.ends_with(".svg") && rel.len() > ".svg".len()
}

/// A study's (and a merge's) outputs: `results.json`, the CSV tables, `report.md`,
/// `report.html`, the figures,
/// an optimisation's `journals/RUN.jsonl` and `tires/` (docs/reference/outputs.md).
pub const STUDY_OUTPUT: OutputKind = OutputKind {
    what: "study",
    recognise: |dir| {
        json_with(&dir.join("results.json"), &["tirelab_version", "study", "kind"])
            // An optimisation killed before its results: its journals.
            || std::fs::read_dir(dir.join("journals")).is_ok_and(|es| {
                es.flatten()
                    .any(|e| first_line_with(&e.path(), "tirelab_journal"))
            })
    },
    owns: |rel| {
        matches!(
            rel,
            "results.json"
                | "gamma_rms.csv"
                | "summary.csv"
                | "shift.csv"
                | "report.md"
                | "report.html"
        ) || figure(rel)
            || in_folder(rel, "journals", ".jsonl")
            || in_folder(rel, "tires", ".toml")
            || in_folder(rel, "tires/pareto", ".toml")
            || in_folder(rel, "seats", ".toml")
            || in_folder(rel, "seats/pareto", ".toml")
    },
    folders: &["journals", "tires", "tires/pareto", "seats", "seats/pareto"],
};

/// A sensitivity analysis's (and its merge's) outputs: `sensitivity.json`, its chart and page.
pub const SENSITIVITY_OUTPUT: OutputKind = OutputKind {
    what: "sensitivity analysis",
    recognise: |dir| {
        json_with(
            &dir.join("sensitivity.json"),
            &["tirelab_version", "study", "settings"],
        )
    },
    owns: |rel| matches!(rel, "sensitivity.json" | "sensitivity.svg" | "report.html"),
    folders: &[],
};

/// A shard folder: its journal and an optimisation's run journals. A rerun continues it.
pub const SHARD_OUTPUT: OutputKind = OutputKind {
    what: "shard",
    recognise: |dir| first_line_with(&dir.join("shard.jsonl"), "tirelab_shard"),
    owns: |rel| rel == "shard.jsonl" || in_folder(rel, "journals", ".jsonl"),
    folders: &["journals"],
};

/// The discrepancy workflow's outputs: `results.json`, `report.md`, `report.html`, the
/// augmented model file and the figures.
pub const DISCREPANCY_OUTPUT: OutputKind = OutputKind {
    what: "discrepancy analysis",
    recognise: |dir| {
        json_with(
            &dir.join("results.json"),
            &["tirelab_version", "measurement_set", "verdict"],
        )
    },
    owns: |rel| {
        matches!(
            rel,
            "results.json" | "report.md" | "report.html" | "augmented-model.toml"
        ) || figure(rel)
    },
    folders: &[],
};

/// Files every output folder may hold: the lock, and temporaries a killed write left.
fn always_ours(rel: &str) -> bool {
    rel == LOCK_FILE || (rel.starts_with(TEMP_PREFIX) && !rel.contains('/'))
}

/// An output folder a run may write: the files of the previous output there (relative
/// paths), which [`Claim::replace`] removes unless the new run writes them again.
#[derive(Debug)]
pub struct Claim {
    dir: PathBuf,
    kind: OutputKind,
    previous: Vec<String>,
}

/// Every entry under `dir` (files, links, and folders that hold nothing), `/`-separated
/// relative paths, sorted; links are not followed.
fn entries(dir: &Path) -> Result<Vec<(String, bool)>, Error> {
    fn walk(root: &Path, at: &Path, out: &mut Vec<(String, bool)>) -> Result<(), Error> {
        let rd = std::fs::read_dir(at).map_err(|e| Error::io(at, e))?;
        let mut empty = true;
        for e in rd {
            let e = e.map_err(|e| Error::io(at, e))?;
            empty = false;
            let p = e.path();
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            if is_dir {
                walk(root, &p, out)?;
            } else {
                out.push((rel_of(root, &p), false));
            }
        }
        if empty && at != root {
            out.push((rel_of(root, at), true));
        }
        Ok(())
    }
    let mut out = vec![];
    walk(dir, dir, &mut out)?;
    out.sort();
    Ok(out)
}

fn rel_of(root: &Path, p: &Path) -> String {
    let r = p.strip_prefix(root).unwrap_or(p);
    r.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// Check that `dir` may take an output of `kind` (called by every run that writes a folder,
/// before it writes, under [`lock_dir`]): absent, empty, or a previous output of `kind` with
/// nothing else in it. Anything else is bad input naming the folder, one foreign file and how
/// many more: tirelab never writes beside files it did not write, nor removes them.
pub fn claim(dir: &Path, kind: OutputKind) -> Result<Claim, Error> {
    let mut claim = Claim {
        dir: dir.to_path_buf(),
        kind,
        previous: vec![],
    };
    if !dir.is_dir() {
        return Ok(claim);
    }
    // The lock stays; temporaries a killed write left are removed with the previous output.
    let all: Vec<(String, bool)> = entries(dir)?
        .into_iter()
        .filter(|(rel, _)| rel != LOCK_FILE)
        .collect();
    if all.iter().all(|(rel, _)| always_ours(rel)) {
        claim.previous = all
            .into_iter()
            .filter(|(_, is_dir)| !is_dir)
            .map(|(rel, _)| rel)
            .collect();
        return Ok(claim);
    }
    let recognised = (kind.recognise)(dir);
    let foreign: Vec<&String> = all
        .iter()
        .filter(|(rel, is_dir)| {
            !always_ours(rel)
                && (!recognised
                    || if *is_dir {
                        !kind.folders.contains(&rel.as_str())
                    } else {
                        !(kind.owns)(rel)
                    })
        })
        .map(|(rel, _)| rel)
        .collect();
    if let Some(first) = foreign.first() {
        let more = match foreign.len() - 1 {
            0 => String::new(),
            1 => " and 1 more".into(),
            n => format!(" and {n} more"),
        };
        let why = if recognised {
            format!("holds a previous tirelab {} output, but also {first}{more}, which tirelab did not write there", kind.what)
        } else {
            format!(
                "is not empty and holds no tirelab {} output: {first}{more}",
                kind.what
            )
        };
        return Err(InputError::new(
            "--out",
            dir.display(),
            format!("{why}; give an empty or new folder, or move those files away"),
        )
        .into());
    }
    claim.previous = all
        .into_iter()
        .filter(|(_, is_dir)| !is_dir)
        .map(|(rel, _)| rel)
        .collect();
    Ok(claim)
}

/// Lock `dir` ([`lock_dir`]) and [`claim`] it for an output of `kind`. Checked before the
/// lock too, so that a refused folder is left without a lock file in it.
pub fn lock_output(dir: &Path, kind: OutputKind) -> Result<(DirLock, Claim), Error> {
    claim(dir, kind)?;
    let lock = lock_dir(dir)?;
    let claim = claim(dir, kind)?;
    Ok((lock, claim))
}

impl Claim {
    /// The new run wrote `written` (paths in the folder): remove the previous output's files
    /// it did not write, and the output's own sub-folders left empty. Only files [`claim`]
    /// found to be the previous output's are removed.
    pub fn replace(self, written: &[PathBuf]) -> Result<(), Error> {
        let new: std::collections::BTreeSet<String> =
            written.iter().map(|p| rel_of(&self.dir, p)).collect();
        for rel in self.previous.iter().filter(|r| !new.contains(*r)) {
            let p = self.dir.join(rel);
            match std::fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(Error::write(&p, e)),
            }
        }
        // Deepest first: tires/pareto before tires.
        for f in self.kind.folders.iter().rev() {
            let p = self.dir.join(f);
            if std::fs::read_dir(&p).is_ok_and(|mut e| e.next().is_none()) {
                let _ = std::fs::remove_dir(&p);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("results.json");
        write_atomic(&p, b"good\n").unwrap();
        let e = write_atomic_with(&p, |tmp| {
            std::fs::write(tmp, b"half").unwrap();
            Err(Error::write(
                tmp,
                std::io::Error::new(std::io::ErrorKind::StorageFull, "disk full"),
            ))
        })
        .unwrap_err();
        assert!(e.to_string().contains("disk full"), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"good\n");
        assert_eq!(names(d.path()), ["results.json"]);
        // Rename over a folder fails: the temporary is removed too.
        std::fs::create_dir(d.path().join("sub")).unwrap();
        assert!(write_atomic(&d.path().join("sub"), b"x").is_err());
        assert_eq!(names(d.path()), ["results.json", "sub"]);
    }

    #[test]
    fn a_file_in_the_way_is_not_a_folder() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("f");
        std::fs::write(&f, "x").unwrap();
        let e = write_atomic(&f.join("a/b.csv"), b"x").unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{}: is not a folder (a file of that name exists)",
                f.display()
            )
        );
        assert_eq!(e.exit_code(), 2);
        assert!(matches!(lock_dir(&f), Err(Error::NotAFolder { .. })));
    }

    #[test]
    fn a_second_lock_fails_at_once_and_a_dropped_one_is_free() {
        let d = tempfile::tempdir().unwrap();
        let a = lock_dir(d.path()).unwrap();
        let e = lock_dir(d.path()).unwrap_err();
        assert!(matches!(e, Error::Locked { .. }), "{e}");
        assert!(e.to_string().contains(".tirelab.lock"), "{e}");
        drop(a);
        let b = lock_dir(d.path()).unwrap();
        std::fs::write(d.path().join("results.json"), "{}").unwrap();
        drop(b);
        // A folder with outputs keeps its lock file; one the lock created and nothing was
        // written into is removed.
        assert_eq!(names(d.path()), [".tirelab.lock", "results.json"]);
        let fresh = d.path().join("new/out");
        drop(lock_dir(&fresh).unwrap());
        assert!(!fresh.exists());
        assert!(d.path().join("new").is_dir());
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_in_place_and_a_link_is_kept() {
        let e = write_atomic(Path::new("/dev/full"), b"x").unwrap_err();
        assert!(e.to_string().starts_with("/dev/full: cannot write"), "{e}");
        assert!(!Path::new("/dev/full").is_file());
        write_atomic(Path::new("/dev/null"), b"x").unwrap();
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real.csv");
        std::fs::write(&real, "old").unwrap();
        let link = d.path().join("link.csv");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(link.is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
    }

    #[cfg(unix)]
    #[test]
    fn outputs_are_not_private() {
        use std::os::unix::fs::PermissionsExt;
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.csv");
        write_atomic(&p, b"x").unwrap();
        let mode = std::fs::metadata(&p).unwrap().permissions().mode();
        assert_ne!(mode & 0o044, 0, "{mode:o}");
    }
}
