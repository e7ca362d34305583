//! Claims about the elastic solid, the artificial stress, bodies and the effect switches of the
//! solver, and the paper's solid case (the colliding rings).
//!
//! Independent truths used: the closed-form rotation `R S Rᵀ` of a stress under rigid spin (the
//! Jaumann rate must reproduce it), Hooke's law under a uniform strain rate, the principal-axis
//! definition of the artificial stress recomputed with nalgebra's eigen-solver, lattice moments
//! summed here, pairwise antisymmetry (momentum conservation), the fluid analysis' D(k) for the
//! 1D bar (equivalent to first order), and PySPH's own particle count for the rings.

#![allow(clippy::needless_range_loop)]

use sphstab::confirm::{ConfirmSpec, confirm, sweep_stress};
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::LatticeName;
use sphstab::scene::run::run_scene;
use sphstab::scene::{Geometry, Scene, Step};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::scheme::{ArtificialStress, DensityForm, Elastic, Mat3, MomentumName};
use sphstab::solver::neighbours::NeighbourList;
use sphstab::solver::particles::{Domain, Particles};
use sphstab::solver::rhs::velocity_gradient;

use crate::common::Rng;

fn rubber() -> Elastic {
    Elastic {
        youngs_modulus: 1e7,
        poisson_ratio: 0.3975,
    }
}

fn max_diff(a: &Mat3, b: &Mat3) -> f64 {
    (0..3)
        .flat_map(|i| (0..3).map(move |j| (a[i][j] - b[i][j]).abs()))
        .fold(0.0, f64::max)
}

/// Under a rigid spin ω the Jaumann rate must carry a stress along with the body:
/// `S(t) = R(ωt) S0 R(ωt)ᵀ`. Integrating `dS/dt` (RK4, 2000 steps over a third of a turn) must
/// reproduce the closed form to the RK4 truncation, ~(Δθ)⁴ ≈ 1e-13 relative; 1e-10 is the bound.
#[test]
fn the_jaumann_rate_rotates_a_stress_with_a_rigid_spin() {
    let e = rubber();
    let omega = 3.0;
    // v = ω ẑ × x: ∂v_x/∂y = −ω, ∂v_y/∂x = ω (no strain, so Hooke adds nothing).
    let mut g = [[0.0; 3]; 3];
    g[0][1] = -omega;
    g[1][0] = omega;
    let s0: Mat3 = [
        [2.0e5, 7.0e4, 0.0],
        [7.0e4, -1.0e5, 0.0],
        [0.0, 0.0, -1.0e5],
    ];
    let t_end = std::f64::consts::PI / 3.0 / omega;
    let n = 2000;
    let dt = t_end / n as f64;
    let f = |s: &Mat3| e.stress_rate(2, &g, s);
    let axpy = |s: &Mat3, k: &Mat3, a: f64| -> Mat3 {
        std::array::from_fn(|i| std::array::from_fn(|j| s[i][j] + a * k[i][j]))
    };
    let mut s = s0;
    for _ in 0..n {
        let k1 = f(&s);
        let k2 = f(&axpy(&s, &k1, 0.5 * dt));
        let k3 = f(&axpy(&s, &k2, 0.5 * dt));
        let k4 = f(&axpy(&s, &k3, dt));
        s = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                s[i][j] + dt / 6.0 * (k1[i][j] + 2.0 * k2[i][j] + 2.0 * k3[i][j] + k4[i][j])
            })
        });
    }
    let (sn, cs) = (omega * t_end).sin_cos();
    let r = [[cs, -sn, 0.0], [sn, cs, 0.0], [0.0, 0.0, 1.0]];
    let want: Mat3 = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            (0..3)
                .map(|k| (0..3).map(|l| r[i][k] * s0[k][l] * r[j][l]).sum::<f64>())
                .sum()
        })
    });
    let err = max_diff(&s, &want);
    assert!(
        err < 1e-10 * 2.0e5,
        "rotated stress off by {err:e}: {s:?} vs {want:?}"
    );
}

