//! The chart to choose by: for each scheme × kernel × lattice × h/Δx, whether the uniform
//! lattice is stable in tension, stable in compression, and the largest stable Courant number.
//! Its JSON keys are a contract of `sphstab choose --format json`; docs/choosing.md explains
//! how to read it.
//!
//! # Definitions
//!
//! Units h = c = 1 (docs/conventions.md). A row is one scheme ([`ChartScheme`]), one kernel,
//! one lattice and one neighbour number h/Δx, i.e. the spacing `q = Δx/h = 1/(h/Δx)`. Its
//! modes are the Bloch modes `u_j = U e^{i k·R_j}` at the k-samples of the maps
//! ([`super::ksamples::k_samples`], resolution N; [`default_k_samples`] unless asked), every
//! branch, with `Ü = −D(k) U`:
//!
//! - **a mode grows** at a background stress s when an eigenvalue ω² of `D(k)` has
//!   `Re ω² < −τ` or `|Im ω²| > τ` (a complex ω² always has a root `√(−ω²)` with positive real
//!   part), with `τ = 1e-12 max|ω²|` over the k-samples
//!   ([`super::timestep::GROWING_TOLERANCE`]), raised for the linearised schemes to their
//!   round-off level ([`LinearisedDispersion::omega2_roundoff`]). For SPH (closed form) this is
//!   the `growing` of [`super::timestep::timestep`], evaluated on lattice sums computed once
//!   for all the probed stresses (`D = (1 + 2s) M₁ − s M₂` is affine in s);
//! - **stable in tension**: no mode grows at any of the tensile stresses
//!   `s = s_t · {10⁻³, 10⁻², 10⁻¹, 1}` ([`STRESS_DIVISORS`]; `s_t` = [`DEFAULT_TENSION`] = 0.5
//!   unless asked: the range of the paper's maps, `|s| ≤ 0.5`). A stretched solid has
//!   `s ≈ σ/E`, its strain, for a bar; a fluid at negative pressure `p` has `s = −p/(ρc²)`;
//! - **stable in compression**: the same at `s = s_c · {10⁻³, 10⁻², 10⁻¹, 1}`
//!   (`s_c` = [`DEFAULT_COMPRESSION`] = −1: the pressure `p = ρc²` of an isothermal gas, the
//!   pairing chart's). Compression destabilises where the kernel's second derivative is
//!   negative at the neighbours that set `b(π)` (below the inflection point), and as pairing at
//!   high neighbour number (Dehnen & Aly 2012);
//! - `pairing`: the longitudinal branch grows at some probed compression: on sc, bcc and fcc
//!   on the high-symmetry lines of the pairing chart ([`super::pairing`]), where the branch is
//!   exactly longitudinal; in 2D the polarisation most nearly along k; on the chain every mode.
//!   `stable_compression` counts the transverse (shear) branches too, which a perfect square or
//!   simple cubic lattice under pressure mostly fails;
//! - `tension_onset` / `compression_onset`: the smallest tested |s| of that sign at which a mode
//!   grows (none when stable), so a row reads "unstable from s = 5·10⁻⁴" (an infinitesimal
//!   onset, as inside the intervals of [`super::onset`]) or "only from s = 0.5";
//! - **max_courant**: the largest stable `c Δt/h` at `s = 0` under the integrator
//!   (kick-drift-kick by default): `θ_c/ω_max` over the same k-samples, θ_c the integrator's
//!   critical ωΔt ([`super::integrators::critical_omega_dt`]); none where a mode grows at s = 0
//!   or the integrator has no stable step (rk2, epec). For SPH it is the `max_courant` of
//!   [`super::timestep::timestep`]; for the linearised schemes
//!   [`super::integrators::stable_dt`] of their largest ω², valid because a non-growing mode has
//!   real ω² ≥ 0 and each such mode is the undamped oscillator of the timestep report. The
//!   artificial stress vanishes at s = 0 (it acts on tension only): its `max_courant` is
//!   SPH's ([`ChartScheme::discretisation`]).
//!
//! The tested stresses are finite and the k-samples a grid: a growth confined to stresses
//! between two tested ones, or to a k-band narrower than the grid spacing, is not seen. The
//! exact onset of the chain is `sphstab onset`'s.
//!
//! # Schemes
//!
//! [`ChartScheme`] is the one list, with no fallback arm: a scheme added to the analysis
//! (total Lagrangian, δ-SPH, grad-h, transport velocity) is a new variant, and the compiler
//! then asks for its name, its discretisation and whether it conserves momentum. The density
//! form is not a separate scheme: continuity density linearises to the summation density's
//! D(k) plus one neutral mode per k (`super::dispersion`), so its rows are the same. Monaghan's
//! artificial viscosity is not in the chart: it acts only between approaching pairs
//! (`v_ij·r_ij < 0`), so it has no linearisation about rest; the analysis does not model it.

