//! `sphstab map`: growth-rate maps over kernel × spacing × stress, as CSV and a heatmap, and
//! shards of a map (`--shard I/N`, merged by `sphstab merge`; the file format is
//! [`crate::stability::shard`]'s).

use crate::scheme::grad_h::Smoothing;
use std::path::PathBuf;

use super::CliError;
use super::args::{
    KernelList, Sweep, background_pressure, density_diffusion, kernel_file, kernel_list,
    lattice_name, spacing_sweep, stress_sweep, time_step,
};
use super::progress::Bar;
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::plot::{map::MapFigure, save};
use crate::scheme::{DensityDiffusion, DiffusionForm};
use crate::stability::eigen::Branch;
use crate::stability::map::{MapCell, MapError, MapSpec, growth_map};
use crate::stability::merge::{Existing, existing_shard};
pub use crate::stability::shard::csv;
use crate::stability::shard::{MapSweep, Shard, ShardError, ShardLine, compute_shard};

/// Growth-rate map: kernel(s) × spacing × stress on one lattice.
///
/// For every kernel, spacing q and stress s the growth rate γ (units c/h) is maximised over the
/// k-sample set: chain k_j = πj/N (j = 1..N); square and sc each component πj/N (j = 0..N,
/// without k = 0); hexagonal, bcc, fcc the same resolution over the whole reciprocal cell.
/// Writes CSV with the header kernel,lattice,spacing,stress,growth_rate,k1[,k2[,k3]],omega2_min
/// (k of the mode with the smallest ω², units 1/Δx) and, with --plot, a heatmap per kernel
/// (log colour scale) with the onset contour and the paper's criterion W''(Δx)σ > 0.
/// With --shard I/N only the I-th of N contiguous, balanced slices of the CSV rows is computed
/// and written as a shard file (a comment line with the spec, then the header and the rows);
/// `sphstab merge` joins the shards into the unsharded CSV, byte for byte. A shard run locks its
/// output file (through the hidden sibling .FILE.csv.lock; a second `sphstab` writing the same
/// shard stops with exit code 2) and keeps an existing file that is already this shard of this
/// spec, complete (every row, well-formed), so that a sweep rerun after an interruption
/// computes only the shards it lacks; any other file there is recomputed and replaced.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel names, comma-separated (a --kernel-file's name among them, or the files' kernels
    /// alone without --kernel).
    #[arg(long, value_parser = kernel_list, required_unless_present = "kernel_file")]
    pub kernel: Option<KernelList>,
    /// Kernel files FILE.toml (repeatable; docs/guide.md, "Your own kernels"), mapped after the
    /// --kernel list's kernels (once each).
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file)]
    pub kernel_file: Vec<KernelName>,
    /// Lattice: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_name)]
    pub lattice: LatticeName,
    /// Spacings A:B:N (N = 1..=100000 points from A to B inclusive, 0 < A <= B <= 1000, with
    /// at most 1e5 lattice sites within every kernel's support at A).
    #[arg(long, value_parser = spacing_sweep, allow_hyphen_values = true)]
    pub spacing: Sweep,
    /// Stresses A:B:N (s = σ0/(ρ0c²), positive in tension; -100 <= A <= B <= 100).
    #[arg(long, value_parser = stress_sweep, allow_hyphen_values = true)]
    pub stress: Sweep,
    /// k-sample resolution N (1..=4096, and at most 2^22 wavevectors on the lattice: chain
    /// 4096, square 2047, hexagonal 1024, sc 160, bcc and fcc 80).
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
    /// Compute only shard I of N (1 <= I <= N <= rows of the map) and write it as a shard
    /// file for `sphstab merge`.
    #[arg(long, value_name = "I/N", value_parser = shard)]
    pub shard: Option<Shard>,
    /// δ-SPH density diffusion δ in [0, 1] with continuity density: each cell's growth rate
    /// is the largest Re λ of the state-space problem of positions, velocities and densities
    /// (omega2_min stays the undamped scheme's; --branch all only).
    #[arg(long, value_name = "DELTA", value_parser = density_diffusion)]
    pub density_diffusion: Option<f64>,
    /// The diffusion term (with --density-diffusion): molteni or antuono.
    #[arg(long, value_enum, default_value_t = DiffusionForm::Antuono, requires = "density_diffusion")]
    pub diffusion_form: DiffusionForm,
    /// The transport-velocity formulation's background pressure PB in [0, 100] (units
    /// ρ0c²), with --dt the step of its drift correction (Δt/2) â: each cell's growth rate is
    /// the largest Re λ of the first-order problem of positions and velocities (closed form;
    /// omega2_min stays the plain scheme's; --branch all only).
    #[arg(long, value_name = "PB", value_parser = background_pressure, requires = "dt", conflicts_with = "density_diffusion")]
    pub transport_velocity: Option<f64>,
    /// How h is set: fixed, or grad-h (h_i = η (m_i/ρ_i)^{1/d} with the Ω correction; each
    /// spacing's lattice with its own η = (ρ0/m)^{1/d}, by grad-h's closed form D(k)).
    #[arg(long, value_enum, default_value_t = Smoothing::Fixed, conflicts_with_all = ["density_diffusion", "transport_velocity"])]
    pub smoothing: Smoothing,
    /// Map Eulerian SPH (sph, the default) or total Lagrangian SPH of an elastic solid
    /// (total-lagrangian: its closed form D(k) = Q(γ(k)) + D_HG(k); the stress is the Cauchy
    /// stress of the stretched body in units of the P-wave modulus, and zero-energy modes
    /// count as ω² = 0).
    #[arg(long, value_enum, default_value_t = crate::scheme::shape::ShapeScheme::Sph)]
    pub scheme: crate::scheme::shape::ShapeScheme,
    #[command(flatten)]
    pub total_lagrangian: super::args::TotalLagrangianArgs,
    /// The step Δt in (0, 1e6] (units h/c) of the transport velocity's correction.
    #[arg(long, value_parser = time_step, requires = "transport_velocity")]
    pub dt: Option<f64>,
}

