//! Kernels of one's own (`--kernel-file`, `kernel_file` in scenes): a file transcribing a
//! built-in kernel is that kernel, exactly; continuity and sign are reported as derived by hand;
//! every invalid file is one line naming the file and the line, exit code 2.
//!
//! Expected values are hand derivations: the cubic spline's σ_d = 2/3, 10/(7π), 1/π
//! (Monaghan & Lattanzio 1985) and its tension onset (2/3, 2) (W'' > 0 past the inflection
//! point 2/3, Swegle et al. 1995); Wendland C2's (1 − q/2)⁴(1 + 2q) expanded to
//! 1 − 5/2 q² + 5/2 q³ − 15/16 q⁴ + 1/8 q⁵, with ∫ f q dq = 2/7 and ∫ f q² dq = 4/21, so
//! σ₂ = 7/(4π) and σ₃ = 21/(16π).

use std::path::{Path, PathBuf};

use serde_json::Value;
use sphstab::kernel::file::{self, load};
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::poly::{int, rat};
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::onset::onset_report;

use crate::common::binary::{sphstab, sphstab_json as json};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/kernels")
        .join(name)
}

/// Writes `text` as `name` in a fresh directory, kept for the test's life.
fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A one-piece kernel file on [0, support).
fn one_piece(name: &str, support: &str, coefficients: &[&str]) -> String {
    let c: Vec<String> = coefficients.iter().map(|c| format!("\"{c}\"")).collect();
    format!(
        "name = \"{name}\"\nsupport = \"{support}\"\n\n[[piece]]\nfrom = \"0\"\nto = \
         \"{support}\"\ncoefficients = [{}]\n",
        c.join(", ")
    )
}

#[test]
fn a_cubic_spline_file_has_the_closed_form_normalisations_and_is_the_built_in_kernel() {
    let name = load(&example("cubic.toml")).unwrap();
    assert!(matches!(name, KernelName::File(_)));
    assert_eq!(name.as_str(), "my-cubic");
    assert_eq!("my-cubic".parse::<KernelName>(), Ok(name));
    assert_eq!(
        load(&example("cubic.toml")).unwrap(),
        name,
        "loaded twice: one kernel"
    );
    // σ_d = rational · π^{-half_pi_power/2}: 2/3, 10/(7π), 1/π.
    for (dim, sigma, pi) in [(1, rat(2, 3), 0), (2, rat(10, 7), 2), (3, int(1), 2)] {
        let k = Kernel::new(name, dim).unwrap();
        let b = Kernel::new(KernelName::CubicSpline, dim).unwrap();
        assert_eq!(k.normalisation().rational, sigma, "{dim}D");
        assert_eq!(k.normalisation().half_pi_power, pi, "{dim}D");
        assert_eq!(k.support(), 2.0);
        // The same exact pieces, so the f64 values agree to round-off (here: exactly).
        for i in 0..=80 {
            let q = f64::from(i) * 0.025;
            for (a, e) in [(k.w(q), b.w(q)), (k.dw(q), b.dw(q)), (k.d2w(q), b.d2w(q))] {
                assert!((a - e).abs() <= 1e-15 * e.abs().max(1.0), "{dim}D q={q}");
            }
        }
    }
}

#[test]
fn a_cubic_spline_file_has_the_onset_interval_and_the_dispersion_of_the_built_in() {
    let name = load(&example("cubic.toml")).unwrap();
    let k = Kernel::new(name, 1).unwrap();
    let b = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let file_onset = onset_report(&k, 0.25, 2.0, None).unwrap();
    let builtin = onset_report(&b, 0.25, 2.0, None).unwrap();
    assert!(
        file_onset.tension_exact.contains(&"(2/3, 2)".to_string()),
        "{:?}",
        file_onset.tension_exact
    );
    assert_eq!(file_onset.tension_exact, builtin.tension_exact);
    assert_eq!(file_onset.compression_exact, builtin.compression_exact);
    // D(k) on three lattices, entry by entry, to round-off (1e-13 of the largest entry: the
    // lattice sums add ~1e3 terms of the same f64 values).
    for (lat, q) in [
        (LatticeName::Chain, 0.9),
        (LatticeName::Square, 0.8),
        (LatticeName::Sc, 1.1),
    ] {
        let lattice = Lattice::new(lat);
        let dim = lattice.dim();
        let df = LatticeDispersion::new(&Kernel::new(name, dim).unwrap(), &lattice, q).unwrap();
        let db = LatticeDispersion::new(
            &Kernel::new(KernelName::CubicSpline, dim).unwrap(),
            &lattice,
            q,
        )
        .unwrap();
        for kv in [[0.3, 0.0, 0.0], [1.0, 2.0, 0.5], [3.1, 0.7, 2.9]] {
            let (mf, mb) = (df.modal(&kv).at_stress(0.1), db.modal(&kv).at_stress(0.1));
            let scale = mb.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            for (rf, rb) in mf.iter().flatten().zip(mb.iter().flatten()) {
                assert!(
                    (rf - rb).abs() <= 1e-13 * scale,
                    "{lat:?} k={kv:?}: {rf} vs {rb}"
                );
            }
        }
    }
}

