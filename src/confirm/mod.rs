//! Confirmation: the growth rate and onset stress the analysis predicts, measured in the solver.
//!
//! A periodic block of the lattice is seeded with a real standing wave `A0 cos(k·R) e` (k
//! commensurate with the block, `e` the polarisation of the smallest eigenvalue of D(k)) and,
//! for a growing mode, the velocity `γ A0 cos(k·R) e`, so that it starts on the growing
//! eigenmode. The solver runs the same equations (h = 1, c = 1, Δx = q, ρ0 the lattice's
//! summation density, σ0 = s ρ0 c²) with the leapfrog at a step Δt, and the growth rate is
//! fitted to the mode's amplitude ([`crate::solver::growth`]) while `4 A0 ≤ A ≤ 1e-4 Δx`.
//! The leapfrog itself grows the mode at `ln λ / Δt` with `λ = x + √(x² − 1)`,
//! `x = 1 + γ²Δt²/2`, which differs from γ by `−γ³Δt²/24`: both are reported, and the rate
//! `ln|λ|/Δt` of the integrator the spec names ([`crate::integrator`]; the leapfrog's by
//! default). [`step_limit`] confirms an integrator's stable step.

pub mod damping;
pub mod step_limit;
pub mod total_lagrangian;

use rayon::prelude::*;
use serde::Serialize;

use crate::integrator::IntegratorName;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::Mat3;
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::scheme::grad_h::{GradH, Smoothing};
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{
    ArtificialStress, DensityForm, Elastic, LinearEos, MomentumName, TransportVelocity,
};
use crate::solver::growth::fit_growth;
use crate::solver::lattice_block::{Mode, periodic_block};
use crate::solver::model::{Model, StepError};
use crate::solver::simulation::{Simulation, seed_integrated_fields};
use crate::stability::dispersion::{LatticeDispersion, StabilityError};
use crate::stability::eigen::{eigenvalues_small, eigenvector_2x2, growth_rate};
use crate::stability::grad_h::GradHDispersion;
use crate::stability::integrators::scalar_growth;
use crate::stability::linearised::{LinearisedDispersion, SchemeChoice};
use crate::stability::transport::transport_block;

/// What to confirm.
#[derive(Clone, Debug)]
pub struct ConfirmSpec {
    /// Kernel.
    pub kernel: KernelName,
    /// Lattice: chain, square or sc (rectangular primitive cells).
    pub lattice: LatticeName,
    /// Spacing q = Δx/h.
    pub spacing: f64,
    /// Cells per axis of the periodic block.
    pub cells: usize,
    /// Momentum form.
    pub momentum: MomentumName,
    /// Density evaluation.
    pub density: DensityForm,
    /// Leapfrog step; default `0.05 / max(γ, ω_max)`.
    pub dt: Option<f64>,
    /// The mode to seed (units 1/Δx); default the fastest commensurate mode.
    pub mode: Option<Vec3>,
    /// Run a 1D elastic bar (Hooke, `dσ/dt = E ∂v/∂x`, E = ρ0 c²) instead of the fluid: to
    /// first order the same D(k) as the fluid with continuity density (see
    /// [`crate::scheme::elastic`]).
    pub bar: bool,
    /// Shape-function scheme (other than `sph`: the chain only, predicted by the linearised
    /// analysis).
    pub scheme: ShapeScheme,
    /// Artificial stress `(ε, n)` with `Δp = Δx` (predicted by the linearised analysis).
    pub artificial_stress: Option<(f64, i32)>,
    /// The solver's time integrator.
    pub integrator: IntegratorName,
    /// The transport-velocity formulation's background pressure `p_b` (units ρ0c²; chain,
    /// kick-drift-kick): predicted by [`crate::stability::transport`] at the run's Δt.
    pub transport: Option<f64>,
    /// Fixed h, or grad-h (the fluid with summation density and scheme sph; the block's own
    /// η = (ρ0/m)^{1/d}, predicted by [`crate::stability::grad_h`]).
    pub smoothing: Smoothing,
}

