//! Pair forces of any scheme on any particle set, generic over the scalar ([`Real`]): the one
//! definition that the solver runs at f64 for the shape-function schemes and pair potentials,
//! and that the linearisation (`stability::linearised`) differentiates exactly with dual
//! numbers, for every scheme including SPH.
//!
//! Every particle I gets its pair forces `F_IJ` (one per neighbour link, in the order of the
//! links) and a self force `S_I` (non-zero only for MLS), and `m_I a_I = Σ_J F_IJ + S_I`:
//! - continuum, `sph`: `F_IJ = m_I m_J (Φ_IJ + f_IJ^n (R_I + R_J)) ∇_I W_IJ` with the momentum
//!   form's `Φ_IJ` ([`super::MomentumForm`]) and the optional artificial stress
//!   ([`super::ArtificialStress`]) — the solver's own SPH loop, term by term;
//! - `corrected`: the same with `B_I ∇_I W_IJ` ([`super::mls::gradient_correction`]);
//! - `mls` and `symmetrised-mls`: `F_IJ = A_IJ (σ_I + σ_J)` with the MLS area vectors
//!   ([`super::shape`] derives the forms);
//! - a pair potential: `F_IJ = −V'(r_IJ) (x_I − x_J)/r_IJ` ([`super::potential`]).
//!
//! The continuum schemes take the summation density `ρ_I = m_I W(0) + Σ_J m_J W_IJ`
//! ([`Continuum::densities`]) or the solver's, and the stress of the linear equation of state.

pub use super::cloud::{Cloud, Link};
use super::grad_h::GradH;
use super::mls::{Sample, gradient_correction, mls_gradients};
use super::potential::Potential;
use super::shape::{ShapeError, ShapeScheme};
use super::total_lagrangian::TotalLagrangian;
use super::{ArtificialStress, LinearEos, MomentumForm, MomentumName, Paper, Real, Symmetric};
use crate::kernel::Kernel;
use crate::lattice::Vec3;

/// The forces on one particle.
#[derive(Clone, Debug, PartialEq)]
pub struct Forces<T> {
    /// `F_IJ`, one per link of I, in the links' order.
    pub pairs: Vec<[T; 3]>,
    /// The self force `S_I`.
    pub own: [T; 3],
}

impl<T: Real> Forces<T> {
    /// `Σ_J F_IJ + S_I`.
    pub fn total(&self) -> [T; 3] {
        self.pairs.iter().fold(self.own, |mut acc, f| {
            for a in 0..3 {
                acc[a] += f[a];
            }
            acc
        })
    }
}

/// A continuum discretisation: kernel, equation of state, momentum form, shape-function scheme
/// and optional artificial stress.
#[derive(Clone, Debug)]
pub struct Continuum {
    /// The kernel (of the set's dimension).
    pub kernel: Kernel,
    /// Smoothing length.
    pub h: f64,
    /// The linear equation of state.
    pub eos: LinearEos,
    /// The momentum form of `sph` and `corrected`.
    pub momentum: MomentumName,
    /// The shape-function scheme.
    pub scheme: ShapeScheme,
    /// Monaghan's artificial stress (`sph` and `corrected` only).
    pub artificial_stress: Option<ArtificialStress>,
    /// Per-particle reference states `(ρ_ref, σ_ref)` replacing the equation of state's
    /// uniform `(ρ0, σ0)` (same c): a configuration read from a snapshot, each particle with
    /// its own stress, linearised as `σ_i = σ_ref,i − c²(ρ_i − ρ_ref,i)`.
    pub reference: Option<std::sync::Arc<[(f64, f64)]>>,
    /// Variable smoothing lengths with grad-h terms ([`super::grad_h`]; scheme sph with the
    /// symmetric momentum form, no artificial stress): `h` is then the nominal smoothing
    /// length about which each particle's is solved, and the links must cover the support at
    /// [`super::grad_h::H_RANGE`]` h`.
    pub grad_h: Option<GradH>,
}

/// What the particles interact by.
#[derive(Clone, Debug)]
pub enum Interaction {
    /// A continuum stress through kernels or shape functions.
    Continuum(Box<Continuum>),
    /// A pair potential.
    Potential(Potential),
    /// Total Lagrangian SPH of an elastic solid: the cloud's links are its reference links
    /// (with the current image shifts); densities are not used.
    TotalLagrangian(Box<TotalLagrangian>),
}

