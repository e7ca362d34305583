//! Real particle configurations: `read_snapshot` (other codes' files, through
//! [`sphstab::snapshot`]), `snapshot_from_arrays` (PySPH's `.npz`, which the Python layer
//! unpickles) and `modes` (the fastest-growing modes of a configuration given as arrays).

use std::collections::BTreeMap;
use std::path::PathBuf;

use numpy::{
    IntoPyArray, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use sphstab::scheme::shape::ShapeScheme;
use sphstab::snapshot::{FieldMap, ReadOptions, Snapshot};
use sphstab::stability::modes::{FileMaterial, ModesOptions, SolvePath, from_snapshot, modes_of};

use crate::args::{self, bad, choice, maybe_choice, maybe_number};
use crate::{convert, progress};

/// `{"mass": "Mass"}` as the field map of `--field mass=Mass`.
fn field_map(fields: Option<BTreeMap<String, String>>) -> PyResult<FieldMap> {
    let specs: Vec<String> = fields
        .unwrap_or_default()
        .into_iter()
        .map(|(q, a)| format!("{q}={a}"))
        .collect();
    FieldMap::parse(&specs).map_err(bad)
}

/// A snapshot as the dict `read_snapshot` returns.
fn snapshot_dict<'py>(py: Python<'py>, s: Snapshot) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let flat: Vec<f64> = s.x.iter().flat_map(|x| x[..s.dim].to_vec()).collect();
    d.set_item("positions", convert::array2(py, flat, s.dim)?)?;
    d.set_item("masses", s.m.into_pyarray(py))?;
    d.set_item("densities", s.rho.into_pyarray(py))?;
    d.set_item("stresses", s.sigma.into_pyarray(py))?;
    d.set_item("h", s.h.map(|h| h.into_pyarray(py)))?;
    match s.stress_tensor {
        Some(t) => {
            let n = t.len();
            let flat: Vec<f64> = t.iter().flatten().flatten().copied().collect();
            d.set_item("stress_tensor", flat.into_pyarray(py).reshape([n, 3, 3])?)?;
        }
        None => d.set_item("stress_tensor", py.None())?,
    }
    d.set_item("dim", s.dim)?;
    d.set_item("source", s.source)?;
    Ok(d)
}

/// The particles of a PySPH `.hdf5`, a VTK `.vtk`/`.vtp`/`.vtu` or a `.csv` file
/// (docs/snapshots.md); `.npz` is read by the Python layer and passed to
/// [`snapshot_from_arrays`].
#[pyfunction]
#[pyo3(signature = (path, fields=None, *, particles=None))]
pub fn read_snapshot(
    py: Python<'_>,
    path: PathBuf,
    fields: Option<BTreeMap<String, String>>,
    particles: Option<String>,
) -> PyResult<Bound<'_, PyDict>> {
    let options = ReadOptions {
        fields: field_map(fields)?,
        particles,
    };
    let s = py
        .detach(|| sphstab::snapshot::read(&path, &options))
        .map_err(bad)?;
    snapshot_dict(py, s)
}

/// A snapshot from named 1-D arrays (PySPH's names: x, y, z, m, rho, h, p, s00, ...), mapped
/// and validated as the file readers do; `source` names the file in messages.
#[pyfunction]
#[pyo3(signature = (source, arrays, fields=None))]
pub fn snapshot_from_arrays<'py>(
    py: Python<'py>,
    source: &str,
    arrays: BTreeMap<String, PyReadonlyArray1<'py, f64>>,
    fields: Option<BTreeMap<String, String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let arrays: BTreeMap<String, Vec<f64>> = arrays
        .into_iter()
        .map(|(k, v)| (k, v.as_array().to_vec()))
        .collect();
    let s =
        sphstab::snapshot::from_named_arrays(source, &arrays, &field_map(fields)?).map_err(bad)?;
    snapshot_dict(py, s)
}

