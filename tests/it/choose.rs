//! Claims about the chart `sphstab choose` (`sphstab::stability::choose`): its JSON contract,
//! agreement with the independent commands `onset` and `timestep`, with the SPH chain's
//! dispersion relation derived here by hand, and with a second method (the exact
//! linearisation of the SPH pair forces); bad input exits 2 with one line.
//!
//! Units: docs/conventions.md (h = c = 1, so a Courant number c·Δt/h is Δt).

use std::f64::consts::PI;

use serde_json::Value;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::stability::choose::{ChartScheme, ChartSpec, choose};
use sphstab::stability::ksamples::k_samples;
use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};

use crate::common::binary::{sphstab, sphstab_json as json};

fn rows(args: &[&str]) -> Vec<Value> {
    let mut all = vec!["choose", "--format", "json"];
    all.extend_from_slice(args);
    json(&all).as_array().expect("an array of rows").clone()
}

#[test]
fn json_rows_have_the_contract_keys_with_their_types() {
    let rows = rows(&[
        "--schemes",
        "sph,mls",
        "--kernels",
        "cubic-spline,wendland-c4",
        "--h-over-dx",
        "1.2,1.8",
    ]);
    assert_eq!(rows.len(), 2 * 2 * 2, "schemes × kernels × h/dx");
    for r in &rows {
        let o = r.as_object().expect("a row is an object");
        assert!(o["scheme"].is_string(), "{r}");
        assert!(o["kernel"].is_string(), "{r}");
        assert!(o["h_over_dx"].is_f64(), "{r}");
        assert!(o["stable_tension"].is_boolean(), "{r}");
        assert!(o["stable_compression"].is_boolean(), "{r}");
        assert!(
            o["max_courant"].is_f64() || o["max_courant"].is_null(),
            "{r}"
        );
    }
    let schemes: Vec<&str> = rows.iter().map(|r| r["scheme"].as_str().unwrap()).collect();
    assert!(schemes.contains(&"sph") && schemes.contains(&"mls"));
    let kernels: Vec<&str> = rows.iter().map(|r| r["kernel"].as_str().unwrap()).collect();
    assert!(kernels.contains(&"cubic-spline") && kernels.contains(&"wendland-c4"));
}

/// The cubic spline in 1D, derived by hand (σ₁ = 2/3, h = 1):
/// f(x) = 1 − 3x²/2 + 3x³/4 (x < 1), (2 − x)³/4 (1 ≤ x < 2);
/// f'(x) = −3x + 9x²/4, −3(2 − x)²/4; f''(x) = −3 + 9x/2, 3(2 − x)/2.
fn cubic(x: f64) -> (f64, f64, f64) {
    let s = 2.0 / 3.0;
    if x < 1.0 {
        (
            s * (1.0 - 1.5 * x * x + 0.75 * x * x * x),
            s * (-3.0 * x + 2.25 * x * x),
            s * (-3.0 + 4.5 * x),
        )
    } else if x < 2.0 {
        let y = 2.0 - x;
        (s * 0.25 * y * y * y, s * -0.75 * y * y, s * 1.5 * y)
    } else {
        (0.0, 0.0, 0.0)
    }
}

/// ω²(k) of SPH on the chain at spacing q and stress s, by hand (docs/conventions.md:
/// m = q, ρ0 = m(W(0) + 2 Σ_{n≥1} W(nq)), μ = m/ρ0):
/// `ω² = (1 + 2s) μ² (2 Σ_n W'(nq) sin nk)² − s · 8μ Σ_n W''(nq) sin²(nk/2)`.
fn hand_omega2(q: f64, s: f64, k: f64) -> f64 {
    let nmax = (2.0 / q).ceil() as i32;
    let rho0 = q * (cubic(0.0).0 + 2.0 * (1..=nmax).map(|n| cubic(n as f64 * q).0).sum::<f64>());
    let mu = q / rho0;
    let g: f64 = (1..=nmax)
        .map(|n| cubic(n as f64 * q).1 * (n as f64 * k).sin())
        .sum();
    let b: f64 = (1..=nmax)
        .map(|n| cubic(n as f64 * q).2 * (0.5 * n as f64 * k).sin().powi(2))
        .sum();
    (1.0 + 2.0 * s) * mu * mu * 4.0 * g * g - s * 8.0 * mu * b
}

