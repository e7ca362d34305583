//! scipy and numpy as independent checks (feature `scipy`; `python3 -m pip install scipy`).

#![cfg(feature = "scipy")]

use std::process::Command;

/// faer and scipy agree on every kind of matrix the toolkit builds: 1e-10 of the largest
/// eigenvalue on the self-adjoint ones (lattice D(k), the mass-weighted SPH configuration, and
/// the toolkit's own blocked tridiagonal path on random, graded and configuration matrices,
/// its inverse-iteration eigenvectors against eigh's, and the sparse path's lowest ω²),
/// 1e-8 on the general ones (the corrected and MLS schemes' D(k), the corrected configuration,
/// and the leapfrog amplification matrices up to 0.999 of the stability limit, where the
/// eigenvalue pair nearly coalesces at −1); the exact W'' roots agree with numpy.roots to 1e-9.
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
