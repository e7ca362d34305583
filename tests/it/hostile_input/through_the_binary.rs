//! Through the binary..

use super::*;

/// A fresh, empty directory for one case.
fn scratch(name: &str) -> PathBuf {
    fresh("hostile_input", name)
}

/// Exit code 2, nothing on stdout, one stderr line holding every fragment, no panic.
fn assert_refused(o: &Output, what: &str, fragments: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: exit code; stderr: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{what}: expected one line, got {err:?}");
    for f in fragments {
        assert!(lines[0].contains(f), "{what}: {err:?} lacks {f:?}");
    }
    assert!(!err.contains("panicked"), "{what}: {err}");
    assert!(o.stdout.is_empty(), "{what} printed to stdout");
}

/// The files in `dir` but lock files (`map --shard` leaves its empty `.NAME.lock`).
fn entries(dir: &Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |d| {
        d.filter(|e| {
            e.as_ref().map_or(true, |e| {
                !e.file_name().to_string_lossy().ends_with(".lock")
            })
        })
        .count()
    })
}

#[test]
fn hostile_flags_are_refused_naming_the_flag_and_range_without_output() {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/analysis/scenes/chain_tension.toml"
    );
    let rings = concat!(env!("CARGO_MANIFEST_DIR"), "/analysis/scenes/rings.toml");
    let disp = ["dispersion", "--kernel", "cubic-spline"];
    let map = [
        "map",
        "--kernel",
        "cubic-spline",
        "--stress",
        "0:0:1",
        "--k-samples",
        "4",
    ];
    let confirm = ["confirm", "--kernel", "cubic-spline", "--spacing", "1"];
    let lattice = [
        "modes",
        "--from-lattice",
        "chain",
        "--kernel",
        "cubic-spline",
    ];
    // (arguments; map and modes get `--out DIR/...` appended; fragments the one line must
    // hold: the flag and the accepted range or the flag it clashes with)
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        // A spacing whose neighbour shell would not fit in memory (3D), or never end (1e-308).
        (
            [
                &disp[..],
                &["--lattice", "fcc", "--spacing", "1e-3", "--k", "1,1,1"],
            ]
            .concat(),
            vec!["--spacing 0.001", "--spacing >= 0.0695"],
        ),
        (
            [&disp[..], &["--spacing", "1e-308", "--k", "1"]].concat(),
            vec!["--spacing 1e-308", "--spacing >= 0.0000401"],
        ),
        (
            [&disp[..], &["--spacing", "1001", "--k", "1"]].concat(),
            vec!["--spacing", "> 0 and <= 1000"],
        ),
        (
            [
                &disp[..],
                &["--spacing", "1", "--stress", "1e3", "--k", "1"],
            ]
            .concat(),
            vec!["--stress", "[-100, 100]"],
        ),
        (
            [&disp[..], &["--spacing", "1", "--k", "1e308"]].concat(),
            vec!["--k", "[-1000, 1000]"],
        ),
        (
            [&disp[..], &["--spacing", "1", "--k", "1", "--dt", "1e308"]].concat(),
            vec!["--dt", "> 0 and <= 1e6"],
        ),
        (
            [
                &disp[..],
                &["--spacing", "1", "--k", "1", "--artificial-stress", "1e308"],
            ]
            .concat(),
            vec!["--artificial-stress", "[0, 10]"],
        ),
        (
            [
                &disp[..],
                &["--spacing", "1", "--k", "1", "--potential", "gravity"],
            ]
            .concat(),
            vec!["--kernel", "--potential"],
        ),
        (
            vec![
                "dispersion",
                "--potential",
                "lennard-jones",
                "--spacing",
                "1",
                "--k",
                "1",
                "--stress",
                "0.1",
            ],
            vec!["--potential", "--stress"],
        ),
        (
            [&disp[..], &["--spacing", "1", "--symbolic", "--k", "1"]].concat(),
            vec!["--symbolic", "--k"],
        ),
        // k-sample sets and cells that would not fit in memory.
        (
            [
                &map[..5],
                &[
                    "--k-samples",
                    "4096",
                    "--lattice",
                    "sc",
                    "--spacing",
                    "1:1:1",
                ],
            ]
            .concat(),
            vec!["--k-samples 4096", "--k-samples <= 160"],
        ),
        (
            vec![
                "map",
                "--kernel",
                "cubic-spline,wendland-c2,cubic-spline",
                "--lattice",
                "chain",
                "--spacing",
                "1:1:1",
                "--stress",
                "0:0:1",
                "--k-samples",
                "4",
            ],
            vec!["--kernel", "cubic-spline twice"],
        ),
        (
            [&map[..], &["--lattice", "square", "--spacing", "1e-4:1:3"]].concat(),
            vec!["--spacing 0.0001", "--spacing >= "],
        ),
        (
            [
                &map[..3],
                &[
                    "--stress",
                    "-1e3:0:3",
                    "--k-samples",
                    "4",
                    "--lattice",
                    "chain",
                ],
                &["--spacing", "1:1:1"],
            ]
            .concat(),
            vec!["--stress", "[-100, 100]"],
        ),
        (
            vec![
                "onset",
                "--kernel",
                "quintic-spline",
                "--spacing",
                "1e-9:1:3",
            ],
            vec!["--spacing 1e-9:1:N", "A >= 0.1875"],
        ),
        (
            vec![
                "onset",
                "--potential",
                "lennard-jones",
                "--spacing",
                "0.5:1:3",
            ],
            vec!["--potential", "--spacing"],
        ),
        (
            [&confirm[..], &["--lattice", "sc", "--cells", "4096"]].concat(),
            vec!["--cells 4096", "--cells <= 125"],
        ),
        (
            [&confirm[..], &["--sweep-stress", "0:0.1:5000"]].concat(),
            vec!["--sweep-stress", "1..=1000"],
        ),
        (
            [
                &confirm[..],
                &["--stress", "0.2", "--sweep-stress", "0:0.1:3"],
            ]
            .concat(),
            vec!["--stress", "--sweep-stress"],
        ),
        (
            [&confirm[..], &["--mode", "1,2"]].concat(),
            vec!["--mode 1,2", "needs 1"],
        ),
        (
            [&confirm[..], &["--dt", "nan"]].concat(),
            vec!["--dt", "> 0 and <= 1e6"],
        ),
        (
            vec![
                "modes",
                "--from-lattice",
                "sc",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--cells",
                "4096",
            ],
            vec!["--cells 4096", "--cells <= 25", "sparse path's limit"],
        ),
        (
            vec![
                "modes",
                "--from-lattice",
                "sc",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--cells",
                "20",
                "--top",
                "60",
            ],
            vec!["--cells 20", "--cells <= 15", "dense limit"],
        ),
        (
            [&lattice[..], &["--spacing", "1e-6", "--cells", "4096"]].concat(),
            vec!["--spacing", "--spacing >= "],
        ),
        (
            [&lattice[..], &["--spacing", "1", "--h", "1"]].concat(),
            vec!["--from-lattice", "--h"],
        ),
        (
            vec!["modes", scene, "--kernel", "gaussian"],
            vec!["--kernel"],
        ),
        (vec!["modes", scene, "--cells", "9"], vec!["--cells"]),
        (
            vec!["modes", "x.csv", "--sound-speed", "inf"],
            vec!["--sound-speed", "> 0 and <= 1e6"],
        ),
        (
            vec!["modes", "x.csv", "--h", "1e10"],
            vec!["--h", "> 0 and <= 1e9"],
        ),
        // The dense limit (for more modes than the sparse path computes) is checked before
        // the 17 592 particles are built.
        (
            vec!["modes", rings, "--top", "60"],
            vec!["17592 particles", "dense limit 12000", "--top 1..=50"],
        ),
        (
            vec!["momentum", "--jitter", "nan"],
            vec!["--jitter", "[0, 0.5)"],
        ),
        (
            vec!["bench", "eigen", "--sizes", "500,1"],
            vec!["--sizes", "2..=8000"],
        ),
        (
            vec!["bench", "solver", "--numpy"],
            vec!["--numpy", "bench map"],
        ),
    ];
    for (n, (args, fragments)) in cases.iter().enumerate() {
        let dir = scratch(&format!("flag_{n}"));
        let mut args = args.clone();
        let out = match args[0] {
            "map" => Some(dir.join("map.csv")),
            "modes" => Some(dir.join("figures")),
            _ => None,
        };
        if let Some(o) = &out {
            args.extend(["--out", o.to_str().unwrap()]);
        }
        let o = sphstab(&args);
        assert_refused(&o, &format!("case {n} {args:?}"), fragments);
        assert_eq!(entries(&dir), 0, "case {n} {args:?} wrote output");
    }
}