impl Args {
    /// The --kernel list, then the --kernel-file kernels it does not name.
    pub fn kernels(&self) -> Vec<KernelName> {
        let mut out = self.kernel.as_ref().map_or_else(Vec::new, |l| l.0.clone());
        for k in &self.kernel_file {
            if !out.contains(k) {
                out.push(*k);
            }
        }
        out
    }

    /// The sweep the arguments describe, or the one-line refusal of a scheme the map does not
    /// take.
    pub fn sweep(&self) -> Result<MapSweep, CliError> {
        use crate::scheme::shape::ShapeScheme;
        let choice = self.total_lagrangian.choice(self.scheme)?;
        let total_lagrangian = match self.scheme {
            ShapeScheme::Sph => None,
            ShapeScheme::TotalLagrangian => Some(choice),
            other => {
                return Err(CliError::BadInput(format!(
                    "map takes --scheme sph or total-lagrangian (got {other}; the chain maps of \
                     the other schemes are the `reproduce` study \"scheme maps\")"
                )));
            }
        };
        Ok(MapSweep {
            kernels: self.kernels(),
            lattice: self.lattice,
            spacing: self.spacing,
            stress: self.stress,
            k_samples: self.k_samples,
            branch: self.branch,
            diffusion: self.density_diffusion.map(|delta| DensityDiffusion {
                delta,
                form: self.diffusion_form,
            }),
            transport: self.transport_velocity.zip(self.dt),
            smoothing: self.smoothing,
            total_lagrangian,
        })
    }
}

/// Parses `--shard I/N` ([`Shard`]'s syntax).
fn shard(s: &str) -> Result<Shard, String> {
    s.parse().map_err(|e: ShardError| e.to_string())
}

/// A map error as one line naming the flag it comes from.
pub fn map_error(e: MapError) -> CliError {
    CliError::BadInput(match e {
        MapError::Shard(e @ ShardError::MoreShardsThanRows { .. }) => format!("--{e}"),
        e => e.to_string(),
    })
}

/// Computes a map with a progress bar on stderr when it is a terminal.
pub fn compute(spec: &MapSpec) -> Result<Vec<MapCell>, CliError> {
    growth_map(spec, &Bar::new("map", "rows")).map_err(map_error)
}

/// Runs `sphstab map`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let sweep = a.sweep()?;
    sweep.spec().check_inputs()?;
    if let Some(shard) = a.shard {
        if a.plot.is_some() {
            return Err(CliError::BadInput(format!(
                "--plot cannot be used with --shard {}/{} (the figure needs the whole map): \
                 plot when merging, with `sphstab merge PARTS... --out FILE.csv --plot FILE.png`",
                shard.index, shard.count
            )));
        }
        let line = ShardLine::new(&sweep, shard).map_err(|e| map_error(e.into()))?;
        let _lock = super::lock_file(&a.out)?;
        let (out, what) = (
            a.out.display(),
            format!(
                "shard {}/{} of spec {:016x}",
                shard.index, shard.count, line.fingerprint
            ),
        );
        match existing_shard(&a.out, &line) {
            Existing::Absent => {}
            Existing::Complete => {
                eprintln!("{out}: {what} already complete; skipped");
                return Ok(());
            }
            Existing::Incomplete(problem) => {
                eprintln!("{out}: {what} is incomplete ({problem}); recomputing");
            }
            Existing::Other(l) => eprintln!(
                "{out}: holds shard {}/{} of spec {:016x}, not {what}; recomputing",
                l.shard.index, l.shard.count, l.fingerprint
            ),
            Existing::NotAShard(problem) => {
                eprintln!("{out}: not a complete shard file ({problem}); recomputing {what}");
            }
        }
        let file = compute_shard(&sweep, shard, &Bar::new("map", "rows")).map_err(map_error)?;
        write_atomic(&a.out, file.text().as_bytes())?;
        let l = &file.line;
        eprintln!(
            "wrote {} (shard {}/{}: rows {}..{} of {})",
            a.out.display(),
            shard.index,
            shard.count,
            l.rows.start + 1,
            l.rows.end,
            l.total
        );
        return Ok(());
    }
    let spec = sweep.spec();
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
