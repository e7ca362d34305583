//! grad-h SPH (Springel & Hernquist 2002; Price 2012): the smoothing-length solve against its
//! defining equation and a finite difference, Ω against the density's h-derivative, momentum
//! conservation of the pair forces, and the dual-number linearisation of the scheme's own code
//! against the closed form of docs/schemes.md ("grad-h") on 1D, 2D and 3D lattices.

use num_dual::Dual64;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, Vec3};
use sphstab::scheme::forces::{Cloud, Continuum, Interaction, Link};
use sphstab::scheme::grad_h::{GradH, Smoothing};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::scheme::{LinearEos, MomentumName};
use sphstab::stability::grad_h::{GradHDispersion, eta_of_spacing, spacing_of_eta};
use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};

/// A jittered 2D block of `n × n` particles at spacing `dx` (deterministic jitter of 0.1 Δx,
/// masses varying by ±10 %), every pair within `radius` linked.
fn jittered_block(n: usize, dx: f64, radius: f64) -> (Vec<[f64; 3]>, Vec<f64>, Vec<Vec<Link>>) {
    let mut x = Vec::new();
    let mut m = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let t = (i * n + j) as f64;
            let jx = 0.1 * dx * (1.7 * t).sin();
            let jy = 0.1 * dx * (2.3 * t + 0.5).cos();
            x.push([i as f64 * dx + jx, j as f64 * dx + jy, 0.0]);
            m.push(dx * dx * (1.0 + 0.1 * (0.9 * t).sin()));
        }
    }
    let links = (0..x.len())
        .map(|a| {
            (0..x.len())
                .filter(|&b| {
                    let d = ((x[a][0] - x[b][0]).powi(2) + (x[a][1] - x[b][1]).powi(2)).sqrt();
                    b != a && d < radius
                })
                .map(|b| Link {
                    j: b as u32,
                    shift: [0.0; 3],
                })
                .collect()
        })
        .collect();
    (x, m, links)
}

/// `ρ_i = m_i W(0, h) + Σ_j m_j W(r_ij, h)` summed by hand with the f64 kernel (2D).
fn hand_density(
    kernel: &Kernel,
    x: &[[f64; 3]],
    m: &[f64],
    links: &[Vec<Link>],
    i: usize,
    h: f64,
) -> f64 {
    links[i].iter().fold(m[i] * kernel.w_at(0.0, h), |acc, l| {
        let j = l.j as usize;
        let r = ((x[i][0] - x[j][0]).powi(2) + (x[i][1] - x[j][1]).powi(2)).sqrt();
        acc + m[j] * kernel.w_at(r, h)
    })
}

/// The 2D cloud of a block.
fn cloud2<'a>(x: &'a [[f64; 3]], m: &'a [f64], links: &'a [Vec<Link>]) -> Cloud<'a, f64> {
    Cloud {
        dim: 2,
        x,
        m,
        links,
    }
}

fn continuum(kernel: &Kernel, eta: f64) -> Continuum {
    Continuum {
        kernel: kernel.clone(),
        h: 1.0,
        eos: LinearEos {
            c: 1.0,
            rho0: 1.0,
            sigma0: 0.3,
        },
        momentum: MomentumName::Symmetric,
        scheme: ShapeScheme::Sph,
        artificial_stress: None,
        reference: None,
        grad_h: Some(GradH { eta }),
    }
}

/// The solve satisfies its two defining equations at once: `h_i = η (m_i/ρ_i)^{1/d}` and
/// `ρ_i = Σ_j m_j W(r_ij, h_i)` (the latter summed here by hand with the f64 kernel), to
/// 1e-13 relative (a few ulps of a sum of ~30 terms, below the solve's 1e-14 step test
/// amplified by the density's h-sensitivity d ≈ 2).
#[test]
fn the_smoothing_length_solves_its_defining_equations_on_a_jittered_block() {
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let (dx, eta) = (0.8, 1.2);
    let (x, m, links) = jittered_block(8, dx, 2.0 * 2.0 * 1.0);
    let cloud = cloud2(&x, &m, &links);
    let g = GradH { eta };
    let mut checked = 0;
    for i in [0, 9, 27, 36, 63] {
        let (rho, h): (f64, f64) = g.solve(&kernel, &cloud, i, 1.0).unwrap();
        let by_eta = eta * (m[i] / rho).sqrt();
        assert!(
            (h - by_eta).abs() <= 1e-13 * h,
            "particle {i}: h {h} vs {by_eta}"
        );
        let sum = hand_density(&kernel, &x, &m, &links, i, h);
        assert!(
            (rho - sum).abs() <= 1e-13 * rho,
            "particle {i}: ρ {rho} vs {sum}"
        );
        // The corner particle's smoothing length grows (a quarter of the neighbours, but the
        // self term and the nearest weigh most), an interior one stays near η Δx.
        if i == 0 {
            assert!(h > 1.2 * eta * dx, "corner h {h}");
        }
        if i == 27 || i == 36 {
            assert!((h / (eta * dx) - 1.0).abs() < 0.1, "interior h {h}");
        }
        checked += 1;
    }
    assert_eq!(checked, 5);
}

