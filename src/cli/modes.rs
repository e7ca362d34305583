//! `sphstab modes`: the fastest-growing modes of a finite particle configuration.

use crate::scheme::grad_h::{DEFAULT_ETA, Smoothing};
use std::path::PathBuf;
use std::time::Instant;

use super::args::{
    background_pressure, check_cells, check_neighbours, density_diffusion, kernel_file,
    kernel_name, lattice_name, length, sound_speed, spacing, stress, time_step,
};
use super::progress::Bar;
use super::{CliError, to_json};
use crate::io::ensure_dir;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::linalg::LinalgError;
use crate::linalg::sparse::Certificate;
use crate::plot::modes::{ModePanel, ModesFigure};
use crate::plot::save;
use crate::scheme::forces::Interaction;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityDiffusion, DiffusionForm, TransportVelocity};
use crate::snapshot::{FieldMap, ReadOptions};
use crate::stability::configuration::{MAX_ORDER, Modes};
use crate::stability::dispersion::StabilityError;
use crate::stability::modes::{
    Configuration, FileMaterial, LatticeBlock, ModesError, ModesOptions, SolvePath, Solver,
    SparseRun, from_lattice_block, from_particle_file, modes_of, order_limit,
};
use crate::stability::regions::Region;
use crate::stability::sparse_modes::SPARSE_MAX_TOP;