/// Hooke's law under a uniform strain rate (S = 0): `dS/dt = 2G(ε̇ − ⅓ tr ε̇ I)` with
/// `G = E/(2(1 + ν))`, traceless; a 1D bar gets `E ∂v/∂x`. Exact arithmetic up to round-off.
#[test]
fn hookes_law_gives_the_deviatoric_rate_of_a_uniform_strain_rate() {
    let e = rubber();
    let g_mod = 1e7 / (2.0 * 1.3975);
    let grad: Mat3 = [[1.0, 0.4, 0.0], [0.2, -0.5, 0.0], [0.0, 0.0, 0.0]];
    let rate = e.stress_rate(2, &grad, &[[0.0; 3]; 3]);
    let tr = 0.5 / 3.0;
    let want: Mat3 = [
        [2.0 * g_mod * (1.0 - tr), 2.0 * g_mod * 0.3, 0.0],
        [2.0 * g_mod * 0.3, 2.0 * g_mod * (-0.5 - tr), 0.0],
        [0.0, 0.0, 2.0 * g_mod * (-tr)],
    ];
    assert!(max_diff(&rate, &want) < 1e-15 * 1e7, "{rate:?} vs {want:?}");
    let trace = rate[0][0] + rate[1][1] + rate[2][2];
    assert!(trace.abs() < 1e-15 * 1e7, "trace {trace}");
    let bar = e.stress_rate(1, &grad, &[[0.0; 3]; 3]);
    assert_eq!(bar[0][0], 1e7);
    assert_eq!(e.wave_speed(1, 2.0), (1e7f64 / 2.0).sqrt());
    let k: f64 = 1e7 / (3.0 * (1.0 - 2.0 * 0.3975));
    assert!((e.bulk_sound_speed(2, 1.0) - k.sqrt()).abs() < 1e-12 * k.sqrt());
}

/// The artificial stress from its definition, recomputed here with nalgebra's eigen-solver:
/// principal stresses in tension get `−ε σ'/ρ²`, compressive ones nothing, rotated back. The
/// solver's 2D closed form must agree to round-off (1e-12 of |σ|/ρ²); R shares σ's principal
/// axes (commutes with it); isotropic tension gives the scalar `−εσ/ρ²`, compression zero.
#[test]
fn artificial_stress_acts_on_the_tensile_principal_stresses_only() {
    let a = ArtificialStress {
        epsilon: 0.3,
        n: 4,
        spacing: 1.0,
    };
    let mut rng = Rng(5);
    for _ in 0..200 {
        let (sxx, syy, sxy) = (
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        );
        let rho = rng.range(0.5, 2.0);
        let sigma: Mat3 = [[sxx, sxy, 0.0], [sxy, syy, 0.0], [0.0, 0.0, 0.0]];
        let m = nalgebra::Matrix2::new(sxx, sxy, sxy, syy).symmetric_eigen();
        let mut want = [[0.0; 3]; 3];
        for k in 0..2 {
            let l = m.eigenvalues[k];
            let r = if l > 0.0 { -0.3 * l / (rho * rho) } else { 0.0 };
            let v = m.eigenvectors.column(k);
            for i in 0..2 {
                for j in 0..2 {
                    want[i][j] += r * v[i] * v[j];
                }
            }
        }
        let got = a.tensor(2, &sigma, rho);
        let scale = 4.0 / (rho * rho);
        assert!(max_diff(&got, &want) < 1e-12 * scale, "{got:?} vs {want:?}");
        let got3 = a.tensor(3, &sigma, rho);
        assert!(max_diff(&got3, &want) < 1e-12 * scale, "3D path {got3:?}");
        let commutator: f64 = (0..2)
            .flat_map(|i| (0..2).map(move |j| (i, j)))
            .map(|(i, j)| {
                (0..2)
                    .map(|k| got[i][k] * sigma[k][j] - sigma[i][k] * got[k][j])
                    .sum::<f64>()
                    .abs()
            })
            .fold(0.0, f64::max);
        assert!(commutator < 1e-12 * scale * 2.0, "[R, σ] = {commutator:e}");
    }
    let iso = a.tensor(2, &[[0.5, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0; 3]], 2.0);
    assert!((iso[0][0] + 0.3 * 0.5 / 4.0).abs() < 1e-16 && iso[0][1] == 0.0);
    assert_eq!(a.isotropic(0.5, 2.0), -0.3 * 0.5 / 4.0);
    assert_eq!(a.isotropic(-0.5, 2.0), 0.0);
    assert_eq!(a.pair_factor(0.5, 4.0), 16.0);
}

