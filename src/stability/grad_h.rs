//! The closed-form dynamical matrix of grad-h SPH on a lattice ([`crate::scheme::grad_h`]),
//! derived in docs/schemes.md ("grad-h"), and the map between the lattice spacing and η.
//!
//! About the lattice at spacing q = Δx/h0 (h0 = 1, c = 1, mass m = q^d, ρ0 the summation
//! density), a Bloch mode `u_j = U e^{ik·R_j}` perturbs each particle's density, smoothing
//! length and Ω. With the lattice sums (R over every site but the origin)
//!
//! ```text
//! s(k)   = Σ_R ∇W(R) sin(k·R),          s_h(k) = Σ_R ∂_h∇W(R) sin(k·R),
//! C(k)   = Σ_R ∇∇W(R) (1 − cos k·R),   S_h = m Σ_R' ∂_hW,   S_hh = m Σ_R' ∂²_hW
//! ```
//!
//! (Σ' including the origin), `Ω0 = 1 + S_h/(dρ0)` and `A0 = σ0/(Ω0ρ0²)`, the density
//! responds as `ρ̂ = i m s·U/Ω0 = i ρ_u·U`, the smoothing length as `ĥ = −ρ̂/(dρ0)`, and
//!
//! ```text
//! Ω̂   = i (β ρ_u + m s_h/(dρ0))·U = i Ω_u·U,   β = −S_h/(d²ρ0²) − S_h/(dρ0²) − S_hh/(d²ρ0²),
//! Â   = i a_u·U,  a_u = −(1/(Ω0ρ0²) + 2σ0/(Ω0ρ0³)) ρ_u − σ0/(Ω0²ρ0²) Ω_u,
//! D(k) = −2 m A0 C − m s a_uᵀ + (m A0/(dρ0)) s_h ρ_uᵀ.
//! ```
//!
//! At fixed h (Ω0 = 1, no h terms) this is `(1 + 2s) M₁ − s M₂` of
//! [`super::dispersion::Modal`]. Units: D in c²/h², k in 1/Δx.

// Index loops over the tensor components mirror the formulas (D_ab, s_a, C_ab).
#![allow(clippy::needless_range_loop)]

use super::dispersion::StabilityError;
use super::linearised::check;
use crate::kernel::Kernel;
use crate::lattice::{Lattice, Mat3, Vec3, dot, norm};
use crate::limits::LimitError;
use crate::scheme::grad_h::{DEFAULT_ETA, Smoothing};

/// One half-shell site's kernel terms (its mirror image follows by parity).
#[derive(Clone, Copy, Debug)]
struct Site {
    /// `R` (units of Δx).
    r: Vec3,
    /// `∇W(R)` (h0 = 1).
    grad: Vec3,
    /// `∂_h ∇W(R)`.
    grad_h: Vec3,
    /// `∇∇W(R)`.
    hessian: Mat3,
}

/// grad-h SPH's `D(k)` on one lattice at one spacing and stress.
#[derive(Clone, Debug)]
pub struct GradHDispersion {
    dim: usize,
    mass: f64,
    rho0: f64,
    omega0: f64,
    s_h: f64,
    s_hh: f64,
    sigma0: f64,
    sites: Vec<Site>,
}

impl GradHDispersion {
    /// The lattice sums of `kernel` (h0 = 1) on `lattice` at spacing `q = Δx/h0` about the
    /// background stress `s = σ0/(ρ0c²)`.
    pub fn new(
        kernel: &Kernel,
        lattice: &Lattice,
        spacing: f64,
        stress: f64,
    ) -> Result<Self, StabilityError> {
        check(lattice, kernel.dim(), spacing)?;
        let dim = lattice.dim();
        let d = dim as f64;
        let mass = spacing.powi(dim as i32);
        let w0 = kernel.radial(0.0, 1.0).w;
        let (mut rho0, mut s_h, mut s_hh) = (mass * w0, -mass * d * w0, mass * d * (d + 1.0) * w0);
        let mut sites = Vec::new();
        for r in lattice.half_shell(kernel.support() / spacing * (1.0 + 1e-12)) {
            let x = r.map(|c| c * spacing);
            let len = norm(&x);
            let v = kernel.radial(len, 1.0);
            let n = x.map(|c| c / len);
            // Both R and −R: the even sums twice.
            rho0 += 2.0 * mass * v.w;
            s_h += 2.0 * mass * -(d * v.w + len * v.dw);
            s_hh += 2.0
                * mass
                * (d * (d + 1.0) * v.w + 2.0 * (d + 1.0) * len * v.dw + len * len * v.d2w);
            let gh = -((d + 1.0) * v.dw + len * v.d2w);
            let mut hessian = [[0.0; 3]; 3];
            for a in 0..dim {
                for b in 0..dim {
                    let delta = if a == b { 1.0 } else { 0.0 };
                    hessian[a][b] = v.d2w * n[a] * n[b] + v.dw / len * (delta - n[a] * n[b]);
                }
            }
            sites.push(Site {
                r,
                grad: n.map(|c| c * v.dw),
                grad_h: n.map(|c| c * gh),
                hessian,
            });
        }
        let omega0 = 1.0 + s_h / (d * rho0);
        Ok(GradHDispersion {
            dim,
            mass,
            rho0,
            omega0,
            s_h,
            s_hh,
            sigma0: stress * rho0,
            sites,
        })
    }

