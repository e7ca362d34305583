//! Running a scene to its end: diagnostics rows, snapshots and the summary; checkpoints as the
//! run goes (every `output.checkpoint_every` steps, else every [`CHECKPOINT_SECONDS`] of wall
//! time), stopping early with one (on Ctrl-C/SIGTERM or after a number of steps), and resuming
//! from the last one, also after a hard kill or a full disk.

use std::path::Path;
use std::time::{Duration, Instant};

use serde::Serialize;

use super::build::{Running, Scene, Step};
use super::checkpoint::{Checkpoint, CheckpointError, LoopState, RunManifest, SceneSource};
use crate::io::{OutputError, ensure_dir, remove_stale_temporaries, write_atomic};
use crate::progress::{Progress, Silent};
use crate::solver::growth::fit_growth;
use crate::solver::output::{Diagnostics, DiagnosticsCsv, Snapshots};
use crate::solver::particles::Particles;

/// How a run reports its progress and may stop before its end, leaving a checkpoint to resume
/// from.
#[derive(Clone, Copy)]
pub struct RunControl<'a> {
    /// Told the steps done after every step (of the planned count with a fixed step; with a
    /// CFL step, of an unknown count, and noted `t = …`). When it asks to stop
    /// ([`Progress::should_stop`], e.g. a signal handler's flag), the run stops after the
    /// current step.
    pub progress: &'a dyn Progress,
    /// Stop once the step counter reaches this (a run split into parts, e.g. under a batch
    /// system's time limit).
    pub max_steps: Option<u64>,
    /// The scene's file and text, which the checkpoint keeps; without it the run writes no
    /// checkpoint and cannot stop early.
    pub source: Option<&'a SceneSource>,
    /// Write a checkpoint every this many steps (N >= 1), overriding the scene's
    /// `output.checkpoint_every`; without either, every [`CHECKPOINT_SECONDS`] of wall time.
    pub checkpoint_every: Option<u64>,
}

/// The wall time between two checkpoints of a run whose scene and flags set no step interval:
/// a run killed at any moment loses at most about this much work.
pub const CHECKPOINT_SECONDS: f64 = 60.0;

/// When a run writes its checkpoint as it goes.
#[derive(Clone, Copy, Debug)]
enum Cadence {
    /// Every N steps.
    Steps(u64),
    /// After this much wall time since the last one.
    Wall(Duration),
}

impl Cadence {
    fn due(self, step: u64, last: Instant) -> bool {
        match self {
            Cadence::Steps(n) => step.is_multiple_of(n),
            Cadence::Wall(d) => last.elapsed() >= d,
        }
    }
}

impl Default for RunControl<'_> {
    /// Silent, never stopped early.
    fn default() -> Self {
        RunControl {
            progress: &Silent,
            max_steps: None,
            source: None,
            checkpoint_every: None,
        }
    }
}

impl std::fmt::Debug for RunControl<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunControl")
            .field("max_steps", &self.max_steps)
            .field("source", &self.source)
            .field("checkpoint_every", &self.checkpoint_every)
            .finish_non_exhaustive()
    }
}

/// What a run reports (`summary.json`; keys are a contract).
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The scene's name.
    pub scene: String,
    /// "ok"; "stopped" after a non-finite value; "interrupted" when it stopped early with a
    /// checkpoint (`checkpoint`).
    pub status: &'static str,
    /// The non-finite value that stopped the run.
    pub error: Option<String>,
    /// Kernel.
    pub kernel: String,
    /// Lattice.
    pub lattice: String,
    /// The time integrator (`time.integrator`).
    pub integrator: String,
    /// Particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time.
    pub time: f64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Total energy at the start.
    pub initial_energy: f64,
    /// Total energy at the end.
    pub final_energy: f64,
    /// (E_end − E_start) / the largest energy term seen at start or end.
    pub relative_energy_change: f64,
    /// |ΔP| / Σ m|v| (the larger of start and end).
    pub momentum_drift: f64,
    /// The smallest pair distance seen at any diagnostics row, over Δx.
    pub min_pair_distance_over_dx: Option<f64>,
    /// The seeded mode's fitted growth rate (with `initial.grow`).
    pub measured_growth_rate: Option<f64>,
    /// How often the Verlet list's candidates were rebuilt (the first build included).
    pub neighbour_rebuilds: u64,
    /// The checkpoint an interrupted run left (resume with `sphstab simulate --resume DIR`).
    pub checkpoint: Option<String>,
    /// The particles where the run ended (not in `summary.json`; none if it never started).
    #[serde(skip)]
    pub final_state: Option<Particles>,
}

