//! `sphstab modes`: the finite-configuration modes against the solver, and its two self-adjoint
//! paths (inverse iteration for a few modes, faer's full decomposition for many) against each
//! other.

mod common;

use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::scheme::shape::ShapeScheme;
use sphstab::solver::growth::fit_growth;
use sphstab::solver::lattice_block::periodic_block;
use sphstab::solver::simulation::{Simulation, links_of};
use sphstab::stability::configuration::{FEW_MODES, boundary_particles, dynamical_matrix, modes};
use sphstab::stability::dispersion::LatticeDispersion;

/// The fastest mode of a 10 × 10 periodic square block in tension (cubic spline, q = 1,
/// s = 0.1), seeded in the solver at 1e-8 Δx on its growing eigenvector, grows at the rate
/// the modes' eigen-solve gives: within 1e-4, the leapfrog's own deviation −γ³Δt²/24 at
/// Δt = 0.02 being 1.3e-5 and the fit window's nonlinearity below that.
#[test]
fn a_seeded_mode_grows_at_its_predicted_rate() {
    let q = 1.0;
    let s = 0.1;
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let rho0 = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Square), q)
        .unwrap()
        .rho0();
    let block = periodic_block(LatticeName::Square, [10, 10, 1], q);
    let model = common::fluid_model(kernel, rho0, s, ShapeScheme::Sph);
    let sim0 =
        Simulation::new(block.particles.clone(), block.domain.clone(), model.clone()).unwrap();
    let p = &sim0.particles;
    let links = links_of(p, &sim0.neighbours());
    let a = dynamical_matrix(&model.interaction(), 2, &p.x, &p.m, &links).unwrap();
    let m = modes(&a, 2, &p.m, &boundary_particles(&links), 1).unwrap();
    let top = &m.modes[0];
    let gamma = top.growth_rate;
    assert!(gamma > 0.5, "{gamma}");
    let a0 = 1e-8 * q;
    let mut particles = block.particles.clone();
    for ((x, v), u) in particles
        .x
        .iter_mut()
        .zip(particles.v.iter_mut())
        .zip(&top.shape)
    {
        for c in 0..2 {
            x[c] += a0 * u[c];
            v[c] = gamma * a0 * u[c];
        }
        block.domain.wrap(x);
    }
    let mut sim = Simulation::new(particles, block.domain.clone(), model).unwrap();
    let amplitude = |sim: &Simulation| {
        let (mut num, mut den) = (0.0, 0.0);
        for ((x, site), u) in sim.particles.x.iter().zip(&block.sites).zip(&top.shape) {
            let d = sim.domain.separation(x, site);
            num += u[0] * d[0] + u[1] * d[1];
            den += u[0] * u[0] + u[1] * u[1];
        }
        num / den
    };
    let dt = 0.02;
    let mut history = vec![(0.0, amplitude(&sim))];
    while history.last().unwrap().1.abs() < 1e-3 * q && sim.time < 40.0 {
        sim.step(dt).unwrap();
        history.push((sim.time, amplitude(&sim)));
    }
    let fit = fit_growth(&history, a0, 1e-4 * q).expect("a growth window");
    let rel = (fit.rate - gamma).abs() / gamma;
    assert!(
        rel < 1e-4,
        "measured {} vs predicted {gamma}: {rel:e}",
        fit.rate
    );
}

