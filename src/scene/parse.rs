//! Reading a scene file and validating it section by section: each value finite and in the
//! range its message states, each vector one component per dimension, each key only where it
//! means something. The whole scene's limits are checked last ([`super::limits`]).

use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use super::build::{Material, Scene, Step};
use super::error::{SceneError, toml_error, utf8_error};
use super::geometry::Geometry;
use super::schema::{EffectsSection, InitialSection, MaterialSection, SceneFile, TimeSection};
use super::{MAX_BODIES, MAX_SCENE_BYTES, MAX_STEPS};
use crate::integrator::{IntegratorName, UnknownIntegrator};
use crate::kernel::KernelName;
use crate::lattice::{LatticeName, Vec3};
use crate::scheme::Elastic;
use crate::solver::output::num;

/// The validation of one file's text: its values read against their ranges, and errors
/// located at the line of the value at fault.
pub(super) struct Validator<'a> {
    text: &'a str,
    file: &'a str,
}

/// At most four numbers of a list, for messages (a hostile list can be long).
fn short_list<T: std::fmt::Debug>(v: &[T]) -> String {
    if v.len() <= 4 {
        format!("{v:?}")
    } else {
        format!("[{:?}, {:?}, … ({} numbers)]", v[0], v[1], v.len())
    }
}

