//! Claims about the time integrators (`sphstab::integrator`), their amplification for one Bloch
//! mode and stable steps (`sphstab::stability::integrators`), `dispersion --integrator` and the
//! `timestep` report.
//!
//! Expected values are derived by hand in the comments from each integrator's definition (the
//! module docs of src/integrator.rs), never from the code's output: for `ü = −ω² u` with
//! `h = Δt`, `θ = ωh`, on `(x, v)`, and `A = [[0, 1], [−ω², 0]]` (`A² = −ω² I`).
//! Units: docs/conventions.md (h = c = 1, so a Courant number c·Δt/h is Δt).

use std::f64::consts::PI;

use faer::Mat;
use sphstab::integrator::{IntegratorName, State, System, step};
use sphstab::lattice::Mat3;
use sphstab::stability::integrators::{
    amplification_matrix, amplification_moduli, bisected_omega_dt, closed_form_omega_dt,
    critical_omega_dt, stable_dt, stable_dt_damped,
};

use crate::common::binary::sphstab;

type Name = IntegratorName;

/// The hand-derived `2 × 2` amplification of one step of `name` for `ü = −ω² u`:
/// - symplectic Euler: `v' = v − hω² x`, `x' = x + h v'`: `[[1 − θ², h], [−hω², 1]]`;
/// - kick-drift-kick: `v½ = v − ½hω² x`, `x' = x + h v½ = (1 − θ²/2) x + h v`,
///   `v' = v½ − ½hω² x' = −hω²(1 − θ²/4) x + (1 − θ²/2) v`;
/// - drift-kick-drift: `x½ = x + ½h v`, `v' = v − hω² x½ = −hω² x + (1 − θ²/2) v`,
///   `x' = x½ + ½h v' = (1 − θ²/2) x + h(1 − θ²/4) v`;
/// - predictor-corrector: `x½ = x + ½h v`, `a½ = −ω² x½`, `v' = v + h a½` (as drift-kick-drift),
///   `x' = x + ½h (v + v') = (1 − θ²/2) x + h(1 − θ²/4) v`: the drift-kick-drift matrix;
/// - rk2 (midpoint): `G = I + hA + h²A²/2 = (1 − θ²/2) I + hA`;
/// - epec: `v* = v − ½hω² x`, `x* = x + ½h v`, `v' = v − hω² x* = −hω² x + (1 − θ²/2) v`,
///   `x' = x + h v* = (1 − θ²/2) x + h v`: the rk2 matrix;
/// - rk4: `G = Σ_{j≤4} (hA)^j/j! = p I + q hA`, `p = 1 − θ²/2 + θ⁴/24`, `q = 1 − θ²/6`.
fn hand_matrix(name: Name, omega2: f64, h: f64) -> [[f64; 2]; 2] {
    let t2 = omega2 * h * h;
    let w = omega2 * h;
    match name {
        Name::SymplecticEuler => [[1.0 - t2, h], [-w, 1.0]],
        Name::KickDriftKick => [[1.0 - t2 / 2.0, h], [-w * (1.0 - t2 / 4.0), 1.0 - t2 / 2.0]],
        Name::DriftKickDrift | Name::PredictorCorrector => {
            [[1.0 - t2 / 2.0, h * (1.0 - t2 / 4.0)], [-w, 1.0 - t2 / 2.0]]
        }
        Name::Rk2 | Name::Epec => [[1.0 - t2 / 2.0, h], [-w, 1.0 - t2 / 2.0]],
        Name::Rk4 => {
            let p = 1.0 - t2 / 2.0 + t2 * t2 / 24.0;
            let q = 1.0 - t2 / 6.0;
            [[p, h * q], [-w * q, p]]
        }
    }
}

fn scalar(omega2: f64) -> Mat3 {
    [[omega2, 0.0, 0.0], [0.0; 3], [0.0; 3]]
}