#[test]
fn a_wendland_c2_file_has_the_closed_form_normalisations_and_continuity() {
    let name = load(&example("wendland-c2.toml")).unwrap();
    for (dim, sigma) in [(2, rat(7, 4)), (3, rat(21, 16))] {
        let k = Kernel::new(name, dim).unwrap();
        assert_eq!(k.normalisation().rational, sigma, "{dim}D");
        assert_eq!(k.normalisation().half_pi_power, 2);
        let b = Kernel::new(KernelName::WendlandC2, dim).unwrap();
        assert_eq!(k.normalisation(), b.normalisation(), "{dim}D");
        let lattice = Lattice::new(if dim == 2 {
            LatticeName::Hexagonal
        } else {
            LatticeName::Bcc
        });
        let df = LatticeDispersion::new(&k, &lattice, 0.7).unwrap();
        let db = LatticeDispersion::new(&b, &lattice, 0.7).unwrap();
        let kv = [1.3, 0.4, 2.2];
        let (mf, mb) = (
            df.modal(&kv).at_stress(-0.05),
            db.modal(&kv).at_stress(-0.05),
        );
        let scale = mb.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        for (rf, rb) in mf.iter().flatten().zip(mb.iter().flatten()) {
            assert!((rf - rb).abs() <= 1e-13 * scale, "{dim}D: {rf} vs {rb}");
        }
    }
    // 1D: ∫₀² f dq = 2/3 by hand, so σ₁ = 1/(2 · 2/3) = 3/4.
    assert_eq!(
        Kernel::new(name, 1).unwrap().normalisation().rational,
        rat(3, 4)
    );
    // (1 − q/2)⁴ vanishes to order 4 at q = 2: C3 there; the q³ term 5/2 makes W(|x|) C2 at 0.
    let v = json(&[
        "kernel",
        "--kernel-file",
        example("wendland-c2.toml").to_str().unwrap(),
        "--dim",
        "3",
        "--format",
        "json",
    ]);
    let c = v["continuity"].as_array().unwrap();
    assert_eq!(c.len(), 2);
    assert_eq!(
        (c[0]["kind"].as_str(), c[0]["order"].as_i64()),
        (Some("origin"), Some(2))
    );
    assert_eq!(
        (c[1]["kind"].as_str(), c[1]["order"].as_i64()),
        (Some("support"), Some(3))
    );
}

