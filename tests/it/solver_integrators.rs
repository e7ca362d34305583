//! The solver's integrators: the generic kick-drift-kick equals the fused one, every
//! integrator's stable step confirmed against its closed-form amplification, and the scene key
//! and CLI flags that select them.

use sphstab::confirm::ConfirmError;
use sphstab::confirm::step_limit::{StepLimitSpec, confirm_step_limit};
use sphstab::integrator::IntegratorName;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::LatticeName;
use sphstab::scheme::{ArtificialViscosity, DensityForm, Elastic, LinearEos};
use sphstab::solver::lattice_block::periodic_block;
use sphstab::solver::model::Model;
use sphstab::solver::simulation::{Simulation, seed_integrated_fields};
use sphstab::solver::stepper;

use crate::common::Rng;
use crate::common::binary::{CHAIN_SCENE, fresh, sphstab};

/// A jittered, moving periodic square block (10 × 10 cells at q = 1, jitter 0.05 Δx, velocities
/// up to 0.05 c) of the given model's density form, stress and effects.
fn moving_block(model: impl Fn(f64) -> Model) -> Simulation {
    let mut block = periodic_block(LatticeName::Square, [10; 3], 1.0);
    let mut rng = Rng::new(11);
    for (x, v) in block
        .particles
        .x
        .iter_mut()
        .zip(block.particles.v.iter_mut())
    {
        for c in 0..2 {
            x[c] += 0.05 * rng.range(-1.0, 1.0);
            v[c] = 0.05 * rng.range(-1.0, 1.0);
        }
    }
    let rho0 = 1.0;
    for r in block.particles.rho.iter_mut() {
        *r = rho0;
    }
    let m = model(rho0);
    seed_integrated_fields(&mut block.particles, &block.domain, &m);
    Simulation::new(block.particles, block.domain, m).expect("finite")
}

/// Largest difference of positions, velocities, densities and deviatoric stresses.
fn difference(a: &Simulation, b: &Simulation) -> f64 {
    let (p, q) = (&a.particles, &b.particles);
    let mut d: f64 = 0.0;
    for i in 0..p.len() {
        for c in 0..3 {
            d = d.max((p.x[i][c] - q.x[i][c]).abs());
            d = d.max((p.v[i][c] - q.v[i][c]).abs());
        }
        d = d.max((p.rho[i] - q.rho[i]).abs());
    }
    for (s, t) in p.dev.iter().zip(&q.dev) {
        for r in 0..3 {
            for c in 0..3 {
                d = d.max((s[r][c] - t[r][c]).abs());
            }
        }
    }
    d
}

/// Runs `steps` steps of the fused kick-drift-kick and of the generic one on the same block
/// and returns the largest difference of the states.
fn fused_against_generic(model: impl Fn(f64) -> Model + Copy, steps: usize, dt: f64) -> f64 {
    let (mut fused, mut generic) = (moving_block(model), moving_block(model));
    for _ in 0..steps {
        fused.kick_drift_kick(dt).expect("finite");
        stepper::step(&mut generic, IntegratorName::KickDriftKick, dt).expect("finite");
    }
    assert_eq!(fused.step, generic.step);
    difference(&fused, &generic)
}

/// Both evaluate the same sums in the same order but for the generic step's separate density
/// and force passes; 20 steps on states of size 1 leave differences at the round-off of the
/// sums (1e-16 × tens of neighbours × 20 steps, a few 1e-13). 1e-11 fails for any difference
/// of the scheme (a misplaced half kick changes the velocities by Δt/2 × a ≈ 1e-3).
const FUSED_TOLERANCE: f64 = 1e-11;

fn summation_fluid(viscosity: Option<ArtificialViscosity>) -> impl Fn(f64) -> Model + Copy {
    move |rho0: f64| Model {
        viscosity,
        ..Model::fluid(
            Kernel::new(KernelName::CubicSpline, 2).unwrap(),
            1.2,
            LinearEos {
                c: 1.0,
                rho0,
                sigma0: -0.1 * rho0,
            },
            DensityForm::Summation,
        )
    }
}

#[test]
fn generic_kick_drift_kick_equals_the_fused_step_with_summation_density() {
    let d = fused_against_generic(summation_fluid(None), 20, 0.05);
    assert!(d < FUSED_TOLERANCE, "fused and generic differ by {d:e}");
}

