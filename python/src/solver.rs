//! The solver: `confirm` (the analysis' growth rate against the solver's) and `simulate` (a
//! scene run to its end, its diagnostics and final state as arrays).

use std::path::PathBuf;

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use sphstab::confirm::damping::{Damped, DampingSpec, confirm_damping};
use sphstab::confirm::step_limit::{StepLimitSpec, confirm_step_limit};
use sphstab::confirm::{ConfirmSpec, confirm as confirm_at, sweep_stress as sweep};
use sphstab::scene::checkpoint::SceneSource;
use sphstab::scene::run::{RunControl, run_controlled};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::scheme::{DensityDiffusion, DensityForm, DiffusionForm, MomentumName};
use sphstab::stability::dispersion_report::{Density, Form};

use crate::args::{self, bad, choice, limit, maybe_number, number};
use crate::{convert, progress};

/// The analysis' growth rate against the solver's on a periodic block, as `sphstab confirm
/// --format json`: at one `stress`, over `sweep_stress` (an increasing array of stresses: the
/// predicted and simulated onsets), or with `step_limit=True` the integrator's stable step.
#[pyfunction]
#[pyo3(signature = (
    kernel=None, *, kernel_file=None, lattice="chain", spacing, stress=0.1, cells=16, mode=None,
    dt=None, form="symmetric", density="summation", material="fluid", scheme="sph",
    artificial_stress=None, integrator="kick-drift-kick", step_limit=false, sweep_stress=None,
    progress=None, transport_velocity=None, density_diffusion=None, diffusion_form="antuono",
    wave=None, smoothing="fixed"
))]
#[allow(clippy::too_many_arguments)]
pub fn confirm<'py>(
    py: Python<'py>,
    kernel: Option<&str>,
    kernel_file: Option<&str>,
    lattice: &str,
    spacing: f64,
    stress: f64,
    cells: u32,
    mode: Option<Vec<f64>>,
    dt: Option<f64>,
    form: &str,
    density: &str,
    material: &str,
    scheme: &str,
    artificial_stress: Option<(f64, Option<u32>)>,
    integrator: &str,
    step_limit: bool,
    sweep_stress: Option<Vec<f64>>,
    progress: Option<Py<PyAny>>,
    transport_velocity: Option<f64>,
    density_diffusion: Option<f64>,
    diffusion_form: &str,
    wave: Option<u32>,
    smoothing: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let kernel = args::kernel(kernel, kernel_file)?;
    let lattice = args::lattice(lattice)?;
    if !(2..=4096).contains(&cells) {
        return Err(bad(format!(
            "cells={cells} is out of range (expected 2..=4096)"
        )));
    }
    if let Some(m) = &mode {
        let w = sphstab::limits::Wavevector(m.clone());
        sphstab::limits::check_dimension("mode", &w, lattice).map_err(limit)?;
    }
    let bar = match material {
        "fluid" => false,
        "bar" => true,
        other => {
            return Err(bad(format!(
                "material={other:?} is not valid (valid: fluid, bar)"
            )));
        }
    };
    let spec = ConfirmSpec {
        kernel,
        lattice,
        spacing: number("spacing", spacing, sphstab::limits::spacing)?,
        cells: cells as usize,
        momentum: match choice::<Form>("form", form)? {
            Form::Symmetric => MomentumName::Symmetric,
            Form::Paper => MomentumName::Paper,
        },
        density: match choice::<Density>("density", density)? {
            Density::Summation => DensityForm::Summation,
            Density::Continuity => DensityForm::Continuity,
        },
        dt: maybe_number("dt", dt, sphstab::limits::time_step)?,
        mode: mode.map(|m| std::array::from_fn(|i| m.get(i).copied().unwrap_or(0.0))),
        bar,
        scheme: choice::<ShapeScheme>("scheme", scheme)?,
        artificial_stress: args::artificial_stress(artificial_stress)?,
        integrator: args::integrator(integrator)?,
        transport: maybe_number(
            "transport_velocity",
            transport_velocity,
            sphstab::limits::background_pressure,
        )?,
        smoothing: choice("smoothing", smoothing)?,
    };
    let diffusion = maybe_number(
        "density_diffusion",
        density_diffusion,
        sphstab::limits::density_diffusion,
    )?
    .map(|delta| -> PyResult<DensityDiffusion> {
        Ok(DensityDiffusion {
            delta,
            form: choice::<DiffusionForm>("diffusion_form", diffusion_form)?,
        })
    })
    .transpose()?;
    let damped = match (diffusion, spec.transport, wave) {
        (Some(dd), None, _) => Some(Damped::Diffusion(dd)),
        (None, Some(pb), Some(_)) => Some(Damped::Transport(pb)),
        (Some(_), Some(_), _) => {
            return Err(bad(
                "give transport_velocity= or density_diffusion=, not both",
            ));
        }
        (None, _, Some(_)) => {
            return Err(bad(
                "wave= selects the travelling-wave confirmation of density_diffusion= or \
                 transport_velocity=",
            ));
        }
        _ => None,
    };
    if let Some(scheme) = damped {
        if lattice != sphstab::lattice::LatticeName::Chain || bar {
            return Err(bad(
                "density_diffusion= and wave= are confirmed on the fluid chain (lattice=\"chain\")",
            ));
        }
        let want = match scheme {
            Damped::Diffusion(_) => DensityForm::Continuity,
            Damped::Transport(_) => DensityForm::Summation,
        };
        if spec.density != want {
            return Err(bad(format!(
                "density={density:?}: density_diffusion= needs density=\"continuity\", the \
                 transport velocity density=\"summation\""
            )));
        }
        let ds = DampingSpec {
            kernel,
            spacing: spec.spacing,
            cells: spec.cells,
            wave: wave.unwrap_or(1) as usize,
            scheme,
            dt: spec.dt,
            integrator: spec.integrator,
        };
        let json = progress::run(py, progress, |_| confirm_damping(&ds).map(to_value))?;
        return convert::value(py, &json.map_err(bad)?);
    }
    let stress = number("stress", stress, sphstab::limits::stress)?;
    spec.check_inputs(sweep_stress.as_ref().map(Vec::len))
        .map_err(limit)?;
    let json = if step_limit {
        if bar || spec.density == DensityForm::Continuity || sweep_stress.is_some() {
            return Err(bad(
                "step_limit=True runs the fluid with summation density at one stress (drop \
                 material=\"bar\", density=\"continuity\" and sweep_stress)",
            ));
        }
        let sl = StepLimitSpec {
            kernel,
            lattice,
            spacing: spec.spacing,
            stress,
            cells: spec.cells,
            integrator: spec.integrator,
        };
        progress::run(py, progress, |_| confirm_step_limit(&sl).map(to_value))?
    } else if let Some(stresses) = sweep_stress {
        if stresses.len() < 2 || stresses.windows(2).any(|w| w[0] >= w[1]) {
            return Err(bad("sweep_stress needs at least two increasing stresses"));
        }
        for &s in &stresses {
            number("sweep_stress", s, sphstab::limits::stress)?;
        }
        progress::run(py, progress, |_| {
            sweep(&spec, &stresses).map(|sw| to_value(sw.report(&spec)))
        })?
    } else {
        progress::run(py, progress, |_| confirm_at(&spec, stress).map(to_value))?
    };
    convert::value(py, &json.map_err(bad)?)
}

