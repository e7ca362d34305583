//! The linearised dynamical matrix (exact dual-number differentiation of the pair forces)
//! against the closed form, finite differences, and the known thresholds.

use num_complex::Complex64;
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName, Vec3};
use sphstab::scheme::MomentumName;
use sphstab::scheme::shape::ShapeScheme;
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};

/// Largest entry difference of the linearised and closed-form D(k), relative to the largest
/// entry of the closed form at k and at a generic wavevector (D can vanish at k itself, e.g.
/// the cubic spline's chain at q = 1/2 and k = π, where the odd shells' W'' cancel).
fn relative_difference(
    lin: &LinearisedDispersion,
    closed: &LatticeDispersion,
    k: &Vec3,
    s: f64,
) -> f64 {
    let dim = lin.dim();
    let generic: Vec3 = std::array::from_fn(|a| if a < dim { 0.7 + 0.3 * a as f64 } else { 0.0 });
    let d = closed.modal(k).at_stress(s);
    let dg = closed.modal(&generic).at_stress(s);
    let l = lin.matrix(k);
    let mut scale: f64 = 0.0;
    let mut diff: f64 = 0.0;
    for i in 0..dim {
        for j in 0..dim {
            scale = scale.max(d[i][j].abs()).max(dg[i][j].abs());
            diff = diff.max((l[i][j] - Complex64::new(d[i][j], 0.0)).norm());
        }
    }
    diff / scale
}

#[test]
fn sph_linearised_equals_closed_form() {
    let cases: &[(LatticeName, &[f64], &[Vec3])] = &[
        (
            LatticeName::Chain,
            &[0.5, 0.8, 1.0, 1.3],
            &[[0.7, 0.0, 0.0], [std::f64::consts::PI, 0.0, 0.0]],
        ),
        (
            LatticeName::Square,
            &[0.5, 0.9, 1.2],
            &[
                [0.9, 0.4, 0.0],
                [std::f64::consts::PI, std::f64::consts::PI, 0.0],
            ],
        ),
        (LatticeName::Hexagonal, &[1.0], &[[1.1, -0.6, 0.0]]),
        (LatticeName::Bcc, &[1.0], &[[0.5, 1.2, -0.7]]),
    ];
    let kernels = [
        KernelName::CubicSpline,
        KernelName::WendlandC2,
        KernelName::QuinticSpline,
        KernelName::Gaussian,
    ];
    let mut worst: f64 = 0.0;
    for (lat, spacings, ks) in cases {
        let lattice = Lattice::new(*lat);
        for name in kernels {
            let kernel = Kernel::new(name, lattice.dim()).unwrap();
            for &q in *spacings {
                let closed = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
                for s in [-0.3, 0.0, 0.4] {
                    for form in [MomentumName::Symmetric, MomentumName::Paper] {
                        let choice = SchemeChoice {
                            momentum: form,
                            ..SchemeChoice::default()
                        };
                        let lin = LinearisedDispersion::continuum(&kernel, &lattice, q, s, choice)
                            .unwrap();
                        assert!((lin.rho0() - closed.rho0()).abs() <= 1e-14 * closed.rho0());
                        for k in *ks {
                            let e = relative_difference(&lin, &closed, k, s);
                            worst = worst.max(e);
                            assert!(e < 1e-9, "{name} {lat} q={q} s={s} {form:?} k={k:?}: {e:e}");
                        }
                    }
                }
            }
        }
    }
    eprintln!("worst relative difference {worst:e}");
}

use crate::common;

use sphstab::scheme::ArtificialStress;
use sphstab::scheme::potential::{Potential, PotentialName};
use sphstab::solver::lattice_block::periodic_block;
use sphstab::solver::simulation::Simulation;

