//! The largest stable Courant number of an integrator on a lattice, and the margin of the
//! codes' usual settings. Its JSON keys are a contract of `sphstab timestep --format json`.
//!
//! Units h = c = 1 (docs/conventions.md), so the Courant number `c Δt/h` is Δt. For SPH without
//! damping every Bloch mode of `D(k)` (`stability::dispersion`) is an undamped oscillator of
//! frequency `ω`, stable under the integrator while `ωΔt ≤ θ_c`
//! ([`super::integrators::critical_omega_dt`]). Over the k-samples of the maps
//! ([`super::ksamples::k_samples`], resolution N) and every branch, the largest stable
//! Courant number is
//!
//! ```text
//! C_max = θ_c / ω_max,   ω_max² = max_k max eig D(k),
//! ```
//!
//! none (`null`) when a mode grows (`ω² < 0`: unstable at every step) or the integrator has no
//! stable step for an undamped oscillator (rk2, epec). A mode counts as growing when
//! `ω² < −1e-12 max|ω²|`: the eigen-solve resolves eigenvalues to a few ulps of `‖D‖`, so the
//! exact zeros of the transverse branches at zero stress are not mistaken for growth.
//!
//! The usual settings: SPH codes pick `C = 0.25` (Monaghan's CFL 0.25; DualSPHysics' 0.2–0.3),
//! 0.3 and 0.4 ([`USUAL_COURANT`]); the margin is `C_max / C`, and the growth per step at `C`
//! is the largest `|λ|` over the same modes.

use rayon::prelude::*;
use serde::Serialize;

use super::dispersion::{LatticeDispersion, Scratch, StabilityError};
use super::eigen::eigenvalues_small;
use super::integrators::{critical_omega_dt, scalar_growth};
use super::ksamples::k_samples;
use crate::integrator::IntegratorName;
use crate::kernel::Kernel;
use crate::lattice::{Lattice, Vec3};

/// The Courant numbers SPH codes use by habit.
pub const USUAL_COURANT: [f64; 3] = [0.25, 0.3, 0.4];

/// Relative threshold below which an `ω²` counts as growing (module docs).
pub const GROWING_TOLERANCE: f64 = 1e-12;

/// What to analyse.
#[derive(Debug, Clone, Copy)]
pub struct TimestepSpec<'a> {
    /// The kernel (built for the lattice's dimension).
    pub kernel: &'a Kernel,
    /// The lattice.
    pub lattice: &'a Lattice,
    /// Spacing q = Δx/h.
    pub spacing: f64,
    /// Background stress s = σ0/(ρ0c²), positive in tension.
    pub stress: f64,
    /// The integrator.
    pub integrator: IntegratorName,
    /// k-sample resolution N (at least 1).
    pub k_samples: usize,
}

/// One usual Courant number and how it fares.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UsualSetting {
    /// The Courant number c Δt/h.
    pub courant: f64,
    /// `max_courant / courant` (above 1: stable with that margin), none when no step is stable.
    pub margin: Option<f64>,
    /// The largest |λ| over the modes at this step.
    pub growth_per_step: f64,
}

/// The report (JSON keys are a contract).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimestepReport {
    /// Kernel name.
    pub kernel: String,
    /// Lattice name.
    pub lattice: String,
    /// q = Δx/h.
    pub spacing: f64,
    /// s = σ0/(ρ0c²).
    pub stress: f64,
    /// The integrator.
    pub integrator: IntegratorName,
    /// k-sample resolution N.
    pub k_samples: usize,
    /// The integrator's critical ωΔt for an undamped mode (none: no stable step).
    pub critical_omega_dt: Option<f64>,
    /// ω_max² = the largest ω² over the k-samples and branches (c²/h²).
    pub omega2_max: f64,
    /// The smallest ω² (negative: a growing mode).
    pub omega2_min: f64,
    /// Whether a mode grows (ω² < −1e-12 max|ω²|).
    pub growing: bool,
    /// The largest stable Courant number c Δt/h over all modes, none where no step is stable.
    pub max_courant: Option<f64>,
    /// The wavevector (units of 1/Δx) that sets it: the fastest mode, or the growing one.
    pub limiting_k: Vec<f64>,
    /// Accelerations evaluated per step.
    pub evaluations_per_step: usize,
    /// `max_courant / evaluations_per_step`: simulated time per acceleration, in h/c.
    pub max_courant_per_evaluation: Option<f64>,
    /// The usual settings ([`USUAL_COURANT`]).
    pub usual: Vec<UsualSetting>,
}

/// The largest stable Courant number of `spec` (module docs).
pub fn timestep(spec: &TimestepSpec<'_>) -> Result<TimestepReport, StabilityError> {
    let dim = spec.lattice.dim();
    let disp = LatticeDispersion::new(spec.kernel, spec.lattice, spec.spacing)?;
    let ks = k_samples(spec.lattice, spec.k_samples.max(1));
    let modes: Vec<(Vec3, [f64; 3])> = ks
        .par_iter()
        .map_init(Scratch::default, |scratch, k| {
            let d = disp.modal_with(k, scratch).at_stress(spec.stress);
            (*k, eigenvalues_small(&d, dim))
        })
        .collect();
    let all = || {
        modes
            .iter()
            .flat_map(|(k, w)| w.iter().take(dim).map(move |&w2| (*k, w2)))
    };
    let (k_max, omega2_max) = all()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a k-sample set of resolution N >= 1 is not empty");
    let (k_min, omega2_min) = all()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a k-sample set of resolution N >= 1 is not empty");
    let scale = omega2_max.abs().max(omega2_min.abs());
    let growing = omega2_min < -GROWING_TOLERANCE * scale;
    let theta = critical_omega_dt(spec.integrator);
    let max_courant = match (growing, theta) {
        (false, Some(t)) if omega2_max > 0.0 => Some(t / omega2_max.sqrt()),
        _ => None,
    };
    let limiting_k = if growing { k_min } else { k_max };
    let usual = USUAL_COURANT
        .iter()
        .map(|&courant| UsualSetting {
            courant,
            margin: max_courant.map(|m| m / courant),
            growth_per_step: all()
                .map(|(_, w2)| scalar_growth(spec.integrator, w2, courant))
                .fold(0.0, f64::max),
        })
        .collect();
    let evaluations = spec.integrator.evaluations();
    Ok(TimestepReport {
        kernel: spec.kernel.name().to_string(),
        lattice: spec.lattice.name().to_string(),
        spacing: spec.spacing,
        stress: spec.stress,
        integrator: spec.integrator,
        k_samples: spec.k_samples,
        critical_omega_dt: theta,
        omega2_max,
        omega2_min,
        growing,
        max_courant,
        limiting_k: limiting_k[..dim].to_vec(),
        evaluations_per_step: evaluations,
        max_courant_per_evaluation: max_courant.map(|m| m / evaluations as f64),
        usual,
    })
}
