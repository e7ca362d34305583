//! Scene files (TOML): a periodic lattice block of fluid with a seeded mode or jitter, the
//! effects to compute, the time step and the outputs. Every key, its unit and default are
//! listed in README ("Scene files"). Unknown keys, wrong types and out-of-range values are
//! refused with `FILE:LINE: key: message` naming the accepted range.

use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::fluid::{FluidModel, NonFinite, Simulation};
use super::lattice_block::{Mode, periodic_block};
use super::output::num;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::{ArtificialViscosity, DensityForm, LinearEos, MomentumName};
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::eigen::{eigenvalues_small, eigenvector_2x2, growth_rate};

/// Largest number of particles a scene may create (about 1 GiB of state and neighbour lists).
pub const MAX_PARTICLES: usize = 2_000_000;
/// Largest number of steps a scene may ask for.
pub const MAX_STEPS: f64 = 1e8;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    kernel: Spanned<String>,
    lattice: LatticeSection,
    #[serde(default)]
    material: MaterialSection,
    #[serde(default)]
    initial: InitialSection,
    #[serde(default)]
    effects: EffectsSection,
    time: TimeSection,
    #[serde(default)]
    output: OutputSection,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeSection {
    name: Spanned<String>,
    cells: Spanned<Vec<i64>>,
    spacing: Spanned<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialSection {
    sound_speed: Option<Spanned<f64>>,
    stress: Option<Spanned<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSection {
    mode: Option<Spanned<Vec<f64>>>,
    amplitude: Option<Spanned<f64>>,
    grow: Option<bool>,
    jitter: Option<Spanned<f64>>,
    seed: Option<u64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsSection {
    density: Option<DensityForm>,
    momentum: Option<MomentumName>,
    viscosity: Option<ViscositySection>,
    xsph: Option<Spanned<f64>>,
    body_force: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ViscositySection {
    alpha: Spanned<f64>,
    beta: Spanned<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TimeSection {
    dt: Spanned<f64>,
    end: Spanned<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSection {
    diagnostics_every: Option<Spanned<i64>>,
    snapshot_every: Option<Spanned<i64>>,
}

/// A scene file that cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct SceneError {
    /// The file.
    pub file: String,
    /// 1-based line (0 when the whole file is at fault).
    pub line: usize,
    /// What is wrong, naming the key and the accepted range.
    pub message: String,
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Kernel.
    pub kernel: KernelName,
    /// Lattice.
    pub lattice: LatticeName,
    /// Conventional cells per axis.
    pub cells: [usize; 3],
    /// Spacing Δx/h (h = 1).
    pub spacing: f64,
    /// Sound speed c.
    pub sound_speed: f64,
    /// Background stress s = σ0/(ρ0c²).
    pub stress: f64,
    /// Seeded mode (units 1/Δx), if any.
    pub mode: Option<[f64; 3]>,
    /// Mode amplitude (units Δx).
    pub amplitude: f64,
    /// Seed the growing eigenmode's velocity.
    pub grow: bool,
    /// Random jitter amplitude (units Δx).
    pub jitter: f64,
    /// Jitter seed.
    pub seed: u64,
    /// Density evaluation.
    pub density: DensityForm,
    /// Momentum form.
    pub momentum: MomentumName,
    /// Artificial viscosity, if named.
    pub viscosity: Option<ArtificialViscosity>,
    /// XSPH ε, if named.
    pub xsph: Option<f64>,
    /// Body force per unit mass (units c²/h), if named.
    pub body_force: Option<[f64; 3]>,
    /// Step Δt (units h/c).
    pub dt: f64,
    /// End time.
    pub end: f64,
    /// Diagnostics every N steps.
    pub diagnostics_every: u64,
    /// Snapshot every N steps (0: none).
    pub snapshot_every: u64,
}

/// A running scene: the simulation and, with a seeded mode, its probe.
pub struct Running {
    /// The simulation.
    pub sim: Simulation,
    /// The seeded mode and the lattice sites, for the amplitude diagnostic.
    pub probe: Option<(Mode, Vec<[f64; 3]>)>,
}

fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let whole = |message: String| SceneError {
            file: file.clone(),
            line: 0,
            message,
        };
        let bytes = std::fs::read(path).map_err(|e| whole(format!("cannot read: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            whole(format!(
                "not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Scene::parse(&text, &file)
    }

    /// Parses and validates scene text (`file` names it in messages).
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        let at = |span: Range<usize>, message: String| SceneError {
            file: file.to_string(),
            line: line_of(text, span.start),
            message,
        };
        let raw: SceneFile = toml::from_str(text).map_err(|e| {
            let line = e.span().map_or(0, |s| line_of(text, s.start));
            SceneError {
                file: file.to_string(),
                line,
                message: e.message().trim().replace('\n', " "),
            }
        })?;
        let kernel: KernelName =
            raw.kernel
                .get_ref()
                .parse()
                .map_err(|e: crate::kernel::KernelError| {
                    at(raw.kernel.span(), format!("kernel: {e}"))
                })?;
        let lattice: LatticeName =
            raw.lattice
                .name
                .get_ref()
                .parse()
                .map_err(|e: crate::lattice::UnknownLattice| {
                    at(raw.lattice.name.span(), format!("lattice.name: {e}"))
                })?;
        let dim = lattice.dim();
        let cells_v = raw.lattice.cells.get_ref();
        if cells_v.len() != dim || cells_v.iter().any(|&c| !(1..=100_000).contains(&c)) {
            return Err(at(
                raw.lattice.cells.span(),
                format!(
                    "lattice.cells = {cells_v:?}: expected {dim} integers in 1..=100000 for the {lattice} lattice"
                ),
            ));
        }
        let cells = std::array::from_fn(|a| cells_v.get(a).map_or(1, |&c| c as usize));
        let number = |v: &Spanned<f64>, key: &str, ok: fn(f64) -> bool, range: &str| {
            let x = *v.get_ref();
            if x.is_finite() && ok(x) {
                Ok(x)
            } else {
                Err(at(
                    v.span(),
                    format!("{key} = {} is out of range (expected {range})", num(x)),
                ))
            }
        };
        let opt = |v: &Option<Spanned<f64>>,
                   key: &str,
                   default: f64,
                   ok: fn(f64) -> bool,
                   range: &str| {
            v.as_ref()
                .map_or(Ok(default), |v| number(v, key, ok, range))
        };
        let spacing = number(
            &raw.lattice.spacing,
            "lattice.spacing",
            |x| x > 0.0 && x <= 1e3,
            "a number in (0, 1000], Δx/h",
        )?;
        let sound_speed = opt(
            &raw.material.sound_speed,
            "material.sound_speed",
            1.0,
            |x| x > 0.0 && x <= 1e6,
            "a number in (0, 1e6]",
        )?;
        let stress = opt(
            &raw.material.stress,
            "material.stress",
            0.0,
            |x| x.abs() <= 100.0,
            "a number in [-100, 100], s = σ0/(ρ0c²)",
        )?;
        let amplitude = opt(
            &raw.initial.amplitude,
            "initial.amplitude",
            1e-6,
            |x| (0.0..0.5).contains(&x),
            "a number in [0, 0.5), units of Δx",
        )?;
        let jitter = opt(
            &raw.initial.jitter,
            "initial.jitter",
            0.0,
            |x| (0.0..0.5).contains(&x),
            "a number in [0, 0.5), units of Δx",
        )?;
        let dt = number(
            &raw.time.dt,
            "time.dt",
            |x| x > 0.0,
            "a number > 0, units of h/c",
        )?;
        let end = number(
            &raw.time.end,
            "time.end",
            |x| x > 0.0,
            "a number > 0, units of h/c",
        )?;
        if end / dt > MAX_STEPS {
            return Err(at(
                raw.time.end.span(),
                format!(
                    "time.end / time.dt = {:.3e} steps exceeds {MAX_STEPS:e}",
                    end / dt
                ),
            ));
        }
        let every = |v: &Option<Spanned<i64>>, key: &str, default: i64, min: i64| {
            v.as_ref().map_or(Ok(default as u64), |v| {
                let x = *v.get_ref();
                if x >= min {
                    Ok(x as u64)
                } else {
                    Err(at(
                        v.span(),
                        format!("{key} = {x} is out of range (expected an integer >= {min})"),
                    ))
                }
            })
        };
        let diagnostics_every = every(
            &raw.output.diagnostics_every,
            "output.diagnostics_every",
            1,
            1,
        )?;
        let snapshot_every = every(&raw.output.snapshot_every, "output.snapshot_every", 0, 0)?;
        let mode = match &raw.initial.mode {
            None => None,
            Some(m) => {
                let k = m.get_ref();
                if k.len() != dim || !k.iter().all(|x| x.is_finite()) {
                    return Err(at(
                        m.span(),
                        format!("initial.mode = {k:?}: expected {dim} finite numbers (units 1/Δx)"),
                    ));
                }
                Some(std::array::from_fn(|a| k.get(a).copied().unwrap_or(0.0)))
            }
        };
        let viscosity = match &raw.effects.viscosity {
            None => None,
            Some(v) => Some(ArtificialViscosity {
                alpha: number(
                    &v.alpha,
                    "effects.viscosity.alpha",
                    |x| (0.0..=10.0).contains(&x),
                    "a number in [0, 10]",
                )?,
                beta: number(
                    &v.beta,
                    "effects.viscosity.beta",
                    |x| (0.0..=10.0).contains(&x),
                    "a number in [0, 10]",
                )?,
            }),
        };
        let xsph = match &raw.effects.xsph {
            None => None,
            Some(v) => Some(number(
                v,
                "effects.xsph",
                |x| (0.0..=1.0).contains(&x),
                "a number in [0, 1]",
            )?),
        };
        let body_force = match &raw.effects.body_force {
            None => None,
            Some(g) => {
                let v = g.get_ref();
                if v.len() != dim || !v.iter().all(|x| x.is_finite() && x.abs() <= 1e6) {
                    return Err(at(
                        g.span(),
                        format!(
                            "effects.body_force = {v:?}: expected {dim} finite numbers in [-1e6, 1e6] (units c²/h)"
                        ),
                    ));
                }
                Some(std::array::from_fn(|a| v.get(a).copied().unwrap_or(0.0)))
            }
        };
        let scene = Scene {
            kernel,
            lattice,
            cells,
            spacing,
            sound_speed,
            stress,
            mode,
            amplitude,
            grow: raw.initial.grow.unwrap_or(false),
            jitter,
            seed: raw.initial.seed.unwrap_or(1),
            density: raw.effects.density.unwrap_or(DensityForm::Summation),
            momentum: raw.effects.momentum.unwrap_or(MomentumName::Symmetric),
            viscosity,
            xsph,
            body_force,
            dt,
            end,
            diagnostics_every,
            snapshot_every,
        };
        // Consistency: particle count, box against the kernel support, the mode against the box.
        let block = periodic_block(lattice, cells, spacing);
        if block.sites.len() > MAX_PARTICLES {
            return Err(at(
                raw.lattice.cells.span(),
                format!(
                    "lattice.cells gives {} particles; the limit is {MAX_PARTICLES}",
                    block.sites.len()
                ),
            ));
        }
        let support = Kernel::new(kernel, dim).expect("dimension 1..=3").support();
        if let Some(a) = (0..dim).find(|&a| block.domain.length[a] <= 2.0 * support) {
            return Err(at(
                raw.lattice.cells.span(),
                format!(
                    "lattice.cells: the periodic box is {:.4} h long on axis {a}, not longer than twice the kernel support {support} h (more cells or a larger spacing)",
                    block.domain.length[a]
                ),
            ));
        }
        if let (Some(k), Some(m)) = (scene.mode, &raw.initial.mode) {
            let probe = Mode {
                k,
                e: [1.0, 0.0, 0.0],
                dx: spacing,
            };
            if !probe.fits(&block.domain) {
                return Err(at(
                    m.span(),
                    format!(
                        "initial.mode = {:?} does not fit the periodic box (k·L/2π must be an integer on every axis)",
                        &k[..dim]
                    ),
                ));
            }
        }
        Ok(scene)
    }

    /// Builds the particles, seeds the mode or jitter, and starts the simulation.
    pub fn start(&self) -> Result<Running, NonFinite> {
        let dim = self.lattice.dim();
        let kernel = Kernel::new(self.kernel, dim).expect("dimension 1..=3");
        let disp = LatticeDispersion::new(&kernel, &Lattice::new(self.lattice), self.spacing)
            .expect("validated spacing and dimensions");
        let rho0 = disp.rho0();
        let c2 = self.sound_speed * self.sound_speed;
        let mut block = periodic_block(self.lattice, self.cells, self.spacing);
        let mut probe = None;
        if let Some(k) = self.mode {
            // Polarisation of the softest branch of D(k) (analysis units c = 1: ω scales with c).
            let d = disp.modal(&k).at_stress(self.stress);
            let w2 = eigenvalues_small(&d, dim)[0];
            let e = match dim {
                1 => [1.0, 0.0, 0.0],
                2 => {
                    let v = eigenvector_2x2(d[0][0], d[0][1], d[1][1], w2, true);
                    [v[0], v[1], 0.0]
                }
                _ => {
                    let eig = nalgebra::Matrix3::from_fn(|i, j| d[i][j]).symmetric_eigen();
                    let c = eig.eigenvalues.imin();
                    let v = eig.eigenvectors.column(c);
                    [v[0], v[1], v[2]]
                }
            };
            let mode = Mode {
                k,
                e,
                dx: self.spacing,
            };
            let rate = if self.grow {
                self.sound_speed * growth_rate(w2)
            } else {
                0.0
            };
            mode.seed(&mut block, self.amplitude * self.spacing, rate);
            probe = Some((mode, block.sites.clone()));
        }
        if self.jitter > 0.0 {
            let mut state = self.seed;
            for x in &mut block.particles.x {
                for c in x.iter_mut().take(dim) {
                    *c += self.jitter * self.spacing * uniform(&mut state);
                }
                block.domain.wrap(x);
            }
        }
        for r in &mut block.particles.rho {
            *r = rho0;
        }
        let model = FluidModel {
            kernel,
            h: 1.0,
            eos: LinearEos {
                c: self.sound_speed,
                rho0,
                sigma0: self.stress * rho0 * c2,
            },
            density: self.density,
            momentum: self.momentum,
            viscosity: self.viscosity,
            xsph: self.xsph,
            body_force: self.body_force,
        };
        Ok(Running {
            sim: Simulation::new(block.particles, block.domain, model)?,
            probe,
        })
    }
}

/// A deterministic uniform number in [−1, 1) (splitmix64): the same seed gives the same jitter
/// on every machine.
pub fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}