/// Tolerance 1e-14 relative to the largest entry: the step is a handful of f64 operations on
/// entries of size ≤ ~10, so the two forms agree to a few ulps.
#[test]
fn every_integrators_scalar_amplification_is_its_hand_derived_matrix() {
    for name in Name::ALL {
        for (omega2, h) in [(1.0, 0.3), (2.5, 0.7), (0.3, 2.9), (4.0, 1.0), (-0.8, 0.2)] {
            let g = amplification_matrix(name, &scalar(omega2), None, 1, h);
            let e = hand_matrix(name, omega2, h);
            let scale = e.iter().flatten().fold(1.0_f64, |m, x| m.max(x.abs()));
            for r in 0..2 {
                for c in 0..2 {
                    assert!(
                        (g[(r, c)] - e[r][c]).abs() <= 1e-14 * scale,
                        "{name} ω² = {omega2}, h = {h}: G[{r}][{c}] = {} vs {}",
                        g[(r, c)],
                        e[r][c]
                    );
                }
            }
        }
    }
}

/// Closed forms (module docs of src/stability/integrators.rs): θ_c = 2 for the symplectic
/// three and the predictor-corrector (det G = 1, tr G = 2 − θ²); rk4 `|λ|² = 1 − θ⁶/72 + θ⁸/576`
/// ≤ 1 iff θ ≤ 2√2; rk2/epec `|λ|² = 1 + θ⁴/4` > 1 always. Tolerances: the bisection stops at
/// |λ| = 1 + 1e-10, which is θ_c + 2.5e-21 for the symplectic ones (`|λ| − 1 ≈ 2√(θ − 2)`) and
/// θ_c + 4e-11 for rk4 (`d|λ|/dθ ≈ 2.5` there): 1e-14 and 1e-10.
#[test]
fn stable_limits_are_the_closed_forms_two_two_root_two_and_none() {
    let cases = [
        (Name::SymplecticEuler, Some(2.0), 1e-14),
        (Name::KickDriftKick, Some(2.0), 1e-14),
        (Name::DriftKickDrift, Some(2.0), 1e-14),
        (Name::PredictorCorrector, Some(2.0), 1e-14),
        (Name::Rk2, None, 0.0),
        (Name::Rk4, Some(2.0 * 2.0_f64.sqrt()), 1e-10),
        (Name::Epec, None, 0.0),
    ];
    for (name, expected, tol) in cases {
        // The bisection on the one definition, against the closed form derived by hand.
        let got = bisected_omega_dt(name);
        match (got, expected) {
            (Some(g), Some(e)) => assert!((g - e).abs() <= tol * e, "{name}: {g} vs {e}"),
            (None, None) => {}
            _ => panic!("{name}: {got:?} vs {expected:?}"),
        }
        // The library's closed forms, where it has one, are these exactly.
        if let Some(closed) = closed_form_omega_dt(name) {
            assert_eq!(closed, expected, "{name}");
        }
        assert_eq!(critical_omega_dt(name).is_some(), expected.is_some());
        // Per mode the limit is θ_c/ω (ω = 3 here), and nothing for ω² ≤ 0.
        let dt = stable_dt(name, 9.0);
        assert_eq!(dt.is_some(), expected.is_some(), "{name}");
        if let (Some(d), Some(e)) = (dt, expected) {
            assert!((d - e / 3.0).abs() <= tol.max(1e-15) * e, "{name}: {d}");
        }
        assert_eq!(stable_dt(name, -1.0), None);
        assert_eq!(stable_dt(name, 0.0), None);
    }
}