/// Unstable modes of a real particle configuration.
///
/// Assembles the dN × dN linearisation of the solver's own pair forces about the configuration
/// (exact, by dual numbers; summation density), solves it (self-adjoint on the mass-weighted
/// matrix where the scheme conserves energy, general otherwise: every ω² by faer's reduction
/// and QR, the --top modes by inverse iteration; faer's full decomposition when more than an
/// eighth of the modes are wanted) and reports the
/// --top fastest-growing modes (for a self-adjoint scheme, the smallest ω²): growth rate
/// Re √(−ω²), participation ratio (1 = every particle moves alike, 1/N = one particle), the
/// shares on the outer boundary and near voids (surface particles, with fewer than 90 % of the
/// most neighbours, on a patch that does or does not reach the body's extreme coordinates) and
/// where the mode sits (interior, boundary or void). INPUT is a scene file (its initial state) or
/// a particle snapshot of another code or of sphstab's solver, by extension: PySPH's .hdf5/.h5,
/// VTK .vtk (legacy, as DualSPHysics writes), .vtp, .vtu, or a CSV (header
/// x,y[,z],mass,density,stress[,h]); a snapshot with --kernel and --h (unless the file has one
/// h), free boundaries, and each particle's stress linearised about its own value
/// (σ_i = σ_file − c²(ρ_i − ρ_i at the file's positions), σ the file's stress or −p + tr(S)/d);
/// --field QUANTITY=ARRAY names arrays the defaults miss (docs/snapshots.md); or
/// --from-lattice L --kernel K --spacing Q --stress S --cells N builds a periodic block.
///
/// Two eigen-solves (--path): the dense one, every ω² of the whole matrix, up to order
/// 12 000 (2D: 6000 particles); the sparse one, the matrix kept sparse and only its --top (at
/// most 50) lowest ω², by subspace iteration with a shift proven below the spectrum by faer's
/// sparse Cholesky, up to order 250 000 in 2D and 48 000 in 3D, for self-adjoint schemes (SPH
/// with summation density), certified by the inertia of an LDLᵀ factorisation (no lower ω²
/// missed; JSON key `certified`). The default takes the sparse one where it applies.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A scene file (.toml: its initial particles, kernel, material and scheme) or a snapshot:
    /// PySPH HDF5 (.hdf5, .h5), VTK (.vtk legacy, .vtp, .vtu) or a particle CSV (.csv).
    #[arg(
        required_unless_present = "from_lattice",
        conflicts_with = "from_lattice"
    )]
    pub input: Option<PathBuf>,
    /// Build a periodic block of this lattice instead (with --kernel, --spacing, --stress,
    /// --cells).
    #[arg(long, value_parser = lattice_name, requires_all = ["kernel_choice", "spacing"])]
    pub from_lattice: Option<LatticeName>,
    /// Kernel of the lattice block, snapshot or CSV (a scene file names its own).
    #[arg(long, value_parser = kernel_name, group = "kernel_choice")]
    pub kernel: Option<KernelName>,
    /// A kernel file FILE.toml instead of --kernel (docs/guide.md, "Your own kernels"): f(q) as
    /// pieces with exact rational coefficients, normalised exactly.
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file, group = "kernel_choice")]
    pub kernel_file: Option<KernelName>,
    /// Smoothing length in (0, 1e9] of a snapshot (required unless the file has an array `h`
    /// with one value for every particle, to 1e-9 relative; this overrides the file's).
    #[arg(long, value_parser = length, conflicts_with = "from_lattice")]
    pub h: Option<f64>,
    /// QUANTITY=ARRAY: the snapshot's array holding QUANTITY (repeatable), where the defaults
    /// miss it. Quantities and the arrays tried without this flag: mass (mass, m, Mass),
    /// density (density, rho, Rhop, Rho), stress (stress; isotropic, positive in tension),
    /// pressure (p, pressure, Press, Pressure; σ = −p + tr(S)/d where there is no stress), h,
    /// s00 s01 s02 s11 s12 s22 (deviatoric stress), x y z (PySPH, CSV; VTK's are its points).
    /// Example: --field density=Rhop --field mass=Mass.
    #[arg(
        long = "field",
        value_name = "QUANTITY=ARRAY",
        conflicts_with = "from_lattice"
    )]
    pub fields: Vec<String>,
    /// The particle array of a PySPH file (particles/NAME), required where it has several
    /// (e.g. fluid and boundary).
    #[arg(long, value_name = "NAME", conflicts_with = "from_lattice")]
    pub particles: Option<String>,
    /// Sound speed c in (0, 1e6] of a snapshot's or CSV's fluid (default 1).
    #[arg(long, value_parser = sound_speed, conflicts_with = "from_lattice")]
    pub sound_speed: Option<f64>,
    /// Spacing q = Δx/h in (0, 1000] of the lattice block (at most 1e5 sites within the
    /// support).
    #[arg(long, value_parser = spacing, conflicts_with = "input")]
    pub spacing: Option<f64>,
    /// Background stress s in [-100, 100] of the lattice block.
    #[arg(long, value_parser = stress, default_value_t = 0.0, allow_hyphen_values = true, conflicts_with = "input")]
    pub stress: f64,
    /// Cells per axis of the lattice block (2..=4096, and a matrix order d·N within the
    /// sparse path's limit, 250 000 in 2D and 48 000 in 3D: chain 4096, square 353, hexagonal
    /// 250, sc 25, bcc 20, fcc 15; with --top above 50, the dense limit 12 000: square 77,
    /// hexagonal 54, sc 15, bcc 12, fcc 10).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(2..=4096), conflicts_with = "input")]
    pub cells: u32,
    /// Shape-function scheme (overrides the scene's). total-lagrangian: a --from-lattice block
    /// is the solid stretched to --stress (units of the P-wave modulus) over its unstretched
    /// reference; a snapshot or CSV is its own stress-free reference (volumes m/ρ).
    #[arg(long, value_enum)]
    pub scheme: Option<ShapeScheme>,
    #[command(flatten)]
    pub total_lagrangian: super::args::TotalLagrangianArgs,
    /// How many modes to report (1..=1000; at most 50 on the sparse path).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub top: u32,
    /// The eigen-solve: `auto` takes the sparse path for at most 50 modes of a self-adjoint
    /// scheme (falling back to the dense one below the dense limit when the scheme is not
    /// self-adjoint or the iteration does not converge) and the dense path otherwise; `dense`
    /// and `sparse` force one.
    #[arg(long, value_enum, default_value_t = SolvePath::Auto)]
    pub path: SolvePath,
    /// Write into DIR the mode-shape figures (modes.png/.svg: arrows on particles, the first
    /// six modes) and, for ParaView, modes.vtu: the particles with point data `mass`,
    /// `region` (0 interior, 1 boundary, 2 void) and one vector `mode_K` per reported mode
    /// (its displacement shape, unit norm; K as in the table).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The transport-velocity formulation's background pressure PB in [0, 100] (units
    /// ρ0c²), with --dt the step of its drift correction (Δt/2) â: the modes of the
    /// first-order problem of positions and velocities (dense path; growth rate max(0, Re λ),
    /// ω² = −λ²).
    #[arg(long, value_name = "PB", value_parser = background_pressure, requires = "dt")]
    pub transport_velocity: Option<f64>,
    /// The step Δt in (0, 1e6] (units h/c) of the transport velocity's correction.
    #[arg(long, value_parser = time_step, requires = "transport_velocity")]
    pub dt: Option<f64>,
    /// δ-SPH density diffusion δ in [0, 1]: the modes of the first-order problem of positions,
    /// velocities and densities about the configuration at rest with its summation densities
    /// (dense path; growth rate max(0, Re λ), ω² = −λ²).
    #[arg(long, value_name = "DELTA", value_parser = density_diffusion, conflicts_with = "transport_velocity")]
    pub density_diffusion: Option<f64>,
    /// The diffusion term (with --density-diffusion): molteni or antuono.
    #[arg(long, value_enum, default_value_t = DiffusionForm::Antuono, requires = "density_diffusion")]
    pub diffusion_form: DiffusionForm,
    /// How h is set: fixed, or grad-h (h_i = η (m_i/ρ_i)^{1/d} with the Ω correction, linearised
    /// with everything else). A --from-lattice block takes the lattice's own η = (ρ0/m)^{1/d};
    /// a snapshot or CSV takes --eta, with --h the nominal smoothing length.
    #[arg(long, value_enum, default_value_t = Smoothing::Fixed, conflicts_with_all = ["transport_velocity", "density_diffusion"])]
    pub smoothing: Smoothing,
    /// grad-h's η in [0.5, 4] for a snapshot or CSV (default 1.2).
    #[arg(long, value_name = "ETA", value_parser = super::args::eta)]
    pub eta: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = super::args::TableFormat::Table)]
    pub format: super::args::TableFormat,
}

