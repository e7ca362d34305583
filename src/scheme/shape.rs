//! The shape-function schemes: how a particle's acceleration is built from its neighbours'
//! stresses (the paper's sections 3 and 4).
//!
//! With area vectors `A_IJ` the force on particle I from J is `F_IJ = A_IJ (σ_I + σ_J)`
//! (the paper's EQ 11 form); momentum is conserved pair by pair exactly when `A_IJ = −A_JI`,
//! which holds when every particle uses the same shape function:
//! - `sph`: `A_IJ = V_I V_J ∇_I W_IJ`, antisymmetric because W is one even function (with the
//!   symmetric momentum form `m_I m_J (σ_I/ρ_I² + σ_J/ρ_J²) ∇_I W_IJ`, conservative as well);
//! - `corrected`: the kernel gradient corrected per particle, `∇̃_I W_IJ = B_I ∇_I W_IJ` with
//!   `B_I = [Σ_J V_J ∇_I W_IJ ⊗ (x_J − x_I)]⁻¹` (Randles & Libersky 1996; Bonet & Lok 1999),
//!   so gradients of linear fields are exact; `B_I ≠ B_J` on a distorted set breaks the
//!   antisymmetry;
//! - `mls`: linear-basis moving least squares with the kernel as weight
//!   ([`super::mls`]); the acceleration is the paper's EQ 6, the collocated divergence
//!   `m_I a_I = V_I Σ_J σ_J ∇φ_J(x_I)` (J over all particles, I included). With the MLS area
//!   vectors `Â_IJ = V_I ∇φ_J(x_I)` and `Σ_J ∇φ_J = 0` this is the identity
//!   `m_I a_I = Σ_{J≠I} Â_IJ (σ_I + σ_J) + 2σ_I Â_II`, the form used (pair forces plus a
//!   self force). `Â_IJ ≠ −Â_JI` in general: not conservative. And because `Σ_J Â_IJ = 0` for
//!   every configuration, a uniform background stress exerts no force at all: MLS neither
//!   sees free boundaries nor goes unstable in tension;
//! - `symmetrised-mls`: the paper's EQ 15–16, `Ā_IJ = (Â_IJ − Â_JI)/2`: conservative again, and
//!   `Σ_J Ā_IJ ≠ 0`, which restores both the boundary force and the tensile instability.
//!
//! On a uniform lattice all four coincide in their area vectors' antisymmetry (the paper's
//! remark) but not in their linearisation.

use serde::{Deserialize, Serialize};

/// The shape-function scheme of the momentum equation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ShapeScheme {
    /// Symmetric SPH (conservative; unstable in tension).
    #[default]
    Sph,
    /// SPH with the kernel-gradient correction (not conservative).
    Corrected,
    /// Linear moving least squares, the paper's EQ 6 (not conservative; stable in tension).
    Mls,
    /// Moving least squares with symmetrised area vectors, the paper's EQ 15–16.
    SymmetrisedMls,
    /// Total Lagrangian SPH of an elastic solid ([`super::total_lagrangian`]): kernels,
    /// corrected gradients and neighbours fixed in the reference configuration, the first
    /// Piola–Kirchhoff stress from the deformation gradient (conservative).
    TotalLagrangian,
}

impl ShapeScheme {
    /// The seed's schemes, in its order (the fluid-stress schemes; total Lagrangian SPH,
    /// which needs a solid's reference configuration, is not among them).
    pub const ALL: [ShapeScheme; 4] = [
        ShapeScheme::Sph,
        ShapeScheme::Corrected,
        ShapeScheme::Mls,
        ShapeScheme::SymmetrisedMls,
    ];

    /// The name used on the CLI and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            ShapeScheme::Sph => "sph",
            ShapeScheme::Corrected => "corrected",
            ShapeScheme::Mls => "mls",
            ShapeScheme::SymmetrisedMls => "symmetrised-mls",
            ShapeScheme::TotalLagrangian => "total-lagrangian",
        }
    }

    /// How far, in interaction ranges R (or neighbour links), the acceleration of a particle
    /// reaches: through the neighbours' densities, 2; the symmetrised MLS needs `Â_JI`, built
    /// at J from J's neighbours' volumes, 3; total Lagrangian SPH through the neighbours'
    /// deformation gradients, 2.
    pub fn reach(self) -> usize {
        match self {
            ShapeScheme::SymmetrisedMls => 3,
            ShapeScheme::Sph
            | ShapeScheme::Corrected
            | ShapeScheme::Mls
            | ShapeScheme::TotalLagrangian => 2,
        }
    }

    /// True for the schemes whose pair forces are antisymmetric on any particle set.
    pub fn conserves_momentum(self) -> bool {
        matches!(
            self,
            ShapeScheme::Sph | ShapeScheme::SymmetrisedMls | ShapeScheme::TotalLagrangian
        )
    }
}

impl std::fmt::Display for ShapeScheme {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Condition number `κ₁` above which a moment or correction matrix is refused.
pub const MAX_CONDITION: f64 = 1e10;

/// A shape function that cannot be built at a particle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// The moment (MLS) or correction matrix is singular or ill-conditioned: too few
    /// neighbours, or all (nearly) on a line (plane in 3D).
    #[error(
        "the {matrix} of particle {particle} is singular or ill-conditioned (condition number \
         {condition:.1e}, limit {limit:.0e}; neighbour count {neighbours}): too few neighbours \
         or all nearly collinear; enlarge h or use scheme sph",
        limit = MAX_CONDITION
    )]
    Singular {
        /// "MLS moment matrix" or "gradient-correction matrix".
        matrix: &'static str,
        /// The particle.
        particle: usize,
        /// Its neighbour count.
        neighbours: usize,
        /// The condition number `κ₁` (infinite when exactly singular).
        condition: f64,
    },
    /// A scheme combined with an effect it does not take.
    #[error("{0}")]
    Unsupported(String),
}
