//! The right-hand side: density, velocity gradient and acceleration passes over the pairs, from
//! the terms of [`crate::scheme`]. Each pass is a [`PairPass`]: the terms one pair adds to both
//! its particles, summed with each pair evaluated once ([`super::pair_sum::symmetric_sum`]) or,
//! over a full list, gathered per particle ([`gather_sum`]).
//!
//! Optional pair terms (artificial viscosity, artificial stress) are type parameters of the
//! pair loop ([`PairScalar`], [`PairTensor`]): a model that does not name an effect runs the
//! loop instantiated with [`Nothing`], which compiles to no instruction at all, not even a
//! branch. The momentum form is a type parameter too ([`MomentumForm`]).

// Index loops over the tensor components mirror the formulas (∂v_a/∂x_b, T_ab dx_b).
#![allow(clippy::needless_range_loop)]

use std::marker::PhantomData;

use rayon::prelude::*;

use std::sync::Arc;

use super::model::{Model, TotalLagrangianModel};
use super::neighbours::{Neighbour, NeighbourList, PairList};
use super::pair_sum::{PairPass, gather_sum};
use super::particles::{Domain, Particles};
use crate::lattice::Vec3;
use crate::scheme::forces::Link;
use crate::scheme::shape::ShapeError;
use crate::scheme::total_lagrangian::{Reference, contact_force};
use crate::scheme::{ArtificialStress, ArtificialViscosity, DensityDiffusion, Mat3, MomentumForm};

/// `ρ_i = m_i W(0) + Σ_j m_j W(r_ij)`: the pair adds `m_j W_ij` to `i` and `m_i W_ij` to `j`.
#[derive(Clone, Copy, Debug)]
pub struct SummationDensity<'a> {
    /// The particles (their masses).
    pub p: &'a Particles,
    /// `W(0)`.
    pub w0: f64,
}

impl<'a> SummationDensity<'a> {
    /// The summation density of `p` under `model`'s kernel.
    pub fn new(p: &'a Particles, model: &Model) -> Self {
        SummationDensity {
            p,
            w0: model.kernel.w_at(0.0, model.h),
        }
    }
}

impl PairPass for SummationDensity<'_> {
    type Sum = f64;

    #[inline(always)]
    fn own(&self, i: usize) -> f64 {
        self.p.m[i] * self.w0
    }

    #[inline(always)]
    fn pair(&self, i: usize, n: &Neighbour, to_i: &mut f64, to_j: &mut f64) {
        *to_i += self.p.m[n.j as usize] * n.w;
        *to_j += self.p.m[i] * n.w;
    }

    #[inline(always)]
    fn add(&self, to: &mut f64, term: &f64) {
        *to += term;
    }
}

/// [`SummationDensity`] of every particle from a full list (kernel values from
/// [`NeighbourList::build_for`]).
pub fn summation_density(p: &Particles, nl: &NeighbourList, model: &Model) -> Vec<f64> {
    gather_sum(nl, &SummationDensity::new(p, model))
}

/// The velocity-dependent pair sums of one particle, computed together in one pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij` (continuity density).
    pub density_rate: f64,
    /// The SPH velocity gradient `(∇v)_i^{ab} = Σ_j (m_j/ρ_j)(v_j − v_i)^a ∂_b W_ij` (Gray,
    /// Monaghan & Swift 2001, eq. 2.9; exact for linear fields on a lattice up to the discrete
    /// moment `Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij ≈ I`).
    pub grad_v: Mat3,
    /// The XSPH drift correction `ε Σ_j (m_j/ρ̄_ij)(v_j − v_i) W_ij`, `ρ̄_ij = (ρ_i + ρ_j)/2`
    /// (Monaghan 1989, J. Comput. Phys. 82); antisymmetric pair terms weighted by `m_i`, so
    /// `Σ_i m_i` of it vanishes and the centre of mass drifts with the momentum.
    pub xsph: Vec3,
}

