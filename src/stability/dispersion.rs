//! The dynamical matrix `D(k)` of SPH on a uniform lattice, in closed form.
//!
//! # Derivation
//!
//! Units h = c = ρ_ref = 1 (docs/conventions.md). Particles sit at `x_j = R_j + u_j` on a lattice
//! of spacing Δx = q with mass `m = Δx^d`. Summation density `ρ_i = Σ_j m W(|x_i − x_j|)` (self
//! term included) gives the equilibrium `ρ0 = m Σ_R W(|R|)`; the linear equation of state is
//! `σ_i = σ0 − c²(ρ_i − ρ0)` with `σ0 = s ρ0 c²`. The symmetric momentum equation is
//! `a_i = Σ_j m (P_i + P_j) ∇_i W_ij` with `P = σ/ρ²` and `∇_i W_ij = W'(r_ij) r̂_ij`,
//! `r_ij = x_i − x_j`.
//!
//! Linearise about `u = 0`, with `R = R_i − R_j` running over the lattice vectors ≠ 0:
//! - `δρ_i = Σ_j m ∇W(R)·(u_i − u_j)`;
//! - `δP_i = δσ_i/ρ0² − 2σ0 δρ_i/ρ0³ = −α δρ_i` with `α = c²(1 + 2s)/ρ0²`;
//! - `δa_i = Σ_j m (δP_i + δP_j) ∇W(R) + 2 m P0 Σ_j H(R)(u_i − u_j)`, `P0 = σ0/ρ0² = s c²/ρ0`,
//!   `H = ∇∇W`; the `δP_i` term vanishes because `Σ_R ∇W(R) = 0` on a lattice.
//!
//! For a Bloch mode `u_j = U e^{i k·R_j}` (so `u_j = u_i e^{−i k·R}`), using that `∇W` is odd and
//! `H` even in `R`: `Σ_R ∇W(R)(1 − e^{−ik·R}) = i g(k)` with `g(k) = Σ_R sin(k·R) ∇W(R)`, and
//! `Σ_R H(R)(1 − e^{−ik·R}) = 2 Σ_R H(R) sin²(k·R/2)` (the cancellation-free form of `1 − cos`).
//! Hence `δρ = i m g·U`, `δP = −α i m g·U`, and `Ü = −D(k) U` with
//!
//! ```text
//! D(k) = c²(1 + 2s) (m/ρ0)² g gᵀ  −  4 s c² (m/ρ0) Σ_R H(R) sin²(k·R/2)
//!      = (1 + 2s) M₁(k) − s M₂(k).
//! ```
//!
//! `D` is real symmetric, so `ω² = eig D` is real; a mode grows as `e^{γt}`, `γ = √(−ω²)`, when
//! `ω² < 0`. Checks: for `s = 0` only `M₁` (rank one, along `g`) remains, so transverse modes have
//! `ω² = 0`; as `k → 0` and in the continuum limit, `(m/ρ0) g → −k` and
//! `M₂ → −2 ∫ H cos(k·x) dx = 2 k kᵀ`, so `D → k kᵀ`: `ω² → c²|k|²` whatever `s` (the linear
//! equation of state's sound speed) for the longitudinal branch; on a chain with only
//! nearest neighbours, at `k = π/Δx`: `g = 0` and `ω² = −8 s c² (m/ρ0) W''(Δx)`, unstable exactly
//! when `s W''(Δx) > 0` (Swegle, Hicks & Attaway 1995).
//!
//! **The paper's EQ 11 form** `a_i = Σ_j m (σ_i + σ_j)/(ρ_i ρ_j) ∇_i W_ij` linearises to the same
//! `D(k)`: `F = (σ_i + σ_j)/(ρ_iρ_j)` has `F0 = 2P0` and `δF = −α(δρ_i + δρ_j) = δP_i + δP_j`.
//! The two forms differ only at second order about a uniform state.
//!
//! **Continuity density** `ρ̇_i = Σ_j m (v_i − v_j)·∇_i W_ij` linearises to `δρ̇ = i m g·U̇`, so
//! `δρ = i m g·U + C` with a constant `C`: the same `D(k)` plus one neutral (ω = 0) density mode
//! per k carrying `C`. The stability verdict is the summation-density one.
//!
//! # Summation
//!
//! `ρ0`, `g` and `Σ_R H sin²(k·R/2)` run over up to ~6·10⁴ lattice vectors (h/Δx = 8 in 3D).
//! A running f64 sum of n terms errs by up to `(n − 1)ε Σ|terms|` (about `√n ε` in practice:
//! 2.8·10⁻¹⁴ relative in `M₁` at h/Δx = 8), so every lattice sum here is compensated: the
//! `Sum2` accumulator of the `accurate` crate (Ogita, Rump & Oishi 2005, error-free two-sum),
//! whose error is `ε |sum| + O(n ε²) Σ|terms|`. tests/hard_analysis.rs checks the result against
//! double-double sums.
//!
//! Wavenumbers are in units of 1/Δx (the CLI's), so the phase is `k·R` with `R` in units of Δx.

