//! Work-precision of the particle solver: the measured growth rate against the time step
//! (CFL number) and the resolution, and the leapfrog's energy error against the time step.
//!
//! - **Δt**: a periodic block seeded on the fastest mode ([`confirm`]); the fitted rate
//!   differs from the semi-discrete γ by the leapfrog's `−γ³Δt²/24` (plus the fit's floor,
//!   ~1e-5 relative), so the error falls as Δt² until that floor.
//! - **resolution**: the chain's fastest commensurate mode in a block of N cells; the blocks'
//!   wavevector sets `2πm/N` are nested as N doubles, so the predicted rate can only approach
//!   the lattice's exact maximum over the continuous zone, and the measured rate follows it.
//! - **energy**: a finite standing wave (amplitude 1e-2 Δx, no stress) runs ten of its
//!   periods; symmetric SPH conserves `E = Σ ½ m v² + Σ m e(ρ)` exactly in continuous time
//!   (Monaghan 2005, §3.4), so the drift of E relative to the wave's energy is the
//!   leapfrog's: O(Δt²), bounded (Hairer, Lubich & Wanner 2006, ch. IX: a symplectic method
//!   conserves a modified energy).
//!
//! Units: h = c = 1, so the CFL number `cΔt/h` is Δt.

use super::{Curve, WorkPoint, WorkPrecision, curves_over, timed};
use crate::confirm::{ConfirmError, ConfirmSpec, confirm};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::{DensityForm, LinearEos};
use crate::solver::lattice_block::{Mode, periodic_block};
use crate::solver::model::Model;
use crate::solver::simulation::{Simulation, seed_integrated_fields};
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::eigen::growth_rate;

/// The CFL numbers `cΔt/h` of the Δt studies, coarsest first.
fn cfl_numbers(quick: bool) -> Vec<f64> {
    let n = if quick { 3 } else { 5 };
    (0..n).map(|i| 0.4 / 2f64.powi(i)).collect()
}

/// Relative error of the measured growth rate against the semi-discrete γ, per lattice,
/// against the CFL number (cubic spline, q = 1, s = 0.1: chain of 16 cells at k = π, square
/// block of 8 × 8 at its fastest mode).
pub fn dt_study(quick: bool) -> Result<WorkPrecision, ConfirmError> {
    let cases = [
        ((LatticeName::Chain, 16usize), "chain, 16 cells"),
        ((LatticeName::Square, 8), "square, 8 × 8 cells"),
    ];
    let curves = curves_over(&cases, &cfl_numbers(quick), |(lattice, cells), dt| {
        let spec = ConfirmSpec {
            dt: Some(dt),
            ..ConfirmSpec::fluid(KernelName::CubicSpline, lattice, 1.0, cells)
        };
        Ok::<_, ConfirmError>(confirm(&spec, 0.1)?.relative_error.unwrap_or(f64::NAN))
    })?;
    Ok(WorkPrecision {
        name: "cost_solver_dt".into(),
        title: "Measured growth rate against the time step (cubic spline, q = 1, s = 0.1)".into(),
        knob: "CFL number cΔt/h".into(),
        error: "relative error of the measured growth rate".into(),
        reference: "the semi-discrete growth rate γ of the analysis".into(),
        curves,
        // The fit of a finite-amplitude run is good to ~1e-5 relative (confirm's window).
        floor: 3e-5,
        slack: 0.05,
        order: Some(2.0),
    })
}

/// The resolution case: quintic spline, chain, q = 0.8, s = 0.05, whose fastest mode
/// (k ≈ 0.9π/Δx) lies inside the zone.
const RESOLUTION_CASE: (KernelName, f64, f64) = (KernelName::QuinticSpline, 0.8, 0.05);

/// The chain's exact maximum growth rate over `k ∈ (0, π]`: the best of `πj/4096`, refined
/// by golden section to a k-bracket of 1e-12.
fn chain_growth_reference(disp: &LatticeDispersion, s: f64) -> f64 {
    let gamma = |k: f64| growth_rate(disp.modal(&[k, 0.0, 0.0]).at_stress(s)[0][0]);
    let n = 4096;
    let step = std::f64::consts::PI / n as f64;
    let j = (1..=n)
        .max_by(|&a, &b| gamma(a as f64 * step).total_cmp(&gamma(b as f64 * step)))
        .expect("non-empty");
    let (mut a, mut b) = (
        (j as f64 - 1.0) * step,
        ((j as f64 + 1.0) * step).min(std::f64::consts::PI),
    );
    let r = 0.5 * (5f64.sqrt() - 1.0);
    while b - a > 1e-12 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if gamma(c) > gamma(d) {
            b = d;
        } else {
            a = c;
        }
    }
    gamma(0.5 * (a + b)).max(gamma(j as f64 * step))
}

