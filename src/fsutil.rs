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

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::Error;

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
