//! The `sphstab` binary: reports, their JSON contracts, and its behaviour on bad input.

use crate::common;

use std::path::PathBuf;
use std::process::Output;

use common::binary::{assert_no_temporaries, sphstab};

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = sphstab(args);
    assert!(
        o.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&stdout(&o)).expect("valid JSON")
}

/// Relative closeness for values the CLI prints as f64 against hand-derived closed forms:
/// each goes through at most a few roundings, so 4 ulps (~1e-15) is ample and still fails on
/// any wrong coefficient.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-15 * b.abs().max(1e-300)
}

#[test]
fn bad_input_gives_one_line_naming_the_value_and_exit_code_2() {
    // (arguments, the bad value, a fragment of the valid values or range that must be listed)
    let cases: &[(&[&str], &str, &str)] = &[
        (&["kernel", "cubic", "--dim", "1"], "cubic", "wendland-c6"),
        (&["kernel", "cubic-spline", "--dim", "4"], "4", "1..=3"),
        (&["kernel", "cubic-spline", "--dim", "0"], "0", "1..=3"),
        (&["kernel", "cubic-spline", "--dim", "two"], "two", ""),
        (
            &["kernel", "cubic-spline", "--dim", "1", "--format", "pdf"],
            "pdf",
            "latex",
        ),
        (
            &["kernel", "cubic-spline", "--dim", "1", "--at", "nan"],
            "nan",
            ">= 0",
        ),
        (
            &["kernel", "cubic-spline", "--dim", "1", "--at", "inf"],
            "inf",
            ">= 0",
        ),
        (
            &["kernel", "cubic-spline", "--dim", "1", "--at", "-0.5"],
            "-0.5",
            ">= 0",
        ),
        (
            &["kernel", "cubic-spline", "--dim", "1", "--at", "x"],
            "x",
            ">= 0",
        ),
        (&["kernel", "cubic-spline"], "--dim", ""),
        (&["kernels", "--dim", "7"], "7", "1..=3"),
        (&["kernels", "--format", "xml"], "xml", "json"),
        (&["no-such-command"], "no-such-command", ""),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--lattice",
                "foo",
                "--spacing",
                "1",
                "--k",
                "1",
            ],
            "foo",
            "fcc",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "0",
                "--k",
                "1",
            ],
            "0",
            "> 0",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "-1",
                "--k",
                "1",
            ],
            "-1",
            "> 0",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--stress",
                "nan",
                "--k",
                "1",
            ],
            "nan",
            "finite",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1,2",
            ],
            "1,2",
            "needs 1",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1",
                "--dt",
                "0",
            ],
            "0",
            "> 0",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "gaussian",
                "--spacing",
                "1",
                "--symbolic",
            ],
            "gaussian",
            "polynomial",
        ),
        (
            &[
                "map",
                "--kernel",
                "cubic-spline",
                "--lattice",
                "chain",
                "--spacing",
                "1:0.5:3",
                "--stress",
                "0:0:1",
                "--k-samples",
                "4",
                "--out",
                "x.csv",
            ],
            "1:0.5:3",
            "A <= B",
        ),
        (
            &[
                "map",
                "--kernel",
                "cubic-spline",
                "--lattice",
                "chain",
                "--spacing",
                "0.5:1:0",
                "--stress",
                "0:0:1",
                "--k-samples",
                "4",
                "--out",
                "x.csv",
            ],
            "0",
            "1..=",
        ),
        (
            &[
                "map",
                "--kernel",
                "cubic-spline",
                "--lattice",
                "chain",
                "--spacing",
                "0.5:1:3",
                "--stress",
                "0:0:1",
                "--k-samples",
                "0",
                "--out",
                "x.csv",
            ],
            "0",
            "1..=4096",
        ),
        (
            &["onset", "--kernel", "gaussian"],
            "gaussian",
            "cubic-spline",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1",
                "--artificial-stress",
                "0.3:0",
            ],
            "0",
            "1..=16",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1",
                "--scheme",
                "mlsx",
            ],
            "mlsx",
            "symmetrised-mls",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1",
                "--scheme",
                "mls",
                "--method",
                "closed-form",
            ],
            "closed-form",
            "linearised",
        ),
        (&["onset", "--potential", "morse"], "morse", "lennard-jones"),
        (&["momentum", "--jitter", "0.7"], "0.7", "0.5"),
        (&["momentum", "--dim", "4"], "4", "1..=3"),
        (&["momentum", "--scheme", "rbf"], "rbf", "corrected"),
        (
            &[
                "confirm",
                "--kernel",
                "cubic-spline",
                "--lattice",
                "square",
                "--spacing",
                "1",
                "--scheme",
                "mls",
                "--cells",
                "8",
            ],
            "mls",
            "chain",
        ),
    ];
    for (args, bad, valid) in cases {
        let o = sphstab(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: exit code; stderr: {err}"
        );
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: expected one line, got {err:?}");
        assert!(
            lines[0].contains(bad),
            "{args:?}: {err:?} does not name {bad}"
        );
        assert!(
            lines[0].contains(valid),
            "{args:?}: {err:?} does not list {valid}"
        );
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        assert!(o.stdout.is_empty(), "{args:?} printed to stdout");
    }
}