#[test]
fn continuity_is_c2_for_the_cubic_spline_and_c0_for_a_kinked_kernel() {
    let cubic = example("cubic.toml");
    let v = json(&[
        "kernel",
        "--kernel-file",
        cubic.to_str().unwrap(),
        "--dim",
        "2",
        "--format",
        "json",
    ]);
    // At q = 1, f = 1/4, f' = −3/4, f'' = 3/2 from both sides, f''' = 9/2 from the left and
    // −3/2 from the right: C2. At 2, (2 − q)³/4 vanishes to order 3: C2. At 0, f'''(0) = 9/2: C2.
    let rows: Vec<(String, String, i64)> = v["continuity"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["q_exact"].as_str().unwrap().to_string(),
                r["continuity"].as_str().unwrap().to_string(),
                r["order"].as_i64().unwrap(),
            )
        })
        .collect();
    let expect = |q: &str, c: &str, m: i64| (q.to_string(), c.to_string(), m);
    assert_eq!(
        rows,
        vec![
            expect("0", "C2", 2),
            expect("1", "C2", 2),
            expect("2", "C2", 2)
        ]
    );
    assert_eq!(v["file"].as_str(), cubic.to_str());
    assert_eq!(v["nonnegative"], true);
    // f = 1 − q²/2 on [0, 1), (2 − q)/2 on [1, 2): f(1) = 1/2 both sides, f'(1) = −1 vs −1/2;
    // at 2, f' = −1/2 ≠ 0; at the origin f is even, C∞.
    let dir = tempfile::tempdir().unwrap();
    let kinked = write(
        &dir,
        "kinked.toml",
        "name = \"kinked\"\nsupport = \"2\"\n[[piece]]\nfrom = \"0\"\nto = \"1\"\ncoefficients = \
         [\"1\", \"0\", \"-1/2\"]\n[[piece]]\nfrom = \"1\"\nto = \"2\"\ncoefficients = [\"1\", \
         \"-1/2\"]\n",
    );
    let v = json(&[
        "kernel",
        "--kernel-file",
        kinked.to_str().unwrap(),
        "--dim",
        "1",
        "--format",
        "json",
    ]);
    let c = v["continuity"].as_array().unwrap();
    assert_eq!(c[0]["continuity"], "C∞");
    assert!(c[0]["order"].is_null());
    assert_eq!(
        (c[1]["q_exact"].as_str(), c[1]["order"].as_i64()),
        (Some("1"), Some(0))
    );
    assert_eq!(
        (c[2]["kind"].as_str(), c[2]["order"].as_i64()),
        (Some("support"), Some(0))
    );
    assert_eq!(c[1]["continuity"], "C0");
    let text = sphstab(&[
        "kernel",
        "--kernel-file",
        kinked.to_str().unwrap(),
        "--dim",
        "1",
    ]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("q = 1: C0") && text.contains("q = 2 (support): C0"),
        "{text}"
    );
}

#[test]
fn the_sign_report_locates_a_negative_lobe_exactly() {
    let dir = tempfile::tempdir().unwrap();
    // (2 − q)²(3 − 2q) = 12 − 20q + 11q² − 2q³: negative on (3/2, 2), a rational root; its
    // integrals 16/3, 28/15, 16/15 in 1D/2D/3D are positive.
    let lobe = write(
        &dir,
        "lobe.toml",
        &one_piece("lobe", "2", &["12", "-20", "11", "-2"]),
    );
    let v = json(&[
        "kernel",
        "--kernel-file",
        lobe.to_str().unwrap(),
        "--dim",
        "3",
        "--format",
        "json",
    ]);
    assert_eq!(v["nonnegative"], false);
    assert_eq!(v["negative_on_exact"], serde_json::json!(["(3/2, 2)"]));
    // (2 − q)²(2 − q²) = 8 − 8q − 2q² + 4q³ − q⁴: negative on (√2, 2), an irrational root
    // isolated to 1e-15 (integrals 64/15, 8/5, 32/35 positive).
    let root2 = write(
        &dir,
        "root2.toml",
        &one_piece("root2", "2", &["8", "-8", "-2", "4", "-1"]),
    );
    let v = json(&[
        "kernel",
        "--kernel-file",
        root2.to_str().unwrap(),
        "--dim",
        "2",
        "--format",
        "json",
    ]);
    let lo = v["negative_on"][0][0].as_f64().unwrap();
    assert!((lo - 2f64.sqrt()).abs() <= 4e-15, "{lo}");
    assert_eq!(v["negative_on"][0][1].as_f64(), Some(2.0));
    // The cubic spline is non-negative; the text says so.
    let out = sphstab(&[
        "kernel",
        "--kernel-file",
        example("cubic.toml").to_str().unwrap(),
        "--dim",
        "1",
    ]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("sign: f >= 0 on [0, 2]"));
    let out = sphstab(&[
        "kernel",
        "--kernel-file",
        lobe.to_str().unwrap(),
        "--dim",
        "1",
    ]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("f < 0 on (3/2, 2)"));
}