use accurate::sum::Sum2;
use accurate::traits::SumAccumulator;

use crate::kernel::Kernel;
use crate::lattice::{Lattice, Mat3, Vec3, dot, norm};
use crate::scheme::fluid::VISCOSITY_EPSILON;

/// `(sin πx, cos πx)`, exact at every multiple of 1/2 (zeros and ±1 with no rounding), and
/// accurate elsewhere by reduction to `|f| ≤ 1/4` before the `sin_cos`.
pub fn sin_cos_pi(x: f64) -> (f64, f64) {
    let r = x - 2.0 * (0.5 * x).round();
    let quadrant = (2.0 * r).round();
    let (s, c) = (std::f64::consts::PI * (r - 0.5 * quadrant)).sin_cos();
    match (quadrant as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// A symmetric matrix of size `dim ≤ 3`: [`Mat3`], the crate's one 3 × 3 type.
pub use crate::lattice::Mat3 as Sym3;

/// One lattice vector of the half shell: its phase vector and the kernel's gradient and
/// Hessian there (physical units, h = 1).
#[derive(Clone, Copy, Debug)]
struct PairTerm {
    /// Integer coordinates of `R` in the primitive basis (for the phase `k·R = Σ nᵢ k·aᵢ`).
    n: [i32; 3],
    /// `∇W(R)`.
    grad: Vec3,
    /// `∇∇W(R)`.
    hess: Mat3,
    /// `−W'(r) R Rᵀ / (r (r² + ε))`, the artificial viscosity's pair weight at rest (ε of
    /// [`VISCOSITY_EPSILON`], h = 1).
    visc: Mat3,
}

/// Reusable buffers for the phase computation of [`LatticeDispersion::modal_with`].
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    table: Vec<(f64, f64)>,
    phases: Vec<(f64, f64)>,
}

/// The chain's `a(k)`, `b(k)` expanded at the ends of the zone ([`LatticeDispersion::chain_ends`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainEnds {
    /// `a ≈ a0 k²` as k → 0.
    pub a0: f64,
    /// `b ≈ b0 k²` as k → 0.
    pub b0: f64,
    /// `a ≈ a_pi (π − k)²`.
    pub a_pi: f64,
    /// `b(π)`.
    pub b_pi: f64,
    /// `b ≈ b_pi + b_pi2 (π − k)²`.
    pub b_pi2: f64,
    /// Round-off bound of `b_pi`.
    pub b_pi_roundoff: f64,
}

/// The two parts of `D(k) = (1 + 2s) M₁ − s M₂` at one wavevector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Modal {
    /// Dimension (1, 2 or 3).
    pub dim: usize,
    /// `M₁ = (m/ρ0)² g gᵀ`: the pressure (density-response) part.
    pub m1: Mat3,
    /// `M₂ = 4 (m/ρ0) Σ_R H(R) sin²(k·R/2)`: the background-stress part.
    pub m2: Mat3,
}