/// Every subcommand's `--help` has its usage and teaches: the summary line of `sphstab --help`
/// followed by the subcommand's whole description (a paragraph or more before the usage).
#[test]
fn every_subcommand_has_help() {
    let top = stdout(&sphstab(&["--help"]));
    for sub in [
        "kernels",
        "kernel",
        "dispersion",
        "onset",
        "map",
        "merge",
        "modes",
        "momentum",
        "simulate",
        "confirm",
        "cost",
        "reproduce",
        "verify",
        "bench",
    ] {
        let o = sphstab(&[sub, "--help"]);
        assert!(o.status.success(), "{sub} --help failed");
        let help = stdout(&o);
        let usage = help
            .find("Usage: sphstab")
            .unwrap_or_else(|| panic!("{sub}: no usage"));
        let summary = help.lines().next().unwrap_or("").trim_end_matches('.');
        assert!(
            top.lines()
                .any(|l| l.trim_start().starts_with(sub) && l.ends_with(summary)),
            "{sub}: the summary {summary:?} is not the command list's"
        );
        let description = &help[..usage];
        assert!(
            description.trim().len() > summary.len() + 40,
            "{sub} --help has only its summary line: {description:?}"
        );
    }
}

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

/// `modes` on a periodic chain of 16 sites in tension (cubic spline, q = 1, s = 0.1).
const CHAIN_MODES: &[&str] = &[
    "modes",
    "--from-lattice",
    "chain",
    "--kernel",
    "cubic-spline",
    "--spacing",
    "1",
    "--stress",
    "0.1",
    "--cells",
    "16",
];