/// The solver's acceleration of particle 0 of a periodic block after moving particle j along
/// axis b by `delta`.
fn solver_accel(
    model: &sphstab::solver::model::Model,
    lattice: LatticeName,
    cells: usize,
    q: f64,
    j: usize,
    b: usize,
    delta: f64,
) -> Vec3 {
    let mut block = periodic_block(lattice, [cells; 3], q);
    block.particles.x[j][b] += delta;
    block.domain.wrap(&mut block.particles.x[j]);
    let sim = Simulation::new(block.particles, block.domain, model.clone()).expect("finite");
    sim.accelerations()[0]
}

/// Every Jacobian block J_0j of the linearisation against central differences of the
/// solver's own accelerations (`Simulation::new`: summation density, equation of state, the
/// scheme's forces) on a periodic block large enough that each site has one image within
/// reach. Step δ = 1e-5 Δx: truncation O(δ²) ~ 1e-10 and round-off O(ε/δ) ~ 1e-11 relative,
/// so 1e-6 has four orders of margin and fails on any wrong term.
#[test]
fn jacobian_matches_central_differences_of_the_solver() {
    let cases = [
        (LatticeName::Chain, 0.8, 16, ShapeScheme::Sph, None),
        (
            LatticeName::Chain,
            0.8,
            16,
            ShapeScheme::Sph,
            Some((0.2, 4)),
        ),
        (LatticeName::Chain, 0.8, 16, ShapeScheme::Corrected, None),
        (LatticeName::Chain, 0.8, 16, ShapeScheme::Mls, None),
        (
            LatticeName::Chain,
            0.8,
            16,
            ShapeScheme::SymmetrisedMls,
            None,
        ),
        (
            LatticeName::Square,
            0.9,
            12,
            ShapeScheme::Sph,
            Some((0.3, 4)),
        ),
        (LatticeName::Square, 0.9, 12, ShapeScheme::Mls, None),
        (
            LatticeName::Square,
            0.9,
            16,
            ShapeScheme::SymmetrisedMls,
            None,
        ),
    ];
    let s = 0.3;
    for (lat, q, cells, scheme, art) in cases {
        let lattice = Lattice::new(lat);
        let kernel = Kernel::new(KernelName::CubicSpline, lattice.dim()).unwrap();
        let choice = SchemeChoice {
            scheme,
            momentum: MomentumName::Symmetric,
            artificial_stress: art,
            ..SchemeChoice::default()
        };
        let lin = LinearisedDispersion::continuum(&kernel, &lattice, q, s, choice).unwrap();
        let mut model = common::fluid_model(kernel.clone(), lin.rho0(), s, scheme);
        model.artificial_stress = art.map(|(epsilon, n)| ArtificialStress {
            epsilon,
            n,
            spacing: q,
        });
        let block = periodic_block(lat, [cells; 3], q);
        let index = |r: &Vec3| {
            let target: Vec3 = r.map(|c| c * q);
            (0..block.sites.len())
                .find(|&j| {
                    let d = block.domain.separation(&block.sites[j], &target);
                    d.iter().all(|c| c.abs() < 1e-9)
                })
                .expect("site in the block")
        };
        let delta = 1e-5 * q;
        let scale = lin
            .blocks()
            .iter()
            .flat_map(|b| b.j.iter().flatten())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        let mut worst: f64 = 0.0;
        for blk in lin.blocks() {
            let j = index(&blk.r);
            for b in 0..lattice.dim() {
                let plus = solver_accel(&model, lat, cells, q, j, b, delta);
                let minus = solver_accel(&model, lat, cells, q, j, b, -delta);
                for a in 0..lattice.dim() {
                    let fd = (plus[a] - minus[a]) / (2.0 * delta);
                    worst = worst.max((fd - blk.j[a][b]).abs() / scale);
                }
            }
        }
        eprintln!("{lat} {scheme} {art:?}: worst {worst:e} of max |J| {scale:e}");
        assert!(worst < 1e-6, "{lat} {scheme} {art:?}: {worst:e}");
    }
}