/// Whether the hand ω² over the chain's k-samples `πj/N` has a growing mode (ω² below
/// −1e-12 max|ω²|, the chart's definition).
fn hand_growing(q: f64, s: f64, n: usize) -> bool {
    let w: Vec<f64> = (1..=n)
        .map(|j| hand_omega2(q, s, PI * j as f64 / n as f64))
        .collect();
    let scale = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    w.iter().any(|&x| x < -1e-12 * scale)
}

#[test]
fn cubic_spline_chain_rows_match_the_hand_derived_dispersion_relation() {
    let rows = rows(&[
        "--schemes",
        "sph",
        "--kernels",
        "cubic-spline",
        "--h-over-dx",
        "1,1.25,1.6,2",
        "--k-samples",
        "64",
    ]);
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let ratio = r["h_over_dx"].as_f64().unwrap();
        let q = 1.0 / ratio;
        for (side, tested, onset) in [
            ("tension", "tension_tested", "tension_onset"),
            ("compression", "compression_tested", "compression_onset"),
        ] {
            let stresses: Vec<f64> = r[tested]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let hand = stresses.iter().copied().find(|&s| hand_growing(q, s, 64));
            assert_eq!(r[onset].as_f64(), hand, "h/dx = {ratio}, {side}: {r}");
            assert_eq!(
                r[format!("stable_{side}")].as_bool().unwrap(),
                hand.is_none(),
                "h/dx = {ratio}"
            );
        }
        // Kick-drift-kick: θ_c = 2 (det G = 1, |tr G| = |2 − θ²| ≤ 2), so C_max = 2/ω_max with
        // ω_max² = max_k ω²(k) at s = 0. Tolerance 1e-12 relative: both are a few f64
        // operations per shell, summed over at most three shells.
        let w2max = (1..=64)
            .map(|j| hand_omega2(q, 0.0, PI * j as f64 / 64.0))
            .fold(0.0f64, f64::max);
        let c = r["max_courant"].as_f64().expect("stable at s = 0");
        let expected = 2.0 / w2max.sqrt();
        assert!(
            (c - expected).abs() <= 1e-12 * expected,
            "h/dx = {ratio}: {c} vs {expected}"
        );
    }
    // At h/Δx = 1 only the nearest neighbours count (W(2) = W'(2) = 0): W'(1) = −1/2,
    // ρ0 = W(0) + 2W(1) = 2/3 + 1/3 = 1, μ = 1, so ω²(k) = 4μ² W'(1)² sin² k = sin² k at s = 0,
    // ω_max = 1 at k = π/2 (a k-sample) and C_max = 2 exactly.
    let at1 = rows
        .iter()
        .find(|r| r["h_over_dx"].as_f64() == Some(1.0))
        .unwrap();
    assert!((at1["max_courant"].as_f64().unwrap() - 2.0).abs() <= 1e-14);
    // And at h/Δx = 1 (q = 1 in (2/3, 2)) the zone boundary has a(π) = 0 and
    // b(π) = 8 W''(1) = 8 (2/3)(3/2) = 8 > 0: ω²(π) = −8s < 0 for every tension, so the
    // smallest tested tension already grows.
    assert_eq!(at1["tension_onset"].as_f64(), Some(0.5 / 1000.0));
}