use std::str::FromStr;

use num_complex::Complex64;
use rayon::prelude::*;
use serde::Serialize;

use super::dispersion::{LatticeDispersion, Scratch, StabilityError};
use super::eigen::{Branch, eigenvalues_small, min_eigenvalue};
use super::integrators::stable_dt;
use super::ksamples::k_samples;
use super::linearised::{LinearisedDispersion, SchemeChoice};
use super::pairing::symmetry_lines;
use super::timestep::{GROWING_TOLERANCE, TimestepSpec, timestep};
use crate::integrator::IntegratorName;
use crate::kernel::{Kernel, KernelError, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::MomentumName;
use crate::scheme::grad_h::Smoothing;
use crate::scheme::shape::ShapeScheme;

/// A row is probed at the largest tested stress divided by each of these: `s/1000`, `s/100`,
/// `s/10`, `s`.
pub const STRESS_DIVISORS: [f64; 4] = [1000.0, 100.0, 10.0, 1.0];

/// The largest tested tension by default (the paper's maps span |s| ≤ 0.5).
pub const DEFAULT_TENSION: f64 = 0.5;

/// The largest tested compression by default: an isothermal gas, p = ρc².
pub const DEFAULT_COMPRESSION: f64 = -1.0;

/// The neighbour numbers h/Δx of the default chart: 1.0, 1.1, …, 2.0.
pub const DEFAULT_H_OVER_DX: [f64; 11] = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0];

/// Monaghan's artificial stress of the `artificial-stress` scheme: ε = 0.3, n = 4 (Gray,
/// Monaghan & Swift 2001, the rubber rings), `f = W(r)/W(Δx)`.
pub const ARTIFICIAL_STRESS: (f64, i32) = (0.3, 4);

/// The k-sample resolution N of a lattice by default: 64 on the chain (64 wavevectors), 16 in
/// 2D (288 on the square lattice, 1023 on the hexagonal), 8 in 3D (728 on sc, 4095 on bcc and
/// fcc), so that the default chart runs in seconds.
pub fn default_k_samples(lattice: LatticeName) -> usize {
    match lattice {
        LatticeName::Chain => 64,
        LatticeName::Square | LatticeName::Hexagonal => 16,
        LatticeName::Sc | LatticeName::Bcc | LatticeName::Fcc => 8,
    }
}

/// How a scheme's `D(k)` is obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Discretisation {
    /// The SPH closed form ([`super::dispersion`]), through [`super::timestep::timestep`].
    ClosedForm,
    /// Exact linearisation of the pair forces ([`super::linearised`]).
    Linearised(SchemeChoice),
}

/// The schemes of the chart: one list, no fallback arm (module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChartScheme {
    /// Symmetric SPH, summation density (the closed form).
    Sph,
    /// SPH with the kernel-gradient correction (Randles & Libersky 1996; Bonet & Lok 1999).
    Corrected,
    /// Linear moving least squares, the founding report's EQ 6.
    Mls,
    /// Moving least squares with symmetrised area vectors, the founding report's EQ 15–16.
    SymmetrisedMls,
    /// SPH with Monaghan's artificial stress ([`ARTIFICIAL_STRESS`]).
    ArtificialStress,
}

impl ChartScheme {
    /// Every scheme, in the chart's order.
    pub const ALL: [ChartScheme; 5] = [
        ChartScheme::Sph,
        ChartScheme::Corrected,
        ChartScheme::Mls,
        ChartScheme::SymmetrisedMls,
        ChartScheme::ArtificialStress,
    ];

