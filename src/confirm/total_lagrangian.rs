//! Confirmation of total Lagrangian SPH: a periodic block stretched to the background stress
//! is seeded with one standing wave, and the solver's motion of it is compared with the
//! analysis ([`crate::stability::total_lagrangian`]).
//!
//! The reference block has spacing q and box `L0`; the body is stretched to `λ X` in the box
//! `λ L0` (λ from the stress), displaced by `A0 cos(k·X) e` with `e` the polarisation of the
//! smallest ω² of D(k), and released at rest. An oscillating mode (ω² > 0) moves as
//! `A0 cos(ω̃ t)`, with the leapfrog's frequency `ω̃ = (2/Δt) asin(ωΔt/2)`: ω̃ is measured from
//! the first four zero crossings of the mode's amplitude (linear interpolation between steps,
//! exact to `O((ωΔt)³)` where the curvature of a cosine vanishes). A neutral mode (ω² = 0, a
//! zero-energy mode) feels no force: its amplitude must stay `A0` over the run, and the largest
//! relative change is reported. A growing mode (SVK under strong compression) is fitted like
//! the Eulerian confirmation's.

use std::sync::Arc;

use serde::Serialize;

use super::ConfirmError;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::scheme::total_lagrangian::Reference;
use crate::scheme::{DensityForm, LinearEos, shape::ShapeScheme};
use crate::solver::lattice_block::{Mode, stretched_block};
use crate::solver::model::{Model, TotalLagrangianModel};
use crate::solver::simulation::Simulation;
use crate::stability::dispersion::{LatticeDispersion, StabilityError};
use crate::stability::eigen::growth_rate;
use crate::stability::total_lagrangian::{
    ModeKind, TotalLagrangianChoice, TotalLagrangianDispersion, analysis_material,
};

/// What to confirm.
#[derive(Clone, Debug)]
pub struct TotalLagrangianSpec {
    /// Kernel.
    pub kernel: KernelName,
    /// Lattice: chain or square.
    pub lattice: LatticeName,
    /// Reference spacing q = ΔX/h.
    pub spacing: f64,
    /// Cells per axis.
    pub cells: usize,
    /// The Cauchy stress of the stretched body (units of the P-wave modulus).
    pub stress: f64,
    /// Law, ν and hourglass coefficient.
    pub choice: TotalLagrangianChoice,
    /// The mode (units 1/ΔX); default the zone boundary (π on every axis).
    pub mode: Option<Vec3>,
    /// The step; default `0.02 / ω` of the mode (`0.02 q` for a neutral one).
    pub dt: Option<f64>,
}

/// The seeded amplitude, in units of ΔX.
pub const AMPLITUDE: f64 = 1e-6;

/// The outcome.
#[derive(Clone, Debug, Serialize)]
pub struct TotalLagrangianResult {
    /// The mode (units 1/ΔX).
    pub k: Vec3,
    /// The background stretch λ.
    pub stretch: f64,
    /// ω² of the mode predicted by the closed form (units c²/h²).
    pub omega2: f64,
    /// growing, neutral or oscillating.
    pub mode_kind: ModeKind,
    /// The leapfrog frequency `(2/Δt) asin(ωΔt/2)` predicted (oscillating modes).
    pub predicted_frequency: Option<f64>,
    /// The frequency measured from the zero crossings (oscillating modes).
    pub measured_frequency: Option<f64>,
    /// `|measured/predicted − 1|` (oscillating modes).
    pub relative_error: Option<f64>,
    /// `max_t |A(t)/A0 − 1|` over the run (neutral modes).
    pub amplitude_change: Option<f64>,
    /// The growth rate Eulerian SPH has at the same kernel, spacing, stress and k (fluid
    /// stress s = σ0/(ρ0c²), closed form): the side-by-side the scheme is for.
    pub eulerian_growth_rate: f64,
    /// `|ΔP| / Σ m |v|` over the run.
    pub momentum_drift: f64,
    /// Δt (units h/c).
    pub dt: f64,
    /// Steps run.
    pub steps: u64,
    /// Particles.
    pub particles: usize,
}

