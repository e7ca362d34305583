//! Linear elasticity for SPH solids (Gray, Monaghan & Swift 2001, Comput. Methods Appl. Mech.
//! Engrg. 190, eqs. 2.4–2.8; Libersky & Petschek 1991).
//!
//! The stress is split as `σ = σ_iso I + S`: the isotropic part from the linear equation of
//! state with the bulk sound speed `c0² = K/ρ0` ([`crate::scheme::LinearEos`]), the deviatoric
//! part `S` integrated with Hooke's law in the Jaumann (objective) rate,
//!
//! `dS/dt = 2G (ε̇ − ⅓ tr(ε̇) I) + Ω S − S Ω`,  `ε̇ = ½(∇v + ∇vᵀ)`,  `Ω = ½(∇v − ∇vᵀ)`,
//!
//! with `(∇v)_ab = ∂v_a/∂x_b` from the SPH velocity gradient
//! `(∇v)_i = Σ_j (m_j/ρ_j)(v_j − v_i) ⊗ ∇_i W_ij`. In 2D this is plane strain (`ε̇_zz = 0`, the
//! tracked `S_zz` does not act in the plane). A 1D bar carries uniaxial stress: no pressure
//! term, and `dσ/dt = E ∂v/∂x`, so its wave speed is `sqrt(E/ρ0)` (the 1D convention of
//! docs/conventions.md).

use serde::{Deserialize, Serialize};

use super::Mat3;

/// An isotropic linear-elastic material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Elastic {
    /// Young's modulus E.
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (in (−1, ½)).
    pub poisson_ratio: f64,
}

impl Elastic {
    /// Shear modulus `G = E / (2(1 + ν))`.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Bulk modulus `K = E / (3(1 − 2ν))`.
    pub fn bulk_modulus(&self) -> f64 {
        self.youngs_modulus / (3.0 * (1.0 - 2.0 * self.poisson_ratio))
    }

    /// The sound speed of the isotropic part in dimension `dim`: `sqrt(K/ρ0)` in 2D and 3D (the
    /// equation of state's c, and the speed PySPH's ring example scales its velocities by);
    /// zero in 1D, where the bar's whole stress is in `S`.
    pub fn bulk_sound_speed(&self, dim: usize, rho0: f64) -> f64 {
        if dim == 1 {
            0.0
        } else {
            (self.bulk_modulus() / rho0).sqrt()
        }
    }

    /// The fastest elastic wave: `sqrt(E/ρ0)` in a 1D bar, the P wave `sqrt((K + 4G/3)/ρ0)`
    /// otherwise (used by the CFL step).
    pub fn wave_speed(&self, dim: usize, rho0: f64) -> f64 {
        if dim == 1 {
            (self.youngs_modulus / rho0).sqrt()
        } else {
            ((self.bulk_modulus() + 4.0 / 3.0 * self.shear_modulus()) / rho0).sqrt()
        }
    }

    /// `dS/dt` from the velocity gradient `grad_v` (`∂v_a/∂x_b`) and the deviatoric stress `s`:
    /// `2G(ε̇ − ⅓ tr ε̇ I) + ΩS − SΩ` with `ε̇`, `Ω` the symmetric and antisymmetric parts of
    /// `∇v` (Gray, Monaghan & Swift 2001, eqs. 2.3–2.5). In 2D (plane strain) `∇v` has no z row
    /// or column and `S` no xz or yz part, so only the in-plane block (sums over x and y) and
    /// `S_zz` (rate `−⅔G tr ε̇`, no rotation) change; the other entries' rates are zero.
    pub fn stress_rate(&self, dim: usize, grad_v: &Mat3, s: &Mat3) -> Mat3 {
        match dim {
            1 => {
                let mut rate = [[0.0; 3]; 3];
                rate[0][0] = self.youngs_modulus * grad_v[0][0];
                rate
            }
            2 => self.jaumann_rate::<2>(grad_v, s),
            _ => self.jaumann_rate::<3>(grad_v, s),
        }
    }

    /// [`Self::stress_rate`] in 2D or 3D, the sums over the `D` axes unrolled.
    #[inline]
    fn jaumann_rate<const D: usize>(&self, grad_v: &Mat3, s: &Mat3) -> Mat3 {
        let mut rate = [[0.0; 3]; 3];
        let g2 = 2.0 * self.shear_modulus();
        let third_trace = (grad_v[0][0] + grad_v[1][1] + grad_v[2][2]) / 3.0;
        let omega: Mat3 =
            std::array::from_fn(|a| std::array::from_fn(|b| 0.5 * (grad_v[a][b] - grad_v[b][a])));
        for a in 0..D {
            for b in 0..D {
                let strain = 0.5 * (grad_v[a][b] + grad_v[b][a]);
                let iso = if a == b { third_trace } else { 0.0 };
                let rot: f64 = (0..D)
                    .map(|k| omega[a][k] * s[k][b] - s[a][k] * omega[k][b])
                    .sum();
                rate[a][b] = g2 * (strain - iso) + rot;
            }
        }
        if D == 2 {
            rate[2][2] = g2 * (grad_v[2][2] - third_trace);
        }
        rate
    }

    /// The elastic energy per unit volume stored in the deviatoric stress: `S:S / (4G)`
    /// (`S²/(2E)` in a 1D bar).
    pub fn deviatoric_energy_density(&self, dim: usize, s: &Mat3) -> f64 {
        if dim == 1 {
            return s[0][0] * s[0][0] / (2.0 * self.youngs_modulus);
        }
        let ss: f64 = s.iter().flatten().map(|x| x * x).sum();
        ss / (4.0 * self.shear_modulus())
    }
}
