//! Scene files (TOML): a periodic lattice block or bodies (box, disc, ring, bar) cut from a
//! lattice, a fluid or an elastic solid, the initial state (background stress, velocities, a
//! seeded mode or jitter), the effects to compute, the step (fixed or CFL) and the outputs.
//! Every key, its unit and default are listed in README ("Scene files"). Unknown keys, wrong
//! types and out-of-range values are refused with `FILE:LINE: key: message` naming the
//! accepted range.
//!
//! What is validated, before anything is allocated:
//! - the file: at most [`MAX_SCENE_BYTES`], UTF-8 (the line and key of the first bad byte),
//!   TOML (syntax errors, duplicate keys, numbers that overflow f64 or i64, wrong types and
//!   unknown keys name their line and dotted key), and not empty;
//! - every number: finite (`nan` and `inf` are TOML floats and are refused) and in the range
//!   its message states; every vector: one component per dimension;
//! - consistency: one of spacing and h_over_dx, one of dt and cfl, a block or bodies, keys a
//!   shape or material does not take, a seeded mode that fits the periodic box, effects the
//!   material and scheme take, `grow` and `amplitude` only with a mode, `seed` only with
//!   jitter, a box longer than twice the support;
//! - size: at most [`MAX_PARTICLES`] particles, [`MAX_NEIGHBOURS`] neighbours per particle,
//!   [`MAX_PAIRS`] neighbour pairs, [`MAX_BODIES`] bodies, and at most [`MAX_STEPS`] steps (a
//!   fixed step: end/dt; a CFL step: a lower bound from Δt ≤ cfl·h/c).

use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::lattice_block::{Block, Mode, periodic_block};
use super::model::{Model, StepError};
use super::output::num;
use super::particles::Domain;
use super::simulation::{Simulation, seed_integrated_fields};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::random::uniform;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{
    ArtificialStress, ArtificialViscosity, DensityForm, Elastic, LinearEos, MomentumName,
};
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::eigen::{eigenvalues_small, eigenvector_2x2, growth_rate};

