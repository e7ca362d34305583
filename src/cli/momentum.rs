//! `sphstab momentum`: linear-momentum drift and Newton's-third-law defect of a scheme.

use super::args::{background_pressure, density_diffusion, jitter};
use super::{CliError, to_json};
use crate::paper::momentum::{DT, MomentumError, MomentumSpec, SPACING, STRESS, run_momentum};
use crate::scheme::grad_h::Smoothing;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityDiffusion, DiffusionForm};

/// Momentum conservation of a shape-function scheme on a jittered free body.
///
/// The body: 64 (1D), 16² (2D) or 8³ (3D) particles on a lattice of spacing 0.8 h, each moved
/// by a uniform random ±J Δx per axis, at rest, periodic (or with --free a body in vacuum,
/// whose surface breaks the conservation of corrected and MLS schemes even at J = 0),
/// cubic-spline kernel, continuity
/// density starting from a 5 % bump in a body at zero background stress (so the stress is
/// non-uniform and the body moves).
/// Integrated with the solver's leapfrog, Δt = 0.1 h/c. Reports the momentum drift
/// |ΔP| / Σ m|v| and the largest |F_IJ + F_JI| of the pair forces at t = 0. sph and
/// symmetrised-mls conserve momentum to round-off; corrected and mls do not.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Shape-function scheme.
    #[arg(long, value_enum, default_value_t = ShapeScheme::Sph)]
    pub scheme: ShapeScheme,
    /// Dimension (1, 2 or 3).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub dim: u8,
    /// Jitter J: random displacement up to ±J Δx per axis (0 ≤ J < 0.5).
    #[arg(long, default_value_t = 0.2, value_parser = jitter)]
    pub jitter: f64,
    /// Steps of Δt = 0.1 (1 ..= 100000). MLS without boundary treatment ejects corner
    /// particles of a free body after ~100 steps (its moment matrix then fails, reported).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub steps: u64,
    /// Seed of the jitter.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A free body in vacuum instead of a periodic block.
    #[arg(long)]
    pub free: bool,
    /// δ-SPH density diffusion δ in [0, 1] in the body's continuity equation.
    #[arg(long, value_name = "DELTA", value_parser = density_diffusion)]
    pub density_diffusion: Option<f64>,
    /// The diffusion term (with --density-diffusion): molteni or antuono.
    #[arg(long, value_enum, default_value_t = DiffusionForm::Antuono, requires = "density_diffusion")]
    pub diffusion_form: DiffusionForm,
    /// The transport velocity's background pressure PB in [0, 100] (units ρ0c²): the body
    /// then has summation density, with the 5 % bump in its masses.
    #[arg(long, value_name = "PB", value_parser = background_pressure, conflicts_with = "density_diffusion")]
    pub transport_velocity: Option<f64>,
    /// How h is set: fixed, or grad-h (h_i = η (m_i/ρ_i)^{1/d} with the Ω correction; the
    /// body then has summation density, with the 5 % bump in its masses).
    #[arg(long, value_enum, default_value_t = Smoothing::Fixed, conflicts_with_all = ["density_diffusion", "transport_velocity"])]
    pub smoothing: Smoothing,
    /// Output format.
    #[arg(long, value_enum, default_value_t = super::args::TableFormat::Table)]
    pub format: super::args::TableFormat,
}

/// Runs `sphstab momentum`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let spec = MomentumSpec {
        scheme: a.scheme,
        dim: usize::from(a.dim),
        jitter: a.jitter,
        steps: a.steps,
        seed: a.seed,
        free: a.free,
        diffusion: a.density_diffusion.map(|delta| DensityDiffusion {
            delta,
            form: a.diffusion_form,
        }),
        transport: a.transport_velocity,
        smoothing: a.smoothing,
    };
    let r = run_momentum(&spec).map_err(|e| match e {
        MomentumError::BadInput(m) => CliError::BadInput(m),
        other => CliError::Failed(other.to_string()),
    })?;
    match a.format {
        super::args::TableFormat::Json => println!("{}", to_json(&r)),
        super::args::TableFormat::Table => println!(
            "{}{} in {}D ({}): {} particles, spacing {SPACING} h, jitter {} Δx, s = {STRESS}, \
             {} steps of {DT}\n\
             relative momentum drift |ΔP|/Σm|v| = {:.3e}  (|ΔP| = {:.3e}, Σm|v| = {:.3e})\n\
             Newton's third law: max|F_IJ + F_JI| = {:.3e} ({:.3e} of max|F_IJ|)",
            r.scheme,
            r.density_diffusion.map_or(String::new(), |d| format!(
                " with density diffusion δ = {d} ({})",
                r.diffusion_form.map_or("", |f| f.as_str())
            )) + &r.transport_velocity.map_or(String::new(), |pb| format!(
                " with the transport velocity, p_b = {pb}"
            )) + if r.smoothing == Smoothing::GradH {
                " with grad-h"
            } else {
                ""
            },
            r.dim,
            if r.free { "free body" } else { "periodic" },
            r.particles,
            r.jitter,
            r.steps,
            r.relative_momentum_drift,
            r.momentum_drift,
            r.momentum_scale,
            r.newton_defect,
            r.relative_newton_defect
        ),
    }
    Ok(())
}
