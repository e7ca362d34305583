//! The named density and momentum forms.

use super::*;

/// Own kick-drift-kick step from the brute-force right-hand side: returns `(x¹, v¹, ρ¹)`.
fn own_step(p0: &Particles, dom: &Domain, m: &Model, form: MomentumName, dt: f64) -> Particles {
    let (a0, _) = brute_acceleration(p0, &p0.rho, dom, m, form);
    let mut half = p0.clone();
    for (v, a) in half.v.iter_mut().zip(&a0) {
        for c in 0..3 {
            v[c] += 0.5 * dt * a[c];
        }
    }
    let mut p1 = half.clone();
    for (x, v) in p1.x.iter_mut().zip(&half.v) {
        for c in 0..3 {
            x[c] += dt * v[c];
        }
        dom.wrap(x);
    }
    p1.rho = match m.density {
        DensityForm::Summation => brute_density(&p1, dom, &m.kernel),
        DensityForm::Continuity => {
            let start = brute_continuity(&half, dom, &m.kernel);
            let end = brute_continuity(&p1, dom, &m.kernel);
            (0..p0.len())
                .map(|i| p0.rho[i] + 0.5 * dt * (start[i] + end[i]))
                .collect()
        }
    };
    let (a1, _) = brute_acceleration(&p1, &p1.rho, dom, m, form);
    for (v, a) in p1.v.iter_mut().zip(&a1) {
        for c in 0..3 {
            v[c] += 0.5 * dt * a[c];
        }
    }
    p1
}

/// Largest relative difference of densities, and of velocities relative to `|v| + Δt a_scale`.
fn differences(
    a: &Particles,
    b: &Particles,
    dom: &Domain,
    scale: &[f64],
    dt: f64,
) -> (f64, f64, f64) {
    let (mut drho, mut dv, mut dx) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..a.len() {
        drho = drho.max((a.rho[i] - b.rho[i]).abs() / b.rho[i]);
        let d: Vec3 = std::array::from_fn(|c| a.v[i][c] - b.v[i][c]);
        dv = dv.max(norm(&d) / (norm(&b.v[i]) + dt * scale[i]));
        dx = dx.max(norm(&own_separation(dom, &a.x[i], &b.x[i])));
    }
    (drho, dv, dx)
}

/// Tolerances of the comparison with the own step: density, velocity and position agree to
/// 1e-12 relative. The solver and the brute force sum the same ≲ 20 pair terms per particle in
/// different order, with kernel values through different paths (≤ 1e-14 relative each): a few
/// 1e-14 of the terms' magnitude, which 1e-12 covers with margin. The other form, or the other
/// density rule, differs by the 5 % density scatter times the stress, ≳ 1e-3 relative.
const FORM_TOL: f64 = 1e-12;

