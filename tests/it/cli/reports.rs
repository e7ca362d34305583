//! Each report's JSON contract and its values against hand derivations.

use super::{close, json, stdout};
use crate::common;
use common::binary::{assert_no_temporaries, sphstab};
use std::path::PathBuf;

#[test]
fn kernels_json_has_the_contract_keys_and_published_constants() {
    let all = json(&["kernels", "--format", "json"]);
    let rows = all.as_array().expect("array");
    assert_eq!(rows.len(), 21, "7 kernels × 3 dimensions");
    for r in rows {
        for key in [
            "name",
            "dim",
            "support",
            "normalisation",
            "normalisation_f64",
            "q_max_gradient",
            "w0",
        ] {
            assert!(r.get(key).is_some(), "missing key {key} in {r}");
        }
    }
    let two_d = json(&["kernels", "--dim", "2", "--format", "json"]);
    let rows = two_d.as_array().expect("array");
    assert_eq!(rows.len(), 7);
    let cubic = rows
        .iter()
        .find(|r| r["name"] == "cubic-spline")
        .expect("cubic");
    assert_eq!(cubic["dim"], 2);
    assert_eq!(cubic["support"], 2.0);
    assert_eq!(cubic["normalisation"], "10/(7π)");
    let sigma = 10.0 / (7.0 * std::f64::consts::PI);
    assert!(close(cubic["normalisation_f64"].as_f64().unwrap(), sigma));
    assert_eq!(cubic["q_max_gradient_exact"], "2/3");
    assert!(close(cubic["q_max_gradient"].as_f64().unwrap(), 2.0 / 3.0));
    // W(0) = σ f(0) with f(0) = 1 for the cubic spline.
    assert!(close(cubic["w0"].as_f64().unwrap(), sigma));
    let wc2 = rows
        .iter()
        .find(|r| r["name"] == "wendland-c2")
        .expect("wendland-c2");
    assert_eq!(wc2["normalisation"], "7/(4π)");
}

#[test]
fn kernel_at_gives_hand_derived_values() {
    // Cubic spline in 1D at q = 3/2: σ = 2/3, f = (2−q)³/4 = 1/32, f' = −3(2−q)²/4 = −3/16,
    // f'' = 3(2−q)/2 = 3/4, so W = 1/48, W' = −1/8, W'' = 1/2.
    let v = json(&[
        "kernel",
        "cubic-spline",
        "--dim",
        "1",
        "--at",
        "1.5",
        "--format",
        "json",
    ]);
    assert!(close(v["w"].as_f64().unwrap(), 1.0 / 48.0), "{v}");
    assert!(close(v["dw"].as_f64().unwrap(), -1.0 / 8.0), "{v}");
    assert!(close(v["d2w"].as_f64().unwrap(), 0.5), "{v}");
    // Past the support everything vanishes.
    let v = json(&[
        "kernel",
        "quintic-spline",
        "--dim",
        "3",
        "--at",
        "3",
        "--format",
        "json",
    ]);
    assert_eq!(
        (v["w"].as_f64(), v["dw"].as_f64(), v["d2w"].as_f64()),
        (Some(0.0), Some(0.0), Some(0.0))
    );
}

#[test]
fn kernel_pieces_print_exactly_as_text_latex_and_json() {
    let text = stdout(&sphstab(&["kernel", "cubic-spline", "--dim", "1"]));
    assert!(text.contains("[0, 1): 3/4 q^3 - 3/2 q^2 + 1"), "{text}");
    assert!(
        text.contains("[1, 2): -1/4 q^3 + 3/2 q^2 - 3 q + 2"),
        "{text}"
    );
    let tex = stdout(&sphstab(&[
        "kernel",
        "cubic-spline",
        "--dim",
        "2",
        "--format",
        "latex",
    ]));
    assert!(tex.contains("\\frac{10}{7\\pi}"), "{tex}");
    assert!(
        tex.contains("\\frac{3}{4} q^{3} - \\frac{3}{2} q^{2} + 1 & 0 \\le q < 1"),
        "{tex}"
    );
    let j = json(&["kernel", "wendland-c2", "--dim", "3", "--format", "json"]);
    let w = j["pieces"]["w"].as_array().expect("pieces");
    assert_eq!(w.len(), 1);
    assert_eq!(w[0]["from"], "0");
    assert_eq!(w[0]["to"], "2");
    // (1 − q/2)⁴(1 + 2q) expanded by hand: 1 − 5q²/2 + 5q³/2 − 15q⁴/16 + q⁵/8.
    assert_eq!(w[0]["text"], "1/8 q^5 - 15/16 q^4 + 5/2 q^3 - 5/2 q^2 + 1");
}