/// Just inside and outside each limit the growth per step is ≤ 1 and > 1 (the negative
/// control of the limits above), and rk2 grows as |λ| = √(1 + θ⁴/4) at every step.
#[test]
fn just_past_each_limit_a_mode_grows_and_rk2_always_grows_as_its_closed_form() {
    for (name, theta_c) in [
        (Name::KickDriftKick, 2.0),
        (Name::SymplecticEuler, 2.0),
        (Name::Rk4, 2.0 * 2.0_f64.sqrt()),
    ] {
        let inside = amplification_moduli(name, &scalar(1.0), None, 1, 0.999 * theta_c).unwrap();
        let outside = amplification_moduli(name, &scalar(1.0), None, 1, 1.001 * theta_c).unwrap();
        assert!(inside[0] <= 1.0 + 1e-12, "{name}: {}", inside[0]);
        assert!(outside[0] > 1.0 + 1e-6, "{name}: {}", outside[0]);
    }
    for theta in [0.01, 0.1, 0.5, 1.0, 2.0] {
        let m = amplification_moduli(Name::Rk2, &scalar(1.0), None, 1, theta).unwrap();
        let e = (1.0 + theta.powi(4) / 4.0).sqrt();
        assert!(
            (m[0] - e).abs() <= 1e-14 * e,
            "θ = {theta}: {} vs {e}",
            m[0]
        );
        assert!(m[0] > 1.0);
    }
}

/// A symmetric positive-definite 3 × 3 `D` with distinct eigenvalues.
fn spd() -> Mat3 {
    [[2.0, 0.3, -0.1], [0.3, 1.1, 0.2], [-0.1, 0.2, 0.4]]
}

fn sorted_eigenvalues(g: &Mat<f64>) -> Vec<(f64, f64)> {
    let mut e: Vec<(f64, f64)> = g
        .eigenvalues()
        .unwrap()
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    e.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    e
}

/// DKD and KDK are conjugate (the half-drift shifts where the step starts), so their
/// amplification matrices have the same eigenvalues. Tolerance 1e-12: faer's general
/// eigen-solve of a 6 × 6 matrix of norm ~2, a few hundred ulps.
#[test]
fn drift_kick_drift_and_kick_drift_kick_have_the_same_eigenvalues() {
    for dt in [0.3, 0.9, 1.3, 1.5] {
        let a = sorted_eigenvalues(&amplification_matrix(
            Name::KickDriftKick,
            &spd(),
            None,
            3,
            dt,
        ));
        let b = sorted_eigenvalues(&amplification_matrix(
            Name::DriftKickDrift,
            &spd(),
            None,
            3,
            dt,
        ));
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x.0 - y.0).abs() < 1e-12 && (x.1 - y.1).abs() < 1e-12,
                "dt = {dt}: {x:?} vs {y:?}"
            );
        }
    }
}

/// The leapfrog's closed form (the analysis' former definition): `U' = (I − Δt²D/2) U + Δt V`,
/// `V' = −Δt D (I − Δt²D/4) U + (I − Δt²D/2) V`. The default integrator reproduces it; the
/// generic step associates the same products differently, so equality is to 4 ulps of the
/// entry (not bit for bit), and the moduli to 1e-14.
#[test]
fn the_default_integrator_reproduces_the_leapfrog_closed_form() {
    let d = spd();
    let dt = 0.8;
    let d2 = |i: usize, j: usize| -> f64 { (0..3).map(|l| d[i][l] * d[l][j]).sum() };
    let id = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
    let g = amplification_matrix(Name::default(), &d, None, 3, dt);
    for r in 0..6 {
        for c in 0..6 {
            let (i, j) = (r % 3, c % 3);
            let a = id(i, j) - 0.5 * dt * dt * d[i][j];
            let e = match (r < 3, c < 3) {
                (true, true) | (false, false) => a,
                (true, false) => dt * id(i, j),
                (false, true) => -dt * (d[i][j] - 0.25 * dt * dt * d2(i, j)),
            };
            let tol = 4.0 * f64::EPSILON * e.abs().max(1.0);
            assert!(
                (g[(r, c)] - e).abs() <= tol,
                "[{r}][{c}] {} vs {e}",
                g[(r, c)]
            );
        }
    }
    let m = amplification_moduli(Name::KickDriftKick, &d, None, 3, dt).unwrap();
    for x in m {
        assert!((x - 1.0).abs() < 1e-14, "stable step: |λ| = {x}");
    }
}

