//! `sphstab simulate SCENE.toml --out DIR`: run a scene, stream diagnostics, write snapshots
//! and checkpoints as it goes; stop with a checkpoint on Ctrl-C/SIGTERM (or after --max-steps)
//! and `--resume DIR`, also after a hard kill.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use super::CliError;
use super::progress::Bar;
use crate::scene::checkpoint::{Checkpoint, CheckpointError, SceneSource, SourceError};
use crate::scene::run::{RunControl, RunError, Summary, resume, run_controlled};

/// Run a scene file with the particle solver.
///
/// Writes DIR/diagnostics.csv (time, step, kinetic, internal and total energy, linear momentum
/// per axis, angular momentum in 2D/3D, the seeded mode's amplitude, the minimum pair
/// distance; one row every output.diagnostics_every steps, flushed as written),
/// DIR/snapshot_STEP.vtu with DIR/snapshots.pvd (ParaView) every output.snapshot_every steps,
/// and DIR/summary.json at the end. A non-finite value stops the run, naming the step, particle
/// and quantity; everything written until then stays complete. Scene keys: docs/scenes.md.
///
/// The run writes DIR/checkpoint.json as it goes: at step 0, then every --checkpoint-every N
/// steps (scene key output.checkpoint_every), else once a minute of wall time; each is written
/// whole or not at all and flushed to disk. After a hard kill (SIGKILL, the out-of-memory
/// killer, a power cut) or a full disk, `sphstab simulate --resume DIR` continues from the last
/// checkpoint: the diagnostics rows and snapshots written after it are dropped first, and the
/// finished run is bit for bit the run that was never stopped (but for its wall time). A
/// truncated, edited or other run's checkpoint is refused in one line (exit code 2).
///
/// Ctrl-C or SIGTERM finishes the current step, writes its diagnostics row and the
/// checkpoint, and exits with code 130. --max-steps N stops the same way once the step counter
/// reaches N (exit code 0), e.g. to split a run under a batch time limit.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (TOML); not with --resume.
    #[arg(required_unless_present = "resume", conflicts_with = "resume")]
    pub scene: Option<PathBuf>,
    /// Output directory (with --resume, the run's directory: its default).
    #[arg(long, value_name = "DIR", required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Run at half the resolution: Δx doubled at the same h/Δx, and a fixed Δt doubled with it.
    #[arg(long, conflicts_with = "resume")]
    pub coarse: bool,
    /// Continue the interrupted run in DIR from DIR/checkpoint.json (the scene it keeps).
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Stop with a checkpoint once the step counter reaches N (N >= 1).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: Option<u64>,
    /// Write the checkpoint every N steps (N >= 1), overriding output.checkpoint_every; the
    /// default is once a minute of wall time.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub checkpoint_every: Option<u64>,
}

/// Set by the Ctrl-C / SIGTERM handler; the run stops after the current step.
static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// Runs `sphstab simulate`.
pub fn run(a: &Args) -> Result<(), CliError> {
    // A second signal while the checkpoint is written is ignored: the first one's step ends.
    // (The handler can be installed once per process; a second call fails harmlessly.)
    let _ = ctrlc::set_handler(|| INTERRUPT.store(true, Ordering::SeqCst));
    let bar = Bar::new("simulate", "steps").stop_on(&INTERRUPT);
    let control = |source| RunControl {
        progress: &bar,
        max_steps: a.max_steps,
        source,
        checkpoint_every: a.checkpoint_every,
    };
    let (out, summary) = match (&a.resume, &a.scene) {
        (Some(dir), _) => {
            let out = a.out.clone().unwrap_or_else(|| dir.clone());
            if &out != dir {
                return Err(CliError::BadInput(format!(
                    "--out {} differs from --resume {}: a run resumes in its own directory",
                    out.display(),
                    dir.display()
                )));
            }
            // One writer per run directory; a missing directory has no checkpoint to resume.
            let _lock = dir.is_dir().then(|| super::lock_dir(dir)).transpose()?;
            let summary = resume(dir, control(None)).map_err(|e| cli_error(e, dir))?;
            (dir.clone(), summary)
        }
        (None, Some(path)) => {
            let out = a.out.clone().expect("clap requires --out without --resume");
            let (source, scene) = SceneSource::read(path, a.coarse)
                .map_err(|e| CliError::BadInput(source_error(&e)))?;
            let _lock = super::lock_dir(&out)?;
            let summary = run_controlled(&scene, &source.file, &out, control(Some(&source)))
                .map_err(|e| cli_error(e, &out))?;
            (out, summary)
        }
        (None, None) => unreachable!("clap requires SCENE or --resume"),
    };
    bar.finish();
    finish(&out, summary)
}

/// A scene that cannot be read, in the command's words: the coarsened scene is `--coarse`'s.
fn source_error(e: &SourceError) -> String {
    match e {
        SourceError::Scene(e) => e.to_string(),
        SourceError::CoarseEmpty { file, dx } => format!(
            "{file}:0: --coarse: no particles at twice the spacing (lattice.dx = {dx}); run \
             without --coarse or enlarge the bodies"
        ),
        SourceError::CoarseStep { file, dt, end } => format!(
            "{file}:0: --coarse: the doubled step time.dt = {dt} exceeds time.end = {end} \
             (expected dt <= end); run without --coarse or lengthen the run"
        ),
    }
}

/// A run's error in the command's words. A file that could not be written (a full disk, a
/// file-size limit) stops the run; its last checkpoint is intact, and the line says so.
fn cli_error(e: RunError, out: &Path) -> CliError {
    let unwritten = |o: crate::io::OutputError| {
        let ckpt = Checkpoint::path(out);
        if ckpt.exists() {
            CliError::Failed(format!(
                "{o}; the last checkpoint {} is intact: continue with `sphstab simulate \
                 --resume {}` once there is room",
                ckpt.display(),
                out.display()
            ))
        } else {
            CliError::Output(o)
        }
    };
    match e {
        RunError::Output(o) => unwritten(o),
        RunError::Checkpoint(CheckpointError::Output(o)) => unwritten(o),
        RunError::Checkpoint(CheckpointError::Scene(s)) => CliError::BadInput(source_error(&s)),
        RunError::Checkpoint(c) => CliError::BadInput(c.to_string()),
        RunError::Snapshot(s) => CliError::Failed(s.to_string()),
    }
}

fn finish(out: &std::path::Path, summary: Summary) -> Result<(), CliError> {
    eprintln!("wrote {}", out.display());
    if let Some(c) = &summary.checkpoint {
        eprintln!(
            "stopped at step {} (t = {}); checkpoint {c}; continue with `sphstab simulate --resume {}`",
            summary.steps,
            summary.time,
            out.display()
        );
        if INTERRUPT.load(Ordering::SeqCst) {
            return Err(CliError::Interrupted);
        }
    }
    match summary.error {
        Some(e) => Err(CliError::Failed(e)),
        None => Ok(()),
    }
}
