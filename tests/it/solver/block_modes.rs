//! Modes on a block.

use super::*;

/// Seeding `A0 cos(k·R) e` and projecting back returns A0 up to the rounding of the
/// displacements (each ≤ 2 ulps of the box length after wrap and minimum image), i.e.
/// `|ΔA| ≤ 4εL Σ|φ|/Σφ²`; an orthogonal commensurate mode reads zero to the same bound.
#[test]
fn mode_amplitude_reads_back_the_seeded_amplitude() {
    let q = 1.1;
    for (lattice, k, k_other) in [
        (
            LatticeName::Chain,
            [TAU * 3.0 / 10.0, 0.0, 0.0],
            [TAU * 4.0 / 10.0, 0.0, 0.0],
        ),
        (
            LatticeName::Square,
            [TAU * 3.0 / 10.0, TAU / 10.0, 0.0],
            [TAU * 2.0 / 10.0, TAU / 10.0, 0.0],
        ),
        (
            LatticeName::Sc,
            [TAU * 3.0 / 10.0, 0.0, TAU * 5.0 / 10.0],
            [0.0, TAU * 3.0 / 10.0, TAU * 5.0 / 10.0],
        ),
    ] {
        let dim = lattice.dim();
        let mut block = periodic_block(lattice, [10; 3], q);
        let raw = match dim {
            1 => [1.0, 0.0, 0.0],
            2 => [0.6, 0.8, 0.0],
            _ => [0.6, 0.8, 0.3],
        };
        let e: Vec3 = std::array::from_fn(|c| raw[c] / norm(&raw));
        let mode = Mode { k, e, dx: q };
        let other = Mode {
            k: k_other,
            e,
            dx: q,
        };
        let (a0, rate) = (1e-3 * q, 0.7);
        mode.seed(&mut block, a0, rate);
        let phis: Vec<f64> = block.sites.iter().map(|s| mode.shape(s)).collect();
        let l = block.domain.length.iter().fold(0.0f64, |a, &b| a.max(b));
        let bound = 4.0 * EPS * l * phis.iter().map(|p| p.abs()).sum::<f64>()
            / phis.iter().map(|p| p * p).sum::<f64>();
        let a = mode.amplitude(&block.particles, &block.domain, &block.sites);
        let a_other = other.amplitude(&block.particles, &block.domain, &block.sites);
        eprintln!(
            "{lattice:?}: A = {a:e} (A0 = {a0:e}), orthogonal mode {a_other:.1e}, bound {bound:.1e}"
        );
        assert!((a - a0).abs() <= bound, "{lattice:?}: A = {a} vs {a0}");
        assert!(
            a_other.abs() <= bound,
            "{lattice:?}: orthogonal mode reads {a_other}"
        );
        // The velocities are rate · A0 φ e.
        for (v, phi) in block.particles.v.iter().zip(&phis) {
            for c in 0..3 {
                assert!((v[c] - rate * a0 * phi * e[c]).abs() <= EPS * rate * a0);
            }
        }
    }
}

/// A mode fits a periodic block when `k N/2π` is an integer on every axis (N cells of side
/// Δx): 0.9π on 20 cells is 9 turns, on 10 cells 4.5. `confirm` must refuse a mode that does
/// not fit rather than seed a discontinuous one.
#[test]
fn mode_fits_only_commensurate_wavevectors_and_confirm_refuses_the_others() {
    let q = 1.1;
    let block = periodic_block(LatticeName::Square, [10; 3], q);
    let fits = |k: Vec3| {
        Mode {
            k,
            e: [1.0, 0.0, 0.0],
            dx: q,
        }
        .fits(&block.domain)
    };
    assert!(fits([TAU * 3.0 / 10.0, TAU / 10.0, 0.0]));
    assert!(fits([0.0, TAU * 9.0 / 10.0, 0.0]));
    assert!(!fits([TAU * 3.5 / 10.0, 0.0, 0.0]));
    assert!(!fits([TAU * 3.0 / 10.0, 0.9 * PI, 0.0]));
    let chain = periodic_block(LatticeName::Chain, [20; 3], q);
    let fits_chain = |k: f64| {
        Mode {
            k: [k, 0.0, 0.0],
            e: [1.0, 0.0, 0.0],
            dx: q,
        }
        .fits(&chain.domain)
    };
    assert!(fits_chain(0.9 * PI));
    assert!(!fits_chain(0.95 * PI));
    let k = [0.95 * PI, 0.0, 0.0];
    let spec = ConfirmSpec {
        mode: Some(k),
        ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, q, 20)
    };
    match confirm(&spec, 0.2) {
        Err(ConfirmError::ModeDoesNotFit { k: got, cells }) => {
            assert_eq!((got, cells), (k, 20));
        }
        other => panic!("expected ModeDoesNotFit, got {other:?}"),
    }
}