/// A square patch of 21 × 21 particles (Δx = 1, h = 1.5) with the linear velocity field
/// `v = L x`: the SPH gradient at the centre must be `L M` with M the lattice moment
/// `Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij`, summed here (equal to round-off), and for the square
/// lattice `M = m I` with m within 1e-2 of 1 (the kernel's discrete first moment at h = 1.5 Δx:
/// 1.0067 for the cubic spline, the lattice-sum error of SPH's gradient at this spacing).
#[test]
fn the_sph_velocity_gradient_of_a_linear_field_is_the_lattice_moment_times_the_gradient() {
    let n = 21;
    let kern = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let h = 1.5;
    let l = [[0.3, -0.7], [1.1, 0.2]];
    let mut p = Particles::empty(2);
    for iy in 0..n {
        for ix in 0..n {
            let x = [ix as f64, iy as f64, 0.0];
            p.v.push([
                l[0][0] * x[0] + l[0][1] * x[1],
                l[1][0] * x[0] + l[1][1] * x[1],
                0.0,
            ]);
            p.x.push(x);
            p.m.push(1.0);
            p.rho.push(1.0);
            p.sigma.push(0.0);
        }
    }
    let dom = Domain {
        dim: 2,
        length: [n as f64; 3],
        periodic: [false; 3],
    };
    let nl = NeighbourList::build_for(&p, &dom, &kern, h);
    let g = velocity_gradient::<2>(&p, &nl);
    let c = (n / 2) * n + n / 2;
    let mut moment = [[0.0; 2]; 2];
    for j in 0..p.len() {
        let d = [p.x[c][0] - p.x[j][0], p.x[c][1] - p.x[j][1]];
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if j == c || r >= 2.0 * h {
            continue;
        }
        let dwr = kern.radial(r, h).dw / r;
        for a in 0..2 {
            for b in 0..2 {
                moment[a][b] += -d[a] * dwr * d[b];
            }
        }
    }
    for a in 0..2 {
        for b in 0..2 {
            let want: f64 = (0..2).map(|k| l[a][k] * moment[k][b]).sum();
            assert!(
                (g[c][a][b] - want).abs() < 1e-13,
                "∇v[{a}][{b}] {} vs {want}",
                g[c][a][b]
            );
        }
    }
    assert!(moment[0][1].abs() < 1e-15 && (moment[0][0] - moment[1][1]).abs() < 1e-15);
    assert!((moment[0][0] - 1.0).abs() < 1e-2, "m = {}", moment[0][0]);
}

fn scene(text: &str) -> Scene {
    Scene::parse(text, "test scene").unwrap_or_else(|e| panic!("{e}"))
}

/// A jittered solid disc with random velocities, artificial viscosity and artificial stress:
/// every pair term is antisymmetric (`m_i m_j (T_i + T_j + f^n(R_i + R_j) − Π_ij)·∇W`), so the
/// total momentum stays at its initial value to round-off: relative to Σ m|v|, below 1e-13 per
/// 1000 steps (sums of ~30 terms of O(1) per particle, a few ulps each step).
#[test]
fn a_jittered_solid_body_conserves_linear_momentum_to_round_off() {
    let sc = scene(
        r#"kernel = "cubic-spline"
[lattice]
name = "square"
h_over_dx = 1.3
dx = 1.0
[[body]]
shape = "disc"
centre = [0.0, 0.0]
radius = 9.0
velocity = [0.02, -0.01]
[material]
kind = "solid"
youngs_modulus = 1.0
poisson_ratio = 0.3
stress = 0.05
[initial]
jitter = 0.1
seed = 3
[effects]
density = "continuity"
viscosity = { alpha = 1.0, beta = 1.0 }
artificial_stress = { epsilon = 0.3 }
[time]
dt = 0.02
end = 20.0
"#,
    );
    let mut run = sc.start().expect("finite");
    let mut rng = Rng(9);
    for v in &mut run.sim.particles.v {
        v[0] += rng.range(-0.05, 0.05);
        v[1] += rng.range(-0.05, 0.05);
    }
    let p = &run.sim.particles;
    let scale: f64 =
        p.v.iter()
            .zip(&p.m)
            .map(|(v, m)| m * (v[0] * v[0] + v[1] * v[1]).sqrt())
            .sum();
    let p0 = run.sim.momentum();
    for _ in 0..1000 {
        run.sim.step(0.02).expect("finite");
    }
    let p1 = run.sim.momentum();
    let drift = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt() / scale;
    assert!(drift < 1e-13, "momentum drift {drift:e}");
    // The run did deform the body: the deviatoric stress is not zero.
    let s_max = run
        .sim
        .particles
        .dev
        .iter()
        .map(|s| s[0][1].abs())
        .fold(0.0, f64::max);
    assert!(s_max > 1e-4, "no shear stress developed ({s_max:e})");
}

