//! The leapfrog (kick-drift-kick) step of a fluid or an elastic solid, and the conserved
//! quantities it is checked by.
//!
//! Per step: half kick `v += ½Δt a`; the rates of the integrated fields at the start of the
//! drift, `(x_n, v½)`; drift `x += Δt (v½ + XSPH)`; new neighbours; the rates again at
//! `(x_{n+1}, v½)` from the Euler-predicted fields; the fields advanced by the trapezoid of the
//! two rates (Heun, second order like the drift); forces; half kick. Integrated fields are the
//! continuity density and a solid's deviatoric stress; summation density is recomputed.

use rayon::prelude::*;

use super::model::{COINCIDENT, EffectCounts, Model, NonFinite, StepError};
use super::neighbours::{NeighbourList, PairList, VerletList};
use super::pair_sum::symmetric_sum;
use super::particles::{Domain, Particles};
use super::rhs::{
    FluidAcceleration, Kinematics, KinematicsPass, Nothing, PairScalar, PairTensor,
    ScalarArtificialStress, SolidAcceleration, SummationDensity, TensorArtificialStress, Viscous,
    diffusion_rates, generic_acceleration, grad_h_densities, summation_density,
    total_lagrangian_energy, total_lagrangian_reference, volumes,
};
use crate::integrator::IntegratorName;
use crate::lattice::Vec3;
use crate::scheme::forces::Link;
use crate::scheme::shape::ShapeError;
use crate::scheme::{DensityForm, Mat3, MomentumForm, MomentumName, Paper, Symmetric};

/// The acceleration of every particle under the model (momentum form, material, and the
/// artificial viscosity, artificial stress and body force when the model names them); `counts`
/// records which of them ran.
pub fn acceleration(
    p: &Particles,
    nl: &PairList,
    model: &Model,
    counts: &mut EffectCounts,
) -> Result<Vec<Vec3>, ShapeError> {
    counts.momentum += 1;
    if model.generic_forces() {
        counts.artificial_stress += u64::from(model.artificial_stress.is_some());
        let mut a = generic_acceleration(p, nl, model)?;
        add_body_force(&mut a, model, counts);
        return Ok(a);
    }
    let visc = model.viscosity.map(|av| Viscous {
        av,
        c: model.sound_speed(),
        h: model.h,
    });
    counts.artificial_viscosity += u64::from(visc.is_some());
    counts.artificial_stress += u64::from(model.artificial_stress.is_some());
    let mut a = match (model.elastic.is_some(), model.momentum) {
        (false, MomentumName::Symmetric) => fluid_with::<Symmetric>(p, nl, model, visc),
        (false, MomentumName::Paper) => fluid_with::<Paper>(p, nl, model, visc),
        (true, MomentumName::Symmetric | MomentumName::Paper) => match p.dim {
            1 => solid_with::<1>(p, nl, model, visc),
            2 => solid_with::<2>(p, nl, model, visc),
            _ => solid_with::<3>(p, nl, model, visc),
        },
    };
    add_body_force(&mut a, model, counts);
    Ok(a)
}

fn add_body_force(a: &mut [Vec3], model: &Model, counts: &mut EffectCounts) {
    if let Some(g) = model.body_force {
        counts.body_force += 1;
        for ai in a {
            for c in 0..3 {
                ai[c] += g[c];
            }
        }
    }
}

/// The neighbour list as links of the generic pair forces (the image shift recovered from
/// the minimum-image separation).
pub fn links_of(p: &Particles, nl: &NeighbourList) -> Vec<Vec<Link>> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            nl.of(i)
                .iter()
                .map(|n| {
                    let j = n.j as usize;
                    Link {
                        j: n.j,
                        shift: std::array::from_fn(|c| n.dx[c] - (p.x[i][c] - p.x[j][c])),
                    }
                })
                .collect()
        })
        .collect()
}

