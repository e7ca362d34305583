//! `sphstab reproduce --quick`: every study runs and every row of the verification table
//! passes (the binary exits non-zero on any FAIL); `--resume` runs again only the studies
//! whose files are not complete, with the same rows.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Every study's name in the report's first column, in the order of the report.
const STUDIES: [&str; 22] = [
    "kernels",
    "chain map",
    "square map",
    "square map, longitudinal branch",
    "pairing chart",
    "chain onset",
    "leapfrog",
    "step limits",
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
    "choice chart",
    "δ-SPH density diffusion",
    "transport velocity",
    "total Lagrangian SPH",
];

/// `reproduce --quick` into `dir` (`--out DIR`, or `--resume DIR` when `resume`).
fn reproduce(dir: &Path, resume: bool) -> (Output, String) {
    let report = dir.join("REPORT.md");
    let out = Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(["reproduce", "--quick"])
        .arg(if resume { "--resume" } else { "--out" })
        .arg(dir)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    (out, std::fs::read_to_string(&report).unwrap_or_default())
}

/// One `reproduce --quick` run for the tests that read it (they only read its directory).
fn quick_run() -> &'static (PathBuf, Output, String) {
    static RUN: OnceLock<(PathBuf, Output, String)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = common::binary::fresh("reproduce", "quick");
        let (out, text) = reproduce(&dir, false);
        (dir, out, text)
    })
}

/// The rows of the verification table.
fn rows(report: &str) -> Vec<&str> {
    report
        .lines()
        .filter(|l| l.ends_with("| PASS |") || l.ends_with("| **FAIL** |"))
        .collect()
}

#[test]
fn reproduce_quick_passes_every_row() {
    let (dir, out, text) = quick_run();
    assert!(
        out.status.success(),
        "{}\n{text}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<&str> = text.lines().filter(|l| l.ends_with("| PASS |")).collect();
    assert!(!text.contains("FAIL"), "{text}");
    // Every study contributes rows (the first column names it).
    for study in STUDIES {
        assert!(
            rows.iter().any(|r| r.starts_with(&format!("| {study} |"))),
            "no row from {study}"
        );
    }
    let summary = format!("{} of {} checks pass.", rows.len(), rows.len());
    assert!(text.contains(&summary), "{summary}\n{text}");
    assert!(dir.join("cost_onset.png").exists() && dir.join("map_chain.png").exists());
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

#[test]
fn resume_runs_again_only_the_study_whose_file_is_gone_with_the_same_rows() {
    use sphstab::studies::manifest::Unusable;
    use sphstab::studies::{Manifest, StudyOptions};
    let (first, out, text) = quick_run();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = common::binary::fresh("reproduce", "resume");
    copy_dir(first, &dir);
    std::fs::remove_file(dir.join("onset.json")).unwrap();
    let (o, resumed) = reproduce(&dir, true);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for study in STUDIES {
        let line = err
            .lines()
            .find(|l| l.starts_with(&format!("{study}: ")))
            .unwrap_or_else(|| panic!("no line for {study}: {err}"));
        if study == "chain onset" {
            assert!(!line.contains("skipped"), "{line}");
            assert!(line.contains("onset.json is missing"), "{line}");
        } else {
            assert!(line.contains(": skipped (complete),"), "{line}");
        }
    }
    assert!(dir.join("onset.json").exists(), "written again");
    assert!(!rows(text).is_empty());
    assert_eq!(rows(&resumed), rows(text), "the same verification table");

    // --resume names the output directory: --out beside it is refused.
    let o = common::binary::sphstab(&["reproduce", "--resume", "a", "--out", "b"]);
    assert_eq!(o.status.code(), Some(2));

    // The manifest is of a quick run: a full run does not resume it; an edited file is seen.
    assert!(matches!(
        Manifest::load(&dir, &StudyOptions::new(false)),
        Err(Unusable::OtherRun { .. })
    ));
    let m = Manifest::load(&dir, &StudyOptions::new(true)).unwrap();
    assert_eq!(m.studies.len(), STUDIES.len());
    let kernels = m.studies.iter().find(|e| e.study == "kernels").unwrap();
    assert_eq!(kernels.verify(&dir), Ok(()));
    let md = dir.join("kernel_table.md");
    let mut bytes = std::fs::read(&md).unwrap();
    bytes[0] ^= 1;
    std::fs::write(&md, bytes).unwrap();
    assert_eq!(
        kernels.verify(&dir),
        Err(sphstab::studies::Rerun::Changed(md))
    );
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
