//! One writer per output: an exclusive lock on a directory (`simulate`, `reproduce`, `cost`) or
//! on one file (`map --shard`), so that a second process cannot write into the same place at
//! the same time.
//!
//! # Protocol
//!
//! The lock of a directory `DIR` is the file `DIR/.sphstab.lock` ([`DIR_LOCK`]); the lock of a
//! file `DIR/NAME` is its hidden sibling `DIR/.NAME.lock`. The lock file is opened (created if
//! missing, never truncated on open) and locked with [`File::try_lock`], an exclusive `flock`
//! on Linux: the kernel holds it for the open file description and releases it when the holder
//! closes the file or dies, by any signal, SIGKILL included. The holder then writes its process
//! id (decimal, one line) into the file.
//!
//! - The lock is free and the file empty: the caller holds it ([`Acquired::took_over`] is
//!   `None`).
//! - The lock is free but the file holds a process id: its holder died without releasing it;
//!   the caller takes it over and [`Acquired::took_over`] names the dead process.
//! - The lock is held: [`LockError::Held`] names the holder's process id as the file says it
//!   (`None` in the instant between the holder's lock and its write of the id).
//!
//! On release ([`Drop`] of [`DirLock`]) the holder truncates the file to empty while it still
//! holds the lock, then closes it. The file is never unlinked: a process that opened the old
//! file would lock an inode that no longer has a name, while a third process creates and locks
//! a new one, and both would believe they hold the lock.
//!
//! The lock is advisory: it keeps out other sphstab processes, not other programs.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The name of a directory's lock file.
pub const DIR_LOCK: &str = ".sphstab.lock";

/// An exclusive lock, held until dropped.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
}

/// A lock taken: the lock, and the process id of a dead holder whose lock was taken over.
#[derive(Debug)]
pub struct Acquired {
    /// The lock, held until dropped.
    pub lock: DirLock,
    /// The process id the lock file held although its lock was free: a holder that died
    /// without releasing it.
    pub took_over: Option<u32>,
}

/// Why a lock could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the lock.
    #[error(
        "{}: in use by {} (lock {}); wait for it to finish or stop it",
        target.display(),
        pid.map_or_else(|| "another sphstab process".to_string(), |p| format!("sphstab process {p}")),
        lock.display()
    )]
    Held {
        /// The directory or file locked.
        target: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The holder's process id, as its lock file says.
        pid: Option<u32>,
    },
    /// The lock file (or the directory) cannot be created, read, locked or written.
    #[error("cannot lock {}: {source}", lock.display())]
    Io {
        /// The lock file.
        lock: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
}

impl DirLock {
    /// Locks the directory `dir` (created with its parents if missing) through
    /// `dir/.sphstab.lock`.
    pub fn acquire(dir: &Path) -> Result<Acquired, LockError> {
        let lock = dir.join(DIR_LOCK);
        std::fs::create_dir_all(dir).map_err(|source| LockError::Io {
            lock: lock.clone(),
            source,
        })?;
        Self::take(dir, lock)
    }

    /// Locks the file `file` through its sibling `.NAME.lock` (the directory must exist).
    pub fn acquire_file(file: &Path) -> Result<Acquired, LockError> {
        Self::take(file, file_lock_path(file))
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn take(target: &Path, lock: PathBuf) -> Result<Acquired, LockError> {
        let io = |source| LockError::Io {
            lock: lock.clone(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(LockError::Held {
                    target: target.to_path_buf(),
                    pid: read_pid(&mut file),
                    lock,
                });
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        let took_over = read_pid(&mut file);
        file.set_len(0).map_err(io)?;
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        writeln!(file, "{}", std::process::id()).map_err(io)?;
        file.flush().map_err(io)?;
        Ok(Acquired {
            lock: DirLock { file, path: lock },
            took_over,
        })
    }
}

impl Drop for DirLock {
    /// Empties the lock file while still holding the lock; closing the file releases it.
    fn drop(&mut self) {
        let _ = self.file.set_len(0);
        let _ = self.file.unlock();
    }
}

/// The lock file of `file`: its sibling `.NAME.lock`.
pub fn file_lock_path(file: &Path) -> PathBuf {
    let name = file
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy().into_owned());
    file.with_file_name(format!(".{name}.lock"))
}

/// The process id a lock file holds, if it holds one.
fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.seek(SeekFrom::Start(0)).ok()?;
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sphstab-lock-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn the_lock_file_of_a_file_is_its_hidden_sibling() {
        assert_eq!(
            file_lock_path(Path::new("out/part_1.csv")),
            Path::new("out/.part_1.csv.lock")
        );
    }

    #[test]
    fn a_second_open_file_cannot_take_a_held_lock_and_can_after_release() {
        let d = scratch("unit");
        let first = DirLock::acquire(&d).unwrap();
        assert_eq!(first.took_over, None);
        let lock = d.join(DIR_LOCK);
        let me = std::process::id().to_string() + "\n";
        assert_eq!(std::fs::read_to_string(&lock).unwrap(), me);
        match DirLock::acquire(&d) {
            Err(LockError::Held { pid, lock: l, .. }) => {
                assert_eq!(pid, Some(std::process::id()));
                assert_eq!(l, lock);
            }
            other => panic!("{other:?}"),
        }
        drop(first);
        assert_eq!(std::fs::read_to_string(&lock).unwrap(), "", "emptied");
        let again = DirLock::acquire(&d).unwrap();
        assert_eq!(again.took_over, None, "a released lock is no takeover");
        drop(again);
        let _ = std::fs::remove_dir_all(&d);
    }
}
