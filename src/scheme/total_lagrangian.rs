//! Total Lagrangian SPH for elastic solids (Bonet & Lok 1999; Belytschko, Guo, Liu & Xiao 2000;
//! Vignjevic, Reveles & Campbell 2006), with Ganzenmüller's (2015) hourglass control.
//!
//! Every kernel value and gradient is taken once, in the reference configuration `X` (units of
//! length), and so is the neighbour set: particle i keeps the neighbours it had at `X`. With
//! `∇_i W_ij = ∇_X W(X_i − X_j)` and the correction `B_i = [Σ_j V_j ∇_i W_ij ⊗ (X_j − X_i)]⁻¹`
//! ([`super::mls::gradient_correction`]) the corrected gradient `g̃_ij = B_i ∇_i W_ij` makes the
//! deformation gradient exact for every affine motion:
//!
//! ```text
//! F_i = Σ_j V_j (x_j − x_i) ⊗ g̃_ij,
//! m_i a_i = Σ_j V_i V_j (P_i B_i + P_j B_j) ∇_i W_ij  +  f_i^HG,
//! ```
//!
//! with `V_j` the reference volumes and `P = P(F)` the first Piola–Kirchhoff stress of
//! [`Constitutive`]. The pair force is `V_i V_j (P_i g̃_ij − P_j g̃_ji)`: it is `−∂E/∂x_i` of the
//! discrete energy `E = Σ_i V_i Ψ(F_i)`, so the scheme is variational, its pair forces are
//! antisymmetric (momentum is conserved exactly) and its linearisation is symmetric.
//!
//! The hourglass force (Ganzenmüller 2015, Comput. Methods Appl. Mech. Engrg. 286, eqs. 17–24)
//! penalises the part of the motion the deformation gradient does not see, the error
//! `ε^i_ij = F_i X_ij − x_ij` of the linear prediction of a neighbour's position
//! (`X_ij = X_i − X_j`, `x_ij = x_i − x_j`):
//!
//! ```text
//! f_i^HG = ½ α Σ_j V_i V_j W(X_ij)/|X_ij|² E (δ^i_ij + δ^j_ji) x_ij/|x_ij|,
//! δ^i_ij = ε^i_ij · x_ij/|x_ij|,
//! ```
//!
//! with E Young's modulus and α ≥ 0 the dimensionless coefficient (`--hourglass`; 0 switches it
//! off). It is antisymmetric too, and vanishes for every affine motion.
//!
//! Units: lengths and volumes in the solver's unit, stresses and E in its unit of pressure, the
//! force in mass × length / time². Generic over the scalar ([`Real`]): the solver runs it at
//! f64 and the linearisation (`stability::total_lagrangian`) differentiates the same code.

// Index loops over the tensor components mirror the formulas (F_ab, P_ab, B_ab).
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::cloud::{Cloud, Link};
use super::mls::{Sample, gradient_correction};
use super::shape::ShapeError;
use super::{Elastic, Real};
use crate::kernel::Kernel;

/// A `3 × 3` matrix of scalars T (entries past the dimension: identity for F, zero otherwise).
pub type Tensor<T> = [[T; 3]; 3];

/// The stress–strain law that gives P from F.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Constitutive {
    /// Geometrically linear Hooke's law, `P = λ tr(ε) I + 2μ ε` with the small strain
    /// `ε = ½(F + Fᵀ) − I` (a 1D bar: `P = E (F − 1)`). Its linearisation does not depend on
    /// the background stretch.
    Hooke,
    /// Saint Venant–Kirchhoff, `P = F S`, `S = λ tr(E) I + 2μ E`, `E = ½(FᵀF − I)` (a 1D bar:
    /// `P = E F (F² − 1)/2`): the geometric stiffness `δF S` makes it feel the stress.
    #[default]
    #[serde(alias = "svk")]
    #[value(alias = "svk")]
    SaintVenantKirchhoff,
}