/// What a kinematics pass accumulates in dimension `D`: the leading blocks of [`Kinematics`]
/// (56 bytes in 2D against 104, so a chunk's window of sums stays in the L1 cache).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicsSum<const D: usize> {
    /// [`Kinematics::density_rate`].
    pub density_rate: f64,
    /// The `D × D` block of [`Kinematics::grad_v`].
    pub grad_v: [[f64; D]; D],
    /// The first `D` components of [`Kinematics::xsph`].
    pub xsph: [f64; D],
}

impl<const D: usize> Default for KinematicsSum<D> {
    fn default() -> Self {
        KinematicsSum {
            density_rate: 0.0,
            grad_v: [[0.0; D]; D],
            xsph: [0.0; D],
        }
    }
}

impl<const D: usize> KinematicsSum<D> {
    /// The full [`Kinematics`] (zeros past the dimension).
    pub fn full(&self) -> Kinematics {
        let mut k = Kinematics {
            density_rate: self.density_rate,
            ..Kinematics::default()
        };
        for a in 0..D {
            k.grad_v[a][..D].copy_from_slice(&self.grad_v[a]);
            k.xsph[a] = self.xsph[a];
        }
        k
    }
}

/// The [`Kinematics`] sums the const flags name (`RHO` density rate, `GRAD` velocity gradient
/// in dimension `D`, `XSPH` the drift correction with `eps`), in one pass over the pairs; the
/// others stay zero and cost nothing. Seen from `j` the pair has `v_i − v_j = −(v_j − v_i)` and
/// `x_j − x_i = −(x_i − x_j)`, so its density-rate and gradient terms keep their sign (with
/// `m_i`, `V_i`) and its XSPH term changes sign.
#[derive(Clone, Copy, Debug)]
pub struct KinematicsPass<'a, const D: usize, const RHO: bool, const GRAD: bool, const XSPH: bool> {
    /// The particles.
    pub p: &'a Particles,
    /// The volumes `m_j/ρ_j` ([`volumes`]; empty unless `GRAD`).
    pub volume: &'a [f64],
    /// The XSPH ε.
    pub eps: f64,
}

impl<const D: usize, const RHO: bool, const GRAD: bool, const XSPH: bool> PairPass
    for KinematicsPass<'_, D, RHO, GRAD, XSPH>
{
    type Sum = KinematicsSum<D>;

    #[inline(always)]
    fn pair(&self, i: usize, n: &Neighbour, ti: &mut Self::Sum, tj: &mut Self::Sum) {
        let p = self.p;
        let j = n.j as usize;
        let dv: Vec3 = std::array::from_fn(|a| p.v[j][a] - p.v[i][a]);
        if RHO {
            let s: f64 = (0..3).map(|a| dv[a] * n.dx[a]).sum();
            ti.density_rate -= p.m[j] * n.dwr * s;
            tj.density_rate -= p.m[i] * n.dwr * s;
        }
        if GRAD {
            let (si, sj) = (self.volume[j] * n.dwr, self.volume[i] * n.dwr);
            for a in 0..D {
                for b in 0..D {
                    ti.grad_v[a][b] += si * dv[a] * n.dx[b];
                    tj.grad_v[a][b] += sj * dv[a] * n.dx[b];
                }
            }
        }
        if XSPH {
            let f = self.eps / (0.5 * (p.rho[i] + p.rho[j])) * n.w;
            let (fi, fj) = (f * p.m[j], -(f * p.m[i]));
            for a in 0..D {
                ti.xsph[a] += fi * dv[a];
                tj.xsph[a] += fj * dv[a];
            }
        }
    }

    #[inline(always)]
    fn add(&self, to: &mut Self::Sum, t: &Self::Sum) {
        if RHO {
            to.density_rate += t.density_rate;
        }
        if GRAD {
            for a in 0..D {
                for b in 0..D {
                    to.grad_v[a][b] += t.grad_v[a][b];
                }
            }
        }
        if XSPH {
            for a in 0..D {
                to.xsph[a] += t.xsph[a];
            }
        }
    }
}

