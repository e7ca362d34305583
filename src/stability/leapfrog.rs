//! The leapfrog (kick-drift-kick), the default integrator, applied to one Bloch mode `Ü = −D U`:
//! [`super::integrators`] for [`IntegratorName::KickDriftKick`], undamped.
//!
//! One step of size Δt maps `(U, V)` to
//!
//! ```text
//! U' = (I − Δt²D/2) U + Δt V
//! V' = −Δt D (I − Δt²D/4) U + (I − Δt²D/2) V
//! ```
//!
//! (kick `V½ = V − ½Δt D U`, drift `U' = U + Δt V½`, kick `V' = V½ − ½Δt D U'`). The `2d × 2d`
//! amplification matrix has, per eigenvalue `ω²` of `D`, the pair of eigenvalues `λ` with
//! `λ² − 2(1 − ω²Δt²/2) λ + 1 = 0`: `|λ| = 1` when `0 ≤ ωΔt ≤ 2` (stable, limit `Δt = 2/ω`),
//! and a real pair `λ > 1` otherwise, with `λ → e^{γΔt}` as Δt → 0 for `ω² = −γ² < 0`.

use faer::Mat;

use super::dispersion::StabilityError;
use super::integrators;
use crate::integrator::IntegratorName;
use crate::lattice::Mat3;

/// The amplification matrix of one leapfrog step for `D` (leading `dim × dim` block).
pub fn amplification_matrix(d: &Mat3, dim: usize, dt: f64) -> Mat<f64> {
    integrators::amplification_matrix(IntegratorName::KickDriftKick, d, None, dim, dt)
}

/// Moduli of the amplification matrix's eigenvalues (general eigen-solve by faer), descending.
pub fn amplification_moduli(d: &Mat3, dim: usize, dt: f64) -> Result<Vec<f64>, StabilityError> {
    integrators::amplification_moduli(IntegratorName::KickDriftKick, d, None, dim, dt)
}

/// The stable step limit `Δt = 2/ω` of a mode with eigenvalue `ω²`; `None` when `ω² ≤ 0` (a
/// growing or neutral mode, unstable or marginal at every step).
pub fn stable_dt(omega2: f64) -> Option<f64> {
    integrators::stable_dt(IntegratorName::KickDriftKick, omega2)
}