impl Interaction {
    /// How far the acceleration of a particle depends on the positions of others, in
    /// interaction ranges (neighbour links): [`ShapeScheme::reach`] for a continuum, one for a
    /// potential.
    pub fn reach(&self) -> usize {
        match self {
            Interaction::Continuum(c) => c.scheme.reach(),
            Interaction::Potential(_) => 1,
            Interaction::TotalLagrangian(_) => ShapeScheme::TotalLagrangian.reach(),
        }
    }

    /// The forces on each of `targets`. A continuum needs the densities `rho` of every
    /// particle (e.g. [`Continuum::densities`]); a potential ignores them.
    pub fn forces<T: Real>(
        &self,
        cloud: &Cloud<T>,
        rho: &[T],
        targets: &[usize],
    ) -> Result<Vec<Forces<T>>, ShapeError> {
        match self {
            Interaction::Continuum(c) => c.forces(cloud, rho, targets),
            Interaction::Potential(p) => Ok(targets
                .iter()
                .map(|&i| potential_forces(p, cloud, i))
                .collect()),
            Interaction::TotalLagrangian(tl) => {
                tl.check_links(cloud, targets)?;
                Ok(tl
                    .pair_forces(cloud, targets)
                    .into_iter()
                    .map(|pairs| Forces {
                        pairs,
                        own: [T::zero(); 3],
                    })
                    .collect())
            }
        }
    }

    /// The accelerations `a_I = (Σ_J F_IJ + S_I)/m_I` of `targets`.
    pub fn accelerations<T: Real>(
        &self,
        cloud: &Cloud<T>,
        rho: &[T],
        targets: &[usize],
    ) -> Result<Vec<[T; 3]>, ShapeError> {
        Ok(self
            .forces(cloud, rho, targets)?
            .iter()
            .zip(targets)
            .map(|(f, &i)| f.total().map(|c| c * (1.0 / cloud.m[i])))
            .collect())
    }
}

fn potential_forces<T: Real>(p: &Potential, cloud: &Cloud<T>, i: usize) -> Forces<T> {
    let pairs = cloud.links[i]
        .iter()
        .map(|l| {
            let (d, r) = cloud.separation(i, l);
            let s = -p.dv(r) / r;
            d.map(|c| c * s)
        })
        .collect();
    Forces {
        pairs,
        own: [T::zero(); 3],
    }
}

/// Kernel value and gradient `∇_i W_ij` of a link, from its separation.
#[inline]
fn kernel_pair<T: Real>(kernel: &Kernel, h: f64, d: &[T; 3], r: T) -> (T, [T; 3]) {
    let (w, dw) = kernel.w_dw_real(r, h);
    let s = dw / r;
    (w, d.map(|c| c * s))
}

impl Continuum {
    /// The summation density of every particle, `ρ_I = m_I W(0) + Σ_J m_J W(r_IJ)` (with
    /// grad-h, at each particle's own smoothing length, [`GradH::solve`]).
    pub fn densities<T: Real>(&self, cloud: &Cloud<T>) -> Result<Vec<T>, ShapeError> {
        (0..cloud.len())
            .map(|i| self.density_of(cloud, i))
            .collect()
    }

    /// The summation density of particle i.
    pub fn density_of<T: Real>(&self, cloud: &Cloud<T>, i: usize) -> Result<T, ShapeError> {
        if let Some(g) = &self.grad_h {
            return Ok(g.solve(&self.kernel, cloud, i, self.h)?.0);
        }
        let w0 = self.kernel.w_at(0.0, self.h);
        Ok(cloud.links[i]
            .iter()
            .fold(T::from(cloud.m[i] * w0), |acc, l| {
                let (_, r) = cloud.separation(i, l);
                acc + self.kernel.w_dw_real(r, self.h).0 * cloud.m[l.j as usize]
            }))
    }

