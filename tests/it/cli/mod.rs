//! The `sphstab` binary: reports, their JSON contracts, and its behaviour on bad input.
//! This file: bad input, `--help`, a closed pipe; `reports`: each report's contract;
//! `modes`: the modes of configurations through the binary.

mod modes;
mod reports;

use crate::common;

use std::process::Output;

use common::binary::sphstab;

pub(super) fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

pub(super) fn json(args: &[&str]) -> serde_json::Value {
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
pub(super) fn close(a: f64, b: f64) -> bool {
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
