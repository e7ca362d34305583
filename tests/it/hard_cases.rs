//! Numerically hard cases of the solver and the schemes: coincident and nearly coincident
//! particles, nearly collinear MLS neighbourhoods.
//! (The analysis' hard cases, k → 0 and the leapfrog at ωΔt = 2, are in tests/it/stability/ (long_waves, leapfrog_steps).)

use nalgebra::{Matrix3, Vector3};
use sphstab::kernel::{Kernel, KernelName};
use sphstab::scheme::mls::{MAX_CONDITION, Sample, mls_gradients, mls_values};
use sphstab::scheme::shape::ShapeError;
use sphstab::scheme::{DensityForm, LinearEos};
use sphstab::solver::model::{COINCIDENT, Model, StepError};
use sphstab::solver::neighbours::NeighbourList;
use sphstab::solver::particles::{Domain, Particles};
use sphstab::solver::simulation::Simulation;

/// A 1D chain of unit spacing on an open axis with extra particles at the given positions.
fn chain(extra: &[f64]) -> (Particles, Domain) {
    let mut p = Particles::empty(1);
    for x in (0..10).map(f64::from).chain(extra.iter().copied()) {
        p.x.push([x, 0.0, 0.0]);
        p.v.push([0.0; 3]);
        p.m.push(1.0);
        p.rho.push(1.0);
        p.sigma.push(0.0);
    }
    let domain = Domain {
        dim: 1,
        length: [20.0, 1.0, 1.0],
        periodic: [false; 3],
    };
    (p, domain)
}

fn model(h: f64) -> Model {
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let eos = LinearEos {
        c: 1.0,
        rho0: 1.0,
        sigma0: 0.0,
    };
    Model::fluid(kernel, h, eos, DensityForm::Summation)
}

/// Two particles at the same place: the pair factor W'(r)/r is its r → 0 limit W''(0)
/// (cubic spline in 1D: W''(0) = −2 σ/h³ with σ = 2/3), not 0/0.
#[test]
fn coincident_particles_get_the_limit_of_w_prime_over_r_not_nan() {
    let (p, domain) = chain(&[4.0]);
    let h = 1.3;
    let kernel = Kernel::new(KernelName::CubicSpline, 1).unwrap();
    let list = NeighbourList::build_for(&p, &domain, &kernel, h);
    let (r, i, j) = list.min_distance().unwrap();
    assert_eq!((r, i.min(j), i.max(j)), (0.0, 4, 10));
    // W(q) = (2/3)(1 − 3q²/2 + 3q³/4) on [0, 1]: W''(0) = (2/3)(−3)/h³.
    let exact = -2.0 / h.powi(3);
    let pair = list.of(4).iter().find(|n| n.j == 10).unwrap();
    assert!(
        (pair.dwr - exact).abs() <= 1e-15 * exact.abs(),
        "{}",
        pair.dwr
    );
    for i in 0..11 {
        assert!(
            list.of(i)
                .iter()
                .all(|n| n.w.is_finite() && n.dwr.is_finite())
        );
    }
}

/// Particles closer than 1e-12 h are refused with a message naming both, at the start; just
/// above the threshold the run starts and its forces are finite.
#[test]
fn nearly_coincident_particles_are_refused_with_a_clear_diagnostic() {
    let h = 1.3;
    let (p, domain) = chain(&[4.0 + 1e-13 * h]);
    let Err(err) = Simulation::new(p, domain, model(h)) else {
        panic!("particles 1e-13 h apart must be refused")
    };
    match &err {
        StepError::Coincident {
            step,
            i,
            j,
            distance,
        } => {
            assert_eq!((*step, *i, *j), (0, 4, 10));
            assert!(*distance < COINCIDENT && *distance > 0.0);
        }
        e => panic!("not a coincidence diagnostic: {e}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("particles 4 and 10") && text.contains("closer than"),
        "{text}"
    );
    let (p, domain) = chain(&[4.0 + 1e-11 * h]);
    let mut sim = Simulation::new(p, domain, model(h)).expect("1e-11 h apart runs");
    sim.step(0.01).unwrap();
    assert!(sim.particles.x.iter().all(|x| x[0].is_finite()));
}

/// The samples of the nearly collinear 2D neighbourhood `(0.4 j, ε yⱼ)`, j = −3..=3 (the
/// evaluation point is j = 0, at the origin), with fixed pseudo-random yⱼ ∈ [−1, 1].
fn nearly_collinear(kernel: &Kernel, eps: f64) -> Vec<Sample<f64>> {
    let y = [0.31, -0.87, 0.55, 0.0, -0.12, 0.93, -0.46];
    (-3..=3i32)
        .zip(y)
        .map(|(j, yj)| {
            let offset = [0.4 * f64::from(j), eps * yj, 0.0];
            let r = (offset[0] * offset[0] + offset[1] * offset[1]).sqrt();
            let dw = kernel.dw_at(r, 1.0);
            // ∇ₓW(x − x_J) at x = 0 points from x_J to x: −offset/r · W'(r).
            let grad_w = if r > 0.0 {
                offset.map(|c| -c / r * dw)
            } else {
                [0.0; 3]
            };
            Sample {
                offset,
                volume: 0.4,
                w: kernel.w_at(r, 1.0),
                grad_w,
            }
        })
        .collect()
}

/// `κ₁` of the 3 × 3 moment matrix `Σ w_J p_J p_Jᵀ`, `p = (1, y)`, by nalgebra's inverse
/// (independent of the library's LU).
fn moment_condition(s: &[Sample<f64>]) -> f64 {
    let mut m = Matrix3::zeros();
    for sj in s {
        let p = Vector3::new(1.0, sj.offset[0], sj.offset[1]);
        m += sj.volume * sj.w * p * p.transpose();
    }
    let norm_1 = |a: &Matrix3<f64>| a.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max);
    m.try_inverse()
        .map_or(f64::INFINITY, |inv| norm_1(&m) * norm_1(&inv))
}

