//! The fluid right-hand side and the leapfrog (kick-drift-kick) step, from the pair terms of
//! [`crate::scheme`]. Each effect is a pass over the neighbour list computed only when the
//! model names it; the momentum form is chosen once per step, not per pair.

use rayon::prelude::*;

use super::neighbours::NeighbourList;
use super::particles::{Domain, Particles};
use crate::kernel::Kernel;
use crate::lattice::Vec3;
use crate::scheme::{
    ArtificialViscosity, DensityForm, LinearEos, MomentumForm, MomentumName, Paper, Symmetric,
};

/// A fluid discretisation: kernel and smoothing length, equation of state, effects.
#[derive(Clone, Debug)]
pub struct FluidModel {
    /// The kernel (of the scene's dimension).
    pub kernel: Kernel,
    /// Smoothing length h (the solver's length unit is free; h = 1 in the analysis).
    pub h: f64,
    /// Equation of state.
    pub eos: LinearEos,
    /// Density evaluation.
    pub density: DensityForm,
    /// Momentum equation.
    pub momentum: MomentumName,
    /// Artificial viscosity, if the scene names it (a separate pass; none otherwise).
    pub viscosity: Option<ArtificialViscosity>,
    /// XSPH velocity smoothing ε of the drift (Monaghan 1989), if named.
    pub xsph: Option<f64>,
    /// A uniform body force per unit mass, if named.
    pub body_force: Option<Vec3>,
}

/// A state that stopped being finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("non-finite {quantity} of particle {particle} at step {step} (t = {time})")]
pub struct NonFinite {
    /// The step at which it was detected.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Particle index.
    pub particle: usize,
    /// Which quantity ("position", "velocity", "density", "acceleration").
    pub quantity: &'static str,
}

/// `ρ_i = m_i W(0) + Σ_j m_j W(r_ij)` (kernel values from [`NeighbourList::build_for`]).
pub fn summation_density(p: &Particles, nl: &NeighbourList, model: &FluidModel) -> Vec<f64> {
    let (k, h) = (&model.kernel, model.h);
    let w0 = k.w_at(0.0, h);
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            nl.of(i).iter().fold(p.m[i] * w0, |acc, n| {
                acc + p.m[n.j as usize] * k.radial(n.r, h).w
            })
        })
        .collect()
}

/// `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij` (kernel factors from [`NeighbourList::build_for`]).
pub fn continuity_rate(p: &Particles, nl: &NeighbourList) -> Vec<f64> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            nl.of(i).iter().fold(0.0, |acc, n| {
                let j = n.j as usize;
                let dv: f64 = (0..3).map(|a| (p.v[i][a] - p.v[j][a]) * n.dx[a]).sum();
                acc + p.m[j] * n.dwr * dv
            })
        })
        .collect()
}

/// `a_i = Σ_j m_j F_ij ∇_i W_ij` for the momentum form `F`.
fn acceleration_with<F: MomentumForm>(p: &Particles, nl: &NeighbourList) -> Vec<Vec3> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let mut a = [0.0; 3];
            for n in nl.of(i) {
                let j = n.j as usize;
                let f = F::pair_factor(p.sigma[i], p.rho[i], p.sigma[j], p.rho[j]);
                let s = p.m[j] * f * n.dwr;
                for (ac, d) in a.iter_mut().zip(&n.dx) {
                    *ac += s * d;
                }
            }
            a
        })
        .collect()
}

/// The acceleration of every particle under the model's momentum form, plus the artificial
/// viscosity pass when the model names one.
pub fn acceleration(p: &Particles, nl: &NeighbourList, model: &FluidModel) -> Vec<Vec3> {
    let mut a = match model.momentum {
        MomentumName::Symmetric => acceleration_with::<Symmetric>(p, nl),
        MomentumName::Paper => acceleration_with::<Paper>(p, nl),
    };
    if let Some(av) = &model.viscosity {
        let dv = viscous_acceleration(p, nl, av, model.eos.c, model.h);
        for (ai, di) in a.iter_mut().zip(dv) {
            for c in 0..3 {
                ai[c] += di[c];
            }
        }
    }
    if let Some(g) = model.body_force {
        for ai in &mut a {
            for c in 0..3 {
                ai[c] += g[c];
            }
        }
    }
    a
}

/// The XSPH drift correction `ε Σ_j (m_j/ρ̄_ij)(v_j − v_i) W_ij`, `ρ̄_ij = (ρ_i + ρ_j)/2`
/// (Monaghan 1989, J. Comput. Phys. 82): particles drift with the locally averaged velocity.
/// Antisymmetric pair terms weighted by `m_i`: `Σ_i m_i` of it vanishes, so the centre of mass
/// drifts with the total momentum as without it.
pub fn xsph_correction(p: &Particles, nl: &NeighbourList, eps: f64) -> Vec<Vec3> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let mut d = [0.0; 3];
            for n in nl.of(i) {
                let j = n.j as usize;
                let f = eps * p.m[j] / (0.5 * (p.rho[i] + p.rho[j])) * n.w;
                for (c, dc) in d.iter_mut().enumerate() {
                    *dc += f * (p.v[j][c] - p.v[i][c]);
                }
            }
            d
        })
        .collect()
}

