//! The founding paper's solid case: two rubber rings colliding (Gray, Monaghan & Swift 2001, section 5.3;
//! scenes `analysis/scenes/rings.toml` and `rings_plain.toml`), with and without the artificial
//! stress. A ring fractures when particles clump: the minimum pair distance falls below
//! `FRACTURE_DISTANCE` Δx.

use std::path::Path;

use crate::scene::{Scene, SceneError, Step};
use crate::solver::model::StepError;

/// The clumping criterion, in units of Δx.
pub const FRACTURE_DISTANCE: f64 = 0.5;

/// One run of the rings.
#[derive(Clone, Debug)]
pub struct RingsRun {
    /// "with artificial stress" or "without artificial stress".
    pub label: &'static str,
    /// Particles.
    pub particles: usize,
    /// Snapshots: time and the particles' (x, y).
    pub frames: Vec<(f64, Vec<(f64, f64)>)>,
    /// Minimum pair distance over Δx against time.
    pub min_pair: Vec<(f64, f64)>,
    /// Relative change of the total energy (the artificial viscosity removes energy).
    pub energy_change: f64,
    /// |ΔP| / Σ m|v|.
    pub momentum_drift: f64,
}

impl RingsRun {
    /// The smallest pair distance of the run, over Δx.
    pub fn min_distance(&self) -> f64 {
        self.min_pair
            .iter()
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min)
    }

    /// True if the rings clumped (minimum pair distance below [`FRACTURE_DISTANCE`] Δx).
    pub fn fractured(&self) -> bool {
        self.min_distance() < FRACTURE_DISTANCE
    }
}

/// Why the study could not run.
#[derive(Debug, thiserror::Error)]
pub enum RingsError {
    /// A scene file is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The simulation stopped.
    #[error(transparent)]
    Solver(#[from] StepError),
}

/// How a rings scene is run: its resolution halved `halvings` times ([`Scene::coarsened`],
/// which doubles Δt with Δx), its step then multiplied by `dt_scale`, up to its end or `until`,
/// whichever is earlier.
#[derive(Clone, Copy, Debug)]
pub struct RingsPlan {
    /// Halvings of the resolution.
    pub halvings: u32,
    /// Factor on the (coarsened) time step.
    pub dt_scale: f64,
    /// Stop time, if earlier than the scene's end.
    pub until: Option<f64>,
}

/// Runs the scene in `dir/file` as `plan` says, keeping `frames + 1` evenly spaced snapshots and
/// the minimum pair distance every 50 steps.
pub fn run_rings(
    dir: &Path,
    file: &str,
    label: &'static str,
    plan: RingsPlan,
    frames: usize,
) -> Result<RingsRun, RingsError> {
    let mut scene = Scene::load(&dir.join(file))?;
    for _ in 0..plan.halvings {
        scene = scene.coarsened();
    }
    let Step::Fixed(dt) = scene.step else {
        unreachable!("the rings scenes have a fixed step")
    };
    let dt = dt * plan.dt_scale;
    let until = plan.until;
    let end = until.map_or(scene.end, |t| t.min(scene.end));
    let steps = (end / dt).round() as u64;
    let every = (steps / frames.max(1) as u64).max(1);
    let mut run = scene.start()?;
    let positions = |sim: &crate::solver::simulation::Simulation| {
        sim.particles.x.iter().map(|x| (x[0], x[1])).collect()
    };
    let energy =
        |sim: &crate::solver::simulation::Simulation| sim.kinetic_energy() + sim.internal_energy();
    let (e0, p0, scale) = (
        energy(&run.sim),
        run.sim.momentum(),
        run.sim.momentum_scale(),
    );
    let dmin = |sim: &crate::solver::simulation::Simulation| {
        sim.pairs()
            .min_distance()
            .map_or(f64::INFINITY, |d| d.0 / scene.dx)
    };
    let mut out = RingsRun {
        label,
        particles: run.sim.particles.len(),
        frames: vec![(0.0, positions(&run.sim))],
        min_pair: vec![(0.0, dmin(&run.sim))],
        energy_change: 0.0,
        momentum_drift: 0.0,
    };
    for step in 1..=steps {
        run.sim.step(dt)?;
        if step % 50 == 0 {
            out.min_pair.push((run.sim.time, dmin(&run.sim)));
        }
        if step % every == 0 {
            out.frames.push((run.sim.time, positions(&run.sim)));
        }
    }
    let p1 = run.sim.momentum();
    out.energy_change = (energy(&run.sim) - e0) / e0;
    out.momentum_drift = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt() / scale;
    Ok(out)
}