/// The accelerations from [`crate::scheme::forces`] at f64, in parallel blocks of particles.
fn fluid_with<F: MomentumForm>(
    p: &Particles,
    nl: &PairList,
    model: &Model,
    visc: Option<Viscous>,
) -> Vec<Vec3> {
    fn go<F: MomentumForm, E: PairScalar>(p: &Particles, nl: &PairList, extra: &E) -> Vec<Vec3> {
        let form = std::marker::PhantomData::<F>;
        symmetric_sum(nl, &FluidAcceleration { p, extra, form })
    }
    let Some(params) = model.artificial_stress else {
        return match visc {
            None => go::<F, _>(p, nl, &Nothing),
            Some(v) => go::<F, _>(p, nl, &v),
        };
    };
    let r: Vec<f64> = p
        .sigma
        .par_iter()
        .zip(&p.rho)
        .map(|(&s, &rho)| params.isotropic(s, rho))
        .collect();
    let art = ScalarArtificialStress {
        params,
        r: &r,
        inv_w_dp: params.inv_w_dp(&model.kernel, model.h),
    };
    match visc {
        None => go::<F, _>(p, nl, &art),
        Some(v) => go::<F, _>(p, nl, &(v, art)),
    }
}

/// The full stress tensor `σ_iso I + S` of particle `i`.
fn full_stress(p: &Particles, i: usize) -> Mat3 {
    let mut s = p.dev[i];
    for (a, row) in s.iter_mut().enumerate() {
        row[a] += p.sigma[i];
    }
    s
}

fn solid_with<const D: usize>(
    p: &Particles,
    nl: &PairList,
    model: &Model,
    visc: Option<Viscous>,
) -> Vec<Vec3> {
    let t: Vec<Mat3> = (0..p.len())
        .into_par_iter()
        .map(|i| {
            let inv = 1.0 / (p.rho[i] * p.rho[i]);
            full_stress(p, i).map(|row| row.map(|x| x * inv))
        })
        .collect();
    fn go<const D: usize, A: PairTensor>(
        p: &Particles,
        nl: &PairList,
        t: &[Mat3],
        visc: Option<Viscous>,
        tensor: &A,
    ) -> Vec<Vec3> {
        match visc {
            None => symmetric_sum(
                nl,
                &SolidAcceleration::<D, _, _> {
                    p,
                    t,
                    scalar: &Nothing,
                    tensor,
                },
            ),
            Some(v) => symmetric_sum(
                nl,
                &SolidAcceleration::<D, _, _> {
                    p,
                    t,
                    scalar: &v,
                    tensor,
                },
            ),
        }
    }
    match model.artificial_stress {
        None => go::<D, _>(p, nl, &t, visc, &Nothing),
        Some(params) => {
            let r: Vec<Mat3> = (0..p.len())
                .into_par_iter()
                .map(|i| params.tensor(D, &full_stress(p, i), p.rho[i]))
                .collect();
            let art = TensorArtificialStress {
                params,
                r: &r,
                inv_w_dp: params.inv_w_dp(&model.kernel, model.h),
            };
            go::<D, _>(p, nl, &t, visc, &art)
        }
    }
}

/// Rates of the integrated fields, and the XSPH correction of the drift.
pub(super) struct Rates {
    pub(super) density: Option<Vec<f64>>,
    pub(super) deviatoric: Option<Vec<Mat3>>,
    pub(super) xsph: Option<Vec<Vec3>>,
}

/// Starts the integrated fields consistent with displaced positions (a seeded mode): a
/// continuity density at the summation density of the positions, a 1D bar's stress at
/// `S = −(E/ρ0)(ρ − ρ0)` (the strain of the displacements, `δρ/ρ0 = −ε`). Then the run starts
/// on the same linear state as the summation form; a uniform start would add a non-growing
/// offset of the seeded amplitude's size to the mode (about 1 % on a fitted growth rate). Summation-density
/// fluids and 2D/3D solids are left as they are.
pub fn seed_integrated_fields(p: &mut Particles, domain: &Domain, model: &Model) {
    let continuity = model.density == DensityForm::Continuity;
    let bar = model.elastic.filter(|_| p.dim == 1);
    if !continuity && bar.is_none() {
        return;
    }
    let nl = NeighbourList::build_for(p, domain, &model.kernel, model.h);
    let summed = summation_density(p, &nl, model);
    if let Some(e) = bar {
        let rho0 = model.eos.rho0;
        p.dev = summed
            .iter()
            .map(|r| {
                let mut s = [[0.0; 3]; 3];
                s[0][0] = -e.youngs_modulus / rho0 * (r - rho0);
                s
            })
            .collect();
    }
    if continuity {
        p.rho = summed;
    }
}