/// Most solver runs of one stress sweep (`--sweep-stress`; each up to 50 000 steps).
pub const MAX_SWEEP_RUNS: usize = 1000;

impl ConfirmSpec {
    /// The checks across inputs, as one line naming the CLI's flags: the block within the
    /// solver's particle limit ([`crate::limits::check_cells`]), the spacing within the
    /// neighbour limit ([`crate::limits::check_neighbours`]), and at most [`MAX_SWEEP_RUNS`]
    /// runs in `sweep` (the stresses of a sweep, if one is asked for).
    pub fn check_inputs(&self, sweep: Option<usize>) -> Result<(), crate::limits::LimitError> {
        let cells = u32::try_from(self.cells).unwrap_or(u32::MAX);
        crate::limits::check_cells(
            "--cells",
            cells,
            self.lattice,
            crate::scene::MAX_PARTICLES as u64,
            "the solver's particle limit",
        )?;
        crate::limits::check_neighbours(
            "--spacing",
            self.spacing,
            crate::poly::to_f64(&self.kernel.support()),
            &format!("the {} support", self.kernel),
            self.lattice,
        )?;
        match sweep {
            Some(n) if n > MAX_SWEEP_RUNS => Err(crate::limits::LimitError(format!(
                "--sweep-stress with N = {n} solver runs is out of range: more than the limit \
                 {MAX_SWEEP_RUNS} (expected N in 1..={MAX_SWEEP_RUNS})"
            ))),
            _ => Ok(()),
        }
    }

    /// The default confirmation: the fluid with symmetric momentum and summation density, SPH
    /// shape functions, no artificial stress, the fastest commensurate mode, the default step.
    pub fn fluid(kernel: KernelName, lattice: LatticeName, spacing: f64, cells: usize) -> Self {
        ConfirmSpec {
            kernel,
            lattice,
            spacing,
            cells,
            momentum: MomentumName::Symmetric,
            density: DensityForm::Summation,
            dt: None,
            mode: None,
            bar: false,
            scheme: ShapeScheme::Sph,
            artificial_stress: None,
            integrator: IntegratorName::KickDriftKick,
            transport: None,
            smoothing: Smoothing::Fixed,
        }
    }
}

/// Errors of a confirmation run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfirmError {
    /// The analysis failed (bad spacing, …).
    #[error(transparent)]
    Analysis(#[from] StabilityError),
    /// The simulation stopped on a non-finite value.
    #[error(transparent)]
    Solver(#[from] StepError),
    /// A lattice the periodic block cannot be built from.
    #[error("the confirmation runs on the one-site lattices chain, square and sc (got {0})")]
    Lattice(String),
    /// The elastic bar on a lattice that is not the chain.
    #[error("the elastic bar runs on the chain lattice only (got {0})")]
    BarNeedsChain(String),
    /// A mode that does not fit the block.
    #[error(
        "mode k = {k:?} does not fit a block of {cells} cells (k·N/2π must be an integer on every axis)"
    )]
    ModeDoesNotFit { k: Vec3, cells: usize },
    /// A scheme other than sph, or artificial stress, off the chain.
    #[error("the scheme {0} and artificial stress are confirmed on the chain lattice only")]
    SchemeNeedsChain(ShapeScheme),
    /// A step-limit confirmation at a stress where a mode grows.
    #[error(
        "the stable step is confirmed where every mode is stable, and a mode grows at stress \
         {stress}: choose a stress at which no mode grows"
    )]
    NotStable { stress: f64 },
    /// The block is too small for the kernel.
    #[error(
        "a block of {cells} cells at spacing {spacing} is shorter than twice the kernel support \
         {support}: use more cells"
    )]
    BlockTooSmall {
        cells: usize,
        spacing: f64,
        support: f64,
    },
    /// The transport velocity off the chain or with another integrator.
    #[error(
        "the transport velocity is confirmed on the chain lattice with the kick-drift-kick \
         integrator"
    )]
    TransportNeedsChain,
    /// grad-h with what it does not take.
    #[error(
        "--smoothing grad-h is confirmed on the fluid with summation density, scheme sph and \
         the symmetric form, without artificial stress or the transport velocity"
    )]
    GradHCombination,
    /// A damping confirmation's wave index outside `1..N/2`.
    #[error(
        "the wave index {wave} is outside 1..{cells}/2 (k = 2π n/N must lie strictly inside \
         the zone)"
    )]
    BadWave { wave: usize, cells: usize },
}