/// Why a run could not write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A snapshot could not be encoded or written.
    #[error(transparent)]
    Snapshot(#[from] crate::vtu::VtuError),
    /// A checkpoint could not be read or does not fit its scene.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

fn diagnostics(r: &Running) -> Diagnostics {
    let sim = &r.sim;
    Diagnostics {
        time: sim.time,
        step: sim.step,
        kinetic: sim.kinetic_energy(),
        internal: sim.internal_energy(),
        momentum: sim.momentum(),
        angular: sim.angular_momentum(),
        mode_amplitude: r
            .probe
            .as_ref()
            .map(|(m, sites)| m.amplitude(&sim.particles, &sim.domain, sites)),
        min_pair_distance: sim.pairs().min_distance().map(|d| d.0),
    }
}

/// Runs `scene` to its end time, writing `out/diagnostics.csv` (a row every
/// `output.diagnostics_every` steps, flushed as written), snapshots every
/// `output.snapshot_every` steps and `out/summary.json`. A non-finite value stops the run:
/// the summary says so and everything written stays complete. `name` labels the summary.
pub fn run_scene(scene: &Scene, name: &str, out: &Path) -> Result<Summary, RunError> {
    run_controlled(scene, name, out, RunControl::default())
}

/// [`run_scene`], reporting to `control.progress`, checkpointing and stopping early as
/// `control` says. With a source, it writes `out/run.json` ([`RunManifest`]) and
/// `out/checkpoint.json` ([`Checkpoint`]) at step 0 and then at the cadence (steps, or wall
/// time), after the step's diagnostics row and snapshot, with the rows flushed to disk first.
/// After the step in which the observer asks to stop or the step counter reaches `max_steps`,
/// it writes a diagnostics row for that step, the checkpoint and a summary with status
/// "interrupted". A stale checkpoint of an earlier run in `out` is removed; a run that reaches
/// its end removes its own after writing the summary.
pub fn run_controlled(
    scene: &Scene,
    name: &str,
    out: &Path,
    control: RunControl,
) -> Result<Summary, RunError> {
    ensure_dir(out)?;
    Checkpoint::remove(out)?;
    if let Some(source) = control.source {
        RunManifest::of(source).save(out)?;
    }
    drive(scene, name, out, control, None)
}

/// Continues the run in `out` from its last checkpoint, whether it was stopped or killed, with
/// the scene the checkpoint keeps (not the scene file as it is now). The checkpoint must be
/// intact and of this directory's run ([`Checkpoint::load`], [`RunManifest::check`]) and the
/// diagnostics must hold every row up to it. Diagnostics rows after the checkpoint's step, and
/// snapshots after it, are dropped, temporary files of a killed writer removed, and the run
/// goes on, bit for bit the run that was not interrupted. `control` may stop it again.
pub fn resume(out: &Path, control: RunControl) -> Result<Summary, RunError> {
    let ckpt = Checkpoint::load(out)?;
    RunManifest::check(out, &ckpt)?;
    let scene = ckpt.source.scene().map_err(CheckpointError::from)?;
    let name = ckpt.source.file.clone();
    let source = ckpt.source.clone();
    let control = RunControl {
        source: Some(&source),
        ..control
    };
    drive(&scene, &name, out, control, Some(ckpt))
}

fn drive(
    scene: &Scene,
    name: &str,
    out: &Path,
    control: RunControl,
    from: Option<Checkpoint>,
) -> Result<Summary, RunError> {
    let started = Instant::now();
    let csv_path = out.join("diagnostics.csv");
    let mut failure = None;
    let summary_of = |running: Option<&Running>, first: Option<&Diagnostics>| -> Summary {
        let mut s = Summary {
            scene: name.to_string(),
            status: "stopped",
            error: None,
            kernel: scene.kernel.to_string(),
            lattice: scene.lattice.to_string(),
            integrator: scene.integrator.to_string(),
            particles: running.map_or(0, |r| r.sim.particles.len()),
            steps: running.map_or(0, |r| r.sim.step),
            time: running.map_or(0.0, |r| r.sim.time),
            wall_seconds: started.elapsed().as_secs_f64(),
            initial_energy: first.map_or(0.0, |f| f.kinetic + f.internal),
            final_energy: 0.0,
            relative_energy_change: 0.0,
            momentum_drift: 0.0,
            min_pair_distance_over_dx: None,
            measured_growth_rate: None,
            neighbour_rebuilds: running.map_or(0, |r| r.sim.verlet().rebuilds()),
            checkpoint: None,
            final_state: running.map(|r| r.sim.particles.clone()),
        };
        s.final_energy = s.initial_energy;
        s
    };
    let mut running = match scene.start() {
        Ok(r) => r,
        Err(e) => {
            if from.is_none() {
                DiagnosticsCsv::create(&csv_path, scene.dim())?;
            }
            let mut s = summary_of(None, None);
            s.error = Some(e.to_string());
            write_atomic(&out.join("summary.json"), (json(&s) + "\n").as_bytes())?;
            return Ok(s);
        }
    };
    let every = scene.diagnostics_every;
    let (mut csv, mut snaps, mut state) = match from {
        None => {
            let mut csv = DiagnosticsCsv::create(&csv_path, scene.dim())?;
            let mut snaps = Snapshots::new(out);
            let first = diagnostics(&running);
            csv.write(&first)?;
            if scene.snapshot_every > 0 {
                snaps.write(&running.sim.particles, 0.0, 0)?;
            }
            let state = LoopState {
                history: vec![(0.0, first.mode_amplitude.unwrap_or(0.0))],
                min_pair: first.min_pair_distance,
                p0: running.sim.momentum(),
                scale0: running.sim.momentum_scale(),
                last: first.clone(),
                first,
                snapshots: Vec::new(),
                wall_seconds: 0.0,
            };
            (csv, snaps, state)
        }
        Some(ckpt) => {
            running
                .sim
                .restore(ckpt.sim)
                .map_err(CheckpointError::Mismatch)?;
            let at = running.sim.step;
            let (kept, rows) = DiagnosticsCsv::kept(&csv_path, |s| s <= at && s % every == 0)?;
            // The regular rows of steps 0, every, 2 every, … up to the checkpoint.
            let expected = (at / every + 1) as usize;
            if rows != expected {
                return Err(CheckpointError::Mismatch(format!(
                    "{} holds {rows} of the {expected} diagnostics rows up to the checkpoint's \
                     step {at}",
                    csv_path.display()
                ))
                .into());
            }
            remove_stale_temporaries(out)?;
            let csv = DiagnosticsCsv::resume(&csv_path, scene.dim(), &kept)?;
            let snaps = Snapshots::resume(out, ckpt.run.snapshots.clone(), at)?;
            (csv, snaps, ckpt.run)
        }
    };
    let (first, p0, scale0) = (state.first.clone(), state.p0, state.scale0);
    let wall_before = state.wall_seconds;
    let planned = match scene.step {
        Step::Fixed(dt) => (scene.end / dt).round().max(1.0) as u64,
        Step::Cfl(_) => 0,
    };
    let progress = control.progress;
    let total = (planned > 0).then_some(planned);
    progress.advance(running.sim.step, total);
    let cadence = match control.checkpoint_every.or(scene.checkpoint_every) {
        Some(n) => Cadence::Steps(n),
        None => Cadence::Wall(Duration::from_secs_f64(CHECKPOINT_SECONDS)),
    };
    // The checkpoint of the state now: the loop's state with the snapshots and the wall time.
    let seal = |running: &Running, state: &LoopState, snaps: &Snapshots, source: &SceneSource| {
        let mut run = state.clone();
        run.snapshots = snaps.entries().to_vec();
        run.wall_seconds = wall_before + started.elapsed().as_secs_f64();
        Checkpoint {
            source: source.clone(),
            sim: running.sim.state(),
            run,
        }
    };
    let mut last_checkpoint = Instant::now();
    if let (Some(source), 0) = (control.source, running.sim.step) {
        csv.sync()?;
        seal(&running, &state, &snaps, source).save(out)?;
    }
    let mut stop_row = None;
    loop {
        let dt = match scene.step {
            Step::Fixed(dt) if running.sim.step < planned => dt,
            Step::Cfl(c) if running.sim.time < scene.end => {
                running.sim.cfl_step(c).min(scene.end - running.sim.time)
            }
            Step::Fixed(_) | Step::Cfl(_) => break,
        };
        if let Err(e) = running.sim.step(dt) {
            failure = Some(e.to_string());
            break;
        }
        let step = running.sim.step;
        progress.advance(step, total);
        if total.is_none() {
            progress.note(&format!("t = {:.4e}", running.sim.time));
        }
        let at_end = match scene.step {
            Step::Fixed(_) => step == planned,
            Step::Cfl(_) => running.sim.time >= scene.end,
        };
        let stop = !at_end
            && control.source.is_some()
            && (control.max_steps.is_some_and(|m| step >= m) || progress.should_stop());
        if step % every == 0 || at_end || stop {
            // Coincident particles stop the run at the diagnostics row that sees them.
            if let Err(e) = running.sim.check_separation() {
                failure = Some(e.to_string());
                break;
            }
            let row = diagnostics(&running);
            csv.write(&row)?;
            if stop {
                stop_row = Some(row.clone());
            }
            // The loop state advances only on the regular rows, so a resumed run sees what an
            // uninterrupted one does.
            if step % every == 0 || at_end {
                if let Some(a) = row.mode_amplitude {
                    state.history.push((row.time, a));
                }
                state.min_pair = match (state.min_pair, row.min_pair_distance) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                };
                state.last = row;
            }
        }
        if scene.snapshot_every > 0 && step % scene.snapshot_every == 0 {
            snaps.write(&running.sim.particles, running.sim.time, step)?;
        }
        if stop {
            break;
        }
        if let Some(source) = control.source
            && !at_end
            && cadence.due(step, last_checkpoint)
        {
            csv.sync()?;
            seal(&running, &state, &snaps, source).save(out)?;
            last_checkpoint = Instant::now();
        }
    }
    // The end of the run so far: an interrupted run's stop row, else the last regular row.
    let interrupted = stop_row.is_some();
    let last = stop_row.unwrap_or_else(|| state.last.clone());
    let (history, min_pair) = (state.history.clone(), state.min_pair);
    let e0 = first.kinetic + first.internal;
    let e1 = last.kinetic + last.internal;
    let p1 = running.sim.momentum();
    let dp = (0..3).map(|c| (p1[c] - p0[c]).powi(2)).sum::<f64>().sqrt();
    // |ΔP| relative to Σ m|v| (the larger of start and end), energy change relative to the
    // largest energy term: both stay meaningful for a body starting at rest or near E = 0.
    let scale = scale0
        .max(running.sim.momentum_scale())
        .max(f64::MIN_POSITIVE);
    let e_scale = [
        e0,
        first.kinetic,
        first.internal,
        last.kinetic,
        last.internal,
    ]
    .iter()
    .fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
    let growth = (scene.mode.is_some() && scene.grow)
        .then(|| fit_growth(&history, scene.amplitude * scene.dx, 1e-3 * scene.dx))
        .flatten()
        .map(|f| f.rate);
    let mut s = summary_of(Some(&running), Some(&first));
    s.wall_seconds += wall_before;
    s.status = if failure.is_some() { "stopped" } else { "ok" };
    s.error = failure;
    s.final_energy = e1;
    s.relative_energy_change = (e1 - e0) / e_scale;
    s.momentum_drift = dp / scale;
    s.min_pair_distance_over_dx = min_pair.map(|d| d / scene.dx);
    s.measured_growth_rate = growth;
    if interrupted {
        let source = control
            .source
            .expect("only a run with a source stops early");
        csv.sync()?;
        let mut ckpt = seal(&running, &state, &snaps, source);
        ckpt.run.wall_seconds = s.wall_seconds;
        let path = ckpt.save(out)?;
        s.status = "interrupted";
        s.checkpoint = Some(path.display().to_string());
    }
    write_atomic(&out.join("summary.json"), (json(&s) + "\n").as_bytes())?;
    if !interrupted {
        // After the summary: a run killed between the two resumes from its last checkpoint
        // and ends the same.
        Checkpoint::remove(out)?;
    }
    Ok(s)
}

fn json(s: &Summary) -> String {
    serde_json::to_string_pretty(s).expect("a summary serialises")
}
