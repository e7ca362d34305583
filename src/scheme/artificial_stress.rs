//! Monaghan's artificial stress (Monaghan 2000, J. Comput. Phys. 159; Gray, Monaghan & Swift
//! 2001, Comput. Methods Appl. Mech. Engrg. 190, section 4).
//!
//! The momentum equation gains the pair term `Σ_j m_j f_ij^n (R_i + R_j)·∇_i W_ij` with
//! `f_ij = W(r_ij)/W(Δp)` (`Δp` the initial particle spacing) and, per particle, `R_i` built in
//! the principal axes of its stress: each principal stress `σ'_a > 0` (tension, positive in the
//! paper's sign) gives `R'_a = −ε σ'_a/ρ_i²`, each compressive one `R'_a = 0`; `R_i` is `R'`
//! rotated back. A fluid's isotropic stress has every principal value equal to σ, so its `R_i`
//! is the scalar `−ε σ_i/ρ_i²` when σ_i > 0.

use serde::{Deserialize, Serialize};

use super::{Mat3, Real};
use crate::kernel::Kernel;

/// The artificial-stress parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArtificialStress {
    /// ε (0.3 in Gray, Monaghan & Swift's rings).
    pub epsilon: f64,
    /// The exponent n of `f_ij^n` (4 there).
    pub n: i32,
    /// The initial particle spacing Δp of `f_ij = W(r_ij)/W(Δp)` (length units).
    pub spacing: f64,
}

impl ArtificialStress {
    /// `R` for an isotropic stress σ at density ρ.
    #[inline]
    pub fn isotropic<T: Real>(&self, sigma: T, rho: T) -> T {
        if sigma > 0.0 {
            -sigma * self.epsilon / (rho * rho)
        } else {
            T::zero()
        }
    }

    /// `R` for the full stress tensor `sigma` (symmetric) at density ρ in dimension `dim`:
    /// the principal decomposition in closed form in 2D (eigenvalues and spectral projectors),
    /// by nalgebra's symmetric eigen-solver in 3D.
    pub fn tensor(&self, dim: usize, sigma: &Mat3, rho: f64) -> Mat3 {
        let r = |s: f64| self.isotropic(s, rho);
        let mut out = [[0.0; 3]; 3];
        match dim {
            1 => out[0][0] = r(sigma[0][0]),
            2 => {
                // Principal stresses λ1 ≥ λ2 in closed form. Both tensile: R = −εσ/ρ²; both
                // compressive: R = 0; mixed signs (then λ1 − λ2 > |λ1| + |λ2|, well separated):
                // R = r1 P1 with the projector P1 = (σ − λ2 I)/(λ1 − λ2). No trigonometry.
                let (sxx, syy, sxy) = (sigma[0][0], sigma[1][1], sigma[0][1]);
                let mean = 0.5 * (sxx + syy);
                let radius = (0.5 * (sxx - syy)).hypot(sxy);
                let (l1, l2) = (mean + radius, mean - radius);
                if l2 > 0.0 {
                    let f = -self.epsilon / (rho * rho);
                    for a in 0..2 {
                        for b in 0..2 {
                            out[a][b] = f * sigma[a][b];
                        }
                    }
                } else if l1 > 0.0 {
                    let f = r(l1) / (l1 - l2);
                    out[0][0] = f * (sxx - l2);
                    out[1][1] = f * (syy - l2);
                    out[0][1] = f * sxy;
                    out[1][0] = out[0][1];
                }
            }
            _ => {
                let m = nalgebra::Matrix3::from_fn(|a, b| sigma[a][b]);
                let eig = m.symmetric_eigen();
                for k in 0..3 {
                    let rk = r(eig.eigenvalues[k]);
                    let v = eig.eigenvectors.column(k);
                    for a in 0..3 {
                        for b in 0..3 {
                            out[a][b] += rk * v[a] * v[b];
                        }
                    }
                }
            }
        }
        out
    }

    /// `1/W(Δp)` for the kernel at smoothing length `h`.
    pub fn inv_w_dp(&self, kernel: &Kernel, h: f64) -> f64 {
        1.0 / kernel.w_at(self.spacing, h)
    }

    /// `f^n` with `f = W(r)/W(Δp)`, given `W(r)` and `1/W(Δp)`.
    #[inline]
    pub fn pair_factor<T: Real>(&self, w: T, inv_w_dp: f64) -> T {
        // Square and multiply inline (powi with a run-time exponent is a library call).
        let (mut base, mut e, mut f) = (w * inv_w_dp, self.n, T::one());
        while e > 0 {
            if e & 1 == 1 {
                f *= base;
            }
            base *= base;
            e >>= 1;
        }
        f
    }
}
