//! The modes of a finite particle configuration, in one call: [`modes_of`] takes a
//! [`Configuration`] ([`input`]: a scene's initial state, a snapshot or CSV, a periodic lattice
//! block) and [`ModesOptions`] (how many modes, which eigen-solve), linearises it, chooses and
//! runs the eigen-solve, and returns the fastest-growing modes with where they sit and whether
//! they are proven the fastest.
//!
//! Two eigen-solves: the dense one ([`crate::stability::configuration::modes`]: every ω² of the
//! whole `dN × dN` matrix, up to order [`MAX_ORDER`]), and the sparse one
//! ([`crate::stability::sparse_modes::sparse_modes`]: the lowest `top ≤ SPARSE_MAX_TOP` ω² of
//! the sparse matrix, for self-adjoint schemes, certified by the inertia of an `LDLᵀ`
//! factorisation). [`SolvePath::Auto`] takes the sparse one where it applies, and the dense
//! one where the sparse one refuses the scheme or does not converge and the matrix fits.

pub mod input;

pub use input::{
    Configuration, FileMaterial, LatticeBlock, check_size, from_lattice_block, from_particle_file,
    from_snapshot, in_file, order_limit,
};

use serde::Serialize;

use super::configuration::{MAX_ORDER, Modes, dynamical_matrix, modes};
use super::dispersion::StabilityError;
use super::first_order::{
    diffusion_matrix, first_order_modes, transport_first_order, transport_matrix,
};
use super::regions::{Region, regions};
use super::sparse_modes::{SPARSE_MAX_TOP, sparse_modes};
use crate::linalg::sparse::Certificate;
use crate::progress::Progress;
use crate::scheme::forces::Interaction;

/// Which eigen-solve [`modes_of`] runs.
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

/// The eigen-solve that ran.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Solver {
    /// Every ω² of the dense matrix.
    Dense,
    /// The lowest ω² of the sparse matrix by shifted subspace iteration.
    Sparse,
}

/// What [`modes_of`] computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModesOptions {
    /// How many modes to report (at least 1; at most [`SPARSE_MAX_TOP`] on the sparse path).
    pub top: usize,
    /// The eigen-solve.
    pub path: SolvePath,
}

/// How the sparse path's iteration went ([`crate::linalg::sparse::SparseEigen`]
/// without its vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SparseRun {
    /// Subspace iterations made.
    pub iterations: usize,
    /// Numeric Cholesky factorisations made (one per shift tried).
    pub factorisations: usize,
    /// The final shift (below every eigenvalue), units c²/h².
    pub shift: f64,
    /// The largest relative residual `‖S x − θ x‖ / ‖S‖_G` of the reported pairs.
    pub residual: f64,
    /// `‖S‖_G`, the Gershgorin bound of the norm the residuals are relative to.
    pub norm_bound: f64,
    /// What the `LDLᵀ` inertia proves.
    pub certificate: Certificate,
}

/// The modes of a configuration and how they were found.
#[derive(Debug)]
pub struct ModesReport {
    /// The `top` fastest-growing modes, every ω² the solve gave (all of them on the dense
    /// path, the `top` lowest on the sparse one), the asymmetry and the solver kind.
    pub modes: Modes,
    /// Where each particle sits.
    pub regions: Vec<Region>,
    /// The eigen-solve that ran.
    pub solver: Solver,
    /// Whether the modes are proven the fastest-growing: always on the dense path (every ω²),
    /// by the `LDLᵀ` inertia on the sparse one.
    pub certified: bool,
    /// The sparse path's iteration, where it ran.
    pub sparse: Option<SparseRun>,
    /// Why [`SolvePath::Auto`] left the sparse path for the dense one, where it did.
    pub fallback: Option<ModesError>,
}

