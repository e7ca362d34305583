//! Input limits and value parsers shared by every front end (the CLI, scripts): each numeric
//! input must be a finite number in the range its doc comment states, and an error is one line
//! naming the value and the accepted range (the CLI adds the flag and exits with code 2). The
//! cross-input checks need more than one value: the neighbour shell a spacing implies, the
//! k-point set a resolution implies, the particles a block of cells holds. The ranges are those
//! of the scene files (`scene`) where both have the quantity.

use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::solver::output::num;

/// An input out of its accepted range: one line naming the input, its value and the range.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct LimitError(pub String);

pub use crate::stability::sweep::{MAX_SPACING, MAX_STRESS, MAX_SWEEP_POINTS, Sweep};
/// Largest |k| component, units of 1/Δx. The zone boundary is π; larger k are aliases of a k in
/// the zone, and past 1000 the phases k·R of the lattice sums lose digits for nothing.
pub const MAX_WAVENUMBER: f64 = 1000.0;
/// Largest leapfrog step, units h/c: far past the stability limit 2/ω of any mode a kernel of
/// support ≤ 3 h holds at q ≤ 1000, while (ωΔt)² stays far from overflow.
pub const MAX_DT: f64 = 1e6;
/// Largest sound speed (as in scene files).
pub const MAX_SOUND_SPEED: f64 = 1e6;
/// Largest smoothing length of a snapshot or CSV (as the scene files' lengths).
pub const MAX_LENGTH: f64 = 1e9;
/// Largest artificial-stress ε (as in scene files; Monaghan uses 0.2–0.3).
pub const MAX_EPSILON: f64 = 10.0;
/// The largest hourglass coefficient α of total Lagrangian SPH (Ganzenmüller 2015 uses
/// α = 1 to 50; beyond 100 the penalty, not the material, sets the time step).
pub const MAX_HOURGLASS: f64 = 100.0;

/// Largest artificial-viscosity coefficient α or β (as in scene files; codes use α ≈ 0.01–1).
pub const MAX_VISCOSITY: f64 = 10.0;
/// Largest number of lattice sites within the interaction radius that an analysis sums over:
/// about 10 MB of pair terms, and a millisecond per wavevector. A spacing that puts more sites
/// in the support (3D: q below about 0.07 for a support of 2 h) is refused before anything is
/// allocated.
pub const MAX_NEIGHBOURS: f64 = 1e5;
/// Largest k-sample set of a map (2^22 wavevectors, 100 MB): `--k-samples` N gives N points on
/// the chain, (N+1)² − 1 on the square, (N+1)³ − 1 on sc, (2N)² − 1 on the hexagonal and
/// (2N)³ − 1 on the bcc and fcc lattices.
pub const MAX_K_POINTS: u64 = 1 << 22;

/// Parses a kernel name, listing the valid ones on failure.
pub fn kernel_name(s: &str) -> Result<KernelName, String> {
    s.parse()
        .map_err(|e: crate::kernel::KernelError| e.to_string())
}

/// Reads, validates and registers a kernel file (docs/guide.md, "Your own kernels"): its
/// kernel, by then also known by its name; an error is `FILE:LINE: message`.
pub fn kernel_file(s: &str) -> Result<KernelName, String> {
    crate::kernel::file::load(std::path::Path::new(s)).map_err(|e| e.to_string())
}

/// Parses an integrator name, listing the valid ones on failure.
pub fn integrator_name(s: &str) -> Result<crate::integrator::IntegratorName, String> {
    s.parse()
        .map_err(|e: crate::integrator::UnknownIntegrator| e.to_string())
}

/// Parses a lattice name, listing the valid ones on failure.
pub fn lattice_name(s: &str) -> Result<LatticeName, String> {
    s.parse()
        .map_err(|e: crate::lattice::UnknownLattice| e.to_string())
}

/// A comma-separated list of kernel names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KernelList(pub Vec<KernelName>);

/// Parses a comma-separated list of kernel names.
pub fn kernel_list(s: &str) -> Result<KernelList, String> {
    s.split(',')
        .map(|k| kernel_name(k.trim()))
        .collect::<Result<_, _>>()
        .map(KernelList)
}

/// A finite number for which `ok` holds; `expected` states the range in the error.
fn ranged(s: &str, ok: impl Fn(f64) -> bool, expected: &'static str) -> Result<f64, String> {
    crate::stability::sweep::ranged(s, ok, expected).map_err(|e| e.to_string())
}

/// Parses a finite, non-negative number (a q = r/h).
pub fn non_negative(s: &str) -> Result<f64, String> {
    ranged(s, |x| x >= 0.0, "a finite number >= 0")
}

/// Parses a finite number of either sign.
pub fn finite(s: &str) -> Result<f64, String> {
    ranged(s, |_| true, "a finite number")
}

/// Parses a finite, strictly positive number.
pub fn positive(s: &str) -> Result<f64, String> {
    ranged(s, |x| x > 0.0, "a finite number > 0")
}

/// Parses a spacing q = Δx/h in (0, [`MAX_SPACING`]]. The lower end depends on the kernel and
/// the lattice: see [`check_neighbours`].
pub fn spacing(s: &str) -> Result<f64, String> {
    crate::stability::sweep::spacing(s).map_err(|e| e.to_string())
}