/// Where a kinematics pass runs: over the current pairs, or fused with the neighbour update.
struct KinematicsInput<'a> {
    p: &'a Particles,
    domain: &'a Domain,
    model: &'a Model,
    volume: &'a [f64],
    eps: f64,
    fused: bool,
}

/// A monomorphised kinematics pass: the pair loop of one combination of sums.
type KinematicsSum = fn(&mut VerletList, &KinematicsInput) -> Vec<Kinematics>;

/// The [`KinematicsPass`] of the named sums (the choice is made once per pass, the pair loop
/// carries no branch for the sums left out).
fn kinematics_for(dim: usize, rho: bool, grad: bool, xsph: bool) -> KinematicsSum {
    fn run<const D: usize, const R: bool, const G: bool, const X: bool>(
        verlet: &mut VerletList,
        input: &KinematicsInput,
    ) -> Vec<Kinematics> {
        let pass = KinematicsPass::<D, R, G, X> {
            p: input.p,
            volume: input.volume,
            eps: input.eps,
        };
        let sums = if input.fused {
            let (kernel, h) = (&input.model.kernel, input.model.search_h());
            verlet.update_with(input.p, input.domain, kernel, h, &pass)
        } else {
            symmetric_sum(verlet.list(), &pass)
        };
        sums.par_iter().map(|k| k.full()).collect()
    }
    fn by_dim<const R: bool, const G: bool, const X: bool>(dim: usize) -> KinematicsSum {
        match dim {
            1 => run::<1, R, G, X>,
            2 => run::<2, R, G, X>,
            _ => run::<3, R, G, X>,
        }
    }
    match (rho, grad, xsph) {
        (false, false, false) => by_dim::<false, false, false>(dim),
        (true, false, false) => by_dim::<true, false, false>(dim),
        (false, true, false) => by_dim::<false, true, false>(dim),
        (true, true, false) => by_dim::<true, true, false>(dim),
        (false, false, true) => by_dim::<false, false, true>(dim),
        (true, false, true) => by_dim::<true, false, true>(dim),
        (false, true, true) => by_dim::<false, true, true>(dim),
        (true, true, true) => by_dim::<true, true, true>(dim),
    }
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The particles.
    pub particles: Particles,
    /// The box.
    pub domain: Domain,
    /// The discretisation.
    pub model: Model,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// How often each effect ran.
    pub counts: EffectCounts,
    pub(super) accel: Vec<Vec3>,
    pub(super) verlet: VerletList,
}

/// The evolving state of a [`Simulation`] ([`Simulation::state`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimState {
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Effect counters.
    pub counts: EffectCounts,
    /// The particles.
    pub particles: Particles,
    /// The accelerations at the current state (the next half-kick's).
    pub accel: Vec<Vec3>,
    /// The neighbour candidates.
    pub verlet: super::neighbours::VerletState,
}

impl Simulation {
    /// Starts a simulation: neighbours, density (summation: from positions; continuity: the
    /// particles' given density), stress and acceleration at t = 0. A solid's deviatoric stress
    /// starts from the particles' `dev` (zero if left empty).
    pub fn new(mut particles: Particles, domain: Domain, model: Model) -> Result<Self, StepError> {
        model
            .check_scheme()
            .map_err(|source| StepError::Shape { step: 0, source })?;
        if model.elastic.is_some() && particles.dev.len() != particles.len() {
            particles.dev = vec![[[0.0; 3]; 3]; particles.len()];
        }
        let mut sim = Simulation {
            particles,
            domain,
            model,
            time: 0.0,
            step: 0,
            counts: EffectCounts::default(),
            accel: Vec::new(),
            verlet: VerletList::default(),
        };
        sim.verlet = VerletList::new(
            &sim.particles,
            &sim.domain,
            &sim.model.kernel,
            sim.model.search_h(),
        );
        if sim.model.density == DensityForm::Summation {
            sim.sum_density()?;
        }
        sim.check_separation()?;
        let (p, pairs) = (&sim.particles, sim.verlet.list());
        if let Some(tl) = total_lagrangian_reference(p, pairs, &sim.domain, &sim.model)
            .map_err(|source| StepError::Shape { step: 0, source })?
        {
            sim.model.total_lagrangian = Some(tl);
        }
        sim.update_forces()?;
        sim.check()?;
        Ok(sim)
    }

