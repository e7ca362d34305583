//! Checkpoints: everything an interrupted or killed run needs to continue bit for bit, in one
//! file `DIR/checkpoint.json` written atomically and durably ([`crate::io::write_atomic`]).
//!
//! The file holds the scene (its file name, its text and whether it ran `--coarse`, so a
//! resume rebuilds the model and the box exactly, whatever became of the file), the
//! simulation's evolving state ([`SimState`]: particles, accelerations, the Verlet candidates in
//! their order, counters) and the run loop's ([`LoopState`]). JSON numbers are written in the
//! shortest form that round-trips and parsed exactly (`serde_json`'s `float_roundtrip`), so
//! every f64 comes back with the same bits; a state is only checkpointed when it is finite (a
//! non-finite value stops the run instead).
//!
//! # The file
//!
//! ```text
//! {"format_version":2,"scene_fingerprint":"1f0c…","checksum":"sha256:9a4e…","state":{…}}
//! ```
//!
//! `state` holds the scene, the simulation's state and the loop's. `scene_fingerprint` is
//! [`SceneSource::fingerprint`] of the scene in `state`, and `checksum` the SHA-256 of
//! `"{format_version}\n{scene_fingerprint}\n"` followed by the bytes of `state` exactly as they
//! stand in the file. So a truncated file, an edited one (any byte of the state, the version or
//! the fingerprint) and one of another run (its fingerprint is not the run directory's,
//! [`RunManifest`]) are each refused with a reason, never resumed.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use sha2::{Digest, Sha256};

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

    /// The scene's fingerprint: the first 16 hex digits of the SHA-256 of its resolution
    /// (`"coarse\n"` or `"full\n"`) followed by its text, so two runs of one scene share it
    /// whatever the file is called.
    pub fn fingerprint(&self) -> String {
        let mut h = Sha256::new();
        h.update(if self.coarse { "coarse\n" } else { "full\n" });
        h.update(self.text.as_bytes());
        hex(&h.finalize())[..16].to_string()
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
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

/// A checkpoint: the scene, the simulation's state and the run loop's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The scene.
    pub source: SceneSource,
    /// The simulation's state.
    pub sim: SimState,
    /// The run loop's state.
    pub run: LoopState,
}

/// The file's envelope, as read: the state stays raw text until its checksum is checked.
#[derive(Deserialize)]
struct Envelope<'a> {
    format_version: u32,
    scene_fingerprint: String,
    checksum: String,
    #[serde(borrow)]
    state: &'a RawValue,
}

/// The envelope, as written.
#[derive(Serialize)]
struct Sealed<'a> {
    format_version: u32,
    scene_fingerprint: &'a str,
    checksum: &'a str,
    state: &'a RawValue,
}

/// `sha256:` and the hex SHA-256 of the version, the fingerprint and the state's bytes.
fn checksum(version: u32, fingerprint: &str, state: &str) -> String {
    let mut h = Sha256::new();
    h.update(format!("{version}\n{fingerprint}\n").as_bytes());
    h.update(state.as_bytes());
    format!("sha256:{}", hex(&h.finalize()))
}