/// The volumes `m_j/ρ_j` the velocity gradient needs (once per particle rather than once per
/// pair); empty when `GRAD` is off.
pub fn volumes<const GRAD: bool>(p: &Particles) -> Vec<f64> {
    if GRAD {
        p.m.iter().zip(&p.rho).map(|(m, r)| m / r).collect()
    } else {
        Vec::new()
    }
}

/// [`Kinematics::grad_v`] of every particle in dimension `D`, from a full list.
pub fn velocity_gradient<const D: usize>(p: &Particles, nl: &NeighbourList) -> Vec<Mat3> {
    let volume = volumes::<true>(p);
    let pass = KinematicsPass::<D, false, true, false> {
        p,
        volume: &volume,
        eps: 0.0,
    };
    gather_sum(nl, &pass)
        .iter()
        .map(|k| k.full().grad_v)
        .collect()
}

/// [`Kinematics::xsph`] of every particle with ε = `eps`, from a full list.
pub fn xsph_correction(p: &Particles, nl: &NeighbourList, eps: f64) -> Vec<Vec3> {
    let pass = KinematicsPass::<3, false, false, true> {
        p,
        volume: &[],
        eps,
    };
    gather_sum(nl, &pass)
        .iter()
        .map(|k| k.full().xsph)
        .collect()
}

/// A scalar pair term added to the momentum factor (to `F_ij` of a fluid, times the identity
/// for a solid). Symmetric in the pair (`E_ij = E_ji`: Monaghan's `Π_ij` and the artificial
/// stress `f_ij^n (R_i + R_j)` are), so one evaluation serves both particles.
pub trait PairScalar: Sync {
    /// The term for particle `i` and its neighbour `n`.
    fn term(&self, p: &Particles, i: usize, n: &Neighbour) -> f64;
}

/// A tensor pair term added to a solid's momentum tensor, symmetric in the pair like
/// [`PairScalar`].
pub trait PairTensor: Sync {
    /// Adds the term for particle `i` and its neighbour `n` to `t` (the leading `D × D` block).
    fn add<const D: usize>(&self, i: usize, n: &Neighbour, t: &mut Mat3);
}

/// No term: the pair loop instantiated with it carries no code for the effect.
#[derive(Clone, Copy, Debug)]
pub struct Nothing;

impl PairScalar for Nothing {
    #[inline(always)]
    fn term(&self, _: &Particles, _: usize, _: &Neighbour) -> f64 {
        0.0
    }
}

impl PairTensor for Nothing {
    #[inline(always)]
    fn add<const D: usize>(&self, _: usize, _: &Neighbour, _: &mut Mat3) {}
}

/// `−Π_ij` of Monaghan's artificial viscosity ([`ArtificialViscosity`]).
#[derive(Clone, Copy, Debug)]
pub struct Viscous {
    /// α, β.
    pub av: ArtificialViscosity,
    /// Sound speed in Π.
    pub c: f64,
    /// Smoothing length.
    pub h: f64,
}

impl PairScalar for Viscous {
    #[inline(always)]
    fn term(&self, p: &Particles, i: usize, n: &Neighbour) -> f64 {
        let j = n.j as usize;
        let dv = std::array::from_fn(|k| p.v[i][k] - p.v[j][k]);
        let rho_bar = 0.5 * (p.rho[i] + p.rho[j]);
        -self.av.pi(&n.dx, n.r2(), &dv, rho_bar, self.c, self.h)
    }
}

/// `f_ij^n (R_i + R_j)` of the artificial stress on isotropic (fluid) stress.
#[derive(Clone, Copy, Debug)]
pub struct ScalarArtificialStress<'a> {
    /// The parameters.
    pub params: ArtificialStress,
    /// `R_i` of every particle.
    pub r: &'a [f64],
    /// `1/W(Δp)`.
    pub inv_w_dp: f64,
}

