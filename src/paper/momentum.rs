//! Momentum conservation of the shape-function schemes (the paper's section 3): a randomly
//! jittered free body with a non-uniform stress field, integrated by the solver.
//!
//! The body: `n^d` particles on a square (cubic) lattice of spacing Δx = 0.8 h, each moved by
//! a uniform random `±J Δx` per axis, at rest, periodic (the default: no surface, so that at
//! J = 0 every particle has the same neighbourhood) or free in vacuum. Continuity density,
//! starting from the smooth bump `ρ = ρ0 (1 + 0.05 Π_a sin(π x_a/L_a))`, so the stress of the
//! linear equation of state `σ = σ0 − c²(ρ − ρ0)` (background s = 0: the bump is the only pressure) is
//! non-uniform and the body moves. (A summated density would fall at the free surface and,
//! under MLS, which sees that drop as a stress gradient and not as a boundary, eject the
//! surface particles within tens of steps.) Reported:
//! - `relative_momentum_drift = |P(t) − P(0)| / Σ m|v(t)|` after the run;
//! - the Newton's-third-law defect of the pair forces at t = 0, `max |F_IJ + F_JI|`, absolute
//!   and relative to `max |F_IJ|`.
//!
//! Symmetric SPH and the symmetrised MLS have antisymmetric pair forces and conserve momentum
//! to round-off; corrected SPH and MLS do not, increasingly with the jitter.

use serde::Serialize;

use crate::kernel::{Kernel, KernelName};
use crate::lattice::{LatticeName, Vec3};
use crate::random::uniform;
use crate::scheme::forces::{Interaction, reverse_link};
use crate::scheme::grad_h::{GradH, Smoothing};
use crate::scheme::shape::{ShapeError, ShapeScheme};
use crate::scheme::total_lagrangian::Constitutive;
use crate::scheme::{DensityDiffusion, DensityForm, DiffusionForm, LinearEos, TransportVelocity};
use crate::solver::lattice_block::periodic_block;
use crate::solver::model::{Model, StepError, TotalLagrangianModel};
use crate::solver::particles::Domain;
use crate::solver::rhs::current_links;
use crate::solver::simulation::{Simulation, links_of};
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::total_lagrangian::{DEFAULT_POISSON_RATIO, analysis_material};

/// The spacing Δx/h of the body.
pub const SPACING: f64 = 0.8;
/// The background stress s of the body.
pub const STRESS: f64 = 0.0;
/// The time step (units h/c): 0.1, a quarter of the CFL limit at this spacing.
pub const DT: f64 = 0.1;

/// What to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumSpec {
    /// Scheme.
    pub scheme: ShapeScheme,
    /// Dimension 1..=3.
    pub dim: usize,
    /// Jitter J (fraction of Δx, 0 ≤ J < 0.5).
    pub jitter: f64,
    /// Steps of [`DT`].
    pub steps: u64,
    /// Seed of the jitter.
    pub seed: u64,
    /// A free body in vacuum instead of a periodic block.
    pub free: bool,
    /// δ-SPH density diffusion in the continuity equation, if any.
    pub diffusion: Option<DensityDiffusion>,
    /// The transport velocity's background pressure (units ρ0c²), if any: the body then has
    /// summation density (the formulation's), with the same 5 % bump in its masses.
    pub transport: Option<f64>,
    /// Fixed h, or grad-h (summation density with the mass bump, scheme sph; η of the
    /// unjittered lattice, [`crate::stability::grad_h::eta_of_spacing`]).
    pub smoothing: Smoothing,
}

/// The measurements (JSON keys are a contract).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MomentumReport {
    /// Scheme.
    pub scheme: ShapeScheme,
    /// A free body (else periodic).
    pub free: bool,
    /// δ-SPH's δ, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_diffusion: Option<f64>,
    /// δ-SPH's form, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diffusion_form: Option<DiffusionForm>,
    /// The transport velocity's background pressure, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transport_velocity: Option<f64>,
    /// Fixed h or grad-h.
    pub smoothing: Smoothing,
    /// Dimension.
    pub dim: usize,
    /// Jitter (fraction of Δx).
    pub jitter: f64,
    /// Steps run.
    pub steps: u64,
    /// Particles.
    pub particles: usize,
    /// `|P(t) − P(0)|`.
    pub momentum_drift: f64,
    /// `Σ m|v(t)|`.
    pub momentum_scale: f64,
    /// `|P(t) − P(0)| / Σ m|v(t)|`.
    pub relative_momentum_drift: f64,
    /// `max |F_IJ + F_JI|` at t = 0.
    pub newton_defect: f64,
    /// `max |F_IJ + F_JI| / max |F_IJ|` at t = 0.
    pub relative_newton_defect: f64,
}