/// The dual part of the solve is the implicit derivative `∂h_i/∂x_j`: against a central
/// difference of the f64 solve with step 1e-5 (truncation O(step²) ≈ 1e-10 of a derivative of
/// order 1, round-off 1e-16/1e-5 = 1e-11), to 1e-8.
#[test]
fn the_dual_solve_differentiates_the_smoothing_length_implicitly() {
    let kernel = Kernel::new(KernelName::QuinticSpline, 2).unwrap();
    let (x, m, links) = jittered_block(7, 0.7, 2.0 * 3.0);
    let g = GradH { eta: 1.3 };
    let (i, j, b) = (24, 25, 0);
    let solve_at = |shift: f64| -> f64 {
        let mut y = x.clone();
        y[j][b] += shift;
        let cloud = Cloud {
            dim: 2,
            x: &y,
            m: &m,
            links: &links,
        };
        g.solve::<f64>(&kernel, &cloud, i, 1.0).unwrap().1
    };
    let step = 1e-5;
    let fd = (solve_at(step) - solve_at(-step)) / (2.0 * step);
    let mut xd: Vec<[Dual64; 3]> = x.iter().map(|p| p.map(Dual64::from)).collect();
    xd[j][b].eps = 1.0;
    let cloud = Cloud {
        dim: 2,
        x: &xd,
        m: &m,
        links: &links,
    };
    let (_, h) = g.solve::<Dual64>(&kernel, &cloud, i, 1.0).unwrap();
    assert!(fd.abs() > 1e-3, "a derivative worth testing: {fd}");
    assert!(
        (h.eps - fd).abs() <= 1e-8,
        "dual {} vs difference {fd}",
        h.eps
    );
}

/// `Ω_i = 1 + h/(dρ) ∂ρ/∂h` at fixed positions: against a central difference of the density
/// summed at h ± 1e-5 (error ≈ 1e-10), to 1e-8.
#[test]
fn omega_is_one_plus_the_density_s_logarithmic_h_derivative_over_d() {
    let kernel = Kernel::new(KernelName::WendlandC2, 2).unwrap();
    let (x, m, links) = jittered_block(7, 0.7, 2.0 * 2.0);
    let cloud = cloud2(&x, &m, &links);
    let g = GradH { eta: 1.3 };
    let i = 24;
    let (rho, h): (f64, f64) = g.solve(&kernel, &cloud, i, 1.0).unwrap();
    let rho_at = |h: f64| hand_density(&kernel, &x, &m, &links, i, h);
    let step = 1e-5;
    let drho_dh = (rho_at(h + step) - rho_at(h - step)) / (2.0 * step);
    let want = 1.0 + h / (2.0 * rho) * drho_dh;
    let omega = g.omega(&kernel, &cloud, i, rho, h);
    assert!((omega - want).abs() <= 1e-8, "Ω {omega} vs {want}");
    assert!(
        (omega - 1.0).abs() > 1e-4,
        "a jittered Ω differs from 1: {omega}"
    );
}

/// The pair forces are antisymmetric: `Σ_i m_i a_i = 0` on the jittered block, to 1e-14 of
/// `Σ_i m_i |a_i|` (the pair terms cancel exactly pair by pair up to round-off).
#[test]
fn grad_h_forces_conserve_momentum() {
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let (x, m, links) = jittered_block(8, 0.8, 2.0 * 2.0);
    let cloud = cloud2(&x, &m, &links);
    let c = continuum(&kernel, 1.2);
    let rho = c.densities(&cloud).unwrap();
    let all: Vec<usize> = (0..x.len()).collect();
    let a = Interaction::Continuum(Box::new(c))
        .accelerations(&cloud, &rho, &all)
        .unwrap();
    let (mut total, mut scale) = ([0.0; 2], 0.0);
    for (ai, mi) in a.iter().zip(&m) {
        for c in 0..2 {
            total[c] += mi * ai[c];
        }
        scale += mi * (ai[0].hypot(ai[1]));
    }
    assert!(scale > 1e-3, "forces worth testing: {scale}");
    for t in total {
        assert!(t.abs() <= 1e-14 * scale, "momentum {total:?} of {scale}");
    }
}

/// The largest entry difference of two `dim × dim` matrices, over the largest entry or 1e-3
/// (the entries are of order c²/h²; where both vanish, as at the chain's zone boundary at
/// q = 1/2, the comparison is absolute).
fn relative_difference(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3], dim: usize) -> f64 {
    let (mut diff, mut size) = (0.0f64, 0.0f64);
    for r in 0..dim {
        for c in 0..dim {
            diff = diff.max((a[r][c] - b[r][c]).abs());
            size = size.max(a[r][c].abs());
        }
    }
    diff / size.max(1e-3)
}

