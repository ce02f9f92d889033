//! The output file of a run: written as `run.mcap.partial` and renamed to
//! `run.mcap` only when complete, so an existing `run.mcap` is never damaged and
//! a killed run leaves a `.partial` that `railvti recover` can rescue.
//!
//! The writer holds an exclusive advisory lock on its `.partial` (`flock`,
//! released by the kernel when the process ends, also when it is killed), so a
//! second run into the same path (two sweeps into one folder, a job started
//! twice) is refused instead of deleting a file that is being written, while
//! the `.partial` of a dead run is recognised as stale.

use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::error::LogError;

/// Suffix of a log being written.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// Suffix of a log being rewritten by `recover` (whose input is the `.partial`).
pub(crate) const RECOVERING_SUFFIX: &str = ".recovering";

/// `path` with [`PARTIAL_SUFFIX`] appended.
pub fn partial_path(path: &Path) -> PathBuf {
    with_suffix(path, PARTIAL_SUFFIX)
}

fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// An output being written: its final path and the `.partial` it is written to.
#[derive(Debug)]
pub struct OutputFile {
    target: PathBuf,
    partial: PathBuf,
}

impl OutputFile {
    /// Creates `path.partial` for writing. Refuses if `path` exists (unless
    /// `force`) or if a `.partial` of an earlier run is there (unless `force`,
    /// which discards it); the existing `path` itself stays untouched until
    /// [`Self::commit`].
    pub fn create(path: &Path, force: bool) -> Result<(Self, BufWriter<File>), LogError> {
        Self::create_with_suffix(path, force, PARTIAL_SUFFIX)
    }

    /// Like [`Self::create`], writing to `path` + `suffix`.
    pub fn create_with_suffix(
        path: &Path,
        force: bool,
        suffix: &str,
    ) -> Result<(Self, BufWriter<File>), LogError> {
        if path.as_os_str().is_empty() || path.file_name().is_none() {
            return Err(LogError::invalid(
                path,
                "is not a file name; expected the path of an .mcap file, such as run.mcap",
            ));
        }
        let partial = with_suffix(path, suffix);
        if path.is_dir() {
            return Err(LogError::invalid(
                path,
                "is a directory; expected the path of an .mcap file",
            ));
        }
        let folder = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !folder.is_dir() {
            return Err(LogError::invalid(
                path,
                format!(
                    "is in a folder that does not exist ({}); create it first",
                    folder.display()
                ),
            ));
        }
        if path.exists() && !force {
            return Err(LogError::Exists { path: path.into() });
        }
        if partial.exists() {
            if !force {
                if is_locked(&partial)? {
                    return Err(LogError::InUse { path: partial });
                }
                return Err(LogError::PartialExists { path: partial });
            }
            remove_stale(&partial)?;
        }
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(&partial)
            .map_err(|e| LogError::io(&partial, "cannot create the log", e))?;
        lock_new(&file, &partial)?;
        Ok((
            Self {
                target: path.into(),
                partial,
            },
            BufWriter::with_capacity(256 * 1024, file),
        ))
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// The `.partial` path being written.
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Flushes and syncs the finished log and renames it to the final path
    /// (replacing an existing file only now, atomically).
    pub fn commit(self, sink: BufWriter<File>) -> Result<PathBuf, LogError> {
        let file = sink
            .into_inner()
            .map_err(|e| LogError::io(&self.partial, "cannot flush the log", e.into_error()))?;
        file.sync_all()
            .map_err(|e| LogError::io(&self.partial, "cannot sync the log to disk", e))?;
        // Never rename a file that is not ours (one put at our path by hand).
        if !is_same_file(&file, &self.partial)
            .map_err(|e| LogError::io(&self.partial, "cannot check the log", e))?
        {
            return Err(LogError::io(
                &self.partial,
                "cannot rename the log",
                std::io::Error::other("the path no longer holds the file this run wrote"),
            ));
        }
        // Renamed while still open, so the lock covers the file until it has its final name.
        fs::rename(&self.partial, &self.target).map_err(|e| {
            LogError::io(
                &self.partial,
                format!("cannot rename to {}", self.target.display()),
                e,
            )
        })?;
        drop(file);
        Ok(self.target)
    }

    /// Removes the `.partial` (a run that wrote nothing worth keeping).
    pub fn discard(self) -> Result<(), LogError> {
        fs::remove_file(&self.partial).map_err(|e| LogError::io(&self.partial, "cannot remove", e))
    }
}

/// Locks the log `file` just created at `partial`, and checks that the path
/// still holds it. The lock is waited for: the file is new, so the only other
/// lock it can carry is another process's brief one (an `is_locked` check, or
/// a `--force` run that took the fresh file for stale and is removing it).
/// If the path was taken over meanwhile, this run backs off (`InUse`) and
/// leaves the path to the other.
fn lock_new(file: &File, partial: &Path) -> Result<(), LogError> {
    if let Err(e) = file.lock() {
        // No lock to be had here (a file system without them): take back
        // the empty file this run made, if the path still holds it.
        if is_same_file(file, partial).unwrap_or(false) {
            let _ = fs::remove_file(partial);
        }
        return Err(LogError::io(partial, "cannot lock the log", e));
    }
    let ours = is_same_file(file, partial)
        .map_err(|e| LogError::io(partial, "cannot check the log", e))?;
    if ours {
        Ok(())
    } else {
        Err(LogError::InUse {
            path: partial.into(),
        })
    }
}

/// Removes a stale `.partial` (one whose writer is gone): under its lock,
/// and only if the path still holds the file that was locked, so a live log
/// or a newer run's file is never removed. `InUse` if a writer holds it.
fn remove_stale(partial: &Path) -> Result<(), LogError> {
    let file = match File::open(partial) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(LogError::io(partial, "cannot open the partial log", e)),
    };
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            return Err(LogError::InUse {
                path: partial.into(),
            });
        }
        Err(std::fs::TryLockError::Error(e)) => {
            return Err(LogError::io(
                partial,
                "cannot lock the stale partial log",
                e,
            ));
        }
    }
    let check = |e| LogError::io(partial, "cannot check the stale partial log", e);
    if is_same_file(&file, partial).map_err(check)? {
        match fs::remove_file(partial) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                return Err(LogError::io(
                    partial,
                    "cannot remove the stale partial log",
                    e,
                ));
            }
        }
    }
    Ok(())
}

