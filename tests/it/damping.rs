//! The artificial viscosity's damping in the analysis: the matrix C(k) against a hand value and
//! the solver's own accelerations, the state-space rates against the damped oscillator's
//! closed form, the damped amplification against the integrator's map written out by hand, and
//! the CLI's `--viscosity`.

use std::f64::consts::PI;

use sphstab::integrator::IntegratorName;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, dot};
use sphstab::scheme::{ArtificialViscosity, DensityForm, LinearEos};
use sphstab::solver::lattice_block::periodic_block;
use sphstab::solver::model::Model;
use sphstab::solver::simulation::Simulation;
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::integrators::{amplification_moduli, state_space_rates};

use crate::common::binary::sphstab;

fn dispersion(kernel: KernelName, lattice: LatticeName, q: f64) -> LatticeDispersion {
    let k = Kernel::new(kernel, lattice.dim()).unwrap();
    LatticeDispersion::new(&k, &Lattice::new(lattice), q).unwrap()
}

/// The cubic-spline chain at q = 1: one neighbour each side at r = h with
/// `W'(1) = σ₁ · (−¾)(2 − 1)² = −½` (σ₁ = 2/3), the next at r = 2h where W' = 0, and
/// `ρ0 = m(W(0) + 2W(1)) = (2/3)(1 + ½) = 1 = m`. At k = π, 1 − cos π = 2, so with both
/// neighbours `C = α (m/ρ0) · 2 · (½ · 1/(1 + 0.01)) · 2 = 2α/1.01`.
#[test]
fn the_cubic_chain_damping_at_the_zone_boundary_is_the_hand_value() {
    let d = dispersion(KernelName::CubicSpline, LatticeName::Chain, 1.0);
    let alpha = 0.7;
    let c = d.viscous_damping(&[PI, 0.0, 0.0], alpha)[0][0];
    let hand = 2.0 * alpha / 1.01;
    assert!((c - hand).abs() < 1e-14, "C = {c}, by hand {hand}");
    // No damping of a uniform motion (k = 0).
    assert_eq!(d.viscous_damping(&[0.0; 3], alpha)[0][0], 0.0);
}

/// C(k) against the solver: on a periodic 12 × 12 square block at rest on its lattice, the
/// velocities `±ε V cos(k·R_j)` give accelerations whose difference is linear in ε: for each
/// pair the switched viscosity acts at `+ε` or at `−ε` but not both, and its linear term is odd
/// in the velocity, so `a(εV) − a(−εV) = −ε C V cos(k·R_i)` exactly (the pressure forces do
/// not depend on v and cancel). β = 0: its term, quadratic, would add O(ε) relative (2.6e-6 at
/// β = 1.5, ε = 1e-6). Tolerance 1e-9 relative to |C V|: the round-off of O(1) sums over
/// ε = 1e-6 is 1e-10.
#[test]
fn the_damping_matrix_is_the_solvers_viscosity_linearised() {
    let (q, cells, alpha) = (0.8, 12usize, 0.9);
    let d = dispersion(KernelName::CubicSpline, LatticeName::Square, q);
    let k = [
        2.0 * PI * 2.0 / cells as f64,
        2.0 * PI * 5.0 / cells as f64,
        0.0,
    ];
    let vdir = [0.6, 0.8, 0.0];
    let c = d.viscous_damping(&k, alpha);
    let cv = [
        c[0][0] * vdir[0] + c[0][1] * vdir[1],
        c[1][0] * vdir[0] + c[1][1] * vdir[1],
    ];
    let eps = 1e-6;
    let accel = |sign: f64| {
        let mut block = periodic_block(LatticeName::Square, [cells; 3], q);
        for (v, r) in block.particles.v.iter_mut().zip(&block.sites) {
            let phase = (dot(&k, r) / q).cos();
            for a in 0..2 {
                v[a] = sign * eps * vdir[a] * phase;
            }
        }
        let model = Model {
            viscosity: Some(ArtificialViscosity { alpha, beta: 0.0 }),
            ..Model::fluid(
                Kernel::new(KernelName::CubicSpline, 2).unwrap(),
                1.0,
                LinearEos {
                    c: 1.0,
                    rho0: d.rho0(),
                    sigma0: 0.0,
                },
                DensityForm::Summation,
            )
        };
        let sim = Simulation::new(block.particles, block.domain, model).unwrap();
        (sim.accelerations().to_vec(), block.sites)
    };
    let (plus, sites) = accel(1.0);
    let (minus, _) = accel(-1.0);
    let scale = cv[0].hypot(cv[1]);
    assert!(
        scale > 0.1,
        "a mode that the viscosity damps: |CV| = {scale}"
    );
    let mut worst: f64 = 0.0;
    for ((p, m), r) in plus.iter().zip(&minus).zip(&sites) {
        let phase = (dot(&k, r) / q).cos();
        for a in 0..2 {
            let from_solver = (p[a] - m[a]) / eps;
            worst = worst.max((from_solver + cv[a] * phase).abs() / scale);
        }
    }
    assert!(worst < 1e-9, "solver against C(k)V: {worst:e} relative");
}

