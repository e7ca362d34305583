//! The gas balloon: a disc of gas at uniform pressure released into vacuum.
//!
//! A disc of radius 8Δx cut from the square lattice (Δx = 0.8 h, cubic spline), every
//! particle at rest with the lattice's density ρ0 and the stress σ0 = s ρ0 c² (s = −0.5, a
//! pressure), continuity density (so that the stress starts uniform), open boundaries.
//! At t = 0 a uniform stress exerts, under SPH, `a_I = Σ_J m_J 2σ0/ρ0² ∇_I W_IJ`, which vanishes
//! in the interior and points outward at the surface, where the support is cut: the surface
//! particles accelerate outward and the balloon expands. Under MLS the same stress exerts
//! exactly nothing (`Σ_J ∇φ_J = 0` for any configuration): the surface accelerations are zero to
//! round-off, the gas stays at rest, and the balloon never expands.

use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityForm, LinearEos};
use crate::solver::lattice_block::periodic_block;
use crate::solver::model::{Model, StepError};
use crate::solver::particles::{Domain, Particles};
use crate::solver::simulation::Simulation;
use crate::stability::dispersion::LatticeDispersion;

/// Particle spacing Δx/h.
pub const SPACING: f64 = 0.8;
/// Disc radius in units of Δx.
pub const RADIUS: f64 = 8.0;
/// Background stress s (a pressure).
pub const STRESS: f64 = -0.5;
/// Time step (units h/c).
pub const DT: f64 = 0.05;

/// What one balloon run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Balloon {
    /// The scheme.
    pub scheme: ShapeScheme,
    /// Particles.
    pub particles: usize,
    /// Surface particles (beyond `RADIUS − 1` spacings from the centre).
    pub surface: usize,
    /// Largest |a| over the surface particles at t = 0.
    pub surface_acceleration: f64,
    /// Smallest outward component `a·x̂` over the surface particles at t = 0.
    pub min_outward_acceleration: f64,
    /// Largest |a| over the interior particles at t = 0.
    pub interior_acceleration: f64,
    /// `(t, r_rms / r_rms(0))`.
    pub radius: Vec<(f64, f64)>,
    /// Final positions.
    pub final_positions: Vec<[f64; 2]>,
}

fn rms_radius(p: &Particles, centre: &[f64; 3]) -> f64 {
    let s: f64 =
        p.x.iter()
            .map(|x| (x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2))
            .sum();
    (s / p.len() as f64).sqrt()
}

/// Runs the balloon with `scheme` to `t_end`.
pub fn balloon(scheme: ShapeScheme, t_end: f64) -> Result<Balloon, StepError> {
    let kernel = Kernel::new(KernelName::CubicSpline, 2).expect("2D");
    let rho0 = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Square), SPACING)
        .expect("valid spacing")
        .rho0();
    let n = (2.0 * RADIUS) as usize + 1;
    let block = periodic_block(LatticeName::Square, [n, n, 1], SPACING);
    let centre = [RADIUS * SPACING, RADIUS * SPACING, 0.0];
    let inside = |x: &[f64; 3]| {
        ((x[0] - centre[0]).powi(2) + (x[1] - centre[1]).powi(2)).sqrt() < RADIUS * SPACING
    };
    let mut p = Particles::empty(2);
    for (x, &m) in block.particles.x.iter().zip(&block.particles.m) {
        if inside(x) {
            p.x.push(*x);
            p.v.push([0.0; 3]);
            p.m.push(m);
            p.rho.push(rho0);
            p.sigma.push(0.0);
        }
    }
    let domain = Domain {
        periodic: [false; 3],
        ..block.domain
    };
    let eos = LinearEos {
        c: 1.0,
        rho0,
        sigma0: STRESS * rho0,
    };
    let model = Model {
        scheme,
        ..Model::fluid(kernel, 1.0, eos, DensityForm::Continuity)
    };
    let mut sim = Simulation::new(p, domain, model)?;
    let r0 = rms_radius(&sim.particles, &centre);
    let (mut surface, mut surf_a, mut min_out, mut int_a) = (0, 0.0f64, f64::INFINITY, 0.0f64);
    for (x, a) in sim.particles.x.iter().zip(sim.accelerations()) {
        let d = [x[0] - centre[0], x[1] - centre[1]];
        let r = d[0].hypot(d[1]);
        let mag = a[0].hypot(a[1]);
        if r > (RADIUS - 1.0) * SPACING {
            surface += 1;
            surf_a = surf_a.max(mag);
            min_out = min_out.min((a[0] * d[0] + a[1] * d[1]) / r);
        } else {
            int_a = int_a.max(mag);
        }
    }
    let mut radius = vec![(0.0, 1.0)];
    let steps = (t_end / DT).round() as u64;
    for s in 1..=steps {
        sim.step(DT)?;
        if s % 10 == 0 || s == steps {
            radius.push((sim.time, rms_radius(&sim.particles, &centre) / r0));
        }
    }
    Ok(Balloon {
        scheme,
        particles: sim.particles.len(),
        surface,
        surface_acceleration: surf_a,
        min_outward_acceleration: min_out,
        interior_acceleration: int_a,
        radius,
        final_positions: sim.particles.x.iter().map(|x| [x[0], x[1]]).collect(),
    })
}