/// Whether `path` names the open `file` (the same device and inode), false
/// if it names nothing.
#[cfg(unix)]
fn is_same_file(file: &File, path: &Path) -> std::io::Result<bool> {
    use std::os::unix::fs::MetadataExt;
    let open = file.metadata()?;
    match fs::metadata(path) {
        Ok(named) => Ok(open.dev() == named.dev() && open.ino() == named.ino()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e),
    }
}

/// Whether `path` names the open `file` (elsewhere than Unix: whether it exists).
#[cfg(not(unix))]
fn is_same_file(_file: &File, path: &Path) -> std::io::Result<bool> {
    path.try_exists()
}

/// Whether another process holds the lock of `partial` (a log being written).
pub(crate) fn is_locked(partial: &Path) -> Result<bool, LogError> {
    let file = match File::open(partial) {
        Ok(f) => f,
        // Gone in the meantime: nobody is writing it.
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(LogError::io(partial, "cannot open the partial log", e)),
    };
    match file.try_lock_shared() {
        Ok(()) => Ok(false),
        Err(std::fs::TryLockError::WouldBlock) => Ok(true),
        Err(std::fs::TryLockError::Error(e)) => Err(LogError::io(
            partial,
            "cannot check the lock of the partial log",
            e,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_to_overwrite_and_keeps_the_old_file() {
        let dir = std::env::temp_dir().join(format!("railvti-output-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.mcap");
        fs::write(&path, b"old").unwrap();
        let e = OutputFile::create(&path, false).unwrap_err();
        assert!(matches!(e, LogError::Exists { .. }), "{e}");
        let (out, mut sink) = OutputFile::create(&path, true).unwrap();
        std::io::Write::write_all(&mut sink, b"new").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"old", "untouched until commit");
        let e = OutputFile::create(&path, false).unwrap_err();
        assert!(e.to_string().contains("exists"), "{e}");
        out.commit(sink).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert!(!partial_path(&path).exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_whose_fresh_log_was_taken_over_backs_off_and_leaves_it() {
        let dir = std::env::temp_dir().join(format!("railvti-output-race-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let partial = dir.join("run.mcap.partial");
        // This run creates its file; before it locks it, another run takes
        // it for stale, removes it and puts its own in its place.
        let ours = File::options()
            .write(true)
            .create_new(true)
            .open(&partial)
            .unwrap();
        remove_stale(&partial).unwrap();
        assert!(!partial.exists(), "unlocked, so stale");
        fs::write(&partial, b"the other run's").unwrap();
        let theirs = File::open(&partial).unwrap();
        theirs.lock().unwrap();
        let e = lock_new(&ours, &partial).unwrap_err();
        assert!(matches!(e, LogError::InUse { .. }), "{e}");
        assert_eq!(
            fs::read(&partial).unwrap(),
            b"the other run's",
            "left alone"
        );
        // And a locked log is never removed as stale.
        let e = remove_stale(&partial).unwrap_err();
        assert!(matches!(e, LogError::InUse { .. }), "{e}");
        assert!(partial.exists());
        drop(theirs);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_log_replaced_under_its_writer_is_not_renamed() {
        let dir = std::env::temp_dir().join(format!("railvti-output-swap-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.mcap");
        let (out, sink) = OutputFile::create(&path, false).unwrap();
        fs::remove_file(partial_path(&path)).unwrap();
        fs::write(partial_path(&path), b"someone else's").unwrap();
        let e = out.commit(sink).unwrap_err();
        assert!(e.to_string().contains("no longer holds"), "{e}");
        assert!(!path.exists(), "nothing renamed");
        assert_eq!(fs::read(partial_path(&path)).unwrap(), b"someone else's");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_partial_being_written_is_refused_a_dead_ones_is_replaced() {
        let dir = std::env::temp_dir().join(format!("railvti-output-lock-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.mcap");
        let (first, mut sink) = OutputFile::create(&path, false).unwrap();
        std::io::Write::write_all(&mut sink, b"first").unwrap();
        std::io::Write::flush(&mut sink).unwrap();
        for force in [false, true] {
            let e = OutputFile::create(&path, force).unwrap_err();
            assert!(matches!(e, LogError::InUse { .. }), "{e}");
            assert!(e.to_string().contains("another railvti process"), "{e}");
        }
        assert_eq!(
            fs::read(partial_path(&path)).unwrap(),
            b"first",
            "left alone"
        );
        // The writer goes away without committing (as if killed): its lock goes with it.
        drop((first, sink));
        let e = OutputFile::create(&path, false).unwrap_err();
        assert!(matches!(e, LogError::PartialExists { .. }), "{e}");
        let (second, sink) = OutputFile::create(&path, true).unwrap();
        second.commit(sink).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"");
        fs::remove_dir_all(&dir).unwrap();
    }
}