/// Parses a background stress s = σ0/(ρ0c²) in [−[`MAX_STRESS`], [`MAX_STRESS`]].
pub fn stress(s: &str) -> Result<f64, String> {
    crate::stability::sweep::stress(s).map_err(|e| e.to_string())
}

/// Parses a leapfrog step Δt in (0, [`MAX_DT`]] (units h/c).
pub fn time_step(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| x > 0.0 && x <= MAX_DT,
        "a finite number > 0 and <= 1e6",
    )
}

/// Parses an artificial-viscosity coefficient α in [0, [`MAX_VISCOSITY`]].
pub fn viscosity(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| (0.0..=MAX_VISCOSITY).contains(&x),
        "a finite number in [0, 10]",
    )
}

/// Largest background pressure of the transport-velocity formulation, in units of ρ0c²
/// (Adami et al. 2013 use 1 to 10).
pub const MAX_BACKGROUND_PRESSURE: f64 = 100.0;

/// Parses the transport velocity's background pressure in [0, [`MAX_BACKGROUND_PRESSURE`]].
pub fn background_pressure(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| (0.0..=MAX_BACKGROUND_PRESSURE).contains(&x),
        "a finite number in [0, 100] (units of ρ0c²)",
    )
}

/// The range of grad-h's η accepted: `h ≈ η Δx`, from fewer neighbours than any kernel
/// needs to many more than codes use (Price 2012 recommends 1.2 for the cubic spline).
pub const ETA_RANGE: (f64, f64) = (0.5, 4.0);

/// Parses grad-h's η in [`ETA_RANGE`].
pub fn eta(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| (ETA_RANGE.0..=ETA_RANGE.1).contains(&x),
        "a finite number in [0.5, 4] (h ≈ η Δx)",
    )
}

/// Parses the hourglass coefficient α of total Lagrangian SPH in [0, [`MAX_HOURGLASS`]].
pub fn hourglass(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| (0.0..=MAX_HOURGLASS).contains(&x),
        "a finite number in [0, 100] (0: no hourglass control)",
    )
}

/// Parses Poisson's ratio ν in (−1, ½).
pub fn poisson_ratio(s: &str) -> Result<f64, String> {
    ranged(s, |x| x > -1.0 && x < 0.5, "a finite number in (-1, 0.5)")
}

/// Largest δ of δ-SPH density diffusion accepted (DualSPHysics uses 0.1; above 1 the
/// diffusion outruns the sound speed on the scale h).
pub const MAX_DENSITY_DIFFUSION: f64 = 1.0;

/// Parses δ-SPH's δ in [0, [`MAX_DENSITY_DIFFUSION`]].
pub fn density_diffusion(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| (0.0..=MAX_DENSITY_DIFFUSION).contains(&x),
        "a finite number in [0, 1]",
    )
}

/// Parses a sound speed in (0, [`MAX_SOUND_SPEED`]].
pub fn sound_speed(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| x > 0.0 && x <= MAX_SOUND_SPEED,
        "a finite number > 0 and <= 1e6",
    )
}

/// Parses a length (a smoothing length h) in (0, [`MAX_LENGTH`]].
pub fn length(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| x > 0.0 && x <= MAX_LENGTH,
        "a finite number > 0 and <= 1e9",
    )
}

/// Parses a jitter amplitude J in [0, 0.5) (units Δx: below half a spacing no two particles
/// can swap or meet).
pub fn jitter(s: &str) -> Result<f64, String> {
    ranged(
        s,
        |x| (0.0..0.5).contains(&x),
        "a finite number in [0, 0.5)",
    )
}

/// A wavevector from the command line (units of 1/Δx), 1 to 3 components.
#[derive(Debug, Clone, PartialEq)]
pub struct Wavevector(pub Vec<f64>);

/// Parses a wavevector `K1[,K2[,K3]]` (units of 1/Δx), each component finite and in
/// [−[`MAX_WAVENUMBER`], [`MAX_WAVENUMBER`]]. Its dimension is checked against the lattice by
/// the subcommand ([`check_dimension`]).
pub fn wavevector(s: &str) -> Result<Wavevector, String> {
    let expected = "1 to 3 comma-separated finite numbers in [-1000, 1000]";
    let k: Vec<f64> = s
        .split(',')
        .map(|c| ranged(c, |x| x.abs() <= MAX_WAVENUMBER, expected))
        .collect::<Result<_, _>>()?;
    if k.len() > 3 {
        return Err(format!(
            "'{s}' has {} components (expected 1 to 3)",
            k.len()
        ));
    }
    Ok(Wavevector(k))
}

/// Parses a spacing sweep `A:B:N` with `0 < A <= B <= 1000` ([`spacing`]).
pub fn spacing_sweep(s: &str) -> Result<Sweep, String> {
    Sweep::spacing(s).map_err(|e| e.to_string())
}

/// Parses a stress sweep `A:B:N` with `-100 <= A <= B <= 100` ([`stress`]).
pub fn stress_sweep(s: &str) -> Result<Sweep, String> {
    Sweep::stress(s).map_err(|e| e.to_string())
}

