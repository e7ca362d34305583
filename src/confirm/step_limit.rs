//! An integrator's stable step, confirmed in the solver: stable at 0.99 of the limit the
//! analysis gives, growing at 1.01 by the growth per step it predicts.
//!
//! On a periodic block (the lattices of [`super::ConfirmSpec`], h = c = 1, SPH with summation
//! density and symmetric momentum, σ0 = s ρ0c²) the stiffest commensurate Bloch mode `k*`
//! (the largest eigenvalue `ω*²` of D(k) over the block's wavevectors, polarisation `e`) sets
//! the limit `Δt* = θ_c/ω*` ([`crate::stability::integrators::critical_omega_dt`]). The block
//! is seeded with `A0 cos(k*·R) e` at rest and run with `Δt = f Δt*` for each fraction `f` of
//! [`STEP_FRACTIONS`]; integrators without a stable step (rk2, epec) run once at
//! `Δt = 0.25/ω*`.
//!
//! The seeded standing wave stays in the two-dimensional space of the mode's amplitude `A`
//! (the displacement projected on `cos(k*·R) e`) and velocity amplitude `B`, on which one step
//! of any integrator is a linear map `G`. The measured growth per step is the largest `|λ|` of
//! the `G` fitted to the run by least squares, `Y_{n+1} ≈ G Y_n` for `Y = (A, B/ω*)`, each
//! equation weighted by `1/|Y_n|²` so that the first steps (where both of G's eigenvectors are
//! present) weigh as much as the last. The prediction is the same `|λ|` of the analysis'
//! scalar map ([`crate::stability::integrators::scalar_growth`]). The run stops once
//! `|A| > 1e-4 Δx`, once `|Y|` has decayed below `1e-4 A0`, or after [`STEPS`] steps.
//!
//! Choose a spacing that puts no neighbour on a knot of the kernel (the cubic spline at
//! `q = 1` has its first neighbour at its knot `r = h`, where `W'''` jumps): there the force is
//! not analytic in the displacement, its second-order term changes with the sign of `δr`, and
//! the growth per step departs from the linear one at first order in the amplitude (by
//! 1e-3 at `A = 2e-5 Δx` on the cubic spline, kick-drift-kick at 1.01 of the limit, against
//! `2e-6` at `q = 0.8`).

use serde::Serialize;

use super::{BlockAnalysis, ConfirmError, ConfirmSpec};
use crate::integrator::IntegratorName;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{LatticeName, Vec3};
use crate::scheme::{DensityForm, LinearEos};
use crate::solver::lattice_block::{Mode, periodic_block};
use crate::solver::model::Model;
use crate::solver::simulation::Simulation;
use crate::stability::integrators::{critical_omega_dt, scalar_growth};
use crate::stability::timestep::GROWING_TOLERANCE;

/// The fractions of the analysis' limit the solver runs at.
pub const STEP_FRACTIONS: [f64; 2] = [0.99, 1.01];

/// The Courant number `ω*Δt` of the single run of an integrator without a stable step.
pub const UNSTABLE_INTEGRATOR_COURANT: f64 = 0.25;

/// Most steps of one run.
pub const STEPS: u64 = 400;

/// Seeded amplitude, in units of Δx.
const SEED: f64 = 1e-6;
/// Largest amplitude of the fit, in units of Δx: the relative nonlinear change of the growth
/// per step there is of order `(k A)² < 1e-6` (where no neighbour sits on a knot of the
/// kernel; module docs).
const LINEAR_LIMIT: f64 = 1e-4;
/// Smallest `|Y|` of the fit, in units of the seed: a decaying run stops there, 1e4 above the
/// round-off of the amplitudes (1e-16 × 30 Δx against `A0 = 1e-6 Δx`: 3e-9 A0).
const DECAYED: f64 = 1e-4;

/// What to confirm.
#[derive(Clone, Copy, Debug)]
pub struct StepLimitSpec {
    /// Kernel.
    pub kernel: KernelName,
    /// Lattice: chain, square or sc.
    pub lattice: LatticeName,
    /// Spacing q = Δx/h.
    pub spacing: f64,
    /// Background stress s = σ0/(ρ0c²); no mode may grow (`ω² ≥ −1e-12 ω*²`).
    pub stress: f64,
    /// Cells per axis of the periodic block.
    pub cells: usize,
    /// The integrator.
    pub integrator: IntegratorName,
}

/// One run (JSON keys are part of `confirm --step-limit --format json`).
#[derive(Clone, Debug, Serialize)]
pub struct StepRun {
    /// `Δt / Δt*` (none for an integrator without a stable step).
    pub fraction: Option<f64>,
    /// The step (units h/c).
    pub dt: f64,
    /// `ω*Δt`.
    pub omega_dt: f64,
    /// The analysis' largest `|λ|` of one step.
    pub predicted_growth_per_step: f64,
    /// The largest `|λ|` of the map fitted to the run.
    pub measured_growth_per_step: f64,
    /// Whether the run is stable (`measured ≤ 1 + 1e-6`).
    pub stable: bool,
    /// Steps run.
    pub steps: u64,
    /// The largest `|A|` over the run, in units of the seed `A0`.
    pub max_amplitude: f64,
}

/// Tolerance above 1 of a measured growth per step counted stable: the fit resolves `|λ|` to
/// the relative precision of the amplitudes, about 1e-9 at `A0 = 1e-6 Δx` on a block of tens
/// of Δx (round-off of the positions, 1e-16 × 30 Δx / A0), far below 1e-6.
pub const MEASURED_STABLE: f64 = 1e-6;