/// A uniform free square body in tension (cubic spline, h = Δx, s = 0.1): its fastest modes
/// sit on the boundary (over 90 % of their amplitude on the particles missing neighbours),
/// and the fastest bulk mode (under 30 % on the boundary) approaches the periodic lattice's
/// growth rate from below as the body grows, like the lowest commensurate wavenumber 1/N:
/// 2.9 % short at 20², 1.6 % at 30² (bounds 4 % and 2 %).
#[test]
fn a_free_body_shows_boundary_modes_and_the_bulk_tension_instability() {
    use sphstab::solver::scene::Scene;
    use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let lattice = Lattice::new(LatticeName::Square);
    let lin = LinearisedDispersion::continuum(&kernel, &lattice, 1.0, 0.1, SchemeChoice::default())
        .unwrap();
    let k = [std::f64::consts::PI, 0.0, 0.0];
    let lattice_rate = lin.growth_rate(&lin.omega2(&k).unwrap());
    let mut gaps = Vec::new();
    for side in [20, 30] {
        let text = format!(
            "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.0\n\n[[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [{side}.0, {side}.0]\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n[time]\ndt = 0.02\nend = 1.0\n"
        );
        let scene = Scene::parse(&text, "free.toml").unwrap();
        let sim = scene.start().unwrap().sim;
        let p = &sim.particles;
        let links = links_of(p, &sim.neighbours());
        let a = dynamical_matrix(&sim.model.interaction(), 2, &p.x, &p.m, &links).unwrap();
        let m = modes(&a, 2, &p.m, &boundary_particles(&links), 2 * p.len()).unwrap();
        assert!(
            m.modes[0].boundary_fraction > 0.9,
            "{side}: {:?}",
            m.modes[0].boundary_fraction
        );
        let bulk = m
            .modes
            .iter()
            .find(|x| x.boundary_fraction < 0.3)
            .expect("a bulk mode");
        let gap = (lattice_rate - bulk.growth_rate) / lattice_rate;
        eprintln!(
            "{side}²: bulk {} vs lattice {lattice_rate}: gap {gap:e}",
            bulk.growth_rate
        );
        assert!(gap > 0.0, "{side}: {gap}");
        gaps.push(gap);
    }
    assert!(
        gaps[0] < 0.04 && gaps[1] < 0.02 && gaps[1] < gaps[0],
        "{gaps:?}"
    );
}

/// A free rectangular body in tension (12 × 9 particles, so no x ↔ y symmetry doubles its
/// modes): the few-modes path (the toolkit's tridiagonalisation and inverse iteration) and
/// faer's full decomposition give the same spectrum within 16 n ε ‖A‖ (each within 8 n ε ‖A‖
/// of the truth), and the same mode shapes up to sign where a mode is separated from the rest
/// of the spectrum, within 16 n ε ‖A‖ over that gap (Davis–Kahan, both sides' errors).
#[test]
fn the_few_modes_path_agrees_with_faers_full_decomposition() {
    use sphstab::solver::scene::Scene;
    let text = "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.3\n\n[[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [12.0, 9.0]\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n[time]\ndt = 0.02\nend = 1.0\n";
    let sim = Scene::parse(text, "free.toml")
        .unwrap()
        .start()
        .unwrap()
        .sim;
    let p = &sim.particles;
    let links = links_of(p, &sim.neighbours());
    let a = dynamical_matrix(&sim.model.interaction(), 2, &p.x, &p.m, &links).unwrap();
    let order = a.nrows();
    let few = 4;
    assert!(few <= order / FEW_MODES, "the few-modes path");
    let boundary = boundary_particles(&links);
    let toolkit = modes(&a, 2, &p.m, &boundary, few).unwrap();
    let faer = modes(&a, 2, &p.m, &boundary, order).unwrap();
    assert!(toolkit.self_adjoint && faer.self_adjoint);
    let norm = faer.omega2.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let tol = 16.0 * order as f64 * f64::EPSILON * norm;
    for (x, y) in toolkit.omega2.iter().zip(&faer.omega2) {
        assert!((x - y).abs() <= tol, "ω² {x} vs {y}");
    }
    assert_eq!(toolkit.modes.len(), few);
    for (k, (t, f)) in toolkit.modes.iter().zip(&faer.modes).enumerate() {
        assert!((t.omega2 - f.omega2).abs() <= tol);
        let gap = faer
            .omega2
            .iter()
            .enumerate()
            .filter(|&(m, _)| m != k)
            .map(|(_, w)| (w - f.omega2).abs())
            .fold(f64::INFINITY, f64::min);
        if gap < 1e-6 * norm {
            continue;
        }
        // Unit shapes in the displacement norm: compare up to sign.
        let d: f64 = t
            .shape
            .iter()
            .zip(&f.shape)
            .map(|(u, v)| u[0] * v[0] + u[1] * v[1])
            .sum();
        let err = t
            .shape
            .iter()
            .zip(&f.shape)
            .flat_map(|(u, v)| (0..2).map(move |c| (u[c] - d.signum() * v[c]).abs()))
            .fold(0.0, f64::max);
        let bound = 4.0 * tol / gap;
        assert!(
            err <= bound,
            "mode {k}: shape {err:e} > {bound:e} (gap {gap:e})"
        );
        assert!((t.participation - f.participation).abs() <= 4.0 * bound);
        eprintln!("mode {k}: ω² {} gap {gap:e} shape error {err:e}", t.omega2);
    }
}
