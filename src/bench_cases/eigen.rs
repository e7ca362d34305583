//! The timings of `sphstab bench eigen`: faer's eigenvalue solves against scipy's LAPACK (feature `scipy`) on
//! the same matrices, in the same process, both on the same number of threads (one by
//! default). Self-adjoint rows also time what `sphstab modes --top 5` costs on faer's full
//! decomposition and on the few-modes path `modes` takes
//! ([`crate::linalg::dense::lowest_symmetric_eigenpairs`]); general rows also time faer's and
//! LAPACK's Hessenberg reductions alone, which splits each solve into the reduction and the QR.

use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
use faer::{Mat, MatMut, Par, Side};
use serde::Serialize;

use super::BenchError;
use crate::cost::median;
use crate::linalg::dense::lowest_symmetric_eigenpairs;
use crate::progress::Progress;
use crate::random::uniform;

/// One timed size and kind (JSON keys are a contract).
#[derive(Debug, Serialize)]
pub struct EigenRow {
    /// Matrix order.
    pub n: usize,
    /// "general" or "self-adjoint".
    pub kind: &'static str,
    /// Median faer time.
    pub faer_seconds: f64,
    /// Median scipy time (null without the scipy feature).
    pub scipy_seconds: Option<f64>,
    /// `faer_seconds / scipy_seconds`.
    pub ratio: Option<f64>,
    /// What `sphstab modes --top 5` costs on faer's path (every eigenvalue and eigenvector,
    /// `self_adjoint_eigen`); null on general rows.
    pub modes_faer_seconds: Option<f64>,
    /// ... and on the path `modes` takes (every eigenvalue, the [`MODES_TOP`] lowest
    /// eigenvectors by inverse iteration: [`lowest_symmetric_eigenpairs`]); null on general
    /// rows.
    pub modes_toolkit_seconds: Option<f64>,
    /// Median time of faer's Hessenberg reduction alone (`hessenberg_in_place`, with the
    /// block size faer's own eigen-solve uses); null on self-adjoint rows. The rest of
    /// `faer_seconds` is the Hessenberg QR.
    pub faer_reduction_seconds: Option<f64>,
    /// ... and of LAPACK's (`scipy.linalg.hessenberg`, i.e. `dgehrd`); null on self-adjoint
    /// rows or without the scipy feature.
    pub scipy_reduction_seconds: Option<f64>,
}

/// Eigenvectors wanted in the `modes` timings (`sphstab modes`' default `--top`).
pub const MODES_TOP: usize = 5;

/// Repetitions at order n: `repeat`, at most 3 from n = 2000 (a general solve of order 4000
/// takes tens of seconds on one core, and three give a median that one slow run cannot move).
fn repeats(n: usize, repeat: u32) -> usize {
    let cap = if n >= 2000 { 3 } else { 7 };
    (repeat as usize).clamp(1, cap)
}

/// A deterministic random matrix with entries in [−1, 1) (symmetrised for the self-adjoint
/// kind).
fn matrix(n: usize, symmetric: bool, seed: u64) -> Mat<f64> {
    let mut state = seed;
    let m = Mat::<f64>::from_fn(n, n, |_, _| uniform(&mut state));
    if symmetric {
        Mat::from_fn(n, n, |r, c| 0.5 * (m[(r, c)] + m[(c, r)]))
    } else {
        m
    }
}

/// faer's blocked Hessenberg reduction `A = Q H Qᵀ` in place, with the block size faer's own
/// eigen-solve uses (QR's recommended block size for order n − 1).
fn faer_hessenberg_reduction(a: MatMut<'_, f64>, par: Par) {
    let n = a.nrows();
    if n <= 2 {
        return;
    }
    let block = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let mut householder = Mat::<f64>::zeros(block, n - 1);
    let mut memory = MemBuffer::new(hessenberg_in_place_scratch::<f64>(
        n,
        block,
        par,
        Default::default(),
    ));
    hessenberg_in_place(
        a,
        householder.as_mut(),
        par,
        MemStack::new(&mut memory),
        Default::default(),
    );
}