/// Monaghan's Π for one approaching pair, by hand: `Π = (−α c μ + β μ²)/ρ̄` with
/// `μ = h v·x/(r² + 0.01h²)`, and zero for a receding pair.
#[test]
fn artificial_viscosity_acts_only_on_approaching_pairs_with_monaghans_pi() {
    let av = ArtificialViscosity {
        alpha: 1.0,
        beta: 2.0,
    };
    let (dx, dv) = ([0.8, 0.0, 0.0], [-0.3, 0.0, 0.0]);
    // α = 1, β = 2, c = 1, h = 1, ρ̄ = 1.1.
    let mu: f64 = (0.8 * -0.3) / (0.64 + 0.01);
    let expected = (-mu + 2.0 * mu * mu) / 1.1;
    let got = av.pi(&dx, 0.64, &dv, 1.1, 1.0, 1.0);
    // The same four operations in another order: a few ulps.
    assert!(
        (got - expected).abs() <= 4.0 * f64::EPSILON * expected.abs(),
        "{got} vs {expected}"
    );
    assert!(expected > 0.0);
    assert_eq!(
        av.pi(&dx, 0.64, &[0.3, 0.0, 0.0], 1.1, 1.0, 1.0),
        0.0,
        "receding pairs"
    );
}

/// With viscosity named, momentum is still conserved to round-off (Π_ij is symmetric, ∇W
/// antisymmetric), and the mechanical energy E = kinetic + internal falls below that of the same
/// run without viscosity (dE/dt = −½ Σ m_i m_j Π_ij v_ij·∇_i W_ij ≤ 0 in continuous time).
#[test]
fn artificial_viscosity_conserves_momentum_and_removes_mechanical_energy() {
    let (q, s) = (1.0, -0.05);
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    let run = |viscosity: Option<ArtificialViscosity>| {
        let mut rng = Rng(11);
        let (p, dom) = jittered_square(10, q, 0.05, 0.05, true, rho0, &mut rng);
        let m = Model {
            viscosity,
            ..model(
                kern.clone(),
                rho0,
                s,
                DensityForm::Summation,
                MomentumName::Symmetric,
            )
        };
        let mut sim = Simulation::new(p, dom, m).expect("finite");
        let scale: f64 = sim
            .particles
            .v
            .iter()
            .zip(&sim.particles.m)
            .map(|(v, m)| m * (v[0] * v[0] + v[1] * v[1]).sqrt())
            .sum();
        let (p0, e0) = (sim.momentum(), sim.kinetic_energy() + sim.internal_energy());
        for _ in 0..300 {
            sim.step(0.02).expect("finite");
        }
        let p1 = sim.momentum();
        let drift = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt() / scale;
        (drift, e0, sim.kinetic_energy() + sim.internal_energy())
    };
    let (drift_av, e0, e_av) = run(Some(ArtificialViscosity {
        alpha: 1.0,
        beta: 2.0,
    }));
    let (_, e0_plain, e_plain) = run(None);
    assert_eq!(e0, e0_plain, "same initial state");
    // 300 steps of sums of exactly cancelling pair terms: a few hundred ulps of Σ m|v|.
    assert!(drift_av < 1e-13, "momentum drift {drift_av:e}");
    // Without viscosity the leapfrog keeps E within a small bounded error; with it E must fall
    // by much more than that error.
    let plain_err = (e_plain - e0).abs();
    assert!(
        e_av < e0 - 10.0 * plain_err,
        "E: {e0} → {e_av} (without viscosity {e_plain})"
    );
}

