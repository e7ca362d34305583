//! The transport-velocity formulation (Adami, Hu & Adams 2013): the closed form of its drift
//! correction's linearisation against the dual-number derivative of the scheme's own term, the
//! zone-boundary growth against its quadratic, and the solver against the analysis at an
//! unstable and a stable point.

use num_dual::Dual64;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::scheme::TransportVelocity;
use sphstab::scheme::forces::{Cloud, Continuum, Link};
use sphstab::scheme::{LinearEos, MomentumName};
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::transport::{transport_block, transport_modes};

/// `∂â_0/∂x_j` on a chain patch by dual numbers (the summation densities of the patch in the
/// same arithmetic), Bloch-summed: `Σ_j J_0j (e^{ikR_j} − 1)`, which must equal
/// `p_b (2M₁ − M₂)` of the closed form (the correction block T is (Δt/2) times it).
fn dual_bloch(kernel: &Kernel, q: f64, pb: f64, k: f64) -> f64 {
    let support = kernel.support();
    let reach = (2.0 * support / q).ceil() as i64 + 1;
    let sites: Vec<i64> = (-reach..=reach).collect();
    let n = sites.len();
    let x0: Vec<f64> = sites.iter().map(|&s| s as f64 * q).collect();
    let links: Vec<Vec<Link>> = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j != i && (x0[i] - x0[j]).abs() < support)
                .map(|j| Link {
                    j: j as u32,
                    shift: [0.0; 3],
                })
                .collect()
        })
        .collect();
    let m = vec![q; n];
    let origin = sites.iter().position(|&s| s == 0).unwrap();
    let continuum = Continuum {
        kernel: kernel.clone(),
        h: 1.0,
        eos: LinearEos {
            c: 1.0,
            rho0: 1.0,
            sigma0: 0.0,
        },
        momentum: MomentumName::Symmetric,
        scheme: sphstab::scheme::shape::ShapeScheme::Sph,
        artificial_stress: None,
        reference: None,
        grad_h: None,
    };
    // ρ0 of the lattice: the origin's summation density at rest (its links cover the support).
    let rest: Vec<[f64; 3]> = x0.iter().map(|&x| [x, 0.0, 0.0]).collect();
    let rho0 = continuum
        .density_of(
            &Cloud {
                dim: 1,
                x: &rest,
                m: &m,
                links: &links,
            },
            origin,
        )
        .unwrap();
    let tv = TransportVelocity {
        background_pressure: pb * rho0,
    };
    let mut sum = 0.0;
    for (j, &site) in sites.iter().enumerate() {
        if j == origin {
            continue;
        }
        let x: Vec<[Dual64; 3]> = x0
            .iter()
            .enumerate()
            .map(|(i, &p)| {
                [
                    Dual64::new(p, if i == j { 1.0 } else { 0.0 }),
                    Dual64::from(0.0),
                    Dual64::from(0.0),
                ]
            })
            .collect();
        let cloud = Cloud {
            dim: 1,
            x: &x,
            m: &m,
            links: &links,
        };
        let rho = continuum.densities(&cloud).unwrap();
        let a = tv.acceleration(&cloud, &rho, kernel, 1.0, &[origin]);
        let r = site as f64;
        sum += a[0][0].eps * ((k * r).cos() - 1.0);
    }
    sum
}

/// The closed form `p_b (2M₁ − M₂)` against the dual-number derivative of
/// `TransportVelocity::acceleration` itself, over kernels, spacings and wavenumbers. Both are
/// lattice sums of a few dozen terms of order one: agreement to 1e-12 absolute.
#[test]
fn the_correction_block_is_the_derivative_of_the_scheme_term() {
    let lattice = Lattice::new(LatticeName::Chain);
    for name in [
        KernelName::CubicSpline,
        KernelName::WendlandC2,
        KernelName::QuinticSpline,
    ] {
        let kernel = Kernel::new(name, 1).unwrap();
        for &q in &[0.4, 0.7, 1.0] {
            let disp = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
            for &k in &[0.3, 1.0, 2.2, std::f64::consts::PI] {
                let modal = disp.modal(&[k, 0.0, 0.0]);
                let closed = 2.0 * transport_block(&modal, 1.7, 1.0)[0][0];
                let dual = dual_bloch(&kernel, q, 1.7, k);
                assert!(
                    (closed - dual).abs() < 1e-12 * closed.abs().max(1.0),
                    "{name} q {q} k {k}: {closed} vs {dual}"
                );
            }
        }
    }
}

/// At the chain's zone boundary (M₁ = 0) the mode obeys `λ² + (Δt/2) p_b M₂ λ − s M₂ = 0`
/// (docs/schemes.md): in tension the growth is `√(sM₂ + a²) − a`, `a = Δt p_b M₂/4`, positive
/// for every p_b. The cubic spline at q = 1 has M₂(π) = 8 (one neighbour each side, W''(h) = 1
/// with σ₁ = 2/3: 4 · 2 · 1). Tolerance 1e-12 (a 2 × 2 eigen-solve).
#[test]
fn the_zone_boundary_growth_is_the_quadratic_root() {
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let disp = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Chain), 1.0).unwrap();
    let modal = disp.modal(&[std::f64::consts::PI, 0.0, 0.0]);
    assert!((modal.m2[0][0] - 8.0).abs() < 1e-13);
    for &(s, pb, dt) in &[
        (0.1f64, 1.0f64, 0.25f64),
        (0.1, 10.0, 0.25),
        (0.02, 3.0, 0.1),
    ] {
        let a = dt * pb * 8.0 / 4.0;
        let want = (s * 8.0 + a * a).sqrt() - a;
        let got = -transport_modes(&modal, s, pb, dt).unwrap()[0].damping_rate;
        assert!(
            (got - want).abs() < 1e-12,
            "s {s} pb {pb} dt {dt}: {got} vs {want}"
        );
        assert!(got > 0.0);
    }
}

