//! `sphstab modes`: the fastest-growing modes of a finite particle configuration.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::args::{
    check_cells, check_neighbours, kernel_name, lattice_name, length, sound_speed, spacing, stress,
};
use super::{CliError, to_json};
use crate::io::ensure_dir;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::plot::modes::{ModePanel, ModesFigure};
use crate::plot::save;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityForm, LinearEos};
use crate::solver::lattice_block::periodic_block;
use crate::solver::model::Model;
use crate::solver::scene::Scene;
use crate::solver::simulation::{Simulation, links_of};
use crate::stability::configuration::{MAX_ORDER, Modes, dynamical_matrix, modes};
use crate::stability::dispersion::{LatticeDispersion, StabilityError};
use crate::stability::regions::{Region, regions};
use crate::stability::sparse_modes::{Certificate, SPARSE_MAX_ORDER, SPARSE_MAX_TOP, sparse_modes};

/// Unstable modes of a real particle configuration.
///
/// Assembles the dN × dN linearisation of the solver's own pair forces about the configuration
/// (exact, by dual numbers; summation density), solves it (self-adjoint on the mass-weighted
/// matrix where the scheme conserves energy, general otherwise: every ω² by the toolkit's
/// blocked reduction and QR, the --top modes by inverse iteration; faer's full decomposition
/// when more than an eighth of the modes are wanted) and reports the
/// --top fastest-growing modes (for a self-adjoint scheme, the smallest ω²): growth rate
/// Re √(−ω²), participation ratio (1 = every particle moves alike, 1/N = one particle), the
/// shares on the outer boundary and near voids (surface particles, with fewer than 90 % of the
/// most neighbours, on a patch that does or does not reach the body's extreme coordinates) and
/// where the mode sits (interior, boundary or void). INPUT is a scene file (its initial state), a
/// solver snapshot (.vtu) or a CSV of particles (header x,y[,z],mass,density,stress[,h]), the
/// last two with --kernel and --h (unless the CSV has h), free boundaries, and each particle's
/// stress linearised about its own value (σ_i = σ_file − c²(ρ_i − ρ_i at the file's
/// positions)); or --from-lattice L --kernel K --spacing Q --stress S --cells N builds a
/// periodic block.
///
/// Two eigen-solves (--path): the dense one, every ω² of the whole matrix, up to order
/// 12 000 (2D: 6000 particles); the sparse one, the matrix kept sparse and only its --top (at
/// most 50) lowest ω², by subspace iteration with a shift proven below the spectrum by faer's
/// sparse Cholesky, up to order 250 000 in 2D and 48 000 in 3D, for self-adjoint schemes (SPH
/// with summation density), certified by the inertia of an LDLᵀ factorisation (no lower ω²
/// missed; JSON key `certified`). The default takes the sparse one where it applies.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A scene file (.toml: its initial particles, kernel, material and scheme), a snapshot
    /// (.vtu) or a particle CSV (.csv).
    #[arg(
        required_unless_present = "from_lattice",
        conflicts_with = "from_lattice"
    )]
    pub input: Option<PathBuf>,
    /// Build a periodic block of this lattice instead (with --kernel, --spacing, --stress,
    /// --cells).
    #[arg(long, value_parser = lattice_name, requires_all = ["kernel", "spacing"])]
    pub from_lattice: Option<LatticeName>,
    /// Kernel of the lattice block, snapshot or CSV (a scene file names its own).
    #[arg(long, value_parser = kernel_name)]
    pub kernel: Option<KernelName>,
    /// Smoothing length in (0, 1e9] of a snapshot or CSV (a CSV may give it in a column `h`).
    #[arg(long, value_parser = length, conflicts_with = "from_lattice")]
    pub h: Option<f64>,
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
    /// Shape-function scheme (overrides the scene's).
    #[arg(long, value_enum)]
    pub scheme: Option<ShapeScheme>,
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
    /// Output format.
    #[arg(long, value_enum, default_value_t = super::args::TableFormat::Table)]
    pub format: super::args::TableFormat,
}

/// Which eigen-solve `modes` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SolvePath {
    /// The sparse path where it applies, else the dense one.
    Auto,
    /// The whole matrix and every ω² (up to order 12 000).
    Dense,
    /// The sparse matrix and the --top lowest ω² (self-adjoint schemes, --top ≤ 50).
    Sparse,
}

#[derive(Debug, Serialize)]
struct ModeRow {
    growth_rate: f64,
    omega2: f64,
    omega2_imag: f64,
    participation: f64,
    boundary_fraction: f64,
    void_fraction: f64,
    location: Region,
}