    /// The MLS samples about particle i: itself first, then its links.
    fn samples<T: Real>(&self, cloud: &Cloud<T>, rho: &[T], i: usize) -> Vec<Sample<T>> {
        let own = Sample {
            offset: [T::zero(); 3],
            volume: rho[i].recip() * cloud.m[i],
            w: T::from(self.kernel.w_at(0.0, self.h)),
            grad_w: [T::zero(); 3],
        };
        std::iter::once(own)
            .chain(cloud.links[i].iter().map(|l| {
                let (d, r) = cloud.separation(i, l);
                let (w, grad_w) = kernel_pair(&self.kernel, self.h, &d, r);
                let j = l.j as usize;
                Sample {
                    offset: d.map(|c| -c),
                    volume: rho[j].recip() * cloud.m[j],
                    w,
                    grad_w,
                }
            }))
            .collect()
    }

    /// The MLS area vectors of particle i, `Â_IJ = V_I ∇φ_J(x_I)`: self first, then links.
    fn mls_area<T: Real>(
        &self,
        cloud: &Cloud<T>,
        rho: &[T],
        i: usize,
    ) -> Result<Vec<[T; 3]>, ShapeError> {
        let samples = self.samples(cloud, rho, i);
        let vi = samples[0].volume;
        Ok(mls_gradients(cloud.dim, self.h, &samples, i)?
            .into_iter()
            .map(|g| g.map(|c| c * vi))
            .collect())
    }

    /// The forces on each of `targets` given every particle's density.
    pub fn forces<T: Real>(
        &self,
        cloud: &Cloud<T>,
        rho: &[T],
        targets: &[usize],
    ) -> Result<Vec<Forces<T>>, ShapeError> {
        if self.artificial_stress.is_some()
            && matches!(self.scheme, ShapeScheme::Mls | ShapeScheme::SymmetrisedMls)
        {
            return Err(ShapeError::Unsupported(format!(
                "artificial stress applies to the sph and corrected schemes, not {} (which \
                 is not unstable in tension or needs no fix)",
                self.scheme
            )));
        }
        let sigma: Vec<T> = match &self.reference {
            None => rho.iter().map(|&r| self.eos.stress(r)).collect(),
            Some(refs) => rho
                .iter()
                .zip(refs.iter())
                .map(|(&r, &(rho0, sigma0))| {
                    LinearEos {
                        rho0,
                        sigma0,
                        ..self.eos
                    }
                    .stress(r)
                })
                .collect(),
        };
        if let Some(g) = &self.grad_h {
            if self.scheme != ShapeScheme::Sph
                || self.momentum != MomentumName::Symmetric
                || self.artificial_stress.is_some()
            {
                return Err(ShapeError::Unsupported(format!(
                    "grad-h runs scheme sph with the symmetric momentum form and no artificial \
                     stress (got scheme {}, momentum {:?}{})",
                    self.scheme,
                    self.momentum,
                    if self.artificial_stress.is_some() {
                        ", artificial stress"
                    } else {
                        ""
                    }
                )));
            }
            return Ok(g
                .pair_forces(&self.kernel, cloud, rho, &sigma, targets)
                .into_iter()
                .map(|pairs| Forces {
                    pairs,
                    own: [T::zero(); 3],
                })
                .collect());
        }
        match self.scheme {
            ShapeScheme::Sph | ShapeScheme::Corrected => targets
                .iter()
                .map(|&i| match self.momentum {
                    MomentumName::Symmetric => {
                        self.kernel_forces::<T, Symmetric>(cloud, rho, &sigma, i)
                    }
                    MomentumName::Paper => self.kernel_forces::<T, Paper>(cloud, rho, &sigma, i),
                })
                .collect(),
            ShapeScheme::Mls => targets
                .iter()
                .map(|&i| {
                    let area = self.mls_area(cloud, rho, i)?;
                    let pairs = cloud.links[i]
                        .iter()
                        .zip(&area[1..])
                        .map(|(l, a)| {
                            let s = sigma[i] + sigma[l.j as usize];
                            a.map(|c| c * s)
                        })
                        .collect();
                    let own = area[0].map(|c| c * sigma[i] * 2.0);
                    Ok(Forces { pairs, own })
                })
                .collect(),
            ShapeScheme::SymmetrisedMls => self.symmetrised_forces(cloud, rho, &sigma, targets),
            ShapeScheme::TotalLagrangian => Err(ShapeError::Unsupported(
                "scheme total-lagrangian runs an elastic solid from its reference configuration \
                 (Interaction::TotalLagrangian), not a fluid's stress"
                    .into(),
            )),
        }
    }