const EFFECT_BASE: &str = r#"kernel = "cubic-spline"
[lattice]
name = "square"
cells = [8, 8]
spacing = 1.0
[material]
stress = -0.02
[initial]
jitter = 0.05
[time]
dt = 0.02
end = 1.0
"#;

/// Each optional effect runs only when a scene names it: the effect counters (incremented where
/// the effect's code is dispatched) stay at zero for the effects a scene leaves out and count
/// every right-hand side for the ones it names.
#[test]
fn an_effect_a_scene_does_not_name_is_never_computed() {
    let steps = 10;
    let counts = |extra: &str, material: &str| {
        let text = EFFECT_BASE
            .replace("[time]", &format!("[effects]\n{extra}\n[time]"))
            .replace("[material]\n", &format!("[material]\n{material}"));
        let mut run = scene(&text).start().expect("finite");
        for _ in 0..steps {
            run.sim.step(0.02).expect("finite");
        }
        run.sim.counts
    };
    let rhs = steps + 1;
    let plain = counts("", "");
    assert_eq!(plain.momentum, rhs);
    assert_eq!(plain.summation_density, rhs);
    assert_eq!(
        (
            plain.continuity_density,
            plain.velocity_gradient,
            plain.artificial_viscosity,
            plain.artificial_stress,
            plain.xsph,
            plain.body_force
        ),
        (0, 0, 0, 0, 0, 0),
        "{plain:?}"
    );
    let visc = counts("viscosity = { alpha = 1.0, beta = 1.0 }", "");
    assert_eq!(
        (visc.artificial_viscosity, visc.artificial_stress),
        (rhs, 0)
    );
    let art = counts("artificial_stress = { epsilon = 0.3, n = 4 }", "");
    assert_eq!((art.artificial_viscosity, art.artificial_stress), (0, rhs));
    let xsph = counts("xsph = 0.5", "");
    assert_eq!((xsph.xsph, xsph.artificial_viscosity), (steps, 0));
    let g = counts("body_force = [0.0, -0.1]", "");
    assert_eq!((g.body_force, g.xsph), (rhs, 0));
    // Continuity density: two rate passes per step (trapezoid), never a summation after t = 0.
    let cont = counts("density = \"continuity\"", "");
    assert_eq!(
        (cont.continuity_density, cont.summation_density),
        (2 * steps, 0)
    );
    // A solid adds the velocity gradient, twice per step; a fluid never runs it.
    let solid = counts(
        "density = \"continuity\"",
        "kind = \"solid\"\nyoungs_modulus = 1.0\n",
    );
    assert_eq!(solid.velocity_gradient, 2 * steps);
    assert_eq!(solid.artificial_viscosity + solid.artificial_stress, 0);
}