    /// Refuses particles closer than [`COINCIDENT`] h ([`StepError::Coincident`]), from the
    /// current neighbour list.
    pub fn check_separation(&self) -> Result<(), StepError> {
        match self.pairs().min_distance() {
            Some((r, i, j)) if r < COINCIDENT * self.model.h => Err(StepError::Coincident {
                step: self.step,
                i: i.min(j),
                j: i.max(j),
                distance: r / self.model.h,
            }),
            _ => Ok(()),
        }
    }

    /// Everything that evolves from step to step (the model and the box come from the scene):
    /// a checkpoint.
    pub fn state(&self) -> SimState {
        SimState {
            time: self.time,
            step: self.step,
            counts: self.counts,
            particles: self.particles.clone(),
            accel: self.accel.clone(),
            verlet: self.verlet.state(),
        }
    }

    /// Continues from a checkpoint's `state` with this simulation's model and box (those of the
    /// same scene): the next step is the one the checkpointed run would have taken, bit for bit.
    /// Refuses a state whose particle count or dimension differs, whose per-particle fields
    /// are not all of one length, or whose neighbour candidates cannot be its particles'.
    pub fn restore(&mut self, state: SimState) -> Result<(), String> {
        let n = state.particles.len();
        if state.particles.dim != self.particles.dim || n != self.particles.len() {
            return Err(format!(
                "the checkpoint has {n} particles in {}D, the scene {} in {}D",
                state.particles.dim,
                self.particles.len(),
                self.particles.dim
            ));
        }
        let q = &state.particles;
        let lengths = [
            ("v", q.v.len(), n),
            ("m", q.m.len(), n),
            ("rho", q.rho.len(), n),
            ("sigma", q.sigma.len(), n),
            ("dev", q.dev.len(), self.particles.dev.len()),
            ("accel", state.accel.len(), n),
        ];
        if let Some((key, len, want)) = lengths.iter().find(|(_, len, want)| len != want) {
            return Err(format!(
                "the checkpoint's `{key}` has {len} entries, not {want}"
            ));
        }
        state
            .verlet
            .check(n)
            .map_err(|e| format!("the checkpoint is inconsistent: {e}"))?;
        self.time = state.time;
        self.step = state.step;
        self.counts = state.counts;
        self.particles = state.particles;
        self.accel = state.accel;
        self.verlet = VerletList::restore(
            state.verlet,
            &self.particles,
            &self.domain,
            &self.model.kernel,
            self.model.search_h(),
        );
        Ok(())
    }

    fn sum_density(&mut self) -> Result<(), StepError> {
        self.counts.summation_density += 1;
        let pass = SummationDensity::new(&self.particles, &self.model);
        self.particles.rho = symmetric_sum(self.verlet.list(), &pass);
        self.solve_grad_h()
    }

    /// With grad-h, replaces the fixed-h summation density by each particle's own
    /// ([`super::rhs::grad_h_densities`]); nothing otherwise.
    pub(super) fn solve_grad_h(&mut self) -> Result<(), StepError> {
        if let Some(g) = self.model.grad_h {
            let (p, pairs) = (&self.particles, self.verlet.list());
            self.particles.rho =
                grad_h_densities(p, pairs, &self.model, g).map_err(|source| StepError::Shape {
                    step: self.step,
                    source,
                })?;
        }
        Ok(())
    }

