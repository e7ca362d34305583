//! `sphstab bench`: timings measured in one run, printed as medians and ratios.

use std::path::PathBuf;
use std::process::Command;

use super::CliError;
use crate::bench_cases::{
    fluid_bench_scene, reference_maps, rings_bench_scene, time_map, time_solver,
};
use crate::stability::map::mode_evaluations;

/// Time the hot paths (medians over repeated runs, in this process).
///
/// `bench map` times the two reference maps: the chain (cubic-spline, spacing
/// 0.3:1.9:400, stress -0.5:0.5:400, 512 k-samples) and the square lattice (spacing
/// 0.4:1.6:60, stress -0.3:0.3:60, 32 k-samples), and prints the median wall time and the mode
/// evaluations per second. With --numpy, it also runs the vectorised NumPy implementation of the
/// same maps (benches/numpy_map.py; needs python3 with numpy) and prints the speed-up.
///
/// `bench solver --scene rings|fluid` runs --steps leapfrog steps of the scene from its initial
/// state, --repeat times, on --threads threads, and prints the median particle-evaluations of the
/// right-hand side per second (particles × steps / s, one evaluation per step) and the ratio to
/// PySPH 1.0b2's quoted 4.5e5/s on the rings (one thread). JSON keys: particles, steps,
/// evaluations_per_step, seconds, particle_evaluations_per_second.
///
/// `bench eigen [--sizes 500,1000,2000,4000]` times faer's eigenvalues of random general and
/// symmetric matrices against scipy.linalg.eigvals / eigvalsh on the same matrices in the same
/// process (needs the scipy feature; without it only faer is timed), both on --threads threads
/// (default 1 here), and prints the ratio and how faer's time grows with n. Self-adjoint rows
/// also time what `modes --top 5` costs on faer's full decomposition and on the few-modes path
/// `modes` takes (faer's tridiagonalisation, then inverse iteration); general rows also time
/// faer's and LAPACK's Hessenberg reductions alone, and a second table splits each general
/// solve into the reduction and the QR. Each size runs --repeat times (at most 3 from
/// n = 2000), interleaved, and medians are reported. JSON: rows of n, kind, faer_seconds,
/// scipy_seconds, ratio, modes_faer_seconds, modes_toolkit_seconds, faer_reduction_seconds,
/// scipy_reduction_seconds.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to time.
    #[arg(value_enum)]
    pub target: Target,
    /// Solver scene (bench solver): fluid (a 100 × 100 periodic square lattice, cubic spline,
    /// h = 1.3 Δx, summation density) or rings (analysis/scenes/rings.toml: 17 592 particles,
    /// elastic solid, continuity density, artificial viscosity, artificial stress, XSPH).
    #[arg(long, value_enum, default_value_t = SolverScene::Fluid)]
    pub scene: SolverScene,
    /// Steps (bench solver).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub steps: u64,
    /// Threads (bench solver: default every core; bench eigen: default 1, for both libraries).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
    /// Output format (bench solver).
    #[arg(long, value_enum, default_value_t = super::args::TableFormat::Table)]
    pub format: super::args::TableFormat,
    /// Repetitions (the median is reported).
    #[arg(long, default_value_t = 7, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeat: u32,
    /// Also time the NumPy reference implementation and print the ratio (bench map).
    #[arg(long)]
    pub numpy: bool,
    /// Matrix orders (bench eigen): 1 to 16 orders, each 2..=8000.
    #[arg(long, value_delimiter = ',', default_value = "500,1000,2000,4000", value_parser = matrix_order)]
    pub sizes: Vec<usize>,
}

/// Largest matrix order of `bench eigen` (a general solve of order 8000 takes minutes).
pub const MAX_MATRIX_ORDER: usize = 8000;

/// Parses one matrix order of `--sizes`, 2..=[`MAX_MATRIX_ORDER`].
fn matrix_order(s: &str) -> Result<usize, String> {
    s.trim()
        .parse::<usize>()
        .ok()
        .filter(|n| (2..=MAX_MATRIX_ORDER).contains(n))
        .ok_or_else(|| format!("'{s}' is out of range (expected matrix orders 2..=8000)"))
}

/// Benchmark targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Target {
    /// faer's eigenvalue solves against scipy's (feature scipy), general and self-adjoint.
    Eigen,
    /// The chain and square growth-rate maps.
    Map,
    /// The particle solver's right-hand side (particle-evaluations per second).
    Solver,
}

/// Solver benchmark scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverScene {
    /// 100 × 100 periodic square lattice of fluid.
    Fluid,
    /// The colliding rubber rings (17 592 particles).
    Rings,
}