/// `−Σ_j m_j Π_ij ∇_i W_ij` ([`ArtificialViscosity`]).
pub fn viscous_acceleration(
    p: &Particles,
    nl: &NeighbourList,
    av: &ArtificialViscosity,
    c: f64,
    h: f64,
) -> Vec<Vec3> {
    (0..p.len())
        .into_par_iter()
        .map(|i| {
            let mut a = [0.0; 3];
            for n in nl.of(i) {
                let j = n.j as usize;
                let dv = std::array::from_fn(|k| p.v[i][k] - p.v[j][k]);
                let rho_bar = 0.5 * (p.rho[i] + p.rho[j]);
                let pi = av.pi(&n.dx, n.r * n.r, &dv, rho_bar, c, h);
                let s = -p.m[j] * pi * n.dwr;
                for (ac, d) in a.iter_mut().zip(&n.dx) {
                    *ac += s * d;
                }
            }
            a
        })
        .collect()
}

/// A running fluid simulation.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The particles.
    pub particles: Particles,
    /// The box.
    pub domain: Domain,
    /// The discretisation.
    pub model: FluidModel,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    accel: Vec<Vec3>,
    neighbours: NeighbourList,
}

impl Simulation {
    /// Starts a simulation: neighbours, density (summation: from positions; continuity: the
    /// particles' given density), stress and acceleration at t = 0.
    pub fn new(particles: Particles, domain: Domain, model: FluidModel) -> Result<Self, NonFinite> {
        let mut sim = Simulation {
            particles,
            domain,
            model,
            time: 0.0,
            step: 0,
            accel: Vec::new(),
            neighbours: NeighbourList::default(),
        };
        sim.neighbours = sim.search();
        if sim.model.density == DensityForm::Summation {
            sim.particles.rho = summation_density(&sim.particles, &sim.neighbours, &sim.model);
        }
        sim.update_forces();
        sim.check()?;
        Ok(sim)
    }

    fn search(&self) -> NeighbourList {
        NeighbourList::build_for(
            &self.particles,
            &self.domain,
            &self.model.kernel,
            self.model.h,
        )
    }

    fn update_forces(&mut self) {
        let eos = self.model.eos;
        for (s, &r) in self.particles.sigma.iter_mut().zip(&self.particles.rho) {
            *s = eos.stress(r);
        }
        self.accel = acceleration(&self.particles, &self.neighbours, &self.model);
    }

    /// The current neighbour list.
    pub fn neighbours(&self) -> &NeighbourList {
        &self.neighbours
    }

    /// One kick-drift-kick step of size `dt`.
    pub fn step(&mut self, dt: f64) -> Result<(), NonFinite> {
        let half = 0.5 * dt;
        let p = &mut self.particles;
        for (v, a) in p.v.iter_mut().zip(&self.accel) {
            for c in 0..3 {
                v[c] += half * a[c];
            }
        }
        // Continuity density drifts with the positions: the trapezoid of its rate at the start
        // and the end of the drift (both at the half-step velocities) keeps the step second
        // order, as the positions' drift is.
        let rate_start = (self.model.density == DensityForm::Continuity)
            .then(|| continuity_rate(p, &self.neighbours));
        let correction = self
            .model
            .xsph
            .map(|eps| xsph_correction(p, &self.neighbours, eps));
        for (i, (x, v)) in p.x.iter_mut().zip(&p.v).enumerate() {
            for c in 0..3 {
                x[c] += dt * v[c];
            }
            if let Some(corr) = &correction {
                for c in 0..3 {
                    x[c] += dt * corr[i][c];
                }
            }
            self.domain.wrap(x);
        }
        self.neighbours = self.search();
        match rate_start {
            Some(start) => {
                let end = continuity_rate(&self.particles, &self.neighbours);
                for ((r, a), b) in self.particles.rho.iter_mut().zip(start).zip(end) {
                    *r += half * (a + b);
                }
            }
            None => {
                self.particles.rho =
                    summation_density(&self.particles, &self.neighbours, &self.model);
            }
        }
        self.update_forces();
        for (v, a) in self.particles.v.iter_mut().zip(&self.accel) {
            for c in 0..3 {
                v[c] += half * a[c];
            }
        }
        self.time += dt;
        self.step += 1;
        self.check()
    }

    fn check(&self) -> Result<(), NonFinite> {
        let p = &self.particles;
        let bad = |quantity, particle| NonFinite {
            step: self.step,
            time: self.time,
            particle,
            quantity,
        };
        for i in 0..p.len() {
            if !p.x[i].iter().all(|c| c.is_finite()) {
                return Err(bad("position", i));
            }
            if !p.v[i].iter().all(|c| c.is_finite()) {
                return Err(bad("velocity", i));
            }
            if !(p.rho[i].is_finite() && p.rho[i] > 0.0) {
                return Err(bad("density", i));
            }
            if !self.accel[i].iter().all(|c| c.is_finite()) {
                return Err(bad("acceleration", i));
            }
        }
        Ok(())
    }

    /// Kinetic energy `Σ ½ m |v|²`.
    pub fn kinetic_energy(&self) -> f64 {
        let p = &self.particles;
        p.v.iter()
            .zip(&p.m)
            .map(|(v, m)| 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
            .sum()
    }

    /// Internal energy `Σ m e(ρ)` of the linear equation of state.
    pub fn internal_energy(&self) -> f64 {
        let p = &self.particles;
        p.rho
            .iter()
            .zip(&p.m)
            .map(|(r, m)| m * self.model.eos.internal_energy(*r))
            .sum()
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
