//! The shape-function schemes and pair potentials as the solver runs them: Newton's third law,
//! MLS reproduction and its failure modes, the one definition shared with the SPH loop, and
//! the Lennard-Jones chain's clumping.

use crate::common;

use common::{Rng, cloud, continuum, open_links};
use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{LatticeName, Vec3};
use sphstab::scheme::forces::Interaction;
use sphstab::scheme::mls::{Sample, gradient_correction, mls_gradients, mls_values};
use sphstab::scheme::potential::{Potential, PotentialName};
use sphstab::scheme::shape::{ShapeError, ShapeScheme};
use sphstab::scheme::{ArtificialStress, MomentumName};
use sphstab::solver::lattice_block::{Mode, periodic_block};
use sphstab::solver::model::{EffectCounts, StepError};
use sphstab::solver::simulation::{Simulation, acceleration, links_of};

/// A jittered n × n square of spacing q (h = 1), open boundaries.
fn jittered_square(n: usize, q: f64, jitter: f64, seed: u64) -> Vec<Vec3> {
    let mut rng = Rng(seed);
    (0..n * n)
        .map(|i| {
            let (ix, iy) = ((i % n) as f64, (i / n) as f64);
            [
                (ix + jitter * rng.uniform()) * q,
                (iy + jitter * rng.uniform()) * q,
                0.0,
            ]
        })
        .collect()
}