/// Predicted against measured growth of one mode (JSON keys are a contract).
#[derive(Clone, Debug, Serialize)]
pub struct ConfirmResult {
    /// Wavevector (units 1/Δx).
    pub k: Vec<f64>,
    /// Stress s.
    pub stress: f64,
    /// The semi-discrete growth rate of the analysis (units c/h).
    pub predicted_growth_rate: f64,
    /// The growth rate of the leapfrog (kick-drift-kick) at this Δt, `ln λ/Δt`.
    pub predicted_leapfrog_rate: f64,
    /// The integrator run.
    pub integrator: IntegratorName,
    /// The growth rate of that integrator at this Δt, `ln |λ|/Δt` with `|λ|` the growth per
    /// step of its scalar map ([`crate::stability::integrators::scalar_growth`]).
    pub predicted_discrete_rate: f64,
    /// Fitted in the simulation (0 if the mode did not grow).
    pub measured_growth_rate: f64,
    /// `|measured − predicted| / predicted` (null for a stable mode).
    pub relative_error: Option<f64>,
    /// Step used.
    pub dt: f64,
    /// Steps run.
    pub steps: u64,
    /// Particles.
    pub particles: usize,
    /// Fit window `[t_start, t_end]` (null if no fit).
    pub window: Option<[f64; 2]>,
    /// The transport velocity's background pressure (units ρ0c²); then the predicted rate is
    /// the transport state space's at this Δt, and the leapfrog and discrete rates repeat it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transport_velocity: Option<f64>,
    /// With grad-h, the block's η = (ρ0/m)^{1/d}.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eta: Option<f64>,
}

/// Commensurate wavevectors of a block of `n` cells: `2π m/n` per axis, without k = 0.
fn commensurate(dim: usize, n: usize) -> Vec<Vec3> {
    let tau = std::f64::consts::TAU;
    let total = n.pow(dim as u32);
    (1..total)
        .map(|mut idx| {
            let mut k = [0.0; 3];
            for c in k.iter_mut().take(dim) {
                *c = tau * (idx % n) as f64 / n as f64;
                idx /= n;
            }
            k
        })
        .collect()
}

/// Largest eigenvalue of D and its unit polarisation: the smallest of −D.
fn stiffest(d: &Mat3, dim: usize) -> (f64, Vec3) {
    let minus: Mat3 = std::array::from_fn(|i| std::array::from_fn(|j| -d[i][j]));
    let (w2, e) = softest(&minus, dim);
    (-w2, e)
}

/// Smallest eigenvalue of D and its unit polarisation.
fn softest(d: &Mat3, dim: usize) -> (f64, Vec3) {
    match dim {
        1 => (d[0][0], [1.0, 0.0, 0.0]),
        2 => {
            let l = eigenvalues_small(d, 2)[0];
            let e = eigenvector_2x2(d[0][0], d[0][1], d[1][1], l, true);
            (l, [e[0], e[1], 0.0])
        }
        _ => {
            let eig = nalgebra::Matrix3::from_fn(|i, j| d[i][j]).symmetric_eigen();
            let c = eig.eigenvalues.imin();
            let e = eig.eigenvectors.column(c);
            (eig.eigenvalues[c], [e[0], e[1], e[2]])
        }
    }
}

