//! Variable smoothing lengths with grad-h terms (Springel & Hernquist 2002, MNRAS 333, 649;
//! Price 2012, J. Comput. Phys. 231, 759, eqs. 28–35).
//!
//! Each particle's smoothing length follows its own density,
//!
//! ```text
//! h_i = η (m_i/ρ_i)^{1/d},    ρ_i = Σ_j m_j W(r_ij, h_i)   (self term included),
//! ```
//!
//! solved together: with `W = h^{−d} f(r/h)` the residual `G(h) = h^d ρ(h) − m_i η^d =
//! Σ_j m_j f(r_ij/h) − m_i η^d` increases with h for every kernel whose shape decreases
//! outwards, so its one root is found by Newton's method safeguarded by bisection. The
//! momentum equation that conserves momentum and energy for this density is
//!
//! ```text
//! a_i = Σ_j m_j [σ_i/(Ω_i ρ_i²) ∇_i W(r_ij, h_i) + σ_j/(Ω_j ρ_j²) ∇_i W(r_ij, h_j)],
//! Ω_i = 1 − (∂h_i/∂ρ_i) Σ_j m_j ∂W(r_ij, h_i)/∂h = 1 + h_i/(d ρ_i) Σ_j m_j ∂_h W(r_ij, h_i),
//! ```
//!
//! with `σ = −p` the stress. Its pair terms are antisymmetric, so `Σ_i m_i a_i = 0`.
//!
//! Generic over the scalar ([`Real`]): in dual numbers the Newton iteration converges in the
//! derivative part too (once the value has converged, one step gives the implicit derivative
//! `∂h/∂x = −(∂G/∂x)/(∂G/∂h)` exactly), so the linearisation (`stability::linearised`)
//! differentiates h with everything else.
//!
//! Units: h, r in the solver's length unit; ρ mass per volume; η is dimensionless, about
//! h/Δx on a uniform lattice (`η = h (ρ/m)^{1/d}`).

use super::Real;
use super::cloud::Cloud;
use super::shape::ShapeError;
use crate::kernel::Kernel;

/// The default η = 1.2 (Price 2012: h/Δx = 1.2 with the cubic spline, about 58 neighbours
/// in 3D).
pub const DEFAULT_ETA: f64 = 1.2;

/// A particle's smoothing length may range over `[h/H_RANGE, H_RANGE h]` about the nominal
/// `h`; the solver's neighbour search covers `H_RANGE h` (a corner of a square body needs
/// about 2h with η = 1.2).
pub const H_RANGE: f64 = 2.0;

/// The grad-h scheme's parameter.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GradH {
    /// η in `h_i = η (m_i/ρ_i)^{1/d}` (dimensionless).
    pub eta: f64,
}

/// How the smoothing length is set: the name of `--smoothing`.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    clap::ValueEnum,
    serde::Deserialize,
    serde::Serialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Smoothing {
    /// One fixed h for every particle.
    #[default]
    Fixed,
    /// `h_i = η (m_i/ρ_i)^{1/d}` with the Ω correction ([`GradH`]).
    GradH,
}

impl std::fmt::Display for Smoothing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Smoothing::Fixed => "fixed",
            Smoothing::GradH => "grad-h",
        })
    }
}

impl Smoothing {
    /// The scheme `--smoothing` and `--eta` name: `None` for fixed h.
    pub fn with_eta(self, eta: f64) -> Option<GradH> {
        match self {
            Smoothing::Fixed => None,
            Smoothing::GradH => Some(GradH { eta }),
        }
    }
}

impl GradH {
    /// `h_i = η (m_i/ρ_i)^{1/d}`.
    pub fn smoothing_length<T: Real>(&self, dim: usize, m: f64, rho: T) -> T {
        (rho.recip() * m).powf(1.0 / dim as f64) * self.eta
    }

    /// `G(h) = Σ_j m_j f(r_ij/h) − m_i η^d` and `G'(h) = h^{d−1} (d ρ + h ∂ρ/∂h)`, with the
    /// density `ρ(h)` at that h.
    fn residual<T: Real>(&self, kernel: &Kernel, cloud: &Cloud<T>, i: usize, h: T) -> [T; 3] {
        let d = cloud.dim as i32;
        let (w0, _, dh0) = kernel.w_dw_dh(T::zero(), h);
        let (mut rho, mut rho_h) = (w0 * cloud.m[i], dh0 * cloud.m[i]);
        for l in &cloud.links[i] {
            let (_, r) = cloud.separation(i, l);
            let (w, _, dh) = kernel.w_dw_dh(r, h);
            let mj = cloud.m[l.j as usize];
            rho += w * mj;
            rho_h += dh * mj;
        }
        let hd = h.powi(d);
        let g = rho * hd - cloud.m[i] * self.eta.powi(d);
        let dg = h.powi(d - 1) * (rho * f64::from(d) + h * rho_h);
        [g, dg, rho]
    }