/// One mode of `sphstab modes --format json` (keys are a contract).
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModeRow {
    /// Re √(−ω²), units c/h.
    pub growth_rate: f64,
    /// Re ω², units c²/h².
    pub omega2: f64,
    /// Im ω² (0 for a self-adjoint scheme).
    pub omega2_imag: f64,
    /// Participation ratio: 1 when every particle moves alike, 1/N for one particle.
    pub participation: f64,
    /// The mode's share on the outer boundary's surface particles.
    pub boundary_fraction: f64,
    /// Its share on surface particles near voids.
    pub void_fraction: f64,
    /// Where it sits.
    pub location: Region,
}

/// `sphstab modes --format json` (keys are a contract).
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModesJson {
    /// Particles.
    pub n_particles: usize,
    /// The matrix order d·N.
    pub matrix_size: usize,
    /// The eigen-solve that ran: `dense` or `sparse`.
    pub path: Solver,
    /// Whether the reported modes are proven the fastest-growing: always on the dense path
    /// (every ω²), by the LDLᵀ inertia on the sparse one.
    pub certified: bool,
    /// Whether the mass-weighted matrix is symmetric (a scheme that conserves energy).
    pub self_adjoint: bool,
    /// Its relative asymmetry.
    pub asymmetry: f64,
    /// Wall-clock seconds of the whole command.
    pub seconds: f64,
    /// The reported modes, fastest-growing first.
    pub modes: Vec<ModeRow>,
}

impl ModesReport {
    /// The JSON report, with `seconds` of wall-clock time.
    pub fn json(&self, seconds: f64) -> ModesJson {
        let m = &self.modes;
        ModesJson {
            n_particles: m.n_particles,
            matrix_size: m.matrix_size,
            path: self.solver,
            certified: self.certified,
            self_adjoint: m.self_adjoint,
            asymmetry: m.asymmetry,
            seconds,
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
        }
    }
}

