//! Durable, atomic file output. Every file is written to a uniquely named temporary sibling
//! (`tempfile::NamedTempFile`, in the same directory, so the rename cannot cross a filesystem),
//! flushed to disk with `fsync` and renamed onto its name, and then the directory is synced so
//! the rename itself survives a power cut. A reader (or an interrupted run) therefore sees the
//! old file or the new one, never a half-written one; a write that fails or panics removes its
//! temporary file and leaves the old file intact. A process killed mid-write (SIGKILL) can leave
//! a temporary file `.NAME.tmp-XXXXXX[.EXT]` behind; [`remove_stale_temporaries`] clears them.

use std::fs;
use std::path::{Path, PathBuf};

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct OutputError {
    /// The file (or directory) that failed.
    pub path: PathBuf,
    /// The underlying I/O error.
    #[source]
    pub source: std::io::Error,
}

fn err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError {
        path: path.to_path_buf(),
        source,
    }
}

/// Creates `dir` and its parents if missing.
pub fn ensure_dir(dir: &Path) -> Result<(), OutputError> {
    fs::create_dir_all(dir).map_err(err(dir))
}

/// The directory `path` is in (`.` for a bare file name).
fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The marker between a file's name and the random part of its temporary siblings' names.
const TEMP_MARK: &str = ".tmp-";

/// A new, uniquely named, empty temporary sibling of `path` that keeps its extension (plotters
/// picks the image encoder from it): `dir/.NAME.tmp-XXXXXX.EXT`.
fn temp_sibling(path: &Path) -> Result<tempfile::NamedTempFile, OutputError> {
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy().into_owned());
    let suffix = path
        .extension()
        .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    let prefix = format!(".{name}{TEMP_MARK}");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(&suffix);
    // The mode `File::create` gives (0o666 less the umask), not tempfile's private 0o600.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    builder.tempfile_in(parent(path)).map_err(err(path))
}

/// Writes `bytes` to `path` atomically and durably.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_with(path, |tmp| fs::write(tmp, bytes).map_err(err(path)))
}

/// Lets `produce` write a temporary sibling of `path` (same directory and extension), syncs it
/// to disk, renames it onto `path` and syncs the directory. On failure (or a panic in
/// `produce`) the temporary file is removed and `path` is left untouched. An error of the
/// temporary file is reported under `path`, the file the caller asked for.
pub fn write_with<E: From<OutputError>>(
    path: &Path,
    produce: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    let tmp = temp_sibling(path)?;
    produce(tmp.path())?;
    // `produce` may have written through its own handle: fsync on ours flushes the same inode.
    tmp.as_file().sync_all().map_err(err(path))?;
    tmp.persist(path).map_err(|e| err(path)(e.error))?;
    sync_dir(parent(path))?;
    Ok(())
}

/// Flushes a directory's entries (a rename or a new file in it) to disk.
pub fn sync_dir(dir: &Path) -> Result<(), OutputError> {
    fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(err(dir))
}

/// Removes the temporary files that writers killed mid-write left in `dir`
/// (`.NAME.tmp-XXXXXX[.EXT]`, [`write_with`]'s names). Only for a directory this process holds
/// exclusively: another writer's temporary file looks the same. Returns how many it removed.
pub fn remove_stale_temporaries(dir: &Path) -> Result<usize, OutputError> {
    let mut removed = 0;
    for entry in fs::read_dir(dir).map_err(err(dir))? {
        let entry = entry.map_err(err(dir))?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.contains(TEMP_MARK) && entry.path().is_file() {
            fs::remove_file(entry.path()).map_err(err(&entry.path()))?;
            removed += 1;
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sphstab-io-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn listing(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    }

    /// A failed or panicking producer leaves the old file and no temporary file; a successful
    /// one replaces the file and leaves nothing else.
    #[test]
    fn a_failed_or_panicking_write_keeps_the_old_file_and_leaves_no_temporary() {
        let d = scratch("atomic");
        let f = d.join("a.json");
        write_atomic(&f, b"old").unwrap();
        let failed: Result<(), OutputError> = write_with(&f, |tmp| {
            fs::write(tmp, b"half").unwrap();
            Err(err(tmp)(std::io::Error::other("disk full")))
        });
        assert!(failed.is_err());
        let panicked = std::panic::catch_unwind(|| {
            let _: Result<(), OutputError> = write_with(&f, |tmp| {
                fs::write(tmp, b"half").unwrap();
                panic!("producer panics")
            });
        });
        assert!(panicked.is_err());
        assert_eq!(fs::read(&f).unwrap(), b"old");
        assert_eq!(listing(&d), ["a.json"]);
        write_atomic(&f, b"new").unwrap();
        assert_eq!(fs::read(&f).unwrap(), b"new");
        assert_eq!(listing(&d), ["a.json"]);
        fs::remove_dir_all(&d).ok();
    }

    /// Temporary siblings keep the extension, and the sweep removes exactly them.
    #[test]
    fn stale_temporaries_are_recognised_by_name_and_removed() {
        let d = scratch("stale");
        let t = temp_sibling(&d.join("figure.png")).unwrap();
        let name = t.path().file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with(".figure.png.tmp-") && name.ends_with(".png"),
            "{name}"
        );
        let (_, kept) = t.keep().unwrap();
        assert!(kept.exists());
        fs::write(d.join("figure.png"), b"x").unwrap();
        fs::write(d.join(".hidden"), b"x").unwrap();
        assert_eq!(remove_stale_temporaries(&d).unwrap(), 1);
        assert_eq!(listing(&d), [".hidden", "figure.png"]);
        fs::remove_dir_all(&d).ok();
    }
}
