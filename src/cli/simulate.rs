//! `sphstab simulate SCENE.toml --out DIR`: run a scene, stream diagnostics, write snapshots.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::{CliError, to_json};
use crate::io::{ensure_dir, write_atomic};
use crate::solver::fluid::Simulation;
use crate::solver::growth::fit_growth;
use crate::solver::output::{Diagnostics, DiagnosticsCsv, Snapshots};
use crate::solver::scene::{Running, Scene};

/// Run a scene file with the particle solver.
///
/// Writes DIR/diagnostics.csv (time, step, kinetic, internal and total energy, linear momentum
/// per axis, angular momentum in 2D/3D, the seeded mode's amplitude, the minimum pair
/// distance; one row every output.diagnostics_every steps, flushed as written),
/// DIR/snapshot_STEP.vtu with DIR/snapshots.pvd (ParaView) every output.snapshot_every steps,
/// and DIR/summary.json at the end. A non-finite value stops the run, naming the step, particle
/// and quantity; everything written until then stays complete. Scene keys: see README.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Debug, Serialize)]
struct Summary {
    scene: String,
    status: &'static str,
    error: Option<String>,
    kernel: String,
    lattice: String,
    particles: usize,
    steps: u64,
    time: f64,
    wall_seconds: f64,
    initial_energy: f64,
    final_energy: f64,
    relative_energy_change: f64,
    momentum_drift: f64,
    measured_growth_rate: Option<f64>,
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
        min_pair_distance: sim.neighbours().min_distance().map(|d| d.0),
    }
}

fn momentum_scale(sim: &Simulation) -> f64 {
    let p = &sim.particles;
    p.v.iter()
        .zip(&p.m)
        .map(|(v, m)| m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .sum()
}

/// Runs `sphstab simulate`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let scene = Scene::load(&a.scene).map_err(|e| CliError::BadInput(e.to_string()))?;
    ensure_dir(&a.out)?;
    let started = Instant::now();
    let mut running = scene.start().map_err(|e| CliError::Failed(e.to_string()))?;
    let dim = scene.lattice.dim();
    let mut csv = DiagnosticsCsv::create(&a.out.join("diagnostics.csv"), dim)?;
    let mut snaps = Snapshots::new(&a.out);
    let first = diagnostics(&running);
    csv.write(&first)?;
    if scene.snapshot_every > 0 {
        snaps
            .write(&running.sim.particles, 0.0, 0)
            .map_err(|e| CliError::Failed(e.to_string()))?;
    }
    let p0 = running.sim.momentum();
    let scale0 = momentum_scale(&running.sim);
    let steps = (scene.end / scene.dt).round().max(1.0) as u64;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(steps).with_style(
            ProgressStyle::with_template("simulate {bar:40} {pos}/{len} steps, eta {eta}")
                .expect("valid template"),
        )
    } else {
        ProgressBar::hidden()
    };
    let mut history = vec![(0.0, first.mode_amplitude.unwrap_or(0.0))];
    let mut failure = None;
    let mut last = first.clone();
    for _ in 0..steps {
        if let Err(e) = running.sim.step(scene.dt) {
            failure = Some(e.to_string());
            break;
        }
        bar.inc(1);
        let step = running.sim.step;
        if step % scene.diagnostics_every == 0 || step == steps {
            last = diagnostics(&running);
            csv.write(&last)?;
            if let Some(a) = last.mode_amplitude {
                history.push((last.time, a));
            }
        }
        if scene.snapshot_every > 0 && step % scene.snapshot_every == 0 {
            snaps
                .write(&running.sim.particles, running.sim.time, step)
                .map_err(|e| CliError::Failed(e.to_string()))?;
        }
    }
    bar.finish_and_clear();
    let e0 = first.kinetic + first.internal;
    let e1 = last.kinetic + last.internal;
    let p1 = running.sim.momentum();
    let dp = (0..3).map(|c| (p1[c] - p0[c]).powi(2)).sum::<f64>().sqrt();
    // |ΔP| relative to Σ m|v| (the larger of start and end), energy change relative to the
    // largest energy term: both stay meaningful for a body starting at rest or near E = 0.
    let scale = scale0
        .max(momentum_scale(&running.sim))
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
        .then(|| {
            fit_growth(
                &history,
                scene.amplitude * scene.spacing,
                1e-3 * scene.spacing,
            )
        })
        .flatten()
        .map(|f| f.rate);
    let summary = Summary {
        scene: a.scene.display().to_string(),
        status: if failure.is_some() { "stopped" } else { "ok" },
        error: failure.clone(),
        kernel: scene.kernel.to_string(),
        lattice: scene.lattice.to_string(),
        particles: running.sim.particles.len(),
        steps: running.sim.step,
        time: running.sim.time,
        wall_seconds: started.elapsed().as_secs_f64(),
        initial_energy: e0,
        final_energy: e1,
        relative_energy_change: (e1 - e0) / e_scale,
        momentum_drift: dp / scale,
        measured_growth_rate: growth,
    };
    write_atomic(
        &a.out.join("summary.json"),
        (to_json(&summary) + "\n").as_bytes(),
    )?;
    eprintln!("wrote {}", a.out.display());
    match failure {
        Some(e) => Err(CliError::Failed(e)),
        None => Ok(()),
    }
}