/// Why a checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// No checkpoint in the directory.
    #[error(
        "{0}: no checkpoint to resume from (a run writes one as it goes and removes it when it \
         reaches its end)"
    )]
    Missing(PathBuf),
    /// The file ends before its JSON does.
    #[error("{path}: truncated checkpoint: it ends after {bytes} bytes, inside its JSON")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Its length.
        bytes: usize,
    },
    /// The file is not a sphstab checkpoint at all.
    #[error("{path}: not a sphstab checkpoint: {message}")]
    Foreign {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A checkpoint of another format version.
    #[error(
        "{path}: checkpoint format_version {found}; this build reads format_version {}",
        Checkpoint::VERSION
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// The version it has.
        found: u64,
    },
    /// The contents are not what was written.
    #[error("{path}: edited or damaged checkpoint: {what}")]
    Edited {
        /// The file.
        path: PathBuf,
        /// What does not match.
        what: String,
    },
    /// A checkpoint of another run than the directory's.
    #[error(
        "{path}: the checkpoint of another run: its scene_fingerprint is {found}, but {manifest} \
         names scene_fingerprint {expected}"
    )]
    OtherRun {
        /// The file.
        path: PathBuf,
        /// The checkpoint's scene fingerprint.
        found: String,
        /// The run directory's ([`RunManifest`]).
        expected: String,
        /// The manifest file.
        manifest: PathBuf,
    },
    /// A checkpoint in a directory without a run manifest.
    #[error(
        "{path}: cannot tell which run this checkpoint is of: {manifest} is missing (a run \
         writes it when it starts)"
    )]
    Unowned {
        /// The file.
        path: PathBuf,
        /// The missing manifest.
        manifest: PathBuf,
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
    pub const VERSION: u32 = 2;

    /// The checkpoint file of a run directory.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("checkpoint.json")
    }

    /// The file's text: the envelope with the format version, the scene's fingerprint and the
    /// checksum, around the state.
    pub fn encode(&self) -> String {
        #[derive(Serialize)]
        struct State<'a> {
            source: &'a SceneSource,
            sim: &'a SimState,
            run: &'a LoopState,
        }
        let state = serde_json::to_string(&State {
            source: &self.source,
            sim: &self.sim,
            run: &self.run,
        })
        .expect("a finite state serialises");
        let fingerprint = self.source.fingerprint();
        let sum = checksum(Checkpoint::VERSION, &fingerprint, &state);
        let raw = RawValue::from_string(state).expect("serde_json writes valid JSON");
        serde_json::to_string(&Sealed {
            format_version: Checkpoint::VERSION,
            scene_fingerprint: &fingerprint,
            checksum: &sum,
            state: &raw,
        })
        .expect("the envelope serialises")
    }

    /// Writes `DIR/checkpoint.json` atomically and durably; returns its path.
    pub fn save(&self, dir: &Path) -> Result<PathBuf, CheckpointError> {
        let path = Checkpoint::path(dir);
        write_atomic(&path, self.encode().as_bytes())?;
        Ok(path)
    }

    /// Reads `DIR/checkpoint.json` and checks it: complete JSON, this format version, the
    /// checksum of what it holds, and the fingerprint of the scene it holds.
    pub fn load(dir: &Path) -> Result<Checkpoint, CheckpointError> {
        let path = Checkpoint::path(dir);
        let bytes = match std::fs::read(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(CheckpointError::Missing(path));
            }
            Err(e) => {
                return Err(CheckpointError::Output(OutputError { path, source: e }));
            }
        };
        Checkpoint::decode(&path, &bytes)
    }

    /// [`Checkpoint::load`] of the bytes of `path`.
    pub fn decode(path: &Path, bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        let foreign = |message: String| CheckpointError::Foreign {
            path: path.to_path_buf(),
            message,
        };
        let edited = |what: String| CheckpointError::Edited {
            path: path.to_path_buf(),
            what,
        };
        let value: serde_json::Value = match serde_json::from_slice(bytes) {
            Ok(v) => v,
            Err(e) if e.is_eof() => {
                return Err(CheckpointError::Truncated {
                    path: path.to_path_buf(),
                    bytes: bytes.len(),
                });
            }
            Err(e) => return Err(foreign(format!("not JSON ({e})"))),
        };
        match value.get("format_version").map(serde_json::Value::as_u64) {
            None => return Err(foreign("it has no format_version key".into())),
            Some(Some(v)) if v == u64::from(Checkpoint::VERSION) => {}
            Some(found) => {
                return Err(match found {
                    Some(found) => CheckpointError::Version {
                        path: path.to_path_buf(),
                        found,
                    },
                    None => foreign("its format_version is not a whole number".into()),
                });
            }
        }
        drop(value);
        let envelope: Envelope =
            serde_json::from_slice(bytes).map_err(|e| foreign(e.to_string()))?;
        let expected = checksum(
            envelope.format_version,
            &envelope.scene_fingerprint,
            envelope.state.get(),
        );
        if envelope.checksum != expected {
            return Err(edited(format!(
                "its checksum {} is not that of its contents ({expected})",
                envelope.checksum
            )));
        }
        let ckpt: Checkpoint = serde_json::from_str(envelope.state.get())
            .map_err(|e| foreign(format!("its state does not parse: {e}")))?;
        let fingerprint = ckpt.source.fingerprint();
        if envelope.scene_fingerprint != fingerprint {
            return Err(edited(format!(
                "its scene_fingerprint {} is not that of the scene it holds ({fingerprint})",
                envelope.scene_fingerprint
            )));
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

/// `DIR/run.json`: which scene a run directory holds, written when the run starts, so that a
/// checkpoint copied in from another run is recognised (its fingerprint differs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunManifest {
    /// The scene file as given.
    pub scene: String,
    /// [`SceneSource::fingerprint`].
    pub scene_fingerprint: String,
    /// Whether the run is at half resolution.
    pub coarse: bool,
}

impl RunManifest {
    /// The manifest file of a run directory.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join("run.json")
    }

    /// The manifest of a run of `source`.
    pub fn of(source: &SceneSource) -> RunManifest {
        RunManifest {
            scene: source.file.clone(),
            scene_fingerprint: source.fingerprint(),
            coarse: source.coarse,
        }
    }

    /// Writes `DIR/run.json` atomically.
    pub fn save(&self, dir: &Path) -> Result<(), OutputError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serialises") + "\n";
        write_atomic(&RunManifest::path(dir), text.as_bytes())
    }

    /// Checks that `ckpt`, read from `DIR/checkpoint.json`, is of the run `DIR/run.json`
    /// names. A directory without a manifest (a run of a build that wrote none) is refused
    /// too: nothing then tells whose checkpoint it is.
    pub fn check(dir: &Path, ckpt: &Checkpoint) -> Result<(), CheckpointError> {
        let path = RunManifest::path(dir);
        let manifest: RunManifest = match std::fs::read(&path) {
            Ok(bytes) => serde_json::from_slice(&bytes).map_err(|e| CheckpointError::Foreign {
                path: path.clone(),
                message: format!("not a run manifest ({e})"),
            })?,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Err(CheckpointError::Unowned {
                    path: Checkpoint::path(dir),
                    manifest: path,
                });
            }
            Err(e) => return Err(CheckpointError::Output(OutputError { path, source: e })),
        };
        let found = ckpt.source.fingerprint();
        if manifest.scene_fingerprint != found {
            return Err(CheckpointError::OtherRun {
                path: Checkpoint::path(dir),
                found,
                expected: manifest.scene_fingerprint,
                manifest: path,
            });
        }
        Ok(())
    }
}