    pub(super) fn update_forces(&mut self) -> Result<(), StepError> {
        let eos = self.model.eos;
        let p = &mut self.particles;
        p.sigma
            .par_iter_mut()
            .zip(&p.rho)
            .for_each(|(s, &r)| *s = eos.stress(r));
        self.accel = acceleration(
            &self.particles,
            self.verlet.list(),
            &self.model,
            &mut self.counts,
        )
        .map_err(|source| StepError::Shape {
            step: self.step,
            source,
        })?;
        Ok(())
    }

    /// The rates of the integrated fields (and, with `xsph`, the XSPH correction), from one
    /// kinematics pass over the pairs that computes only what the model names. With `fused`,
    /// the pass is the neighbour search's own (each row visited as it is filtered).
    pub(super) fn rates(&mut self, xsph: bool, fused: bool) -> Result<Rates, StepError> {
        let rho = self.model.density == DensityForm::Continuity;
        let grad = self.model.elastic.is_some();
        let eps = self.model.xsph.filter(|_| xsph);
        self.counts.continuity_density += u64::from(rho);
        self.counts.velocity_gradient += u64::from(grad);
        self.counts.xsph += u64::from(eps.is_some());
        let p = &self.particles;
        let sum = kinematics_for(p.dim, rho, grad, eps.is_some());
        let volume = if grad { volumes::<true>(p) } else { Vec::new() };
        let input = KinematicsInput {
            p,
            domain: &self.domain,
            model: &self.model,
            volume: &volume,
            eps: eps.unwrap_or(0.0),
            fused,
        };
        let k = sum(&mut self.verlet, &input);
        let mut density: Option<Vec<f64>> =
            rho.then(|| k.par_iter().map(|k| k.density_rate).collect());
        if let (Some(rate), Some(dd)) = (&mut density, self.model.density_diffusion) {
            self.counts.density_diffusion += 1;
            let d = diffusion_rates(p, self.verlet.list(), &self.model, dd).map_err(|source| {
                StepError::Shape {
                    step: self.step,
                    source,
                }
            })?;
            for (r, d) in rate.iter_mut().zip(d) {
                *r += d;
            }
        }
        Ok(Rates {
            density,
            deviatoric: self.model.elastic.map(|el| {
                k.par_iter()
                    .zip(&p.dev)
                    .map(|(k, s)| el.stress_rate(p.dim, &k.grad_v, s))
                    .collect()
            }),
            xsph: eps.map(|_| k.par_iter().map(|k| k.xsph).collect()),
        })
    }

    /// The transport velocity's drift correction `(Δt/2) â` of every particle (`half` = Δt/2),
    /// from [`crate::scheme::TransportVelocity::acceleration`] over the current pairs.
    fn transport_correction(&mut self, half: f64) -> Option<Vec<Vec3>> {
        const BLOCK: usize = 256;
        let tv = self.model.transport_velocity?;
        self.counts.transport_velocity += 1;
        let p = &self.particles;
        let links = links_of(p, &self.verlet.list().full());
        let cloud = p.cloud(&links);
        let targets: Vec<usize> = (0..p.len()).collect();
        let (kernel, h) = (&self.model.kernel, self.model.h);
        let a: Vec<Vec3> = targets
            .par_chunks(BLOCK)
            .flat_map(|t| tv.acceleration(&cloud, &p.rho, kernel, h, t))
            .collect();
        Some(a.into_iter().map(|a| a.map(|c| c * half)).collect())
    }

    /// The current pairs (each once).
    pub fn pairs(&self) -> &PairList {
        self.verlet.list()
    }

    /// The current neighbour list, every pair in the rows of both its particles (built from
    /// [`Self::pairs`]).
    pub fn neighbours(&self) -> NeighbourList {
        self.verlet.list().full()
    }

    /// The Verlet list (skin, rebuild count).
    pub fn verlet(&self) -> &VerletList {
        &self.verlet
    }

    /// The current accelerations.
    pub fn accelerations(&self) -> &[Vec3] {
        &self.accel
    }

    /// One step of size `dt` of the model's integrator: kick-drift-kick by the fused passes
    /// below (the module docs), any other by [`crate::integrator::step`]
    /// ([`super::stepper`]).
    pub fn step(&mut self, dt: f64) -> Result<(), StepError> {
        match self.model.integrator {
            IntegratorName::KickDriftKick => self.kick_drift_kick(dt),
            other => super::stepper::step(self, other, dt),
        }
    }