/// Wall time of one call of `solve`, which reports convergence.
fn timed_once(solve: impl Fn() -> bool) -> Result<f64, BenchError> {
    let t = Instant::now();
    let ok = solve();
    let seconds = t.elapsed().as_secs_f64();
    if ok {
        Ok(seconds)
    } else {
        Err(BenchError::NoConvergence)
    }
}

#[cfg(feature = "scipy")]
fn scipy_time(m: &Mat<f64>, kind: &str, repeat: usize) -> Result<Option<f64>, BenchError> {
    crate::oracle::time_eigenvalues(m, kind, repeat)
        .map(Some)
        .map_err(|e| BenchError::Oracle(e.to_string()))
}

#[cfg(not(feature = "scipy"))]
fn scipy_time(_: &Mat<f64>, _: &str, _: usize) -> Result<Option<f64>, BenchError> {
    Ok(None)
}

/// Times faer (and scipy, with the feature) on random matrices of the orders `sizes`, general
/// and self-adjoint, `repeat` runs each (at most 3 from order 2000), with `threads` threads for
/// both libraries. Sets faer's global parallelism and the BLAS thread variables of this process.
/// `progress` is told each (order, kind) finished, of all, with a note naming it.
pub fn time_eigen(
    sizes: &[usize],
    repeat: u32,
    threads: usize,
    progress: &dyn Progress,
) -> Result<Vec<EigenRow>, BenchError> {
    // The same thread count for both: faer's global parallelism, and OpenBLAS told before
    // Python loads numpy.
    let par = if threads == 1 {
        faer::Par::Seq
    } else {
        faer::Par::rayon(threads)
    };
    faer::set_global_parallelism(par);
    for var in ["OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"] {
        // SAFETY: set before any other thread of this process reads the environment (rayon's
        // pool has not been used by this command yet, Python starts later).
        unsafe { std::env::set_var(var, threads.to_string()) };
    }
    let mut rows = Vec::new();
    for &n in sizes {
        for (kind, symmetric) in [("general", false), ("self-adjoint", true)] {
            let m = matrix(n, symmetric, n as u64);
            let r = repeats(n, repeat);
            progress.note(&format!("n = {n}, {kind}: {r} run(s) each"));
            // Interleaved (faer, scipy, faer, ...) so that the machine's drift during the run
            // falls on both alike; medians of each.
            let (mut faer, mut scipy) = (Vec::new(), Vec::new());
            let (mut modes_faer, mut modes_toolkit) = (Vec::new(), Vec::new());
            let (mut faer_reduction, mut scipy_reduction) = (Vec::new(), Vec::new());
            for _ in 0..r {
                faer.push(timed_once(|| {
                    if symmetric {
                        m.self_adjoint_eigenvalues(Side::Lower).is_ok()
                    } else {
                        m.eigenvalues().is_ok()
                    }
                })?);
                if symmetric {
                    modes_faer.push(timed_once(|| m.self_adjoint_eigen(Side::Lower).is_ok())?);
                    modes_toolkit.push(timed_once(|| {
                        lowest_symmetric_eigenpairs(m.clone(), MODES_TOP, par).is_ok()
                    })?);
                }
                scipy.extend(scipy_time(&m, kind, 1)?);
                if !symmetric {
                    let t = Instant::now();
                    faer_hessenberg_reduction(m.clone().as_mut(), par);
                    faer_reduction.push(t.elapsed().as_secs_f64());
                    scipy_reduction.extend(scipy_time(&m, "hessenberg", 1)?);
                }
            }
            let of = |mut v: Vec<f64>| (!v.is_empty()).then(|| median(&mut v));
            let faer_seconds = median(&mut faer);
            let scipy_seconds = of(scipy);
            let over = |t: f64| scipy_seconds.map(|s| t / s);
            rows.push(EigenRow {
                n,
                kind,
                faer_seconds,
                scipy_seconds,
                ratio: over(faer_seconds),
                modes_faer_seconds: of(modes_faer),
                modes_toolkit_seconds: of(modes_toolkit),
                faer_reduction_seconds: of(faer_reduction),
                scipy_reduction_seconds: of(scipy_reduction),
            });
            progress.advance(rows.len() as u64, Some(2 * sizes.len() as u64));
        }
    }
    Ok(rows)
}