/// The dual-number linearisation of the scheme's own code (h solved in dual arithmetic) equals
/// the closed form `D(k)` of docs/schemes.md on the chain, the square lattice and sc, for
/// three kernels, two spacings, stresses −1, 0 and 0.4 and several wavevectors, to 1e-10 of
/// the largest entry (both are exact to round-off in sums of ~10³ terms; the Newton solve
/// converges to 1e-14).
#[test]
fn the_linearisation_equals_the_closed_form_in_1d_2d_and_3d() {
    type Case<'a> = (LatticeName, &'a [KernelName], &'a [f64], &'a [Vec3]);
    let cases: [Case; 3] = [
        (
            LatticeName::Chain,
            &[
                KernelName::CubicSpline,
                KernelName::QuinticSpline,
                KernelName::WendlandC2,
            ],
            &[0.5, 0.9],
            &[
                [0.3, 0.0, 0.0],
                [1.7, 0.0, 0.0],
                [std::f64::consts::PI, 0.0, 0.0],
            ],
        ),
        (
            LatticeName::Square,
            &[KernelName::CubicSpline, KernelName::WendlandC4],
            &[0.7],
            &[[0.4, 1.1, 0.0], [std::f64::consts::PI, 0.0, 0.0]],
        ),
        (
            LatticeName::Sc,
            &[KernelName::CubicSpline],
            &[0.9],
            &[[0.5, 0.9, 1.3]],
        ),
    ];
    let mut compared = 0;
    for (lattice_name, kernels, spacings, ks) in cases {
        let lattice = Lattice::new(lattice_name);
        let dim = lattice.dim();
        for &name in kernels {
            let kernel = Kernel::new(name, dim).unwrap();
            for &q in spacings {
                for s in [-1.0, 0.0, 0.4] {
                    let closed = GradHDispersion::new(&kernel, &lattice, q, s).unwrap();
                    let choice = SchemeChoice {
                        smoothing: Smoothing::GradH,
                        ..SchemeChoice::default()
                    };
                    let dual =
                        LinearisedDispersion::continuum(&kernel, &lattice, q, s, choice).unwrap();
                    for k in ks {
                        let a = closed.matrix(k);
                        let d = dual.matrix(k);
                        let re: [[f64; 3]; 3] =
                            std::array::from_fn(|r| std::array::from_fn(|c| d[r][c].re));
                        let err = relative_difference(&a, &re, dim);
                        assert!(
                            err <= 1e-10,
                            "{lattice_name} {name} q={q} s={s} k={k:?}: {err:e}\n{a:?}\n{re:?}"
                        );
                        compared += 1;
                    }
                }
            }
        }
    }
    assert_eq!(compared, 3 * 2 * 3 * 3 + 2 * 3 * 2 + 3);
}

/// `spacing_of_eta` inverts `eta_of_spacing`, and on a fine chain η = 1/q (ρ0 = 1 to the
/// kernel's quadrature error, below 1e-6 for the cubic spline at q = 0.2).
#[test]
fn eta_and_the_spacing_are_inverse() {
    let lattice = Lattice::new(LatticeName::Chain);
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let q = spacing_of_eta(&kernel, &lattice, 1.2).unwrap();
    let eta = eta_of_spacing(&kernel, &lattice, q).unwrap();
    assert!((eta - 1.2).abs() <= 1e-12, "η {eta}");
    let fine = eta_of_spacing(&kernel, &lattice, 0.2).unwrap();
    assert!((fine * 0.2 - 1.0).abs() <= 1e-6, "η q = {}", fine * 0.2);
}

/// The solver, with each particle's h solved every step, grows the chain's fastest mode at the
/// rate grad-h's analysis predicts for the leapfrog at the run's Δt, to 1e-4 (the fit window
/// ends at 1e-4 Δx, where the quadratic terms are 1e-4 of the linear ones); grad-h's
/// prediction differs from fixed h's by more than 10 %, so the check tells the schemes apart.
#[test]
fn the_solver_grows_the_grad_h_mode_at_the_predicted_rate() {
    use sphstab::confirm::{ConfirmSpec, confirm};
    let spec = |smoothing| ConfirmSpec {
        smoothing,
        ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, 0.5, 16)
    };
    let grad = confirm(&spec(Smoothing::GradH), 0.3).unwrap();
    let fixed = confirm(&spec(Smoothing::Fixed), 0.3).unwrap();
    let err = (grad.measured_growth_rate - grad.predicted_leapfrog_rate).abs()
        / grad.predicted_leapfrog_rate;
    assert!(
        err <= 1e-4,
        "measured {} vs {}: {err:e}",
        grad.measured_growth_rate,
        grad.predicted_leapfrog_rate
    );
    assert!(
        grad.predicted_growth_rate > 1.1 * fixed.predicted_growth_rate,
        "grad-h {} vs fixed {}",
        grad.predicted_growth_rate,
        fixed.predicted_growth_rate
    );
    let eta = grad.eta.expect("grad-h reports η");
    assert!(
        (eta * 0.5 - 1.0).abs() < 0.01,
        "η {eta} on a fine chain ≈ h/Δx = 2"
    );
}