/// The analysis of a block: lattice sums, and the fastest commensurate mode at stress s.
pub struct BlockAnalysis {
    disp: LatticeDispersion,
    /// The scheme to linearise, when the closed form does not apply.
    linearised: Option<(Kernel, SchemeChoice)>,
    /// With grad-h, the kernel of its closed form ([`GradHDispersion`]).
    grad_h: Option<Kernel>,
    lattice: Lattice,
    spacing: f64,
    ks: Vec<Vec3>,
    dim: usize,
}

impl BlockAnalysis {
    /// Sums for the spec's kernel, lattice, spacing and block.
    pub fn new(spec: &ConfirmSpec) -> Result<Self, ConfirmError> {
        // The block's analysis sums over one site per conventional cell.
        if spec.lattice.sites_per_cell() != 1 {
            return Err(ConfirmError::Lattice(spec.lattice.to_string()));
        }
        let dim = spec.lattice.dim();
        let kernel = Kernel::new(spec.kernel, dim).expect("dimension 1..=3");
        if (spec.cells as f64) * spec.spacing <= 2.0 * kernel.support() {
            return Err(ConfirmError::BlockTooSmall {
                cells: spec.cells,
                spacing: spec.spacing,
                support: kernel.support(),
            });
        }
        let lattice = Lattice::new(spec.lattice);
        let disp = LatticeDispersion::new(&kernel, &lattice, spec.spacing)?;
        let linearised = (spec.scheme != ShapeScheme::Sph || spec.artificial_stress.is_some())
            .then(|| {
                let choice = SchemeChoice {
                    scheme: spec.scheme,
                    momentum: spec.momentum,
                    artificial_stress: spec.artificial_stress,
                    smoothing: Smoothing::Fixed,
                };
                (kernel.clone(), choice)
            });
        let grad_h = match spec.smoothing {
            Smoothing::Fixed => None,
            Smoothing::GradH => {
                if spec.bar
                    || spec.scheme != ShapeScheme::Sph
                    || spec.artificial_stress.is_some()
                    || spec.transport.is_some()
                    || spec.density != DensityForm::Summation
                    || spec.momentum != MomentumName::Symmetric
                {
                    return Err(ConfirmError::GradHCombination);
                }
                Some(kernel.clone())
            }
        };
        if let Some((kernel, choice)) = &linearised {
            if dim != 1 {
                return Err(ConfirmError::SchemeNeedsChain(spec.scheme));
            }
            // Validates the shape functions once; other stresses change σ0 only.
            LinearisedDispersion::continuum(kernel, &lattice, spec.spacing, 0.0, *choice)?;
        }
        Ok(BlockAnalysis {
            disp,
            linearised,
            grad_h,
            lattice,
            spacing: spec.spacing,
            ks: commensurate(dim, spec.cells),
            dim,
        })
    }

    /// `D(k)` at stress s for every commensurate k (the closed form, or the real part of the
    /// linearised chain's, whose imaginary part vanishes on the symmetric chain).
    fn matrices(&self, s: f64, ks: &[Vec3]) -> Vec<Mat3> {
        if let Some(kernel) = &self.grad_h {
            let d = GradHDispersion::new(kernel, &self.lattice, self.spacing, s)
                .expect("the spacing was validated by the fixed-h sums");
            return ks
                .iter()
                .map(|k| {
                    let m = d.matrix(k);
                    std::array::from_fn(|a| std::array::from_fn(|b| 0.5 * (m[a][b] + m[b][a])))
                })
                .collect();
        }
        match &self.linearised {
            None => ks.iter().map(|k| self.disp.modal(k).at_stress(s)).collect(),
            Some((kernel, choice)) => {
                let lin = LinearisedDispersion::continuum(
                    kernel,
                    &self.lattice,
                    self.spacing,
                    s,
                    *choice,
                )
                .expect("validated in BlockAnalysis::new: σ0 does not change the shape functions");
                ks.iter()
                    .map(|k| {
                        let mut d = [[0.0; 3]; 3];
                        d[0][0] = lin.matrix(k)[0][0].re;
                        d
                    })
                    .collect()
            }
        }
    }

