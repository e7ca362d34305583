//! `sphstab map`: growth-rate maps over kernel × spacing × stress, as CSV and a heatmap.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use super::CliError;
use super::args::{KernelList, Sweep, kernel_list, lattice_name, spacing_sweep, stress_sweep};
use crate::io::write_atomic;
use crate::lattice::LatticeName;
use crate::plot::{map::MapFigure, save};
use crate::stability::eigen::Branch;
use crate::stability::map::{MapCell, MapSpec, growth_map};

/// Growth-rate map: kernel(s) × spacing × stress on one lattice.
///
/// For every kernel, spacing q and stress s the growth rate γ (units c/h) is maximised over the
/// k-sample set: chain k_j = πj/N (j = 1..N); square and sc each component πj/N (j = 0..N,
/// without k = 0); hexagonal, bcc, fcc the same resolution over the whole reciprocal cell.
/// Writes CSV with the header kernel,lattice,spacing,stress,growth_rate,k1[,k2[,k3]],omega2_min
/// (k of the mode with the smallest ω², units 1/Δx) and, with --plot, a heatmap per kernel
/// (log colour scale) with the onset contour and the seed's criterion W''(Δx)σ > 0.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel names, comma-separated.
    #[arg(long, value_parser = kernel_list)]
    pub kernel: KernelList,
    /// Lattice: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_name)]
    pub lattice: LatticeName,
    /// Spacings A:B:N (N points from A to B inclusive, A > 0).
    #[arg(long, value_parser = spacing_sweep, allow_hyphen_values = true)]
    pub spacing: Sweep,
    /// Stresses A:B:N (s = σ0/(ρ0c²), positive in tension).
    #[arg(long, value_parser = stress_sweep, allow_hyphen_values = true)]
    pub stress: Sweep,
    /// k-sample resolution N.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub k_samples: u32,
    /// Branches kept: all, longitudinal (pairing), transverse.
    #[arg(long, value_enum, default_value_t = Branch::All)]
    pub branch: Branch,
    /// Output CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Heatmap figure (PNG; an SVG is written beside it).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
}

impl Args {
    /// The sweep the arguments describe.
    pub fn spec(&self) -> MapSpec {
        MapSpec {
            kernels: self.kernel.0.clone(),
            lattice: self.lattice,
            spacings: self.spacing.values(),
            stresses: self.stress.values(),
            k_samples: self.k_samples as usize,
            branch: self.branch,
        }
    }
}

/// Largest number of (kernel, spacing, stress) cells in one map.
const MAX_CELLS: usize = 50_000_000;

/// Computes a map with a progress bar on stderr when it is a terminal.
pub fn compute(spec: &MapSpec) -> Result<Vec<MapCell>, CliError> {
    let cells = spec.kernels.len() * spec.spacings.len() * spec.stresses.len();
    if cells > MAX_CELLS {
        return Err(CliError::BadInput(format!(
            "the map has {cells} cells (kernels × spacings × stresses); the limit is {MAX_CELLS}"
        )));
    }
    let rows = (spec.kernels.len() * spec.spacings.len()) as u64;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(rows).with_style(
            ProgressStyle::with_template("map {bar:40} {pos}/{len} rows, eta {eta}")
                .expect("valid template"),
        )
    } else {
        ProgressBar::hidden()
    };
    let out = growth_map(spec, &|| bar.inc(1)).map_err(|e| CliError::BadInput(e.to_string()));
    bar.finish_and_clear();
    out
}

/// The CSV text of a map.
pub fn csv(spec: &MapSpec, cells: &[MapCell]) -> String {
    let d = spec.lattice.dim();
    let mut out = String::from("kernel,lattice,spacing,stress,growth_rate");
    for i in 1..=d {
        let _ = write!(out, ",k{i}");
    }
    out += ",omega2_min\n";
    for c in cells {
        let _ = write!(
            out,
            "{},{},{},{},{}",
            c.kernel, spec.lattice, c.spacing, c.stress, c.growth_rate
        );
        for x in &c.k[..d] {
            let _ = write!(out, ",{x}");
        }
        let _ = writeln!(out, ",{}", c.omega2_min);
    }
    out
}

/// Runs `sphstab map`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let spec = a.spec();
    let cells = compute(&spec)?;
    write_atomic(&a.out, csv(&spec, &cells).as_bytes())?;
    eprintln!("wrote {}", a.out.display());
    if let Some(p) = &a.plot {
        for f in save(&MapFigure::new(&spec, &cells), &p.with_extension(""))? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
