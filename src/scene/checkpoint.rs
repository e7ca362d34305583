//! Checkpoints: everything an interrupted run needs to continue bit for bit, in one file
//! `DIR/checkpoint.json` written atomically.
//!
//! The file holds the scene (its file name, its text and whether it ran `--coarse`, so a
//! resume rebuilds the model and the box exactly, whatever became of the file), the
//! simulation's evolving state ([`SimState`]: particles, accelerations, the Verlet candidates in
//! their order, counters) and the run loop's ([`LoopState`]). JSON numbers are written in the
//! shortest form that round-trips and parsed exactly (`serde_json`'s `float_roundtrip`), so
//! every f64 comes back with the same bits; a state is only checkpointed when it is finite (a
//! non-finite value stops the run instead).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::build::{Scene, Step};
use super::error::SceneError;
use crate::io::{OutputError, write_atomic};
use crate::lattice::Vec3;
use crate::solver::output::Diagnostics;
use crate::solver::simulation::SimState;

/// The scene a run comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneSource {
    /// The scene file as given (for messages and the summary).
    pub file: String,
    /// Its text when the run started.
    pub text: String,
    /// Run at half the resolution ([`Scene::coarsened`]).
    pub coarse: bool,
}

/// Why a scene could not be read for a run: the file itself, or its coarsened form.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The scene file.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The coarsened scene ([`Scene::coarsened`]) holds no particle.
    #[error(
        "{file}:0: the coarsened scene holds no particles at twice the spacing \
         (lattice.dx = {dx}); run at full resolution or enlarge the bodies"
    )]
    CoarseEmpty {
        /// The scene file.
        file: String,
        /// The coarsened spacing.
        dx: f64,
    },
    /// The coarsened scene's doubled fixed step passes its end time.
    #[error(
        "{file}:0: the coarsened scene's doubled step time.dt = {dt} exceeds time.end = {end} \
         (expected dt <= end); run at full resolution or lengthen the run"
    )]
    CoarseStep {
        /// The scene file.
        file: String,
        /// The doubled step.
        dt: f64,
        /// The end time.
        end: f64,
    },
}

impl SceneSource {
    /// Reads a scene file; returns its source and its scene (coarsened with `coarse`).
    pub fn read(path: &Path, coarse: bool) -> Result<(SceneSource, Scene), SourceError> {
        let source = SceneSource {
            file: path.display().to_string(),
            text: Scene::read_text(path)?,
            coarse,
        };
        let scene = source.scene()?;
        Ok((source, scene))
    }

    /// The scene it describes. With `coarse`, the coarsened scene is checked again: it must
    /// still hold particles and its doubled fixed step must not pass `time.end`.
    pub fn scene(&self) -> Result<Scene, SourceError> {
        let scene = Scene::parse(&self.text, &self.file)?;
        if !self.coarse {
            return Ok(scene);
        }
        let coarse = scene.coarsened();
        if coarse.particle_count() == 0 {
            return Err(SourceError::CoarseEmpty {
                file: self.file.clone(),
                dx: coarse.dx,
            });
        }
        match coarse.step {
            Step::Fixed(dt) if dt > coarse.end => Err(SourceError::CoarseStep {
                file: self.file.clone(),
                dt,
                end: coarse.end,
            }),
            Step::Fixed(_) | Step::Cfl(_) => Ok(coarse),
        }
    }
}

/// The run loop's own state: the first and last regular diagnostics rows, the initial
/// momentum and its scale, the seeded mode's amplitude history, the smallest pair distance,
/// the snapshot index and the wall time spent so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopState {
    /// The row at t = 0.
    pub first: Diagnostics,
    /// The last regular row.
    pub last: Diagnostics,
    /// Linear momentum at t = 0.
    pub p0: Vec3,
    /// Σ m|v| at t = 0.
    pub scale0: f64,
    /// (time, amplitude) of the seeded mode at every regular row.
    pub history: Vec<(f64, f64)>,
    /// Smallest pair distance over the regular rows.
    pub min_pair: Option<f64>,
    /// The snapshot index: time and file of each snapshot.
    pub snapshots: Vec<(f64, String)>,
    /// Wall-clock seconds of the run so far.
    pub wall_seconds: f64,
}

/// A checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version ([`Checkpoint::VERSION`]).
    pub version: u32,
    /// The scene.
    pub source: SceneSource,
    /// The simulation's state.
    pub sim: SimState,
    /// The run loop's state.
    pub run: LoopState,
}

/// Why a checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// No checkpoint in the directory.
    #[error("{0}: no checkpoint to resume from (a run leaves one only when it is interrupted)")]
    Missing(PathBuf),
    /// The file is not a checkpoint of this version.
    #[error("{path}: not a sphstab checkpoint (version {version}): {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// The version this build reads.
        version: u32,
        /// What is wrong.
        message: String,
    },
    /// The kept scene no longer parses.
    #[error(transparent)]
    Scene(#[from] SourceError),
    /// The state does not fit the scene.
    #[error("the checkpoint does not fit its scene: {0}")]
    Mismatch(String),
    /// A file could not be written or removed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl Checkpoint {
    /// The format version this build writes and reads.
    pub const VERSION: u32 = 1;

    /// The checkpoint file of a run directory.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("checkpoint.json")
    }

    /// Writes `DIR/checkpoint.json` atomically; returns its path.
    pub fn save(&self, dir: &Path) -> Result<PathBuf, CheckpointError> {
        let path = Checkpoint::path(dir);
        let text = serde_json::to_string(self).map_err(|e| CheckpointError::Malformed {
            path: path.clone(),
            version: Checkpoint::VERSION,
            message: format!("cannot encode: {e}"),
        })?;
        write_atomic(&path, text.as_bytes())?;
        Ok(path)
    }

    /// Reads `DIR/checkpoint.json`.
    pub fn load(dir: &Path) -> Result<Checkpoint, CheckpointError> {
        let path = Checkpoint::path(dir);
        let text = match std::fs::read(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(CheckpointError::Missing(path));
            }
            Err(e) => {
                return Err(CheckpointError::Output(OutputError { path, source: e }));
            }
        };
        let malformed = |message: String| CheckpointError::Malformed {
            path: path.clone(),
            version: Checkpoint::VERSION,
            message,
        };
        let ckpt: Checkpoint =
            serde_json::from_slice(&text).map_err(|e| malformed(e.to_string()))?;
        if ckpt.version != Checkpoint::VERSION {
            return Err(malformed(format!("it is version {}", ckpt.version)));
        }
        Ok(ckpt)
    }

    /// Removes a run directory's checkpoint, if any (a run that reaches its end leaves none).
    pub fn remove(dir: &Path) -> Result<(), CheckpointError> {
        let path = Checkpoint::path(dir);
        match std::fs::remove_file(&path) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(CheckpointError::Output(OutputError { path, source: e })),
        }
    }
}