#[derive(Debug, Serialize)]
struct Report {
    n_particles: usize,
    matrix_size: usize,
    /// The eigen-solve that ran: `dense` or `sparse`.
    path: SolvePath,
    /// Whether the reported modes are proven the fastest-growing: always on the dense path
    /// (every ω²), by the LDLᵀ inertia on the sparse one.
    certified: bool,
    self_adjoint: bool,
    asymmetry: f64,
    seconds: f64,
    modes: Vec<ModeRow>,
}

fn bad(e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(e.to_string())
}

/// A configuration to linearise: positions, masses, links and the interaction.
struct Config {
    dim: usize,
    x: Vec<crate::lattice::Vec3>,
    m: Vec<f64>,
    links: Vec<Vec<crate::scheme::forces::Link>>,
    interaction: crate::scheme::forces::Interaction,
}

impl Config {
    fn of(sim: &Simulation) -> Config {
        let p = &sim.particles;
        Config {
            dim: p.dim,
            links: links_of(p, &sim.neighbours()),
            x: p.x.clone(),
            m: p.m.clone(),
            interaction: sim.model.interaction(),
        }
    }
}

/// A snapshot or CSV: open boundaries, summation density, each particle's own stress.
fn from_file(a: &Args, path: &std::path::Path) -> Result<Config, CliError> {
    use crate::scheme::forces::{Cloud, Continuum, Interaction};
    use crate::solver::neighbours::NeighbourList;
    use crate::solver::particles::{Domain, Particles};
    let c = crate::solver::snapshot::read_configuration(path).map_err(bad)?;
    check_order(&format!("{}: ", path.display()), c.dim, c.x.len(), a.top)?;
    let name = a.kernel.ok_or_else(|| {
        bad(format!(
            "{}: --kernel is required with a snapshot or CSV",
            path.display()
        ))
    })?;
    let h = a.h.or(c.h).ok_or_else(|| {
        bad(format!(
            "{}: --h is required (the file gives no smoothing length)",
            path.display()
        ))
    })?;
    let kernel = Kernel::new(name, c.dim)?;
    let mut p = Particles::empty(c.dim);
    p.x = c.x.clone();
    p.v = vec![[0.0; 3]; c.x.len()];
    p.m = c.m.clone();
    p.rho = c.rho.clone();
    p.sigma = c.sigma.clone();
    let domain = Domain {
        dim: c.dim,
        length: [0.0; 3],
        periodic: [false; 3],
    };
    let nl = NeighbourList::build_for(&p, &domain, &kernel, h);
    let links = links_of(&p, &nl);
    let mut continuum = Continuum {
        kernel,
        h,
        eos: LinearEos {
            c: a.sound_speed.unwrap_or(1.0),
            rho0: 1.0,
            sigma0: 0.0,
        },
        momentum: crate::scheme::MomentumName::Symmetric,
        scheme: a.scheme.unwrap_or_default(),
        artificial_stress: None,
        reference: None,
    };
    let rho = continuum.densities(&Cloud {
        dim: c.dim,
        x: &c.x,
        m: &c.m,
        links: &links,
    });
    continuum.reference = Some(rho.into_iter().zip(c.sigma).collect());
    Ok(Config {
        dim: c.dim,
        x: c.x,
        m: c.m,
        links,
        interaction: Interaction::Continuum(Box::new(continuum)),
    })
}

/// Refuses, before anything is linearised, a configuration of `n` particles whose d·n × d·n
/// matrix exceeds the sparse path's limit, or the dense limit with more than
/// [`SPARSE_MAX_TOP`] modes asked for (`what` prefixes the message).
fn check_order(what: &str, dim: usize, n: usize, top: u32) -> Result<(), CliError> {
    let order = dim.saturating_mul(n);
    let head = format!("{what}the configuration has {n} particles, a {order} × {order} matrix");
    let sparse_limit = SPARSE_MAX_ORDER[dim.clamp(1, 3) - 1];
    if order > sparse_limit {
        return Err(CliError::BadInput(format!(
            "{head}: above the sparse path's {dim}D limit {sparse_limit} (use a smaller \
             configuration)"
        )));
    }
    if order > MAX_ORDER && top as usize > SPARSE_MAX_TOP {
        return Err(CliError::BadInput(format!(
            "{head}: above the dense limit {MAX_ORDER}, where the sparse path computes \
             --top 1..={SPARSE_MAX_TOP} modes (--top is {top}; ask for fewer)"
        )));
    }
    Ok(())
}

/// The order limit of this run's path in dimension `dim`: the sparse path's when it may be
/// taken.
fn order_limit(a: &Args, dim: usize) -> usize {
    if a.top as usize <= SPARSE_MAX_TOP {
        SPARSE_MAX_ORDER[dim.clamp(1, 3) - 1]
    } else {
        MAX_ORDER
    }
}