/// With artificial viscosity the force depends on the velocity, and kick-drift-kick kicks
/// with forces at lagged velocities: the fused step at `v^{n−½}` and `v^{n+½}` for both half
/// kicks, the generic one at `v^n` and `v^{n+½}`. Each lag changes a half kick by
/// `O(Δt)·Δt/2`, so both are first order in the viscous force and differ at first order: the
/// difference over a fixed time halves with Δt (the ratio within [1.8, 2.2], the next term
/// being relatively O(Δt) ≈ 4 %); were they equal, or both second order, it would fall by 4.
#[test]
fn with_viscosity_generic_and_fused_kick_drift_kick_differ_at_first_order() {
    let viscous = summation_fluid(Some(ArtificialViscosity {
        alpha: 1.0,
        beta: 2.0,
    }));
    let d: Vec<f64> = [0.04, 0.02]
        .iter()
        .map(|&dt| fused_against_generic(viscous, (0.8 / dt) as usize, dt))
        .collect();
    let ratio = d[0] / d[1];
    assert!(d[0] > 1e-9, "the viscous steps are equal: {d:?}");
    assert!(
        (1.8..=2.2).contains(&ratio),
        "differences {d:?}, ratio {ratio}"
    );
}

#[test]
fn generic_kick_drift_kick_equals_the_fused_step_with_continuity_density_and_elasticity() {
    let model = |rho0: f64| Model {
        elastic: Some(Elastic {
            youngs_modulus: 1.0,
            poisson_ratio: 0.3,
        }),
        ..Model::fluid(
            Kernel::new(KernelName::WendlandC2, 2).unwrap(),
            1.3,
            LinearEos {
                c: 1.0,
                rho0,
                sigma0: 0.05 * rho0,
            },
            DensityForm::Continuity,
        )
    };
    let d = fused_against_generic(model, 20, 0.05);
    assert!(d < FUSED_TOLERANCE, "fused and generic differ by {d:e}");
}

/// The largest |λ| of one step at θ = ωΔt, derived independently of `crate::integrator` from
/// each integrator's map on `ẍ = −ω²x` (docs/conventions.md):
/// - symplectic Euler, kick-drift-kick, drift-kick-drift and Monaghan's predictor–corrector
///   have `det G = 1`, `tr G = 2 − θ²`: `|λ| = 1` for θ ≤ 2, else `(θ² − 2 + √(θ²(θ² − 4)))/2`;
/// - rk4 multiplies the complex amplitude by the Taylor polynomial `R(iθ)`,
///   `|R|² = 1 − θ⁶/72 + θ⁸/576`;
/// - rk2 and epec (midpoint rules): `|R|² = 1 + θ⁴/4`.
fn closed_form_growth(name: IntegratorName, theta: f64) -> f64 {
    let t2 = theta * theta;
    match name {
        IntegratorName::SymplecticEuler
        | IntegratorName::KickDriftKick
        | IntegratorName::DriftKickDrift
        | IntegratorName::PredictorCorrector => {
            if theta <= 2.0 {
                1.0
            } else {
                0.5 * (t2 - 2.0 + (t2 * (t2 - 4.0)).sqrt())
            }
        }
        IntegratorName::Rk4 => (1.0 - t2.powi(3) / 72.0 + t2.powi(4) / 576.0).sqrt(),
        IntegratorName::Rk2 | IntegratorName::Epec => (1.0 + t2 * t2 / 4.0).sqrt(),
    }
}

/// The critical θ: 2 for the first four (tr G = −2), 2√2 for rk4 (|R|² = 1 at θ² = 8).
fn closed_form_critical(name: IntegratorName) -> Option<f64> {
    match name {
        IntegratorName::Rk4 => Some(8f64.sqrt()),
        IntegratorName::Rk2 | IntegratorName::Epec => None,
        _ => Some(2.0),
    }
}

/// Every integrator on the cubic-spline chain (q = 0.8, s = −0.1: no neighbour on a knot, no
/// mode growing): the solver's growth per step against the closed form at the measured θ.
/// Tolerance 1e-5: the fit resolves |λ| to about 1e-9 (round-off of positions over the seed
/// amplitude), the nonlinear terms change it by (kA)² < 1e-7 at A ≤ 1e-4 Δx; a wrong stage
/// weight changes |λ| at 1.01 of the limit by more than 1e-2.
#[test]
fn every_integrator_is_stable_below_its_limit_and_grows_above_it_as_the_closed_form() {
    for name in IntegratorName::ALL {
        let r = confirm_step_limit(&StepLimitSpec {
            kernel: KernelName::CubicSpline,
            lattice: LatticeName::Chain,
            spacing: 0.8,
            stress: -0.1,
            cells: 16,
            integrator: name,
        })
        .expect("a stable stress");
        let expected = closed_form_critical(name);
        match (r.critical_omega_dt, expected) {
            (Some(a), Some(b)) => assert!((a - b).abs() < 1e-12, "{name}: θ_c {a} vs {b}"),
            (None, None) => {}
            other => panic!("{name}: critical θ {other:?}"),
        }
        assert_eq!(r.runs.len(), if expected.is_some() { 2 } else { 1 });
        for run in &r.runs {
            let want = closed_form_growth(name, run.omega_dt);
            let got = run.measured_growth_per_step;
            assert!(
                (got - want).abs() < 1e-5,
                "{name} at ωΔt = {}: measured {got}, closed form {want}",
                run.omega_dt
            );
            // Stable below the limit, growing above it (and rk2/epec always growing).
            let should_grow = run.fraction.is_none_or(|f| f > 1.0);
            assert_eq!(run.stable, !should_grow, "{name} at {:?}", run.fraction);
        }
    }
}