/// The CFL step is `C min(h/(c + max|v|), sqrt(h/max|a|))`, recomputed every step, and a CFL
/// scene ends exactly at its end time.
#[test]
fn the_cfl_step_follows_the_signal_and_force_criteria_and_ends_on_time() {
    let text = EFFECT_BASE
        .replace("dt = 0.02", "cfl = 0.3")
        .replace("[material]\n", "[material]\nsound_speed = 2.0\n")
        .replace("[initial]\n", "[initial]\nvelocity = [0.5, 0.0]\n");
    let sc = scene(&text);
    assert_eq!(sc.step, Step::Cfl(0.3));
    let mut run = sc.start().expect("finite");
    let a_max = run
        .sim
        .accelerations()
        .iter()
        .map(|a| (a[0] * a[0] + a[1] * a[1]).sqrt())
        .fold(0.0, f64::max);
    let v_max = run
        .sim
        .particles
        .v
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1]).sqrt())
        .fold(0.0, f64::max);
    let want = 0.3 * (1.0 / (2.0 + v_max)).min((1.0 / a_max).sqrt());
    assert!(
        (run.sim.cfl_step(0.3) - want).abs() < 1e-15,
        "{}",
        run.sim.cfl_step(0.3)
    );
    assert!(want < 0.3 / 2.5 + 1e-15);
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cfl_run");
    let _ = std::fs::remove_dir_all(&out);
    let summary = run_scene(&sc, "cfl", &out).expect("runs");
    assert_eq!(summary.status, "ok");
    assert!(
        (summary.time - 1.0).abs() < 1e-12,
        "ended at {}",
        summary.time
    );
    assert!(
        summary.steps >= (1.0 / want).floor() as u64,
        "{} steps",
        summary.steps
    );
    run.sim.step(want).expect("finite");
}

/// Bodies are cut from the lattice as PySPH cuts its rings (`mgrid[-ro:ro:dx]`, kept where
/// `ri² ≤ d² < ro²`): the same sites, counted here with that rule — 8796 per ring, 17 592 for the
/// two rings of the GMS scene — and a half-open box holds exactly its cells.
#[test]
fn bodies_hold_the_lattice_sites_their_shapes_contain() {
    let (ri, ro, dx) = (0.03f64, 0.04f64, 5e-4f64);
    let n = ((2.0 * ro) / dx).ceil() as usize;
    let mut own = 0;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (-ro + i as f64 * dx, -ro + j as f64 * dx);
            let d = x * x + y * y;
            if ri * ri <= d && d < ro * ro {
                own += 1;
            }
        }
    }
    assert_eq!(own, 8796);
    let rings = Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/analysis/scenes/rings.toml"
    )))
    .expect("the rings scene is valid");
    assert_eq!(rings.particle_count(), 2 * own);
    let Geometry::Bodies(b) = &rings.geometry else {
        panic!("bodies expected")
    };
    assert_eq!(b[0].velocity[0], -b[1].velocity[0]);
    let boxed = scene(
        r#"kernel = "cubic-spline"
[lattice]
name = "square"
spacing = 1.0
[[body]]
shape = "box"
lo = [0.0, 0.0]
hi = [10.0, 5.0]
[time]
dt = 0.1
end = 1.0
"#,
    );
    assert_eq!(boxed.particle_count(), 50);
}

/// The 1D elastic bar in tension: Hooke's law `dσ/dt = E ∂v/∂x` with the SPH velocity gradient
/// linearises to the fluid's D(k) with c² = E/ρ0 (scheme::elastic), so the analysis' growth
/// rate must be met within 1 % and its onset stress within 2 % (the budget of the fluid's
/// claims; the fit and leapfrog errors are as there, ~1e-5).
#[test]
fn a_1d_elastic_bar_in_tension_grows_and_goes_unstable_where_the_analysis_says() {
    let spec = ConfirmSpec {
        kernel: KernelName::CubicSpline,
        lattice: LatticeName::Chain,
        spacing: 0.6,
        cells: 20,
        momentum: MomentumName::Symmetric,
        density: DensityForm::Continuity,
        dt: None,
        mode: None,
        bar: true,
        scheme: ShapeScheme::Sph,
        artificial_stress: None,
        integrator: sphstab::integrator::IntegratorName::KickDriftKick,
        transport: None,
        smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
    };
    let r = confirm(&spec, 0.05).expect("runs");
    let rel = (r.measured_growth_rate - r.predicted_growth_rate).abs() / r.predicted_growth_rate;
    assert!(r.predicted_growth_rate > 0.0 && rel < 0.01, "{r:?}");
    let sweep = sweep_stress(&spec, &[0.0, 0.004, 0.008, 0.012, 0.016, 0.02]).expect("runs");
    let (p, s) = (
        sweep.predicted_onset.expect("onset in range"),
        sweep.simulated_onset.expect("simulated onset"),
    );
    assert!(
        (s - p).abs() < 0.02 * p,
        "bar onset: predicted {p}, simulated {s}"
    );
}