impl Constitutive {
    /// The name used on the CLI and in files.
    pub fn as_str(self) -> &'static str {
        match self {
            Constitutive::Hooke => "hooke",
            Constitutive::SaintVenantKirchhoff => "saint-venant-kirchhoff",
        }
    }

    /// `P(F)` in dimension `dim` for `material` (plane strain in 2D; uniaxial stress with
    /// modulus E in 1D).
    pub fn pk1<T: Real>(self, dim: usize, material: &Elastic, f: &Tensor<T>) -> Tensor<T> {
        let mut p = [[T::zero(); 3]; 3];
        if dim == 1 {
            let e = material.youngs_modulus;
            let f = f[0][0];
            p[0][0] = match self {
                Constitutive::Hooke => (f - 1.0) * e,
                Constitutive::SaintVenantKirchhoff => f * (f * f - 1.0) * (0.5 * e),
            };
            return p;
        }
        let (lambda, mu) = lame(material);
        let mut strain = [[T::zero(); 3]; 3];
        for a in 0..dim {
            for b in 0..dim {
                strain[a][b] = match self {
                    Constitutive::Hooke => (f[a][b] + f[b][a]) * 0.5,
                    Constitutive::SaintVenantKirchhoff => {
                        (0..dim).fold(T::zero(), |s, c| s + f[c][a] * f[c][b]) * 0.5
                    }
                };
            }
            strain[a][a] -= match self {
                Constitutive::Hooke => 1.0,
                Constitutive::SaintVenantKirchhoff => 0.5,
            };
        }
        let trace = (0..dim).fold(T::zero(), |s, a| s + strain[a][a]) * lambda;
        let mut s = [[T::zero(); 3]; 3];
        for a in 0..dim {
            for b in 0..dim {
                s[a][b] = strain[a][b] * (2.0 * mu);
            }
            s[a][a] += trace;
        }
        match self {
            Constitutive::Hooke => s,
            Constitutive::SaintVenantKirchhoff => {
                for a in 0..dim {
                    for b in 0..dim {
                        p[a][b] = (0..dim).fold(T::zero(), |acc, c| acc + f[a][c] * s[c][b]);
                    }
                }
                p
            }
        }
    }

    /// The strain energy per unit reference volume, `Ψ = λ/2 (tr E)² + μ E:E` (SVK, with the
    /// Green–Lagrange E) or the same of the small strain ε (Hooke); `E ε²/2` with the bar's
    /// strain in 1D. `P = ∂Ψ/∂F` ([`Self::pk1`]).
    pub fn energy_density(self, dim: usize, material: &Elastic, f: &Tensor<f64>) -> f64 {
        let strain = |a: usize, b: usize| match self {
            Constitutive::Hooke => 0.5 * (f[a][b] + f[b][a]) - if a == b { 1.0 } else { 0.0 },
            Constitutive::SaintVenantKirchhoff => {
                0.5 * ((0..dim).map(|c| f[c][a] * f[c][b]).sum::<f64>()
                    - if a == b { 1.0 } else { 0.0 })
            }
        };
        if dim == 1 {
            let e = strain(0, 0);
            return 0.5 * material.youngs_modulus * e * e;
        }
        let (lambda, mu) = lame(material);
        let trace: f64 = (0..dim).map(|a| strain(a, a)).sum();
        let ee: f64 = (0..dim)
            .flat_map(|a| (0..dim).map(move |b| (a, b)))
            .map(|(a, b)| strain(a, b).powi(2))
            .sum();
        0.5 * lambda * trace * trace + mu * ee
    }

    /// The Cauchy stress `σ = J⁻¹ P Fᵀ` of the isotropic stretch `F = λ I` (in 2D the in-plane
    /// one, `F_zz = 1`), one of its equal diagonal entries: with the modulus
    /// `M_d = d λ_L + 2μ` (E in 1D), SVK gives `λ^{2−d} M_d (λ² − 1)/2` and Hooke
    /// `λ^{1−d} M_d (λ − 1)`.
    pub fn stress_of_stretch(self, dim: usize, material: &Elastic, stretch: f64) -> f64 {
        let f: Tensor<f64> = std::array::from_fn(|a| {
            std::array::from_fn(|b| match (a == b, a < dim) {
                (true, true) => stretch,
                (true, false) => 1.0,
                (false, _) => 0.0,
            })
        });
        self.pk1(dim, material, &f)[0][0] * stretch.powi(1 - dim as i32)
    }

    /// The isotropic stretch λ whose Cauchy stress is `stress` ([`Self::stress_of_stretch`]),
    /// by bisection to round-off on the interval where that stress increases with λ. `Err`
    /// gives the stresses the law reaches there.
    pub fn stretch_for_stress(
        self,
        dim: usize,
        material: &Elastic,
        stress: f64,
    ) -> Result<f64, (f64, f64)> {
        // Where σ(λ) increases: SVK in 1D from 1/√3; Hooke in 3D up to λ = 2.
        let lo = match (self, dim) {
            (Constitutive::SaintVenantKirchhoff, 1) => 1.0 / 3f64.sqrt(),
            _ => 1e-3,
        };
        let hi = match (self, dim) {
            (Constitutive::Hooke, 3) => 2.0,
            _ => 1e3,
        };
        let sigma = |l: f64| self.stress_of_stretch(dim, material, l);
        let (s_lo, s_hi) = (sigma(lo), sigma(hi));
        if !(stress.is_finite() && (s_lo..=s_hi).contains(&stress)) {
            return Err((s_lo, s_hi));
        }
        let (mut a, mut b) = (lo, hi);
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            if sigma(mid) < stress {
                a = mid;
            } else {
                b = mid;
            }
        }
        Ok(0.5 * (a + b))
    }
}