/// Largest number of particles a scene may create (about 0.5 GiB of particle state; the
/// neighbour lists are bounded by [`MAX_PAIRS`]).
pub const MAX_PARTICLES: usize = 2_000_000;
/// Largest number of steps a scene may ask for.
pub const MAX_STEPS: f64 = 1e8;
/// Largest number of lattice sites within a particle's kernel support, V_d (R/q)^d for the
/// support R and spacing q = Δx/h (the periodic block's lattice sums hold half of them).
pub const MAX_NEIGHBOURS: f64 = 1e5;
/// Largest estimated number of neighbour pairs, particles × min(neighbours, particles − 1):
/// at 48 bytes per neighbour and 4 per Verlet candidate, about 10 GiB of neighbour lists
/// (2e6 particles with 100 neighbours each, a 3D block at h/Δx = 1.3).
pub const MAX_PAIRS: f64 = 2e8;
/// Largest number of `[[body]]` tables.
pub const MAX_BODIES: usize = 1000;
/// Largest number of lattice cells covering the bodies (their sites are generated and cut
/// to shape; four times [`MAX_PARTICLES`] leaves room for round shapes and several sites per
/// cell).
pub const MAX_BODY_CELLS: u64 = 4 * MAX_PARTICLES as u64;
/// Largest scene file: a scene is a few hundred bytes, [`MAX_BODIES`] bodies some 200 kB.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;
/// Longest message of a [`SceneError`] (a value quoted in it is cut short beyond this).
const MAX_MESSAGE: usize = 400;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    kernel: Spanned<String>,
    lattice: LatticeSection,
    #[serde(default)]
    body: Vec<Spanned<BodySection>>,
    #[serde(default)]
    boundary: BoundarySection,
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
    cells: Option<Spanned<Vec<i64>>>,
    spacing: Option<Spanned<f64>>,
    h_over_dx: Option<Spanned<f64>>,
    dx: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodySection {
    shape: Spanned<String>,
    lo: Option<Spanned<Vec<f64>>>,
    hi: Option<Spanned<Vec<f64>>>,
    centre: Option<Spanned<Vec<f64>>>,
    radius: Option<Spanned<f64>>,
    inner_radius: Option<Spanned<f64>>,
    outer_radius: Option<Spanned<f64>>,
    velocity: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoundarySection {
    periodic: Option<Spanned<Vec<bool>>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialSection {
    kind: Option<Spanned<String>>,
    sound_speed: Option<Spanned<f64>>,
    stress: Option<Spanned<f64>>,
    density: Option<Spanned<f64>>,
    youngs_modulus: Option<Spanned<f64>>,
    poisson_ratio: Option<Spanned<f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSection {
    mode: Option<Spanned<Vec<f64>>>,
    amplitude: Option<Spanned<f64>>,
    grow: Option<Spanned<bool>>,
    jitter: Option<Spanned<f64>>,
    seed: Option<Spanned<u64>>,
    velocity: Option<Spanned<Vec<f64>>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsSection {
    density: Option<DensityForm>,
    momentum: Option<Spanned<MomentumName>>,
    scheme: Option<Spanned<ShapeScheme>>,
    viscosity: Option<ViscositySection>,
    artificial_stress: Option<ArtificialStressSection>,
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
struct ArtificialStressSection {
    epsilon: Spanned<f64>,
    n: Option<Spanned<i64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TimeSection {
    dt: Option<Spanned<f64>>,
    cfl: Option<Spanned<f64>>,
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

/// A body's shape (lengths in the scene's length unit).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The half-open box `lo ≤ x < hi` (any dimension).
    Box {
        /// Lower corner.
        lo: Vec3,
        /// Upper corner.
        hi: Vec3,
    },
    /// The bar `lo ≤ x < hi` of a 1D scene.
    Bar {
        /// Left end.
        lo: f64,
        /// Right end.
        hi: f64,
    },
    /// `|x − centre| < radius` (a disc in 2D, a ball in 3D).
    Disc {
        /// Centre.
        centre: Vec3,
        /// Radius.
        radius: f64,
    },
    /// `inner ≤ |x − centre| < outer` (a ring in 2D, a shell in 3D).
    Ring {
        /// Centre.
        centre: Vec3,
        /// Inner radius.
        inner: f64,
        /// Outer radius.
        outer: f64,
    },
}

/// A body: a shape cut from the scene's lattice, moving with a uniform velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The shape.
    pub shape: Shape,
    /// Initial velocity.
    pub velocity: Vec3,
}

/// The particles' arrangement.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A block of conventional lattice cells, periodic on the axes `periodic` names.
    Block {
        /// Cells per axis.
        cells: [usize; 3],
        /// Periodicity per axis.
        periodic: [bool; 3],
    },
    /// Bodies with free boundaries.
    Bodies(Vec<Body>),
}

/// The material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Material {
    /// A fluid with the linear equation of state of sound speed c.
    Fluid {
        /// Sound speed c.
        sound_speed: f64,
    },
    /// A linear-elastic solid.
    Solid(Elastic),
}

/// The step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// A fixed Δt.
    Fixed(f64),
    /// Δt = C · min(h/(c + max|v|), sqrt(h/max|a|)), recomputed every step.
    Cfl(f64),
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Kernel.
    pub kernel: KernelName,
    /// Lattice.
    pub lattice: LatticeName,
    /// Spacing Δx/h.
    pub spacing: f64,
    /// Δx in the scene's length unit (h = dx/spacing).
    pub dx: f64,
    /// Block or bodies.
    pub geometry: Geometry,
    /// Fluid or solid.
    pub material: Material,
    /// Reference density: particle mass ρ_ref Δx^d; a body's initial density.
    pub density: f64,
    /// Background stress s = σ0/(ρ0c²) (c: the fluid's c, a bar's sqrt(E/ρ0), a solid's
    /// bulk sound speed).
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
    /// Initial uniform velocity of a block.
    pub velocity: Vec3,
    /// Density evaluation.
    pub density_form: DensityForm,
    /// Momentum form.
    pub momentum: MomentumName,
    /// Shape-function scheme.
    pub scheme: ShapeScheme,
    /// Artificial viscosity, if named.
    pub viscosity: Option<ArtificialViscosity>,
    /// Artificial stress (ε, n), if named.
    pub artificial_stress: Option<(f64, i32)>,
    /// XSPH ε, if named.
    pub xsph: Option<f64>,
    /// Body force per unit mass, if named.
    pub body_force: Option<[f64; 3]>,
    /// The step.
    pub step: Step,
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

/// The 1-based line of byte `at` (clamped to the text; any byte offset, not only a character
/// boundary): at most the text's `'\n'` count plus one.
fn line_of(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// `message` on one line and of bounded length: control characters (newlines included) and
/// the Unicode line separators are escaped, and text past [`MAX_MESSAGE`] characters is cut.
fn one_line(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4 * MAX_MESSAGE));
    for (n, c) in message.chars().enumerate() {
        if n == MAX_MESSAGE {
            out.push_str(" …");
            break;
        }
        if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}') {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A key as quoted in a message: without quotes, on one line, at most 64 characters.
fn clean_key(k: &str) -> String {
    let k = one_line(k.trim().trim_matches(|c| c == '"' || c == '\''));
    match k.char_indices().nth(64) {
        Some((i, _)) => format!("{}…", &k[..i]),
        None => k,
    }
}

/// The dotted key that byte `at` of the text belongs to, as far as its lines tell: the last
/// `[table]` or `[[array]]` header at or above it (array entries numbered from 0, as
/// `body[1]`) and the key left of `=` on the last line at or above it in that table (so a
/// value continued over lines keeps its key). `None` before the first key or header. Used for
/// the TOML errors that carry no key path (syntax errors, duplicate keys, overflowing
/// numbers); never panics, whatever the text.
fn key_at(text: &str, at: usize) -> Option<String> {
    let mut table: Option<String> = None;
    let mut arrays: Vec<(String, usize)> = Vec::new();
    let mut key: Option<String> = None;
    let mut start = 0;
    for line in text.split('\n') {
        if start > at {
            break;
        }
        start += line.len() + 1;
        let t = line.trim();
        if t.starts_with('#') {
            continue;
        }
        if let Some(inner) = t.strip_prefix('[') {
            let array = inner.starts_with('[');
            let name = clean_key(
                inner
                    .trim_start_matches('[')
                    .split(']')
                    .next()
                    .unwrap_or(""),
            );
            table = Some(if array {
                let i = match arrays.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, count)) => {
                        *count += 1;
                        *count - 1
                    }
                    None => {
                        arrays.push((name.clone(), 1));
                        0
                    }
                };
                format!("{name}[{i}]")
            } else {
                name
            });
            key = None;
        } else if let Some(eq) = t.find('=') {
            let k = clean_key(&t[..eq]);
            if !k.is_empty() {
                key = Some(k);
            }
        }
    }
    match (table, key) {
        (Some(t), Some(k)) => Some(format!("{t}.{k}")),
        (t, k) => k.or(t),
    }
}

/// A TOML error as a [`SceneError`]: its line, and its dotted key (the deserialiser's key path
/// where it has one, an array entry numbered as [`key_at`] does; else [`key_at`] of its span),
/// unless the message already names the key (`missing field`, `unknown field`).
fn toml_error(text: &str, file: &str, e: &toml::de::Error) -> SceneError {
    let message = e.message().trim().replace('\n', " ");
    let at = e.span().map_or(0, |s| s.start);
    // Without its input the error's Display ends with the key path: "in `lattice.spacing`".
    let mut bare = e.clone();
    bare.set_input(None);
    let path = bare.to_string().lines().rev().find_map(|l| {
        l.strip_prefix("in `")?
            .strip_suffix('`')
            .map(str::to_string)
    });
    let near = key_at(text, at);
    // The deserialiser names `body.radius`; the lines tell which body.
    let path = path.map(|p| match (&near, p.split_once('.')) {
        (Some(n), Some((head, rest))) if n.starts_with(&format!("{head}[")) => {
            let entry = n.split('.').next().unwrap_or(head);
            format!("{entry}.{rest}")
        }
        (Some(n), None) if n.starts_with(&format!("{p}[")) => {
            n.split('.').next().unwrap_or(&p).to_string()
        }
        _ => p,
    });
    let names_its_key =
        message.starts_with("missing field") || message.starts_with("unknown field");
    let key = if names_its_key { path } else { path.or(near) };
    SceneError {
        file: file.to_string(),
        line: line_of(text, at),
        message: one_line(&match key {
            Some(k) => format!("{k}: {message}"),
            None => message,
        }),
    }
}