/// The `top` fastest-growing modes of the configuration (`positions` (N, d), `masses`,
/// `densities`, `stresses` (N,)), as `sphstab modes --format json`, with each mode's shape.
#[pyfunction]
#[pyo3(signature = (
    positions, masses, densities, stresses, *, kernel=None, kernel_file=None, h=None,
    sound_speed=None, scheme=None, top=5, path="auto", progress=None
))]
#[allow(clippy::too_many_arguments)]
pub fn modes<'py>(
    py: Python<'py>,
    positions: PyReadonlyArray2<'py, f64>,
    masses: PyReadonlyArray1<'py, f64>,
    densities: PyReadonlyArray1<'py, f64>,
    stresses: PyReadonlyArray1<'py, f64>,
    kernel: Option<&str>,
    kernel_file: Option<&str>,
    h: Option<PyReadonlyArray1<'py, f64>>,
    sound_speed: Option<f64>,
    scheme: Option<&str>,
    top: usize,
    path: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let t = std::time::Instant::now();
    let kernel = args::kernel(kernel, kernel_file)?;
    let shape = positions.shape();
    let (n, dim) = (shape[0], shape[1]);
    if !(1..=3).contains(&dim) {
        return Err(bad(format!(
            "positions has shape ({n}, {dim}): expected (N, d) with d = 1, 2 or 3"
        )));
    }
    if !(1..=1000).contains(&top) {
        return Err(bad(format!(
            "top={top} is out of range (expected 1..=1000)"
        )));
    }
    let x: Vec<[f64; 3]> = positions
        .as_array()
        .rows()
        .into_iter()
        .map(|r| std::array::from_fn(|i| r.get(i).copied().unwrap_or(0.0)))
        .collect();
    let hs: Option<Vec<f64>> = h.map(|h| h.as_array().to_vec());
    let (h_one, h_all) = match hs {
        Some(v) if v.len() == 1 => (Some(v[0]), None),
        other => (None, other),
    };
    let h_one = maybe_number("h", h_one, sphstab::limits::length)?;
    let snapshot = Snapshot::new(
        "modes()",
        dim,
        x,
        masses.as_array().to_vec(),
        densities.as_array().to_vec(),
        stresses.as_array().to_vec(),
        h_all,
    )
    .map_err(bad)?;
    let material = FileMaterial {
        kernel: Some(kernel),
        h: h_one,
        sound_speed: maybe_number("sound_speed", sound_speed, sphstab::limits::sound_speed)?,
        scheme: maybe_choice::<ShapeScheme>("scheme", scheme)?,
        grad_h: None,
        total_lagrangian: sphstab::stability::total_lagrangian::TotalLagrangianChoice::default(),
    };
    let options = ModesOptions {
        top,
        path: choice::<SolvePath>("path", path)?,
    };
    let solved = progress::run(py, progress, |p| {
        let conf = from_snapshot(snapshot, &material, top)?;
        modes_of(&conf, &options, p)
    })?
    .map_err(bad)?;
    let report = solved.json(t.elapsed().as_secs_f64());
    let out = convert::report(py, &report)?.cast_into::<PyDict>()?;
    let m = &solved.modes.modes;
    let growth: Vec<f64> = m.iter().map(|x| x.growth_rate).collect();
    let omega2: Vec<f64> = m.iter().map(|x| x.omega2).collect();
    let location: Vec<&str> = m.iter().map(|x| x.location.name()).collect();
    let shapes: Vec<f64> = m
        .iter()
        .flat_map(|x| x.shape.iter().flat_map(|s| s[..dim].to_vec()))
        .collect();
    out.set_item("growth_rate", growth.into_pyarray(py))?;
    out.set_item("omega2", omega2.into_pyarray(py))?;
    out.set_item("location", location)?;
    out.set_item(
        "shapes",
        shapes.into_pyarray(py).reshape([m.len(), n, dim])?,
    )?;
    let regions: Vec<&str> = solved.regions.iter().map(|r| r.name()).collect();
    out.set_item("regions", regions)?;
    Ok(out)
}
