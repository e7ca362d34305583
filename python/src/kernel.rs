//! `kernels()` and `kernel(name, dim)`: the kernels' exact summaries, and one kernel as an
//! object with vectorised `w`, `dw`, `d2w` (h = 1, q = r/h ≥ 0; zero past the support).

use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyList;

use sphstab::kernel_report::{KernelPieces, KernelSummary, summaries};

use crate::args::{self, bad};
use crate::convert;

/// Every kernel's summary (support, exact normalisation, inflection point, W(0), the
/// q-intervals where W'' > 0), one dict per kernel and dimension, as `sphstab kernels --format
/// json`; `dim` (1, 2 or 3) keeps one dimension.
#[pyfunction]
#[pyo3(signature = (dim=None))]
pub fn kernels(py: Python<'_>, dim: Option<usize>) -> PyResult<Bound<'_, PyList>> {
    let dims = match dim {
        None => vec![1, 2, 3],
        Some(d @ 1..=3) => vec![d],
        Some(d) => return Err(bad(format!("dim={d} is out of range (expected 1, 2 or 3)"))),
    };
    let rows: Vec<Bound<'_, PyAny>> = summaries(&dims)
        .iter()
        .map(|r| convert::report(py, r))
        .collect::<PyResult<_>>()?;
    PyList::new(py, rows)
}

/// One kernel in one dimension (h = 1).
#[pyclass(frozen, module = "sphstab")]
pub struct Kernel {
    inner: sphstab::kernel::Kernel,
}

/// The kernel `name` (or the kernel file `kernel_file`) in dimension `dim`.
#[pyfunction]
#[pyo3(signature = (name=None, dim=1, *, kernel_file=None))]
pub fn kernel(name: Option<&str>, dim: usize, kernel_file: Option<&str>) -> PyResult<Kernel> {
    let n = args::kernel(name, kernel_file)?;
    if !(1..=3).contains(&dim) {
        return Err(bad(format!(
            "dim={dim} is out of range (expected 1, 2 or 3)"
        )));
    }
    let inner = sphstab::kernel::Kernel::new(n, dim).map_err(bad)?;
    Ok(Kernel { inner })
}

impl Kernel {
    fn map<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
        f: fn(&sphstab::kernel::Kernel, f64) -> f64,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let shape = q.shape().to_vec();
        let q = q.as_array();
        if let Some(bad_q) = q.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
            return Err(bad(format!(
                "q = {bad_q} is out of range (expected finite q = r/h >= 0)"
            )));
        }
        let values: Vec<f64> = q.iter().map(|&x| f(&self.inner, x)).collect();
        values.into_pyarray(py).reshape(shape)
    }
}

#[pymethods]
impl Kernel {
    /// Its name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// The dimension.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// The support radius, units of h.
    #[getter]
    fn support(&self) -> f64 {
        self.inner.support()
    }

    /// The exact normalisation σ_d as text, e.g. `"10/(7π)"`.
    #[getter]
    fn normalisation(&self) -> String {
        KernelSummary::of(&self.inner).normalisation
    }

    /// σ_d in f64.
    #[getter]
    fn normalisation_f64(&self) -> f64 {
        self.inner.normalisation_f64()
    }

    /// The exact pieces of W (as `sphstab kernel --pieces`): one line per piece, `from..to: text`.
    #[getter]
    fn pieces(&self) -> String {
        KernelPieces::of(&self.inner)
            .pieces
            .w
            .iter()
            .map(|p| format!("{} <= q < {}: {}", p.from, p.to, p.text))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// The kernel's summary dict (as one row of `kernels()`).
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::report(py, &KernelSummary::of(&self.inner))
    }

    /// The exact pieces of W, W' and W'' with breakpoints, continuity and sign, as
    /// `sphstab kernel --pieces --format json`.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::report(py, &KernelPieces::of(&self.inner))
    }

    /// W(q), h = 1, for an array q of any shape (q = r/h >= 0).
    fn w<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.map(py, q, sphstab::kernel::Kernel::w)
    }

    /// dW/dq, h = 1.
    fn dw<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.map(py, q, sphstab::kernel::Kernel::dw)
    }

    /// d²W/dq², h = 1.
    fn d2w<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.map(py, q, sphstab::kernel::Kernel::d2w)
    }

    fn __repr__(&self) -> String {
        format!(
            "Kernel({:?}, dim={}, support={})",
            self.name(),
            self.dim(),
            self.support()
        )
    }
}