impl std::fmt::Display for Constitutive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The Lamé constants `(λ, μ) = (Eν/((1+ν)(1−2ν)), E/(2(1+ν)))`.
pub fn lame(material: &Elastic) -> (f64, f64) {
    let (e, nu) = (material.youngs_modulus, material.poisson_ratio);
    (
        e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
        e / (2.0 * (1.0 + nu)),
    )
}

/// The reference configuration: positions, volumes, the neighbour links fixed there, and per
/// link the kernel value and gradient; per particle the gradient correction `B_i`.
#[derive(Clone, Debug)]
pub struct Reference {
    /// Dimension.
    pub dim: usize,
    /// Reference positions `X`.
    pub x: Vec<[f64; 3]>,
    /// Reference volumes `V = m/ρ_ref`.
    pub volume: Vec<f64>,
    /// The neighbour links at `X` (with their reference image shifts).
    pub links: Vec<Vec<Link>>,
    /// `X_ij = X_i − X_j + shift` per link.
    dx: Vec<Vec<[f64; 3]>>,
    /// `W(|X_ij|)` per link.
    w: Vec<Vec<f64>>,
    /// `∇_i W_ij` per link.
    grad_w: Vec<Vec<[f64; 3]>>,
    /// `B_i`.
    correction: Vec<Tensor<f64>>,
    /// The body of each particle: the connected components of the reference links.
    pub body: Vec<u32>,
    /// The number of bodies.
    pub bodies: usize,
}

