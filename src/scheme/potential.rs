//! Pair potentials for particle chains (the paper's section 5): the force on I from J is
//! `F_IJ = −V'(r) (x_I − x_J)/r`, antisymmetric, so momentum is conserved pair by pair.
//!
//! Units: the potentials are written in their own natural units, with unit particle mass.
//! - Lennard-Jones `V(r) = 4ε[(σ/r)¹² − (σ/r)⁶]` with ε = 1 and the equilibrium spacing
//!   `r_eq = 2^{1/6} σ = 1`, i.e. `V = r⁻¹² − 2 r⁻⁶`, `V' = 12 r⁻⁷ (1 − r⁻⁶)`,
//!   `V'' = 12 r⁻⁸ (13 r⁻⁶ − 7)`: the inflection, where a stretched chain's spring constant
//!   changes sign, is at `r = (13/7)^{1/6} ≈ 1.109` (i.e. `(26/7)^{1/6} σ`). Cut off at
//!   `1.8 r_eq` (2.02σ), between the first and second neighbours of any chain stretched past
//!   equilibrium, so that a chain is the paper's nearest-neighbour chain.
//! - Gravity `V(r) = −G m² / r` with `G m² = 1`: `V' = r⁻²`, `V'' = −2 r⁻³ < 0`, attractive and
//!   unstable at every spacing (Jeans); cut off at 1.5 (nearest neighbours at unit spacing).

use serde::{Deserialize, Serialize};

use super::Real;

/// The pair-potential families.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PotentialName {
    /// Lennard-Jones 12-6, unit equilibrium spacing.
    LennardJones,
    /// Newtonian attraction `−1/r`.
    Gravity,
}

impl PotentialName {
    /// The name used on the CLI and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            PotentialName::LennardJones => "lennard-jones",
            PotentialName::Gravity => "gravity",
        }
    }
}

/// A pair potential with its cut-off radius.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Potential {
    /// The family.
    pub name: PotentialName,
    /// Pairs at `r ≥ cutoff` do not interact.
    pub cutoff: f64,
}

impl Potential {
    /// The family with its default cut-off (module docs).
    pub fn new(name: PotentialName) -> Self {
        let cutoff = match name {
            PotentialName::LennardJones => 1.8,
            PotentialName::Gravity => 1.5,
        };
        Potential { name, cutoff }
    }

    /// `V'(r)` (zero at and past the cut-off).
    #[inline]
    pub fn dv<T: Real>(&self, r: T) -> T {
        if r.re() >= self.cutoff {
            return T::zero();
        }
        let inv = r.recip();
        match self.name {
            PotentialName::LennardJones => {
                let i6 = inv.powi(6);
                inv * i6 * (-i6 + 1.0) * 12.0
            }
            PotentialName::Gravity => inv * inv,
        }
    }

    /// `V''(r)` in closed form (for checks of the linearisation).
    pub fn d2v(&self, r: f64) -> f64 {
        if r >= self.cutoff {
            return 0.0;
        }
        match self.name {
            PotentialName::LennardJones => 12.0 * r.powi(-8) * (13.0 * r.powi(-6) - 7.0),
            PotentialName::Gravity => -2.0 / (r * r * r),
        }
    }

    /// The equilibrium spacing of the nearest-neighbour chain (`V' = 0`), if any.
    pub fn equilibrium(&self) -> Option<f64> {
        match self.name {
            PotentialName::LennardJones => Some(1.0),
            PotentialName::Gravity => None,
        }
    }

    /// The inflection `V'' = 0` in closed form, if any: `(13/7)^{1/6}` for Lennard-Jones.
    pub fn inflection(&self) -> Option<f64> {
        match self.name {
            PotentialName::LennardJones => Some((13.0f64 / 7.0).powf(1.0 / 6.0)),
            PotentialName::Gravity => None,
        }
    }
}