/// Monaghan's artificial stress on the cubic-spline chain at h = Δx: at k = π only the nearest
/// neighbours act (W(2Δx) = 0) and ω²(π) ∝ P0[W''(1 − ε) − ε n W'²/W] at r = Δx, with
/// W'' = 3/2, W'²/W = 9/4 in units of the normalisation, so the 2Δx mode in tension is
/// stabilised exactly from ε = 1/(1 + 1.5 n). ω²(π) is affine in ε: two evaluations give the
/// root, a third checks the affinity (both to round-off, 1e-12).
#[test]
fn artificial_stress_stabilises_the_zone_boundary_mode_from_the_known_threshold() {
    let lattice = Lattice::new(LatticeName::Chain);
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let k = [std::f64::consts::PI, 0.0, 0.0];
    for n in [2, 4, 6] {
        let w2 = |eps: f64| {
            let choice = SchemeChoice {
                artificial_stress: Some((eps, n)),
                ..SchemeChoice::default()
            };
            let lin = LinearisedDispersion::continuum(&kernel, &lattice, 1.0, 0.2, choice).unwrap();
            let w = lin.omega2(&k).unwrap();
            assert!(w[0].im.abs() < 1e-14);
            w[0].re
        };
        let (w0, w1, wh) = (w2(0.0), w2(1.0), w2(0.5));
        assert!(w0 < 0.0, "unstable without artificial stress: {w0}");
        assert!((wh - 0.5 * (w0 + w1)).abs() < 1e-12 * w0.abs());
        let root = w0 / (w0 - w1);
        let expected = 1.0 / (1.0 + 1.5 * f64::from(n));
        assert!(
            (root - expected).abs() < 1e-12,
            "n = {n}: {root} vs {expected}"
        );
        let rate = |eps: f64| {
            let choice = SchemeChoice {
                artificial_stress: Some((eps, n)),
                ..SchemeChoice::default()
            };
            let lin = LinearisedDispersion::continuum(&kernel, &lattice, 1.0, 0.2, choice).unwrap();
            lin.growth_rate(&lin.omega2(&k).unwrap())
        };
        assert!(rate(expected * 0.99) > 0.0 && rate(expected * 1.01) == 0.0);
    }
}

/// MLS: a uniform background stress exerts no force for any configuration (Σ_J ∇φ_J = 0), so
/// its D(k) does not depend on s and has no negative ω² in tension, where SPH and the
/// symmetrised MLS do (at q = 0.5 and 1.5 with the cubic spline; the symmetrised MLS acts like
/// SPH with the MLS shape function as kernel, whose curvature changes sign elsewhere than
/// W's, so at q = 1 it is unstable in compression instead). Round-off: D entries are O(1)
/// sums of O(100) terms, 1e-12 absolute.
#[test]
fn mls_is_stable_in_tension_and_symmetrising_restores_the_instability() {
    let lattice = Lattice::new(LatticeName::Chain);
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    for q in [0.5, 1.5] {
        let ks: Vec<Vec3> = (1..=32)
            .map(|i| [std::f64::consts::PI * i as f64 / 32.0, 0.0, 0.0])
            .collect();
        let worst = |scheme: ShapeScheme, s: f64| {
            let choice = SchemeChoice {
                scheme,
                ..SchemeChoice::default()
            };
            let lin = LinearisedDispersion::continuum(&kernel, &lattice, q, s, choice).unwrap();
            ks.iter()
                .map(|k| lin.growth_rate(&lin.omega2(k).unwrap()))
                .fold(0.0, f64::max)
        };
        for s in [0.1, 0.5, 1.0] {
            assert!(worst(ShapeScheme::Sph, s) > 0.1, "sph s = {s}");
            assert!(
                worst(ShapeScheme::SymmetrisedMls, s) > 0.1,
                "symmetrised s = {s}"
            );
            // Zero ω² to round-off (LinearisedDispersion::omega2_roundoff) count as zero.
            let mls = worst(ShapeScheme::Mls, s);
            assert_eq!(mls, 0.0, "mls s = {s}: {mls:e}");
            let d0 = LinearisedDispersion::continuum(
                &kernel,
                &lattice,
                q,
                0.0,
                SchemeChoice {
                    scheme: ShapeScheme::Mls,
                    ..SchemeChoice::default()
                },
            )
            .unwrap();
            let ds = LinearisedDispersion::continuum(
                &kernel,
                &lattice,
                q,
                s,
                SchemeChoice {
                    scheme: ShapeScheme::Mls,
                    ..SchemeChoice::default()
                },
            )
            .unwrap();
            for k in &ks {
                let (a, b) = (d0.matrix(k)[0][0], ds.matrix(k)[0][0]);
                assert!((a - b).norm() < 1e-12, "mls D depends on s: {a} vs {b}");
            }
        }
    }
}

