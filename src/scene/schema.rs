//! The serde types of a scene file: one struct per table, every value [`Spanned`] so that a
//! message can name its line. Unknown keys are refused (`deny_unknown_fields`); what the
//! values mean, their units and ranges are checked in [`super::parse`].

use serde::Deserialize;
use toml::Spanned;

use crate::scheme::grad_h::Smoothing;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityForm, DiffusionForm, MomentumName};

/// A scene file: `kernel` (or `kernel_file`, a kernel file's path relative to the scene
/// file), the tables below, and `[[body]]` entries.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub kernel: Option<Spanned<String>>,
    pub kernel_file: Option<Spanned<String>>,
    pub lattice: LatticeSection,
    #[serde(default)]
    pub body: Vec<Spanned<BodySection>>,
    #[serde(default)]
    pub boundary: BoundarySection,
    #[serde(default)]
    pub material: MaterialSection,
    #[serde(default)]
    pub initial: InitialSection,
    #[serde(default)]
    pub effects: EffectsSection,
    pub time: TimeSection,
    #[serde(default)]
    pub output: OutputSection,
}

/// `[lattice]`: the lattice, its spacing Δx/h (or h/Δx), Δx in length units and, for a block,
/// its conventional cells per axis.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSection {
    pub name: Spanned<String>,
    pub cells: Option<Spanned<Vec<i64>>>,
    pub spacing: Option<Spanned<f64>>,
    pub h_over_dx: Option<Spanned<f64>>,
    pub dx: Option<Spanned<f64>>,
}

/// A `[[body]]` entry: a shape (`box`, `bar`, `disc`, `ring`), the keys that shape takes, and
/// its velocity.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    pub shape: Spanned<String>,
    pub lo: Option<Spanned<Vec<f64>>>,
    pub hi: Option<Spanned<Vec<f64>>>,
    pub centre: Option<Spanned<Vec<f64>>>,
    pub radius: Option<Spanned<f64>>,
    pub inner_radius: Option<Spanned<f64>>,
    pub outer_radius: Option<Spanned<f64>>,
    pub velocity: Option<Spanned<Vec<f64>>>,
}

/// `[boundary]`: the periodic axes of a block.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundarySection {
    pub periodic: Option<Spanned<Vec<bool>>>,
}

/// `[material]`: a fluid (sound speed) or a linear-elastic solid (E, ν), its reference
/// density and background stress s = σ0/(ρ0c²).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    pub kind: Option<Spanned<String>>,
    pub sound_speed: Option<Spanned<f64>>,
    pub stress: Option<Spanned<f64>>,
    pub density: Option<Spanned<f64>>,
    pub youngs_modulus: Option<Spanned<f64>>,
    pub poisson_ratio: Option<Spanned<f64>>,
}

/// `[initial]`: a seeded mode (wavevector in 1/Δx, amplitude in Δx, growing or not), a random
/// jitter and its seed, a block's uniform velocity.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    pub mode: Option<Spanned<Vec<f64>>>,
    pub amplitude: Option<Spanned<f64>>,
    pub grow: Option<Spanned<bool>>,
    pub jitter: Option<Spanned<f64>>,
    pub seed: Option<Spanned<u64>>,
    pub velocity: Option<Spanned<Vec<f64>>>,
}

/// `[effects]`: density and momentum forms, shape-function scheme, and the optional effects.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffectsSection {
    pub density: Option<DensityForm>,
    pub momentum: Option<Spanned<MomentumName>>,
    pub scheme: Option<Spanned<ShapeScheme>>,
    pub viscosity: Option<ViscositySection>,
    pub artificial_stress: Option<ArtificialStressSection>,
    pub xsph: Option<Spanned<f64>>,
    pub density_diffusion: Option<Spanned<DensityDiffusionSection>>,
    pub transport_velocity: Option<Spanned<f64>>,
    pub smoothing: Option<Spanned<Smoothing>>,
    pub eta: Option<Spanned<f64>>,
    pub hourglass: Option<Spanned<f64>>,
    pub constitutive: Option<Spanned<crate::scheme::total_lagrangian::Constitutive>>,
    pub body_force: Option<Spanned<Vec<f64>>>,
}

/// `effects.density_diffusion`: δ-SPH's δ (default 0.1) and form (default antuono).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DensityDiffusionSection {
    pub delta: Option<Spanned<f64>>,
    pub form: Option<DiffusionForm>,
}

/// `effects.viscosity`: Monaghan's α and β.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViscositySection {
    pub alpha: Spanned<f64>,
    pub beta: Spanned<f64>,
}

/// `effects.artificial_stress`: ε and the exponent n (default 4).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtificialStressSection {
    pub epsilon: Spanned<f64>,
    pub n: Option<Spanned<i64>>,
}

/// `[time]`: a fixed step `dt` or a Courant number `cfl`, the end time, and the integrator.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    pub integrator: Option<Spanned<String>>,
    pub dt: Option<Spanned<f64>>,
    pub cfl: Option<Spanned<f64>>,
    pub end: Spanned<f64>,
}

/// `[output]`: the diagnostics, snapshot and checkpoint intervals, in steps.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    pub diagnostics_every: Option<Spanned<i64>>,
    pub snapshot_every: Option<Spanned<i64>>,
    pub checkpoint_every: Option<Spanned<i64>>,
}