/// The confirmation (JSON keys are part of `confirm --step-limit --format json`).
#[derive(Clone, Debug, Serialize)]
pub struct StepLimitResult {
    /// The integrator.
    pub integrator: IntegratorName,
    /// The stiffest commensurate wavevector (units 1/Δx).
    pub k: Vec<f64>,
    /// Its `ω*²` (c²/h²).
    pub omega2: f64,
    /// The integrator's critical `ωΔt` (none: no stable step).
    pub critical_omega_dt: Option<f64>,
    /// The analysis' largest stable step `Δt* = θ_c/ω*` (units h/c), none without one.
    pub stable_dt: Option<f64>,
    /// The runs.
    pub runs: Vec<StepRun>,
}

/// Runs the confirmation (module docs).
pub fn confirm_step_limit(spec: &StepLimitSpec) -> Result<StepLimitResult, ConfirmError> {
    let block_spec = ConfirmSpec::fluid(spec.kernel, spec.lattice, spec.spacing, spec.cells);
    let an = BlockAnalysis::new(&block_spec)?;
    let (k, omega2, e) = an.stiffest(spec.stress);
    // Marginal modes (ω² = 0 to round-off, the transverse branches at s = 0) do not grow
    // exponentially; the criterion is the timestep report's.
    if omega2.is_nan() || omega2 <= 0.0 || an.fastest(spec.stress).1 < -GROWING_TOLERANCE * omega2 {
        return Err(ConfirmError::NotStable {
            stress: spec.stress,
        });
    }
    let omega = omega2.sqrt();
    let theta = critical_omega_dt(spec.integrator);
    let runs = match theta {
        Some(t) => STEP_FRACTIONS
            .iter()
            .map(|&f| run(spec, &an, k, e, omega, Some(f), f * t / omega))
            .collect::<Result<Vec<_>, _>>()?,
        None => vec![run(
            spec,
            &an,
            k,
            e,
            omega,
            None,
            UNSTABLE_INTEGRATOR_COURANT / omega,
        )?],
    };
    Ok(StepLimitResult {
        integrator: spec.integrator,
        k: k[..spec.lattice.dim()].to_vec(),
        omega2,
        critical_omega_dt: theta,
        stable_dt: theta.map(|t| t / omega),
        runs,
    })
}

fn run(
    spec: &StepLimitSpec,
    an: &BlockAnalysis,
    k: Vec3,
    e: Vec3,
    omega: f64,
    fraction: Option<f64>,
    dt: f64,
) -> Result<StepRun, ConfirmError> {
    let q = spec.spacing;
    let dim = spec.lattice.dim();
    let mut block = periodic_block(spec.lattice, [spec.cells; 3], q);
    let mode = Mode { k, e, dx: q };
    let a0 = SEED * q;
    mode.seed(&mut block, a0, 0.0);
    let rho0 = an.rho0();
    let eos = LinearEos {
        c: 1.0,
        rho0,
        sigma0: spec.stress * rho0,
    };
    let kernel = Kernel::new(spec.kernel, dim).expect("dimension 1..=3");
    let model = Model {
        integrator: spec.integrator,
        ..Model::fluid(kernel, 1.0, eos, DensityForm::Summation)
    };
    let sites = block.sites.clone();
    let mut sim = Simulation::new(block.particles, block.domain, model)?;
    let state = |sim: &Simulation| {
        let a = mode.amplitude(&sim.particles, &sim.domain, &sites);
        let b = mode.velocity_amplitude(&sim.particles, &sites);
        [a, b / omega]
    };
    let mut history = vec![state(&sim)];
    while sim.step < STEPS {
        sim.step(dt)?;
        let y = state(&sim);
        history.push(y);
        if y[0].abs() > LINEAR_LIMIT * q || y[0].hypot(y[1]) < DECAYED * a0 {
            break;
        }
    }
    let measured = fitted_growth(&history);
    let max_amplitude = history.iter().map(|y| y[0].abs()).fold(0.0, f64::max) / a0;
    Ok(StepRun {
        fraction,
        dt,
        omega_dt: omega * dt,
        predicted_growth_per_step: scalar_growth(spec.integrator, omega * omega, dt),
        measured_growth_per_step: measured,
        stable: measured <= 1.0 + MEASURED_STABLE,
        steps: sim.step,
        max_amplitude,
    })
}

/// The largest `|λ|` of the `2 × 2` map `G` fitted to `Y_{n+1} ≈ G Y_n` by least squares with
/// weights `1/|Y_n|²`: `G = (Σ w Y_{n+1} Y_nᵀ)(Σ w Y_n Y_nᵀ)⁻¹`, whose eigenvalues have
/// `|λ| = √det G` for a complex pair, else `(|tr G| + √(tr² − 4 det))/2`.
pub fn fitted_growth(history: &[[f64; 2]]) -> f64 {
    let (mut p, mut m) = ([[0.0; 2]; 2], [[0.0; 2]; 2]);
    for pair in history.windows(2) {
        let (y, z) = (pair[0], pair[1]);
        let w = 1.0 / (y[0] * y[0] + y[1] * y[1]);
        for i in 0..2 {
            for j in 0..2 {
                p[i][j] += w * z[i] * y[j];
                m[i][j] += w * y[i] * y[j];
            }
        }
    }
    let det_m = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let inv = [
        [m[1][1] / det_m, -m[0][1] / det_m],
        [-m[1][0] / det_m, m[0][0] / det_m],
    ];
    let g: [[f64; 2]; 2] =
        std::array::from_fn(|i| std::array::from_fn(|j| p[i][0] * inv[0][j] + p[i][1] * inv[1][j]));
    let t = g[0][0] + g[1][1];
    let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
    let disc = t * t - 4.0 * det;
    if disc < 0.0 {
        det.sqrt()
    } else {
        0.5 * (t.abs() + disc.sqrt())
    }
}