/// The damped oscillator `ü = −ω² u − C u̇` has `λ = −C/2 ± i√(ω² − C²/4)` when underdamped:
/// both modes' damping rate is C/2 and their frequency √(ω² − C²/4). Checked on the cubic chain
/// at q = 0.8, s = −0.1, k = π (ω² from D(k)), α = 0.1; tolerance 1e-12 (a 2 × 2 eigen-solve).
#[test]
fn the_state_space_rates_are_the_damped_oscillators() {
    let d = dispersion(KernelName::CubicSpline, LatticeName::Chain, 0.8);
    let k = [PI, 0.0, 0.0];
    let dm = d.modal(&k).at_stress(-0.1);
    let c = d.viscous_damping(&k, 0.1);
    let (w2, cc) = (dm[0][0], c[0][0]);
    assert!(w2 > cc * cc / 4.0, "underdamped: ω² {w2}, C {cc}");
    let rates = state_space_rates(&dm, Some(&c), 1).unwrap();
    for (rate, freq) in rates {
        assert!(
            (rate - cc / 2.0).abs() < 1e-12,
            "rate {rate} vs {}",
            cc / 2.0
        );
        let f = (w2 - cc * cc / 4.0).sqrt();
        assert!((freq - f).abs() < 1e-12, "frequency {freq} vs {f}");
    }
}

/// The largest |λ| of a real 2 × 2 matrix `[[a, b], [c, d]]`.
fn spectral_radius(m: [[f64; 2]; 2]) -> f64 {
    let t = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = t * t - 4.0 * det;
    if disc < 0.0 {
        det.sqrt()
    } else {
        0.5 * (t.abs() + disc.sqrt())
    }
}

/// Kick-drift-kick on `ü = −ω²u − C u̇`, written out: `v½ = v + (Δt/2) a(u, v)`,
/// `u' = u + Δt v½`, `v' = v½ + (Δt/2) a(u', v½)`, columns from (1, 0) and (0, 1); symplectic
/// Euler `v' = v + Δt a(u, v)`, `u' = u + Δt v'`. The analysis' damped growth per step equals
/// their spectral radius to 1e-13 at steps below and above the damped limit.
#[test]
fn the_damped_amplification_is_the_integrators_map() {
    let d = dispersion(KernelName::CubicSpline, LatticeName::Chain, 0.8);
    let k = [PI, 0.0, 0.0];
    let dm = d.modal(&k).at_stress(-0.1);
    let c = d.viscous_damping(&k, 0.5);
    let (w2, cc) = (dm[0][0], c[0][0]);
    let a = |u: f64, v: f64| -w2 * u - cc * v;
    let kdk = |dt: f64, u: f64, v: f64| {
        let vh = v + 0.5 * dt * a(u, v);
        let u1 = u + dt * vh;
        (u1, vh + 0.5 * dt * a(u1, vh))
    };
    let se = |dt: f64, u: f64, v: f64| {
        let v1 = v + dt * a(u, v);
        (u + dt * v1, v1)
    };
    for dt in [0.3, 0.9, 1.2, 1.6] {
        for (name, map) in [
            (
                IntegratorName::KickDriftKick,
                &kdk as &dyn Fn(f64, f64, f64) -> (f64, f64),
            ),
            (IntegratorName::SymplecticEuler, &se),
        ] {
            let (c0, c1) = (map(dt, 1.0, 0.0), map(dt, 0.0, 1.0));
            let hand = spectral_radius([[c0.0, c1.0], [c0.1, c1.1]]);
            let got = amplification_moduli(name, &dm, Some(&c), 1, dt).unwrap()[0];
            assert!(
                (got - hand).abs() < 1e-13,
                "{name} Δt = {dt}: {got} vs {hand}"
            );
        }
    }
}