/// `modes --from-lattice ... --format json` has the contract keys, and on the periodic chain in
/// tension its fastest mode is the lattice's zone-boundary rate (cubic spline, q = 1, s = 0.1:
/// γ = √0.8, DESIGN's nearest-neighbour closed form), to 1e-12.
#[test]
fn modes_json_has_the_contract_keys_and_the_lattice_rate() {
    let v = json(&[CHAIN_MODES, &["--top", "3", "--format", "json"]].concat());
    for key in ["n_particles", "matrix_size", "seconds", "modes"] {
        assert!(!v[key].is_null(), "{key}");
    }
    assert_eq!(v["n_particles"], 16);
    assert_eq!(v["matrix_size"], 16);
    let first = &v["modes"][0];
    for key in ["growth_rate", "omega2", "participation", "void_fraction"] {
        assert!(first[key].is_number(), "{key}");
    }
    // A periodic block has no surface: every mode sits in the interior.
    assert_eq!(first["location"], "interior");
    let g = first["growth_rate"].as_f64().unwrap();
    assert!((g - 0.8f64.sqrt()).abs() < 1e-12, "{g}");
    let o = sphstab(&[
        "modes",
        "--from-lattice",
        "square",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--cells",
        "80",
        "--top",
        "60",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("dense limit"));
}

/// `modes --out DIR` writes the figures and, for ParaView, `modes.vtu`: read back by vtkio, the
/// periodic chain in tension (16 sites, q = 1, s = 0.1) has all 16 particles in the interior
/// (region 0) and as its fastest mode the zone-boundary mode k = π, u_i = ±(−1)^i/4 along the
/// chain (unit norm), to 1e-8: the sparse path's residual is ≤ 1e-11 of ‖S‖ ≈ 4 and the gap to
/// the next ω² is 0.21, so by Davis–Kahan the shape is within 2e-10.
#[test]
fn modes_out_writes_the_mode_shapes_for_paraview() {
    let dir = common::binary::fresh("modes_out", "chain");
    let o = sphstab(&[CHAIN_MODES, &["--top", "2", "--out", dir.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for file in ["modes.png", "modes.svg", "modes.vtu"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    let (points, arrays) = common::read_vtu(&dir.join("modes.vtu"));
    assert_eq!(points.len(), 16);
    let keys: Vec<&str> = arrays.keys().map(String::as_str).collect();
    assert_eq!(keys, ["mass", "mode_1", "mode_2", "region"]);
    assert!(
        arrays["region"].iter().all(|&r| r == 0.0),
        "{:?}",
        arrays["region"]
    );
    let mut order: Vec<usize> = (0..16).collect();
    order.sort_by(|&i, &j| points[i][0].total_cmp(&points[j][0]));
    let u = &arrays["mode_1"];
    let sign = u[3 * order[0]].signum();
    for (rank, &i) in order.iter().enumerate() {
        let expected = sign * if rank % 2 == 0 { 0.25 } else { -0.25 };
        assert!(
            (u[3 * i] - expected).abs() < 1e-8,
            "particle {i}: {}",
            u[3 * i]
        );
        assert!(u[3 * i + 1].abs() < 1e-12 && u[3 * i + 2].abs() < 1e-12);
    }
    assert_no_temporaries(&dir);
}

/// `modes` above the dense limit takes the sparse path: an 80 × 80 periodic square block in
/// tension (a 12 800 × 12 800 matrix) gives as its fastest mode the fastest of the lattice's
/// closed-form spectra over the block's commensurate wavevectors (Bloch; to 1e-9 relative:
/// the sparse path's ω² is within 1e-11 ‖S‖ of the truth), and says it took that path.
/// `--path sparse` below the limit gives `--path dense`'s rates (to 1e-9); more than 50
/// modes, or a scheme whose mass-weighted matrix is not symmetric, is refused on the sparse
/// path with exit 2 and the accepted range, while `--path auto` takes the dense path for it.
#[test]
fn modes_takes_the_sparse_path_above_the_dense_limit() {
    use sphstab::kernel::{Kernel, KernelName};
    use sphstab::lattice::{Lattice, LatticeName};
    use sphstab::stability::dispersion::LatticeDispersion;
    let block = [
        "modes",
        "--from-lattice",
        "square",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--stress",
        "0.1",
    ];
    let mut args = block.to_vec();
    args.extend(["--cells", "80", "--top", "2", "--format", "json"]);
    let v = json(&args);
    assert_eq!(v["matrix_size"], 12_800);
    assert_eq!(v["path"], "sparse");
    assert_eq!(v["certified"], true);
    let rate = v["modes"][0]["growth_rate"].as_f64().unwrap();
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let closed = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Square), 1.0).unwrap();
    let lowest = common::bloch_spectrum(&closed, 2, 80, 0.1)[0];
    let expected = (-lowest).sqrt();
    assert!(
        (rate - expected).abs() <= 1e-9 * expected,
        "{rate} vs {expected}"
    );
    let rates = |extra: &[&str]| -> Vec<f64> {
        let mut args = block.to_vec();
        args.extend(["--cells", "12", "--top", "4", "--format", "json"]);
        args.extend(extra);
        json(&args)["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["growth_rate"].as_f64().unwrap())
            .collect()
    };
    let (dense, sparse) = (rates(&["--path", "dense"]), rates(&["--path", "sparse"]));
    for (d, s) in dense.iter().zip(&sparse) {
        assert!((d - s).abs() <= 1e-9 * d, "{d} vs {s}");
    }
    // A free body: at its boundary the corrected scheme's matrix is not symmetric (on a
    // perfect periodic lattice the correction is the identity).
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("modes_sparse");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("body.toml");
    std::fs::write(
        &scene,
        "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.3\n\n[[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [12.0, 9.0]\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n[time]\ndt = 0.02\nend = 1.0\n",
    )
    .unwrap();
    let scene = scene.to_str().unwrap();
    let auto = json(&["modes", scene, "--scheme", "corrected", "--format", "json"]);
    assert_eq!(
        (
            auto["path"].as_str(),
            auto["self_adjoint"].as_bool(),
            auto["certified"].as_bool()
        ),
        (Some("dense"), Some(false), Some(true))
    );
    for (args, says) in [
        (
            [
                &block[..],
                &["--cells", "12", "--path", "sparse", "--top", "51"],
            ]
            .concat(),
            "expected 1..=50",
        ),
        (
            vec!["modes", scene, "--path", "sparse", "--scheme", "corrected"],
            "not symmetric",
        ),
    ] {
        let o = sphstab(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `modes` reads the solver's own snapshot (.vtu) and a particle CSV: a free 12² body's t = 0
/// snapshot and its CSV give the same modes as the scene itself (the growth rates to 1e-12:
/// the same pair forces about the same state; only the file's round trip of the stresses
/// differs), and a snapshot without --kernel is refused naming the flag.
#[test]
fn modes_reads_snapshots_and_csv_like_the_scene() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("modes_inputs");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("body.toml");
    std::fs::write(
        &scene,
        "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.2\n\n[[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [12.0, 12.0]\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n[time]\ndt = 0.02\nend = 0.02\n\n[output]\nsnapshot_every = 1\n",
    )
    .unwrap();
    let out = dir.join("run");
    let o = sphstab(&[
        "simulate",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let vtu = out.join("snapshot_00000000.vtu");
    let c = sphstab::snapshot::read(&vtu, &Default::default()).unwrap();
    assert_eq!((c.dim, c.x.len()), (2, 144));
    let mut csv = String::from("x,y,mass,density,stress,h\n");
    for i in 0..c.x.len() {
        csv += &format!(
            "{:e},{:e},{:e},{:e},{:e},1.2\n",
            c.x[i][0], c.x[i][1], c.m[i], c.rho[i], c.sigma[i]
        );
    }
    let csv_path = dir.join("body.csv");
    std::fs::write(&csv_path, csv).unwrap();
    let rates = |args: &[&str]| -> Vec<f64> {
        let mut all = vec!["modes"];
        all.extend(args);
        all.extend(["--top", "6", "--format", "json"]);
        json(&all)["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["growth_rate"].as_f64().unwrap())
            .collect()
    };
    let from_scene = rates(&[scene.to_str().unwrap()]);
    let from_vtu = rates(&[
        vtu.to_str().unwrap(),
        "--kernel",
        "cubic-spline",
        "--h",
        "1.2",
    ]);
    let from_csv = rates(&[csv_path.to_str().unwrap(), "--kernel", "cubic-spline"]);
    assert!(from_scene[0] > 0.5);
    for (a, (b, c)) in from_scene.iter().zip(from_vtu.iter().zip(&from_csv)) {
        assert!(
            (a - b).abs() < 1e-12 * a && (a - c).abs() < 1e-12 * a,
            "{a} {b} {c}"
        );
    }
    let o = sphstab(&["modes", vtu.to_str().unwrap(), "--h", "1.2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--kernel"));
}

/// Output into a pipe whose reader has gone (`sphstab kernels | head -1`) ends the process by
/// SIGPIPE, quietly, like any Unix filter: no panic message, no exit code 101. The pipe's read
/// end is closed before the binary starts, so its first write fails whatever its size.
#[cfg(unix)]
#[test]
fn a_closed_pipe_downstream_ends_the_process_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(["kernels", "--dim", "2"])
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "{:?}", out.status);
}