/// A failed momentum run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MomentumError {
    /// A parameter out of range.
    #[error("{0}")]
    BadInput(String),
    /// The run stopped.
    #[error(transparent)]
    Step(#[from] StepError),
    /// A shape function failed at t = 0.
    #[error(transparent)]
    Shape(#[from] ShapeError),
}

/// Particles per side in dimension d (64, 16², 8³).
fn side(dim: usize) -> usize {
    [64, 16, 8][dim - 1]
}

/// Runs the body and measures momentum and the pair-force defect.
pub fn run_momentum(spec: &MomentumSpec) -> Result<MomentumReport, MomentumError> {
    if !(1..=3).contains(&spec.dim) {
        return Err(MomentumError::BadInput(format!(
            "dim = {} is out of range (expected 1, 2 or 3)",
            spec.dim
        )));
    }
    if !(spec.jitter.is_finite() && (0.0..0.5).contains(&spec.jitter)) {
        return Err(MomentumError::BadInput(format!(
            "jitter = {} is out of range (expected 0 <= J < 0.5, a fraction of the spacing)",
            spec.jitter
        )));
    }
    let lattice = [LatticeName::Chain, LatticeName::Square, LatticeName::Sc][spec.dim - 1];
    let kernel = Kernel::new(KernelName::CubicSpline, spec.dim).expect("dimension 1..=3");
    let rho0 = LatticeDispersion::new(&kernel, &crate::lattice::Lattice::new(lattice), SPACING)
        .expect("valid spacing")
        .rho0();
    let n = side(spec.dim);
    let mut block = periodic_block(lattice, [n; 3], SPACING);
    let mut state = spec.seed;
    for x in &mut block.particles.x {
        for c in x.iter_mut().take(spec.dim) {
            *c += spec.jitter * SPACING * uniform(&mut state);
        }
    }
    let domain = Domain {
        periodic: std::array::from_fn(|a| !spec.free && a < spec.dim),
        ..block.domain
    };
    for x in &mut block.particles.x {
        domain.wrap(x);
    }
    if spec.transport.is_some() && spec.diffusion.is_some() {
        return Err(MomentumError::BadInput(
            "the transport velocity (summation density) and density diffusion (continuity \
             density) do not go together"
                .into(),
        ));
    }
    let grad_h = spec.smoothing == Smoothing::GradH;
    if grad_h
        && (spec.transport.is_some() || spec.diffusion.is_some() || spec.scheme != ShapeScheme::Sph)
    {
        return Err(MomentumError::BadInput(
            "grad-h runs scheme sph with summation density: not with the transport velocity or \
             density diffusion"
                .into(),
        ));
    }
    let summation = spec.transport.is_some() || grad_h;
    let p = &mut block.particles;
    for ((x, rho), m) in p.x.iter().zip(&mut p.rho).zip(&mut p.m) {
        let bump: f64 = (0..spec.dim)
            .map(|a| (std::f64::consts::PI * x[a] / domain.length[a]).sin())
            .product();
        if summation {
            *m *= 1.0 + 0.05 * bump;
        } else {
            *rho = rho0 * (1.0 + 0.05 * bump);
        }
    }
    let eos = LinearEos {
        c: 1.0,
        rho0,
        sigma0: STRESS * rho0,
    };
    let model = Model {
        scheme: spec.scheme,
        density_diffusion: spec.diffusion,
        transport_velocity: spec.transport.map(|pb| TransportVelocity {
            background_pressure: pb * rho0,
        }),
        ..Model::fluid(
            kernel,
            1.0,
            eos,
            if summation {
                DensityForm::Summation
            } else {
                DensityForm::Continuity
            },
        )
    };
    let model = Model {
        grad_h: match spec.smoothing {
            Smoothing::Fixed => None,
            Smoothing::GradH => Some(GradH {
                eta: crate::stability::grad_h::eta_of_spacing(
                    &model.kernel,
                    &crate::lattice::Lattice::new(lattice),
                    SPACING,
                )
                .expect("valid spacing"),
            }),
        },
        ..model
    };
    let mut sim = if spec.scheme == ShapeScheme::TotalLagrangian {
        total_lagrangian_body(block.particles, domain, model, spec)?
    } else {
        Simulation::new(block.particles, domain, model)?
    };
    let (newton_defect, relative_newton_defect) = newton_defect(&sim)?;
    let p0 = sim.momentum();
    for _ in 0..spec.steps {
        sim.step(DT)?;
    }
    let p1 = sim.momentum();
    let drift = norm(&std::array::from_fn(|c| p1[c] - p0[c]));
    let scale = sim.momentum_scale();
    Ok(MomentumReport {
        scheme: spec.scheme,
        free: spec.free,
        density_diffusion: spec.diffusion.map(|d| d.delta),
        diffusion_form: spec.diffusion.map(|d| d.form),
        transport_velocity: spec.transport,
        smoothing: spec.smoothing,
        dim: spec.dim,
        jitter: spec.jitter,
        steps: spec.steps,
        particles: sim.particles.len(),
        momentum_drift: drift,
        momentum_scale: scale,
        relative_momentum_drift: if scale > 0.0 { drift / scale } else { 0.0 },
        newton_defect,
        relative_newton_defect,
    })
}

/// Total Lagrangian SPH's body: the jittered particles are the reference (SVK, ν = 0.25, P-wave
/// modulus 1, hourglass control C = 1, so that both force terms act); the body starts displaced
/// by `0.05 Δx` times the bump along every axis, at rest.
fn total_lagrangian_body(
    mut particles: crate::solver::particles::Particles,
    domain: Domain,
    model: Model,
    spec: &MomentumSpec,
) -> Result<Simulation, MomentumError> {
    if spec.transport.is_some() || spec.diffusion.is_some() || spec.smoothing != Smoothing::Fixed {
        return Err(MomentumError::BadInput(
            "scheme total-lagrangian runs an elastic solid: not with the transport velocity, \
             density diffusion or grad-h"
                .into(),
        ));
    }
    let model = Model {
        total_lagrangian: Some(TotalLagrangianModel {
            elastic: analysis_material(spec.dim, DEFAULT_POISSON_RATIO),
            law: Constitutive::SaintVenantKirchhoff,
            hourglass: 1.0,
            reference: None,
        }),
        density: DensityForm::Summation,
        ..model
    };
    let reference = Simulation::new(particles.clone(), domain.clone(), model)?.model;
    for x in &mut particles.x {
        let bump: f64 = (0..spec.dim)
            .map(|a| (std::f64::consts::PI * x[a] / domain.length[a]).sin())
            .product();
        for c in x.iter_mut().take(spec.dim) {
            *c += 0.05 * SPACING * bump;
        }
        domain.wrap(x);
    }
    Ok(Simulation::new(particles, domain, reference)?)
}

fn norm(v: &Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// `(max |F_IJ + F_JI|, that / max |F_IJ|)` of the simulation's current state, from the
/// generic pair forces (which equal the solver's SPH loop for `sph`).
pub fn newton_defect(sim: &Simulation) -> Result<(f64, f64), ShapeError> {
    let p = &sim.particles;
    let links = match sim
        .model
        .total_lagrangian
        .as_ref()
        .and_then(|t| t.reference.as_ref())
    {
        Some((reference, domain)) => current_links(p, reference, domain),
        None => links_of(p, &sim.neighbours()),
    };
    let cloud = p.cloud(&links);
    let all: Vec<usize> = (0..p.len()).collect();
    let inter: Interaction = sim.model.interaction();
    let f = inter.forces(&cloud, &p.rho, &all)?;
    let (mut defect, mut scale) = (0.0f64, 0.0f64);
    for (i, fi) in f.iter().enumerate() {
        for (l, fij) in links[i].iter().zip(&fi.pairs) {
            let j = l.j as usize;
            if let Some(back) = reverse_link(&cloud, j, i, &l.shift) {
                let fji = f[j].pairs[back];
                defect = defect.max(norm(&std::array::from_fn(|c| fij[c] + fji[c])));
                scale = scale.max(norm(fij));
            }
        }
    }
    Ok((defect, if scale > 0.0 { defect / scale } else { 0.0 }))
}
