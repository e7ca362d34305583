//! Reference problems of the benchmarks, shared by `sphstab bench` and the criterion benches
//! (`benches/`): the two reference growth-rate maps and the two solver scenes, and their timed
//! runs (medians over repetitions, [`crate::cost::median`]).

pub mod eigen;

use std::path::Path;
use std::time::Instant;

use crate::cost::median;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::scene::{Scene, SceneError, Step};
use crate::stability::eigen::Branch;
use crate::stability::map::{MapError, MapSpec, growth_map};
use crate::stability::sweep::Sweep;

/// The reference maps, by name: the chain (cubic spline, spacing 0.3:1.9:400, stress
/// −0.5:0.5:400, 512 k-samples) and the square lattice (spacing 0.4:1.6:60, stress
/// −0.3:0.3:60, 32 k-samples), every branch. `benches/numpy_map.py` computes the same maps.
pub fn reference_maps() -> [(&'static str, MapSpec); 2] {
    let v = |from, to, n| Sweep { from, to, n }.values();
    [
        (
            "chain",
            MapSpec {
                kernels: vec![KernelName::CubicSpline],
                lattice: LatticeName::Chain,
                spacings: v(0.3, 1.9, 400),
                stresses: v(-0.5, 0.5, 400),
                k_samples: 512,
                branch: Branch::All,
                diffusion: None,
                transport: None,
                smoothing: crate::scheme::grad_h::Smoothing::Fixed,
                total_lagrangian: None,
            },
        ),
        (
            "square",
            MapSpec {
                kernels: vec![KernelName::CubicSpline],
                lattice: LatticeName::Square,
                spacings: v(0.4, 1.6, 60),
                stresses: v(-0.3, 0.3, 60),
                k_samples: 32,
                branch: Branch::All,
                diffusion: None,
                transport: None,
                smoothing: crate::scheme::grad_h::Smoothing::Fixed,
                total_lagrangian: None,
            },
        ),
    ]
}

/// The fluid benchmark scene: 100 × 100 square lattice, cubic spline, h = 1.3 Δx, summation
/// density, symmetric form, s = −0.05, jitter 0.01 Δx so that positions change every step.
pub fn fluid_bench_scene() -> Scene {
    let text = r#"kernel = "cubic-spline"
[lattice]
name = "square"
cells = [100, 100]
spacing = 0.7692307692307692
[material]
stress = -0.05
[initial]
jitter = 0.01
[time]
dt = 0.02
end = 20.0
"#;
    Scene::parse(text, "fluid benchmark").expect("a valid scene")
}

/// The rings benchmark scene: analysis/scenes/rings.toml as it is (17 592 particles, elastic
/// solid, continuity density, artificial viscosity and stress, XSPH).
pub fn rings_bench_scene() -> Result<Scene, SceneError> {
    Scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis/scenes/rings.toml"))
}

/// The median wall time of `repeat` runs of `f` (seconds).
fn median_time(repeat: u32, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..repeat.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    median(&mut times)
}

/// The median wall time (seconds) of `repeat` computations of the map `spec`.
pub fn time_map(spec: &MapSpec, repeat: u32) -> Result<f64, MapError> {
    let mut out = Ok(());
    let t = median_time(repeat, || {
        if let Err(e) = growth_map(std::hint::black_box(spec), &crate::progress::Silent) {
            out = Err(e);
        }
    });
    out.map(|()| t)
}

/// A timed solver run: the particles and the median wall time of the steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverTiming {
    /// Particles of the scene.
    pub particles: usize,
    /// Median over the repetitions of the time of `steps` steps (seconds).
    pub seconds: f64,
}

/// Why a timed solver run failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The scene has an adaptive step; the benchmark needs a fixed one.
    #[error("the scene has no fixed time step")]
    NoFixedStep,
    /// The thread pool could not be built.
    #[error("{0}")]
    Threads(String),
    /// A step failed.
    #[error("{0}")]
    Step(String),
    /// An eigen-solver did not converge.
    #[error("an eigen-solver did not converge")]
    NoConvergence,
    /// The scipy oracle failed.
    #[error("{0}")]
    Oracle(String),
}

/// Runs `steps` leapfrog steps of `scene` from its initial state, `repeat` times, on `threads`
/// threads (one right-hand side per step), and returns the median time of the steps.
pub fn time_solver(
    scene: &Scene,
    steps: u64,
    repeat: u32,
    threads: usize,
) -> Result<SolverTiming, BenchError> {
    let Step::Fixed(dt) = scene.step else {
        return Err(BenchError::NoFixedStep);
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BenchError::Threads(e.to_string()))?;
    let mut particles = 0;
    let mut times = Vec::new();
    for _ in 0..repeat.max(1) {
        let seconds = pool.install(|| -> Result<f64, BenchError> {
            let mut run = scene.start().map_err(|e| BenchError::Step(e.to_string()))?;
            particles = run.sim.particles.len();
            let t = Instant::now();
            for _ in 0..steps {
                run.sim
                    .step(dt)
                    .map_err(|e| BenchError::Step(e.to_string()))?;
            }
            Ok(t.elapsed().as_secs_f64())
        })?;
        times.push(seconds);
    }
    Ok(SolverTiming {
        particles,
        seconds: median(&mut times),
    })
}