impl Reference {
    /// The reference configuration of particles at `x` with volumes `volume` and the links
    /// `links` (symmetric, within the support), kernel values at smoothing length `h`. Fails
    /// where a correction matrix is singular or ill-conditioned (too few neighbours).
    pub fn new(
        dim: usize,
        x: Vec<[f64; 3]>,
        volume: Vec<f64>,
        links: Vec<Vec<Link>>,
        kernel: &Kernel,
        h: f64,
    ) -> Result<Reference, ShapeError> {
        let n = x.len();
        let mut dx = Vec::with_capacity(n);
        let mut w = Vec::with_capacity(n);
        let mut grad_w = Vec::with_capacity(n);
        let mut correction = Vec::with_capacity(n);
        for (i, li) in links.iter().enumerate() {
            let d: Vec<[f64; 3]> = li
                .iter()
                .map(|l| {
                    std::array::from_fn(|c| {
                        if c < dim {
                            x[i][c] - x[l.j as usize][c] + l.shift[c]
                        } else {
                            0.0
                        }
                    })
                })
                .collect();
            let (wi, gi): (Vec<f64>, Vec<[f64; 3]>) = d
                .iter()
                .map(|d| {
                    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    let (wv, dw) = kernel.w_dw_real(r, h);
                    (wv, d.map(|c| c * dw / r))
                })
                .unzip();
            let samples: Vec<Sample<f64>> = li
                .iter()
                .zip(&d)
                .zip(&gi)
                .map(|((l, d), g)| Sample {
                    offset: d.map(|c| -c),
                    volume: volume[l.j as usize],
                    w: 0.0,
                    grad_w: *g,
                })
                .collect();
            correction.push(gradient_correction(dim, &samples, i)?);
            dx.push(d);
            w.push(wi);
            grad_w.push(gi);
        }
        let (body, bodies) = components(&links);
        Ok(Reference {
            dim,
            x,
            volume,
            links,
            dx,
            w,
            grad_w,
            correction,
            body,
            bodies,
        })
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True for no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// `B_i`.
    pub fn correction(&self, i: usize) -> &Tensor<f64> {
        &self.correction[i]
    }
}

/// The connected components of the link graph (a body id per particle) and their number.
fn components(links: &[Vec<Link>]) -> (Vec<u32>, usize) {
    let mut body = vec![u32::MAX; links.len()];
    let mut count = 0u32;
    for start in 0..links.len() {
        if body[start] != u32::MAX {
            continue;
        }
        body[start] = count;
        let mut stack = vec![start];
        while let Some(i) = stack.pop() {
            for l in &links[i] {
                let j = l.j as usize;
                if body[j] == u32::MAX {
                    body[j] = count;
                    stack.push(j);
                }
            }
        }
        count += 1;
    }
    (body, count as usize)
}

/// The contact force on particle i from particle j of another body, `x_ij = x_i − x_j` at
/// distance `r`: bodies meet only through it, since their particles share no reference link.
/// A Hertzian penalty (as LAMMPS' SMD package's `smd/hertz`, simplified):
/// `f = E d^{d−1} (1 − r/d)^{3/2} x̂_ij` for `r < d`, with the contact diameter
/// `d = (V_i^{1/d} + V_j^{1/d})/2` (the reference spacing) and E Young's modulus; zero
/// beyond. Antisymmetric, so it keeps momentum.
pub fn contact_force(
    dim: usize,
    material: &Elastic,
    xij: &[f64; 3],
    r: f64,
    vi: f64,
    vj: f64,
) -> [f64; 3] {
    let inv = 1.0 / dim as f64;
    let d = 0.5 * (vi.powf(inv) + vj.powf(inv));
    if r >= d || r <= 0.0 {
        return [0.0; 3];
    }
    let f = material.youngs_modulus * d.powi(dim as i32 - 1) * (1.0 - r / d).powf(1.5) / r;
    xij.map(|c| c * f)
}

/// The total Lagrangian scheme: material, law, hourglass coefficient and reference.
#[derive(Clone, Debug)]
pub struct TotalLagrangian {
    /// The elastic constants (E, ν).
    pub elastic: Elastic,
    /// The law that gives P from F.
    pub law: Constitutive,
    /// Ganzenmüller's α (0: no hourglass control).
    pub hourglass: f64,
    /// The reference configuration.
    pub reference: Arc<Reference>,
}

impl TotalLagrangian {
    /// `F_i = Σ_j V_j (x_j − x_i) ⊗ B_i ∇_i W_ij` over the reference links, from the current
    /// positions of `cloud` (whose links are the reference links with the current image
    /// shifts).
    pub fn deformation_gradient<T: Real>(&self, cloud: &Cloud<T>, i: usize) -> Tensor<T> {
        let r = &*self.reference;
        let dim = cloud.dim;
        debug_assert_eq!(
            cloud.links[i].len(),
            r.links[i].len(),
            "the reference links"
        );
        let mut sum = [[T::zero(); 3]; 3];
        for (l, g) in cloud.links[i].iter().zip(&r.grad_w[i]) {
            let (d, _) = cloud.separation(i, l);
            let v = r.volume[l.j as usize];
            for a in 0..dim {
                let da = d[a] * (-v);
                for b in 0..dim {
                    sum[a][b] += da * g[b];
                }
            }
        }
        // F = S Bᵀ with S = Σ V (x_j − x_i) ⊗ ∇W, since (x ⊗ B g)_ab = x_a B_bc g_c.
        let bm = &r.correction[i];
        let mut f = [[T::zero(); 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                f[a][b] = if a < dim && b < dim {
                    (0..dim).fold(T::zero(), |acc, c| acc + sum[a][c] * bm[b][c])
                } else if a == b {
                    T::one()
                } else {
                    T::zero()
                };
            }
        }
        f
    }

