//! Hostile input: the scene parser and validator never panic on any text (a proptest fuzz
//! target over arbitrary strings, arbitrary bytes and mutated example scenes), every refusal is
//! one line `FILE:LINE: key: message`, and the CLI refuses out-of-range, non-finite, oversized
//! and inconsistent flags and scene keys with exit code 2, one stderr line naming the flag or
//! `FILE:LINE:` and key, and no output written.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::binary::{CHAIN_SCENE, fresh, sphstab};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use sphstab::cli::args;
use sphstab::lattice::LatticeName;
use sphstab::scene::Scene;

mod through_the_binary;

// ---------------------------------------------------------------------------------------------
// The fuzz target.

/// Scenes whose particle count is at most this are also started (particles built, neighbour
/// lists and the first accelerations computed), so the fuzz reaches `Scene::start` while it
/// stays fast: the mutated rings (17 592 particles, some 40 ms to start here) are only
/// parsed and counted.
const START_LIMIT: usize = 5000;

/// The file name the fuzzed texts are parsed as.
const FILE: &str = "fuzz.toml";

/// The example scenes the mutations start from.
const EXAMPLES: [&str; 5] = [
    include_str!("../../../analysis/scenes/chain_tension.toml"),
    include_str!("../../../analysis/scenes/chain_tension_mls.toml"),
    include_str!("../../../analysis/scenes/rings.toml"),
    include_str!("../../../analysis/scenes/rings_plain.toml"),
    include_str!("../../../analysis/scenes/square_compression.toml"),
];

/// Texts that parsed as a scene, and scenes that were started (over every fuzz test).
static VALID: AtomicUsize = AtomicUsize::new(0);
static STARTED: AtomicUsize = AtomicUsize::new(0);

/// Runs the parser and, on a scene, the validators before a simulation; checks that a refusal
/// is one line `FILE:LINE: ...` with LINE at most the number of lines of the text (the
/// `'\n'`s plus one; 0 names the whole file).
fn check_text(text: &str) -> Result<(), TestCaseError> {
    match Scene::parse(text, FILE) {
        Ok(scene) => {
            VALID.fetch_add(1, Ordering::Relaxed);
            let n = scene.particle_count();
            prop_assert!(n >= 1, "a valid scene has particles");
            if n <= START_LIMIT {
                STARTED.fetch_add(1, Ordering::Relaxed);
                if let Err(e) = scene.start() {
                    let shown = e.to_string();
                    prop_assert!(!shown.contains(['\n', '\r']), "{shown:?}");
                }
            }
        }
        Err(e) => {
            let shown = e.to_string();
            prop_assert!(!shown.contains(['\n', '\r']), "not one line: {shown:?}");
            let rest = shown
                .strip_prefix(&format!("{FILE}:"))
                .ok_or_else(|| TestCaseError::fail(format!("no file name: {shown:?}")))?;
            let (line, message) = rest
                .split_once(": ")
                .ok_or_else(|| TestCaseError::fail(format!("no ':line: ': {shown:?}")))?;
            let line: usize = line
                .parse()
                .map_err(|_| TestCaseError::fail(format!("line is not a number: {shown:?}")))?;
            let lines = text.split('\n').count();
            prop_assert!(line <= lines, "line {line} of {lines}: {shown:?}");
            prop_assert!(!message.trim().is_empty(), "{shown:?}");
            prop_assert_eq!(line, e.line);
        }
    }
    Ok(())
}

/// Tokens the mutations insert: TOML syntax, special and overflowing numbers, headers and
/// keys of the scene format, and characters that break lines or encodings.
const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "\"",
    "'",
    "\"\"\"",
    "{",
    "}",
    ",",
    "#",
    "\n",
    "\r\n",
    "\t",
    "\u{0}",
    "\u{2028}",
    // Escapes inside TOML strings: a value that decodes to a line break or a quote.
    "\\n",
    "\\r",
    "\\u2028",
    "\\\"",
    "é",
    "nan",
    "-nan",
    "+inf",
    "-inf",
    "1e400",
    "-1e400",
    "99999999999999999999",
    "-9223372036854775809",
    "0x7fffffffffffffff",
    "1_000",
    "true",
    "1979-05-27T07:32:00Z",
    "[[body]]\n",
    "[lattice]\n",
    "[time]\n",
    "[initial]\n",
    "[effects]\n",
    "[output]\n",
    "[boundary]\nperiodic = [false, true]\n",
    "x = 1\n",
    "kernel = \"gaussian\"\n",
    "shape = \"ring\"\n",
    "shape = \"box\"\nlo = [0.0, 0.0]\nhi = [1.0, 1.0]\n",
    "cells = [",
    "cells = [100000, 100000]\n",
    "dt = 0.0\n",
    "cfl = 1e-300\n",
    "h_over_dx = 1000.0\n",
    "dx = 1e-9\n",
    "jitter = 0.49\nseed = 3\n",
    "mode = [1.0, 2.0, 3.0]\n",
    "grow = true\n",
    "viscosity = { alpha = 1.0, beta = nan }\n",
    "artificial_stress = { epsilon = 0.3, n = 99 }\n",
    "body_force = [0.0, -inf]\n",
    "diagnostics_every = 0\n",
];

