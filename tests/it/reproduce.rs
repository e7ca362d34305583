//! `sphstab reproduce --quick`: every study runs and every row of the verification table
//! passes (the binary exits non-zero on any FAIL).

use std::process::Command;

#[test]
fn reproduce_quick_passes_every_row() {
    let dir = std::env::temp_dir().join(format!("sphstab-reproduce-{}", std::process::id()));
    let report = dir.join("REPORT.md");
    let out = Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(["reproduce", "--quick", "--out"])
        .arg(&dir)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    let text = std::fs::read_to_string(&report).unwrap_or_default();
    assert!(
        out.status.success(),
        "{}\n{text}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<&str> = text.lines().filter(|l| l.ends_with("| PASS |")).collect();
    assert!(!text.contains("FAIL"), "{text}");
    // Every study contributes rows (the first column names it).
    for study in [
        "kernels",
        "chain map",
        "square map",
        "pairing chart",
        "chain onset",
        "leapfrog",
        "confirmation",
        "colliding rings",
        "scheme momentum",
        "MLS and SPH fits",
        "gas balloon",
        "three particles",
        "scheme maps",
        "Lennard-Jones chain",
        "free-body modes",
        "cost",
    ] {
        assert!(
            rows.iter().any(|r| r.starts_with(&format!("| {study} |"))),
            "no row from {study}"
        );
    }
    let summary = format!("{} of {} checks pass.", rows.len(), rows.len());
    assert!(text.contains(&summary), "{summary}\n{text}");
    assert!(dir.join("cost_onset.png").exists() && dir.join("map_chain.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// Negative control on a real study: the Lennard-Jones chain's rows pass on the study's own
/// data, and FAIL when the critical spacing is off by 1e-9 of the inflection (13/7)^(1/6) or
/// an unstable run's measured rate by 1 % (tolerances 1e-12 and 1e-3).
#[test]
fn a_study_reports_fail_when_its_data_contradict_the_claim() {
    use sphstab::studies::{StudyOptions, lj_chain};
    let study = lj_chain::lj_chain(&StudyOptions::new(true)).unwrap();
    assert!(study.checks.iter().all(|c| c.pass), "{:?}", study.checks);
    let mut wrong = study.data.clone();
    wrong.critical = wrong.critical.map(|a| a * (1.0 + 1e-9));
    assert!(!lj_chain::checks(&wrong)[0].pass);
    let mut wrong = study.data.clone();
    let run = wrong
        .runs
        .iter_mut()
        .find(|r| r.predicted_growth_rate > 0.0)
        .expect("an unstable spacing in the quick set");
    run.measured_growth_rate *= 1.01;
    let rows = lj_chain::checks(&wrong);
    assert_eq!(rows.iter().filter(|c| !c.pass).count(), 1, "{rows:?}");
}

/// A study whose parameter file is missing fails with a configuration error naming the file
/// (the CLI's exit code 2), not a panic.
#[test]
fn a_missing_parameter_file_is_a_config_error() {
    use sphstab::studies::{StudyError, StudyOptions, fits};
    let opts = StudyOptions {
        analysis: std::env::temp_dir().join("sphstab-no-such-analysis-dir"),
        ..StudyOptions::new(true)
    };
    match fits::fits(&opts) {
        Err(StudyError::Config { path, .. }) => assert!(path.ends_with("paper.toml"), "{path}"),
        other => panic!("{other:?}"),
    }
}