fn check_named_forms(density: DensityForm) {
    let dt = 0.05;
    for form in [MomentumName::Symmetric, MomentumName::Paper] {
        let kern = kernel(KernelName::CubicSpline, 2);
        let rho0 = lattice_rho0(&kern, 2, 1.0);
        let (given, dom) = jittered_square(10, 1.0, 0.1, 0.05, true, rho0, &mut Rng(41));
        let m = model(kern.clone(), rho0, -0.05, density, form);
        let sim0 = Simulation::new(given.clone(), dom.clone(), m.clone()).expect("finite");
        let mut start = given.clone();
        let summed = brute_density(&given, &dom, &kern);
        let (drho_given, drho_summed) = (0..given.len()).fold((0.0f64, 0.0f64), |(a, b), i| {
            let r = sim0.particles.rho[i];
            (
                a.max((r - given.rho[i]).abs() / r),
                b.max((r - summed[i]).abs() / r),
            )
        });
        match density {
            DensityForm::Summation => {
                // The given density is discarded for the summed one.
                assert!(
                    drho_summed < FORM_TOL,
                    "{form:?}: ρ⁰ vs own sum {drho_summed:e}"
                );
                assert!(drho_given > 1e-2, "{form:?}: ρ⁰ kept the given density");
                start.rho = summed.clone();
            }
            DensityForm::Continuity => {
                assert_eq!(
                    sim0.particles.rho, given.rho,
                    "{form:?}: ρ⁰ must be the given one"
                );
                assert!(drho_summed > 1e-2, "{form:?}: ρ⁰ was summed");
            }
        }
        // The solver's initial accelerations are the named form's, not the other's.
        let other = match form {
            MomentumName::Symmetric => MomentumName::Paper,
            MomentumName::Paper => MomentumName::Symmetric,
        };
        let a_solver = acceleration(
            &sim0.particles,
            sim0.pairs(),
            &sim0.model,
            &mut EffectCounts::default(),
        )
        .expect("sph has no shape error");
        let (a_own, scale) = brute_acceleration(&start, &start.rho, &dom, &m, form);
        let (a_other, _) = brute_acceleration(&start, &start.rho, &dom, &m, other);
        let rel = |x: &[Vec3], y: &[Vec3]| {
            (0..x.len()).fold(0.0f64, |w, i| {
                let d: Vec3 = std::array::from_fn(|c| x[i][c] - y[i][c]);
                w.max(norm(&d) / scale[i])
            })
        };
        let (same, diff) = (rel(&a_solver, &a_own), rel(&a_solver, &a_other));
        assert!(same < FORM_TOL, "{density:?} {form:?}: a vs own {same:e}");
        assert!(
            diff > 1e-3,
            "{density:?} {form:?}: a vs other form only {diff:e}"
        );
        // One step equals the own step of the named density rule and momentum form.
        let mut sim = sim0.clone();
        sim.step(dt).expect("finite");
        let own = own_step(&start, &dom, &m, form, dt);
        let (drho, dv, dx) = differences(&sim.particles, &own, &dom, &scale, dt);
        eprintln!(
            "{density:?} {form:?}: vs own step: ρ {drho:.1e}, v {dv:.1e}, x {dx:.1e}; \
             a vs other form {diff:.1e}"
        );
        assert!(drho < FORM_TOL && dv < FORM_TOL && dx < FORM_TOL * 10.0);
        // Controls: the other density rule and the other form give a different step.
        let swapped = Model {
            density: match density {
                DensityForm::Summation => DensityForm::Continuity,
                DensityForm::Continuity => DensityForm::Summation,
            },
            ..m.clone()
        };
        let (drho_rule, _, _) = differences(
            &sim.particles,
            &own_step(&start, &dom, &swapped, form, dt),
            &dom,
            &scale,
            dt,
        );
        let (_, dv_form, _) = differences(
            &sim.particles,
            &own_step(&start, &dom, &m, other, dt),
            &dom,
            &scale,
            dt,
        );
        eprintln!(
            "{density:?} {form:?}: other density rule differs by {drho_rule:.1e} in ρ, \
             other form by {dv_form:.1e} in v"
        );
        match density {
            // Continuity keeps the given 5 % scatter, which the summed density of x¹ lacks.
            DensityForm::Continuity => assert!(
                drho_rule > 1e-2,
                "{form:?}: summed density differs by only {drho_rule:e}"
            ),
            // Integrating from the summed ρ⁰ misses the sum by the trapezoid's O(Δt³) local
            // error only (≈ 2e-8 here): 1e-9, 1000 × the round-off tolerance, separates the
            // two; and over many steps the density stays the sum of the current positions.
            DensityForm::Summation => {
                for _ in 0..20 {
                    sim.step(dt).expect("finite");
                }
                let summed = brute_density(&sim.particles, &dom, &kern);
                let worst = (0..summed.len()).fold(0.0f64, |w, i| {
                    w.max((sim.particles.rho[i] - summed[i]).abs() / summed[i])
                });
                assert!(
                    worst < FORM_TOL,
                    "{form:?}: ρ after 21 steps vs own sum {worst:e}"
                );
                assert!(
                    drho_rule > 1e3 * FORM_TOL,
                    "{form:?}: the integrated density differs by only {drho_rule:e}"
                );
            }
        }
        assert!(
            dv_form > 1e-4,
            "{density:?} {form:?}: other form differs by only {dv_form:e}"
        );
    }
}

#[test]
fn summation_density_is_recomputed_and_never_integrated_and_the_named_form_alone_is_used() {
    check_named_forms(DensityForm::Summation);
}

#[test]
fn continuity_density_is_integrated_and_not_summed_and_the_named_form_alone_is_used() {
    check_named_forms(DensityForm::Continuity);
}