/// Relative error of the growth rate of the fastest mode a chain block of N cells holds,
/// against the lattice's exact maximum, for N = 8 … 256 (`quick`: … 32): measured in the
/// solver, and predicted for that block by the analysis.
pub fn resolution_study(quick: bool) -> Result<WorkPrecision, ConfirmError> {
    let (kernel, spacing, stress) = RESOLUTION_CASE;
    let k1 = Kernel::new(kernel, 1).expect("every kernel exists in 1D");
    let disp = LatticeDispersion::new(&k1, &Lattice::new(LatticeName::Chain), spacing)?;
    let exact = chain_growth_reference(&disp, stress);
    let top = if quick { 32 } else { 256 };
    let cells: Vec<usize> = std::iter::successors(Some(8usize), |n| Some(2 * n))
        .take_while(|&n| n <= top)
        .collect();
    let (mut measured, mut predicted) = (Vec::new(), Vec::new());
    for &n in &cells {
        let (seconds, r) = timed(1, || {
            confirm(
                &ConfirmSpec::fluid(kernel, LatticeName::Chain, spacing, n),
                stress,
            )
        });
        let r = r?;
        let rel = |g: f64| ((g - exact) / exact).abs();
        measured.push(WorkPoint {
            knob: n as f64,
            seconds,
            error: rel(r.measured_growth_rate),
        });
        let (seconds, an) = timed(5, || {
            crate::confirm::BlockAnalysis::new(&ConfirmSpec::fluid(
                kernel,
                LatticeName::Chain,
                spacing,
                n,
            ))
            .map(|a| a.fastest(stress).1)
        });
        predicted.push(WorkPoint {
            knob: n as f64,
            seconds,
            error: rel(growth_rate(an?)),
        });
    }
    Ok(WorkPrecision {
        name: "cost_solver_resolution".into(),
        title: format!(
            "Fastest growth against block size ({kernel}, chain, q = {spacing}, s = {stress})"
        ),
        knob: "cells N".into(),
        error: "relative error of the fastest growth rate".into(),
        reference: format!(
            "the lattice's exact maximum γ = {exact:.15} c/h over the continuous zone (4096-grid, golden section to 1e-12 in k)"
        ),
        curves: vec![
            Curve {
                method: "solver, measured".into(),
                points: measured,
            },
            Curve {
                method: "analysis of the block".into(),
                points: predicted,
            },
        ],
        // Nested blocks never lower the predicted rate; the measured one carries the fit's
        // ~1e-5 relative noise on an error of ~1e-3: 1 %.
        floor: 3e-5,
        slack: 0.01,
        order: None,
    })
}

/// The leapfrog's energy error: a chain of 32 cells (cubic spline, q = 0.8, no stress) with a
/// standing wave `k = 2π·4/32` of amplitude 1e-2 Δx, run for ten of its periods; error
/// `max_t |E(t) − E(0)| / (E(0) − E_rest)` against the CFL number, for summation and
/// continuity density.
pub fn energy_study(quick: bool) -> Result<WorkPrecision, ConfirmError> {
    let (q, cells) = (0.8, 32);
    let kernel = Kernel::new(KernelName::CubicSpline, 1).expect("every kernel exists in 1D");
    let disp = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Chain), q)?;
    let k = std::f64::consts::TAU * 4.0 / cells as f64;
    let omega = disp.modal(&[k, 0.0, 0.0]).at_stress(0.0)[0][0].sqrt();
    let t_end = 10.0 * std::f64::consts::TAU / omega;
    let run = |density: DensityForm, dt: f64| -> Result<f64, ConfirmError> {
        let eos = LinearEos {
            c: 1.0,
            rho0: disp.rho0(),
            sigma0: 0.0,
        };
        let model = Model::fluid(kernel.clone(), 1.0, eos, density);
        let start = |amplitude: f64| -> Result<Simulation, ConfirmError> {
            let mut block = periodic_block(LatticeName::Chain, [cells; 3], q);
            for r in block.particles.rho.iter_mut() {
                *r = disp.rho0();
            }
            let mode = Mode {
                k: [k, 0.0, 0.0],
                e: [1.0, 0.0, 0.0],
                dx: q,
            };
            mode.seed(&mut block, amplitude * q, 0.0);
            seed_integrated_fields(&mut block.particles, &block.domain, &model);
            Ok(Simulation::new(
                block.particles,
                block.domain,
                model.clone(),
            )?)
        };
        let energy = |s: &Simulation| s.kinetic_energy() + s.internal_energy();
        let rest = energy(&start(0.0)?);
        let mut sim = start(1e-2)?;
        let e0 = energy(&sim);
        let mut worst = 0.0f64;
        while sim.time < t_end {
            sim.step(dt)?;
            worst = worst.max((energy(&sim) - e0).abs());
        }
        Ok(worst / (e0 - rest))
    };
    let cases = [
        (DensityForm::Summation, "summation density"),
        (DensityForm::Continuity, "continuity density"),
    ];
    let curves = curves_over(&cases, &cfl_numbers(quick), run)?;
    Ok(WorkPrecision {
        name: "cost_solver_energy".into(),
        title: "Leapfrog energy error against the time step (cubic spline, chain, q = 0.8)".into(),
        knob: "CFL number cΔt/h".into(),
        error: "max |E(t) − E(0)| / wave energy".into(),
        reference: "exact energy conservation of symmetric SPH in continuous time".into(),
        curves,
        // O(Δt²) with no noise above round-off (~1e-13 of the wave's energy).
        floor: 1e-12,
        slack: 0.0,
        order: Some(2.0),
    })
}