/// The transport velocity of `conf`'s fluid at background pressure `pb` (units ρ0c²).
fn transport_of(conf: &Configuration, pb: f64) -> Result<TransportVelocity, CliError> {
    match &conf.interaction {
        Interaction::Continuum(c) => Ok(TransportVelocity {
            background_pressure: pb * c.eos.rho0 * c.eos.c * c.eos.c,
        }),
        Interaction::Potential(_) => Err(CliError::BadInput(
            "--transport-velocity needs a fluid, not a pair potential".into(),
        )),
        Interaction::TotalLagrangian(_) => Err(CliError::BadInput(
            "--transport-velocity needs a fluid, not --scheme total-lagrangian's solid".into(),
        )),
    }
}

/// The library's error in the command line's words: the flags that set what it speaks of.
fn flag_wording(e: &ModesError) -> String {
    match e {
        ModesError::TooManyAboveDenseLimit {
            particles,
            order,
            top,
        } => format!(
            "the configuration has {particles} particles, a {order} × {order} matrix: above the \
             dense limit {MAX_ORDER}, where the sparse path computes --top 1..={SPARSE_MAX_TOP} \
             modes (--top is {top}; ask for fewer)"
        ),
        ModesError::AboveDenseLimit { order } => format!(
            "--path dense: the {order} × {order} matrix is above the dense limit {MAX_ORDER} \
             (use --path auto or sparse, with --top 1..={SPARSE_MAX_TOP})"
        ),
        ModesError::TooManyForSparse { top } => format!(
            "--top {top} is out of range for the sparse path (expected 1..={SPARSE_MAX_TOP})"
        ),
        ModesError::FirstOrder => "--transport-velocity and --density-diffusion are solved on \
             the dense path, one at a time (drop --path sparse, or one of them)"
            .to_string(),
        ModesError::NoDenseFallback { error } => format!(
            "{}; the dense path takes at most order {MAX_ORDER}",
            flag_wording(error)
        ),
        ModesError::InFile { file, error } => format!("{file}: {}", flag_wording(error)),
        ModesError::KernelMissing { file } => {
            format!("{file}: --kernel is required with a snapshot or CSV")
        }
        ModesError::SmoothingLengthMissing { file } => {
            format!("{file}: --h is required (the file gives no smoothing length)")
        }
        ModesError::BlockTooShort {
            cells,
            spacing,
            support,
        } => format!(
            "--cells {cells} at --spacing {spacing} is shorter than twice the support {support}: \
             use more cells"
        ),
        ModesError::Stability(StabilityError::Linalg(LinalgError::SparseMissed { .. })) => {
            format!("{e} (use --path dense where the matrix fits)")
        }
        ModesError::AboveSparseLimit { .. }
        | ModesError::ElasticScene { .. }
        | ModesError::Scene(_)
        | ModesError::Read(_)
        | ModesError::Kernel(_)
        | ModesError::State(_)
        | ModesError::Stability(_) => e.to_string(),
    }
}

