//! Numerically hard cases of the solver: coincident and nearly coincident particles.
//! (The analysis' hard cases, k → 0 and the leapfrog at ωΔt = 2, are in tests/stability.rs.)

use sphstab::kernel::{Kernel, KernelName};
use sphstab::scheme::{DensityForm, LinearEos};
use sphstab::solver::model::{COINCIDENT, Model, StepError};
use sphstab::solver::neighbours::NeighbourList;
use sphstab::solver::particles::{Domain, Particles};
use sphstab::solver::simulation::Simulation;

/// A 1D chain of unit spacing on an open axis with extra particles at the given positions.
fn chain(extra: &[f64]) -> (Particles, Domain) {
    let mut p = Particles::empty(1);
    for x in (0..10).map(f64::from).chain(extra.iter().copied()) {
        p.x.push([x, 0.0, 0.0]);
        p.v.push([0.0; 3]);
        p.m.push(1.0);
        p.rho.push(1.0);
        p.sigma.push(0.0);
    }
    let domain = Domain {
        dim: 1,
        length: [20.0, 1.0, 1.0],
        periodic: [false; 3],
    };
    (p, domain)
}

fn model(h: f64) -> Model {
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let eos = LinearEos {
        c: 1.0,
        rho0: 1.0,
        sigma0: 0.0,
    };
    Model::fluid(kernel, h, eos, DensityForm::Summation)
}

/// Two particles at the same place: the pair factor W'(r)/r is its r → 0 limit W''(0)
/// (cubic spline in 1D: W''(0) = −2 σ/h³ with σ = 2/3), not 0/0.
#[test]
fn coincident_particles_get_the_limit_of_w_prime_over_r_not_nan() {
    let (p, domain) = chain(&[4.0]);
    let h = 1.3;
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let list = NeighbourList::build_for(&p, &domain, &kernel, h);
    let (r, i, j) = list.min_distance().unwrap();
    assert_eq!((r, i.min(j), i.max(j)), (0.0, 4, 10));
    // W(q) = (2/3)(1 − 3q²/2 + 3q³/4) on [0, 1]: W''(0) = (2/3)(−3)/h³.
    let exact = -2.0 / h.powi(3);
    let pair = list.of(4).iter().find(|n| n.j == 10).unwrap();
    assert!(
        (pair.dwr - exact).abs() <= 1e-15 * exact.abs(),
        "{}",
        pair.dwr
    );
    for i in 0..11 {
        assert!(
            list.of(i)
                .iter()
                .all(|n| n.w.is_finite() && n.dwr.is_finite())
        );
    }
}

/// Particles closer than 1e-12 h are refused with a message naming both, at the start; just
/// above the threshold the run starts and its forces are finite.
#[test]
fn nearly_coincident_particles_are_refused_with_a_clear_diagnostic() {
    let h = 1.3;
    let (p, domain) = chain(&[4.0 + 1e-13 * h]);
    let Err(err) = Simulation::new(p, domain, model(h)) else {
        panic!("particles 1e-13 h apart must be refused")
    };
    match &err {
        StepError::Coincident {
            step,
            i,
            j,
            distance,
        } => {
            assert_eq!((*step, *i, *j), (0, 4, 10));
            assert!(*distance < COINCIDENT && *distance > 0.0);
        }
        e => panic!("not a coincidence diagnostic: {e}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("particles 4 and 10") && text.contains("closer than"),
        "{text}"
    );
    let (p, domain) = chain(&[4.0 + 1e-11 * h]);
    let mut sim = Simulation::new(p, domain, model(h)).expect("1e-11 h apart runs");
    sim.step(0.01).unwrap();
    assert!(sim.particles.x.iter().all(|x| x[0].is_finite()));
}