/// Damped `ü = −ω² u − γ u̇` under symplectic Euler: `v' = (1 − hγ) v − hω² x`, `x' = x + h v'`,
/// so `G = [[1 − h²ω², h(1 − hγ)], [−hω², 1 − hγ]]`, `det = 1 − hγ`, `tr = 2 − h²ω² − hγ`; by
/// the Jury conditions it is stable while `h²ω² + 2hγ ≤ 4`:
/// `h_max = (−γ + √(γ² + 4ω²))/ω²`. Tolerance 1e-9: the bisection's 1e-10 on |λ| with
/// `d|λ|/dh` of order one at a real-root crossing.
#[test]
fn damped_symplectic_euler_has_its_jury_limit() {
    let (omega2, gamma) = (1.0, 0.5);
    let c: Mat3 = [[gamma, 0.0, 0.0], [0.0; 3], [0.0; 3]];
    let h = 0.9;
    let g = amplification_matrix(Name::SymplecticEuler, &scalar(omega2), Some(&c), 1, h);
    let e = [
        [1.0 - h * h * omega2, h * (1.0 - h * gamma)],
        [-h * omega2, 1.0 - h * gamma],
    ];
    for r in 0..2 {
        for col in 0..2 {
            assert!((g[(r, col)] - e[r][col]).abs() < 1e-15, "[{r}][{col}]");
        }
    }
    let limit = stable_dt_damped(Name::SymplecticEuler, &scalar(omega2), Some(&c), 1)
        .unwrap()
        .unwrap();
    let expected = (-gamma + (gamma * gamma + 4.0 * omega2).sqrt()) / omega2;
    assert!((limit - expected).abs() < 1e-9, "{limit} vs {expected}");
    // Undamped, the full-matrix bisection agrees with the closed form 2/ω (ω = 2).
    let undamped = stable_dt_damped(Name::Rk4, &scalar(4.0), None, 1)
        .unwrap()
        .unwrap();
    assert!((undamped - 2.0_f64.sqrt()).abs() < 1e-9, "{undamped}");
}

/// `ẏ = −λ y` as a first-order field (no motion): each scheme advances it by its stability
/// polynomial in `z = λh`: forward Euler `1 − z` (symplectic Euler); the trapezoid (KDK's Heun),
/// the midpoint (DKD, predictor-corrector, rk2, epec): `1 − z + z²/2`; rk4: the Taylor
/// polynomial to `z⁴/24`. Tolerance 1e-15: a few operations on numbers ≤ 1.
#[test]
fn first_order_fields_advance_by_each_schemes_polynomial() {
    struct Decay(f64);
    impl System for Decay {
        type V = f64;
        type F = f64;
        fn acceleration(&mut self, _: &State<f64, f64>) -> f64 {
            0.0
        }
        fn rates(&mut self, s: &State<f64, f64>) -> f64 {
            -self.0 * s.y
        }
    }
    let (lambda, h) = (0.7, 0.4);
    let z: f64 = lambda * h;
    for name in Name::ALL {
        let expected = match name {
            Name::SymplecticEuler => 1.0 - z,
            Name::KickDriftKick
            | Name::DriftKickDrift
            | Name::PredictorCorrector
            | Name::Rk2
            | Name::Epec => 1.0 - z + z * z / 2.0,
            Name::Rk4 => 1.0 - z + z * z / 2.0 - z.powi(3) / 6.0 + z.powi(4) / 24.0,
        };
        let s = State {
            x: 0.0,
            v: 0.0,
            y: 1.0,
        };
        let out = step(name, &mut Decay(lambda), &s, h);
        assert!(
            (out.y - expected).abs() < 1e-15,
            "{name}: {} vs {expected}",
            out.y
        );
    }
}

#[test]
fn integrator_names_round_trip_and_a_bad_one_lists_them_all() {
    for name in Name::ALL {
        assert_eq!(name.as_str().parse::<Name>().unwrap(), name);
    }
    assert_eq!(Name::default(), Name::KickDriftKick);
    let err = "leapfrog".parse::<Name>().unwrap_err().to_string();
    for name in Name::ALL {
        assert!(err.contains(name.as_str()), "{err}");
    }
}