impl PairScalar for ScalarArtificialStress<'_> {
    #[inline]
    fn term(&self, _: &Particles, i: usize, n: &Neighbour) -> f64 {
        self.params.pair_factor(n.w, self.inv_w_dp) * (self.r[i] + self.r[n.j as usize])
    }
}

/// `f_ij^n (R_i + R_j)` of the artificial stress on a solid's stress tensor.
#[derive(Clone, Copy, Debug)]
pub struct TensorArtificialStress<'a> {
    /// The parameters.
    pub params: ArtificialStress,
    /// `R_i` of every particle.
    pub r: &'a [Mat3],
    /// `1/W(Δp)`.
    pub inv_w_dp: f64,
}

impl PairTensor for TensorArtificialStress<'_> {
    #[inline]
    fn add<const D: usize>(&self, i: usize, n: &Neighbour, t: &mut Mat3) {
        let f = self.params.pair_factor(n.w, self.inv_w_dp);
        let (ri, rj) = (&self.r[i], &self.r[n.j as usize]);
        for a in 0..D {
            for b in 0..D {
                t[a][b] += f * (ri[a][b] + rj[a][b]);
            }
        }
    }
}

/// Two scalar terms together.
impl<A: PairScalar, B: PairScalar> PairScalar for (A, B) {
    #[inline(always)]
    fn term(&self, p: &Particles, i: usize, n: &Neighbour) -> f64 {
        self.0.term(p, i, n) + self.1.term(p, i, n)
    }
}

/// The fluid acceleration `a_i = Σ_j m_j (F_ij + E_ij) ∇_i W_ij` for the momentum form `F` and
/// the extra scalar terms `E`. Both are symmetric in the pair and `∇_j W_ji = −∇_i W_ij`, so
/// the pair adds `−m_i (F_ij + E_ij) ∇_i W_ij` to `j`: equal and opposite momentum changes.
#[derive(Clone, Copy, Debug)]
pub struct FluidAcceleration<'a, F, E> {
    /// The particles.
    pub p: &'a Particles,
    /// The extra terms.
    pub extra: &'a E,
    /// The momentum form.
    pub form: PhantomData<F>,
}

impl<F: MomentumForm, E: PairScalar> PairPass for FluidAcceleration<'_, F, E> {
    type Sum = Vec3;

    #[inline(always)]
    fn pair(&self, i: usize, n: &Neighbour, ai: &mut Vec3, aj: &mut Vec3) {
        let p = self.p;
        let j = n.j as usize;
        let f =
            F::pair_factor(p.sigma[i], p.rho[i], p.sigma[j], p.rho[j]) + self.extra.term(p, i, n);
        let (si, sj) = (p.m[j] * f * n.dwr, -(p.m[i] * f * n.dwr));
        for c in 0..3 {
            ai[c] += si * n.dx[c];
            aj[c] += sj * n.dx[c];
        }
    }

    #[inline(always)]
    fn add(&self, to: &mut Vec3, t: &Vec3) {
        for c in 0..3 {
            to[c] += t[c];
        }
    }
}

/// The solid acceleration (Gray, Monaghan & Swift 2001, eq. 2.7 with 4.6):
/// `a_i = Σ_j m_j (T_i + T_j + A_ij + E_ij I)·∇_i W_ij` with `T_i = σ_i/ρ_i²` the full stress
/// tensor over ρ², `A_ij` the tensor terms and `E_ij` the scalar terms; the pair adds
/// `−m_i (…)·∇_i W_ij` to `j` (the tensor is symmetric in the pair).
#[derive(Clone, Copy, Debug)]
pub struct SolidAcceleration<'a, const D: usize, E, A> {
    /// The particles.
    pub p: &'a Particles,
    /// `T_i` of every particle.
    pub t: &'a [Mat3],
    /// The scalar terms.
    pub scalar: &'a E,
    /// The tensor terms.
    pub tensor: &'a A,
}

