//! Python arguments checked by the library's own parsers ([`sphstab::limits`]), so that a bad
//! argument raises `ValueError` with the CLI's one-line message, prefixed by the keyword:
//! `spacing=0: \`0\` is out of range (expected a finite number > 0 and <= 1000)`.

use clap::ValueEnum;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use sphstab::kernel::KernelName;
use sphstab::lattice::LatticeName;
use sphstab::limits::{self, LimitError};

/// A `ValueError` carrying one line.
pub fn bad(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// A library limit refusal as a `ValueError`.
pub fn limit(e: LimitError) -> PyErr {
    bad(e.0)
}

/// A number checked by one of [`sphstab::limits`]' parsers (which take the text a command line
/// would; Rust's shortest round-trip formatting gives them the same f64 back).
pub fn number(key: &str, x: f64, parse: fn(&str) -> Result<f64, String>) -> PyResult<f64> {
    parse(&x.to_string()).map_err(|e| bad(format!("{key}={x}: {e}")))
}

/// An optional number checked as [`number`].
pub fn maybe_number(
    key: &str,
    x: Option<f64>,
    parse: fn(&str) -> Result<f64, String>,
) -> PyResult<Option<f64>> {
    x.map(|x| number(key, x, parse)).transpose()
}

/// One of a clap value enum's names (the CLI's spelling), or a `ValueError` listing them.
pub fn choice<T: ValueEnum>(key: &str, s: &str) -> PyResult<T> {
    T::from_str(s, false).map_err(|_| {
        let valid: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|p| p.get_name().to_string())
            .collect();
        bad(format!(
            "{key}={s:?} is not valid (valid: {})",
            valid.join(", ")
        ))
    })
}

/// An optional choice.
pub fn maybe_choice<T: ValueEnum>(key: &str, s: Option<&str>) -> PyResult<Option<T>> {
    s.map(|s| choice(key, s)).transpose()
}

/// A kernel by name, or from a kernel file (`kernel_file`), as `--kernel`/`--kernel-file`.
pub fn kernel(name: Option<&str>, kernel_file: Option<&str>) -> PyResult<KernelName> {
    match (name, kernel_file) {
        (Some(_), Some(_)) => Err(bad("give kernel= or kernel_file=, not both")),
        (Some(n), None) => limits::kernel_name(n).map_err(|e| bad(format!("kernel={n:?}: {e}"))),
        (None, Some(f)) => limits::kernel_file(f).map_err(bad),
        (None, None) => Err(bad(format!(
            "kernel= is required (valid: {})",
            KernelName::valid_names()
        ))),
    }
}

/// A lattice by name.
pub fn lattice(name: &str) -> PyResult<LatticeName> {
    limits::lattice_name(name).map_err(|e| bad(format!("lattice={name:?}: {e}")))
}

/// An integrator by name.
pub fn integrator(name: &str) -> PyResult<sphstab::integrator::IntegratorName> {
    limits::integrator_name(name).map_err(|e| bad(format!("integrator={name:?}: {e}")))
}

/// Artificial stress `(epsilon, n)` or `epsilon` (n = 4), as `--artificial-stress EPS[:N]`.
pub fn artificial_stress(a: Option<(f64, Option<u32>)>) -> PyResult<Option<(f64, i32)>> {
    let Some((eps, n)) = a else { return Ok(None) };
    let text = match n {
        Some(n) => format!("{eps}:{n}"),
        None => eps.to_string(),
    };
    let s = limits::artificial_stress(&text)
        .map_err(|e| bad(format!("artificial_stress={text}: {e}")))?;
    Ok(Some((s.epsilon, s.n)))
}
