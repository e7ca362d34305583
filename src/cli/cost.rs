//! `sphstab cost`: the work-precision studies, each a CSV, a figure and a table.

use std::path::PathBuf;

use super::CliError;
use crate::io::ensure_dir;
use crate::studies::check::{Check, table};
use crate::studies::cost::cost;
use crate::studies::{Artifacts, StudyOptions};

/// What each digit of accuracy costs in wall time.
///
/// Runs the work-precision studies and writes, for each, DIR/data/NAME.csv (method, knob,
/// median seconds, error), DIR/NAME.png/.svg (error against wall time and against the knob,
/// log-log, one line per method) and one table in DIR/cost.md:
/// - cost_onset: the chain's tension onset (cubic spline, q = 0.6) against the k-sample count
///   and the method (closed form; faer self-adjoint; automatic linearisation with faer's
///   general solve; scipy with the `scipy` feature), against the exact onset;
/// - cost_growth: the square lattice's maximum growth rate (quintic spline, q = 0.7,
///   s = −0.1) against the k-sample resolution, same methods;
/// - cost_solver_dt: the solver's measured growth rate against the CFL number cΔt/h;
/// - cost_solver_resolution: the fastest growth a chain block holds against its cells;
/// - cost_solver_energy: the leapfrog's energy error against the CFL number;
/// - cost_kernel_interpolation / cost_kernel_gradient: each kernel's SPH interpolation and
///   gradient error of a smooth field against neighbour number, with the cost per particle,
///   and the kernel-choice table (smallest neighbour number reaching 1e-2 and 1e-3).
///
/// Timings are medians of repeated runs on this machine. --quick runs smaller sizes (a few
/// seconds). DIR is locked while the command runs (DIR/.sphstab.lock): a second `sphstab`
/// writing into it stops with exit code 2.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory for the figures, cost.md and data/.
    #[arg(long, value_name = "DIR", default_value = "figures")]
    pub out: PathBuf,
    /// Smaller sizes: the same studies in a few seconds.
    #[arg(long)]
    pub quick: bool,
}

/// Runs `sphstab cost`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let _lock = super::lock_dir(&a.out)?;
    let study = cost(&StudyOptions::new(a.quick))?;
    ensure_dir(&a.out)?;
    ensure_dir(&a.out.join("data"))?;
    for p in study.data.write(&a.out)? {
        eprintln!("wrote {}", p.display());
    }
    let rows: Vec<(String, Check)> = study
        .checks
        .into_iter()
        .map(|c| ("cost".to_string(), c))
        .collect();
    print!("{}", table(&rows));
    Ok(())
}