    /// `(ω²_min, polarisation)` at k and stress s.
    pub fn mode_at(&self, k: &Vec3, s: f64) -> (f64, Vec3) {
        softest(&self.matrices(s, std::slice::from_ref(k))[0], self.dim)
    }

    /// The commensurate mode with the smallest ω² at stress s: `(k, ω², e)`.
    pub fn fastest(&self, s: f64) -> (Vec3, f64, Vec3) {
        self.ks
            .iter()
            .zip(self.matrices(s, &self.ks))
            .map(|(k, d)| {
                let (w2, e) = softest(&d, self.dim);
                (*k, w2, e)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a block has modes")
    }

    /// The commensurate mode with the largest ω² at stress s: `(k, ω², e)`.
    pub fn stiffest(&self, s: f64) -> (Vec3, f64, Vec3) {
        self.ks
            .iter()
            .zip(self.matrices(s, &self.ks))
            .map(|(k, d)| {
                let (w2, e) = stiffest(&d, self.dim);
                (*k, w2, e)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a block has modes")
    }

    /// The largest ω over the commensurate modes at stress s (for the step size).
    pub fn omega_max(&self, s: f64) -> f64 {
        self.matrices(s, &self.ks)
            .iter()
            .map(|d| eigenvalues_small(d, self.dim))
            .map(|e| e[..self.dim].iter().copied().fold(0.0, f64::max))
            .fold(0.0, f64::max)
            .sqrt()
    }

    /// The equilibrium density ρ0.
    pub fn rho0(&self) -> f64 {
        self.disp.rho0()
    }
}

/// Most steps one confirmation run may take: a mode growing too slowly to leave the seed
/// within this many steps is reported as not measured (measured rate 0).
pub const MAX_CONFIRM_STEPS: u64 = 50_000;

/// Seeded amplitude, in units of Δx.
const SEED: f64 = 1e-8;
/// Largest amplitude in the fit window, in units of Δx.
const LINEAR_LIMIT: f64 = 1e-4;

/// Runs one confirmation at stress `s`.
pub fn confirm(spec: &ConfirmSpec, s: f64) -> Result<ConfirmResult, ConfirmError> {
    if spec.bar && spec.lattice != LatticeName::Chain {
        return Err(ConfirmError::BarNeedsChain(spec.lattice.to_string()));
    }
    let an = BlockAnalysis::new(spec)?;
    let (k, w2, e) = match spec.mode {
        Some(k) => {
            let (w2, e) = an.mode_at(&k, s);
            (k, w2, e)
        }
        None => an.fastest(s),
    };
    let dim = spec.lattice.dim();
    let q = spec.spacing;
    let plain_gamma = growth_rate(w2);
    let dt = spec
        .dt
        .unwrap_or_else(|| 0.05 / plain_gamma.max(an.omega_max(s)).max(1e-12));
    // With the transport velocity the chain's mode obeys λ² − Tλ + ω² = 0
    // ([`crate::stability::transport`]): the growing root and the seed's velocity (λ − T) u.
    let (gamma, seed_rate) = match spec.transport {
        None => (plain_gamma, plain_gamma),
        Some(pb) => {
            if dim != 1 || spec.integrator != IntegratorName::KickDriftKick {
                return Err(ConfirmError::TransportNeedsChain);
            }
            let t = transport_block(&an.disp.modal(&k), pb, dt)[0][0];
            let disc = 0.25 * t * t - w2;
            let lambda = 0.5 * t + disc.max(0.0).sqrt();
            if disc >= 0.0 && lambda > 0.0 {
                (lambda, lambda - t)
            } else {
                (0.0, 0.0)
            }
        }
    };
    let mut block = periodic_block(spec.lattice, [spec.cells; 3], q);
    let mode = Mode { k, e, dx: q };
    if !mode.fits(&block.domain) {
        return Err(ConfirmError::ModeDoesNotFit {
            k,
            cells: spec.cells,
        });
    }
    let a0 = SEED * q;
    mode.seed(&mut block, a0, seed_rate);
    let rho0 = an.rho0();
    let kernel = Kernel::new(spec.kernel, dim).expect("dimension 1..=3");
    for r in block.particles.rho.iter_mut() {
        *r = rho0;
    }
    // The bar's stress is all deviatoric (the equation of state's c is zero in 1D) with
    // E = ρ0 c², c = 1; the background σ0 = s ρ0 c² sits in the isotropic part either way.
    let elastic = spec.bar.then_some(Elastic {
        youngs_modulus: rho0,
        poisson_ratio: 0.0,
    });
    let eos = LinearEos {
        c: if spec.bar { 0.0 } else { 1.0 },
        rho0,
        sigma0: s * rho0,
    };
    let eta = match spec.smoothing {
        Smoothing::Fixed => None,
        Smoothing::GradH => Some(GradHDispersion::new(&kernel, &an.lattice, q, s)?.eta()),
    };
    let model = Model {
        momentum: spec.momentum,
        elastic,
        scheme: spec.scheme,
        artificial_stress: spec.artificial_stress.map(|(epsilon, n)| ArtificialStress {
            epsilon,
            n,
            spacing: q,
        }),
        integrator: spec.integrator,
        transport_velocity: spec.transport.map(|pb| TransportVelocity {
            background_pressure: pb * rho0,
        }),
        grad_h: eta.map(|eta| GradH { eta }),
        ..Model::fluid(kernel.clone(), 1.0, eos, spec.density)
    };
    seed_integrated_fields(&mut block.particles, &block.domain, &model);
    let sites = block.sites.clone();
    let mut sim = Simulation::new(block.particles, block.domain, model)?;
    // Grow e^{ln(1e4)} ≈ e^9.2 for a growing mode; a stable one runs ten of its periods.
    let t_end = if gamma > 0.0 {
        14.0 / gamma
    } else {
        10.0 * std::f64::consts::TAU / an.omega_max(s).max(1e-6)
    };
    let mut history = vec![(0.0, mode.amplitude(&sim.particles, &sim.domain, &sites))];
    while sim.time < t_end && sim.step < MAX_CONFIRM_STEPS {
        sim.step(dt)?;
        let a = mode.amplitude(&sim.particles, &sim.domain, &sites);
        history.push((sim.time, a));
        if a.abs() > 10.0 * LINEAR_LIMIT * q {
            break;
        }
    }
    let fit = fit_growth(&history, a0, LINEAR_LIMIT * q);
    let measured = fit.map_or(0.0, |f| f.rate.max(0.0));
    let x = 1.0 + 0.5 * gamma * gamma * dt * dt;
    let (leapfrog, discrete) = match spec.transport {
        Some(_) => (gamma, gamma),
        None => (
            (x + (x * x - 1.0).sqrt()).ln() / dt,
            scalar_growth(spec.integrator, w2, dt).ln() / dt,
        ),
    };
    Ok(ConfirmResult {
        k: k[..dim].to_vec(),
        stress: s,
        predicted_growth_rate: gamma,
        predicted_leapfrog_rate: leapfrog,
        integrator: spec.integrator,
        predicted_discrete_rate: discrete,
        measured_growth_rate: measured,
        relative_error: (gamma > 0.0).then(|| (measured - gamma).abs() / gamma),
        dt,
        steps: sim.step,
        particles: sim.particles.len(),
        window: fit.map(|f| [f.t_start, f.t_end]),
        transport_velocity: spec.transport,
        eta,
    })
}

/// A stress sweep across the onset at a fixed mode.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// The seeded mode: the commensurate mode that goes unstable first.
    pub k: Vec3,
    /// The analysis' onset stress (bisection on the fastest commensurate mode's ω²).
    pub predicted_onset: Option<f64>,
    /// The solver's onset: γ² extrapolated linearly to zero through the two unstable runs
    /// nearest the predicted onset (γ² is linear in s on the chain at a fixed k).
    pub simulated_onset: Option<f64>,
    /// Every run.
    pub runs: Vec<ConfirmResult>,
}

impl SweepResult {
    /// `|simulated − predicted| / |predicted|`.
    pub fn relative_error(&self) -> Option<f64> {
        self.predicted_onset
            .zip(self.simulated_onset)
            .map(|(p, s)| (s - p).abs() / p.abs())
    }
}

/// A stress sweep as `sphstab confirm --sweep-stress --format json` reports it (keys are a
/// contract).
#[derive(Clone, Debug, Serialize)]
pub struct SweepReport {
    /// Kernel.
    pub kernel: String,
    /// Lattice.
    pub lattice: String,
    /// Spacing q.
    pub spacing: f64,
    /// The seeded mode (units 1/Δx, one component per dimension).
    pub k: Vec<f64>,
    /// The analysis' onset stress.
    pub predicted_onset: Option<f64>,
    /// The solver's onset stress.
    pub simulated_onset: Option<f64>,
    /// |simulated − predicted| / |predicted|.
    pub relative_error: Option<f64>,
    /// Every run of the sweep.
    pub runs: Vec<ConfirmResult>,
}

impl SweepResult {
    /// The report of this sweep of `spec`.
    pub fn report(self, spec: &ConfirmSpec) -> SweepReport {
        SweepReport {
            kernel: spec.kernel.to_string(),
            lattice: spec.lattice.to_string(),
            spacing: spec.spacing,
            k: self.k[..spec.lattice.dim()].to_vec(),
            predicted_onset: self.predicted_onset,
            simulated_onset: self.simulated_onset,
            relative_error: self.relative_error(),
            runs: self.runs,
        }
    }
}

/// Runs the sweep over `stresses` (ascending): the predicted onset between its ends, the mode
/// unstable first, one confirmation per stress at that mode, and the simulated onset.
pub fn sweep_stress(spec: &ConfirmSpec, stresses: &[f64]) -> Result<SweepResult, ConfirmError> {
    let an = BlockAnalysis::new(spec)?;
    let unstable = |s: f64| an.fastest(s).1 < 0.0;
    let (lo, hi) = (stresses[0], stresses[stresses.len() - 1]);
    let predicted = if unstable(lo) != unstable(hi) {
        let (mut st, mut un) = if unstable(lo) { (hi, lo) } else { (lo, hi) };
        for _ in 0..200 {
            let m = 0.5 * (st + un);
            if unstable(m) { un = m } else { st = m }
        }
        Some(0.5 * (st + un))
    } else {
        None
    };
    let toward = if unstable(hi) { 1.0 } else { -1.0 };
    let probe = predicted.map_or(hi, |p| p + toward * 1e-6 * (hi - lo).abs().max(1e-6));
    let k = an.fastest(probe).0;
    let fixed = ConfirmSpec {
        mode: Some(k),
        ..spec.clone()
    };
    let runs = stresses
        .par_iter()
        .map(|&s| confirm(&fixed, s))
        .collect::<Result<Vec<_>, _>>()?;
    let simulated = predicted.and_then(|centre| {
        let mut grown: Vec<&ConfirmResult> = runs
            .iter()
            .filter(|r| r.measured_growth_rate > 0.0)
            .collect();
        grown.sort_by(|a, b| {
            (a.stress - centre)
                .abs()
                .total_cmp(&(b.stress - centre).abs())
        });
        let (r1, r2) = (grown.first()?, grown.get(1)?);
        let (g1, g2) = (
            r1.measured_growth_rate.powi(2),
            r2.measured_growth_rate.powi(2),
        );
        (g2 != g1).then(|| r1.stress - g1 * (r2.stress - r1.stress) / (g2 - g1))
    });
    Ok(SweepResult {
        k,
        predicted_onset: predicted,
        simulated_onset: simulated,
        runs,
    })
}