/// The cubic spline `f(q)` (docs/conventions.md) and its derivatives, σ₁ = 2/3.
fn cubic(q: f64) -> (f64, f64, f64) {
    let s = 2.0 / 3.0;
    if q < 1.0 {
        (
            s * (1.0 - 1.5 * q * q + 0.75 * q.powi(3)),
            s * (-3.0 * q + 2.25 * q * q),
            s * (-3.0 + 4.5 * q),
        )
    } else if q < 2.0 {
        let r = 2.0 - q;
        (s * 0.25 * r.powi(3), -s * 0.75 * r * r, s * 1.5 * r)
    } else {
        (0.0, 0.0, 0.0)
    }
}

/// The chain's `ω²(k)` written out from the derivation in src/stability/dispersion.rs:
/// `m = q`, `ρ0 = m Σ_n W(|n| q)`, `g = 2 Σ_{n≥1} sin(kn) W'(nq)`,
/// `M₁ = (m/ρ0)² g²`, `M₂ = 8 (m/ρ0) Σ_{n≥1} W''(nq) sin²(kn/2)`, `ω² = (1 + 2s) M₁ − s M₂`.
fn chain_omega2(q: f64, s: f64, k: f64) -> f64 {
    let m = q;
    let rho0 = m * (cubic(0.0).0 + 2.0 * (1..3).map(|n| cubic(n as f64 * q).0).sum::<f64>());
    let g: f64 = 2.0
        * (1..3)
            .map(|n| (k * n as f64).sin() * cubic(n as f64 * q).1)
            .sum::<f64>();
    let m2: f64 = 8.0
        * (m / rho0)
        * (1..3)
            .map(|n| cubic(n as f64 * q).2 * (0.5 * k * n as f64).sin().powi(2))
            .sum::<f64>();
    (1.0 + 2.0 * s) * (m / rho0).powi(2) * g * g - s * m2
}