/// Why [`modes_of`] or a configuration reader ([`input`]) gave no modes.
#[derive(Debug, thiserror::Error)]
pub enum ModesError {
    /// The matrix is above the sparse path's limit (and so above every path's).
    #[error(
        "the configuration has {particles} particles, a {order} × {order} matrix: above the \
         sparse path's {dim}D limit {limit} (use a smaller configuration)"
    )]
    AboveSparseLimit {
        particles: usize,
        order: usize,
        dim: usize,
        limit: usize,
    },
    /// More modes than the sparse path computes, of a matrix above the dense limit.
    #[error(
        "the configuration has {particles} particles, a {order} × {order} matrix: above the \
         dense limit {MAX_ORDER}, where the sparse path computes 1..={SPARSE_MAX_TOP} modes \
         ({top} asked for; ask for fewer)"
    )]
    TooManyAboveDenseLimit {
        particles: usize,
        order: usize,
        top: usize,
    },
    /// The dense path asked for above its limit.
    #[error(
        "the dense path: the {order} × {order} matrix is above the dense limit {MAX_ORDER} \
         (the sparse path computes 1..={SPARSE_MAX_TOP} modes of it)"
    )]
    AboveDenseLimit { order: usize },
    /// More modes than the sparse path computes.
    #[error("{top} modes are out of range for the sparse path (expected 1..={SPARSE_MAX_TOP})")]
    TooManyForSparse { top: usize },
    /// A first-order scheme (transport velocity, density diffusion) on the sparse path, both at
    /// once, or on a pair potential.
    #[error(
        "the transport velocity and density diffusion are solved on the dense path, one at a \
         time, for a continuum (not the sparse path, not a pair potential)"
    )]
    FirstOrder,
    /// The sparse path refused or failed, and the matrix is above the dense limit.
    #[error("{error}; the dense path takes at most order {MAX_ORDER}")]
    NoDenseFallback { error: Box<ModesError> },
    /// An error about a file's configuration.
    #[error("{file}: {error}")]
    InFile {
        file: String,
        error: Box<ModesError>,
    },
    /// A snapshot or CSV needs a kernel.
    #[error("{file}: a kernel is required with a snapshot or CSV")]
    KernelMissing { file: String },
    /// A snapshot or CSV without a smoothing length.
    #[error("{file}: a smoothing length is required (the file gives none)")]
    SmoothingLengthMissing { file: String },
    /// An elastic scene.
    #[error(
        "{file}: modes of elastic solids are not available (the deviatoric stress is a state \
         of its own); use a fluid scene"
    )]
    ElasticScene { file: String },
    /// A periodic block too short for the kernel.
    #[error(
        "a block of {cells} cells at spacing {spacing} is shorter than twice the support \
         {support}: use more cells"
    )]
    BlockTooShort {
        cells: usize,
        spacing: f64,
        support: f64,
    },
    /// The scene file, refused with its one-line message (`FILE:LINE: ...`).
    #[error("{0}")]
    Scene(String),
    /// The snapshot or CSV.
    #[error(transparent)]
    Read(#[from] crate::snapshot::SnapshotError),
    /// The kernel.
    #[error(transparent)]
    Kernel(#[from] crate::kernel::KernelError),
    /// The initial state or the block's simulation.
    #[error(transparent)]
    State(#[from] crate::solver::model::StepError),
    /// The linearisation or the eigen-solve.
    #[error(transparent)]
    Stability(#[from] StabilityError),
}

impl ModesError {
    /// Whether the input is at fault (a configuration or request out of range, a scheme the
    /// path does not take), rather than a computation that failed.
    pub fn is_bad_input(&self) -> bool {
        match self {
            ModesError::AboveSparseLimit { .. }
            | ModesError::TooManyAboveDenseLimit { .. }
            | ModesError::AboveDenseLimit { .. }
            | ModesError::TooManyForSparse { .. }
            | ModesError::FirstOrder
            | ModesError::KernelMissing { .. }
            | ModesError::SmoothingLengthMissing { .. }
            | ModesError::ElasticScene { .. }
            | ModesError::BlockTooShort { .. }
            | ModesError::Scene(_)
            | ModesError::Read(_)
            | ModesError::Kernel(_)
            | ModesError::State(_) => true,
            ModesError::NoDenseFallback { error } | ModesError::InFile { error, .. } => {
                error.is_bad_input()
            }
            ModesError::Stability(e) => matches!(e, StabilityError::NotSelfAdjoint { .. }),
        }
    }
}

/// The first-order modes of the transport velocity or of δ-SPH: the dense path only (the
/// problems are not self-adjoint), up to order [`MAX_ORDER`].
fn first_order(
    conf: &Configuration,
    options: &ModesOptions,
    regions: &[Region],
    progress: &dyn Progress,
) -> Result<ModesReport, ModesError> {
    let n = conf.len();
    let order = match conf.diffusion {
        Some(_) => 2 * conf.order() + n,
        None => 2 * conf.order(),
    };
    if options.path == SolvePath::Sparse || conf.transport.is_some() && conf.diffusion.is_some() {
        return Err(ModesError::FirstOrder);
    }
    if order > MAX_ORDER {
        return Err(ModesError::AboveDenseLimit { order });
    }
    let Interaction::Continuum(continuum) = &conf.interaction else {
        return Err(ModesError::FirstOrder);
    };
    progress.note(&format!(
        "assembling the {order} × {order} first-order matrix"
    ));
    let (x, m, links) = (&conf.x, &conf.m, &conf.links);
    let f = match (&conf.transport, &conf.diffusion) {
        (Some((tv, dt)), _) => {
            let a = dynamical_matrix(&conf.interaction, conf.dim, x, m, links)?;
            let t = transport_matrix(tv, continuum, *dt, conf.dim, x, m, links)
                .map_err(StabilityError::from)?;
            transport_first_order(&a, &t)
        }
        (None, Some(dd)) => diffusion_matrix(&conf.interaction, dd, conf.dim, x, m, links)?,
        (None, None) => unreachable!("called for a first-order scheme"),
    };
    progress.note("eigen-solve");
    let modes = first_order_modes(&f, conf.dim, n, regions, options.top.max(1))?;
    Ok(ModesReport {
        modes,
        regions: regions.to_vec(),
        solver: Solver::Dense,
        certified: true,
        sparse: None,
        fallback: None,
    })
}

/// The `options.top` fastest-growing modes of `conf` (for a self-adjoint scheme the lowest ω²),
/// with where each particle sits and the certificate; `progress` hears of the sparse path's
/// iterations (`advance(iteration, None)` and a note of its residual) and of the stages.
///
/// The path: [`SolvePath::Dense`] and [`SolvePath::Sparse`] run that one (refusing a matrix
/// above its limit); [`SolvePath::Auto`] runs the dense path for more than
/// [`SPARSE_MAX_TOP`] modes, else the sparse path, and where that refuses the scheme (not
/// self-adjoint) or fails, the dense path if the order is at most [`MAX_ORDER`]
/// ([`ModesReport::fallback`] says why).
pub fn modes_of(
    conf: &Configuration,
    options: &ModesOptions,
    progress: &dyn Progress,
) -> Result<ModesReport, ModesError> {
    let (top, order) = (options.top.max(1), conf.order());
    check_size(conf.dim, conf.len(), top)?;
    let regions = regions(&conf.x, &conf.links);
    if conf.transport.is_some() || conf.diffusion.is_some() {
        return first_order(conf, options, &regions, progress);
    }
    let dense = |fallback| -> Result<ModesReport, ModesError> {
        progress.note(&format!(
            "assembling the {order} × {order} linearised matrix"
        ));
        let matrix = dynamical_matrix(&conf.interaction, conf.dim, &conf.x, &conf.m, &conf.links)?;
        progress.note("eigen-solve");
        let m = modes(&matrix, conf.dim, &conf.m, &regions, top)?;
        Ok(ModesReport {
            modes: m,
            regions: regions.clone(),
            solver: Solver::Dense,
            certified: true,
            sparse: None,
            fallback,
        })
    };
    let sparse = || -> Result<ModesReport, ModesError> {
        if top > SPARSE_MAX_TOP {
            return Err(ModesError::TooManyForSparse { top });
        }
        progress.note(&format!(
            "the {order} × {order} matrix kept sparse, its {top} lowest ω²"
        ));
        let (m, eigen) = sparse_modes(&conf.interaction, conf.cloud(), &regions, top, &|it, r| {
            progress.advance(it as u64, None);
            progress.note(&format!("iteration {it}, residual {r:.1e}"));
        })?;
        let certified = match eigen.certificate {
            Certificate::Proven { .. } => true,
            Certificate::Unavailable { .. } => false,
        };
        Ok(ModesReport {
            modes: m,
            regions: regions.clone(),
            solver: Solver::Sparse,
            certified,
            sparse: Some(SparseRun {
                iterations: eigen.iterations,
                factorisations: eigen.factorisations,
                shift: eigen.shift,
                residual: eigen.residual,
                norm_bound: eigen.norm_bound,
                certificate: eigen.certificate,
            }),
            fallback: None,
        })
    };
    match options.path {
        SolvePath::Dense if order > MAX_ORDER => Err(ModesError::AboveDenseLimit { order }),
        SolvePath::Dense => dense(None),
        SolvePath::Sparse => sparse(),
        SolvePath::Auto if top > SPARSE_MAX_TOP => dense(None),
        SolvePath::Auto => match sparse() {
            Ok(report) => Ok(report),
            Err(e) if order <= MAX_ORDER => dense(Some(e)),
            Err(e) if e.is_bad_input() => Err(ModesError::NoDenseFallback { error: Box::new(e) }),
            Err(e) => Err(e),
        },
    }
}