fn to_value<T: serde::Serialize>(r: T) -> serde_json::Value {
    serde_json::to_value(r).expect("a report serialises")
}

/// A Python scene (nested dicts of str, bool, int, float and lists) as TOML.
fn toml_of(x: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    Ok(if x.is_instance_of::<PyBool>() {
        toml::Value::Boolean(x.extract()?)
    } else if x.is_instance_of::<PyInt>() {
        toml::Value::Integer(x.extract()?)
    } else if x.is_instance_of::<PyFloat>() {
        toml::Value::Float(x.extract()?)
    } else if x.is_instance_of::<PyString>() {
        toml::Value::String(x.extract()?)
    } else if let Ok(d) = x.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| bad(format!("scene key {key}.{k} is not a string")))?;
            let path = if key.is_empty() {
                k.clone()
            } else {
                format!("{key}.{k}")
            };
            t.insert(k, toml_of(&v, &path)?);
        }
        toml::Value::Table(t)
    } else if let Ok(items) = x.try_iter() {
        let mut a = Vec::new();
        for (i, v) in items.enumerate() {
            a.push(toml_of(&v?, &format!("{key}[{i}]"))?);
        }
        toml::Value::Array(a)
    } else {
        // numpy scalars and other numbers
        match x.extract::<f64>() {
            Ok(f) => toml::Value::Float(f),
            Err(_) => {
                return Err(bad(format!(
                    "scene key {key}: {} is not a TOML value (expected str, bool, int, float, \
                     list or dict)",
                    x.get_type().name()?
                )));
            }
        }
    })
}