    /// The name on the command line and in JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            ChartScheme::Sph => "sph",
            ChartScheme::Corrected => "corrected",
            ChartScheme::Mls => "mls",
            ChartScheme::SymmetrisedMls => "symmetrised-mls",
            ChartScheme::ArtificialStress => "artificial-stress",
        }
    }

    /// How its `D(k)` is obtained at the background stress `stress`.
    ///
    /// Monaghan's artificial stress acts only on tensile principal stresses
    /// (`R = −ε σ/ρ²` for σ > 0, zero otherwise): at `s < 0` it vanishes identically near the
    /// background state and the scheme is SPH; at `s = 0` the state sits on the kink of
    /// `max(σ, 0)`, where dual numbers would take the side that the round-off of each
    /// neighbour's density picks. The chart takes the one-sided limit from compression there,
    /// SPH's `D(k)`: an infinitesimal disturbance of the state at rest is linear on that side,
    /// and the tensile side is the row's tension probes.
    pub fn discretisation(self, stress: f64) -> Discretisation {
        let shape = |scheme: ShapeScheme| {
            Discretisation::Linearised(SchemeChoice {
                scheme,
                momentum: MomentumName::Symmetric,
                artificial_stress: None,
                smoothing: Smoothing::Fixed,
            })
        };
        match self {
            ChartScheme::Sph => Discretisation::ClosedForm,
            ChartScheme::Corrected => shape(ShapeScheme::Corrected),
            ChartScheme::Mls => shape(ShapeScheme::Mls),
            ChartScheme::SymmetrisedMls => shape(ShapeScheme::SymmetrisedMls),
            ChartScheme::ArtificialStress if stress <= 0.0 => Discretisation::ClosedForm,
            ChartScheme::ArtificialStress => Discretisation::Linearised(SchemeChoice {
                scheme: ShapeScheme::Sph,
                momentum: MomentumName::Symmetric,
                artificial_stress: Some(ARTIFICIAL_STRESS),
                smoothing: Smoothing::Fixed,
            }),
        }
    }

    /// Whether its pair forces are antisymmetric on any particle set (momentum conserved).
    pub fn conserves_momentum(self) -> bool {
        match self {
            ChartScheme::Sph | ChartScheme::SymmetrisedMls | ChartScheme::ArtificialStress => true,
            ChartScheme::Corrected | ChartScheme::Mls => false,
        }
    }

    /// Every name, comma-separated (for error messages).
    pub fn valid_names() -> String {
        ChartScheme::ALL
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl std::fmt::Display for ChartScheme {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for ChartScheme {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// A scheme name that is not one of [`ChartScheme::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown scheme '{0}' (valid: {valid})", valid = ChartScheme::valid_names())]
pub struct UnknownScheme(pub String);

impl FromStr for ChartScheme {
    type Err = UnknownScheme;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ChartScheme::ALL
            .into_iter()
            .find(|c| c.as_str() == s)
            .ok_or_else(|| UnknownScheme(s.to_string()))
    }
}

/// What to chart.
#[derive(Clone, Debug)]
pub struct ChartSpec {
    /// The schemes.
    pub schemes: Vec<ChartScheme>,
    /// The kernels.
    pub kernels: Vec<KernelName>,
    /// The lattices.
    pub lattices: Vec<LatticeName>,
    /// Neighbour numbers h/Δx (each > 0).
    pub h_over_dx: Vec<f64>,
    /// The integrator of `max_courant`.
    pub integrator: IntegratorName,
    /// The largest tested tension `s_t > 0`.
    pub tension: f64,
    /// The largest tested compression `s_c < 0`.
    pub compression: f64,
    /// k-sample resolution N for every lattice (none: [`default_k_samples`]).
    pub k_samples: Option<usize>,
}

impl Default for ChartSpec {
    /// The default chart of `sphstab choose`: every scheme and every kernel of
    /// [`KernelName::ALL`] on the chain, h/Δx = 1.0 … 2.0, kick-drift-kick.
    fn default() -> Self {
        ChartSpec {
            schemes: ChartScheme::ALL.to_vec(),
            kernels: KernelName::ALL.to_vec(),
            lattices: vec![LatticeName::Chain],
            h_over_dx: DEFAULT_H_OVER_DX.to_vec(),
            integrator: IntegratorName::KickDriftKick,
            tension: DEFAULT_TENSION,
            compression: DEFAULT_COMPRESSION,
            k_samples: None,
        }
    }
}

impl ChartSpec {
    /// The checks across inputs, each one line naming the CLI's flags: no lattice, kernel,
    /// scheme or h/Δx twice; the k-sample set within [`crate::limits::MAX_K_POINTS`]; every
    /// h/Δx within each kernel's neighbour limit ([`crate::limits::check_neighbours`]) and, for
    /// the linearised schemes, within [`MAX_LINEARISED_SITES`].
    pub fn check_inputs(&self) -> Result<(), crate::limits::LimitError> {
        use crate::limits::{LimitError, check_k_samples, check_neighbours};
        fn no_repeats<T: PartialEq + std::fmt::Display>(
            flag: &str,
            v: &[T],
        ) -> Result<(), LimitError> {
            match v.iter().enumerate().find(|(i, x)| v[..*i].contains(x)) {
                Some((_, x)) => Err(LimitError(format!(
                    "{flag} lists {x} twice (expected each at most once)"
                ))),
                None => Ok(()),
            }
        }
        no_repeats("--lattice", &self.lattices)?;
        no_repeats("--kernels", &self.kernels)?;
        no_repeats("--schemes", &self.schemes)?;
        let ratios: Vec<String> = self.h_over_dx.iter().map(f64::to_string).collect();
        no_repeats("--h-over-dx", &ratios)?;
        for &l in &self.lattices {
            if let Some(n) = self.k_samples {
                check_k_samples("--k-samples", u32::try_from(n).unwrap_or(u32::MAX), l)?;
            }
            for &k in &self.kernels {
                let kernel = Kernel::new(k, l.dim()).map_err(|e| LimitError(e.to_string()))?;
                for &r in &self.h_over_dx {
                    check_neighbours(
                        "--h-over-dx",
                        1.0 / r,
                        kernel.support(),
                        &format!("the {} support", kernel.name()),
                        l,
                    )?;
                    for &s in &self.schemes {
                        let sites = linearised_sites(s, &kernel, l, r);
                        if sites > MAX_LINEARISED_SITES {
                            return Err(LimitError(format!(
                                "--h-over-dx {r} is too large for --schemes {s} with {k} on the \
                                 {l} lattice: its linearisation spans about {sites:.0} sites, \
                                 more than the limit {MAX_LINEARISED_SITES:.0} (use a smaller \
                                 h/dx, another lattice, or --schemes sph)"
                            )));
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// One row of the chart (JSON keys are a contract: `scheme`, `kernel`, `h_over_dx`,
/// `stable_tension`, `stable_compression`, `max_courant`; the others are added).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChooseRow {
    /// The scheme.
    pub scheme: ChartScheme,
    /// The kernel's name.
    pub kernel: String,
    /// h/Δx.
    pub h_over_dx: f64,
    /// No mode grows at any tested tension.
    pub stable_tension: bool,
    /// No mode grows at any tested compression.
    pub stable_compression: bool,
    /// The largest stable c Δt/h at s = 0 (none: a mode grows there, or the integrator has no
    /// stable step).
    pub max_courant: Option<f64>,
    /// The lattice's name.
    pub lattice: String,
    /// q = Δx/h = 1/(h/Δx).
    pub spacing: f64,
    /// The integrator of `max_courant`.
    pub integrator: IntegratorName,
    /// How the tension probes obtain D(k): "closed-form" or "linearised".
    pub method: &'static str,
    /// Whether the scheme conserves momentum on any particle set.
    pub conserves_momentum: bool,
    /// The tensile stresses tested, ascending.
    pub tension_tested: Vec<f64>,
    /// The compressive stresses tested, by ascending |s|.
    pub compression_tested: Vec<f64>,
    /// The smallest tested tension at which a mode grows.
    pub tension_onset: Option<f64>,
    /// The tested compression of smallest |s| at which a mode grows.
    pub compression_onset: Option<f64>,
    /// Pairing: the longitudinal branch grows at some tested compression (closed form, and
    /// every scheme on the chain, where every mode is longitudinal; none for the linearised
    /// schemes in 2D and 3D, whose branches the chart does not separate).
    pub pairing: Option<bool>,
    /// The largest growth rate γ over the tested tensions (c/h).
    pub growth_tension: f64,
    /// The largest growth rate γ over the tested compressions (c/h).
    pub growth_compression: f64,
    /// ω²_max at s = 0 (c²/h²): `max_courant = θ_c/ω_max`.
    pub omega2_max: f64,
    /// The k-sample resolution N.
    pub k_samples: usize,
}

/// Why a chart cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChooseError {
    /// A kernel that cannot be built in the lattice's dimension.
    #[error(transparent)]
    Kernel(#[from] KernelError),
    /// A neighbour number that is not finite and positive.
    #[error("h/dx {0} is out of range (expected a finite number > 0)")]
    BadRatio(f64),
    /// A largest tested stress of the wrong sign.
    #[error("the largest tested {which} {value} is out of range (expected {expected})")]
    BadStress {
        /// "tension" or "compression".
        which: &'static str,
        /// The value.
        value: f64,
        /// The accepted range.
        expected: &'static str,
    },
    /// The analysis failed at one row.
    #[error("{scheme}, {kernel}, {lattice}, h/dx = {h_over_dx}: {source}")]
    Row {
        /// The scheme.
        scheme: ChartScheme,
        /// The kernel.
        kernel: KernelName,
        /// The lattice.
        lattice: LatticeName,
        /// h/Δx.
        h_over_dx: f64,
        /// The analysis' error.
        source: StabilityError,
    },
}

/// One probe of a row at one stress.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Probe {
    growing: bool,
    growth_rate: f64,
    /// Whether the longitudinal branch grows (none where the branch is not separated: the
    /// linearised schemes off the chain).
    longitudinal: Option<bool>,
}

/// The mode content of one row: everything the probes need.
struct Subject<'a> {
    kernel: &'a Kernel,
    lattice: &'a Lattice,
    spacing: f64,
    integrator: IntegratorName,
    k_samples: usize,
    scheme: ChartScheme,
}

impl Subject<'_> {
    /// `(max_courant, ω²_max)` at s = 0: [`timestep`]'s for the closed form, else
    /// [`stable_dt`] of the largest ω² when no mode grows.
    fn at_rest(&self) -> Result<(Option<f64>, f64), StabilityError> {
        match self.scheme.discretisation(0.0) {
            Discretisation::ClosedForm => {
                let r = timestep(&TimestepSpec {
                    kernel: self.kernel,
                    lattice: self.lattice,
                    spacing: self.spacing,
                    stress: 0.0,
                    integrator: self.integrator,
                    k_samples: self.k_samples,
                })?;
                Ok((r.max_courant, r.omega2_max))
            }
            Discretisation::Linearised(choice) => {
                let (p, omega2_max) = self.linearised(choice, 0.0)?;
                let courant = if p.growing {
                    None
                } else {
                    stable_dt(self.integrator, omega2_max)
                };
                Ok((courant, omega2_max))
            }
        }
    }

    /// The probes at `stresses` (all of one sign, so of one discretisation).
    fn probes(&self, stresses: &[f64]) -> Result<Vec<Probe>, StabilityError> {
        match self.scheme.discretisation(stresses[0]) {
            Discretisation::ClosedForm => self.closed_form(stresses),
            Discretisation::Linearised(choice) => stresses
                .iter()
                .map(|&s| self.linearised(choice, s).map(|p| p.0))
                .collect(),
        }
    }

    /// SPH's `D(k) = (1 + 2s) M₁ − s M₂` ([`super::dispersion`]): the lattice sums once per
    /// k, then every stress; a mode grows when `ω² < −1e-12 max|ω²|` (max over the k-samples
    /// and branches at that stress), the criterion of [`timestep`]. The longitudinal branch:
    /// on sc, bcc and fcc the pairing chart's, on the high-symmetry lines
    /// ([`symmetry_lines`]) where the cubic point group makes it exactly longitudinal; on the
    /// 2D lattices [`Branch::Longitudinal`] at the k-samples (the polarisation most nearly
    /// along k); on the chain every mode.
    fn closed_form(&self, stresses: &[f64]) -> Result<Vec<Probe>, StabilityError> {
        let dim = self.lattice.dim();
        let disp = LatticeDispersion::new(self.kernel, self.lattice, self.spacing)?;
        let ks = k_samples(self.lattice, self.k_samples);
        let per_k: Vec<Vec<([f64; 3], Option<f64>)>> = ks
            .par_iter()
            .map_init(Scratch::default, |scratch, k| {
                let m = disp.modal_with(k, scratch);
                stresses
                    .iter()
                    .map(|&s| {
                        let d = m.at_stress(s);
                        (
                            eigenvalues_small(&d, dim),
                            min_eigenvalue(&d, dim, k, Branch::Longitudinal),
                        )
                    })
                    .collect()
            })
            .collect();
        // The cubic lattices' longitudinal branch on the [100], [110], [111] lines, where it is
        // exactly longitudinal (the pairing chart's, [`super::pairing`]).
        let lines = match self.lattice.name() {
            LatticeName::Sc | LatticeName::Bcc | LatticeName::Fcc => symmetry_lines(self.lattice),
            LatticeName::Chain | LatticeName::Square | LatticeName::Hexagonal => Vec::new(),
        };
        let on_lines: Vec<Vec<Option<f64>>> = lines
            .par_iter()
            .map_init(Scratch::default, |scratch, k| {
                let m = disp.modal_with(k, scratch);
                stresses
                    .iter()
                    .map(|&s| min_eigenvalue(&m.at_stress(s), dim, k, Branch::Longitudinal))
                    .collect()
            })
            .collect();
        Ok((0..stresses.len())
            .map(|i| {
                let w = || per_k.iter().flat_map(|v| v[i].0.into_iter().take(dim));
                let max = w().fold(f64::NEG_INFINITY, f64::max);
                let min = w().fold(f64::INFINITY, f64::min);
                let tol = GROWING_TOLERANCE * max.abs().max(min.abs());
                let longitudinal = if lines.is_empty() {
                    per_k
                        .iter()
                        .filter_map(|v| v[i].1)
                        .fold(f64::INFINITY, f64::min)
                } else {
                    on_lines
                        .iter()
                        .filter_map(|v| v[i])
                        .fold(f64::INFINITY, f64::min)
                };
                let growing = min < -tol;
                Probe {
                    growing,
                    growth_rate: if growing { (-min).sqrt() } else { 0.0 },
                    longitudinal: Some(longitudinal < -tol),
                }
            })
            .collect())
    }

    /// The linearised scheme at stress `s`, and its largest Re ω².
    fn linearised(&self, choice: SchemeChoice, s: f64) -> Result<(Probe, f64), StabilityError> {
        let lin =
            LinearisedDispersion::continuum(self.kernel, self.lattice, self.spacing, s, choice)?;
        let ks = k_samples(self.lattice, self.k_samples);
        let w2: Vec<Vec<Complex64>> = ks
            .par_iter()
            .map(|k| lin.omega2(k))
            .collect::<Result<_, _>>()?;
        let all = || w2.iter().flatten();
        let scale = all().map(|w| w.norm()).fold(0.0, f64::max);
        let tau = (GROWING_TOLERANCE * scale).max(lin.omega2_roundoff());
        let growing = all().any(|w| w.re < -tau || w.im.abs() > tau);
        let omega2_max = all().map(|w| w.re).fold(f64::NEG_INFINITY, f64::max);
        let growth_rate = if growing {
            w2.iter().map(|w| lin.growth_rate(w)).fold(0.0, f64::max)
        } else {
            0.0
        };
        Ok((
            Probe {
                growing,
                growth_rate,
                // On the chain every mode is longitudinal.
                longitudinal: (self.lattice.dim() == 1).then_some(growing),
            },
            omega2_max,
        ))
    }
}

/// The chart of `spec`: one row per lattice × scheme × kernel × h/Δx, in that nesting order
/// (module docs for the definitions).
pub fn choose(spec: &ChartSpec) -> Result<Vec<ChooseRow>, ChooseError> {
    if let Some(&r) = spec
        .h_over_dx
        .iter()
        .find(|r| !(r.is_finite() && **r > 0.0))
    {
        return Err(ChooseError::BadRatio(r));
    }
    if !(spec.tension.is_finite() && spec.tension > 0.0) {
        return Err(ChooseError::BadStress {
            which: "tension",
            value: spec.tension,
            expected: "a finite number > 0",
        });
    }
    if !(spec.compression.is_finite() && spec.compression < 0.0) {
        return Err(ChooseError::BadStress {
            which: "compression",
            value: spec.compression,
            expected: "a finite number < 0",
        });
    }
    let mut kernels = Vec::new();
    for &l in &spec.lattices {
        for &k in &spec.kernels {
            kernels.push(((l, k), Kernel::new(k, l.dim())?));
        }
    }
    let jobs: Vec<(LatticeName, ChartScheme, KernelName, f64)> = spec
        .lattices
        .iter()
        .flat_map(|&l| {
            spec.schemes.iter().flat_map(move |&s| {
                spec.kernels
                    .iter()
                    .flat_map(move |&k| spec.h_over_dx.iter().map(move |&r| (l, s, k, r)))
            })
        })
        .collect();
    jobs.par_iter()
        .map(|&(l, scheme, k, ratio)| {
            let kernel = &kernels
                .iter()
                .find(|(lk, _)| *lk == (l, k))
                .expect("every (lattice, kernel) built above")
                .1;
            row(spec, scheme, kernel, &Lattice::new(l), ratio).map_err(|source| ChooseError::Row {
                scheme,
                kernel: k,
                lattice: l,
                h_over_dx: ratio,
                source,
            })
        })
        .collect()
}

/// One row.
/// One side (tension or compression) of a row: the stresses tested, the first growing one,
/// the largest growth rate, and whether a growing mode is longitudinal (none where not known).
type Side = (Vec<f64>, Option<f64>, f64, Option<bool>);

fn row(
    spec: &ChartSpec,
    scheme: ChartScheme,
    kernel: &Kernel,
    lattice: &Lattice,
    h_over_dx: f64,
) -> Result<ChooseRow, StabilityError> {
    let n = spec
        .k_samples
        .unwrap_or_else(|| default_k_samples(lattice.name()));
    let subject = Subject {
        kernel,
        lattice,
        spacing: 1.0 / h_over_dx,
        integrator: spec.integrator,
        k_samples: n.max(1),
        scheme,
    };
    let (max_courant, omega2_max) = subject.at_rest()?;
    let side = |top: f64| -> Result<Side, StabilityError> {
        let tested: Vec<f64> = STRESS_DIVISORS.iter().map(|d| top / d).collect();
        let probes = subject.probes(&tested)?;
        let onset = tested
            .iter()
            .zip(&probes)
            .find(|(_, p)| p.growing)
            .map(|(&s, _)| s);
        let growth = probes.iter().map(|p| p.growth_rate).fold(0.0, f64::max);
        let longitudinal = probes
            .iter()
            .map(|p| p.longitudinal)
            .try_fold(false, |acc, l| l.map(|l| acc || l));
        Ok((tested, onset, growth, longitudinal))
    };
    let (tension_tested, tension_onset, growth_tension, _) = side(spec.tension)?;
    let (compression_tested, compression_onset, growth_compression, pairing) =
        side(spec.compression)?;
    Ok(ChooseRow {
        scheme,
        kernel: kernel.name().to_string(),
        h_over_dx,
        stable_tension: tension_onset.is_none(),
        stable_compression: compression_onset.is_none(),
        max_courant,
        lattice: lattice.name().to_string(),
        spacing: subject.spacing,
        integrator: spec.integrator,
        method: match scheme.discretisation(spec.tension) {
            Discretisation::ClosedForm => "closed-form",
            Discretisation::Linearised(_) => "linearised",
        },
        conserves_momentum: scheme.conserves_momentum(),
        tension_tested,
        compression_tested,
        tension_onset,
        compression_onset,
        pairing,
        growth_tension,
        growth_compression,
        omega2_max,
        k_samples: subject.k_samples,
    })
}

/// The most lattice sites a linearised row may span (the patch within the scheme's reach,
/// [`linearised_sites`]): the patch's links cost O(sites²) and its Jacobian one dual
/// evaluation per site and axis.
pub const MAX_LINEARISED_SITES: f64 = 3000.0;

/// About how many lattice sites the linearisation of `scheme` spans on `lattice` at h/Δx
/// (the sites within its reach × the support, [`ShapeScheme::reach`]); 0 for the closed form.
pub fn linearised_sites(
    scheme: ChartScheme,
    kernel: &Kernel,
    lattice: LatticeName,
    h_over_dx: f64,
) -> f64 {
    match scheme.discretisation(DEFAULT_TENSION) {
        Discretisation::ClosedForm => 0.0,
        Discretisation::Linearised(c) => {
            lattice.sites_within(c.scheme.reach() as f64 * kernel.support(), 1.0 / h_over_dx)
        }
    }
}