impl<const D: usize, E: PairScalar, A: PairTensor> PairPass for SolidAcceleration<'_, D, E, A> {
    type Sum = Vec3;

    #[inline(always)]
    fn pair(&self, i: usize, n: &Neighbour, ai: &mut Vec3, aj: &mut Vec3) {
        let (p, t) = (self.p, self.t);
        let j = n.j as usize;
        let mut tij = [[0.0; 3]; 3];
        for a in 0..D {
            for b in 0..D {
                tij[a][b] = t[i][a][b] + t[j][a][b];
            }
        }
        self.tensor.add::<D>(i, n, &mut tij);
        let e = self.scalar.term(p, i, n);
        let (si, sj) = (p.m[j] * n.dwr, -(p.m[i] * n.dwr));
        for a in 0..D {
            let row: f64 = (0..D).map(|b| tij[a][b] * n.dx[b]).sum::<f64>() + e * n.dx[a];
            ai[a] += si * row;
            aj[a] += sj * row;
        }
    }

    #[inline(always)]
    fn add(&self, to: &mut Vec3, t: &Vec3) {
        for a in 0..D {
            to[a] += t[a];
        }
    }
}

/// δ-SPH's `D_i` of every particle ([`DensityDiffusion::rates`] at f64, in parallel blocks).
pub fn diffusion_rates(
    p: &Particles,
    nl: &PairList,
    model: &Model,
    dd: DensityDiffusion,
) -> Result<Vec<f64>, ShapeError> {
    const BLOCK: usize = 256;
    let links = super::simulation::links_of(p, &nl.full());
    let cloud = p.cloud(&links);
    let targets: Vec<usize> = (0..p.len()).collect();
    let (kernel, h, c) = (&model.kernel, model.h, model.eos.c);
    let blocks: Vec<Vec<f64>> = targets
        .par_chunks(BLOCK)
        .map(|t| dd.rates(&cloud, &p.rho, kernel, h, c, t))
        .collect::<Result<_, _>>()?;
    Ok(blocks.concat())
}

/// Each particle's grad-h density ([`crate::scheme::grad_h::GradH::solve`] from the model's
/// nominal h, over the current pairs, which cover the support at `H_RANGE h`).
pub fn grad_h_densities(
    p: &Particles,
    pairs: &PairList,
    model: &Model,
    g: crate::scheme::grad_h::GradH,
) -> Result<Vec<f64>, ShapeError> {
    let links = super::simulation::links_of(p, &pairs.full());
    let cloud = p.cloud(&links);
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            g.solve(&model.kernel, &cloud, i, model.h)
                .map(|(rho, _)| rho)
        })
        .collect()
}

/// The accelerations by the generic pair forces of the model's interaction
/// ([`crate::scheme::forces`]), in blocks of particles (total Lagrangian SPH's by
/// [`total_lagrangian_acceleration`]).
pub fn generic_acceleration(
    p: &Particles,
    nl: &PairList,
    model: &Model,
) -> Result<Vec<Vec3>, ShapeError> {
    const BLOCK: usize = 256;
    if let Some(tl) = &model.total_lagrangian {
        return total_lagrangian_acceleration(p, nl, tl);
    }
    let links = super::simulation::links_of(p, &nl.full());
    let cloud = p.cloud(&links);
    let interaction = model.interaction();
    let targets: Vec<usize> = (0..p.len()).collect();
    let blocks: Vec<Vec<Vec3>> = targets
        .par_chunks(BLOCK)
        .map(|t| interaction.accelerations(&cloud, &p.rho, t))
        .collect::<Result<_, _>>()?;
    Ok(blocks.concat())
}