impl Modal {
    /// `D(k)` at the dimensionless background stress `s = σ0/(ρ0 c²)`.
    pub fn at_stress(&self, s: f64) -> Mat3 {
        let mut d = [[0.0; 3]; 3];
        for (i, row) in d.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (1.0 + 2.0 * s) * self.m1[i][j] - s * self.m2[i][j];
            }
        }
        d
    }
}

/// Errors of the stability analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilityError {
    /// Kernel and lattice dimensions differ.
    #[error("the {lattice} lattice is {lattice_dim}D but the kernel was built for {kernel_dim}D")]
    DimensionMismatch {
        lattice: String,
        lattice_dim: usize,
        kernel_dim: usize,
    },
    /// A spacing that is not finite and positive.
    #[error("spacing {spacing} is out of range (expected a finite number > 0)")]
    BadSpacing { spacing: f64 },
    /// A grad-h η that no spacing in `[0.5/η, 2/η]` of the lattice has.
    #[error(
        "eta {eta} has no lattice spacing in [{lo:.4}, {hi:.4}] (grad-h: h ≈ eta Δx; expected \
         eta in [0.5, 4])"
    )]
    BadEta { eta: f64, lo: f64, hi: f64 },
    /// A stress that the total Lagrangian scheme's law cannot reach by an isotropic stretch.
    #[error(
        "stress {stress} is out of range for {law} under an isotropic stretch (expected \
         {lo:.4} <= s{} in units of the P-wave modulus)",
        if *hi < 1e6 { format!(" <= {hi:.4}") } else { String::new() }
    )]
    BadStretch {
        stress: f64,
        law: &'static str,
        lo: f64,
        hi: f64,
    },
    /// An elastic constant or hourglass coefficient out of range (the message names it).
    #[error("{0}")]
    BadMaterial(String),
    /// A wavevector with the wrong number of components or a non-finite one.
    #[error("wavevector {k:?} is invalid for a {dim}D lattice (expected {dim} finite components)")]
    BadWavevector { k: Vec<f64>, dim: usize },
    /// faer's eigen-solver did not converge.
    #[error("the eigen-solver did not converge")]
    NoConvergence,
    /// The sparse path needs a symmetric mass-weighted matrix.
    #[error(
        "the scheme's mass-weighted matrix is not symmetric (asymmetry {asymmetry:.1e}): the \
         sparse path takes only self-adjoint schemes (SPH with summation density)"
    )]
    NotSelfAdjoint { asymmetry: f64 },
    /// The sparse eigen-solve ([`crate::linalg::sparse`]).
    #[error(transparent)]
    Linalg(#[from] crate::linalg::LinalgError),
    /// A shape function could not be built (singular moment or correction matrix), or a
    /// scheme was combined with an effect it does not take.
    #[error(transparent)]
    Shape(#[from] crate::scheme::shape::ShapeError),
}

impl From<faer::linalg::evd::EvdError> for StabilityError {
    fn from(_: faer::linalg::evd::EvdError) -> Self {
        StabilityError::NoConvergence
    }
}

/// SPH on one lattice at one spacing: the lattice sums that `D(k)` needs, precomputed.
#[derive(Clone, Debug)]
pub struct LatticeDispersion {
    dim: usize,
    spacing: f64,
    mass: f64,
    rho0: f64,
    /// Half of the neighbour shell (one of each ±R), farthest first so that the small terms are
    /// summed before the large ones.
    half: Vec<PairTerm>,
    /// Primitive vectors (units of Δx).
    primitive: Vec<Vec3>,
    /// Largest |nᵢ| in the shell.
    max_n: usize,
}

impl LatticeDispersion {
    /// Precomputes the lattice sums for `kernel` on `lattice` at spacing `q = Δx/h`.
    pub fn new(kernel: &Kernel, lattice: &Lattice, spacing: f64) -> Result<Self, StabilityError> {
        if lattice.dim() != kernel.dim() {
            return Err(StabilityError::DimensionMismatch {
                lattice: lattice.name().to_string(),
                lattice_dim: lattice.dim(),
                kernel_dim: kernel.dim(),
            });
        }
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(StabilityError::BadSpacing { spacing });
        }
        let dim = lattice.dim();
        let mut shell = lattice.half_shell_indexed(kernel.support() / spacing);
        shell.sort_by(|a, b| norm(&b.r).total_cmp(&norm(&a.r)));
        let max_n = shell
            .iter()
            .flat_map(|p| p.n)
            .map(|x| x.unsigned_abs() as usize)
            .max()
            .unwrap_or(0);
        let mut wsum = Sum2::zero();
        let half: Vec<PairTerm> = shell
            .into_iter()
            .map(|p| {
                let x = p.r.map(|c| c * spacing);
                let dist = norm(&x);
                let v = kernel.radial(dist, 1.0);
                wsum += 2.0 * v.w;
                let n = x.map(|c| c / dist);
                let mut hess = [[0.0; 3]; 3];
                let mut visc = [[0.0; 3]; 3];
                let weight = -v.dw * dist / (dist * dist + VISCOSITY_EPSILON);
                for i in 0..dim {
                    for j in 0..dim {
                        let nn = n[i] * n[j];
                        let id = if i == j { 1.0 } else { 0.0 };
                        hess[i][j] = v.d2w * nn + v.dw / dist * (id - nn);
                        visc[i][j] = weight * nn;
                    }
                }
                PairTerm {
                    n: p.n,
                    grad: n.map(|c| c * v.dw),
                    hess,
                    visc,
                }
            })
            .collect();
        let mass = spacing.powi(dim as i32);
        let rho0 = mass * (wsum + kernel.w0()).sum();
        Ok(LatticeDispersion {
            dim,
            spacing,
            mass,
            rho0,
            half,
            primitive: lattice.primitive().to_vec(),
            max_n,
        })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Spacing q = Δx/h.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Particle mass `m = Δx^d`.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Equilibrium summation density `ρ0 = m Σ_R W(|R|)`, self term included.
    pub fn rho0(&self) -> f64 {
        self.rho0
    }

    /// Number of neighbours inside the support (both of each ±R pair).
    pub fn neighbours(&self) -> usize {
        2 * self.half.len()
    }

    /// `(sin φ, sin²(φ/2))` for the phase `φ = k·R` of every half-shell term, from the
    /// half-angle exponentials `e^{iφ/2} = Π_i (e^{i k·aᵢ/2})^{nᵢ}`: one [`sin_cos_pi`] per
    /// primitive vector and then only complex products, with `sin φ = 2 sin(φ/2) cos(φ/2)` and
    /// the cancellation-free `sin²(φ/2)` (never `1 − cos φ`). At the zone boundary the half
    /// angle is exactly π/2, so `sin nπ` comes out exactly zero.
    fn phases(&self, k: &Vec3, scratch: &mut Scratch) {
        let width = 2 * self.max_n + 1;
        let Scratch { table, phases: out } = scratch;
        table.clear();
        table.resize(self.dim * width, (1.0, 0.0));
        for (i, a) in self.primitive.iter().enumerate() {
            let (s, c) = sin_cos_pi(dot(k, a) / std::f64::consts::TAU);
            let row = &mut table[i * width..(i + 1) * width];
            for n in 1..=self.max_n {
                let (re, im) = row[self.max_n + n - 1];
                row[self.max_n + n] = (re * c - im * s, re * s + im * c);
                row[self.max_n - n] = (row[self.max_n + n].0, -row[self.max_n + n].1);
            }
        }
        out.clear();
        out.extend(self.half.iter().map(|t| {
            let (mut re, mut im) = (1.0, 0.0);
            for i in 0..self.dim {
                let (a, b) = table[i * width + (t.n[i] + self.max_n as i32) as usize];
                (re, im) = (re * a - im * b, re * b + im * a);
            }
            (2.0 * im * re, im * im)
        }));
    }

    /// `M₁(k)` and `M₂(k)` at the wavevector `k` (units of 1/Δx, Cartesian).
    pub fn modal(&self, k: &Vec3) -> Modal {
        self.modal_with(k, &mut Scratch::default())
    }

    /// [`Self::modal`] with caller-owned scratch space (allocation-free in a loop over k).
    pub fn modal_with(&self, k: &Vec3, scratch: &mut Scratch) -> Modal {
        self.phases(k, scratch);
        let (g, h) = match self.dim {
            1 => self.accumulate::<1>(&scratch.phases),
            2 => self.accumulate::<2>(&scratch.phases),
            _ => self.accumulate::<3>(&scratch.phases),
        };
        let d = self.dim;
        // The half shell counts each ±R pair once: both sums double.
        let mor = self.mass / self.rho0;
        let mut m1 = [[0.0; 3]; 3];
        let mut m2 = [[0.0; 3]; 3];
        for i in 0..d {
            for j in 0..d {
                m1[i][j] = mor * mor * 4.0 * g[i] * g[j];
                m2[i][j] = 8.0 * mor * h[i][j];
            }
        }
        Modal { dim: d, m1, m2 }
    }

    /// The damping matrix `C(k)` of Monaghan's artificial viscosity linearised at rest
    /// (`Ü = −D U − C U̇`, units c/h; h = c = 1), from its linear term with the switch left out:
    ///
    /// `C(k) = α (m/ρ0) Σ_R (−W'(r)) R Rᵀ / (r (r² + ε)) (1 − cos k·R)`, `ε` =
    /// [`VISCOSITY_EPSILON`],
    ///
    /// from `a_i = −Σ_j m_j Π_ij ∇W_ij`, `Π_ij = −α μ_ij/ρ0`, `μ_ij = v_ij·R/(r² + ε)`
    /// ([`crate::scheme::ArtificialViscosity`]), with `1 − cos φ = 2 sin²(φ/2)` summed
    /// cancellation-free. The quadratic β term vanishes at rest. The viscosity acts only on
    /// approaching pairs, so it is not differentiable at rest; its one-sided parts at `+V` and
    /// `−V` sum to this `C`: `a(εV) − a(−εV) = −ε C V` exactly (tests/it/damping.rs checks it
    /// against the solver's own accelerations).
    pub fn viscous_damping(&self, k: &Vec3, alpha: f64) -> Mat3 {
        let mut scratch = Scratch::default();
        self.phases(k, &mut scratch);
        let d = self.dim;
        let mut sums = [[Sum2::<f64>::zero(); 3]; 3];
        for (t, &(_, s2)) in self.half.iter().zip(&scratch.phases) {
            for (row, visc) in sums.iter_mut().zip(&t.visc).take(d) {
                for (sum, v) in row.iter_mut().zip(visc).take(d) {
                    *sum += s2 * v;
                }
            }
        }
        // Both of each ±R in the half shell, and 1 − cos φ = 2 sin²(φ/2); zero outside the
        // leading d × d block.
        let scale = 4.0 * alpha * self.mass / self.rho0;
        sums.map(|row| row.map(|sum| scale * sum.sum()))
    }

    /// `g = Σ_half sin φ ∇W` and `h = Σ_half sin²(φ/2) ∇∇W` over the leading `D` components
    /// (compensated sums; the upper triangle of `h` is mirrored).
    fn accumulate<const D: usize>(&self, phases: &[(f64, f64)]) -> (Vec3, Mat3) {
        let mut gs = [Sum2::<f64>::zero(); D];
        let mut hs = [[Sum2::<f64>::zero(); D]; D];
        for (t, &(sn, s2)) in self.half.iter().zip(phases) {
            for (i, (gi, hi)) in gs.iter_mut().zip(&mut hs).enumerate() {
                *gi += sn * t.grad[i];
                for (hij, tij) in hi.iter_mut().zip(&t.hess[i]).skip(i) {
                    *hij += s2 * tij;
                }
            }
        }
        let mut g = [0.0; 3];
        let mut h = [[0.0; 3]; 3];
        for i in 0..D {
            g[i] = gs[i].sum();
            for j in i..D {
                h[i][j] = hs[i][j].sum();
                h[j][i] = h[i][j];
            }
        }
        (g, h)
    }

    /// Expansions of the chain's `a(k)`, `b(k)` (see [`Self::chain_modal`]) at the ends of the
    /// zone, where both can vanish together and their ratio must be taken as a limit:
    /// `a ≈ a0 k²`, `b ≈ b0 k²` as k → 0 (`a0 = 4μ²(Σ n W'_n)²`, `b0 = 2μ Σ n² W''_n`), and with
    /// `ε = π − k`: `a ≈ a_pi ε²` (`a_pi = 4μ²(Σ n(−1)ⁿ W'_n)²`), `b ≈ b_pi + b_pi2 ε²`
    /// (`b_pi = 8μ Σ_{n odd} W''_n`, `b_pi2 = 2μ Σ n²(−1)ⁿ W''_n`), where `μ = m/ρ0` and
    /// `W'_n = W'(nΔx)`. `b_pi_roundoff` bounds the f64 error of `b_pi`: where `|b_pi|` is below
    /// it the odd shells cancel and `b(π)` is zero to round-off.
    pub fn chain_ends(&self) -> ChainEnds {
        let mor = self.mass / self.rho0;
        let (mut s1, mut s1a, mut s2, mut s2a, mut odd, mut odd_abs) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for t in &self.half {
            let n = f64::from(t.n[0]);
            let sign = if t.n[0] % 2 == 0 { 1.0 } else { -1.0 };
            let (w1, w2) = (t.grad[0], t.hess[0][0]);
            s1 += n * w1;
            s1a += sign * n * w1;
            s2 += n * n * w2;
            s2a += sign * n * n * w2;
            if t.n[0] % 2 != 0 {
                odd += w2;
                odd_abs += w2.abs();
            }
        }
        ChainEnds {
            a0: 4.0 * mor * mor * s1 * s1,
            b0: 2.0 * mor * s2,
            a_pi: 4.0 * mor * mor * s1a * s1a,
            b_pi: 8.0 * mor * odd,
            b_pi2: 2.0 * mor * s2a,
            // Each W'' carries ≤ 1e-14 relative error (the f64 kernel path's bound) and the
            // sum adds one ulp per term: 1e-13 of the terms' magnitude covers both.
            b_pi_roundoff: 8.0 * mor * odd_abs * 1e-13,
        }
    }

    /// The chain's `D(k)` parts as scalars: `ω² = (1 + 2s) a − s b` with
    /// `a = (m/ρ0)² (2 Σ_{n≥1} W'(nΔx) sin nk)²` and `b = 8 (m/ρ0) Σ_{n≥1} W''(nΔx) sin²(nk/2)`.
    /// Equal to [`Self::modal`] for d = 1, without the matrix bookkeeping (the map's hot path).
    pub fn chain_modal(&self, k: f64) -> (f64, f64) {
        self.chain_modal_with(k, &mut Scratch::default())
    }

    /// [`Self::chain_modal`] with caller-owned scratch space.
    pub fn chain_modal_with(&self, k: f64, scratch: &mut Scratch) -> (f64, f64) {
        self.phases(&[k, 0.0, 0.0], scratch);
        let (g, h) = self.accumulate::<1>(&scratch.phases);
        let (g, h) = (g[0], h[0][0]);
        let mor = self.mass / self.rho0;
        (4.0 * mor * mor * g * g, 8.0 * mor * h)
    }
}