/// The configuration to linearise.
fn configuration(a: &Args) -> Result<Config, CliError> {
    if let Some(lat) = a.from_lattice {
        let (name, q) = (
            a.kernel.expect("clap requires"),
            a.spacing.expect("clap requires"),
        );
        let lattice = Lattice::new(lat);
        let kernel = Kernel::new(name, lattice.dim())?;
        let cells = a.cells as usize;
        // The block's matrix order d·N (N = cells^d × sites per cell) within the limit.
        let limit = order_limit(a, lattice.dim());
        check_cells(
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
        if (cells as f64) * q <= 2.0 * kernel.support() {
            return Err(CliError::BadInput(format!(
                "--cells {cells} at --spacing {q} is shorter than twice the support {}: use more cells",
                kernel.support()
            )));
        }
        let rho0 = LatticeDispersion::new(&kernel, &lattice, q)
            .map_err(bad)?
            .rho0();
        let block = periodic_block(lat, [cells; 3], q);
        let eos = LinearEos {
            c: 1.0,
            rho0,
            sigma0: a.stress * rho0,
        };
        let model = Model {
            scheme: a.scheme.unwrap_or_default(),
            ..Model::fluid(kernel, 1.0, eos, DensityForm::Summation)
        };
        return Ok(Config::of(
            &Simulation::new(block.particles, block.domain, model).map_err(bad)?,
        ));
    }
    let path = a
        .input
        .as_ref()
        .expect("clap requires INPUT or --from-lattice");
    if path.extension().and_then(|e| e.to_str()) != Some("toml") {
        return from_file(a, path);
    }
    let ignored = [
        ("--kernel", a.kernel.is_some()),
        ("--h", a.h.is_some()),
        ("--sound-speed", a.sound_speed.is_some()),
    ];
    if let Some((flag, _)) = ignored.iter().find(|(_, given)| *given) {
        return Err(CliError::BadInput(format!(
            "{}: {flag} is for a snapshot or CSV; a scene file names its kernel, h and material",
            path.display()
        )));
    }
    let scene = Scene::load(path).map_err(bad)?;
    check_order(
        &format!("{}: ", path.display()),
        scene.dim(),
        scene.particle_count(),
        a.top,
    )?;
    let mut running = scene.start().map_err(bad)?;
    if let Some(s) = a.scheme {
        running.sim.model.scheme = s;
    }
    if running.sim.model.elastic.is_some() {
        return Err(CliError::BadInput(format!(
            "{}: modes of elastic solids are not available (the deviatoric stress is a state \
             of its own); use a fluid scene",
            path.display()
        )));
    }
    Ok(Config::of(&running.sim))
}

/// A spinner with the elapsed time while the eigen-solve runs (minutes at order 10 000), on
/// stderr when it is a terminal; hidden otherwise (logs keep the one line above it).
fn solve_ticker(template: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new_spinner()
        .with_style(ProgressStyle::with_template(template).expect("valid template"));
    bar.enable_steady_tick(std::time::Duration::from_millis(500));
    bar
}

/// The dense path: the whole matrix and every ω².
fn dense_path(
    a: &Args,
    conf: &Config,
    regions: &[Region],
    order: usize,
    t: Instant,
) -> Result<Modes, CliError> {
    eprintln!("assembling the {order} × {order} linearised matrix ...");
    let matrix = dynamical_matrix(&conf.interaction, conf.dim, &conf.x, &conf.m, &conf.links)
        .map_err(bad)?;
    eprintln!(
        "eigen-solve ({:.1} s so far) ...",
        t.elapsed().as_secs_f64()
    );
    let ticker = solve_ticker("eigen-solve {spinner} {elapsed}");
    let m = modes(&matrix, conf.dim, &conf.m, regions, a.top as usize)
        .map_err(|e| CliError::Failed(e.to_string()));
    ticker.finish_and_clear();
    m
}

/// The sparse path: the --top lowest ω² only, and whether the inertia proved them the lowest.
fn sparse_path(
    a: &Args,
    conf: &Config,
    regions: &[Region],
    order: usize,
) -> Result<(Modes, bool), CliError> {
    if a.top as usize > SPARSE_MAX_TOP {
        return Err(CliError::BadInput(format!(
            "--top {} is out of range for the sparse path (expected 1..={SPARSE_MAX_TOP})",
            a.top
        )));
    }
    eprintln!(
        "sparse path: the {order} × {order} linearised matrix kept sparse, its {} lowest ω² \
         by shifted subspace iteration ...",
        a.top
    );
    let ticker = solve_ticker("sparse eigen-solve {spinner} {elapsed} {msg}");
    let t = Instant::now();
    let cloud = crate::scheme::forces::Cloud {
        dim: conf.dim,
        x: &conf.x,
        m: &conf.m,
        links: &conf.links,
    };
    let out = sparse_modes(
        &conf.interaction,
        cloud,
        regions,
        a.top as usize,
        &|it, r| ticker.set_message(format!("iteration {it}, residual {r:.1e}")),
    );
    ticker.finish_and_clear();
    let (m, eigen) = out.map_err(|e| match e {
        StabilityError::NotSelfAdjoint { .. } => CliError::BadInput(e.to_string()),
        e => CliError::Failed(e.to_string()),
    })?;
    eprintln!(
        "sparse path: {} iterations, {} factorisation(s), shift {:.6e}, relative residual \
         {:.1e}, {:.1} s",
        eigen.iterations,
        eigen.factorisations,
        eigen.shift,
        eigen.residual,
        t.elapsed().as_secs_f64()
    );
    if let Some(fill) = eigen.fill {
        eprintln!(
            "sparse path: Cholesky factor in {} order: {} entries (nested dissection {}, AMD {})",
            if fill.dissection() {
                "nested-dissection"
            } else {
                "AMD"
            },
            if fill.dissection() {
                fill.dissection_factor_entries
            } else {
                fill.amd_factor_entries
            },
            fill.dissection_factor_entries,
            fill.amd_factor_entries
        );
    }
    let certified = match eigen.certificate {
        Certificate::Proven { cut, below, tied } => {
            eprintln!(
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
            );
            true
        }
        Certificate::Unavailable { cut } => {
            eprintln!(
                "sparse path: warning: the LDLᵀ inertia below {cut:.6e} could not be trusted, \
                 so these are the lowest ω² the iteration found, not proven the lowest (use \
                 --path dense where the matrix fits)"
            );
            false
        }
    };
    Ok((m, certified))
}

/// The configuration and its reported modes for ParaView: point data `mass`, `region`
/// (0 interior, 1 boundary, 2 void) and `mode_1`, `mode_2`, … (each mode's displacement
/// shape, unit norm, in the table's order).
fn modes_vtk(conf: &Config, regions: &[Region], m: &Modes) -> vtkio::Vtk {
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
    let conf = configuration(a)?;
    let order = conf.dim * conf.x.len();
    check_order("", conf.dim, conf.x.len(), a.top)?;
    let regions = regions(&conf.x, &conf.links);
    let (m, path, certified) = match a.path {
        SolvePath::Dense if order > MAX_ORDER => {
            return Err(CliError::BadInput(format!(
                "--path dense: the {order} × {order} matrix is above the dense limit \
                 {MAX_ORDER} (use --path auto or sparse, with --top 1..={SPARSE_MAX_TOP})"
            )));
        }
        SolvePath::Dense => (
            dense_path(a, &conf, &regions, order, t)?,
            SolvePath::Dense,
            true,
        ),
        SolvePath::Sparse => {
            let (m, certified) = sparse_path(a, &conf, &regions, order)?;
            (m, SolvePath::Sparse, certified)
        }
        SolvePath::Auto if a.top as usize > SPARSE_MAX_TOP => (
            dense_path(a, &conf, &regions, order, t)?,
            SolvePath::Dense,
            true,
        ),
        SolvePath::Auto => match sparse_path(a, &conf, &regions, order) {
            Ok((m, certified)) => (m, SolvePath::Sparse, certified),
            Err(e) if order <= MAX_ORDER => {
                eprintln!("{e}: taking the dense path");
                (
                    dense_path(a, &conf, &regions, order, t)?,
                    SolvePath::Dense,
                    true,
                )
            }
            Err(CliError::BadInput(e)) => {
                return Err(CliError::BadInput(format!(
                    "{e}; the dense path takes at most order {MAX_ORDER}"
                )));
            }
            Err(e) => return Err(e),
        },
    };
    let report = Report {
        n_particles: m.n_particles,
        matrix_size: m.matrix_size,
        path,
        certified,
        self_adjoint: m.self_adjoint,
        asymmetry: m.asymmetry,
        seconds: t.elapsed().as_secs_f64(),
        modes: m
            .modes
            .iter()
            .map(|x| ModeRow {
                growth_rate: x.growth_rate,
                omega2: x.omega2,
                omega2_imag: x.omega2_imag,
                participation: x.participation,
                boundary_fraction: x.boundary_fraction,
                void_fraction: x.void_fraction,
                location: x.location,
            })
            .collect(),
    };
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
        crate::vtu::write(&path, modes_vtk(&conf, &regions, &m))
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
                    SolvePath::Sparse => "sparse",
                    _ => "dense",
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