/// A valid chain scene; the cases replace one line of it (line numbers as in the text).
const CHAIN: &str = CHAIN_SCENE;

/// A valid body scene (a 2D fluid disc); the cases replace one line of it.
const DISC: &str = r#"kernel = "cubic-spline"

[lattice]
name = "square"
dx = 0.1
h_over_dx = 1.3

[[body]]
shape = "disc"
centre = [0.0, 0.0]
radius = 1.0

[[body]]
shape = "box"
lo = [2.0, 0.0]
hi = [3.0, 1.0]

[time]
cfl = 0.3
end = 0.1
"#;

fn edit(template: &str, line: &str, with: &str) -> String {
    assert!(template.contains(line), "{line} not in the template");
    template.replacen(line, with, 1)
}

/// Writes each case (file text as bytes, expected line, fragments) to its own file, runs
/// `sphstab simulate FILE --out DIR`: exit 2, one line starting `FILE:LINE: ` and holding the
/// fragments (the key), and DIR not created.
fn assert_scenes_refused(cases: &[(Vec<u8>, usize, Vec<&str>)]) {
    for (n, (text, line, fragments)) in cases.iter().enumerate() {
        let dir = scratch(&format!("scene_{n}"));
        let path = dir.join("scene.toml");
        std::fs::write(&path, text).unwrap();
        let out = dir.join("out");
        let o = sphstab(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let at = format!("{}:{line}: ", path.display());
        let mut all = fragments.clone();
        all.push(&at);
        assert_refused(&o, &format!("scene case {n}"), &all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.starts_with(&format!("error: {at}")), "case {n}: {err}");
        assert!(!out.exists(), "scene case {n}: output written");
    }
}

#[test]
fn hostile_scene_values_are_refused_naming_file_line_and_key_without_output() {
    let c = |line: &str, with: &str| edit(CHAIN, line, with).into_bytes();
    let d = |line: &str, with: &str| edit(DISC, line, with).into_bytes();
    let many_bodies: String = (0..1001)
        .map(|i| format!("\n[[body]]\nshape = \"box\"\nlo = [{i}.0, 0.0]\nhi = [{i}.5, 0.5]\n"))
        .collect();
    let cases: Vec<(Vec<u8>, usize, Vec<&str>)> = vec![
        // Non-finite and overflowing numbers.
        (c("end = 2.0", "end = nan"), 18, vec!["time.end = NaN"]),
        (c("end = 2.0", "end = inf"), 18, vec!["time.end = inf"]),
        (
            c("dt = 0.02", "dt = 3.0"),
            17,
            vec!["time.dt = 3 is out of range", "<= time.end = 2"],
        ),
        (
            c("spacing = 1.0", "spacing = -inf"),
            6,
            vec!["lattice.spacing = -inf"],
        ),
        (
            c("dt = 0.02", "dt = 1e400"),
            17,
            vec!["time.dt: floating-point number overflowed"],
        ),
        (
            c("amplitude = 1e-7", "amplitude = -1e400"),
            13,
            vec!["initial.amplitude: floating-point number overflowed"],
        ),
        (
            c("amplitude = 1e-7", "amplitude = inf"),
            13,
            vec!["initial.amplitude = inf"],
        ),
        (
            c("mode = [3.141592653589793]", "mode = [nan]"),
            12,
            vec!["initial.mode"],
        ),
        (
            c("mode = [3.141592653589793]", "mode = [1e300]"),
            12,
            vec!["initial.mode = [1e300]", "[-1e3, 1e3]"],
        ),
        // Integers past i64, and huge but representable counts.
        (
            c("cells = [16]", "cells = [99999999999999999999]"),
            5,
            vec!["lattice.cells: invalid type: integer"],
        ),
        (
            c(
                "diagnostics_every = 5",
                "diagnostics_every = 9223372036854775808",
            ),
            21,
            vec!["output.diagnostics_every: invalid value: integer `9223372036854775808`"],
        ),
        (
            c(
                "snapshot_every = 50",
                "snapshot_every = 9223372036854775807",
            ),
            22,
            vec!["output.snapshot_every = 9223372036854775807", "0..=1e8"],
        ),
        (
            c("[initial]", "[initial]\nseed = -1"),
            12,
            vec!["initial.seed: invalid value: integer `-1`"],
        ),
        // Wrong types and unknown keys inside tables.
        (
            c("end = 2.0", "end = \"2\""),
            18,
            vec!["time.end: invalid type: string"],
        ),
        (
            c("cells = [16]", "cells = [16.0]"),
            5,
            vec!["lattice.cells: invalid type: floating point"],
        ),
        (
            c("end = 2.0", "end = 2.0\nfoo = 1"),
            19,
            vec!["time: unknown field `foo`"],
        ),
        // Empty files, comments only, duplicate keys and tables.
        (
            b"# a comment\n\n   \n# another\n".to_vec(),
            1,
            vec!["missing field `kernel`", "no keys"],
        ),
        (b"\n\n\t\n".to_vec(), 1, vec!["no keys"]),
        (
            c("dt = 0.02", "dt = 0.02\ndt = 0.03"),
            18,
            vec!["time.dt: duplicate key"],
        ),
        (
            format!("{CHAIN}\n[time]\ndt = 0.1\nend = 1.0\n").into_bytes(),
            24,
            vec!["time: duplicate key"],
        ),
        // Strings that would break the line: escaped in the message.
        (
            c("kernel = \"cubic-spline\"", "kernel = \"a\\nb\\u2028c\""),
            1,
            vec!["kernel: unknown kernel 'a\\nb\\u{2028}c'"],
        ),
        // Non-UTF-8 on line 4, inside the value of lattice.name.
        (
            c("name = \"chain\"", "name = \"ch\u{1}ain\"")
                .into_iter()
                .map(|b| if b == 1 { 0xff } else { b })
                .collect(),
            4,
            vec!["lattice.name: not UTF-8 text (invalid byte 0xff at column 11)"],
        ),
        // Keys that mean nothing without another.
        (
            c("mode = [3.141592653589793]\n", ""),
            13,
            vec!["initial.grow: only with initial.mode"],
        ),
        (
            c("[initial]", "[initial]\nseed = 3"),
            12,
            vec!["initial.seed: only with initial.jitter > 0"],
        ),
        // Bodies: a huge extent, too many bodies, a too small dx, a block's initial.velocity,
        // too many neighbours, and a CFL run of too many steps.
        (
            d("radius = 1.0", "radius = 1e9"),
            8,
            vec!["body[0]: the bodies up to and including this one span more than 8000000"],
        ),
        (
            // DISC's 2 bodies, then one every 5 lines from line 22: body[1000] is the added
            // body 998, whose header is on line 22 + 5 · 998.
            format!("{DISC}{many_bodies}").into_bytes(),
            5012,
            vec!["body: 1003 [[body]] tables, more than the limit 1000"],
        ),
        (
            d("dx = 0.1", "dx = 1e-12"),
            5,
            vec!["lattice.dx = 1e-12 is out of range"],
        ),
        (
            d("[time]", "[initial]\nvelocity = [1.0, 0.0]\n\n[time]"),
            19,
            vec!["initial.velocity: bodies take their own velocity"],
        ),
        (
            d("h_over_dx = 1.3", "h_over_dx = 1000.0"),
            6,
            vec![
                "lattice.h_over_dx",
                "more than the limit 1e5",
                "h_over_dx <= 89.",
            ],
        ),
        (
            d("end = 0.1", "end = 1e12"),
            20,
            vec![
                "time.end = 1000000000000 with time.cfl = 0.3 takes at least",
                "more than 1e8",
            ],
        ),
        (
            d(
                "radius = 1.0",
                "radius = 2.0\n\n[[body]]\nshape = \"box\"\nlo = [5.0, 5.0]\nhi = [5.0, 9.0]",
            ),
            13,
            vec!["body[1].hi: must exceed lo"],
        ),
    ];
    assert_scenes_refused(&cases);
}

#[test]
fn a_scene_file_that_is_too_large_or_a_device_is_refused_without_reading_it_all() {
    let dir = scratch("large");
    let path = dir.join("large.toml");
    // A valid scene padded with comments past the 1 MiB limit.
    let padding = "# padding\n".repeat(110_000);
    std::fs::write(&path, format!("{CHAIN}{padding}")).unwrap();
    for (file, name) in [
        (path.to_str().unwrap(), "large.toml"),
        ("/dev/zero", "/dev/zero"),
    ] {
        let out = dir.join("out");
        let o = sphstab(&["simulate", file, "--out", out.to_str().unwrap()]);
        assert_refused(
            &o,
            name,
            &[&format!("{name}:0: "), "larger than 1048576 bytes"],
        );
        assert!(!out.exists());
    }
}

#[test]
fn the_disc_template_is_valid_so_its_cases_test_one_key_each() {
    let s = Scene::parse(DISC, "disc.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(s.particle_count() > 300);
    let s = Scene::parse(CHAIN, "chain.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.particle_count(), 16);
}

#[test]
fn merging_a_map_too_large_for_one_figure_is_refused_before_writing() {
    let dir = scratch("merge");
    let part = dir.join("part_1.csv");
    // 10^8 rows in 10^5 shards of 1000 (a map only sharding makes possible): shard 1 is quick.
    let o = sphstab(&[
        "map",
        "--kernel",
        "cubic-spline",
        "--lattice",
        "chain",
        "--spacing",
        "1:2:100000",
        "--stress",
        "0:0.1:1000",
        "--k-samples",
        "1",
        "--shard",
        "1/100000",
        "--out",
        part.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("merged.csv");
    let o = sphstab(&[
        "merge",
        part.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--plot",
        dir.join("merged.png").to_str().unwrap(),
    ]);
    assert_refused(
        &o,
        "merge --plot",
        &["--plot", "100000000 rows", "50000000"],
    );
    assert_eq!(entries(&dir), 1, "only the part is there");
}

/// `--coarse` checks the coarsened scene again: a body that holds no particle at twice the
/// spacing, and a fixed step that doubles past `time.end`, are refused in one line (exit 2)
/// with nothing written; the same scenes run without `--coarse` are valid.
#[test]
fn coarse_runs_are_validated_after_coarsening() {
    let dir = scratch("coarse");
    // A disc of radius 0.11 alone: sites every 0.1 from its lower corner put (−0.01, −0.01)
    // inside it; every 0.2 they fall at ±0.09, ±0.11 from the centre, all outside.
    let tiny = edit(
        &edit(DISC, "radius = 1.0", "radius = 0.11"),
        "[[body]]\nshape = \"box\"\nlo = [2.0, 0.0]\nhi = [3.0, 1.0]\n",
        "",
    );
    let long_step = edit(CHAIN, "end = 2.0", "end = 0.03");
    for (name, text, fragment) in [
        ("tiny.toml", tiny, "no particles at twice the spacing"),
        (
            "step.toml",
            long_step,
            "time.dt = 0.04 exceeds time.end = 0.03",
        ),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, &text).unwrap();
        assert!(Scene::parse(&text, name).is_ok_and(|s| s.particle_count() > 0));
        let out = dir.join(format!("{name}.out"));
        let o = sphstab(&[
            "simulate",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--coarse",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(
            err.contains("--coarse") && err.contains(fragment),
            "{name}: {err}"
        );
        assert!(!out.exists(), "{name}: output written");
    }
}
