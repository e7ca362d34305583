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