/// Runs the confirmation.
pub fn confirm_total_lagrangian(
    spec: &TotalLagrangianSpec,
) -> Result<TotalLagrangianResult, ConfirmError> {
    if !matches!(spec.lattice, LatticeName::Chain | LatticeName::Square) {
        return Err(ConfirmError::Lattice(spec.lattice.to_string()));
    }
    let lattice = Lattice::new(spec.lattice);
    let dim = lattice.dim();
    let kernel = Kernel::new(spec.kernel, dim).expect("dimension 1 or 2");
    let q = spec.spacing;
    let block_len = spec.cells as f64 * q;
    if block_len < 2.0 * kernel.support() {
        return Err(ConfirmError::BlockTooSmall {
            cells: spec.cells,
            spacing: q,
            support: kernel.support(),
        });
    }
    let closed = TotalLagrangianDispersion::new(&kernel, &lattice, q, spec.stress, spec.choice)?;
    let stretch = closed.stretch();
    let k: Vec3 = spec.mode.unwrap_or(std::array::from_fn(|a| {
        if a < dim { std::f64::consts::PI } else { 0.0 }
    }));
    let d = closed.matrix(&k);
    let (omega2, e) = lowest_mode(&d, dim);
    let kind = ModeKind::of(omega2, 0.0, closed.omega2_roundoff());
    let (mut block, xr, links) =
        stretched_block(spec.lattice, spec.cells, q, stretch, kernel.support());
    let n = xr.len();
    let volume = q.powi(dim as i32);
    let reference = Reference::new(dim, xr, vec![volume; n], links, &kernel, 1.0)
        .map_err(StabilityError::from)?;
    let mode = Mode {
        k,
        e,
        dx: q * stretch,
    };
    if !mode.fits(&block.domain) {
        return Err(ConfirmError::ModeDoesNotFit {
            k,
            cells: spec.cells,
        });
    }
    let a0 = AMPLITUDE * q;
    mode.seed(&mut block, a0, 0.0);
    let mut model = Model::fluid(
        kernel.clone(),
        1.0,
        LinearEos {
            c: 1.0,
            rho0: 1.0,
            sigma0: 0.0,
        },
        DensityForm::Summation,
    );
    model.scheme = ShapeScheme::TotalLagrangian;
    model.total_lagrangian = Some(TotalLagrangianModel {
        elastic: analysis_material(dim, spec.choice.poisson_ratio),
        law: spec.choice.law,
        hourglass: spec.choice.hourglass,
        reference: Some((Arc::new(reference), block.domain.clone())),
    });
    let omega = omega2.abs().sqrt();
    let dt = spec.dt.unwrap_or(if kind == ModeKind::Neutral {
        0.02 * q
    } else {
        0.02 / omega
    });
    let mut sim = Simulation::new(block.particles.clone(), block.domain.clone(), model)?;
    let p0 = sim.momentum();
    let amplitude = |sim: &Simulation| mode.amplitude(&sim.particles, &sim.domain, &block.sites);
    let period = if kind == ModeKind::Oscillating {
        std::f64::consts::TAU / omega
    } else {
        50.0
    };
    // Four zero crossings need 1.75 periods; run two.
    let steps = ((2.0 * period / dt).ceil() as u64).min(200_000);
    let (mut crossings, mut change, mut prev) = (Vec::new(), 0.0f64, (0.0, a0));
    let mut scale = 0.0f64;
    for _ in 0..steps {
        sim.step(dt)?;
        let a = amplitude(&sim);
        change = change.max((a / a0 - 1.0).abs());
        if prev.1 > 0.0 && a <= 0.0 || prev.1 < 0.0 && a >= 0.0 {
            crossings.push(prev.0 + (sim.time - prev.0) * prev.1 / (prev.1 - a));
        }
        prev = (sim.time, a);
        scale += sim.momentum_scale();
    }
    let p1 = sim.momentum();
    let dp = (0..3).map(|c| (p1[c] - p0[c]).powi(2)).sum::<f64>().sqrt();
    let mean_scale = scale / steps as f64;
    let measured =
        (crossings.len() >= 4).then(|| std::f64::consts::PI * 3.0 / (crossings[3] - crossings[0]));
    let predicted =
        (kind == ModeKind::Oscillating).then(|| 2.0 / dt * (0.5 * omega * dt).min(1.0).asin());
    let euler = LatticeDispersion::new(&kernel, &lattice, q)?;
    let w2 = crate::stability::eigen::omega2(&euler.modal(&k), spec.stress)?;
    Ok(TotalLagrangianResult {
        k,
        stretch,
        omega2,
        mode_kind: kind,
        predicted_frequency: predicted,
        measured_frequency: measured.filter(|_| predicted.is_some()),
        relative_error: predicted.zip(measured).map(|(p, m)| (m / p - 1.0).abs()),
        amplitude_change: (kind == ModeKind::Neutral).then_some(change),
        eulerian_growth_rate: growth_rate(w2[0]),
        momentum_drift: if mean_scale > 0.0 {
            dp / mean_scale
        } else {
            dp
        },
        dt,
        steps,
        particles: n,
    })
}

/// The smallest eigenvalue of the symmetric `d` and its unit eigenvector.
fn lowest_mode(d: &[[f64; 3]; 3], dim: usize) -> (f64, Vec3) {
    let m = nalgebra::DMatrix::from_fn(dim, dim, |i, j| 0.5 * (d[i][j] + d[j][i]));
    let eig = m.symmetric_eigen();
    let i = (0..dim)
        .min_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]))
        .unwrap_or(0);
    let e: Vec3 = std::array::from_fn(|c| {
        if c < dim {
            eig.eigenvectors[(c, i)]
        } else {
            0.0
        }
    });
    (eig.eigenvalues[i], e)
}