/// The Lennard-Jones chain (nearest neighbours): D(k) = 4 V''(a) sin²(k/2) in closed form,
/// and the onset, where V''(a) = 0, at a = (13/7)^{1/6} of the equilibrium spacing.
#[test]
fn lennard_jones_chain_matches_its_closed_form() {
    let lattice = Lattice::new(LatticeName::Chain);
    let pot = Potential::new(PotentialName::LennardJones);
    for a in [0.95, 1.0, 1.05, 1.1, 1.15, 1.3] {
        let lin = LinearisedDispersion::potential(pot, &lattice, a).unwrap();
        for k in [0.3, 1.7, std::f64::consts::PI] {
            let d = lin.matrix(&[k, 0.0, 0.0])[0][0];
            let closed = 4.0 * pot.d2v(a) * (0.5 * k).sin().powi(2);
            assert!(
                (d.re - closed).abs() < 1e-12 * pot.d2v(a).abs().max(1.0),
                "a = {a}, k = {k}: {d} vs {closed}"
            );
            assert!(d.im.abs() < 1e-14);
        }
    }
}

/// A periodic block's finite-configuration spectrum (the full dN × dN linearisation of the
/// solver's pair forces) is the union of the closed-form lattice spectra over the commensurate
/// wavevectors k = 2πm/N (Bloch), to 1e-9 of the largest ω², on the chain and the square
/// lattice, in tension.
#[test]
fn periodic_configuration_spectrum_is_the_union_of_lattice_spectra() {
    use sphstab::stability::configuration::{dynamical_matrix, modes};
    use sphstab::stability::regions::regions;
    for (lat, q, cells) in [
        (LatticeName::Chain, 0.8, 16usize),
        (LatticeName::Square, 0.9, 6),
    ] {
        let lattice = Lattice::new(lat);
        let dim = lattice.dim();
        let kernel = Kernel::new(KernelName::CubicSpline, dim).unwrap();
        let closed = LatticeDispersion::new(&kernel, &lattice, q).unwrap();
        let s = 0.2;
        let block = periodic_block(lat, [cells; 3], q);
        let links = common::block_links(&block, &kernel);
        let model = common::fluid_model(kernel.clone(), closed.rho0(), s, ShapeScheme::Sph);
        let a = dynamical_matrix(
            &model.interaction(),
            dim,
            &block.particles.x,
            &block.particles.m,
            &links,
        )
        .unwrap();
        let m = modes(
            &a,
            dim,
            &block.particles.m,
            &regions(&block.particles.x, &links),
            1,
        )
        .unwrap();
        assert!(
            m.self_adjoint,
            "SPH's mass-weighted matrix is symmetric: {}",
            m.asymmetry
        );
        let expected = common::bloch_spectrum(&closed, dim, cells, s);
        let scale = expected.iter().fold(0.0f64, |x, y| x.max(y.abs()));
        assert_eq!(expected.len(), m.omega2.len());
        let worst = expected
            .iter()
            .zip(&m.omega2)
            .fold(0.0f64, |w, (e, g)| w.max((e - g).abs()));
        eprintln!("{lat}: worst {worst:e} of {scale:e}");
        assert!(worst < 1e-9 * scale, "{lat}: {worst:e}");
    }
}