#[test]
fn the_step_limit_is_refused_where_a_mode_grows() {
    let e = confirm_step_limit(&StepLimitSpec {
        kernel: KernelName::CubicSpline,
        lattice: LatticeName::Chain,
        spacing: 0.8,
        stress: 0.3,
        cells: 16,
        integrator: IntegratorName::Rk4,
    })
    .unwrap_err();
    assert!(matches!(e, ConfirmError::NotStable { .. }), "{e}");
}

fn write_scene(name: &str, text: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = fresh("solver_integrators", name);
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    (path, dir.join("out"))
}

/// The seeded mode's measured growth rate of a chain scene run with `integrator`.
fn scene_growth(integrator: Option<&str>) -> f64 {
    let text = match integrator {
        Some(i) => {
            CHAIN_SCENE.replace("end = 2.0\n", &format!("end = 2.0\nintegrator = \"{i}\"\n"))
        }
        None => CHAIN_SCENE.to_string(),
    };
    let (path, out) = write_scene(integrator.unwrap_or("default"), &text);
    let o = sphstab(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["integrator"],
        integrator.unwrap_or("kick-drift-kick"),
        "{summary}"
    );
    summary["measured_growth_rate"]
        .as_f64()
        .expect("a growing mode")
}

/// `time.integrator` selects the integrator: rk4 and the default kick-drift-kick measure the
/// same growth rate of the seeded mode, to their time errors at γΔt ≈ 0.02 (relative
/// (γΔt)²/24 ≈ 2e-5 for the leapfrog), far inside 1e-3; a scene whose integrator were ignored
/// would still pass this, so the summary's `integrator` is checked too.
#[test]
fn a_scene_runs_the_integrator_it_names() {
    let kdk = scene_growth(None);
    let rk4 = scene_growth(Some("rk4"));
    assert!(
        ((rk4 - kdk) / kdk).abs() < 1e-3,
        "rk4 {rk4} vs kick-drift-kick {kdk}"
    );
}

#[test]
fn a_scene_with_an_unknown_integrator_or_xsph_off_kick_drift_kick_is_refused() {
    let cases = [
        (
            "unknown",
            CHAIN_SCENE.replace("end = 2.0\n", "end = 2.0\nintegrator = \"leapfrog\"\n"),
            "time.integrator: unknown integrator",
        ),
        (
            "xsph",
            CHAIN_SCENE.replace("end = 2.0\n", "end = 2.0\nintegrator = \"rk2\"\n")
                + "\n[effects]\nxsph = 0.5\n",
            "effects.xsph",
        ),
    ];
    for (name, text, message) in cases {
        let (path, out) = write_scene(name, &text);
        let o = sphstab(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(message), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: {err}");
        assert!(!out.exists(), "{name}: the refused scene wrote {out:?}");
    }
}

#[test]
fn confirm_step_limit_reports_its_json_keys_and_refuses_a_growing_stress() {
    let o = sphstab(&[
        "confirm",
        "--step-limit",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "0.8",
        "--stress",
        "-0.1",
        "--integrator",
        "drift-kick-drift",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["integrator"], "drift-kick-drift");
    assert!((j["critical_omega_dt"].as_f64().unwrap() - 2.0).abs() < 1e-12);
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for (run, fraction) in runs.iter().zip([0.99, 1.01]) {
        assert_eq!(run["fraction"].as_f64(), Some(fraction));
        assert_eq!(run["stable"].as_bool(), Some(fraction < 1.0));
        let theta = run["omega_dt"].as_f64().unwrap();
        assert!((theta - 2.0 * fraction).abs() < 1e-12, "{run}");
        let want = closed_form_growth(IntegratorName::DriftKickDrift, theta);
        let (p, m) = (
            run["predicted_growth_per_step"].as_f64().unwrap(),
            run["measured_growth_per_step"].as_f64().unwrap(),
        );
        assert!((p - want).abs() < 1e-12, "predicted {p} vs {want}");
        assert!((m - want).abs() < 1e-5, "measured {m} vs {want}");
    }
    for key in ["k", "omega2", "stable_dt"] {
        assert!(!j[key].is_null(), "missing {key}: {j}");
    }

    let o = sphstab(&[
        "confirm",
        "--step-limit",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "0.8",
        "--stress",
        "0.3",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--stress"), "{err}");
}