/// Runs a scene (a path to a `.toml` file, or the same as a dict) as `sphstab simulate`,
/// writing into `out` (a temporary directory, removed afterwards, when None). Returns the
/// summary's keys (`summary.json`), `diagnostics` (a dict of arrays, the columns of
/// `diagnostics.csv`; NaN where a row has no value) and `final_state` (`positions` (N, d),
/// `velocities` (N, d), `masses`, `densities`, `stresses`), and `out`.
#[pyfunction]
#[pyo3(signature = (scene, *, out=None, coarse=false, max_steps=None, progress=None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
    coarse: bool,
    max_steps: Option<u64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let source = if let Ok(d) = scene.cast::<PyDict>() {
        let text = toml::to_string(&toml_of(d.as_any(), "")?)
            .map_err(|e| bad(format!("scene: not writable as TOML: {e}")))?;
        SceneSource {
            file: "<scene dict>".into(),
            text,
            coarse,
        }
    } else {
        let path: PathBuf = scene
            .extract()
            .map_err(|_| bad("scene: expected a path to a .toml file or a dict"))?;
        SceneSource {
            file: path.display().to_string(),
            text: sphstab::scene::Scene::read_text(&path).map_err(bad)?,
            coarse,
        }
    };
    let parsed = source.scene().map_err(bad)?;
    if max_steps == Some(0) {
        return Err(bad("max_steps=0 is out of range (expected >= 1)"));
    }
    let temp = match &out {
        Some(_) => None,
        None => Some(tempfile::tempdir().map_err(|e| bad(format!("no temporary directory: {e}")))?),
    };
    let dir = out
        .clone()
        .unwrap_or_else(|| temp.as_ref().expect("made above").path().into());
    sphstab::io::ensure_dir(&dir).map_err(bad)?;
    let _lock = sphstab::lock::DirLock::acquire(&dir).map_err(bad)?;
    let summary = progress::run(py, progress, |p| {
        run_controlled(
            &parsed,
            &source.file,
            &dir,
            RunControl {
                progress: p,
                max_steps,
                source: Some(&source),
                checkpoint_every: None,
            },
        )
    })?
    .map_err(bad)?;
    let result = convert::report(py, &summary)?.cast_into::<PyDict>()?;
    let csv = std::fs::read_to_string(dir.join("diagnostics.csv")).map_err(bad)?;
    result.set_item("diagnostics", columns(py, &csv)?)?;
    if let Some(p) = &summary.final_state {
        let d = p.dim;
        let flat =
            |v: &[[f64; 3]]| -> Vec<f64> { v.iter().flat_map(|x| x[..d].to_vec()).collect() };
        let state = PyDict::new(py);
        state.set_item("positions", convert::array2(py, flat(&p.x), d)?)?;
        state.set_item("velocities", convert::array2(py, flat(&p.v), d)?)?;
        state.set_item("masses", p.m.clone().into_pyarray(py))?;
        state.set_item("densities", p.rho.clone().into_pyarray(py))?;
        state.set_item("stresses", p.sigma.clone().into_pyarray(py))?;
        result.set_item("final_state", state)?;
    } else {
        result.set_item("final_state", py.None())?;
    }
    result.set_item("out", out.map(|o| o.display().to_string()))?;
    Ok(result)
}

/// The columns of a CSV of numbers with a header, as a dict of float64 arrays (an empty cell
/// is NaN: the row has no value there).
fn columns<'py>(py: Python<'py>, csv: &str) -> PyResult<Bound<'py, PyDict>> {
    let mut lines = csv.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in lines {
        for (c, cell) in cols.iter_mut().zip(line.split(',')) {
            c.push(if cell.trim().is_empty() {
                f64::NAN
            } else {
                cell.trim().parse().unwrap_or(f64::NAN)
            });
        }
    }
    let d = PyDict::new(py);
    for (name, c) in header.into_iter().zip(cols) {
        d.set_item(name, c.into_pyarray(py))?;
    }
    Ok(d)
}