/// The library's error as the command's: exit 2 for bad input, 1 for a failed solve.
fn cli_error(e: ModesError) -> CliError {
    if e.is_bad_input() {
        CliError::BadInput(flag_wording(&e))
    } else {
        CliError::Failed(flag_wording(&e))
    }
}

/// The configuration to linearise.
fn configuration(a: &Args) -> Result<Configuration, CliError> {
    let top = a.top as usize;
    if let Some(lat) = a.from_lattice {
        let (name, q) = (
            a.kernel.or(a.kernel_file).expect("clap requires"),
            a.spacing.expect("clap requires"),
        );
        let lattice = Lattice::new(lat);
        let kernel = Kernel::new(name, lattice.dim())?;
        // The block's matrix order d·N (N = cells^d × sites per cell) within the limit.
        let limit = order_limit(lattice.dim(), top);
        check_cells(
            "--cells",
            a.cells,
            lat,
            (limit / lattice.dim()) as u64,
            &format!(
                "{}: a matrix order {} × N of at most {limit}",
                if limit == MAX_ORDER {
                    format!("the dense limit, with --top above {SPARSE_MAX_TOP}")
                } else {
                    "the sparse path's limit".to_string()
                },
                lattice.dim()
            ),
        )?;
        check_neighbours(
            "--spacing",
            q,
            kernel.support(),
            &format!("the {name} support"),
            lat,
        )?;
        if a.eta.is_some() {
            return Err(CliError::BadInput(
                "--eta is for a snapshot or CSV: a --from-lattice block under grad-h has its own \
                 η = (ρ0/m)^{1/d}, set by --spacing"
                    .into(),
            ));
        }
        return from_lattice_block(&LatticeBlock {
            lattice: lat,
            kernel: name,
            spacing: q,
            stress: a.stress,
            cells: a.cells as usize,
            scheme: a.scheme,
            smoothing: a.smoothing,
            total_lagrangian: a.total_lagrangian.choice(a.scheme.unwrap_or_default())?,
        })
        .map_err(cli_error);
    }
    let path = a
        .input
        .as_ref()
        .expect("clap requires INPUT or --from-lattice");
    if path.extension().and_then(|e| e.to_str()) != Some("toml") {
        if a.eta.is_some() && a.smoothing == Smoothing::Fixed {
            return Err(CliError::BadInput(
                "--eta applies to --smoothing grad-h".into(),
            ));
        }
        let material = FileMaterial {
            kernel: a.kernel.or(a.kernel_file),
            h: a.h,
            sound_speed: a.sound_speed,
            scheme: a.scheme,
            grad_h: a.smoothing.with_eta(a.eta.unwrap_or(DEFAULT_ETA)),
            total_lagrangian: a.total_lagrangian.choice(a.scheme.unwrap_or_default())?,
        };
        let read = ReadOptions {
            fields: FieldMap::parse(&a.fields).map_err(|e| CliError::BadInput(e.to_string()))?,
            particles: a.particles.clone(),
        };
        return from_particle_file(path, &read, &material, top).map_err(cli_error);
    }
    let ignored = [
        ("--kernel", a.kernel.is_some()),
        ("--kernel-file", a.kernel_file.is_some()),
        ("--h", a.h.is_some()),
        ("--sound-speed", a.sound_speed.is_some()),
        ("--field", !a.fields.is_empty()),
        ("--particles", a.particles.is_some()),
    ];
    if let Some((flag, _)) = ignored.iter().find(|(_, given)| *given) {
        return Err(CliError::BadInput(format!(
            "{}: {flag} is for a snapshot or CSV; a scene file names its kernel, h and material",
            path.display()
        )));
    }
    crate::scene::modes_configuration(path, a.scheme, top).map_err(cli_error)
}