/// The `reproduce` study's rows: the maps, the solver at the unstable and the stable point,
/// the driven acoustic wave and momentum. Its doc comment and docs/schemes.md give the
/// tolerances; this runs it once and requires every row to pass.
#[test]
fn the_study_rows_pass() {
    let s =
        sphstab::studies::transport::transport(&sphstab::studies::StudyOptions::new(true)).unwrap();
    assert_eq!(s.checks.len(), 6);
    for c in &s.checks {
        assert!(c.pass, "{} | {} | {}", c.claim, c.predicted, c.measured);
    }
}

/// The CLI: the zone-boundary growth in JSON; refusals with exit 2 naming the flag.
#[test]
fn the_cli_reports_the_growth_and_refuses_bad_combinations() {
    use crate::common::binary::{sphstab, sphstab_json};
    let j = sphstab_json(&[
        "dispersion",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--k",
        "3.141592653589793",
        "--stress",
        "0.1",
        "--transport-velocity",
        "1",
        "--dt",
        "0.25",
        "--format",
        "json",
    ]);
    // √(0.8 + 0.25) − 0.5 from the quadratic above (a = 0.25 · 1 · 8/4 = 0.5).
    let want = (0.8f64 + 0.25).sqrt() - 0.5;
    assert!((j["growth_rate"].as_f64().unwrap() - want).abs() < 1e-12);
    assert_eq!(j["transport_velocity"], 1.0);
    assert!(j.get("amplification").is_none());
    for (args, needle) in [
        (
            vec![
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1",
                "--transport-velocity",
                "1",
            ],
            "--transport-velocity needs --dt",
        ),
        (
            vec![
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1",
                "--transport-velocity",
                "1",
                "--dt",
                "0.1",
                "--scheme",
                "mls",
            ],
            "closed form",
        ),
        (
            vec![
                "dispersion",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--k",
                "1",
                "--transport-velocity",
                "200",
                "--dt",
                "0.1",
            ],
            "[0, 100]",
        ),
        (
            vec![
                "map",
                "--kernel",
                "cubic-spline",
                "--lattice",
                "chain",
                "--spacing",
                "1:1:1",
                "--stress",
                "0:0:1",
                "--k-samples",
                "4",
                "--out",
                "/dev/null",
                "--transport-velocity",
                "1",
            ],
            "--dt",
        ),
        (
            vec![
                "confirm",
                "--kernel",
                "cubic-spline",
                "--lattice",
                "square",
                "--spacing",
                "1",
                "--transport-velocity",
                "1",
            ],
            "--lattice chain",
        ),
        (
            vec![
                "confirm",
                "--kernel",
                "cubic-spline",
                "--spacing",
                "1",
                "--wave",
                "2",
            ],
            "--wave selects",
        ),
    ] {
        let out = sphstab(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// `sphstab modes --transport-velocity` on a periodic chain block: by Bloch's theorem its
/// first-order spectrum is the union of the lattice's `λ² − Tλ + D = 0` over the commensurate
/// k (closed form, a second method: the configuration's matrix is assembled from dual-number
/// columns of the scheme's own terms). The block's fastest rate must equal the largest root over
/// k to 1e-9 (dense eigen-solves of order 2N = 48 on entries of order one), at a tension and
/// at zero stress (where the driven acoustic pair grows).
#[test]
fn the_modes_of_a_periodic_block_are_the_lattice_roots() {
    use sphstab::stability::modes::{
        LatticeBlock, ModesOptions, SolvePath, from_lattice_block, modes_of,
    };
    let (q, cells, pb, dt) = (1.0, 24, 1.0, 0.05);
    for (kernel, s) in [
        (KernelName::CubicSpline, 0.1),
        (KernelName::WendlandC2, 0.0),
    ] {
        let mut conf = from_lattice_block(&LatticeBlock {
            lattice: LatticeName::Chain,
            kernel,
            spacing: q,
            stress: s,
            cells,
            scheme: None,
            smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
            total_lagrangian: Default::default(),
        })
        .unwrap();
        let k1 = Kernel::new(kernel, 1).unwrap();
        let disp = LatticeDispersion::new(&k1, &Lattice::new(LatticeName::Chain), q).unwrap();
        conf.transport = Some((
            TransportVelocity {
                background_pressure: pb * disp.rho0(),
            },
            dt,
        ));
        let r = modes_of(
            &conf,
            &ModesOptions {
                top: 3,
                path: SolvePath::Auto,
            },
            &sphstab::progress::Silent,
        )
        .unwrap();
        let want = (1..cells)
            .map(|n| {
                let k = std::f64::consts::TAU * n as f64 / cells as f64;
                let modes = transport_modes(&disp.modal(&[k, 0.0, 0.0]), s, pb, dt).unwrap();
                -modes[0].damping_rate
            })
            .fold(0.0f64, f64::max);
        let got = r.modes.modes[0].growth_rate;
        assert!(want > 0.0, "{kernel} s {s}: the lattice grows");
        assert!(
            (got - want).abs() < 1e-9 * want.max(1.0),
            "{kernel} s {s}: {got} vs {want}"
        );
    }
}
