//! Non-finite states.

use super::*;

fn small_scene(density: DensityForm, momentum: MomentumName) -> Simulation {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, 1.0);
    let (p, dom) = jittered_square(8, 1.0, 0.1, 0.02, true, rho0, &mut Rng(31));
    Simulation::new(p, dom, model(kern, rho0, -0.05, density, momentum)).expect("finite")
}

/// Own scan of a state in the solver's documented order (per particle: position, velocity,
/// density): the first non-finite quantity. A non-finite acceleration always shows up in the
/// velocity after the closing kick, so it need not be seen directly.
fn own_first_non_finite(p: &Particles) -> Option<(usize, &'static str)> {
    (0..p.len()).find_map(|i| {
        if !p.x[i].iter().all(|c| c.is_finite()) {
            Some((i, "position"))
        } else if !p.v[i].iter().all(|c| c.is_finite()) {
            Some((i, "velocity"))
        } else if !(p.rho[i].is_finite() && p.rho[i] > 0.0) {
            Some((i, "density"))
        } else {
            None
        }
    })
}

/// A NaN velocity stops the step in which it is drifted, with an error naming that step, its
/// time and the first non-finite particle and quantity (own scan of the stopped state). With
/// summation density that is the particle given the NaN, by its position: the drift puts the
/// NaN there first, its NaN separations fail `r < R` so it has no neighbours and contaminates no
/// one, and positions are checked first. With continuity density the NaN also enters its
/// neighbours' density rates (then their stresses and their neighbours' accelerations), so the
/// first reported particle may be a lower-index neighbour.
#[test]
fn a_nan_velocity_stops_the_run_with_an_error_naming_step_particle_and_quantity() {
    let dt = 0.05;
    for density in [DensityForm::Summation, DensityForm::Continuity] {
        let mut sim = small_scene(density, MomentumName::Symmetric);
        for _ in 0..3 {
            sim.step(dt).expect("finite");
        }
        sim.particles.v[7][1] = f64::NAN;
        let StepError::NonFinite(err) = sim.step(dt).expect_err("a NaN must stop the run") else {
            panic!("a NaN must stop the run as non-finite");
        };
        eprintln!("{density:?}: {err}");
        let (particle, quantity) =
            own_first_non_finite(&sim.particles).expect("the stopped state is non-finite");
        assert_eq!(
            (err.step, err.particle, err.quantity),
            (4, particle, quantity),
            "{density:?}"
        );
        if density == DensityForm::Summation {
            assert_eq!((particle, quantity), (7, "position"));
        }
        assert!((err.time - 4.0 * dt).abs() < 1e-15, "time {}", err.time);
        let text = err.to_string();
        for part in [
            quantity.to_string(),
            format!("particle {particle}"),
            "step 4".to_string(),
        ] {
            assert!(text.contains(&part), "{text:?} lacks {part:?}");
        }
    }
}

#[test]
fn a_nan_in_the_initial_state_is_refused_at_step_zero() {
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, 1.0);
    let (mut p, dom) = jittered_square(8, 1.0, 0.1, 0.02, true, rho0, &mut Rng(32));
    p.v[3][0] = f64::NAN;
    let m = model(
        kern,
        rho0,
        -0.05,
        DensityForm::Summation,
        MomentumName::Symmetric,
    );
    let StepError::NonFinite(err) = Simulation::new(p, dom, m).expect_err("NaN must be refused")
    else {
        panic!("NaN must be refused as non-finite");
    };
    assert_eq!(
        err,
        NonFinite {
            step: 0,
            time: 0.0,
            particle: 3,
            quantity: "velocity"
        }
    );
}