/// A uniform body force on a lattice at rest and without stress: no pair force arises (the
/// lattice moves rigidly), so every velocity is exactly `g t` (the leapfrog integrates a constant
/// acceleration exactly) and the total momentum is `M g t`, to round-off.
#[test]
fn a_body_force_accelerates_the_whole_body_uniformly() {
    let q = 0.9;
    let kern = kernel(KernelName::WendlandC2, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    let block = sphstab::solver::lattice_block::periodic_block(LatticeName::Square, [8, 8, 1], q);
    let g = [0.01, -0.02, 0.0];
    let m = Model {
        body_force: Some(g),
        scheme: ShapeScheme::Sph,
        potential: None,
        ..model(
            kern,
            rho0,
            0.0,
            DensityForm::Summation,
            MomentumName::Symmetric,
        )
    };
    let mut sim = Simulation::new(block.particles, block.domain, m).expect("finite");
    let (dt, steps) = (0.05, 100);
    for _ in 0..steps {
        sim.step(dt).expect("finite");
    }
    let t = dt * steps as f64;
    let mass: f64 = sim.particles.m.iter().sum();
    // Pair forces of a perfect lattice cancel to round-off (~1e-16 per step of the O(1) sums).
    for v in &sim.particles.v {
        for c in 0..2 {
            assert!(
                (v[c] - g[c] * t).abs() < 1e-12,
                "v = {v:?}, g t = {:?}",
                [g[0] * t, g[1] * t]
            );
        }
    }
    let p = sim.momentum();
    for c in 0..2 {
        assert!((p[c] - mass * g[c] * t).abs() < 1e-12 * mass, "P = {p:?}");
    }
}

/// XSPH changes nothing in a uniform flow (every `v_j − v_i` vanishes), and its
/// mass-weighted correction sums to zero in any flow (antisymmetric pair terms), so the centre
/// of mass still drifts with the momentum.
#[test]
fn xsph_leaves_a_uniform_flow_unchanged_and_keeps_the_centre_of_mass_drift() {
    let q = 1.0;
    let kern = kernel(KernelName::CubicSpline, 2);
    let rho0 = lattice_rho0(&kern, 2, q);
    let run = |xsph: Option<f64>| {
        let mut block =
            sphstab::solver::lattice_block::periodic_block(LatticeName::Square, [8, 8, 1], q);
        for v in &mut block.particles.v {
            *v = [0.03, 0.01, 0.0];
        }
        let m = Model {
            xsph,
            ..model(
                kern.clone(),
                rho0,
                -0.05,
                DensityForm::Summation,
                MomentumName::Symmetric,
            )
        };
        let mut sim = Simulation::new(block.particles, block.domain, m).expect("finite");
        for _ in 0..50 {
            sim.step(0.05).expect("finite");
        }
        sim.particles.x
    };
    // The lattice's pair forces cancel only to round-off (positions wrap), so the flow stays
    // uniform to ~1e-16 and the XSPH correction is of that size: positions agree to 1e-12.
    let (with, without) = (run(Some(0.5)), run(None));
    let worst = with
        .iter()
        .zip(&without)
        .flat_map(|(a, b)| (0..2).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "uniform flow moved differently by {worst:e}");
    // A random flow: Σ_i m_i δv_i = 0 to round-off, while the corrections themselves are not zero.
    let mut rng = Rng(3);
    let (mut p, dom) = jittered_square(10, q, 0.05, 0.05, true, rho0, &mut rng);
    let nl = sphstab::solver::neighbours::NeighbourList::build_for(&p, &dom, &kern, 1.0);
    p.rho = fluid::summation_density(
        &p,
        &nl,
        &model(
            kern.clone(),
            rho0,
            0.0,
            DensityForm::Summation,
            MomentumName::Symmetric,
        ),
    );
    let corr = fluid::xsph_correction(&p, &nl, 0.5);
    let mut total = [0.0; 3];
    let mut size = 0.0;
    for (c, m) in corr.iter().zip(&p.m) {
        for k in 0..3 {
            total[k] += m * c[k];
            size += (m * c[k]).abs();
        }
    }
    assert!(size > 1e-4, "the corrections are not trivially zero");
    // And the drift uses them: one step moves each particle by Δt·δv_i more than without XSPH.
    let one_step = |xsph: Option<f64>| {
        let m = Model {
            xsph,
            ..model(
                kern.clone(),
                rho0,
                0.0,
                DensityForm::Summation,
                MomentumName::Symmetric,
            )
        };
        let mut sim = Simulation::new(p.clone(), dom.clone(), m.clone()).expect("finite");
        // The drift uses the half-step velocities v + ½Δt a.
        let a = acceleration(
            &sim.particles,
            sim.pairs(),
            &m,
            &mut EffectCounts::default(),
        )
        .expect("sph has no shape error");
        let mut half = sim.particles.clone();
        for (v, ai) in half.v.iter_mut().zip(&a) {
            for k in 0..3 {
                v[k] += 0.005 * ai[k];
            }
        }
        let c = fluid::xsph_correction(&half, &sim.neighbours(), 0.5);
        sim.step(0.01).expect("finite");
        (sim.particles.x, c)
    };
    let ((xa, corr_start), (xb, _)) = (one_step(Some(0.5)), one_step(None));
    for ((a, b), c) in xa.iter().zip(&xb).zip(&corr_start) {
        for k in 0..2 {
            // Both runs share the first kick; the difference is Δt·δv(v½) up to the round-off
            // of positions of size ~10 (1e-14).
            let d = dom.separation(a, b)[k];
            let want = 0.01 * c[k];
            assert!((d - want).abs() <= 1e-13, "{d} vs {want}");
        }
    }
    // Sums of exactly cancelling pairs: a few ulps of the summed magnitudes.
    assert!(
        total.iter().all(|t| f64::abs(*t) < 1e-14 * size),
        "{total:?} of {size}"
    );
}