    /// Refuses a cloud whose links are not the reference links (the same neighbours in the
    /// same order) at `targets` and their neighbours: the scheme would read another
    /// neighbour's reference gradient.
    pub fn check_links<T>(&self, cloud: &Cloud<T>, targets: &[usize]) -> Result<(), ShapeError> {
        let r = &*self.reference;
        let same = |i: usize| {
            cloud
                .links
                .get(i)
                .zip(r.links.get(i))
                .is_some_and(|(a, b)| {
                    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.j == y.j)
                })
        };
        let bad = targets
            .iter()
            .flat_map(|&i| std::iter::once(i).chain(r.links[i].iter().map(|l| l.j as usize)))
            .find(|&i| !same(i));
        match bad {
            Some(i) => Err(ShapeError::Unsupported(format!(
                "total Lagrangian SPH needs the reference links, and particle {i}'s differ \
                 (build the cloud from its reference configuration)"
            ))),
            None => Ok(()),
        }
    }

    /// The pair forces `F_ij` of each of `targets`, one per link in the links' order
    /// (`m_i a_i = Σ_j F_ij`): the stress term and, with α > 0, the hourglass term.
    pub fn pair_forces<T: Real>(&self, cloud: &Cloud<T>, targets: &[usize]) -> Vec<Vec<[T; 3]>> {
        let mut needed: Vec<usize> = targets
            .iter()
            .flat_map(|&i| std::iter::once(i).chain(cloud.links[i].iter().map(|l| l.j as usize)))
            .collect();
        needed.sort_unstable();
        needed.dedup();
        let mut state: Vec<Option<(Tensor<T>, Tensor<T>)>> = vec![None; cloud.len()];
        for &k in &needed {
            state[k] = Some(self.gradient_and_stress(cloud, k));
        }
        let of = |k: usize| {
            state[k]
                .as_ref()
                .expect("every neighbour's state is computed")
        };
        targets
            .iter()
            .map(|&i| self.forces_of(cloud, i, &of))
            .collect()
    }

    /// `(F_k, P_k B_k)` of particle k.
    pub fn gradient_and_stress<T: Real>(
        &self,
        cloud: &Cloud<T>,
        k: usize,
    ) -> (Tensor<T>, Tensor<T>) {
        let dim = cloud.dim;
        let f = self.deformation_gradient(cloud, k);
        let p = self.law.pk1(dim, &self.elastic, &f);
        let b = &self.reference.correction[k];
        let mut pb = [[T::zero(); 3]; 3];
        for a in 0..dim {
            for c in 0..dim {
                pb[a][c] = (0..dim).fold(T::zero(), |acc, e| acc + p[a][e] * b[e][c]);
            }
        }
        (f, pb)
    }

    /// The pair forces of particle i given `(F_k, P_k B_k)` of it and its neighbours.
    pub fn forces_of<'s, T: Real + 's>(
        &self,
        cloud: &Cloud<T>,
        i: usize,
        state: &impl Fn(usize) -> &'s (Tensor<T>, Tensor<T>),
    ) -> Vec<[T; 3]> {
        let r = &*self.reference;
        let dim = cloud.dim;
        let (fi, pbi) = state(i);
        let vi = r.volume[i];
        let coefficient = 0.5 * self.hourglass * self.elastic.youngs_modulus;
        cloud.links[i]
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let j = l.j as usize;
                let (fj, pbj) = state(j);
                let vv = vi * r.volume[j];
                let g = &r.grad_w[i][k];
                let mut out = [T::zero(); 3];
                for a in 0..dim {
                    out[a] = (0..dim)
                        .fold(T::zero(), |acc, c| acc + (pbi[a][c] + pbj[a][c]) * g[c])
                        * vv;
                }
                if self.hourglass > 0.0 {
                    let x0 = &r.dx[i][k];
                    let (d, dist) = cloud.separation(i, l);
                    let unit = d.map(|c| c / dist);
                    // (F X_ij − x_ij) · x̂_ij for F = F_i and F = F_j.
                    let delta = |f: &Tensor<T>| {
                        (0..dim).fold(T::zero(), |acc, a| {
                            let fx = (0..dim).fold(T::zero(), |s, b| s + f[a][b] * x0[b]);
                            acc + (fx - d[a]) * unit[a]
                        })
                    };
                    let x2: f64 = x0.iter().map(|c| c * c).sum();
                    let s = (delta(fi) + delta(fj)) * (coefficient * vv * r.w[i][k] / x2);
                    for a in 0..dim {
                        out[a] += unit[a] * s;
                    }
                }
                out
            })
            .collect()
    }
}