#[test]
fn reproduce_writes_the_figure_and_tables_atomically() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("reproduce");
    let _ = std::fs::remove_dir_all(&dir);
    // --quick (the full run is the README's main command) and the report beside the figures,
    // so that the test leaves the committed analysis/REPORT.md alone.
    let report = dir.join("REPORT.md");
    let o = sphstab(&[
        "reproduce",
        "--quick",
        "--out",
        dir.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&report).expect("report");
    assert!(text.starts_with("# Verification report"), "{text}");
    let png = std::fs::read(dir.join("kernels.png")).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let svg = std::fs::read_to_string(dir.join("kernels.svg")).expect("svg");
    assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"));
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("kernel_table.json")).unwrap())
            .unwrap();
    assert_eq!(table.as_array().map(Vec::len), Some(21));
    let md = std::fs::read_to_string(dir.join("kernel_table.md")).unwrap();
    assert!(md.contains("| cubic-spline   | 2   |"), "{md}");
    assert_no_temporaries(&dir);
}

#[test]
fn reproduce_into_an_unwritable_place_fails_in_one_line() {
    let file = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("not-a-dir");
    std::fs::write(&file, "keep me").unwrap();
    let o = sphstab(&["reproduce", "--out", file.join("sub").to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("not-a-dir"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "keep me",
        "existing file untouched"
    );
}

#[test]
fn dispersion_json_matches_the_nearest_neighbour_closed_form() {
    // Cubic spline, chain, q = 1: only the neighbours at ±Δx interact; W(0) = 2/3, W(1) = 1/6,
    // so ρ0 = m(W(0) + 2W(1)) = 1 with m = 1, and W''(1) = (2/3)(3/2) = 1. At k = π the
    // pressure part vanishes (sin π = 0) and ω² = −8 s (m/ρ0) W''(Δx) = −0.8 for s = 0.1.
    let pi = std::f64::consts::PI.to_string();
    let v = json(&[
        "dispersion",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--stress",
        "0.1",
        "--k",
        &pi,
        "--dt",
        "0.1",
        "--format",
        "json",
    ]);
    // sin(π) in f64 is 1.2e-16, not 0: ω² is −0.8 to ~1e-15.
    assert!((v["rho0"].as_f64().unwrap() - 1.0).abs() < 1e-15, "{v}");
    let w2 = v["omega2"][0].as_f64().unwrap();
    assert!((w2 + 0.8).abs() < 1e-14, "{v}");
    assert!(
        (v["growth_rate"].as_f64().unwrap() - 0.8f64.sqrt()).abs() < 1e-14,
        "{v}"
    );
    // Leapfrog: λ² − 2(1 + γ²Δt²/2)λ + 1 = 0, so the growing root is x + √(x² − 1).
    let x: f64 = 1.0 + 0.8 * 0.01 / 2.0;
    let lambda = x + (x * x - 1.0).sqrt();
    let amp = v["amplification"].as_array().unwrap();
    assert_eq!(amp.len(), 2, "2d × 2d amplification matrix in 1D");
    // A general eigen-solve of a 2×2 matrix: a few ulps of its norm (~1).
    assert!((amp[0].as_f64().unwrap() - lambda).abs() < 1e-13, "{v}");
    assert!(
        (amp[1].as_f64().unwrap() - 1.0 / lambda).abs() < 1e-13,
        "{v}"
    );
    assert!(
        (v["growth_per_step"].as_f64().unwrap() - lambda).abs() < 1e-13,
        "{v}"
    );
}

#[test]
fn map_writes_the_contract_csv_and_a_figure() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("map");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("m.csv");
    let png = dir.join("m.png");
    let o = sphstab(&[
        "map",
        "--kernel",
        "cubic-spline,wendland-c2",
        "--lattice",
        "square",
        "--spacing",
        "0.8:1.2:3",
        "--stress",
        "-0.1:0.1:5",
        "--k-samples",
        "4",
        "--out",
        csv.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("kernel,lattice,spacing,stress,growth_rate,k1,k2,omega2_min")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 3 * 5, "kernels × spacings × stresses");
    assert_eq!(rows[0][..4], ["cubic-spline", "square", "0.8", "-0.1"]);
    assert_eq!(rows[29][..4], ["wendland-c2", "square", "1.2", "0.1"]);
    for r in &rows {
        // growth_rate = √max(0, −ω²_min), by definition.
        let g: f64 = r[4].parse().unwrap();
        let w2: f64 = r[7].parse().unwrap();
        assert_eq!(g, (-w2).max(0.0).sqrt(), "{r:?}");
    }
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    assert!(dir.join("m.svg").exists());
}

#[test]
fn onset_json_reports_the_seeds_interval_and_a_curve() {
    let v = json(&["onset", "--kernel", "cubic-spline", "--format", "json"]);
    let t = v["tension"].as_array().unwrap();
    let seed = t.iter().any(|iv| {
        (iv[0].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-15 && iv[1].as_f64() == Some(2.0)
    });
    assert!(seed, "no (2/3, 2) tension interval in {v}");
    assert!(
        v["tension_exact"]
            .as_array()
            .unwrap()
            .iter()
            .any(|s| s == "(2/3, 2)"),
        "{v}"
    );
    assert!(v["compression"].is_array());
    let v = json(&[
        "onset",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1:1.5:3",
        "--format",
        "json",
    ]);
    let curve = v["curve"].as_array().unwrap();
    assert_eq!(curve.len(), 3);
    for row in curve {
        // q in (1, 2): only nearest neighbours, W'' > 0, so any tension destabilises k = π
        // (s_t = 0 to the ~1e-32 round-off of sin(nπ)) and no compression does.
        assert!(row["tension"].as_f64().unwrap().abs() < 1e-12, "{row}");
        assert!(row["compression"].is_null(), "{row}");
    }
}

/// `onset --potential lennard-jones`: the linearised chain's critical spacing ratio is the
/// inflection of the potential, (13/7)^(1/6), to 1e-10 (bisection to adjacent doubles, so in
/// fact to ~1e-15); gravity has no stable spacing.
#[test]
fn onset_potential_reports_the_lennard_jones_inflection() {
    let v = json(&["onset", "--potential", "lennard-jones", "--format", "json"]);
    let ratio = v["critical_spacing_ratio"]
        .as_f64()
        .expect("critical_spacing_ratio");
    let exact = (13.0f64 / 7.0).powf(1.0 / 6.0);
    assert!((ratio - exact).abs() < 1e-10, "{ratio} vs {exact}");
    let g = json(&["onset", "--potential", "gravity", "--format", "json"]);
    assert!(g["critical_spacing_ratio"].is_null());
}

/// `dispersion --method linearised` gives the closed form's ω² and growth rate (1e-12
/// relative) with the contract keys, and `--artificial-stress` above the threshold 1/(1+1.5n)
/// stabilises the chain's zone-boundary mode.
#[test]
fn dispersion_linearised_agrees_with_the_closed_form_through_the_cli() {
    let base = [
        "dispersion",
        "--kernel",
        "quintic-spline",
        "--lattice",
        "square",
        "--spacing",
        "0.9",
        "--stress",
        "0.25",
        "--k",
        "2.1,0.7",
        "--format",
        "json",
    ];
    let closed = json(&base);
    let mut args = base.to_vec();
    args.extend(["--method", "linearised"]);
    let lin = json(&args);
    assert_eq!(lin["method"], "linearised");
    assert_eq!(closed["method"], "closed-form");
    for (a, b) in closed["omega2"]
        .as_array()
        .unwrap()
        .iter()
        .zip(lin["omega2"].as_array().unwrap())
    {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!((a - b).abs() < 1e-12 * a.abs().max(1.0), "{a} vs {b}");
    }
    let (ga, gb) = (
        closed["growth_rate"].as_f64().unwrap(),
        lin["growth_rate"].as_f64().unwrap(),
    );
    assert!(ga > 0.0 && (ga - gb).abs() < 1e-12 * ga);
    let pi = std::f64::consts::PI.to_string();
    let chain = |eps: &str| {
        json(&[
            "dispersion",
            "--kernel",
            "cubic-spline",
            "--spacing",
            "1",
            "--stress",
            "0.2",
            "--k",
            &pi,
            "--artificial-stress",
            eps,
            "--format",
            "json",
        ])["growth_rate"]
            .as_f64()
            .unwrap()
    };
    assert!(
        chain("0.13") > 0.0 && chain("0.15") == 0.0,
        "threshold 1/7 = 0.1429"
    );
}

/// `momentum --format json` has the contract keys; sph conserves momentum, corrected does not.
#[test]
fn momentum_json_has_the_contract_keys() {
    let run = |scheme: &str| {
        json(&[
            "momentum", "--scheme", scheme, "--jitter", "0.2", "--steps", "20", "--format", "json",
        ])
    };
    let sph = run("sph");
    let corrected = run("corrected");
    for key in [
        "relative_momentum_drift",
        "newton_defect",
        "relative_newton_defect",
        "particles",
    ] {
        assert!(sph[key].is_number(), "{key}");
    }
    assert!(sph["relative_momentum_drift"].as_f64().unwrap() < 1e-13);
    assert!(corrected["relative_momentum_drift"].as_f64().unwrap() > 1e-6);
}