    /// The lattice's summation density ρ0 (h0 = 1).
    pub fn rho0(&self) -> f64 {
        self.rho0
    }

    /// `Ω0 = 1 + S_h/(dρ0)` of the lattice (1 where the density does not depend on h).
    pub fn omega0(&self) -> f64 {
        self.omega0
    }

    /// The η that makes h0 = 1 the lattice's own smoothing length: `η = (ρ0/m)^{1/d}`.
    pub fn eta(&self) -> f64 {
        (self.rho0 / self.mass).powf(1.0 / self.dim as f64)
    }

    /// `D(k)` (k in 1/Δx, Cartesian; real on these centrosymmetric lattices).
    pub fn matrix(&self, k: &Vec3) -> Mat3 {
        let (dim, m, rho0, om) = (self.dim, self.mass, self.rho0, self.omega0);
        let d = dim as f64;
        let (mut s, mut sh, mut c) = ([0.0; 3], [0.0; 3], [[0.0; 3]; 3]);
        for site in &self.sites {
            let phase = dot(k, &site.r);
            let (sin, cos) = phase.sin_cos();
            for a in 0..dim {
                s[a] += 2.0 * site.grad[a] * sin;
                sh[a] += 2.0 * site.grad_h[a] * sin;
                for b in 0..dim {
                    c[a][b] += 2.0 * site.hessian[a][b] * (1.0 - cos);
                }
            }
        }
        let sigma0 = self.sigma0;
        let a0 = sigma0 / (om * rho0 * rho0);
        let beta = -self.s_h / (d * d * rho0 * rho0)
            - self.s_h / (d * rho0 * rho0)
            - self.s_hh / (d * d * rho0 * rho0);
        let rho_u: Vec3 = s.map(|x| m * x / om);
        let omega_u: Vec3 = std::array::from_fn(|a| beta * rho_u[a] + m * sh[a] / (d * rho0));
        let pressure = -(1.0 / (om * rho0 * rho0) + 2.0 * sigma0 / (om * rho0 * rho0 * rho0));
        let a_u: Vec3 = std::array::from_fn(|a| {
            pressure * rho_u[a] - sigma0 / (om * om * rho0 * rho0) * omega_u[a]
        });
        let mut out = [[0.0; 3]; 3];
        for a in 0..dim {
            for b in 0..dim {
                out[a][b] = -2.0 * m * a0 * c[a][b] - m * s[a] * a_u[b]
                    + m * a0 / (d * rho0) * sh[a] * rho_u[b];
            }
        }
        out
    }
}

/// The η of the lattice at spacing `q` under grad-h (h0 = 1): `(ρ0/m)^{1/d}`.
pub fn eta_of_spacing(kernel: &Kernel, lattice: &Lattice, q: f64) -> Result<f64, StabilityError> {
    Ok(GradHDispersion::new(kernel, lattice, q, 0.0)?.eta())
}

/// The spacing q whose lattice has grad-h's `eta` (the inverse of [`eta_of_spacing`]):
/// bisection on `η(q) q = ρ0(q)^{1/d}`, which starts at 1 for fine spacings and changes by a
/// few per cent, in `q ∈ [0.5/η, 2/η]`, to a relative 1e-13.
pub fn spacing_of_eta(kernel: &Kernel, lattice: &Lattice, eta: f64) -> Result<f64, StabilityError> {
    let f =
        |q: f64| -> Result<f64, StabilityError> { Ok(eta_of_spacing(kernel, lattice, q)? - eta) };
    let (mut lo, mut hi) = (0.5 / eta, 2.0 / eta);
    let (flo, fhi) = (f(lo)?, f(hi)?);
    if !(flo > 0.0 && fhi < 0.0) {
        return Err(StabilityError::BadEta { eta, lo, hi });
    }
    while hi - lo > 1e-13 * hi {
        let mid = 0.5 * (lo + hi);
        if f(mid)? > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The lattice spacing of an analysis from its `--spacing`, `--smoothing` and `--eta`: the
/// spacing if given (with grad-h, η then follows); else, with grad-h, the spacing of η
/// (default [`DEFAULT_ETA`], [`spacing_of_eta`]). One line naming the flags otherwise.
pub fn analysis_spacing(
    spacing: Option<f64>,
    smoothing: Smoothing,
    eta: Option<f64>,
    kernel: &Kernel,
    lattice: &Lattice,
) -> Result<f64, LimitError> {
    match (spacing, smoothing, eta) {
        (Some(_), _, Some(_)) => Err(LimitError(
            "give --spacing or --eta, not both (with grad-h, η = (ρ0/m)^{1/d} follows from the \
             spacing)"
                .into(),
        )),
        (Some(q), _, None) => Ok(q),
        (None, Smoothing::GradH, eta) => {
            spacing_of_eta(kernel, lattice, eta.unwrap_or(DEFAULT_ETA))
                .map_err(|e| LimitError(format!("--eta: {e}")))
        }
        (None, Smoothing::Fixed, Some(_)) => Err(LimitError(
            "--eta applies to --smoothing grad-h (with fixed h, give --spacing)".into(),
        )),
        (None, Smoothing::Fixed, None) => Err(LimitError(
            "--spacing is required (or --smoothing grad-h, whose --eta sets it)".into(),
        )),
    }
}