impl Validator<'_> {
    /// The error at the line where `span` starts.
    pub(super) fn at(&self, span: Range<usize>, message: String) -> SceneError {
        SceneError::at(self.file, self.text, span.start, &message)
    }

    /// A finite number that `ok` accepts; else an error naming `key` and `range`.
    pub(super) fn number(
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

    /// [`Validator::number`] of an optional key, `default` without it.
    pub(super) fn opt(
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
    pub(super) fn vector(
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

/// The `[lattice]` and `kernel` keys: kernel, lattice, spacing Δx/h and Δx.
struct Resolution {
    kernel: KernelName,
    lattice: LatticeName,
    spacing: f64,
    dx: f64,
}

/// The `[initial]` keys.
struct Initial {
    mode: Option<Vec3>,
    amplitude: f64,
    grow: bool,
    jitter: f64,
    seed: u64,
    velocity: Vec3,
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
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENE_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|e| SceneError::whole(&file, &format!("cannot read: {e}")))?;
        if bytes.len() as u64 > MAX_SCENE_BYTES {
            return Err(SceneError::whole(
                &file,
                &format!(
                    "the file is larger than {MAX_SCENE_BYTES} bytes (a scene is a few hundred)"
                ),
            ));
        }
        String::from_utf8(bytes).map_err(|e| utf8_error(&file, &e))
    }

    /// Parses and validates scene text (`file` names it in messages). Any text gives a scene
    /// or one [`SceneError`] (one line, its line number at most the text's line count), never
    /// a panic.
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        let v = Validator { text, file };
        if text.len() as u64 > MAX_SCENE_BYTES {
            return Err(v.at(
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
            return Err(v.at(
                0..0,
                "missing field `kernel`: the file has no keys (it is empty, or only comments and blank lines); a scene needs kernel, [lattice] and [time]".into(),
            ));
        }
        let doc = toml::de::DeTable::parse(text).map_err(|e| toml_error(text, file, &e, true))?;
        let raw: SceneFile = serde::Deserialize::deserialize(toml::de::Deserializer::from(doc))
            .map_err(|e| toml_error(text, file, &e, false))?;
        v.scene(&raw)
    }
}

impl Validator<'_> {
    /// The scene `raw` describes, every value and the whole scene validated.
    fn scene(&self, raw: &SceneFile) -> Result<Scene, SceneError> {
        if raw.body.len() > MAX_BODIES {
            return Err(self.at(
                raw.body[MAX_BODIES].span(),
                format!(
                    "body: {} [[body]] tables, more than the limit {MAX_BODIES}",
                    raw.body.len()
                ),
            ));
        }
        let Resolution {
            kernel,
            lattice,
            spacing,
            dx,
        } = self.resolution(raw)?;
        let dim = lattice.dim();
        let geometry = self.geometry(raw, dim)?;
        let density = self.opt(
            &raw.material.density,
            "material.density",
            1.0,
            |x| x > 0.0 && x <= 1e9,
            "a number in (0, 1e9]",
        )?;
        let material = self.material(&raw.material)?;
        let stress = self.opt(
            &raw.material.stress,
            "material.stress",
            0.0,
            |x| x.abs() <= 100.0,
            "a number in [-100, 100], s = σ0/(ρ0c²)",
        )?;
        let init = self.initial(&raw.initial, dim, &geometry)?;
        let (step, end) = self.time(&raw.time)?;
        let integrator = self.integrator(&raw.time, &raw.effects)?;
        let (diagnostics_every, snapshot_every, checkpoint_every) = self.output(raw)?;
        let fx = self.effects(&raw.effects, dim, &material)?;
        let scene = Scene {
            kernel,
            lattice,
            spacing,
            dx,
            geometry,
            material,
            density,
            stress,
            mode: init.mode,
            amplitude: init.amplitude,
            grow: init.grow,
            jitter: init.jitter,
            seed: init.seed,
            velocity: init.velocity,
            density_form: fx.density_form,
            momentum: fx.momentum,
            scheme: fx.scheme,
            viscosity: fx.viscosity,
            artificial_stress: fx.artificial_stress,
            xsph: fx.xsph,
            density_diffusion: fx.density_diffusion,
            transport_velocity: fx.transport_velocity,
            grad_h: fx.grad_h,
            hourglass: fx.hourglass,
            constitutive: fx.constitutive,
            body_force: fx.body_force,
            integrator,
            step,
            end,
            diagnostics_every,
            snapshot_every,
            checkpoint_every,
        };
        self.limits(&scene, raw)?;
        Ok(scene)
    }

    fn resolution(&self, raw: &SceneFile) -> Result<Resolution, SceneError> {
        let kernel = self.kernel(raw)?;
        let lat = &raw.lattice;
        let lattice: LatticeName =
            lat.name
                .get_ref()
                .parse()
                .map_err(|e: crate::lattice::UnknownLattice| {
                    self.at(lat.name.span(), format!("lattice.name: {e}"))
                })?;
        let spacing = match (&lat.spacing, &lat.h_over_dx) {
            (Some(q), None) => self.number(
                q,
                "lattice.spacing",
                |x| x > 0.0 && x <= 1e3,
                "a number in (0, 1000], Δx/h",
            )?,
            (None, Some(r)) => {
                1.0 / self.number(
                    r,
                    "lattice.h_over_dx",
                    |x| (1e-3..=1e3).contains(&x),
                    "a number in [0.001, 1000], h/Δx",
                )?
            }
            (Some(_), Some(_)) | (None, None) => {
                return Err(self.at(
                    lat.name.span(),
                    "lattice: give exactly one of spacing (Δx/h) and h_over_dx (h/Δx)".into(),
                ));
            }
        };
        let dx = self.opt(
            &lat.dx,
            "lattice.dx",
            spacing,
            |x| (1e-9..=1e6).contains(&x),
            "a number in [1e-9, 1e6], the spacing in length units",
        )?;
        Ok(Resolution {
            kernel,
            lattice,
            spacing,
            dx,
        })
    }

    /// `kernel`, a name, or `kernel_file`, a kernel file's path relative to the scene file's
    /// directory (read, validated and registered: [`crate::kernel::file::load`]).
    fn kernel(&self, raw: &SceneFile) -> Result<KernelName, SceneError> {
        match (&raw.kernel, &raw.kernel_file) {
            (Some(k), None) => k
                .get_ref()
                .parse()
                .map_err(|e: crate::kernel::KernelError| self.at(k.span(), format!("kernel: {e}"))),
            (None, Some(f)) => {
                let dir = Path::new(self.file).parent().unwrap_or(Path::new(""));
                crate::kernel::file::load(&dir.join(f.get_ref()))
                    .map_err(|e| self.at(f.span(), format!("kernel_file: {e}")))
            }
            (Some(k), Some(_)) => Err(self.at(
                k.span(),
                "kernel: give kernel (a name) or kernel_file (a kernel file), not both".into(),
            )),
            (None, None) => Err(self.at(
                0..0,
                "missing field `kernel`: a scene needs kernel (a kernel name) or kernel_file (a \
                 kernel file, relative to the scene file)"
                    .into(),
            )),
        }
    }

    fn material(&self, m: &MaterialSection) -> Result<Material, SceneError> {
        let kind = m.kind.as_ref().map_or("fluid", |k| k.get_ref().as_str());
        let refuse = |v: &Option<Spanned<f64>>, key: &str| match v {
            Some(v) => Err(self.at(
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
                    sound_speed: self.opt(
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
                    self.at(
                        m.kind.as_ref().map_or(0..0, |k| k.span()),
                        "material.youngs_modulus: required for a solid".into(),
                    )
                })?;
                Ok(Material::Solid(Elastic {
                    youngs_modulus: self.number(
                        e,
                        "material.youngs_modulus",
                        |x| x > 0.0 && x <= 1e15,
                        "a number in (0, 1e15]",
                    )?,
                    poisson_ratio: self.opt(
                        &m.poisson_ratio,
                        "material.poisson_ratio",
                        0.25,
                        |x| x > -1.0 && x < 0.5,
                        "a number in (-1, 0.5)",
                    )?,
                }))
            }
            other => Err(self.at(
                m.kind.as_ref().map_or(0..0, |k| k.span()),
                format!("material.kind: unknown kind '{other}' (expected fluid or solid)"),
            )),
        }
    }

    fn initial(
        &self,
        init: &InitialSection,
        dim: usize,
        geometry: &Geometry,
    ) -> Result<Initial, SceneError> {
        let unit = |x: f64| (0.0..0.5).contains(&x);
        let amplitude = self.opt(
            &init.amplitude,
            "initial.amplitude",
            1e-6,
            unit,
            "a number in [0, 0.5), units of Δx",
        )?;
        let jitter = self.opt(
            &init.jitter,
            "initial.jitter",
            0.0,
            unit,
            "a number in [0, 0.5), units of Δx",
        )?;
        let velocity = match &init.velocity {
            None => [0.0; 3],
            Some(v) => self.vector(v, "initial.velocity", dim, 1e9, "velocity units")?,
        };
        let mode = match &init.mode {
            None => None,
            // |k| ≤ 1000: the zone boundary is π, larger k are aliases whose phases lose digits.
            Some(m) => Some(self.vector(m, "initial.mode", dim, 1e3, "units 1/Δx")?),
        };
        if let (Some(v), Geometry::Bodies(_)) = (&init.velocity, geometry) {
            return Err(self.at(
                v.span(),
                "initial.velocity: bodies take their own velocity (body[i].velocity); initial.velocity is for a lattice block".into(),
            ));
        }
        Ok(Initial {
            mode,
            amplitude,
            grow: init.grow.as_ref().is_some_and(|g| *g.get_ref()),
            jitter,
            seed: init.seed.as_ref().map_or(1, |s| *s.get_ref()),
            velocity,
        })
    }

    /// `time.integrator` (kick-drift-kick when absent); XSPH needs kick-drift-kick.
    fn integrator(
        &self,
        t: &TimeSection,
        effects: &EffectsSection,
    ) -> Result<IntegratorName, SceneError> {
        let Some(name) = &t.integrator else {
            return Ok(IntegratorName::default());
        };
        let integrator: IntegratorName =
            name.get_ref().parse().map_err(|e: UnknownIntegrator| {
                self.at(name.span(), format!("time.integrator: {e}"))
            })?;
        if integrator != IntegratorName::KickDriftKick && effects.transport_velocity.is_some() {
            return Err(self.at(
                name.span(),
                format!(
                    "time.integrator = \"{integrator}\" with effects.transport_velocity: the \
                     transport velocity drifts with v + (Δt/2) â, which only kick-drift-kick \
                     implements (remove time.integrator or set it to kick-drift-kick)"
                ),
            ));
        }
        if integrator != IntegratorName::KickDriftKick && effects.xsph.is_some() {
            return Err(self.at(
                name.span(),
                format!(
                    "time.integrator = \"{integrator}\" with effects.xsph: XSPH drifts with a \
                     corrected velocity, which only kick-drift-kick implements (valid with \
                     xsph: kick-drift-kick)"
                ),
            ));
        }
        Ok(integrator)
    }

    fn time(&self, t: &TimeSection) -> Result<(Step, f64), SceneError> {
        let end = self.number(&t.end, "time.end", |x| x > 0.0, "a number > 0, time units")?;
        let step = match (&t.dt, &t.cfl) {
            (Some(dt), None) => {
                // A step longer than the run would overshoot time.end in its one step.
                let dt = self.number(
                    dt,
                    "time.dt",
                    |x| x > 0.0 && x <= end,
                    &format!("a number > 0 and <= time.end = {}, time units", num(end)),
                )?;
                if end / dt > MAX_STEPS {
                    return Err(self.at(
                        t.end.span(),
                        format!(
                            "time.end / time.dt = {:.3e} steps exceeds {MAX_STEPS:e}",
                            end / dt
                        ),
                    ));
                }
                Step::Fixed(dt)
            }
            (None, Some(c)) => Step::Cfl(self.number(
                c,
                "time.cfl",
                |x| x > 0.0 && x <= 1.0,
                "a Courant number in (0, 1]",
            )?),
            (Some(_), Some(_)) | (None, None) => {
                return Err(self.at(t.end.span(), "time: give exactly one of dt and cfl".into()));
            }
        };
        Ok((step, end))
    }

    /// `output.diagnostics_every`, `output.snapshot_every` and `output.checkpoint_every`.
    fn output(&self, raw: &SceneFile) -> Result<(u64, u64, Option<u64>), SceneError> {
        // An interval longer than the longest run would never fire: at most MAX_STEPS.
        let every = |v: &Option<Spanned<i64>>, key: &str, default: i64, min: i64| {
            v.as_ref().map_or(Ok(default as u64), |v| {
                let x = *v.get_ref();
                if x >= min && x as f64 <= MAX_STEPS {
                    Ok(x as u64)
                } else {
                    Err(self.at(
                        v.span(),
                        format!(
                            "{key} = {x} is out of range (expected an integer in {min}..={MAX_STEPS:e})"
                        ),
                    ))
                }
            })
        };
        Ok((
            every(
                &raw.output.diagnostics_every,
                "output.diagnostics_every",
                1,
                1,
            )?,
            every(&raw.output.snapshot_every, "output.snapshot_every", 0, 0)?,
            match &raw.output.checkpoint_every {
                None => None,
                v => Some(every(v, "output.checkpoint_every", 1, 1)?),
            },
        ))
    }
}