    /// One kick-drift-kick step of size `dt`, fusing the density and the rates with the
    /// neighbour search. [`super::stepper`] with kick-drift-kick takes the same step by the
    /// generic definition (equal to round-off without artificial viscosity, whose forces
    /// this step takes at the half-step velocities; tests/it/solver_integrators.rs).
    pub fn kick_drift_kick(&mut self, dt: f64) -> Result<(), StepError> {
        let half = 0.5 * dt;
        kick(&mut self.particles.v, &self.accel, half);
        let start = self.rates(true, false)?;
        let transport = self.transport_correction(half);
        let correction = match (&start.xsph, transport) {
            (Some(x), Some(mut t)) => {
                for (t, x) in t.iter_mut().zip(x) {
                    for c in 0..3 {
                        t[c] += x[c];
                    }
                }
                Some(t)
            }
            (Some(x), None) => Some(x.clone()),
            (None, t) => t,
        };
        let correction = &correction;
        let p = &mut self.particles;
        let domain = &self.domain;
        p.x.par_iter_mut()
            .zip(&p.v)
            .enumerate()
            .for_each(|(i, (x, v))| {
                for c in 0..3 {
                    x[c] += dt * v[c];
                }
                if let Some(corr) = correction {
                    for c in 0..3 {
                        x[c] += dt * corr[i][c];
                    }
                }
                domain.wrap(x);
            });
        let integrated = start.density.is_some() || start.deviatoric.is_some();
        let summation = self.model.density == DensityForm::Summation;
        // The first pass at the new positions is fused with the neighbour search: the summed
        // density, or else (continuity density is always integrated) the end-of-drift rates.
        if summation {
            self.counts.summation_density += 1;
            let pass = SummationDensity::new(&self.particles, &self.model);
            let (kernel, h) = (&self.model.kernel, self.model.search_h());
            let rho = self
                .verlet
                .update_with(&self.particles, &self.domain, kernel, h, &pass);
            self.particles.rho = rho;
            self.solve_grad_h()?;
        }
        if integrated {
            // Euler predictor to the end of the drift, the rates there, then the trapezoid.
            let (rho_n, dev_n) = (self.particles.rho.clone(), self.particles.dev.clone());
            let p = &mut self.particles;
            if let Some(r) = &start.density {
                p.rho.par_iter_mut().zip(r).for_each(|(x, d)| *x += dt * d);
            }
            if let Some(r) = &start.deviatoric {
                p.dev
                    .par_iter_mut()
                    .zip(r)
                    .for_each(|(s, d)| add_scaled(s, d, dt));
            }
            let end = self.rates(false, !summation)?;
            let p = &mut self.particles;
            if let (Some(a), Some(b)) = (&start.density, &end.density) {
                p.rho
                    .par_iter_mut()
                    .zip(&rho_n)
                    .zip(a)
                    .zip(b)
                    .for_each(|(((x, x0), a), b)| *x = x0 + half * (a + b));
            }
            if let (Some(a), Some(b)) = (&start.deviatoric, &end.deviatoric) {
                p.dev
                    .par_iter_mut()
                    .zip(&dev_n)
                    .zip(a)
                    .zip(b)
                    .for_each(|(((s, s0), a), b)| {
                        *s = *s0;
                        add_scaled(s, a, half);
                        add_scaled(s, b, half);
                    });
            }
        }
        self.update_forces()?;
        kick(&mut self.particles.v, &self.accel, half);
        self.time += dt;
        self.step += 1;
        Ok(self.check()?)
    }

    /// The CFL step `C · min(h/(c + max|v|), sqrt(h/max|a|))` with c the model's wave speed
    /// (Monaghan 1992, section 10: the signal and the force criteria).
    pub fn cfl_step(&self, courant: f64) -> f64 {
        let h = self.model.h;
        let norm = |v: &Vec3| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let vmax = self.particles.v.iter().map(norm).fold(0.0, f64::max);
        let amax = self.accel.iter().map(norm).fold(0.0, f64::max);
        let signal = h / (self.model.wave_speed() + vmax);
        let force = if amax > 0.0 {
            (h / amax).sqrt()
        } else {
            f64::INFINITY
        };
        courant * signal.min(force)
    }

