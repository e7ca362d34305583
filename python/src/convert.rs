//! The library's reports (their serde form, the CLI's JSON) as Python objects: objects become
//! dicts with the same keys, lists of numbers become numpy arrays (float64, or int64 where every
//! entry is an integer), lists of equal-length lists of numbers become 2-D arrays, everything
//! else keeps its JSON shape (strings, booleans, `None` for null, lists of mixed entries).

use numpy::{IntoPyArray, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::Serialize;
use serde_json::Value;

/// A serialisable report as a Python object (module docs).
pub fn report<'py, T: Serialize>(py: Python<'py>, r: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(r)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    value(py, &v)
}

/// The numbers of a JSON list, if every entry is a number.
fn numbers(a: &[Value]) -> Option<Vec<f64>> {
    a.iter().map(Value::as_f64).collect()
}

/// Whether every entry of a JSON list is an integer.
fn integers(a: &[Value]) -> Option<Vec<i64>> {
    a.iter().map(Value::as_i64).collect()
}

/// The rows of a JSON list of lists of numbers, if they all have the same non-zero length.
fn matrix(a: &[Value]) -> Option<(Vec<f64>, usize)> {
    let first = a.first()?.as_array()?.len();
    if first == 0 {
        return None;
    }
    let mut flat = Vec::with_capacity(a.len() * first);
    for row in a {
        let row = row.as_array()?;
        if row.len() != first {
            return None;
        }
        flat.extend(numbers(row)?);
    }
    Some((flat, first))
}

/// One JSON value as a Python object (module docs).
pub fn value<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) if !a.is_empty() => {
            if let Some(i) = integers(a) {
                i.into_pyarray(py).into_any()
            } else if let Some(x) = numbers(a) {
                x.into_pyarray(py).into_any()
            } else if let Some((flat, cols)) = matrix(a) {
                array2(py, flat, cols)?.into_any()
            } else {
                list(py, a)?.into_any()
            }
        }
        Value::Array(a) => list(py, a)?.into_any(),
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, value(py, x)?)?;
            }
            d.into_any()
        }
    })
}

fn list<'py>(py: Python<'py>, a: &[Value]) -> PyResult<Bound<'py, PyList>> {
    let items: Vec<Bound<'py, PyAny>> = a.iter().map(|x| value(py, x)).collect::<PyResult<_>>()?;
    PyList::new(py, items)
}

/// A row-major `rows × cols` float64 array.
pub fn array2<'py>(
    py: Python<'py>,
    flat: Vec<f64>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = flat.len().checked_div(cols).unwrap_or(0);
    flat.into_pyarray(py).reshape([rows, cols])
}

/// Reports of the same kind, one per input (e.g. per wavevector), stacked along a new leading
/// axis for the keys in `varying`: numbers become arrays of shape `(n,)`, lists of numbers of
/// one length `m` arrays of shape `(n, m)`, anything else a list of `n` values. Every other key
/// is an input the reports echo (kernel, lattice, spacing) and keeps the first report's value.
pub fn stacked<'py>(
    py: Python<'py>,
    reports: &[Value],
    varying: &[&str],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let Some(Value::Object(first)) = reports.first() else {
        return Ok(d);
    };
    for (key, v0) in first {
        if !varying.contains(&key.as_str()) {
            d.set_item(key, value(py, v0)?)?;
            continue;
        }
        let col: Vec<Value> = reports
            .iter()
            .map(|r| r.get(key).cloned().unwrap_or(Value::Null))
            .collect();
        let item = if let Some(x) = numbers(&col) {
            x.into_pyarray(py).into_any()
        } else if let Some((flat, cols)) = matrix(&col) {
            array2(py, flat, cols)?.into_any()
        } else {
            list(py, &col)?.into_any()
        };
        d.set_item(key, item)?;
    }
    Ok(d)
}
