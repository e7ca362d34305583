//! The solver's step for any integrator of [`crate::integrator`], by its one generic
//! definition ([`crate::integrator::step`]).
//!
//! The particles are the [`System`] `ẍ = a(x, v, y)`, `ẏ = b(x, v, y)`: `x`, `v` the positions
//! and velocities, `y` the integrated fields ([`Fields`]: a continuity density, a solid's
//! deviatoric stress; empty when the model has none). An evaluation at a state sets the
//! particles to it (positions wrapped into the box), updates the Verlet list, sums the density
//! where the model sums it, and computes what the integrator asks for: the accelerations
//! (`Simulation::update_forces`, stress from the equation of state included) or the rates of
//! the fields (one kinematics pass). Each state is evaluated once: the last one and its
//! results are kept, so asking for `a` and `b` at one state costs one neighbour update, and a
//! step starts from the accelerations the previous one ended with.
//!
//! Positions inside a step are not wrapped (every stage is `x_n` plus increments, which the
//! periodic box leaves unchanged); each evaluation and the end of the step wrap them.
//!
//! A step costs one acceleration at each state it visits other than its start (whose
//! accelerations are the previous step's end), and, where the model integrates fields, the
//! rates at each state the integrator asks them for; each such state costs a neighbour update.
//! Kick-drift-kick has its own fused step (`Simulation::kick_drift_kick`), which this
//! module reproduces to round-off where the forces do not depend on the velocities. With
//! artificial viscosity they do: the fused step kicks with the forces at the half-step
//! velocities `v^{n−½}`, `v^{n+½}` (one evaluation per step), this one at `v^n`, `v^{n+½}`
//! (two); both are first order in the viscous force, and they differ at first order
//! (tests/it/solver_integrators.rs).

use super::model::StepError;
use super::rhs::SummationDensity;
use super::simulation::{Rates, Simulation};
use crate::integrator::{Field, IntegratorName, State, System};
use crate::lattice::Vec3;
use crate::scheme::{DensityForm, Mat3};

/// The fields integrated in time: the continuity density (empty with summation density) and
/// the deviatoric stress (empty for a fluid).
#[derive(Clone, Debug, PartialEq)]
pub struct Fields {
    /// Density per particle, with continuity density.
    pub rho: Vec<f64>,
    /// Deviatoric stress per particle, for an elastic solid.
    pub dev: Vec<Mat3>,
}

impl Field for Fields {
    fn plus(&self, c: f64, d: &Self) -> Self {
        Fields {
            rho: self.rho.plus(c, &d.rho),
            dev: self.dev.plus(c, &d.dev),
        }
    }
}

/// The particles' state as an integrator sees it.
pub type ParticleState = State<Vec<Vec3>, Fields>;

/// A simulation evaluated at integrator states, with the last state's results kept.
struct Particles<'a> {
    sim: &'a mut Simulation,
    at: Option<ParticleState>,
    accel: Option<Vec<Vec3>>,
    rates: Option<Fields>,
    /// The first failure of an evaluation (a scheme's shape functions): the step reports it.
    error: Option<StepError>,
}

impl Particles<'_> {
    /// The simulation's current state.
    fn current(&self) -> ParticleState {
        let p = &self.sim.particles;
        State {
            x: p.x.clone(),
            v: p.v.clone(),
            y: Fields {
                rho: if self.continuity() {
                    p.rho.clone()
                } else {
                    Vec::new()
                },
                dev: if self.sim.model.elastic.is_some() {
                    p.dev.clone()
                } else {
                    Vec::new()
                },
            },
        }
    }

    fn continuity(&self) -> bool {
        self.sim.model.density == DensityForm::Continuity
    }

    /// Sets the particles to `s` unless they are there already.
    fn load(&mut self, s: &ParticleState) {
        if self.at.as_ref() == Some(s) {
            return;
        }
        let sim = &mut *self.sim;
        let p = &mut sim.particles;
        p.x.clone_from(&s.x);
        for x in p.x.iter_mut() {
            sim.domain.wrap(x);
        }
        p.v.clone_from(&s.v);
        if sim.model.density == DensityForm::Continuity {
            p.rho.clone_from(&s.y.rho);
        }
        if sim.model.elastic.is_some() {
            p.dev.clone_from(&s.y.dev);
        }
        let (kernel, h) = (&sim.model.kernel, sim.model.search_h());
        if sim.model.density == DensityForm::Summation {
            sim.counts.summation_density += 1;
            let pass = SummationDensity::new(&sim.particles, &sim.model);
            let rho = sim
                .verlet
                .update_with(&sim.particles, &sim.domain, kernel, h, &pass);
            sim.particles.rho = rho;
            if let Err(e) = sim.solve_grad_h() {
                self.error.get_or_insert(e);
            }
        } else {
            sim.verlet.update(&sim.particles, &sim.domain, kernel, h);
        }
        self.at = Some(s.clone());
        self.accel = None;
        self.rates = None;
    }
}

impl System for Particles<'_> {
    type V = Vec<Vec3>;
    type F = Fields;

    fn acceleration(&mut self, s: &ParticleState) -> Vec<Vec3> {
        self.load(s);
        if self.accel.is_none() {
            if let Err(e) = self.sim.update_forces() {
                self.error.get_or_insert(e);
                self.sim.accel = vec![[0.0; 3]; s.x.len()];
            }
            self.accel = Some(self.sim.accel.clone());
        }
        self.accel.clone().expect("set above")
    }

    fn rates(&mut self, s: &ParticleState) -> Fields {
        self.load(s);
        if self.rates.is_none() {
            let r = match self.sim.rates(false, false) {
                Ok(r) => r,
                Err(e) => {
                    self.error.get_or_insert(e);
                    Rates {
                        density: self.continuity().then(|| vec![0.0; s.x.len()]),
                        deviatoric: None,
                        xsph: None,
                    }
                }
            };
            self.rates = Some(Fields {
                rho: r.density.unwrap_or_default(),
                dev: r.deviatoric.unwrap_or_default(),
            });
        }
        self.rates.clone().expect("set above")
    }
}

/// One step of size `dt` of integrator `name` ([`crate::integrator::step`]); afterwards the
/// particles, their density and stress and `sim.accelerations()` are those of the end state.
pub fn step(sim: &mut Simulation, name: IntegratorName, dt: f64) -> Result<(), StepError> {
    let mut sys = Particles {
        sim,
        at: None,
        accel: None,
        rates: None,
        error: None,
    };
    let start = sys.current();
    sys.at = Some(start.clone());
    sys.accel = Some(sys.sim.accel.clone());
    let end = crate::integrator::step(name, &mut sys, &start, dt);
    sys.acceleration(&end);
    if let Some(e) = sys.error {
        return Err(e);
    }
    sim.time += dt;
    sim.step += 1;
    Ok(sim.check()?)
}