    /// The density and smoothing length `(ρ_i, h_i)` of particle i, from the nominal `h`: the
    /// root of `G` in `[h/H_RANGE, H_RANGE h]` to round-off (two Newton steps in a row below
    /// a relative 1e-14, so that a dual number's derivative part has converged too). The links must cover the
    /// kernel's support at `H_RANGE h`.
    pub fn solve<T: Real>(
        &self,
        kernel: &Kernel,
        cloud: &Cloud<T>,
        i: usize,
        h: f64,
    ) -> Result<(T, T), ShapeError> {
        let (mut lo, mut hi) = (h / H_RANGE, h * H_RANGE);
        let g_lo = self.residual(kernel, cloud, i, T::from(lo))[0].re();
        let g_hi = self.residual(kernel, cloud, i, T::from(hi))[0].re();
        if !(g_lo < 0.0 && g_hi > 0.0) {
            return Err(ShapeError::Unsupported(format!(
                "grad-h: particle {i} has no smoothing length in [{lo:.4}, {hi:.4}] with \
                 eta = {} ({} neighbours within the search): its neighbourhood is too {} for \
                 this eta; eta must lie where h/Δx of the body's spacing gives h in that range",
                self.eta,
                cloud.links[i].len(),
                if g_hi <= 0.0 { "sparse" } else { "dense" }
            )));
        }
        let mut x = T::from(h);
        let mut settled = false;
        for _ in 0..200 {
            let [g, dg, _] = self.residual(kernel, cloud, i, x);
            if g.re() < 0.0 {
                lo = x.re();
            } else {
                hi = x.re();
            }
            let newton = x - g / dg;
            // The bracket, widened by the round-off of the root (G's rounding moves it by
            // about 1e-16 h): a Newton step that stays in it is taken.
            let slack = 1e-14 * x.re();
            let inside = dg.re() > 0.0 && newton.re() >= lo - slack && newton.re() <= hi + slack;
            if !inside {
                // A bisection step: the derivative part restarts from zero and the Newton
                // steps that follow converge it again.
                x = T::from(0.5 * (lo + hi));
                settled = false;
                continue;
            }
            let converged = (newton.re() - x.re()).abs() <= 1e-14 * x.re();
            x = newton;
            if settled && converged {
                let rho = self.residual(kernel, cloud, i, x)[2];
                return Ok((rho, x));
            }
            settled = converged;
        }
        Err(ShapeError::Unsupported(format!(
            "grad-h: the smoothing length of particle {i} did not converge in 200 Newton steps \
             (eta = {})",
            self.eta
        )))
    }

    /// `Ω_i = 1 + h_i/(d ρ_i) Σ_j m_j ∂_h W(r_ij, h_i)` (self term included), dimensionless.
    pub fn omega<T: Real>(&self, kernel: &Kernel, cloud: &Cloud<T>, i: usize, rho: T, h: T) -> T {
        let (_, _, dh0) = kernel.w_dw_dh(T::zero(), h);
        let mut rho_h = dh0 * cloud.m[i];
        for l in &cloud.links[i] {
            let (_, r) = cloud.separation(i, l);
            rho_h += kernel.w_dw_dh(r, h).2 * cloud.m[l.j as usize];
        }
        T::one() + h * rho_h / (rho * cloud.dim as f64)
    }

    /// The pair forces `F_IJ = m_I m_J [σ_I/(Ω_I ρ_I²) ∇_I W(r_IJ, h_I) + σ_J/(Ω_J ρ_J²)
    /// ∇_I W(r_IJ, h_J)]` of each of `targets`, in the order of its links, given every
    /// particle's converged density and stress.
    pub fn pair_forces<T: Real>(
        &self,
        kernel: &Kernel,
        cloud: &Cloud<T>,
        rho: &[T],
        sigma: &[T],
        targets: &[usize],
    ) -> Vec<Vec<[T; 3]>> {
        let n = cloud.len();
        let mut factor: Vec<Option<(T, T)>> = vec![None; n];
        let fill = |k: usize, factor: &mut Vec<Option<(T, T)>>| {
            if factor[k].is_none() {
                let h = self.smoothing_length(cloud.dim, cloud.m[k], rho[k]);
                let omega = self.omega(kernel, cloud, k, rho[k], h);
                factor[k] = Some((sigma[k] / (omega * rho[k] * rho[k]), h));
            }
        };
        for &i in targets {
            fill(i, &mut factor);
            for l in &cloud.links[i] {
                fill(l.j as usize, &mut factor);
            }
        }
        let get = |k: usize| factor[k].expect("filled above for targets and their links");
        targets
            .iter()
            .map(|&i| {
                let (ai, hi) = get(i);
                cloud.links[i]
                    .iter()
                    .map(|l| {
                        let j = l.j as usize;
                        let (aj, hj) = get(j);
                        let (d, r) = cloud.separation(i, l);
                        let s = (ai * kernel.w_dw_dh(r, hi).1 + aj * kernel.w_dw_dh(r, hj).1) / r
                            * (cloud.m[i] * cloud.m[j]);
                        d.map(|c| c * s)
                    })
                    .collect()
            })
            .collect()
    }
}