/// At most four numbers of a list, for messages (a hostile list can be long).
fn short_list<T: std::fmt::Debug>(v: &[T]) -> String {
    if v.len() <= 4 {
        format!("{v:?}")
    } else {
        format!("[{:?}, {:?}, … ({} numbers)]", v[0], v[1], v.len())
    }
}

/// Validation helpers bound to one file's text.
struct Check<'a> {
    text: &'a str,
    file: &'a str,
}

impl Check<'_> {
    fn at(&self, span: Range<usize>, message: String) -> SceneError {
        SceneError {
            file: self.file.to_string(),
            line: line_of(self.text, span.start),
            message: one_line(&message),
        }
    }

    fn number(
        &self,
        v: &Spanned<f64>,
        key: &str,
        ok: impl Fn(f64) -> bool,
        range: &str,
    ) -> Result<f64, SceneError> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.at(
                v.span(),
                format!("{key} = {} is out of range (expected {range})", num(x)),
            ))
        }
    }

    fn opt(
        &self,
        v: &Option<Spanned<f64>>,
        key: &str,
        default: f64,
        ok: impl Fn(f64) -> bool,
        range: &str,
    ) -> Result<f64, SceneError> {
        v.as_ref()
            .map_or(Ok(default), |v| self.number(v, key, ok, range))
    }

    /// A vector of `dim` finite numbers with `|x| ≤ bound`.
    fn vector(
        &self,
        v: &Spanned<Vec<f64>>,
        key: &str,
        dim: usize,
        bound: f64,
        unit: &str,
    ) -> Result<Vec3, SceneError> {
        let x = v.get_ref();
        if x.len() != dim || !x.iter().all(|c| c.is_finite() && c.abs() <= bound) {
            return Err(self.at(
                v.span(),
                format!(
                    "{key} = {}: expected {dim} finite numbers in [-{bound:e}, {bound:e}] ({unit})",
                    short_list(x)
                ),
            ));
        }
        Ok(std::array::from_fn(|a| x.get(a).copied().unwrap_or(0.0)))
    }
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        Scene::parse(&Scene::read_text(path)?, &path.display().to_string())
    }

    /// A scene file's text, not yet parsed: at most [`MAX_SCENE_BYTES`] (read no further, so
    /// a device or a huge file is refused without reading it all) and UTF-8 (the line and key
    /// of the first invalid byte are named).
    pub fn read_text(path: &Path) -> Result<String, SceneError> {
        use std::io::Read as _;
        let file = path.display().to_string();
        let whole = |message: String| SceneError {
            file: file.clone(),
            line: 0,
            message: one_line(&message),
        };
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENE_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|e| whole(format!("cannot read: {e}")))?;
        if bytes.len() as u64 > MAX_SCENE_BYTES {
            return Err(whole(format!(
                "the file is larger than {MAX_SCENE_BYTES} bytes (a scene is a few hundred)"
            )));
        }
        String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let bytes = e.as_bytes();
            let text = String::from_utf8_lossy(&bytes[..at]);
            let line = text.bytes().filter(|&b| b == b'\n').count() + 1;
            let column = text[text.rfind('\n').map_or(0, |i| i + 1)..]
                .chars()
                .count()
                + 1;
            let key = key_at(&text, at).map_or(String::new(), |k| format!("{k}: "));
            SceneError {
                file: file.clone(),
                line,
                message: one_line(&format!(
                    "{key}not UTF-8 text (invalid byte 0x{:02x} at column {column})",
                    bytes[at]
                )),
            }
        })
    }

    /// The dimension.
    pub fn dim(&self) -> usize {
        self.lattice.dim()
    }

    /// The smoothing length h = dx/spacing.
    pub fn h(&self) -> f64 {
        self.dx / self.spacing
    }

    /// The same scene at half the resolution: Δx doubled at the same h/Δx (so h doubles), and
    /// a fixed Δt doubled with it (the same Courant number).
    pub fn coarsened(&self) -> Scene {
        let mut s = self.clone();
        s.dx *= 2.0;
        if let Step::Fixed(dt) = s.step {
            s.step = Step::Fixed(2.0 * dt);
        }
        s
    }

    /// Parses and validates scene text (`file` names it in messages). Any text gives a scene
    /// or one [`SceneError`] (one line, its line number at most the text's line count), never
    /// a panic.
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        let ck = Check { text, file };
        if text.len() as u64 > MAX_SCENE_BYTES {
            return Err(ck.at(
                0..0,
                format!(
                    "the text is larger than {MAX_SCENE_BYTES} bytes (a scene is a few hundred)"
                ),
            ));
        }
        if text.lines().all(|l| {
            let t = l.trim();
            t.is_empty() || t.starts_with('#')
        }) {
            return Err(ck.at(
                0..0,
                "missing field `kernel`: the file has no keys (it is empty, or only comments and blank lines); a scene needs kernel, [lattice] and [time]".into(),
            ));
        }
        let raw: SceneFile = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        if raw.body.len() > MAX_BODIES {
            return Err(ck.at(
                raw.body[MAX_BODIES].span(),
                format!(
                    "body: {} [[body]] tables, more than the limit {MAX_BODIES}",
                    raw.body.len()
                ),
            ));
        }
        let kernel: KernelName =
            raw.kernel
                .get_ref()
                .parse()
                .map_err(|e: crate::kernel::KernelError| {
                    ck.at(raw.kernel.span(), format!("kernel: {e}"))
                })?;
        let lat = &raw.lattice;
        let lattice: LatticeName =
            lat.name
                .get_ref()
                .parse()
                .map_err(|e: crate::lattice::UnknownLattice| {
                    ck.at(lat.name.span(), format!("lattice.name: {e}"))
                })?;
        let dim = lattice.dim();
        let spacing = match (&lat.spacing, &lat.h_over_dx) {
            (Some(q), None) => ck.number(
                q,
                "lattice.spacing",
                |x| x > 0.0 && x <= 1e3,
                "a number in (0, 1000], Δx/h",
            )?,
            (None, Some(r)) => {
                1.0 / ck.number(
                    r,
                    "lattice.h_over_dx",
                    |x| (1e-3..=1e3).contains(&x),
                    "a number in [0.001, 1000], h/Δx",
                )?
            }
            _ => {
                return Err(ck.at(
                    lat.name.span(),
                    "lattice: give exactly one of spacing (Δx/h) and h_over_dx (h/Δx)".into(),
                ));
            }
        };
        let dx = ck.opt(
            &lat.dx,
            "lattice.dx",
            spacing,
            |x| (1e-9..=1e6).contains(&x),
            "a number in [1e-9, 1e6], the spacing in length units",
        )?;
        let geometry = Scene::geometry(&ck, &raw, dim)?;
        let density = ck.opt(
            &raw.material.density,
            "material.density",
            1.0,
            |x| x > 0.0 && x <= 1e9,
            "a number in (0, 1e9]",
        )?;
        let material = Scene::material(&ck, &raw.material)?;
        let stress = ck.opt(
            &raw.material.stress,
            "material.stress",
            0.0,
            |x| x.abs() <= 100.0,
            "a number in [-100, 100], s = σ0/(ρ0c²)",
        )?;
        let unit = |x: f64| (0.0..0.5).contains(&x);
        let amplitude = ck.opt(
            &raw.initial.amplitude,
            "initial.amplitude",
            1e-6,
            unit,
            "a number in [0, 0.5), units of Δx",
        )?;
        let jitter = ck.opt(
            &raw.initial.jitter,
            "initial.jitter",
            0.0,
            unit,
            "a number in [0, 0.5), units of Δx",
        )?;
        let velocity = match &raw.initial.velocity {
            None => [0.0; 3],
            Some(v) => ck.vector(v, "initial.velocity", dim, 1e9, "velocity units")?,
        };
        let (step, end) = Scene::time(&ck, &raw.time)?;
        // An interval longer than the longest run would never fire: at most MAX_STEPS.
        let every = |v: &Option<Spanned<i64>>, key: &str, default: i64, min: i64| {
            v.as_ref().map_or(Ok(default as u64), |v| {
                let x = *v.get_ref();
                if x >= min && x as f64 <= MAX_STEPS {
                    Ok(x as u64)
                } else {
                    Err(ck.at(
                        v.span(),
                        format!(
                            "{key} = {x} is out of range (expected an integer in {min}..={MAX_STEPS:e})"
                        ),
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
            // |k| ≤ 1000: the zone boundary is π, larger k are aliases whose phases lose digits.
            Some(m) => Some(ck.vector(m, "initial.mode", dim, 1e3, "units 1/Δx")?),
        };
        if let (Some(v), Geometry::Bodies(_)) = (&raw.initial.velocity, &geometry) {
            return Err(ck.at(
                v.span(),
                "initial.velocity: bodies take their own velocity (body[i].velocity); initial.velocity is for a lattice block".into(),
            ));
        }
        let fx = &raw.effects;
        let viscosity = match &fx.viscosity {
            None => None,
            Some(v) => {
                let ok = |x: f64| (0.0..=10.0).contains(&x);
                Some(ArtificialViscosity {
                    alpha: ck.number(
                        &v.alpha,
                        "effects.viscosity.alpha",
                        ok,
                        "a number in [0, 10]",
                    )?,
                    beta: ck.number(
                        &v.beta,
                        "effects.viscosity.beta",
                        ok,
                        "a number in [0, 10]",
                    )?,
                })
            }
        };
        let artificial_stress = match &fx.artificial_stress {
            None => None,
            Some(a) => {
                let eps = ck.number(
                    &a.epsilon,
                    "effects.artificial_stress.epsilon",
                    |x| (0.0..=10.0).contains(&x),
                    "a number in [0, 10]",
                )?;
                let n = match &a.n {
                    None => 4,
                    Some(n) if (1..=16).contains(n.get_ref()) => *n.get_ref() as i32,
                    Some(n) => {
                        return Err(ck.at(
                            n.span(),
                            format!(
                                "effects.artificial_stress.n = {} is out of range (expected an integer in 1..=16)",
                                n.get_ref()
                            ),
                        ));
                    }
                };
                Some((eps, n))
            }
        };
        let xsph = match &fx.xsph {
            None => None,
            Some(v) => Some(ck.number(
                v,
                "effects.xsph",
                |x| (0.0..=1.0).contains(&x),
                "a number in [0, 1]",
            )?),
        };
        let body_force = match &fx.body_force {
            None => None,
            Some(g) => Some(ck.vector(g, "effects.body_force", dim, 1e6, "acceleration units")?),
        };
        let momentum = match &fx.momentum {
            None => MomentumName::Symmetric,
            Some(m) => {
                if matches!(material, Material::Solid(_)) && *m.get_ref() != MomentumName::Symmetric
                {
                    return Err(ck.at(
                        m.span(),
                        "effects.momentum: a solid takes the symmetric form only".into(),
                    ));
                }
                *m.get_ref()
            }
        };
        let scheme = match &fx.scheme {
            None => ShapeScheme::Sph,
            Some(v) => {
                let sch = *v.get_ref();
                let clash = if sch == ShapeScheme::Sph {
                    None
                } else if matches!(material, Material::Solid(_)) {
                    Some("a solid takes scheme sph only")
                } else if viscosity.is_some() {
                    Some("effects.viscosity needs scheme sph")
                } else if artificial_stress.is_some()
                    && matches!(sch, ShapeScheme::Mls | ShapeScheme::SymmetrisedMls)
                {
                    Some("effects.artificial_stress needs scheme sph or corrected")
                } else {
                    None
                };
                if let Some(why) = clash {
                    return Err(ck.at(v.span(), format!("effects.scheme = \"{sch}\": {why}")));
                }
                sch
            }
        };
        let scene = Scene {
            kernel,
            lattice,
            spacing,
            dx,
            geometry,
            material,
            density,
            stress,
            mode,
            amplitude,
            grow: raw.initial.grow.as_ref().is_some_and(|g| *g.get_ref()),
            jitter,
            seed: raw.initial.seed.as_ref().map_or(1, |s| *s.get_ref()),
            velocity,
            density_form: fx.density.unwrap_or(DensityForm::Summation),
            momentum,
            scheme,
            viscosity,
            artificial_stress,
            xsph,
            body_force,
            step,
            end,
            diagnostics_every,
            snapshot_every,
        };
        scene.check_consistency(&ck, &raw)?;
        Ok(scene)
    }

    fn geometry(ck: &Check, raw: &SceneFile, dim: usize) -> Result<Geometry, SceneError> {
        let lat = &raw.lattice;
        match (&lat.cells, raw.body.is_empty()) {
            (Some(cells), true) => {
                let v = cells.get_ref();
                if v.len() != dim || v.iter().any(|&c| !(1..=100_000).contains(&c)) {
                    return Err(ck.at(
                        cells.span(),
                        format!(
                            "lattice.cells = {v:?}: expected {dim} integers in 1..=100000 for the {} lattice",
                            lat.name.get_ref()
                        ),
                    ));
                }
                let periodic = match &raw.boundary.periodic {
                    None => std::array::from_fn(|a| a < dim),
                    Some(p) if p.get_ref().len() == dim => {
                        std::array::from_fn(|a| p.get_ref().get(a).copied().unwrap_or(false))
                    }
                    Some(p) => {
                        return Err(ck.at(
                            p.span(),
                            format!("boundary.periodic: expected {dim} booleans, one per axis"),
                        ));
                    }
                };
                Ok(Geometry::Block {
                    cells: std::array::from_fn(|a| v.get(a).map_or(1, |&c| c as usize)),
                    periodic,
                })
            }
            (None, false) => {
                if let Some(p) = &raw.boundary.periodic {
                    return Err(ck.at(
                        p.span(),
                        "boundary.periodic: bodies have free boundaries (periodic axes need a lattice block, lattice.cells)".into(),
                    ));
                }
                raw.body
                    .iter()
                    .enumerate()
                    .map(|(i, b)| Scene::body(ck, b, i, dim))
                    .collect::<Result<_, _>>()
                    .map(Geometry::Bodies)
            }
            (Some(cells), false) => Err(ck.at(
                cells.span(),
                "lattice.cells: give either a lattice block (lattice.cells) or bodies ([[body]]), not both".into(),
            )),
            (None, true) => Err(ck.at(
                lat.name.span(),
                "lattice: give lattice.cells for a periodic block, or [[body]] tables".into(),
            )),
        }
    }

    fn body(
        ck: &Check,
        b: &Spanned<BodySection>,
        i: usize,
        dim: usize,
    ) -> Result<Body, SceneError> {
        let span = b.span();
        let b = b.get_ref();
        let key = |k: &str| format!("body[{i}].{k}");
        let missing = |k: &str| {
            ck.at(
                span.clone(),
                format!("{}: required for shape {}", key(k), b.shape.get_ref()),
            )
        };
        let length = |v: &Option<Spanned<f64>>, k: &str| -> Result<f64, SceneError> {
            let v = v.as_ref().ok_or_else(|| missing(k))?;
            ck.number(v, &key(k), |x| x > 0.0 && x <= 1e9, "a length in (0, 1e9]")
        };
        let point = |v: &Option<Spanned<Vec<f64>>>, k: &str, n: usize| {
            let v = v.as_ref().ok_or_else(|| missing(k))?;
            ck.vector(v, &key(k), n, 1e9, "length units")
        };
        // Keys a shape does not take are refused rather than ignored.
        let unused = |present: &[(&str, bool)]| -> Result<(), SceneError> {
            match present.iter().find(|(_, p)| *p) {
                Some((k, _)) => Err(ck.at(
                    span.clone(),
                    format!("{}: not a key of shape {}", key(k), b.shape.get_ref()),
                )),
                None => Ok(()),
            }
        };
        // The keys of round shapes, which boxes and bars do not take.
        let round_keys = [
            ("centre", b.centre.is_some()),
            ("radius", b.radius.is_some()),
            ("inner_radius", b.inner_radius.is_some()),
            ("outer_radius", b.outer_radius.is_some()),
        ];
        let shape = match b.shape.get_ref().as_str() {
            "box" => {
                unused(&round_keys)?;
                let (lo, hi) = (point(&b.lo, "lo", dim)?, point(&b.hi, "hi", dim)?);
                if (0..dim).any(|a| hi[a] <= lo[a]) {
                    return Err(ck.at(span, format!("{}: must exceed lo on every axis", key("hi"))));
                }
                Shape::Box { lo, hi }
            }
            "bar" => {
                if dim != 1 {
                    return Err(ck.at(
                        b.shape.span(),
                        format!(
                            "{}: a bar needs a 1D lattice (chain); use box",
                            key("shape")
                        ),
                    ));
                }
                unused(&round_keys)?;
                let (lo, hi) = (point(&b.lo, "lo", 1)?[0], point(&b.hi, "hi", 1)?[0]);
                if hi <= lo {
                    return Err(ck.at(span, format!("{}: must exceed lo", key("hi"))));
                }
                Shape::Bar { lo, hi }
            }
            "disc" | "ring" if dim == 1 => {
                return Err(ck.at(
                    b.shape.span(),
                    format!(
                        "{}: {} needs a 2D or 3D lattice",
                        key("shape"),
                        b.shape.get_ref()
                    ),
                ));
            }
            "disc" => {
                unused(&[
                    ("lo", b.lo.is_some()),
                    ("hi", b.hi.is_some()),
                    ("inner_radius", b.inner_radius.is_some()),
                    ("outer_radius", b.outer_radius.is_some()),
                ])?;
                Shape::Disc {
                    centre: point(&b.centre, "centre", dim)?,
                    radius: length(&b.radius, "radius")?,
                }
            }
            "ring" => {
                unused(&[
                    ("lo", b.lo.is_some()),
                    ("hi", b.hi.is_some()),
                    ("radius", b.radius.is_some()),
                ])?;
                let inner = length(&b.inner_radius, "inner_radius")?;
                let outer = length(&b.outer_radius, "outer_radius")?;
                if outer <= inner {
                    return Err(ck.at(
                        span,
                        format!("{}: must exceed inner_radius", key("outer_radius")),
                    ));
                }
                Shape::Ring {
                    centre: point(&b.centre, "centre", dim)?,
                    inner,
                    outer,
                }
            }
            other => {
                return Err(ck.at(
                    b.shape.span(),
                    format!(
                        "{}: unknown shape '{other}' (expected box, bar, disc or ring)",
                        key("shape")
                    ),
                ));
            }
        };
        let velocity = match &b.velocity {
            None => [0.0; 3],
            Some(v) => ck.vector(v, &key("velocity"), dim, 1e9, "velocity units")?,
        };
        Ok(Body { shape, velocity })
    }

    fn material(ck: &Check, m: &MaterialSection) -> Result<Material, SceneError> {
        let kind = m.kind.as_ref().map_or("fluid", |k| k.get_ref().as_str());
        let refuse = |v: &Option<Spanned<f64>>, key: &str| match v {
            Some(v) => Err(ck.at(
                v.span(),
                format!("material.{key}: not a key of material kind {kind}"),
            )),
            None => Ok(()),
        };
        match kind {
            "fluid" => {
                refuse(&m.youngs_modulus, "youngs_modulus")?;
                refuse(&m.poisson_ratio, "poisson_ratio")?;
                Ok(Material::Fluid {
                    sound_speed: ck.opt(
                        &m.sound_speed,
                        "material.sound_speed",
                        1.0,
                        |x| x > 0.0 && x <= 1e6,
                        "a number in (0, 1e6]",
                    )?,
                })
            }
            "solid" => {
                refuse(&m.sound_speed, "sound_speed")?;
                let e = m.youngs_modulus.as_ref().ok_or_else(|| {
                    ck.at(
                        m.kind.as_ref().map_or(0..0, |k| k.span()),
                        "material.youngs_modulus: required for a solid".into(),
                    )
                })?;
                Ok(Material::Solid(Elastic {
                    youngs_modulus: ck.number(
                        e,
                        "material.youngs_modulus",
                        |x| x > 0.0 && x <= 1e15,
                        "a number in (0, 1e15]",
                    )?,
                    poisson_ratio: ck.opt(
                        &m.poisson_ratio,
                        "material.poisson_ratio",
                        0.25,
                        |x| x > -1.0 && x < 0.5,
                        "a number in (-1, 0.5)",
                    )?,
                }))
            }
            other => Err(ck.at(
                m.kind.as_ref().map_or(0..0, |k| k.span()),
                format!("material.kind: unknown kind '{other}' (expected fluid or solid)"),
            )),
        }
    }

    fn time(ck: &Check, t: &TimeSection) -> Result<(Step, f64), SceneError> {
        let end = ck.number(&t.end, "time.end", |x| x > 0.0, "a number > 0, time units")?;
        let step = match (&t.dt, &t.cfl) {
            (Some(dt), None) => {
                // A step longer than the run would overshoot time.end in its one step.
                let dt = ck.number(
                    dt,
                    "time.dt",
                    |x| x > 0.0 && x <= end,
                    &format!("a number > 0 and <= time.end = {}, time units", num(end)),
                )?;
                if end / dt > MAX_STEPS {
                    return Err(ck.at(
                        t.end.span(),
                        format!(
                            "time.end / time.dt = {:.3e} steps exceeds {MAX_STEPS:e}",
                            end / dt
                        ),
                    ));
                }
                Step::Fixed(dt)
            }
            (None, Some(c)) => Step::Cfl(ck.number(
                c,
                "time.cfl",
                |x| x > 0.0 && x <= 1.0,
                "a Courant number in (0, 1]",
            )?),
            _ => {
                return Err(ck.at(t.end.span(), "time: give exactly one of dt and cfl".into()));
            }
        };
        Ok((step, end))
    }

    /// Particle count, box against the kernel support, the mode against the box, effects
    /// against the material.
    fn check_consistency(&self, ck: &Check, raw: &SceneFile) -> Result<(), SceneError> {
        let dim = self.dim();
        let where_ = raw
            .lattice
            .cells
            .as_ref()
            .map_or(raw.lattice.name.span(), |c| c.span());
        // Bodies: the lattice cells covering them are bounded before any site is generated.
        if let Geometry::Bodies(bodies) = &self.geometry {
            let mut total = 0u64;
            for (i, b) in bodies.iter().enumerate() {
                total = total.saturating_add(self.body_cells(b).unwrap_or(u64::MAX));
                if total > MAX_BODY_CELLS {
                    return Err(ck.at(
                        raw.body[i].span(),
                        format!(
                            "body[{i}]: the bodies up to and including this one span more than {MAX_BODY_CELLS} lattice cells of side lattice.dx (smaller bodies or a larger lattice.dx)"
                        ),
                    ));
                }
            }
        }
        let count = self.particle_count();
        if count > MAX_PARTICLES {
            let what = if raw.body.is_empty() {
                "lattice.cells gives"
            } else {
                "the bodies hold"
            };
            return Err(ck.at(
                where_,
                format!("{what} {count} particles; the limit is {MAX_PARTICLES}"),
            ));
        }
        if count == 0 {
            return Err(ck.at(
                where_,
                "the bodies contain no lattice site (larger bodies or a smaller lattice.dx)".into(),
            ));
        }
        let support = Kernel::new(self.kernel, dim)
            .expect("dimension 1..=3")
            .support();
        // Neighbours per particle, V_d (R/q)^d, and pairs, before any neighbour list is built.
        let spacing_key = match (&raw.lattice.spacing, &raw.lattice.h_over_dx) {
            (Some(q), _) => ("lattice.spacing", q.span()),
            (_, Some(r)) => ("lattice.h_over_dx", r.span()),
            _ => ("lattice", raw.lattice.name.span()),
        };
        let ball = [2.0, std::f64::consts::PI, 4.0 * std::f64::consts::PI / 3.0][dim - 1];
        let neighbours = ball * (support / self.spacing).powi(dim as i32);
        if neighbours > MAX_NEIGHBOURS {
            // The bound, a little inside so that the value shown is accepted.
            let q_min = support * (ball / MAX_NEIGHBOURS).powf(1.0 / dim as f64) * (1.0 + 1e-3);
            let expected = if spacing_key.0 == "lattice.h_over_dx" {
                format!("h_over_dx <= {:.4}", 1.0 / q_min)
            } else {
                format!("spacing >= {:.4e}", q_min)
            };
            return Err(ck.at(
                spacing_key.1,
                format!(
                    "{}: spacing Δx/h = {} puts about {neighbours:.2e} lattice sites within the kernel support {support} h, more than the limit {MAX_NEIGHBOURS:e} (expected {expected})",
                    spacing_key.0,
                    num(self.spacing),
                ),
            ));
        }
        let pairs = count as f64 * neighbours.min(count as f64 - 1.0);
        if pairs > MAX_PAIRS {
            return Err(ck.at(
                where_,
                format!(
                    "{count} particles with about {neighbours:.0} neighbours each make {pairs:.2e} neighbour pairs, more than the limit {MAX_PAIRS:e} (fewer particles or a larger spacing Δx/h)"
                ),
            ));
        }
        if let Step::Cfl(cfl) = self.step {
            // Every step is at most cfl·h/c (the signal term of the CFL step, velocities
            // aside), so the run takes at least end·c/(cfl·h) steps.
            let c = match self.material {
                Material::Fluid { sound_speed } => sound_speed,
                Material::Solid(e) => e.wave_speed(dim, self.density),
            };
            let steps = self.end * c / (cfl * self.h());
            if steps > MAX_STEPS {
                return Err(ck.at(
                    raw.time.end.span(),
                    format!(
                        "time.end = {} with time.cfl = {} takes at least {steps:.3e} steps (Δt <= cfl·h/c = {}), more than {MAX_STEPS:e}",
                        num(self.end),
                        num(cfl),
                        num(cfl * self.h() / c)
                    ),
                ));
            }
        }
        // The block is built once for the box and mode checks (not for bodies).
        let block = matches!(self.geometry, Geometry::Block { .. }).then(|| self.block());
        if let (Geometry::Block { periodic, .. }, Some(block)) = (&self.geometry, &block) {
            let too_short = (0..dim)
                .find(|&a| periodic[a] && block.domain.length[a] <= 2.0 * support * self.h());
            if let Some(a) = too_short {
                return Err(ck.at(
                    where_,
                    format!(
                        "lattice.cells: the periodic box is {:.4} h long on axis {a}, not longer than twice the kernel support {support} h (more cells or a larger spacing)",
                        block.domain.length[a] / self.h()
                    ),
                ));
            }
        }
        if let Some(m) = &raw.initial.mode {
            let Geometry::Block { periodic, .. } = &self.geometry else {
                return Err(ck.at(
                    m.span(),
                    "initial.mode: a seeded mode needs a periodic lattice block".into(),
                ));
            };
            let probe = Mode {
                k: self.mode.expect("parsed"),
                e: [1.0, 0.0, 0.0],
                dx: self.dx,
            };
            let fits = block.as_ref().is_some_and(|b| probe.fits(&b.domain));
            if !periodic.iter().take(dim).all(|&p| p) || !fits {
                return Err(ck.at(
                    m.span(),
                    format!(
                        "initial.mode = {:?} does not fit the periodic box (k·L/2π must be an integer on every axis, all axes periodic)",
                        m.get_ref()
                    ),
                ));
            }
            if self.grow && matches!(self.material, Material::Solid(_)) && dim > 1 {
                return Err(ck.at(
                    m.span(),
                    "initial.grow: the growing eigenmode is known for fluids and 1D bars only"
                        .into(),
                ));
            }
        }
        // Keys that only mean something together with another.
        let init = &raw.initial;
        let lonely = [
            (
                "initial.grow",
                init.grow.as_ref().map(Spanned::span),
                "initial.mode",
                self.mode.is_some(),
            ),
            (
                "initial.amplitude",
                init.amplitude.as_ref().map(Spanned::span),
                "initial.mode",
                self.mode.is_some(),
            ),
            (
                "initial.seed",
                init.seed.as_ref().map(Spanned::span),
                "initial.jitter > 0",
                self.jitter > 0.0,
            ),
        ];
        for (key, span, needs, with) in lonely {
            if let (Some(span), false) = (span, with) {
                return Err(ck.at(
                    span,
                    format!("{key}: only with {needs} (it has no effect without it)"),
                ));
            }
        }
        if self.artificial_stress.is_some() && self.spacing >= support {
            return Err(ck.at(
                raw.lattice.name.span(),
                format!(
                    "effects.artificial_stress needs W(Δx) > 0: spacing Δx/h = {} must be below the kernel support {support}",
                    num(self.spacing)
                ),
            ));
        }
        Ok(())
    }

    /// The number of particles the scene creates (without allocating them).
    pub fn particle_count(&self) -> usize {
        match &self.geometry {
            Geometry::Block { cells, .. } => {
                let per_cell = match self.lattice {
                    LatticeName::Hexagonal | LatticeName::Bcc => 2,
                    LatticeName::Fcc => 4,
                    _ => 1,
                };
                cells.iter().product::<usize>().saturating_mul(per_cell)
            }
            Geometry::Bodies(bodies) => bodies.iter().map(|b| self.body_sites(b).len()).sum(),
        }
    }

    /// A body's extent from its lower corner (length units).
    fn body_extent(&self, body: &Body) -> Vec3 {
        match body.shape {
            Shape::Box { lo, hi } => std::array::from_fn(|a| hi[a] - lo[a]),
            Shape::Bar { lo, hi } => [hi - lo, 0.0, 0.0],
            Shape::Disc { radius, .. } => [2.0 * radius; 3],
            Shape::Ring { outer, .. } => [2.0 * outer; 3],
        }
    }

    /// Conventional cells per axis covering `extent` (saturating: a huge extent gives
    /// `usize::MAX`, refused by [`Scene::body_cells`]).
    fn body_axes(&self, extent: &Vec3) -> [usize; 3] {
        let (side, _) = super::lattice_block::conventional_cell(self.lattice);
        std::array::from_fn(|a| {
            if a < self.dim() {
                ((extent[a] / (side[a] * self.dx)).ceil() as usize).saturating_add(1)
            } else {
                1
            }
        })
    }

    /// The conventional cells covering a body, `None` past `u64::MAX`.
    fn body_cells(&self, body: &Body) -> Option<u64> {
        self.body_axes(&self.body_extent(body))
            .iter()
            .try_fold(1u64, |acc, &c| acc.checked_mul(c as u64))
    }

    /// The periodic block of a block scene (units: Δx = dx).
    fn block(&self) -> Block {
        let Geometry::Block { cells, periodic } = &self.geometry else {
            unreachable!("block() is only called for block scenes")
        };
        let mut b = periodic_block(self.lattice, *cells, self.dx);
        b.domain.periodic = *periodic;
        b
    }

    /// A body's lattice sites: the lattice anchored at the shape's lower corner (`lo`, or
    /// `centre − outer radius` per axis, as PySPH's `mgrid[-r:r:dx]`), kept where the shape
    /// contains them.
    fn body_sites(&self, body: &Body) -> Vec<Vec3> {
        let dim = self.dim();
        // Extent from the lower corner, the reference point sites are placed from, its offset
        // from the lower corner (round shapes: the outer radius), and the shape's test on the
        // squared distance from the reference point.
        type Inside = Box<dyn Fn(f64) -> bool>;
        let (extent, centre, offset, inside): (Vec3, Vec3, f64, Inside) = match body.shape {
            Shape::Box { lo, hi } => (
                std::array::from_fn(|a| hi[a] - lo[a]),
                lo,
                0.0,
                Box::new(|_| true),
            ),
            Shape::Bar { lo, hi } => ([hi - lo, 0.0, 0.0], [lo, 0.0, 0.0], 0.0, Box::new(|_| true)),
            Shape::Disc { centre, radius } => (
                [2.0 * radius; 3],
                centre,
                radius,
                Box::new(move |d2| d2 < radius * radius),
            ),
            Shape::Ring {
                centre,
                inner,
                outer,
            } => (
                [2.0 * outer; 3],
                centre,
                outer,
                Box::new(move |d2| inner * inner <= d2 && d2 < outer * outer),
            ),
        };
        // Enough conventional cells to cover the extent; sites past it are dropped.
        let cells = self.body_axes(&extent);
        if self.body_cells(body).is_none_or(|n| n > MAX_BODY_CELLS) {
            return Vec::new();
        }
        let block = periodic_block(self.lattice, cells, self.dx);
        block
            .sites
            .iter()
            .filter_map(|s| {
                // Coordinates relative to the centre (round shapes) or the lower corner (boxes).
                let rel: Vec3 = std::array::from_fn(|a| if a < dim { s[a] - offset } else { 0.0 });
                let within = (0..dim).all(|a| s[a] < extent[a]);
                let d2: f64 = rel.iter().map(|x| x * x).sum();
                (within && inside(d2)).then(|| {
                    std::array::from_fn(|a| if a < dim { centre[a] + rel[a] } else { 0.0 })
                })
            })
            .collect()
    }

    /// The kernel of the scene's dimension.
    pub fn kernel(&self) -> Kernel {
        Kernel::new(self.kernel, self.dim()).expect("dimension 1..=3")
    }

    /// The model the scene names, with ρ0 the reference density of its isotropic stress.
    pub fn model(&self, rho0: f64) -> Model {
        let dim = self.dim();
        let (c_eos, elastic) = match self.material {
            Material::Fluid { sound_speed } => (sound_speed, None),
            Material::Solid(e) => (e.bulk_sound_speed(dim, rho0), Some(e)),
        };
        let mut model = Model {
            kernel: self.kernel(),
            h: self.h(),
            eos: LinearEos {
                c: c_eos,
                rho0,
                sigma0: 0.0,
            },
            density: self.density_form,
            momentum: self.momentum,
            elastic,
            viscosity: self.viscosity,
            artificial_stress: self.artificial_stress.map(|(epsilon, n)| ArtificialStress {
                epsilon,
                n,
                spacing: self.dx,
            }),
            xsph: self.xsph,
            body_force: self.body_force,
            scheme: self.scheme,
            potential: None,
        };
        let c = model.sound_speed();
        model.eos.sigma0 = self.stress * rho0 * c * c;
        model
    }

    /// Builds the particles, seeds the mode or jitter, and starts the simulation.
    pub fn start(&self) -> Result<Running, StepError> {
        let dim = self.dim();
        let mut probe = None;
        let (mut particles, domain, rho0) = match &self.geometry {
            Geometry::Block { .. } => {
                let kernel = self.kernel();
                let disp =
                    LatticeDispersion::new(&kernel, &Lattice::new(self.lattice), self.spacing)
                        .expect("validated spacing and dimensions");
                // The lattice's summation density: ρ_ref times the analysis' ρ0 (h = 1,
                // ρ_ref = 1), since m h^{-d} = ρ_ref (Δx/h)^d whatever the length unit.
                let rho0 = disp.rho0() * self.density;
                let mut block = self.block();
                for m in &mut block.particles.m {
                    *m *= self.density;
                }
                if let Some(k) = self.mode {
                    let mode = self.polarised_mode(&disp, k, rho0);
                    mode.0.seed(&mut block, self.amplitude * self.dx, mode.1);
                    probe = Some((mode.0, block.sites.clone()));
                }
                for v in &mut block.particles.v {
                    for (vc, u) in v.iter_mut().zip(self.velocity) {
                        *vc += u;
                    }
                }
                (block.particles, block.domain, rho0)
            }
            Geometry::Bodies(bodies) => {
                let mass = self.density * self.dx.powi(dim as i32);
                let mut p = super::particles::Particles::empty(dim);
                for b in bodies {
                    let sites = self.body_sites(b);
                    p.v.extend(std::iter::repeat_n(b.velocity, sites.len()));
                    p.x.extend(sites);
                }
                let n = p.x.len();
                p.m = vec![mass; n];
                p.sigma = vec![0.0; n];
                let domain = Domain {
                    dim,
                    length: [0.0; 3],
                    periodic: [false; 3],
                };
                (p, domain, self.density)
            }
        };
        if self.jitter > 0.0 {
            let mut state = self.seed;
            for x in &mut particles.x {
                for c in x.iter_mut().take(dim) {
                    *c += self.jitter * self.dx * uniform(&mut state);
                }
                domain.wrap(x);
            }
        }
        particles.rho = vec![rho0; particles.len()];
        let model = self.model(rho0);
        if probe.is_some() {
            seed_integrated_fields(&mut particles, &domain, &model);
        }
        Ok(Running {
            sim: Simulation::new(particles, domain, model)?,
            probe,
        })
    }

    /// The seeded mode's polarisation (the softest branch of the fluid D(k), in analysis units
    /// c = h = 1) and, with `grow`, its growth rate in the scene's units (c/h · γ).
    fn polarised_mode(&self, disp: &LatticeDispersion, k: Vec3, rho0: f64) -> (Mode, f64) {
        let dim = self.dim();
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
        let rate = if self.grow {
            self.model(rho0).sound_speed() / self.h() * growth_rate(w2)
        } else {
            0.0
        };
        (Mode { k, e, dx: self.dx }, rate)
    }
}