/// Nearly collinear MLS neighbours, ε = 10⁻¹ … 10⁻¹⁶ and exactly collinear: either the shape
/// functions come back finite and reproduce linear fields to the accuracy their condition
/// number allows, or the call is refused with a message giving that condition number (above
/// the 1e10 limit), never a NaN.
#[test]
fn nearly_collinear_mls_neighbours_are_accurate_or_refused_with_their_condition_number() {
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let (mut accepted, mut refused) = (0, 0);
    for e in (1..=16).map(|p| 10f64.powi(-p)).chain([0.0]) {
        let s = nearly_collinear(&kernel, e);
        let kappa = moment_condition(&s);
        match (mls_values(2, 1.0, &s, 7), mls_gradients(2, 1.0, &s, 7)) {
            (Ok(phi), Ok(grad)) => {
                accepted += 1;
                // Accepted only below the limit (nalgebra's κ carries its own relative error
                // ~κε ≤ 1e-6 there).
                assert!(
                    kappa <= MAX_CONDITION * (1.0 + 1e-5),
                    "ε = {e:e}: κ = {kappa:e}"
                );
                // Linear reproduction Σφ_J (1, x_J, y_J) = (1, 0, 0) and Σ∇φ_J (1, x, y) =
                // (0, e_x, e_y); the solve's backward error is a few ε, amplified by κ: 100 κ ε
                // (the y row is relative to ε, the size of the y offsets).
                let moments = |v: &dyn Fn(usize) -> f64| -> [f64; 3] {
                    let mut m = [0.0; 3];
                    for (j, sj) in s.iter().enumerate() {
                        m[0] += v(j);
                        m[1] += v(j) * sj.offset[0];
                        m[2] += v(j) * sj.offset[1];
                    }
                    m
                };
                let tol = 100.0 * kappa * f64::EPSILON;
                let m = moments(&|j| phi[j]);
                assert!(phi.iter().all(|x| x.is_finite()));
                assert!(
                    (m[0] - 1.0).abs() <= tol && m[1].abs() <= tol && m[2].abs() <= tol * e,
                    "ε = {e:e}, κ = {kappa:.1e}: Σφ(1, x, y) = {m:?}"
                );
                for a in 0..2 {
                    let m = moments(&|j| grad[j][a]);
                    let want = [
                        0.0,
                        f64::from(u8::from(a == 0)),
                        f64::from(u8::from(a == 1)),
                    ];
                    assert!(grad.iter().flatten().all(|x| x.is_finite()));
                    // ∇φ scales as 1/ε across the line: the x-gradient's moments to tol/ε.
                    assert!(
                        (0..3).all(|i| (m[i] - want[i]).abs() <= tol / e * [1.0, 1.0, e][i]),
                        "ε = {e:e}, κ = {kappa:.1e}: Σ∂_{a}φ(1, x, y) = {m:?}"
                    );
                }
            }
            (Err(ShapeError::Singular { condition, .. }), Err(_)) => {
                refused += 1;
                assert!(
                    condition > MAX_CONDITION && kappa >= MAX_CONDITION * (1.0 - 1e-5),
                    "ε = {e:e}: refused with κ = {condition:e}, independent κ = {kappa:e}"
                );
                // The reported κ is nalgebra's to the accuracy either has (relative κε) or
                // both are beyond f64 (κ ≳ 1/ε: the inverse is noise, the verdict is not).
                if kappa < 1e13 {
                    assert!(
                        (condition - kappa).abs() <= 1e-2 * kappa,
                        "ε = {e:e}: κ = {condition:e} vs {kappa:e}"
                    );
                }
                let text = mls_values(2, 1.0, &s, 7).unwrap_err().to_string();
                assert!(
                    text.contains("particle 7") && text.contains("condition number"),
                    "{text}"
                );
            }
            (a, b) => panic!("ε = {e:e}: values {a:?} but gradients {b:?}"),
        }
    }
    // κ grows as 1/ε²: ε ≥ 1e-4 is accepted and ε ≤ 1e-6 refused.
    assert!(
        accepted >= 4 && refused >= 11,
        "{accepted} accepted, {refused} refused"
    );
}