/// Replacements for a number: special values, boundaries, overflows and their integers.
const NUMBERS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "0",
    "0.0",
    "-0.0",
    "-1",
    "1e400",
    "-1e400",
    "1e-320",
    "1e308",
    "-1e308",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775808",
    "2000001",
    "1e8",
    "0.5",
    "1000",
];

/// Replacements for the text of a string value: escapes that decode to line breaks, control
/// characters and quotes, near-miss names, and long or empty names.
const STRINGS: &[&str] = &[
    "a\\nb",
    "\\r\\n",
    "\\u2028",
    "\\u0000",
    "\\u001b[31m",
    "\\\"",
    "cubic-spline\\n",
    "",
    " chain",
    "Square",
    "ringé",
    "fluid\\tsolid",
    "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx",
];

/// One edit of a scene's bytes (positions are taken modulo the current length).
#[derive(Clone, Debug)]
enum Mutation {
    /// Deletes up to `len` bytes from `at` (may cut a character: the text is decoded lossily).
    Delete { at: usize, len: usize },
    /// Inserts a token at `at`.
    Insert { at: usize, token: &'static str },
    /// Swaps two lines.
    SwapLines(usize, usize),
    /// Repeats a line after itself (duplicate keys and tables).
    DuplicateLine(usize),
    /// Replaces the `which`-th number of the text.
    Number { which: usize, with: String },
    /// Replaces the text of the `which`-th string value (between double quotes on one line).
    Text { which: usize, with: &'static str },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    // Random f64 bit patterns give NaNs with payloads, subnormals and huge values; Debug
    // prints them as TOML accepts them (or as "NaN"/"inf", which TOML refuses or reads).
    let number = prop_oneof![
        3 => proptest::sample::select(NUMBERS).prop_map(str::to_string),
        1 => any::<u64>().prop_map(|b| format!("{:?}", f64::from_bits(b))),
        1 => any::<i64>().prop_map(|i| i.to_string()),
        1 => (-1e6f64..1e6).prop_map(|x| format!("{x:?}")),
    ];
    prop_oneof![
        1 => (any::<usize>(), 1usize..40).prop_map(|(at, len)| Mutation::Delete { at, len }),
        1 => (any::<usize>(), proptest::sample::select(TOKENS))
            .prop_map(|(at, token)| Mutation::Insert { at, token }),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        2 => (any::<usize>(), number).prop_map(|(which, with)| Mutation::Number { which, with }),
        1 => (any::<usize>(), proptest::sample::select(STRINGS))
            .prop_map(|(which, with)| Mutation::Text { which, with }),
    ]
}

/// Byte ranges of the numbers in a text: a digit (or a sign before one) not inside a word,
/// with the digits, `.`, `e`, `E`, `_`, `+`, `-` after it.
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = text[i].is_ascii_digit()
            || (matches!(text[i], b'-' | b'+') && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        let in_word = i > 0 && (text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_');
        if starts && !in_word {
            let mut j = i + 1;
            while j < text.len() && (text[j].is_ascii_digit() || b".eE_+-".contains(&text[j])) {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of the insides of the double-quoted strings of a text (a quote, the bytes up to
/// the next quote on the same line).
fn strings(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut open = None;
    for (i, &b) in text.iter().enumerate() {
        match (b, open) {
            (b'"', None) => open = Some(i + 1),
            (b'"', Some(a)) => {
                out.push((a, i));
                open = None;
            }
            (b'\n', _) => open = None,
            _ => {}
        }
    }
    out
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for m in mutations {
        match m {
            Mutation::Delete { at, len } => {
                if !bytes.is_empty() {
                    let a = at % bytes.len();
                    let b = (a + len).min(bytes.len());
                    bytes.drain(a..b);
                }
            }
            Mutation::Insert { at, token } => {
                let a = at % (bytes.len() + 1);
                bytes.splice(a..a, token.bytes());
            }
            Mutation::SwapLines(a, b) => {
                let mut lines: Vec<&[u8]> = bytes.split(|&c| c == b'\n').collect();
                let (a, b) = (a % lines.len(), b % lines.len());
                lines.swap(a, b);
                bytes = lines.join(&b'\n');
            }
            Mutation::DuplicateLine(a) => {
                let mut lines: Vec<&[u8]> = bytes.split(|&c| c == b'\n').collect();
                let a = a % lines.len();
                lines.insert(a, lines[a]);
                bytes = lines.join(&b'\n');
            }
            Mutation::Number { which, with } => {
                let found = numbers(&bytes);
                if !found.is_empty() {
                    let (a, b) = found[which % found.len()];
                    bytes.splice(a..b, with.bytes());
                }
            }
            Mutation::Text { which, with } => {
                let found = strings(&bytes);
                if !found.is_empty() {
                    let (a, b) = found[which % found.len()];
                    bytes.splice(a..b, with.bytes());
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// A runner with `cases` cases, a fixed seed (the same inputs on every run, so a failure is
/// reproducible and the time bounded; set SPHSTAB_FUZZ_SEED to explore others) and no
/// regression files written into the repository.
fn runner(cases: u32, salt: u64) -> TestRunner {
    let seed = std::env::var("SPHSTAB_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5eed_5ce7e);
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed ^ salt),
        max_shrink_time: 60_000,
        ..Config::default()
    })
}

// 3000 cases in all (800 + 700 + 1500). Measured here in release mode (`cargo test --release
// --test hostile_input -- fuzz --test-threads 1`, 2 shared cores): the three fuzz tests
// together take about 2 s, far inside the 30 s budget a CI step can spare.

#[test]
fn fuzz_arbitrary_strings_never_panic_and_refuse_in_one_line() {
    // Arbitrary Unicode, and TOML-ish text over the characters the syntax is made of.
    let text = prop_oneof![
        any::<String>(),
        "[a-z_\\[\\]=\"'. ,0-9e+\\-#{}\n\t\\\\]{0,300}",
        "(kernel = \"cubic-spline\"\n)?(\\[(lattice|time|initial|material|effects|output|boundary)\\]\n|\\[\\[body\\]\\]\n|([a-z_]{1,12}|kernel|name|shape|kind|density|scheme) = (-?[0-9.e+]{1,8}|nan|inf|\"([a-z-]|\\\\n|\\\\u2028){0,12}\"|\\[[0-9., -]{0,20}\\]|true)\n){0,30}",
    ];
    runner(800, 1).run(&text, |t| check_text(&t)).unwrap();
}

#[test]
fn fuzz_arbitrary_bytes_never_panic_and_refuse_in_one_line() {
    let bytes = proptest::collection::vec(any::<u8>(), 0..600);
    runner(700, 2)
        .run(&bytes, |b| check_text(&String::from_utf8_lossy(&b)))
        .unwrap();
}

#[test]
fn fuzz_mutated_example_scenes_never_panic_and_refuse_in_one_line() {
    // The examples themselves are valid (else the mutations test less than they seem to).
    for text in EXAMPLES {
        Scene::parse(text, FILE).unwrap_or_else(|e| panic!("{e}"));
    }
    let input = (
        0..EXAMPLES.len(),
        proptest::collection::vec(mutation(), 1..5),
    );
    let before = (
        VALID.load(Ordering::Relaxed),
        STARTED.load(Ordering::Relaxed),
    );
    runner(1500, 3)
        .run(&input, |(i, m)| check_text(&apply(EXAMPLES[i], &m)))
        .unwrap();
    // The mutations must leave enough scenes valid to reach the validator's later checks and
    // `start`: here 174 of the 1500 stay valid and 96 are started (the other fuzz tests,
    // running in parallel, can only add to the counters). The bounds fail if the mutations
    // come to break nearly every scene.
    let valid = VALID.load(Ordering::Relaxed) - before.0;
    let started = STARTED.load(Ordering::Relaxed) - before.1;
    eprintln!("mutated scenes: {valid} of 1500 valid, {started} started");
    assert!(
        valid >= 120,
        "only {valid} of 1500 mutated scenes are valid"
    );
    assert!(
        started >= 60,
        "only {started} of 1500 mutated scenes were started"
    );
}

#[test]
fn the_mutations_do_what_they_say() {
    let t = "a = 1.5\nb = -2e3\n[c]\nd = [1, 2]\n";
    assert_eq!(numbers(t.as_bytes()).len(), 4);
    let n = |which, with: &str| Mutation::Number {
        which,
        with: with.into(),
    };
    assert_eq!(
        apply(t, &[n(1, "nan")]),
        "a = 1.5\nb = nan\n[c]\nd = [1, 2]\n"
    );
    let text = Mutation::Text {
        which: 1,
        with: "a\\nb",
    };
    assert_eq!(
        apply("k = \"x\"\nm = \"yz\" # \"\n", &[text]),
        "k = \"x\"\nm = \"a\\nb\" # \"\n"
    );
    assert_eq!(
        apply(t, &[Mutation::DuplicateLine(0)]),
        "a = 1.5\na = 1.5\nb = -2e3\n[c]\nd = [1, 2]\n"
    );
    assert_eq!(
        apply(t, &[Mutation::SwapLines(0, 2)]),
        "[c]\nb = -2e3\na = 1.5\nd = [1, 2]\n"
    );
    assert_eq!(
        apply(
            t,
            &[
                Mutation::Delete { at: 0, len: 8 },
                Mutation::Insert { at: 0, token: "=" }
            ]
        ),
        "=b = -2e3\n[c]\nd = [1, 2]\n"
    );
    // A cut through a multi-byte character decodes lossily rather than failing.
    assert_eq!(
        apply("Δ", &[Mutation::Delete { at: 1, len: 1 }]),
        "\u{fffd}"
    );
}

// ---------------------------------------------------------------------------------------------
// The value parsers and cross-flag checks, through the library.

#[test]
fn parsers_refuse_non_finite_and_out_of_range_values() {
    for bad in ["nan", "inf", "-inf", "1e400", "0", "-1", "1000.5", "x", ""] {
        assert!(args::spacing(bad).is_err(), "spacing {bad}");
    }
    assert_eq!(args::spacing("1000"), Ok(1000.0));
    assert!(args::stress("100.1").is_err() && args::stress("-100").is_ok());
    assert!(args::time_step("1e7").is_err() && args::time_step("1e-300").is_ok());
    assert!(args::jitter("0.5").is_err() && args::jitter("0.49").is_ok());
    assert!(args::wavevector("1,1001").is_err() && args::wavevector("3.14,-1000").is_ok());
    assert!(args::artificial_stress("11").is_err() && args::artificial_stress("10:16").is_ok());
    assert!(args::stress_sweep("-101:0:3").is_err() && args::stress_sweep("-1:1:3").is_ok());
    assert!(args::sound_speed("0").is_err() && args::length("1e10").is_err());
}

#[test]
fn k_point_counts_are_those_of_the_sample_sets() {
    use sphstab::lattice::Lattice;
    use sphstab::stability::ksamples::k_samples;
    for name in LatticeName::ALL {
        for n in [1, 2, 5] {
            let real = k_samples(&Lattice::new(name), n as usize).len() as u64;
            assert_eq!(args::k_points(name, n), real, "{name} {n}");
        }
    }
    assert!(args::check_k_samples("--k-samples", 4096, LatticeName::Chain).is_ok());
    let e = args::check_k_samples("--k-samples", 4096, LatticeName::Sc)
        .unwrap_err()
        .to_string();
    // (160 + 1)³ − 1 = 4173280 ≤ 2^22 = 4194304 < 162³ − 1.
    assert!(e.contains("--k-samples <= 160 here"), "{e}");
    assert!(args::check_k_samples("--k-samples", 160, LatticeName::Sc).is_ok());
}

#[test]
fn the_smallest_spacing_named_is_accepted_and_one_percent_less_is_not() {
    for lattice in [LatticeName::Chain, LatticeName::Square, LatticeName::Sc] {
        let e = args::check_neighbours("--spacing", 1e-6, 2.0, "the support", lattice)
            .unwrap_err()
            .to_string();
        let q: f64 = e
            .rsplit(">= ")
            .next()
            .and_then(|t| t.strip_suffix(" here)"))
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("{e}"));
        assert!(args::check_neighbours("--spacing", q, 2.0, "k", lattice).is_ok());
        assert!(args::check_neighbours("--spacing", 0.99 * q, 2.0, "k", lattice).is_err());
    }
}