#[test]
fn dispersion_viscosity_reports_damping_and_refuses_bad_input() {
    let o = sphstab(&[
        "dispersion",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--k",
        "3.141592653589793",
        "--viscosity",
        "1",
        "--dt",
        "0.5",
        "--integrator",
        "symplectic-euler",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["viscosity"].as_f64(), Some(1.0));
    // ω² = 0 at s = 0 (the chain at q = 1): rates 0 and C = 2/1.01; symplectic Euler's
    // eigenvalues 1 and 1 − CΔt; stable while 1 − CΔt ≥ −1, Δt ≤ 2/C = 1.01.
    let rates: Vec<f64> = j["damping_rate"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let cc = 2.0 / 1.01;
    assert!(
        rates[0].abs() < 1e-12 && (rates[1] - cc).abs() < 1e-12,
        "{rates:?}"
    );
    assert_eq!(j["frequency"].as_array().unwrap().len(), 2);
    let amp = j["amplification"].as_array().unwrap();
    assert!(
        (amp[1].as_f64().unwrap() - (1.0 - 0.5 * cc)).abs() < 1e-12,
        "{amp:?}"
    );
    let limit = j["stable_dt_damped"].as_f64().unwrap();
    assert!((limit - 1.01).abs() < 1e-8, "stable_dt_damped {limit}");

    for (args, needle) in [
        (vec!["--viscosity", "11"], "--viscosity"),
        (
            vec!["--viscosity", "1", "--method", "linearised"],
            "--viscosity need --method closed-form",
        ),
    ] {
        let mut all = vec![
            "dispersion",
            "--kernel",
            "cubic-spline",
            "--spacing",
            "1",
            "--k",
            "1",
        ];
        all.extend(args);
        let o = sphstab(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "{err}");
    }
}

/// The switched viscosity is exactly linear on the chain's k = π mode: particle i moves
/// against each odd neighbour (even shells move with it and do not contribute), and of the two
/// neighbours ±n of an odd shell exactly one approaches, whatever the amplitude. So each
/// particle feels half the unswitched force, `ü = −ω²u − (C/2)u̇`, and the solver's growth
/// per step is the analysis' damped amplification with C/2. Cubic-spline chain, q = 0.8,
/// s = −0.1, 16 cells, α = 0.2, β = 0 (the β term is O(A) relative, 1e-6 at A = 1e-6 Δx),
/// ωΔt = 0.3; symplectic Euler and rk4 through the generic stepper, which take the force at
/// the stage's velocity as the analysis does. Tolerance 1e-7: the fit resolves |λ| to ~1e-9;
/// the full C (unswitched) would be 1e-2 off.
#[test]
fn the_solvers_switched_viscosity_damps_the_chains_zone_boundary_mode_with_half_of_c() {
    use sphstab::confirm::step_limit::fitted_growth;
    use sphstab::solver::lattice_block::Mode;
    let (q, cells, s, alpha) = (0.8, 16usize, -0.1, 0.2);
    let disp = dispersion(KernelName::CubicSpline, LatticeName::Chain, q);
    let k = [PI, 0.0, 0.0];
    let dm = disp.modal(&k).at_stress(s);
    let c = disp.viscous_damping(&k, alpha);
    let half = [[0.5 * c[0][0], 0.0, 0.0], [0.0; 3], [0.0; 3]];
    let omega = dm[0][0].sqrt();
    let dt = 0.3 / omega;
    for name in [IntegratorName::SymplecticEuler, IntegratorName::Rk4] {
        let mut block = periodic_block(LatticeName::Chain, [cells; 3], q);
        let mode = Mode {
            k,
            e: [1.0, 0.0, 0.0],
            dx: q,
        };
        let a0 = 1e-6 * q;
        mode.seed(&mut block, a0, 0.0);
        let model = Model {
            viscosity: Some(ArtificialViscosity { alpha, beta: 0.0 }),
            integrator: name,
            ..Model::fluid(
                Kernel::new(KernelName::CubicSpline, 1).unwrap(),
                1.0,
                LinearEos {
                    c: 1.0,
                    rho0: disp.rho0(),
                    sigma0: s * disp.rho0(),
                },
                DensityForm::Summation,
            )
        };
        let sites = block.sites.clone();
        let mut sim = Simulation::new(block.particles, block.domain, model).unwrap();
        let mut history = Vec::new();
        for _ in 0..60 {
            let a = mode.amplitude(&sim.particles, &sim.domain, &sites);
            let b = mode.velocity_amplitude(&sim.particles, &sites);
            history.push([a, b / omega]);
            sim.step(dt).unwrap();
        }
        let measured = fitted_growth(&history);
        let switched = amplification_moduli(name, &dm, Some(&half), 1, dt).unwrap()[0];
        let full = amplification_moduli(name, &dm, Some(&c), 1, dt).unwrap()[0];
        eprintln!("{name}: measured {measured}, with C/2 {switched}, with C {full}");
        assert!(
            (measured - switched).abs() < 1e-7,
            "{name}: measured {measured}, analysis with C/2 {switched}, with C {full}"
        );
        assert!(
            (measured - full).abs() > 1e-3,
            "{name}: {measured} vs {full}"
        );
    }
}