/// The solver benchmark's report (JSON keys are a contract).
#[derive(Debug, serde::Serialize)]
struct SolverReport {
    scene: &'static str,
    threads: usize,
    particles: usize,
    steps: u64,
    evaluations_per_step: u64,
    seconds: f64,
    particle_evaluations_per_second: f64,
}

/// PySPH 1.0b2 on the rings set-up, one thread of this machine (particle-evaluations per
/// second), as quoted in the solver issue; not measured here.
const PYSPH_RINGS: f64 = 4.5e5;

fn bench_solver(a: &Args) -> Result<(), CliError> {
    let threads = a
        .threads
        .map_or_else(rayon::current_num_threads, |t| t as usize);
    let (name, scene) = match a.scene {
        SolverScene::Fluid => ("fluid", fluid_bench_scene()),
        SolverScene::Rings => (
            "rings",
            rings_bench_scene().map_err(|e| CliError::BadInput(e.to_string()))?,
        ),
    };
    let timing = time_solver(&scene, a.steps, a.repeat, threads)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    let r = SolverReport {
        scene: name,
        threads,
        particles: timing.particles,
        steps: a.steps,
        evaluations_per_step: 1,
        seconds: timing.seconds,
        particle_evaluations_per_second: timing.particles as f64 * a.steps as f64 / timing.seconds,
    };
    match a.format {
        super::args::TableFormat::Json => println!("{}", super::to_json(&r)),
        super::args::TableFormat::Table => {
            println!(
                "{}: {} particles × {} steps (1 right-hand side per step) on {} thread(s): median of {} runs {:.3} s, {:.3e} particle-evaluations/s",
                r.scene,
                r.particles,
                r.steps,
                r.threads,
                a.repeat,
                r.seconds,
                r.particle_evaluations_per_second
            );
            println!(
                "  against PySPH 1.0b2's quoted {PYSPH_RINGS:.1e}/s (rings, one thread): {:.2}×",
                r.particle_evaluations_per_second / PYSPH_RINGS
            );
        }
    }
    Ok(())
}

/// Runs `sphstab bench`.
pub fn run(a: &Args) -> Result<(), CliError> {
    if a.numpy && a.target != Target::Map {
        return Err(CliError::BadInput(
            "--numpy times the NumPy maps: it goes with `bench map` only".into(),
        ));
    }
    if a.sizes.len() > 16 {
        return Err(CliError::BadInput(format!(
            "--sizes lists {} orders, more than the limit 16",
            a.sizes.len()
        )));
    }
    match a.target {
        Target::Map => bench_map(a),
        Target::Solver => bench_solver(a),
        Target::Eigen => {
            let threads = a.threads.map_or(1, |t| t as usize);
            super::bench_eigen::bench_eigen(&a.sizes, a.repeat, threads, a.format)
        }
    }
}

fn bench_map(a: &Args) -> Result<(), CliError> {
    println!(
        "| map | mode evaluations | median time [s] | evaluations/s | threads |{}",
        if a.numpy {
            " NumPy median [s] | speed-up |"
        } else {
            ""
        }
    );
    println!(
        "|---|---|---|---|---|{}",
        if a.numpy { "---|---|" } else { "" }
    );
    for (name, spec) in reference_maps() {
        let evals = mode_evaluations(&spec);
        let t = time_map(&spec, a.repeat).map_err(super::map::map_error)?;
        let mut line = format!(
            "| {name} | {evals} | {t:.4} | {:.3e} | {} |",
            evals as f64 / t,
            rayon::current_num_threads()
        );
        if a.numpy {
            let np = numpy_time(name, a.repeat)?;
            line += &format!(" {np:.4} | {:.1}x |", np / t);
        }
        println!("{line}");
    }
    Ok(())
}

/// Median time of the NumPy implementation of one reference map (in a child python3).
fn numpy_time(name: &str, repeat: u32) -> Result<f64, CliError> {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("benches/numpy_map.py");
    let out = Command::new("python3")
        .arg(&script)
        .args([name, &repeat.to_string()])
        .env("OPENBLAS_NUM_THREADS", "1")
        .output()
        .map_err(|e| CliError::BadInput(format!("--numpy needs python3 ({e})")))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().last().unwrap_or("").to_string();
        return Err(CliError::BadInput(format!(
            "--numpy: {} failed: {last} (install numpy: python3 -m pip install numpy)",
            script.display()
        )));
    }
    String::from_utf8_lossy(&out.stdout)
        .trim()
        .parse()
        .map_err(|_| CliError::BadInput("--numpy: the script printed no time".into()))
}
