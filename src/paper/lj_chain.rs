//! The Lennard-Jones chain in the solver (the paper's section 5): a periodic nearest-neighbour
//! chain of unit masses stretched to spacing a, seeded with its zone-boundary mode, against
//! the linearised analysis ([`crate::stability::linearised`]).
//!
//! The mode `A0 cos(πj)` is seeded at A0 = 1e-8 a with the velocity `γ A0 cos(πj)` of the
//! growing eigenmode (γ from the linearised D(π)); the growth rate is fitted while
//! `4 A0 ≤ A ≤ 1e-4 a` ([`crate::solver::growth`]). The run continues to t = 40 to record the
//! closest pair: below the inflection the chain stays uniform, above it clumps into pairs.

use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::potential::Potential;
use crate::scheme::{DensityForm, LinearEos};
use crate::solver::growth::fit_growth;
use crate::solver::lattice_block::{Mode, periodic_block};
use crate::solver::model::{Model, StepError};
use crate::solver::simulation::Simulation;
use crate::stability::dispersion::StabilityError;
use crate::stability::linearised::LinearisedDispersion;

/// Particles in the chain.
pub const CELLS: usize = 32;
/// Time step (units of the potential's time, ε = m = r_eq = 1).
pub const DT: f64 = 0.005;
/// Simulated time.
pub const T_END: f64 = 40.0;

/// One chain run.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainRun {
    /// Spacing a (units of the equilibrium spacing).
    pub spacing: f64,
    /// Linearised growth rate of the zone-boundary mode.
    pub predicted_growth_rate: f64,
    /// Fitted in the solver (0 when the mode did not grow).
    pub measured_growth_rate: f64,
    /// Closest pair over the run, in units of a.
    pub closest_pair: f64,
}

/// A failed chain run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// The linearisation failed (a spacing out of range).
    #[error(transparent)]
    Analysis(#[from] StabilityError),
    /// The simulation stopped.
    #[error(transparent)]
    Step(#[from] StepError),
}

/// Runs the chain of `potential` at spacing `a`.
pub fn lj_chain(potential: Potential, a: f64) -> Result<ChainRun, ChainError> {
    let k = [std::f64::consts::PI, 0.0, 0.0];
    let lin = LinearisedDispersion::potential(potential, &Lattice::new(LatticeName::Chain), a)?;
    let gamma = lin.growth_rate(&lin.omega2(&k)?);
    let kernel = Kernel::new(KernelName::CubicSpline, 1).expect("1D");
    // The kernel only sets the neighbour radius κh = the cut-off.
    let h = potential.cutoff / kernel.support();
    let eos = LinearEos {
        c: 0.0,
        rho0: 1.0,
        sigma0: 0.0,
    };
    let model = Model {
        potential: Some(potential),
        ..Model::fluid(kernel, h, eos, DensityForm::Summation)
    };
    let mut block = periodic_block(LatticeName::Chain, [CELLS; 3], a);
    block.particles.m = vec![1.0; CELLS];
    let mode = Mode {
        k,
        e: [1.0, 0.0, 0.0],
        dx: a,
    };
    let a0 = 1e-8 * a;
    mode.seed(&mut block, a0, gamma);
    let sites = block.sites.clone();
    let mut sim = Simulation::new(block.particles, block.domain, model)?;
    let mut history = vec![(0.0, a0)];
    let mut closest = f64::INFINITY;
    let steps = (T_END / DT).round() as u64;
    let mut linear = true;
    for _ in 0..steps {
        sim.step(DT)?;
        if linear {
            // The fit sees the linear stage only (the amplitude may pass through the window
            // again once the chain has clumped).
            let amp = mode.amplitude(&sim.particles, &sim.domain, &sites);
            history.push((sim.time, amp));
            linear = amp.abs() < 1e-3 * a;
        }
        let x: Vec<f64> = sim.particles.x.iter().map(|x| x[0]).collect();
        for i in 0..CELLS {
            let d = sim
                .domain
                .separation(&[x[i], 0.0, 0.0], &[x[(i + 1) % CELLS], 0.0, 0.0])[0]
                .abs();
            closest = closest.min(d / a);
        }
    }
    let fit = fit_growth(&history, a0, 1e-4 * a);
    Ok(ChainRun {
        spacing: a,
        predicted_growth_rate: gamma,
        measured_growth_rate: fit.map_or(0.0, |f| f.rate.max(0.0)),
        closest_pair: closest,
    })
}
