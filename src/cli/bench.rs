//! `sphstab bench`: timings measured in one run, printed as medians and ratios.

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use super::CliError;
use super::args::Sweep;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::stability::eigen::Branch;
use crate::stability::map::{MapSpec, growth_map, mode_evaluations};

/// Time the hot paths (medians over repeated runs, in this process).
///
/// `bench map` times the two reference maps: the chain (cubic-spline, spacing
/// 0.3:1.9:400, stress -0.5:0.5:400, 512 k-samples) and the square lattice (spacing
/// 0.4:1.6:60, stress -0.3:0.3:60, 32 k-samples), and prints the median wall time and the mode
/// evaluations per second. With --numpy, it also runs the vectorised NumPy implementation of the
/// same maps (benches/numpy_map.py; needs python3 with numpy) and prints the speed-up.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to time.
    #[arg(value_enum)]
    pub target: Target,
    /// Repetitions (the median is reported).
    #[arg(long, default_value_t = 7, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeat: u32,
    /// Also time the NumPy reference implementation and print the ratio.
    #[arg(long)]
    pub numpy: bool,
}

/// Benchmark targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Target {
    /// The chain and square growth-rate maps.
    Map,
}

/// The reference maps, by name.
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
            },
        ),
    ]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs `sphstab bench`.
pub fn run(a: &Args) -> Result<(), CliError> {
    match a.target {
        Target::Map => bench_map(a),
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
        let times: Vec<f64> = (0..a.repeat)
            .map(|_| {
                let t = Instant::now();
                let cells = growth_map(&spec, &|| {}).expect("reference map");
                std::hint::black_box(cells);
                t.elapsed().as_secs_f64()
            })
            .collect();
        let t = median(times);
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
