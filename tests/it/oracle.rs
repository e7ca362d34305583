//! scipy and numpy as independent checks (feature `scipy`; `python3 -m pip install scipy`).

use std::process::Command;

/// faer and scipy agree on every kind of matrix the toolkit builds: 1e-10 of the largest
/// eigenvalue on the self-adjoint ones (lattice D(k), the mass-weighted SPH configuration, the
/// tridiagonal path `modes` takes on random, graded and configuration matrices, its
/// inverse-iteration eigenvectors against eigh's, and the sparse path's lowest ω²), 1e-8 on the
/// general ones (the corrected and MLS schemes' D(k), the corrected configuration, the leapfrog
/// amplification matrices up to 0.999 of the stability limit, where the eigenvalue pair nearly
/// coalesces at −1); the exact W'' roots agree with numpy.roots to 1e-9.
#[test]
fn faer_and_scipy_agree_on_the_matrices_the_toolkit_builds() {
    let checks = sphstab::verify::verify().expect("scipy is installed for the feature's tests");
    assert_eq!(checks.len(), 9);
    for c in &checks {
        eprintln!(
            "{}: {} cases, {:e} (tolerance {:e})",
            c.check, c.cases, c.max_discrepancy, c.tolerance
        );
        assert!(c.cases > 0 && c.pass, "{c:?}");
        let expected = if c.check.contains("self-adjoint") {
            1e-10
        } else if c.check.contains("roots") {
            1e-9
        } else {
            1e-8
        };
        assert_eq!(c.tolerance, expected, "{}", c.check);
    }
}

/// A Python whose scipy cannot be imported (a shadowing package that raises ImportError on
/// PYTHONPATH) gives one clear line naming the install command and exit code 1, no panic.
#[test]
fn a_missing_scipy_is_a_clear_message() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no_scipy");
    std::fs::create_dir_all(dir.join("scipy")).unwrap();
    std::fs::write(
        dir.join("scipy").join("__init__.py"),
        "raise ImportError('hidden for the test')\n",
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(["verify", "--scipy"])
        .env("PYTHONPATH", &dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("python3 -m pip install scipy"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        err.lines().filter(|l| !l.trim().is_empty()).count(),
        1,
        "{err}"
    );
}

/// `bench eigen` times faer against scipy on the same matrices and splits the general solves
/// into the Hessenberg reduction and the rest: every row has the contract's keys, the scipy
/// column and its ratio are filled (the feature is on), the reduction columns are filled on
/// general rows only, each a positive time below that of the whole solve it is part of
/// (measured at 10–20 % of it at n = 200 and 500, far outside the spread of repeats), and the
/// two `modes` timings are filled on self-adjoint rows only.
#[test]
fn bench_eigen_reports_both_libraries_and_the_reduction_split() {
    let o = Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args([
            "bench", "eigen", "--sizes", "300", "--repeat", "3", "--format", "json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        let time = |k: &str| r[k].as_f64().filter(|t| t.is_finite() && *t > 0.0);
        assert_eq!(r["n"], 300);
        let (faer, scipy) = (
            time("faer_seconds").unwrap(),
            time("scipy_seconds").unwrap(),
        );
        assert!((time("ratio").unwrap() - faer / scipy).abs() <= 1e-12 * faer / scipy);
        match r["kind"].as_str().unwrap() {
            "general" => {
                assert!(time("faer_reduction_seconds").unwrap() < faer);
                assert!(time("scipy_reduction_seconds").unwrap() < scipy);
                assert!(r["modes_faer_seconds"].is_null());
                assert!(r["modes_toolkit_seconds"].is_null());
            }
            "self-adjoint" => {
                assert!(r["faer_reduction_seconds"].is_null());
                assert!(r["scipy_reduction_seconds"].is_null());
                assert!(time("modes_faer_seconds").is_some());
                assert!(time("modes_toolkit_seconds").is_some());
            }
            other => panic!("kind {other}"),
        }
    }
}