/// The model's total Lagrangian SPH with its reference configuration taken from the particles
/// at t = 0 (positions, volumes `m/ρ_ref` with ρ_ref the equation of state's ρ0, the current
/// neighbour pairs as links) and their box; `None` when there is nothing to set (no total
/// Lagrangian SPH, or its reference already given).
pub fn total_lagrangian_reference(
    p: &Particles,
    pairs: &PairList,
    domain: &Domain,
    model: &Model,
) -> Result<Option<TotalLagrangianModel>, ShapeError> {
    let Some(tl) = model
        .total_lagrangian
        .as_ref()
        .filter(|t| t.reference.is_none())
    else {
        return Ok(None);
    };
    let links = super::simulation::links_of(p, &pairs.full());
    let volume = p.m.iter().map(|m| m / model.eos.rho0).collect();
    let reference = Reference::new(p.dim, p.x.clone(), volume, links, &model.kernel, model.h)?;
    Ok(Some(TotalLagrangianModel {
        reference: Some((Arc::new(reference), domain.clone())),
        ..tl.clone()
    }))
}

/// The reference links with the current image shifts (minimum image in the current box).
pub fn current_links(p: &Particles, reference: &Reference, domain: &Domain) -> Vec<Vec<Link>> {
    reference
        .links
        .par_iter()
        .enumerate()
        .map(|(i, row)| {
            row.iter()
                .map(|l| {
                    let j = l.j as usize;
                    let d = domain.separation(&p.x[i], &p.x[j]);
                    Link {
                        j: l.j,
                        shift: std::array::from_fn(|c| d[c] - (p.x[i][c] - p.x[j][c])),
                    }
                })
                .collect()
        })
        .collect()
}

/// The accelerations of total Lagrangian SPH ([`crate::scheme::total_lagrangian`]): every
/// particle's `(F, P B)` once, then the pair forces, in parallel.
pub fn total_lagrangian_acceleration(
    p: &Particles,
    pairs: &PairList,
    tl: &TotalLagrangianModel,
) -> Result<Vec<Vec3>, ShapeError> {
    let (scheme, domain) = tl.scheme().ok_or_else(|| {
        ShapeError::Unsupported("total Lagrangian SPH has no reference configuration".into())
    })?;
    let links = current_links(p, &scheme.reference, domain);
    let cloud = p.cloud(&links);
    let state: Vec<_> = (0..p.len())
        .into_par_iter()
        .map(|k| scheme.gradient_and_stress(&cloud, k))
        .collect();
    let mut force: Vec<Vec3> = (0..p.len())
        .into_par_iter()
        .map(|i| {
            let f = scheme.forces_of(&cloud, i, &|k| &state[k]);
            let mut a = [0.0; 3];
            for fk in &f {
                for c in 0..3 {
                    a[c] += fk[c];
                }
            }
            a
        })
        .collect();
    let r = &scheme.reference;
    if r.bodies > 1 {
        for i in 0..p.len() {
            for n in pairs.of(i) {
                let j = n.j as usize;
                if r.body[i] == r.body[j] {
                    continue;
                }
                let dist = n.r2().sqrt();
                let f = contact_force(p.dim, &tl.elastic, &n.dx, dist, r.volume[i], r.volume[j]);
                for c in 0..3 {
                    force[i][c] += f[c];
                    force[j][c] -= f[c];
                }
            }
        }
    }
    Ok(force
        .into_iter()
        .zip(&p.m)
        .map(|(f, m)| f.map(|c| c / m))
        .collect())
}

/// The elastic energy `Σ_i V_i Ψ(F_i)` of total Lagrangian SPH (the hourglass penalty's not
/// included; 0 before the reference is set).
pub fn total_lagrangian_energy(p: &Particles, tl: &TotalLagrangianModel) -> f64 {
    let Some((scheme, domain)) = tl.scheme() else {
        return 0.0;
    };
    let links = current_links(p, &scheme.reference, domain);
    let cloud = p.cloud(&links);
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let f = scheme.deformation_gradient(&cloud, i);
            scheme.reference.volume[i] * tl.law.energy_density(p.dim, &tl.elastic, &f)
        })
        .sum()
}
