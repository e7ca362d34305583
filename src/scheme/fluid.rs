//! The fluid terms: density, equation of state, momentum forms and artificial viscosity.
//!
//! Units h-free: the functions take separations in the solver's length unit and a kernel
//! evaluated with the scene's smoothing length.
//! - summation density `ρ_i = Σ_j m_j W(|x_i − x_j|, h)` (self term included);
//! - continuity density `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij`;
//! - linear equation of state `σ = σ0 − c²(ρ − ρ0)` (σ positive in tension);
//! - momentum, symmetric: `a_i = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j²) ∇_i W_ij`;
//!   the paper's EQ 11: `a_i = Σ_j m_j (σ_i + σ_j)/(ρ_i ρ_j) ∇_i W_ij`.
//!
//! The momentum form is a type parameter ([`MomentumForm`]), so the pair loop is monomorphised
//! for the form a scene names and carries no branch for the other.

use serde::{Deserialize, Serialize};

use super::Real;

/// How the density is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DensityForm {
    /// `ρ_i = Σ_j m_j W_ij`.
    Summation,
    /// `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij`, integrated.
    Continuity,
}

/// The momentum equation's pair factor `F_ij`, with `a_i = Σ_j m_j F_ij ∇_i W_ij`.
pub trait MomentumForm: Copy + Send + Sync {
    /// `F_ij` from the two particles' stress and density.
    fn pair_factor<T: Real>(sigma_i: T, rho_i: T, sigma_j: T, rho_j: T) -> T;
}

/// `F_ij = σ_i/ρ_i² + σ_j/ρ_j²` (conserves momentum and, with summation density, energy).
#[derive(Clone, Copy, Debug)]
pub struct Symmetric;

impl MomentumForm for Symmetric {
    #[inline]
    fn pair_factor<T: Real>(sigma_i: T, rho_i: T, sigma_j: T, rho_j: T) -> T {
        sigma_i / (rho_i * rho_i) + sigma_j / (rho_j * rho_j)
    }
}

/// `F_ij = (σ_i + σ_j)/(ρ_i ρ_j)` (the paper's EQ 11; conserves momentum).
#[derive(Clone, Copy, Debug)]
pub struct Paper;

impl MomentumForm for Paper {
    #[inline]
    fn pair_factor<T: Real>(sigma_i: T, rho_i: T, sigma_j: T, rho_j: T) -> T {
        (sigma_i + sigma_j) / (rho_i * rho_j)
    }
}

/// Named momentum forms (scene files, CLI).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MomentumName {
    /// [`Symmetric`].
    Symmetric,
    /// [`Paper`].
    Paper,
}

/// The linear fluid equation of state `σ = σ0 − c²(ρ − ρ0)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearEos {
    /// Sound speed c.
    pub c: f64,
    /// Reference density ρ0.
    pub rho0: f64,
    /// Background stress σ0 (positive in tension).
    pub sigma0: f64,
}

impl LinearEos {
    /// `σ(ρ)`.
    #[inline]
    pub fn stress<T: Real>(&self, rho: T) -> T {
        -(rho - self.rho0) * (self.c * self.c) + self.sigma0
    }

    /// Specific internal energy `e(ρ) = ∫_{ρ0}^{ρ} p/ρ'² dρ'` with `p = −σ`, in the
    /// cancellation-free form `(p0 − c²ρ0)(ρ − ρ0)/(ρ ρ0) + c² ln1p((ρ − ρ0)/ρ0)`, so that
    /// `de/dt = (p/ρ²) dρ/dt` and `Σ ½m|v|² + Σ m e(ρ)` is conserved by the symmetric form with
    /// summation density.
    #[inline]
    pub fn internal_energy(&self, rho: f64) -> f64 {
        let p0 = -self.sigma0;
        let c2 = self.c * self.c;
        let d = rho - self.rho0;
        (p0 - c2 * self.rho0) * d / (rho * self.rho0) + c2 * (d / self.rho0).ln_1p()
    }
}

/// Monaghan's artificial viscosity (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, eq. 4.1):
/// `a_i −= Σ_j m_j Π_ij ∇_i W_ij` with, for approaching pairs (`v_ij·x_ij < 0`),
/// `Π_ij = (−α c μ_ij + β μ_ij²)/ρ̄_ij`, `μ_ij = h v_ij·x_ij/(r_ij² + 0.01 h²)`,
/// `ρ̄_ij = (ρ_i + ρ_j)/2`, and `Π_ij = 0` otherwise. Symmetric in i and j, so momentum stays
/// conserved; it only removes mechanical energy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtificialViscosity {
    /// Linear (bulk) coefficient α.
    pub alpha: f64,
    /// Quadratic (von Neumann–Richtmyer) coefficient β.
    pub beta: f64,
}

/// The ε of `μ_ij = h v_ij·x_ij/(r_ij² + ε h²)`, which keeps `μ` finite as two particles meet
/// (Monaghan 1992, eq. 4.2).
pub const VISCOSITY_EPSILON: f64 = 0.01;

impl ArtificialViscosity {
    /// `Π_ij` for a pair with separation `dx = x_i − x_j`, `|dx|² = r2`, relative velocity
    /// `dv = v_i − v_j`, mean density `rho_bar`, sound speed `c` and smoothing length `h`.
    #[inline]
    pub fn pi(&self, dx: &[f64; 3], r2: f64, dv: &[f64; 3], rho_bar: f64, c: f64, h: f64) -> f64 {
        let vr = dx[0] * dv[0] + dx[1] * dv[1] + dx[2] * dv[2];
        if vr >= 0.0 {
            return 0.0;
        }
        let mu = h * vr / (r2 + VISCOSITY_EPSILON * h * h);
        (-self.alpha * c * mu + self.beta * mu * mu) / rho_bar
    }
}
