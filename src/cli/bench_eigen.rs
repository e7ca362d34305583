//! `sphstab bench eigen`: faer's eigenvalue solves against scipy's LAPACK (feature `scipy`) on
//! the same matrices, in the same process, both on the same number of threads (one by
//! default).

use std::time::Instant;

use faer::{Mat, Side};
use serde::Serialize;

use super::{CliError, to_json};
use crate::solver::scene::uniform;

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
}

/// Repetitions at order n: `repeat`, at most 3 from n = 2000 and 1 from n = 4000 (a general
/// solve of order 4000 takes tens of seconds on one core).
fn repeats(n: usize, repeat: u32) -> usize {
    let cap = if n >= 4000 {
        1
    } else if n >= 2000 {
        3
    } else {
        7
    };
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn faer_time(m: &Mat<f64>, symmetric: bool, repeat: usize) -> Result<f64, CliError> {
    let mut times = Vec::new();
    for _ in 0..repeat {
        let t = Instant::now();
        let ok = if symmetric {
            m.self_adjoint_eigenvalues(Side::Lower).is_ok()
        } else {
            m.eigenvalues().is_ok()
        };
        times.push(t.elapsed().as_secs_f64());
        if !ok {
            return Err(CliError::Failed(
                "faer's eigen-solver did not converge".into(),
            ));
        }
    }
    Ok(median(times))
}

#[cfg(feature = "scipy")]
fn scipy_time(m: &Mat<f64>, kind: &str, repeat: usize) -> Result<Option<f64>, CliError> {
    crate::oracle::time_eigenvalues(m, kind, repeat)
        .map(Some)
        .map_err(|e| CliError::Failed(e.to_string()))
}

#[cfg(not(feature = "scipy"))]
fn scipy_time(_: &Mat<f64>, _: &str, _: usize) -> Result<Option<f64>, CliError> {
    Ok(None)
}

/// Runs `sphstab bench eigen` on the orders `sizes` with `threads` threads for both
/// libraries.
pub fn bench_eigen(
    sizes: &[usize],
    repeat: u32,
    threads: usize,
    format: super::args::TableFormat,
) -> Result<(), CliError> {
    // The same thread count for both: faer's global parallelism, and OpenBLAS told before
    // Python loads numpy.
    faer::set_global_parallelism(if threads == 1 {
        faer::Par::Seq
    } else {
        faer::Par::rayon(threads)
    });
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
            eprintln!("n = {n}, {kind}: {r} run(s) each ...");
            let faer_seconds = faer_time(&m, symmetric, r)?;
            let scipy_seconds = scipy_time(&m, kind, r)?;
            rows.push(EigenRow {
                n,
                kind,
                faer_seconds,
                scipy_seconds,
                ratio: scipy_seconds.map(|s| faer_seconds / s),
            });
        }
    }
    match format {
        super::args::TableFormat::Json => println!("{}", to_json(&rows)),
        super::args::TableFormat::Table => {
            println!(
                "| n | kind | faer [s] | scipy [s] | faer/scipy | faer growth exponent |\n|---|---|---|---|---|---|"
            );
            for (i, r) in rows.iter().enumerate() {
                // t ∝ n^p between this size and the previous one of the same kind.
                let p = i.checked_sub(2).map(|j| &rows[j]).map(|q| {
                    (r.faer_seconds / q.faer_seconds).ln() / (r.n as f64 / q.n as f64).ln()
                });
                let opt = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("-".into(), f);
                println!(
                    "| {} | {} | {:.4} | {} | {} | {} |",
                    r.n,
                    r.kind,
                    r.faer_seconds,
                    opt(r.scipy_seconds, &|x| format!("{x:.4}")),
                    opt(r.ratio, &|x| format!("{x:.2}")),
                    opt(p, &|x| format!("{x:.2}"))
                );
            }
        }
    }
    Ok(())
}