/// `modes` of a periodic square block under grad-h (the configuration's dual-number Jacobian,
/// each particle's h solved) give the lattice's fastest growth: the closed form's largest
/// rate over the block's commensurate wavevectors, to 1e-9.
#[test]
fn modes_of_a_periodic_block_equal_the_closed_form() {
    use sphstab::stability::modes::input::{LatticeBlock, from_lattice_block};
    use sphstab::stability::modes::{ModesOptions, SolvePath, modes_of};
    let (q, s, cells) = (0.7, 0.25, 8usize);
    let conf = from_lattice_block(&LatticeBlock {
        lattice: LatticeName::Square,
        kernel: KernelName::CubicSpline,
        spacing: q,
        stress: s,
        cells,
        scheme: None,
        smoothing: Smoothing::GradH,
        total_lagrangian: Default::default(),
    })
    .unwrap();
    let report = modes_of(
        &conf,
        &ModesOptions {
            top: 1,
            path: SolvePath::Auto,
        },
        &sphstab::progress::Silent,
    )
    .unwrap();
    let lattice = Lattice::new(LatticeName::Square);
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let closed = GradHDispersion::new(&kernel, &lattice, q, s).unwrap();
    let tau = std::f64::consts::TAU;
    let mut best = 0.0f64;
    for a in 0..cells {
        for b in 0..cells {
            let k = [
                tau * a as f64 / cells as f64,
                tau * b as f64 / cells as f64,
                0.0,
            ];
            let d = closed.matrix(&k);
            let (tr, det) = (d[0][0] + d[1][1], d[0][0] * d[1][1] - d[0][1] * d[1][0]);
            let low = 0.5 * tr - (0.25 * tr * tr - det).max(0.0).sqrt();
            best = best.max((-low).max(0.0).sqrt());
        }
    }
    let got = report.modes.modes[0].growth_rate;
    assert!(best > 0.1, "an unstable block: {best}");
    assert!(
        (got - best).abs() <= 1e-9 * best,
        "modes {got} vs closed form {best}"
    );
}

/// The flags refuse what grad-h does not take, with exit code 2 and a line naming the flag.
#[test]
fn grad_h_flags_refuse_what_they_do_not_take() {
    for (args, needle) in [
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--eta",
                "1.3",
                "--k",
                "1",
            ][..],
            "--eta applies to --smoothing grad-h",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--smoothing",
                "grad-h",
                "--density",
                "continuity",
                "--k",
                "1",
            ][..],
            "--density continuity",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--smoothing",
                "grad-h",
                "--eta",
                "9",
                "--k",
                "1",
            ][..],
            "[0.5, 4]",
        ),
        (
            &[
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "0.5",
                "--smoothing",
                "grad-h",
                "--eta",
                "1.2",
                "--k",
                "1",
            ][..],
            "not both",
        ),
        (
            &[
                "confirm",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "0.5",
                "--smoothing",
                "grad-h",
                "--scheme",
                "mls",
            ][..],
            "--smoothing grad-h is confirmed",
        ),
    ] {
        let out = crate::common::binary::sphstab(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// A scene with `smoothing = "grad-h"` runs (the chain in tension, its mode growing), and one
/// that pairs grad-h with continuity density is refused naming the key.
#[test]
fn scenes_take_grad_h() {
    use sphstab::scene::Scene;
    let text = include_str!("../../analysis/scenes/chain_tension.toml")
        .replace(
            "momentum = \"symmetric\"",
            "momentum = \"symmetric\"\nsmoothing = \"grad-h\"\neta = 1.1",
        )
        .replace("end = 12.0", "end = 1.0");
    let scene = Scene::parse(&text, "grad_h.toml").unwrap();
    let mut run = scene.start().unwrap();
    assert_eq!(run.sim.model.grad_h.map(|g| g.eta), Some(1.1));
    for _ in 0..10 {
        run.sim.step(0.02).unwrap();
    }
    assert!(run.sim.counts.summation_density >= 10);
    let bad = text.replace("density = \"summation\"", "density = \"continuity\"");
    let e = Scene::parse(&bad, "bad.toml").expect_err("grad-h with continuity density");
    assert!(e.message.contains("effects.smoothing"), "{}", e.message);
}
