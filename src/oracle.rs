//! Independent checks by scipy and numpy (feature `scipy`): eigenvalues by
//! `scipy.linalg.eigvalsh` / `eigvals` (LAPACK), the lowest eigenvectors by `eigh`, polynomial
//! roots by `numpy.roots`, and their timings, through an embedded Python interpreter (pyo3).
//! Matrices cross as raw f64 bytes (`numpy.frombuffer`), so even n = 4000 costs milliseconds
//! to pass.
//!
//! A Python without scipy gives [`OracleError::Missing`] with the install command, never a
//! panic.

use std::ffi::CString;

use faer::Mat;
use num_complex::Complex64;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyModule};

/// The helper module run in the embedded interpreter.
const HELPERS: &str = r#"
import time
import numpy as np
import scipy.linalg as sl

def _mat(b, n):
    return np.frombuffer(b, dtype=np.float64).reshape(n, n)

def eigvalsh(b, n):
    return sl.eigvalsh(_mat(b, n)).tolist()

def eigh_lowest(b, n, count):
    w, v = sl.eigh(_mat(b, n), subset_by_index=[0, count - 1])
    return w.tolist(), v.T.ravel().tolist()

def eigvals(b, n):
    w = sl.eigvals(_mat(b, n))
    return w.real.tolist(), w.imag.tolist()

def roots(c):
    r = np.roots(np.asarray(c, dtype=np.float64))
    return r.real.tolist(), r.imag.tolist()

def timed(kind, b, n, repeat):
    a = np.array(_mat(b, n))
    f = {"self-adjoint": sl.eigvalsh, "general": sl.eigvals, "hessenberg": sl.hessenberg}[kind]
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f(a)
        ts.append(time.perf_counter() - t)
    ts.sort()
    return ts[len(ts) // 2]

def versions():
    import scipy
    return np.__version__, scipy.__version__
"#;

/// A failed oracle call.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OracleError {
    /// numpy or scipy cannot be imported.
    #[error(
        "scipy is not available to the embedded Python ({0}): install it with `python3 -m pip \
         install scipy` into the interpreter sphstab was built against"
    )]
    Missing(String),
    /// A Python call failed.
    #[error("the scipy call failed: {0}")]
    Call(String),
}

fn helpers(py: Python<'_>) -> Result<Bound<'_, PyModule>, OracleError> {
    let code = CString::new(HELPERS).expect("no NUL in the helper code");
    PyModule::from_code(py, &code, c"sphstab_oracle.py", c"sphstab_oracle")
        .map_err(|e| OracleError::Missing(e.to_string()))
}

fn call(e: PyErr) -> OracleError {
    OracleError::Call(e.to_string())
}

/// Row-major f64 bytes of a square matrix.
fn bytes(m: &Mat<f64>) -> Vec<u8> {
    let n = m.nrows();
    let mut out = Vec::with_capacity(8 * n * n);
    for r in 0..n {
        for c in 0..n {
            out.extend_from_slice(&m[(r, c)].to_ne_bytes());
        }
    }
    out
}

fn complex(re: Vec<f64>, im: Vec<f64>) -> Vec<Complex64> {
    re.into_iter()
        .zip(im)
        .map(|(a, b)| Complex64::new(a, b))
        .collect()
}

/// numpy's and scipy's versions.
pub fn versions() -> Result<(String, String), OracleError> {
    Python::attach(|py| {
        helpers(py)?
            .getattr("versions")
            .and_then(|f| f.call0())
            .and_then(|r| r.extract())
            .map_err(call)
    })
}

/// `scipy.linalg.eigvalsh` of a symmetric matrix (ascending).
pub fn eigvalsh(m: &Mat<f64>) -> Result<Vec<f64>, OracleError> {
    Python::attach(|py| {
        let b = PyBytes::new(py, &bytes(m));
        helpers(py)?
            .getattr("eigvalsh")
            .and_then(|f| f.call1((b, m.nrows())))
            .and_then(|r| r.extract())
            .map_err(call)
    })
}

/// The `count` lowest eigenvalues of a symmetric matrix and their unit eigenvectors, by
/// `scipy.linalg.eigh(..., subset_by_index=[0, count − 1])`.
pub fn eigh_lowest(m: &Mat<f64>, count: usize) -> Result<(Vec<f64>, Vec<Vec<f64>>), OracleError> {
    let n = m.nrows();
    Python::attach(|py| {
        let b = PyBytes::new(py, &bytes(m));
        let (w, v): (Vec<f64>, Vec<f64>) = helpers(py)?
            .getattr("eigh_lowest")
            .and_then(|f| f.call1((b, n, count)))
            .and_then(|r| r.extract())
            .map_err(call)?;
        Ok((w, v.chunks(n.max(1)).map(<[f64]>::to_vec).collect()))
    })
}

/// `scipy.linalg.eigvals` of a general real matrix.
pub fn eigvals(m: &Mat<f64>) -> Result<Vec<Complex64>, OracleError> {
    Python::attach(|py| {
        let b = PyBytes::new(py, &bytes(m));
        let (re, im): (Vec<f64>, Vec<f64>) = helpers(py)?
            .getattr("eigvals")
            .and_then(|f| f.call1((b, m.nrows())))
            .and_then(|r| r.extract())
            .map_err(call)?;
        Ok(complex(re, im))
    })
}

/// `numpy.roots` of a polynomial with coefficients highest degree first.
pub fn roots(coeffs: &[f64]) -> Result<Vec<Complex64>, OracleError> {
    Python::attach(|py| {
        let (re, im): (Vec<f64>, Vec<f64>) = helpers(py)?
            .getattr("roots")
            .and_then(|f| f.call1((coeffs.to_vec(),)))
            .and_then(|r| r.extract())
            .map_err(call)?;
        Ok(complex(re, im))
    })
}

/// The median over `repeat` runs of scipy's eigenvalue solve (`kind` "self-adjoint" or
/// "general") of `m`, or of its Hessenberg reduction alone (`kind` "hessenberg",
/// `scipy.linalg.hessenberg`: LAPACK's `dgehrd`), in seconds, timed inside Python.
pub fn time_eigenvalues(m: &Mat<f64>, kind: &str, repeat: usize) -> Result<f64, OracleError> {
    Python::attach(|py| {
        let b = PyBytes::new(py, &bytes(m));
        helpers(py)?
            .getattr("timed")
            .and_then(|f| f.call1((kind, b, m.nrows(), repeat)))
            .and_then(|r| r.extract())
            .map_err(call)
    })
}
