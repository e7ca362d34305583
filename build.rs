//! With the `scipy` feature, links the embedded Python's libpython with an rpath, so that the
//! binary loads the interpreter it was built against (and its site-packages with scipy), not
//! whichever libpython the system's loader finds first.

fn main() {
    #[cfg(feature = "scipy")]
    pyo3_build_config::add_libpython_rpath_link_args();
}