/// The log lines of a sparse solve: its iteration and its certificate.
fn log_sparse(run: &SparseRun) {
    eprintln!(
        "sparse path: {} iterations, {} factorisation(s), shift {:.6e}, relative residual \
         {:.1e}",
        run.iterations, run.factorisations, run.shift, run.residual,
    );
    match run.certificate {
        Certificate::Proven { cut, below, tied } => eprintln!(
            "sparse path: no mode missed: LDLᵀ inertia puts exactly {below} ω² below \
             {cut:.6e}, as many as found{}",
            if tied > 0 {
                format!(
                    ", and {tied} more at the last reported value to 1e-9 (a degenerate \
                     set of which the table shows some)"
                )
            } else {
                String::new()
            }
        ),
        Certificate::Unavailable { cut } => eprintln!(
            "sparse path: warning: the LDLᵀ inertia below {cut:.6e} could not be trusted, \
             so these are the lowest ω² the iteration found, not proven the lowest (use \
             --path dense where the matrix fits)"
        ),
    }
}

/// The configuration and its reported modes for ParaView: point data `mass`, `region`
/// (0 interior, 1 boundary, 2 void) and `mode_1`, `mode_2`, … (each mode's displacement
/// shape, unit norm, in the table's order).
fn modes_vtk(conf: &Configuration, regions: &[Region], m: &Modes) -> vtkio::Vtk {
    use crate::vtu::{scalars, vectors};
    let mut point = vec![
        scalars("mass", conf.m.clone()),
        scalars("region", regions.iter().map(|r| r.index() as f64).collect()),
    ];
    for (k, mode) in m.modes.iter().enumerate() {
        point.push(vectors(&format!("mode_{}", k + 1), &mode.shape));
    }
    crate::vtu::vertex_grid("sphstab modes", &conf.x, point)
}

/// Runs `sphstab modes`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let t = Instant::now();
    let mut conf = configuration(a)?;
    if let (Some(pb), Some(dt)) = (a.transport_velocity, a.dt) {
        conf.transport = Some((transport_of(&conf, pb)?, dt));
    }
    conf.diffusion = a.density_diffusion.map(|delta| DensityDiffusion {
        delta,
        form: a.diffusion_form,
    });
    let options = ModesOptions {
        top: a.top as usize,
        path: a.path,
    };
    let bar = Bar::new("modes", "iterations");
    let out = modes_of(&conf, &options, &bar);
    bar.finish();
    let solved = out.map_err(cli_error)?;
    if let Some(why) = &solved.fallback {
        eprintln!("{}: taking the dense path", flag_wording(why));
    }
    if let Some(run) = &solved.sparse {
        log_sparse(run);
    }
    let (m, regions) = (&solved.modes, &solved.regions);
    let report = solved.json(t.elapsed().as_secs_f64());
    if let Some(dir) = &a.out {
        ensure_dir(dir)?;
        let fig = ModesFigure {
            positions: &conf.x,
            dim: conf.dim,
            panels: m
                .modes
                .iter()
                .take(6)
                .enumerate()
                .map(|(i, x)| ModePanel {
                    caption: format!(
                        "#{} γ = {:.4}, ω² = {:.4}, participation {:.2}, {}",
                        i + 1,
                        x.growth_rate,
                        x.omega2,
                        x.participation,
                        x.location.name()
                    ),
                    shape: x.shape.clone(),
                })
                .collect(),
        };
        for path in save(&fig, &dir.join("modes"))? {
            eprintln!("wrote {}", path.display());
        }
        let path = dir.join("modes.vtu");
        crate::vtu::write(&path, modes_vtk(&conf, regions, m))
            .map_err(|e| CliError::Failed(e.to_string()))?;
        eprintln!("wrote {}", path.display());
    }
    match a.format {
        super::args::TableFormat::Json => println!("{}", to_json(&report)),
        super::args::TableFormat::Table => {
            println!(
                "{} particles, {} × {} matrix ({}, {} path; asymmetry {:.1e}), {:.2} s\n\n\
                 | # | growth rate | ω² | participation | on boundary | near voids | sits |\n|---|---|---|---|---|---|---|",
                report.n_particles,
                report.matrix_size,
                report.matrix_size,
                if report.self_adjoint {
                    "self-adjoint"
                } else {
                    "general"
                },
                match report.path {
                    Solver::Sparse => "sparse",
                    Solver::Dense => "dense",
                },
                report.asymmetry,
                report.seconds
            );
            for (i, r) in report.modes.iter().enumerate() {
                println!(
                    "| {} | {:.8} | {:.8e} | {:.3} | {:.3} | {:.3} | {} |",
                    i + 1,
                    r.growth_rate,
                    r.omega2,
                    r.participation,
                    r.boundary_fraction,
                    r.void_fraction,
                    r.location.name()
                );
            }
        }
    }
    Ok(())
}