fn timestep_json(args: &[&str]) -> serde_json::Value {
    let o = sphstab(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// At q = 1 only the nearest neighbours count (W(2) = W'(2) = W''(2) = 0): ρ0 = 1, W'(1) = −1/2,
/// W''(1) = 1, so `ω² = (1 + 2s) sin²k − 8s sin²(k/2)`; at s = −1/2, `ω² = 4 sin²(k/2)`,
/// `ω_max = 2` at k = π: kick-drift-kick's max Courant 2/ω_max = 1, rk4's √2. At s = −0.2 the
/// maximum over the grid k_j = πj/16 is taken from the formula above. Tolerance 1e-12
/// relative: lattice sums of two terms and an eigenvalue of a 1 × 1 D.
#[test]
fn timestep_on_the_cubic_spline_chain_in_compression_is_two_over_omega_max() {
    for (s, integrator, theta_c) in [
        ("-0.5", "kick-drift-kick", 2.0),
        ("-0.5", "rk4", 2.0 * 2.0_f64.sqrt()),
        ("-0.2", "kick-drift-kick", 2.0),
        ("-0.2", "symplectic-euler", 2.0),
    ] {
        let j = timestep_json(&[
            "timestep",
            "--kernel",
            "cubic-spline",
            "--lattice",
            "chain",
            "--spacing",
            "1",
            "--stress",
            s,
            "--integrator",
            integrator,
            "--format",
            "json",
        ]);
        let sv: f64 = s.parse().unwrap();
        let (kbest, w2max) = (1..=16)
            .map(|i| {
                let k = PI * i as f64 / 16.0;
                (k, chain_omega2(1.0, sv, k))
            })
            .fold((0.0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
        if sv == -0.5 {
            assert!((w2max - 4.0).abs() < 1e-14 && kbest == PI);
        }
        let expected = theta_c / w2max.sqrt();
        let got = j["max_courant"].as_f64().unwrap();
        assert!(
            (got - expected).abs() < 1e-10 * expected,
            "s = {s}, {integrator}: {got} vs {expected}"
        );
        let k = j["limiting_k"][0].as_f64().unwrap();
        assert!((k - kbest).abs() < 1e-14, "{k} vs {kbest}");
        assert_eq!(j["integrator"], integrator);
        let margin = j["usual"][0]["margin"].as_f64().unwrap();
        assert!((margin - expected / 0.25).abs() < 1e-9 * margin);
    }
}

/// In tension past the inflection point (s = 0.1, q = 1: ω²(π) = −0.8) no step is stable, and
/// the limiting mode is the zone boundary; rk2 has no stable step even in compression.
#[test]
fn timestep_is_null_for_a_growing_mode_and_for_rk2() {
    let j = timestep_json(&[
        "timestep",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--stress",
        "0.1",
        "--format",
        "json",
    ]);
    assert!(j["max_courant"].is_null(), "{j}");
    assert_eq!(j["growing"], true);
    assert!((j["limiting_k"][0].as_f64().unwrap() - PI).abs() < 1e-14);
    assert!((j["omega2_min"].as_f64().unwrap() + 0.8).abs() < 1e-12);
    let j = timestep_json(&[
        "timestep",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--stress",
        "-0.5",
        "--integrator",
        "rk2",
        "--format",
        "json",
    ]);
    assert!(j["max_courant"].is_null(), "{j}");
    assert_eq!(j["growing"], false);
    // At C = 0.25 the fastest mode (ω = 2, θ = 0.5) grows by √(1 + θ⁴/4) per step.
    let g = j["usual"][0]["growth_per_step"].as_f64().unwrap();
    let e = (1.0 + 0.5_f64.powi(4) / 4.0).sqrt();
    assert!((g - e).abs() < 1e-12, "{g} vs {e}");
}

#[test]
fn a_bad_integrator_is_one_line_listing_the_names_and_exit_2() {
    for cmd in [
        vec!["timestep", "--kernel", "cubic-spline", "--spacing", "1"],
        vec![
            "dispersion",
            "--kernel",
            "cubic-spline",
            "--spacing",
            "1",
            "--k",
            "3",
            "--dt",
            "0.1",
        ],
    ] {
        let mut args = cmd.clone();
        args.extend(["--integrator", "verlet"]);
        let o = sphstab(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains("verlet"), "{err}");
        for name in Name::ALL {
            assert!(err.contains(name.as_str()), "{err}");
        }
    }
}

/// `dispersion --integrator` changes the amplification and names it in JSON; the default keeps
/// the leapfrog's text. Cubic spline chain, q = 1, s = −0.5, k = π: ω² = 4 (hand form above);
/// at Δt = 0.5 (θ = 1) rk4's `|λ|² = 1 − 1/72 + 1/576`.
#[test]
fn dispersion_names_its_integrator_and_keeps_the_leapfrog_text_by_default() {
    let base = [
        "dispersion",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--stress",
        "-0.5",
        "--k",
        "3.141592653589793",
        "--dt",
        "0.5",
    ];
    let o = sphstab(&base);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("\nleapfrog dt = 0.5: |λ|"), "{text}");
    assert!(
        text.contains("stable dt limit per mode (2/ω) = [1.000000]"),
        "{text}"
    );
    let mut args = base.to_vec();
    args.extend(["--integrator", "rk4", "--format", "json"]);
    let j = timestep_json(&args);
    assert_eq!(j["integrator"], "rk4");
    let g = j["growth_per_step"].as_f64().unwrap();
    let e = (1.0 - 1.0 / 72.0 + 1.0 / 576.0_f64).sqrt();
    assert!((g - e).abs() < 1e-13, "{g} vs {e}");
    let lim = j["stable_dt"][0].as_f64().unwrap();
    assert!((lim - 2.0_f64.sqrt()).abs() < 1e-10, "{lim}");
}
