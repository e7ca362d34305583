//! `sphstab._sphstab`: the Python extension of sphstab (pyo3, abi3 for CPython ≥ 3.9). Each
//! function checks its arguments with the library's parsers ([`args`]), calls one library
//! function with the GIL released ([`progress`] for the long ones) and returns its report as
//! the CLI's JSON does, with numpy arrays for lists of numbers ([`convert`]). The numpy
//! niceties (scalars or arrays of any leading shape, reshaping) live in the Python layer,
//! `sphstab/__init__.py`.

mod analysis;
mod args;
mod convert;
mod kernel;
mod modes;
mod progress;
mod solver;

use pyo3::prelude::*;

#[pymodule]
fn _sphstab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The keys of a dispersion report that vary with k (the Python layer reshapes them).
    m.add("DISPERSION_PER_K", analysis::PER_K.to_vec())?;
    m.add_function(wrap_pyfunction!(kernel::kernels, m)?)?;
    m.add_function(wrap_pyfunction!(kernel::kernel, m)?)?;
    m.add_class::<kernel::Kernel>()?;
    m.add_function(wrap_pyfunction!(analysis::lattice_dim, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::dispersion, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::onset, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::growth_map, m)?)?;
    m.add_function(wrap_pyfunction!(solver::confirm, m)?)?;
    m.add_function(wrap_pyfunction!(solver::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(modes::modes, m)?)?;
    m.add_function(wrap_pyfunction!(modes::read_snapshot, m)?)?;
    m.add_function(wrap_pyfunction!(modes::snapshot_from_arrays, m)?)?;
    Ok(())
}