/// The paper's solid case at the coarse resolution (Δx = 1e-3, 4416 particles): without the
/// artificial stress the colliding rings clump once the rebound puts them in tension (minimum
/// pair distance below 0.5 Δx, the fracture criterion); with it they stay whole (above 0.5 Δx).
#[test]
fn rubber_rings_fracture_without_artificial_stress_and_stay_whole_with_it() {
    let root = env!("CARGO_MANIFEST_DIR");
    let min_pair = |file: &str| {
        let mut sc = Scene::load(
            &std::path::Path::new(root)
                .join("analysis/scenes")
                .join(file),
        )
        .expect("valid")
        .coarsened();
        sc.end = 8e-5;
        sc.snapshot_every = 0;
        let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(file);
        let _ = std::fs::remove_dir_all(&out);
        let s = run_scene(&sc, file, &out).expect("runs");
        assert_eq!(s.status, "ok", "{s:?}");
        assert_eq!(s.particles, 4416);
        assert!(s.momentum_drift < 1e-13, "{s:?}");
        s.min_pair_distance_over_dx.expect("pairs")
    };
    let plain = min_pair("rings_plain.toml");
    let with = min_pair("rings.toml");
    assert!(
        plain < 0.5,
        "without artificial stress: min pair {plain} Δx"
    );
    assert!(with > 0.5, "with artificial stress: min pair {with} Δx");
}

/// A 1D elastic bar as a scene file, seeded off the zone boundary (cubic spline, q = 0.6,
/// k = 0.9π on 20 cells, s = 0.05, E = 1): the analysis' rate is `c·sqrt(−ω²)` with
/// `ω² = (1 + 2s) a − s b` from the chain's lattice sums and `c = sqrt(E/ρ0)` (ρ0 the lattice's
/// summation density). The scene starts its continuity density and stress consistent with the
/// seeded positions, so the measured rate is within 1e-3 (leapfrog error γ²Δt²/24 ≈ 1e-6 and the
/// fit's ~1e-6 measured here, with margin); a uniform start adds a non-growing offset of the
/// seeded amplitude's size, 4e-3 off here.
#[test]
fn a_bar_scene_grows_at_the_analysis_rate() {
    let (q, s, k) = (0.6, 0.05, 0.9 * std::f64::consts::PI);
    let sc = scene(&format!(
        r#"kernel = "cubic-spline"
[lattice]
name = "chain"
cells = [20]
spacing = {q}
[material]
kind = "solid"
youngs_modulus = 1.0
stress = {s}
[initial]
mode = [{k}]
amplitude = 1e-8
grow = true
[effects]
density = "continuity"
[time]
dt = 0.05
end = 90.0
[output]
diagnostics_every = 5
"#
    ));
    let kern = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let disp = sphstab::stability::dispersion::LatticeDispersion::new(
        &kern,
        &sphstab::lattice::Lattice::new(LatticeName::Chain),
        q,
    )
    .unwrap();
    let (a, b) = disp.chain_modal(k);
    let w2 = (1.0 + 2.0 * s) * a - s * b;
    assert!(w2 < 0.0, "an unstable mode expected: ω² = {w2}");
    let want = (-w2).sqrt() / disp.rho0().sqrt();
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bar_scene");
    let _ = std::fs::remove_dir_all(&out);
    let summary = run_scene(&sc, "bar", &out).expect("runs");
    let gamma = summary.measured_growth_rate.expect("a fitted rate");
    assert!(
        (gamma / want - 1.0).abs() < 1e-3,
        "γ = {gamma}, analysis {want}"
    );
}