/// Intervals `[[lo, hi], …]` of a `sphstab onset` report's key.
fn intervals(v: &Value, key: &str) -> Vec<(f64, f64)> {
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

#[test]
fn chain_rows_are_unstable_inside_the_exact_onset_intervals() {
    // `sphstab onset` decides in exact arithmetic which spacings an infinitesimal stress of
    // each sign destabilises. Inside such an interval every stress of that sign destabilises,
    // so the chart's largest tested stress must find a growing mode. Kept 1e-3 away from the
    // ends, where the unstable k-band at the largest tested stress can slip between k-samples.
    for kernel in ["cubic-spline", "quintic-spline", "wendland-c2"] {
        let onset = json(&["onset", "--kernel", kernel, "--format", "json"]);
        let rows = rows(&["--schemes", "sph", "--kernels", kernel]);
        let mut inside = 0;
        for r in &rows {
            let q = r["spacing"].as_f64().unwrap();
            for (key, stable) in [
                ("tension", "stable_tension"),
                ("compression", "stable_compression"),
            ] {
                if intervals(&onset, key)
                    .iter()
                    .any(|&(lo, hi)| lo + 1e-3 < q && q < hi - 1e-3)
                {
                    inside += 1;
                    assert_eq!(r[stable].as_bool(), Some(false), "{kernel} {key}: {r}");
                }
            }
        }
        assert!(
            inside > 0,
            "{kernel}: some default row lies inside an interval"
        );
    }
    // The cubic spline in tension: exactly (2/3, 2) from k = π (Swegle, Hicks & Attaway 1995:
    // W''(Δx) > 0 past the inflection point 2/3), so every h/Δx in (1/2, 3/2) is unstable
    // from the smallest tested tension on (ω²(π) = −s b(π), b(π) > 0, and π is a k-sample).
    for r in rows(&["--schemes", "sph", "--kernels", "cubic-spline"]) {
        let ratio = r["h_over_dx"].as_f64().unwrap();
        if ratio > 0.5 && ratio < 1.5 - 1e-9 {
            assert_eq!(r["tension_onset"].as_f64(), Some(5e-4), "{r}");
        }
    }
}

#[test]
fn max_courant_is_the_timestep_reports() {
    for (lattice, kernel, ratio, integrator) in [
        ("chain", "quintic-spline", "1.3", "kick-drift-kick"),
        ("square", "wendland-c2", "1.7", "rk4"),
        ("sc", "wendland-c4", "2", "predictor-corrector"),
    ] {
        let rows = rows(&[
            "--lattice",
            lattice,
            "--schemes",
            "sph",
            "--kernels",
            kernel,
            "--h-over-dx",
            ratio,
            "--integrator",
            integrator,
        ]);
        let r = &rows[0];
        let q = format!("{:?}", r["spacing"].as_f64().unwrap());
        let n = r["k_samples"].as_u64().unwrap().to_string();
        let t = json(&[
            "timestep",
            "--kernel",
            kernel,
            "--lattice",
            lattice,
            "--spacing",
            &q,
            "--stress",
            "0",
            "--integrator",
            integrator,
            "--k-samples",
            &n,
            "--format",
            "json",
        ]);
        assert_eq!(r["max_courant"], t["max_courant"], "{lattice} {kernel}");
        assert_eq!(r["integrator"], t["integrator"]);
    }
}

#[test]
fn rk4_allows_sqrt2_times_the_leapfrogs_courant_number() {
    // θ_c = 2√2 for rk4 (|λ|² = 1 − θ⁶/72 + θ⁸/576 ≤ 1 while θ² ≤ 8) against 2 for
    // kick-drift-kick, on the same modes: the ratio is √2 to round-off.
    let at = |i: &str| {
        rows(&[
            "--schemes",
            "sph,mls",
            "--kernels",
            "wendland-c4",
            "--h-over-dx",
            "1.3",
            "--integrator",
            i,
        ])
    };
    for (a, b) in at("kick-drift-kick").iter().zip(&at("rk4")) {
        let ratio = b["max_courant"].as_f64().unwrap() / a["max_courant"].as_f64().unwrap();
        assert!((ratio - 2f64.sqrt()).abs() < 1e-12, "{a} {b}");
    }
}

#[test]
fn the_sph_rows_agree_with_the_exact_linearisation_of_the_pair_forces() {
    // A second method: D(k) of SPH from dual-number differentiation of the solver's pair
    // forces (no closed form), on the same k-samples and stresses. The verdicts must agree;
    // the ω² agree to ~1e-13 relative (tests/it/linearised.rs), far inside the growth
    // threshold except for exactly marginal modes, which none of these rows has.
    let spec = ChartSpec {
        schemes: vec![ChartScheme::Sph],
        kernels: vec![KernelName::CubicSpline, KernelName::WendlandC2],
        lattices: vec![LatticeName::Chain, LatticeName::Square],
        h_over_dx: vec![1.2, 1.7],
        ..ChartSpec::default()
    };
    let chart = choose(&spec).unwrap();
    assert_eq!(chart.len(), 8);
    for r in &chart {
        let lattice = Lattice::new(r.lattice.parse().unwrap());
        let kernel = Kernel::new(r.kernel.parse().unwrap(), lattice.dim()).unwrap();
        let ks = k_samples(&lattice, r.k_samples);
        let grows = |s: f64| {
            let lin = LinearisedDispersion::continuum(
                &kernel,
                &lattice,
                r.spacing,
                s,
                SchemeChoice::default(),
            )
            .unwrap();
            let w: Vec<f64> = ks
                .iter()
                .flat_map(|k| lin.omega2(k).unwrap().into_iter().map(|z| z.re))
                .collect();
            let scale = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            w.iter().any(|&x| x < -1e-9 * scale)
        };
        let onset = |tested: &[f64]| tested.iter().copied().find(|&s| grows(s));
        assert_eq!(r.tension_onset, onset(&r.tension_tested), "{r:?}");
        assert_eq!(r.compression_onset, onset(&r.compression_tested), "{r:?}");
    }
}

#[test]
fn bad_input_exits_2_with_one_line() {
    for (args, needle) in [
        (vec!["--schemes", "sph,nope"], "nope"),
        (vec!["--schemes", "sph,sph"], "--schemes"),
        (vec!["--h-over-dx", "0.1"], "0.1"),
        (vec!["--h-over-dx", "1,abc"], "abc"),
        (vec!["--h-over-dx", "1.2,1.2"], "--h-over-dx"),
        (vec!["--tension", "-0.5"], "-0.5"),
        (vec!["--compression", "0.5"], "0.5"),
        (vec!["--lattice", "cube"], "cube"),
        (vec!["--kernels", "spline"], "spline"),
        (vec!["--k-samples", "0"], "0"),
        (vec!["--integrator", "euler"], "euler"),
        (vec!["--format", "xml"], "xml"),
        (
            vec![
                "--lattice",
                "fcc",
                "--schemes",
                "symmetrised-mls",
                "--kernels",
                "quintic-spline",
                "--h-over-dx",
                "3",
            ],
            "--h-over-dx",
        ),
    ] {
        let mut all = vec!["choose"];
        all.extend_from_slice(&args);
        let out = sphstab(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn the_reproduce_study_passes_every_check_and_writes_its_figure() {
    use sphstab::studies::{Artifacts, StudyOptions, choose::choose_chart};
    let t = std::time::Instant::now();
    let study = choose_chart(&StudyOptions::new(true)).unwrap();
    let seconds = t.elapsed().as_secs_f64();
    for c in &study.checks {
        assert!(c.pass, "{c:?}");
    }
    assert!(study.checks.len() >= 6);
    let dir = crate::common::binary::fresh("choose", "study");
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let written = study.data.write(&dir).unwrap();
    assert_eq!(written.len(), 3, "{written:?}");
    for p in &written {
        assert!(std::fs::metadata(p).unwrap().len() > 0, "{p:?}");
    }
    eprintln!("choice chart study (quick): {seconds:.2} s");
}