#[test]
fn every_invalid_file_is_one_line_naming_the_file_and_the_line_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(example("cubic.toml")).unwrap();
    // Line numbers of cubic.toml: name 5, support 6, piece 1 at 8..11, piece 2 at 13..16.
    let line = |needle: &str| good.lines().position(|l| l == needle).unwrap() + 1;
    assert_eq!(
        (line("name = \"my-cubic\""), line("support = \"2\"")),
        (5, 6)
    );
    let sub = |from: &str, to: &str| {
        assert!(good.contains(from), "{from}");
        good.replacen(from, to, 1)
    };
    let seventeen = format!("coefficients = [{}]", vec!["\"0\""; 17].join(", "));
    let cases: Vec<(&str, String, usize, &str)> = vec![
        // Not compact: a gap, a start past 0, an end short of the support, f(2) ≠ 0.
        (
            "gap",
            sub("from = \"1\"", "from = \"3/2\""),
            14,
            "contiguous",
        ),
        (
            "start",
            sub("from = \"0\"", "from = \"1/2\""),
            9,
            "starts at 0",
        ),
        (
            "short",
            sub("to = \"2\"", "to = \"3/2\""),
            15,
            "end at the support",
        ),
        ("jump", sub("\"-1/4\"]", "\"-1/5\"]"), 16, "not compact"),
        (
            "support",
            sub("support = \"2\"", "support = \"-2\""),
            6,
            "out of range",
        ),
        // Empty pieces.
        ("empty", sub("to = \"1\"", "to = \"0\""), 10, "empty piece"),
        (
            "nocoeffs",
            sub(
                "coefficients = [\"1\", \"0\", \"-3/2\", \"3/4\"]",
                "coefficients = []",
            ),
            11,
            "empty",
        ),
        // A rational that does not parse.
        (
            "rational",
            sub("\"-3/2\"", "\"-3/0\""),
            11,
            "not a rational",
        ),
        // Unknown keys, at the top and in a piece.
        (
            "unknown",
            sub("to = \"1\"", "to = \"1\"\ncolour = \"red\""),
            11,
            "unknown field `colour`",
        ),
        (
            "unknown_top",
            sub("support = \"2\"", "support = \"2\"\nsmooth = true"),
            7,
            "unknown field `smooth`",
        ),
        // A built-in kernel's name.
        (
            "clash",
            sub("name = \"my-cubic\"", "name = \"cubic-spline\""),
            5,
            "built-in",
        ),
        // Too many coefficients for the f64 path (16).
        (
            "many",
            sub(
                "coefficients = [\"1\", \"0\", \"-3/2\", \"3/4\"]",
                &seventeen,
            ),
            11,
            "more than the f64 path's limit 16",
        ),
        // ∫ f q² dq = 0 in 3D for (2 − q)²(1 − q) = 4 − 8q + 5q² − q³ (by hand: 32/3 − 32 + 32 −
        // 32/3), though 4/3 and 4/15 in 1D and 2D.
        (
            "integral",
            one_piece("zero3d", "2", &["4", "-8", "5", "-1"]),
            4,
            "in 3D is not positive",
        ),
        // A syntax error.
        ("syntax", sub("to = \"1\"", "to = \"1"), 10, ""),
    ];
    for (stem, text, expected_line, needle) in cases {
        let file = write(&dir, &format!("{stem}.toml"), &text);
        let file = file.to_str().unwrap();
        let out = sphstab(&["kernel", "--kernel-file", file, "--dim", "2"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stem}: {err}");
        assert_eq!(err.lines().count(), 1, "{stem}: {err}");
        assert!(
            err.contains(&format!("{file}:{expected_line}: ")) && err.contains(needle),
            "{stem}: expected {file}:{expected_line} and '{needle}' in: {err}"
        );
        // The library says the same.
        let e = file::parse(&text, file).unwrap_err();
        assert_eq!(
            (e.file.as_str(), e.line),
            (file, expected_line),
            "{stem}: {e}"
        );
    }
    // A different kernel under a registered name.
    let other = write(
        &dir,
        "other.toml",
        &one_piece("my-cubic", "1", &["1", "-2", "1"]),
    );
    let out = sphstab(&[
        "map",
        "--kernel-file",
        example("cubic.toml").to_str().unwrap(),
        "--kernel-file",
        other.to_str().unwrap(),
        "--lattice",
        "chain",
        "--spacing",
        "1:1:1",
        "--stress",
        "0:0:1",
        "--k-samples",
        "4",
        "--out",
        dir.path().join("m.csv").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("other.toml:1: ") && err.contains("different kernel"),
        "{err}"
    );
    // --kernel and --kernel-file together.
    let out = sphstab(&[
        "dispersion",
        "--kernel",
        "cubic-spline",
        "--kernel-file",
        example("cubic.toml").to_str().unwrap(),
        "--spacing",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn every_command_takes_the_file_and_its_name_works_in_kernel_lists() {
    let cubic = example("cubic.toml");
    let cubic = cubic.to_str().unwrap();
    // onset, dispersion, timestep: the same numbers as the built-in's.
    let f = json(&["onset", "--kernel-file", cubic, "--format", "json"]);
    let b = json(&["onset", "--kernel", "cubic-spline", "--format", "json"]);
    assert_eq!(f["tension_exact"], b["tension_exact"]);
    assert_eq!(f["kernel"], "my-cubic");
    let args = [
        "--lattice",
        "square",
        "--spacing",
        "0.8",
        "--stress",
        "0.1",
        "--k",
        "1,2",
        "--format",
        "json",
    ];
    let f = json(&[&["dispersion", "--kernel-file", cubic][..], &args].concat());
    let b = json(&[&["dispersion", "--kernel", "cubic-spline"][..], &args].concat());
    assert_eq!(f["omega2"], b["omega2"]);
    let args = ["--spacing", "0.9", "--format", "json"];
    let f = json(&[&["timestep", "--kernel-file", cubic][..], &args].concat());
    let b = json(&[&["timestep", "--kernel", "cubic-spline"][..], &args].concat());
    assert_eq!(f["max_courant"], b["max_courant"]);
    // map: the file's name in the --kernel list, the rows those of the built-in.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("map.csv");
    let out = sphstab(&[
        "map",
        "--kernel-file",
        cubic,
        "--kernel",
        "cubic-spline,my-cubic",
        "--lattice",
        "chain",
        "--spacing",
        "0.6:1.4:3",
        "--stress",
        "-0.1:0.1:3",
        "--k-samples",
        "8",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = |k: &str| -> Vec<String> {
        text.lines()
            .filter_map(|l| l.strip_prefix(&format!("{k},")).map(str::to_string))
            .collect()
    };
    assert_eq!(rows("my-cubic").len(), 9);
    assert_eq!(rows("my-cubic"), rows("cubic-spline"));
    // modes of a lattice block.
    let v = json(&[
        "modes",
        "--from-lattice",
        "chain",
        "--kernel-file",
        cubic,
        "--spacing",
        "1",
        "--stress",
        "0.1",
        "--cells",
        "8",
        "--format",
        "json",
    ]);
    let rate = v["modes"][0]["growth_rate"].as_f64().unwrap();
    // The chain at q = 1 in tension 0.1: γ = √0.8 (analysis/scenes/chain_tension.toml).
    assert!((rate - 0.8f64.sqrt()).abs() <= 1e-12, "{rate}");
    // choose: the file's rows equal the built-in's but for the kernel's name.
    let rows = json(&[
        "choose",
        "--kernel-file",
        cubic,
        "--kernels",
        "cubic-spline",
        "--schemes",
        "sph",
        "--h-over-dx",
        "1,1.5",
        "--format",
        "json",
    ]);
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4, "{rows:?}");
    for (b, f) in rows[..2].iter().zip(&rows[2..]) {
        assert_eq!(
            (b["kernel"].as_str(), f["kernel"].as_str()),
            (Some("cubic-spline"), Some("my-cubic"))
        );
        for key in [
            "h_over_dx",
            "stable_tension",
            "stable_compression",
            "max_courant",
        ] {
            assert_eq!(b[key], f[key], "{key}");
        }
    }
}

#[test]
fn a_scene_with_kernel_file_runs_in_the_solver() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("kernels")).unwrap();
    std::fs::copy(example("cubic.toml"), dir.path().join("kernels/cubic.toml")).unwrap();
    let scene = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis/scenes/chain_tension.toml"),
    )
    .unwrap()
    .replacen(
        "kernel = \"cubic-spline\"",
        "kernel_file = \"kernels/cubic.toml\"",
        1,
    )
    .replacen("end = 12.0", "end = 4.0", 1);
    let path = write(&dir, "scene.toml", &scene);
    let out_dir = dir.path().join("run");
    let out = sphstab(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["kernel"], "my-cubic");
    // γ = √0.8 ≈ 0.8944 predicted; the fit of the leapfrog run is within 1e-3 (confirm's
    // relative error for this case is ~1e-4).
    let g = summary["measured_growth_rate"].as_f64().unwrap();
    assert!((g / 0.8f64.sqrt() - 1.0).abs() < 1e-3, "{g}");
    // A kernel file that is not there: the scene's line and the file's, exit code 2.
    let bad = write(
        &dir,
        "bad.toml",
        &scene.replace("kernels/cubic.toml", "kernels/none.toml"),
    );
    let out = sphstab(&[
        "simulate",
        bad.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.toml:4: kernel_file: ") && err.contains("none.toml"),
        "{err}"
    );
}
