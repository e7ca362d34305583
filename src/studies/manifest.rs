//! The manifest of a [`super::reproduce`] run, `DIR/.reproduce.json` ([`MANIFEST`]): what each
//! finished study wrote and its verification rows, so that `reproduce --resume DIR` can skip
//! the studies whose files are still those it wrote and rebuild the same report.
//!
//! The run writes a fresh manifest (no studies) before its first study and rewrites it,
//! atomically, after each study's files are written. An entry holds the study's name
//! ([`StudyName::title`]), its wall and CPU time, every file it wrote (path relative to DIR,
//! size in bytes, 64-bit FNV-1a of the bytes: [`fnv1a`]) and its rows ([`Check`]). The manifest
//! also holds the crate version, the quick flag and the `analysis/` directory of the run
//! ([`StudyOptions`]); a manifest of another version or other options is not resumed. A study
//! is skipped ([`Entry::verify`]) when its entry exists and each of its files exists with the
//! recorded size and checksum. The contents of `analysis/` are not recorded: after an edit of
//! `paper.toml` or a scene, run without `--resume`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Check, StudyName, StudyOptions};
use crate::io::{OutputError, write_atomic};
use crate::stability::shard::fnv1a;

/// The manifest's file name in the output directory.
pub const MANIFEST: &str = ".reproduce.json";

/// The manifest's format; a manifest of another format is not resumed.
pub const FORMAT: u32 = 1;

/// The manifest of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: u32,
    /// The crate version that wrote it.
    pub sphstab: String,
    /// [`StudyOptions::quick`].
    pub quick: bool,
    /// [`StudyOptions::analysis`].
    pub analysis: PathBuf,
    /// The studies finished, in the order they ran.
    pub studies: Vec<Entry>,
}

/// One finished study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// [`StudyName::title`].
    pub study: String,
    /// Wall time of its computation and files, in seconds.
    pub seconds: f64,
    /// CPU time over the same span, in seconds, where the platform reports it.
    pub cpu_seconds: Option<f64>,
    /// The files it wrote.
    pub files: Vec<FileRecord>,
    /// Its verification rows.
    pub checks: Vec<Check>,
}

/// A file a study wrote.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FileRecord {
    /// Path relative to the output directory (absolute if it is outside it).
    pub path: PathBuf,
    /// Size in bytes.
    pub bytes: u64,
    /// [`fnv1a`] of its bytes, 16 hex digits.
    pub fnv1a: String,
}

/// Why a manifest cannot be resumed.
#[derive(Debug, thiserror::Error)]
pub enum Unusable {
    /// No manifest.
    #[error("no manifest of an earlier run")]
    Missing,
    /// The manifest cannot be read or parsed.
    #[error("the manifest cannot be read ({0})")]
    Unreadable(String),
    /// A manifest of another format, version or options.
    #[error("the manifest is of another run ({then}; this run: {now})")]
    OtherRun {
        /// The manifest's run.
        then: String,
        /// This run.
        now: String,
    },
}

/// Why a study runs again under `--resume`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Rerun {
    /// The manifest has no entry for it (it had not finished).
    #[error("not finished in the earlier run")]
    NotRecorded,
    /// A file it wrote is missing.
    #[error("{} is missing", .0.display())]
    Missing(PathBuf),
    /// A file it wrote has another size or checksum.
    #[error("{} changed since it was written", .0.display())]
    Changed(PathBuf),
}

impl Manifest {
    /// An empty manifest of a run with `opts`.
    pub fn new(opts: &StudyOptions) -> Manifest {
        Manifest {
            format: FORMAT,
            sphstab: env!("CARGO_PKG_VERSION").to_string(),
            quick: opts.quick,
            analysis: opts.analysis.clone(),
            studies: Vec::new(),
        }
    }

    /// The manifest in `dir`, if it is one of a run with `opts` (same format, crate version,
    /// quick flag and `analysis/` directory).
    pub fn load(dir: &Path, opts: &StudyOptions) -> Result<Manifest, Unusable> {
        let text = match std::fs::read_to_string(dir.join(MANIFEST)) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Unusable::Missing),
            Err(e) => return Err(Unusable::Unreadable(e.to_string())),
        };
        let m: Manifest =
            serde_json::from_str(&text).map_err(|e| Unusable::Unreadable(e.to_string()))?;
        let now = Manifest::new(opts);
        if (m.format, &m.sphstab, m.quick, &m.analysis)
            != (now.format, &now.sphstab, now.quick, &now.analysis)
        {
            return Err(Unusable::OtherRun {
                then: m.describe(),
                now: now.describe(),
            });
        }
        Ok(m)
    }

    fn describe(&self) -> String {
        format!(
            "format {}, sphstab {}, {} sizes, analysis {}",
            self.format,
            self.sphstab,
            if self.quick { "quick" } else { "full" },
            self.analysis.display()
        )
    }

    /// The entry of `name`.
    pub fn entry(&self, name: StudyName) -> Option<&Entry> {
        self.studies.iter().find(|e| e.study == name.title())
    }

    /// Writes the manifest to `dir/.reproduce.json`, atomically.
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        write_atomic(&dir.join(MANIFEST), super::json(self).as_bytes())
    }
}

fn hex(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(bytes))
}

impl Entry {
    /// The entry of a study that wrote `written` (paths under `dir`) with rows `checks`,
    /// reading each file for its size and checksum.
    pub fn record(
        name: StudyName,
        dir: &Path,
        written: &[PathBuf],
        checks: &[Check],
        seconds: f64,
        cpu_seconds: Option<f64>,
    ) -> Result<Entry, OutputError> {
        let files = written
            .iter()
            .map(|p| {
                let bytes = std::fs::read(p).map_err(|source| OutputError {
                    path: p.clone(),
                    source,
                })?;
                Ok(FileRecord {
                    path: p.strip_prefix(dir).unwrap_or(p).to_path_buf(),
                    bytes: bytes.len() as u64,
                    fnv1a: hex(&bytes),
                })
            })
            .collect::<Result<_, OutputError>>()?;
        Ok(Entry {
            study: name.title().to_string(),
            seconds,
            cpu_seconds,
            files,
            checks: checks.to_vec(),
        })
    }

    /// The files' paths, under `dir`.
    pub fn paths(&self, dir: &Path) -> Vec<PathBuf> {
        self.files.iter().map(|f| dir.join(&f.path)).collect()
    }

    /// Whether every file of the entry is in `dir` with its recorded size and checksum.
    pub fn verify(&self, dir: &Path) -> Result<(), Rerun> {
        for f in &self.files {
            let p = dir.join(&f.path);
            let bytes = std::fs::read(&p).map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => Rerun::Missing(p.clone()),
                _ => Rerun::Changed(p.clone()),
            })?;
            if bytes.len() as u64 != f.bytes || hex(&bytes) != f.fnv1a {
                return Err(Rerun::Changed(p));
            }
        }
        Ok(())
    }
}