    /// The first particle (lowest index) with a non-finite or non-positive-density state.
    pub(super) fn check(&self) -> Result<(), NonFinite> {
        let p = &self.particles;
        let finite = |v: &[f64]| v.iter().all(|c| c.is_finite());
        let first = (0..p.len()).into_par_iter().find_map_first(|i| {
            if !finite(&p.x[i]) {
                Some((i, "position"))
            } else if !finite(&p.v[i]) {
                Some((i, "velocity"))
            } else if !(p.rho[i].is_finite() && p.rho[i] > 0.0) {
                Some((i, "density"))
            } else if !p.dev.get(i).is_none_or(|s| finite(s.as_flattened())) {
                Some((i, "stress"))
            } else if !finite(&self.accel[i]) {
                Some((i, "acceleration"))
            } else {
                None
            }
        });
        match first {
            None => Ok(()),
            Some((particle, quantity)) => Err(NonFinite {
                step: self.step,
                time: self.time,
                particle,
                quantity,
            }),
        }
    }

    /// Kinetic energy `Σ ½ m |v|²`.
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.particles;
        p.v.iter()
            .zip(&p.m)
            .map(|(v, m)| 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
            .sum()
    }

    /// Internal energy: `Σ m e(ρ)` of the linear equation of state, plus for a solid the
    /// deviatoric elastic energy `Σ (m/ρ) S:S/(4G)` (`S²/(2E)` in 1D); for total Lagrangian
    /// SPH the strain energy `Σ V Ψ(F)`.
    pub fn internal_energy(&self) -> f64 {
        let p = &self.particles;
        if let Some(tl) = &self.model.total_lagrangian {
            return total_lagrangian_energy(p, tl);
        }
        let eos: f64 = p
            .rho
            .iter()
            .zip(&p.m)
            .map(|(r, m)| m * self.model.eos.internal_energy(*r))
            .sum();
        let elastic = self.model.elastic.map_or(0.0, |e| {
            (0..p.len())
                .map(|i| p.m[i] / p.rho[i] * e.deviatoric_energy_density(p.dim, &p.dev[i]))
                .sum()
        });
        eos + elastic
    }

    /// Total linear momentum.
    pub fn momentum(&self) -> Vec3 {
        let p = &self.particles;
        let mut s = [0.0; 3];
        for (v, m) in p.v.iter().zip(&p.m) {
            for c in 0..3 {
                s[c] += m * v[c];
            }
        }
        s
    }

    /// `Σ m |v|`, the scale relative to which a momentum drift is round-off.
    pub fn momentum_scale(&self) -> f64 {
        let p = &self.particles;
        p.v.iter()
            .zip(&p.m)
            .map(|(v, m)| m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .sum()
    }

    /// Total angular momentum `Σ m x × v` about the origin (z component in 2D).
    pub fn angular_momentum(&self) -> Vec3 {
        let p = &self.particles;
        let mut l = [0.0; 3];
        for ((x, v), m) in p.x.iter().zip(&p.v).zip(&p.m) {
            l[0] += m * (x[1] * v[2] - x[2] * v[1]);
            l[1] += m * (x[2] * v[0] - x[0] * v[2]);
            l[2] += m * (x[0] * v[1] - x[1] * v[0]);
        }
        l
    }
}

/// `v += f a`.
fn kick(v: &mut [Vec3], a: &[Vec3], f: f64) {
    v.par_iter_mut().zip(a).for_each(|(v, a)| {
        for c in 0..3 {
            v[c] += f * a[c];
        }
    });
}

fn add_scaled(s: &mut Mat3, d: &Mat3, f: f64) {
    for (row, drow) in s.iter_mut().zip(d) {
        for (x, dx) in row.iter_mut().zip(drow) {
            *x += f * dx;
        }
    }
}