/// Monaghan's artificial stress `EPS[:N]` (0 ≤ ε ≤ [`MAX_EPSILON`], exponent n = 1..=16,
/// default 4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArtificialStressArg {
    /// ε.
    pub epsilon: f64,
    /// n.
    pub n: i32,
}

/// Parses `EPS[:N]`.
pub fn artificial_stress(s: &str) -> Result<ArtificialStressArg, String> {
    let (e, n) = s.split_once(':').unwrap_or((s, "4"));
    let epsilon = ranged(
        e,
        |x| (0.0..=MAX_EPSILON).contains(&x),
        "a finite number in [0, 10]",
    )
    .map_err(|m| format!("artificial stress epsilon: {m}"))?;
    let n: i32 = n
        .trim()
        .parse()
        .ok()
        .filter(|n| (1..=16).contains(n))
        .ok_or_else(|| {
            format!("artificial stress exponent '{n}' is out of range (expected an integer 1..=16)")
        })?;
    Ok(ArtificialStressArg { epsilon, n })
}

/// `x` rounded up to three significant digits, as text (a bound the user can type back).
fn up3(x: f64) -> String {
    let e = x.log10().floor() as i32;
    let p = 10f64.powi(e - 2);
    let decimals = (2 - e).max(0) as usize;
    format!("{:.*}", decimals, (x / p).ceil() * p)
}

/// Refuses a spacing that puts more than [`MAX_NEIGHBOURS`] lattice sites within the interaction
/// radius `radius` (a kernel's support, or a pair potential's cut-off, units of h) on
/// `lattice`, naming `flag`, the value and the smallest spacing accepted there.
pub fn check_neighbours(
    flag: &str,
    spacing: f64,
    radius: f64,
    what: &str,
    lattice: LatticeName,
) -> Result<(), LimitError> {
    let n = lattice.sites_within(radius, spacing);
    if n <= MAX_NEIGHBOURS {
        return Ok(());
    }
    let q_min = lattice.spacing_for_sites(radius, MAX_NEIGHBOURS);
    Err(LimitError(format!(
        "{flag} {} is out of range: about {n:.2e} sites of the {lattice} lattice lie within \
         {what} ({radius} h), more than the limit {MAX_NEIGHBOURS:e} (expected {flag} >= {} \
         here)",
        num(spacing),
        up3(q_min)
    )))
}

/// Refuses a wavevector (or mode) whose number of components is not the lattice's dimension.
pub fn check_dimension(flag: &str, k: &Wavevector, lattice: LatticeName) -> Result<(), LimitError> {
    let dim = lattice.dim();
    if k.0.len() == dim {
        return Ok(());
    }
    Err(LimitError(format!(
        "{flag} {} has {} components; the {lattice} lattice needs {dim}",
        k.0.iter().map(f64::to_string).collect::<Vec<_>>().join(","),
        k.0.len()
    )))
}

/// The number of wavevectors of a map's k-sample set (see [`MAX_K_POINTS`]), saturating.
pub fn k_points(lattice: LatticeName, n: u32) -> u64 {
    lattice.k_sample_count(n)
}

/// Refuses a k-sample resolution `n` (the input `name`, e.g. `--k-samples`) whose k-sample set
/// on `lattice` exceeds [`MAX_K_POINTS`], naming the largest resolution accepted there.
pub fn check_k_samples(name: &str, n: u32, lattice: LatticeName) -> Result<(), LimitError> {
    let points = k_points(lattice, n);
    if points <= MAX_K_POINTS {
        return Ok(());
    }
    let largest = (1..=n)
        .rev()
        .find(|&m| k_points(lattice, m) <= MAX_K_POINTS)
        .unwrap_or(1);
    Err(LimitError(format!(
        "{name} {n} is out of range: it gives {points} wavevectors on the {lattice} \
         lattice, more than the limit {MAX_K_POINTS} (expected {name} <= {largest} here)"
    )))
}

/// Particles of a periodic block of `cells` conventional cells per axis (saturating).
pub fn block_particles(lattice: LatticeName, cells: u32) -> u64 {
    u64::from(cells)
        .saturating_pow(lattice.dim() as u32)
        .saturating_mul(lattice.sites_per_cell() as u64)
}

/// Refuses a cell count `cells` (the input `name`, e.g. `--cells`) whose periodic block on
/// `lattice` would hold more than `limit` particles (`why` says where the limit comes from),
/// naming the largest cell count accepted there.
pub fn check_cells(
    name: &str,
    cells: u32,
    lattice: LatticeName,
    limit: u64,
    why: &str,
) -> Result<(), LimitError> {
    let n = block_particles(lattice, cells);
    if n <= limit {
        return Ok(());
    }
    let largest = (1..=cells)
        .rev()
        .find(|&c| block_particles(lattice, c) <= limit)
        .unwrap_or(1);
    Err(LimitError(format!(
        "{name} {cells} is out of range: the {lattice} block would hold {n} particles, more \
         than the limit {limit} ({why}; expected {name} <= {largest} here)"
    )))
}