/// `max |F_IJ + F_JI| / max |F_IJ|` over every linked pair.
fn newton_defect(
    inter: &Interaction,
    x: &[Vec3],
    m: &[f64],
    links: &[Vec<sphstab::scheme::forces::Link>],
    rho: &[f64],
) -> f64 {
    let c = cloud(2, x, m, links);
    let all: Vec<usize> = (0..x.len()).collect();
    let f = inter.forces(&c, rho, &all).expect("well-posed");
    let (mut defect, mut scale) = (0.0f64, 0.0f64);
    for i in 0..x.len() {
        for (l, fij) in links[i].iter().zip(&f[i].pairs) {
            let j = l.j as usize;
            let back =
                sphstab::scheme::forces::reverse_link(&c, j, i, &l.shift).expect("symmetric links");
            let fji = f[j].pairs[back];
            let sum: f64 = (0..3)
                .map(|a| (fij[a] + fji[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            let mag: f64 = (0..3).map(|a| fij[a] * fij[a]).sum::<f64>().sqrt();
            defect = defect.max(sum);
            scale = scale.max(mag);
        }
    }
    defect / scale
}

/// Pair forces of sph and symmetrised MLS are antisymmetric to round-off on any distribution
/// (1e-13: the two forces of a pair are the same products summed in another order); corrected
/// SPH and MLS break it once the set is distorted (> 1e-6, observed ~1e-2) and keep it on a
/// uniform periodic lattice, where every particle has the same neighbourhood (1e-12).
#[test]
fn newtons_third_law_holds_exactly_for_the_conservative_schemes() {
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let q = 0.7;
    let x = jittered_square(10, q, 0.25, 7);
    let m = vec![q * q; x.len()];
    let links = open_links(&x, kernel.support());
    for scheme in ShapeScheme::ALL {
        let inter = continuum(&kernel, 1.0, -0.2, scheme, None);
        let Interaction::Continuum(c) = &inter else {
            unreachable!()
        };
        let rho = c.densities(&cloud(2, &x, &m, &links)).unwrap();
        let d = newton_defect(&inter, &x, &m, &links, &rho);
        eprintln!("jittered {scheme}: {d:e}");
        if scheme.conserves_momentum() {
            assert!(d < 1e-13, "{scheme}: {d:e}");
        } else {
            assert!(d > 1e-6, "{scheme}: {d:e}");
        }
        // The uniform periodic lattice.
        let block = periodic_block(LatticeName::Square, [10, 10, 1], q);
        let links = common::block_links(&block, &kernel);
        let (x, m) = (&block.particles.x, &block.particles.m);
        let rho = c.densities(&cloud(2, x, m, &links)).unwrap();
        let d = newton_defect(&inter, x, m, &links, &rho);
        eprintln!("lattice {scheme}: {d:e}");
        assert!(d < 1e-12, "{scheme} on the lattice: {d:e}");
    }
}

/// Random samples about the origin in `dim` dimensions (the origin itself first), with their
/// kernel values, gradients and random volumes.
fn samples(dim: usize, kernel: &Kernel, at: &Vec3, pts: &[Vec3], vols: &[f64]) -> Vec<Sample<f64>> {
    pts.iter()
        .zip(vols)
        .map(|(p, &v)| {
            let d: Vec3 = std::array::from_fn(|a| if a < dim { at[a] - p[a] } else { 0.0 });
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let (w, dw) = kernel.w_dw_real(r, 1.0);
            let g = if r > 0.0 {
                d.map(|c| c * dw / r)
            } else {
                [0.0; 3]
            };
            Sample {
                offset: d.map(|c| -c),
                volume: v,
                w,
                grad_w: g,
            }
        })
        .collect()
}

/// MLS with a linear basis reproduces linear fields exactly on any distribution with enough
/// neighbours: Σφ_J = 1, Σφ_J x_J = x, Σ∇φ_J = 0, Σ∇φ_J ⊗ x_J = I (round-off, 1e-12 relative to
/// Σ|φ|, Σ|∇φ|); the gradient formula agrees with central differences of the values
/// (δ = 1e-6: truncation and round-off both ~1e-10); the corrected SPH gradient is exact for
/// linear fields too.
#[test]
fn mls_reproduces_linear_fields_and_its_gradient_is_the_values_derivative() {
    let mut rng = Rng(11);
    for dim in 1..=3 {
        let kernel = Kernel::new(KernelName::WendlandC2, dim).unwrap();
        for trial in 0..5 {
            let n = [8, 25, 60][dim - 1];
            let at: Vec3 = std::array::from_fn(|a| if a < dim { 0.1 * rng.uniform() } else { 0.0 });
            let mut pts = vec![at];
            pts.extend(
                (0..n).map(|_| {
                    std::array::from_fn(|a| if a < dim { 1.6 * rng.uniform() } else { 0.0 })
                }),
            );
            let vols: Vec<f64> = (0..pts.len()).map(|_| 0.5 + 0.4 * rng.uniform()).collect();
            let s = samples(dim, &kernel, &at, &pts, &vols);
            let phi = mls_values(dim, 1.0, &s, 0).unwrap();
            let grad = mls_gradients(dim, 1.0, &s, 0).unwrap();
            let sum_abs: f64 = phi.iter().map(|p| p.abs()).sum();
            let sum: f64 = phi.iter().sum();
            assert!(
                (sum - 1.0).abs() < 1e-12 * sum_abs,
                "dim {dim} trial {trial}: Σφ = {sum}"
            );
            let gabs: f64 = grad.iter().flatten().map(|g| g.abs()).sum();
            for a in 0..dim {
                let first: f64 = phi.iter().zip(&pts).map(|(p, x)| p * x[a]).sum();
                assert!((first - at[a]).abs() < 1e-12 * sum_abs * 2.0);
                let g0: f64 = grad.iter().map(|g| g[a]).sum();
                assert!(g0.abs() < 1e-12 * gabs, "Σ∂φ = {g0}");
                for b in 0..dim {
                    let g1: f64 = grad.iter().zip(&pts).map(|(g, x)| g[a] * x[b]).sum();
                    let id = if a == b { 1.0 } else { 0.0 };
                    assert!((g1 - id).abs() < 1e-12 * gabs * 2.0, "Σ∂_aφ x_b = {g1}");
                }
                // Central differences of the values.
                let shifted = |h: f64| {
                    let mut y = at;
                    y[a] += h;
                    let mut ptsy = pts.clone();
                    ptsy[0] = pts[0];
                    mls_values(dim, 1.0, &samples(dim, &kernel, &y, &ptsy, &vols), 0).unwrap()
                };
                let delta = 1e-6;
                let (p, m) = (shifted(delta), shifted(-delta));
                for (j, g) in grad.iter().enumerate() {
                    let fd = (p[j] - m[j]) / (2.0 * delta);
                    assert!(
                        (fd - g[a]).abs() < 1e-8 * gabs.max(1.0),
                        "dim {dim} j {j}: {fd} vs {}",
                        g[a]
                    );
                }
            }
            // Corrected gradient of f = 3 + c·x.
            let c = [0.7, -1.3, 2.1];
            let b = gradient_correction(dim, &s[1..], 0).unwrap();
            let f = |x: &Vec3| 3.0 + (0..dim).map(|a| c[a] * x[a]).sum::<f64>();
            let mut raw = [0.0; 3];
            for (sj, xj) in s[1..].iter().zip(&pts[1..]) {
                for (r, g) in raw.iter_mut().zip(&sj.grad_w).take(dim) {
                    *r += sj.volume * (f(xj) - f(&at)) * g;
                }
            }
            for a in 0..dim {
                let g: f64 = (0..dim).map(|k| b[a][k] * raw[k]).sum();
                assert!(
                    (g - c[a]).abs() < 1e-12 * 10.0,
                    "corrected ∂_{a} f = {g} vs {}",
                    c[a]
                );
            }
        }
    }
}

/// A moment matrix that cannot be inverted is an error naming the particle and the cause,
/// never a NaN: collinear neighbours in 2D, a single neighbour, and the correction matrix of
/// a collinear set; and a solver run on such a set stops with that error at step 0.
#[test]
fn a_singular_moment_matrix_is_a_clear_error_not_a_nan() {
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let line: Vec<Vec3> = (0..7)
        .map(|i| [0.5 * i as f64, 0.25 * i as f64, 0.0])
        .collect();
    let vols = vec![0.25; line.len()];
    let s = samples(
        2,
        &kernel,
        &line[3],
        &[&line[3..4], &line[..3], &line[4..]].concat(),
        &vols,
    );
    let err = mls_gradients(2, 1.0, &s, 3).expect_err("collinear");
    assert!(
        matches!(err, ShapeError::Singular { particle: 3, .. }),
        "{err}"
    );
    let text = err.to_string();
    assert!(
        text.contains("singular") && text.contains("collinear") && text.contains("particle 3"),
        "{text}"
    );
    assert!(mls_values(2, 1.0, &s, 3).is_err());
    assert!(gradient_correction(2, &s[1..], 3).is_err());
    let two = samples(
        2,
        &kernel,
        &[0.0; 3],
        &[[0.0; 3], [0.6, 0.2, 0.0]],
        &[1.0, 1.0],
    );
    assert!(mls_gradients(2, 1.0, &two, 0).is_err());
    // The solver.
    let mut model = common::fluid_model(kernel.clone(), 1.0, 0.0, ShapeScheme::Mls);
    model.h = 1.0;
    let mut p = sphstab::solver::particles::Particles::empty(2);
    for x in &line {
        p.x.push(*x);
        p.v.push([0.0; 3]);
        p.m.push(0.25);
        p.rho.push(1.0);
        p.sigma.push(0.0);
    }
    let domain = sphstab::solver::particles::Domain {
        dim: 2,
        length: [0.0; 3],
        periodic: [false; 3],
    };
    match Simulation::new(p, domain, model) {
        Err(StepError::Shape {
            step: 0,
            source: ShapeError::Singular { .. },
        }) => {}
        other => panic!("expected a singular-matrix error, got {other:?}"),
    }
}

/// The generic pair forces' `sph` at f64 are the solver's own SPH loop, term by term: the same
/// accelerations to round-off (1e-13 relative to the largest) on a jittered periodic block with
/// non-uniform density, for both momentum forms and with the artificial stress.
#[test]
fn generic_sph_forces_equal_the_solvers_sph_loop() {
    let kernel = Kernel::new(KernelName::QuinticSpline, 2).unwrap();
    let q = 0.8;
    let mut block = periodic_block(LatticeName::Square, [10, 10, 1], q);
    let mut rng = Rng(3);
    for x in &mut block.particles.x {
        for c in x.iter_mut().take(2) {
            *c += 0.15 * q * rng.uniform();
        }
        block.domain.wrap(x);
    }
    for form in [MomentumName::Symmetric, MomentumName::Paper] {
        for art in [
            None,
            Some(ArtificialStress {
                epsilon: 0.3,
                n: 4,
                spacing: q,
            }),
        ] {
            let mut model = common::fluid_model(kernel.clone(), 1.1, 0.2, ShapeScheme::Sph);
            model.momentum = form;
            model.artificial_stress = art;
            let sim = Simulation::new(block.particles.clone(), block.domain.clone(), model.clone())
                .unwrap();
            let p = &sim.particles;
            let solver =
                acceleration(p, sim.pairs(), &model, &mut EffectCounts::default()).unwrap();
            let mut generic_model = model.clone();
            generic_model.scheme = ShapeScheme::Sph;
            let inter = generic_model.interaction();
            let links = links_of(p, &sim.neighbours());
            let all: Vec<usize> = (0..p.len()).collect();
            let generic = inter
                .accelerations(&cloud(2, &p.x, &p.m, &links), &p.rho, &all)
                .unwrap();
            let scale = solver.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = solver
                .iter()
                .flatten()
                .zip(generic.iter().flatten())
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                worst < 1e-13 * scale,
                "{form:?} {art:?}: {worst:e} of {scale:e}"
            );
        }
    }
}

/// A periodic Lennard-Jones chain of 32 unit masses at spacing a, the zone-boundary mode
/// seeded at rest with amplitude 1e-6 a: below the inflection (a = 1.10) it oscillates and
/// stays within 1e-5 a of the lattice; above (a = 1.12) it grows as cosh(γt) with the
/// linearised γ = √(−4V''(a)) (to 1 % at t = 2, where the amplitude is still 1e-4 a) and then
/// clumps into pairs near the equilibrium spacing 1 = 0.89 a (a pair closer than 0.95 a; the
/// repulsive core keeps them from closer).
#[test]
fn lennard_jones_chain_clumps_above_the_inflection_and_not_below() {
    let pot = Potential::new(PotentialName::LennardJones);
    let run = |a: f64, t_end: f64| {
        let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
        let mut model = common::fluid_model(kernel, 1.0, 0.0, ShapeScheme::Sph);
        model.h = pot.cutoff / 2.0;
        model.potential = Some(pot);
        let mut block = periodic_block(LatticeName::Chain, [32, 1, 1], a);
        block.particles.m = vec![1.0; 32];
        let mode = Mode {
            k: [std::f64::consts::PI, 0.0, 0.0],
            e: [1.0, 0.0, 0.0],
            dx: a,
        };
        mode.seed(&mut block, 1e-6 * a, 0.0);
        let sites = block.sites.clone();
        let mut sim = Simulation::new(block.particles, block.domain, model).unwrap();
        let dt = 0.005;
        let steps = (t_end / dt).round() as usize;
        let mut amp_at_2 = 0.0;
        let mut closest = f64::INFINITY;
        for s in 1..=steps {
            sim.step(dt).unwrap();
            if s == (2.0 / dt) as usize {
                amp_at_2 = mode.amplitude(&sim.particles, &sim.domain, &sites);
            }
            let xs: Vec<f64> = sim.particles.x.iter().map(|x| x[0]).collect();
            for i in 0..32 {
                let d = sim
                    .domain
                    .separation(&[xs[i], 0.0, 0.0], &[xs[(i + 1) % 32], 0.0, 0.0])[0]
                    .abs();
                closest = closest.min(d);
            }
        }
        (amp_at_2 / (1e-6 * a), closest / a)
    };
    let (_, closest_below) = run(1.10, 12.0);
    assert!(closest_below > 1.0 - 1e-5, "below: closest {closest_below}");
    let a = 1.12;
    let gamma = (-4.0 * pot.d2v(a)).sqrt();
    let (growth, closest_above) = run(a, 12.0);
    let predicted = (2.0 * gamma).cosh();
    assert!(
        (growth / predicted - 1.0).abs() < 0.01,
        "growth {growth} vs cosh(2γ) = {predicted}"
    );
    assert!(closest_above < 0.95, "above: closest {closest_above}");
}

/// The solver confirms the linearised analysis of the schemes on the chain in tension
/// (cubic spline, q = 1.5, s = 0.3, 32 cells): the seeded zone-boundary mode of MLS does not
/// grow (predicted and measured 0), those of the symmetrised MLS and corrected SPH grow at
/// the leapfrog's rate of the predicted γ (to 1e-5: the fit's window error).
#[test]
fn the_solver_confirms_the_schemes_linearised_growth() {
    use sphstab::confirm::{ConfirmSpec, confirm};
    use sphstab::scheme::DensityForm;
    let spec = |scheme| ConfirmSpec {
        kernel: KernelName::CubicSpline,
        lattice: LatticeName::Chain,
        spacing: 1.5,
        cells: 32,
        momentum: MomentumName::Symmetric,
        density: DensityForm::Summation,
        dt: None,
        mode: None,
        bar: false,
        scheme,
        artificial_stress: None,
        integrator: sphstab::integrator::IntegratorName::KickDriftKick,
        transport: None,
        smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
    };
    let mls = confirm(&spec(ShapeScheme::Mls), 0.3).unwrap();
    assert_eq!(mls.predicted_growth_rate, 0.0);
    assert_eq!(mls.measured_growth_rate, 0.0);
    for scheme in [ShapeScheme::SymmetrisedMls, ShapeScheme::Corrected] {
        let r = confirm(&spec(scheme), 0.3).unwrap();
        assert!(r.predicted_growth_rate > 1.0, "{scheme}: {r:?}");
        let rel = (r.measured_growth_rate / r.predicted_leapfrog_rate - 1.0).abs();
        assert!(rel < 1e-5, "{scheme}: {rel:e} {r:?}");
    }
}