    fn kernel_forces<T: Real, F: MomentumForm>(
        &self,
        cloud: &Cloud<T>,
        rho: &[T],
        sigma: &[T],
        i: usize,
    ) -> Result<Forces<T>, ShapeError> {
        let correction = match self.scheme {
            ShapeScheme::Corrected => Some(gradient_correction(
                cloud.dim,
                &self.samples(cloud, rho, i)[1..],
                i,
            )?),
            _ => None,
        };
        let art = self.artificial_stress.map(|params| {
            let inv_w_dp = params.inv_w_dp(&self.kernel, self.h);
            (params, inv_w_dp)
        });
        let r_of = |k: usize| match art {
            Some((params, _)) => params.isotropic(sigma[k], rho[k]),
            None => T::zero(),
        };
        let ri = r_of(i);
        let pairs = cloud.links[i]
            .iter()
            .map(|l| {
                let j = l.j as usize;
                let (d, r) = cloud.separation(i, l);
                let (w, mut g) = kernel_pair(&self.kernel, self.h, &d, r);
                if let Some(b) = &correction {
                    let mut bg = [T::zero(); 3];
                    for a in 0..cloud.dim {
                        for c in 0..cloud.dim {
                            bg[a] += b[a][c] * g[c];
                        }
                    }
                    g = bg;
                }
                let mut f = F::pair_factor(sigma[i], rho[i], sigma[j], rho[j]);
                if let Some((params, inv_w_dp)) = art {
                    f += params.pair_factor(w, inv_w_dp) * (ri + r_of(j));
                }
                let s = f * (cloud.m[i] * cloud.m[j]);
                g.map(|c| c * s)
            })
            .collect();
        Ok(Forces {
            pairs,
            own: [T::zero(); 3],
        })
    }

    /// `F_IJ = (Â_IJ − Â_JI)/2 (σ_I + σ_J)`, with `Â_JI` from J's own area vectors.
    fn symmetrised_forces<T: Real>(
        &self,
        cloud: &Cloud<T>,
        rho: &[T],
        sigma: &[T],
        targets: &[usize],
    ) -> Result<Vec<Forces<T>>, ShapeError> {
        let mut area: Vec<Option<Vec<[T; 3]>>> = vec![None; cloud.len()];
        for &i in targets {
            for k in std::iter::once(i).chain(cloud.links[i].iter().map(|l| l.j as usize)) {
                if area[k].is_none() {
                    area[k] = Some(self.mls_area(cloud, rho, k)?);
                }
            }
        }
        let row = |k: usize| area[k].as_deref().unwrap_or_default();
        Ok(targets
            .iter()
            .map(|&i| {
                let pairs = cloud.links[i]
                    .iter()
                    .zip(&row(i)[1..])
                    .map(|(l, a_ij)| {
                        let j = l.j as usize;
                        let a_ji = reverse_link(cloud, j, i, &l.shift)
                            .map(|back| row(j)[1 + back])
                            .unwrap_or([T::zero(); 3]);
                        let s = (sigma[i] + sigma[j]) * 0.5;
                        std::array::from_fn(|a| (a_ij[a] - a_ji[a]) * s)
                    })
                    .collect();
                Forces {
                    pairs,
                    own: [T::zero(); 3],
                }
            })
            .collect())
    }
}

/// The index in j's links of the link back to i (the image with the opposite shift).
pub fn reverse_link<T>(cloud: &Cloud<T>, j: usize, i: usize, shift: &Vec3) -> Option<usize> {
    cloud.links[j]
        .iter()
        .enumerate()
        .filter(|(_, l)| l.j as usize == i)
        .min_by(|(_, a), (_, b)| {
            let da: f64 = (0..3).map(|c| (a.shift[c] + shift[c]).abs()).sum();
            let db: f64 = (0..3).map(|c| (b.shift[c] + shift[c]).abs()).sum();
            da.total_cmp(&db)
        })
        .map(|(k, _)| k)
}
