//! `sphstab modes`: the finite-configuration modes against the solver (from the dense and the
//! sparse path), and the dense path's two self-adjoint solves (inverse iteration for a few
//! modes, faer's full decomposition for many) against each other.

use crate::common;

use faer::Mat;

use sphstab::kernel::{Kernel, KernelName};
use sphstab::lattice::{Lattice, LatticeName};
use sphstab::scheme::forces::Link;
use sphstab::scheme::shape::ShapeScheme;
use sphstab::solver::growth::fit_growth;
use sphstab::solver::lattice_block::periodic_block;
use sphstab::solver::simulation::{Simulation, links_of};
use sphstab::stability::configuration::{FEW_MODES, Modes, dynamical_matrix, modes};
use sphstab::stability::dispersion::LatticeDispersion;
use sphstab::stability::regions::{Region, regions};
use sphstab::stability::sparse_modes::sparse_modes;

/// The fastest mode of a `cells × cells` periodic square block in tension (cubic spline,
/// q = 1, s = 0.1) from the dense or the sparse path, seeded in the solver at 1e-8 Δx on its
/// growing eigenvector: the predicted and the measured growth rate.
fn seeded_growth(cells: usize, sparse: bool) -> (f64, f64) {
    let q = 1.0;
    let s = 0.1;
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let rho0 = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Square), q)
        .unwrap()
        .rho0();
    let block = periodic_block(LatticeName::Square, [cells, cells, 1], q);
    let model = common::fluid_model(kernel, rho0, s, ShapeScheme::Sph);
    let sim0 =
        Simulation::new(block.particles.clone(), block.domain.clone(), model.clone()).unwrap();
    let p = &sim0.particles;
    let links = links_of(p, &sim0.neighbours());
    let m = if sparse {
        let sites = regions(&p.x, &links);
        sparse_modes(&model.interaction(), p.cloud(&links), &sites, 1, &|_, _| {})
            .unwrap()
            .0
    } else {
        let a = dynamical_matrix(&model.interaction(), 2, &p.x, &p.m, &links).unwrap();
        modes(&a, 2, &p.m, &regions(&p.x, &links), 1).unwrap()
    };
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
    (gamma, fit.rate)
}

/// The dense path's fastest mode of a 10 × 10 block, seeded in the solver, grows at the rate
/// its eigen-solve gives: within 1e-4, the leapfrog's own deviation −γ³Δt²/24 at Δt = 0.02
/// being 1.3e-5 and the fit window's nonlinearity below that.
#[test]
fn a_seeded_mode_grows_at_its_predicted_rate() {
    let (gamma, measured) = seeded_growth(10, false);
    let rel = (measured - gamma).abs() / gamma;
    assert!(
        rel < 1e-4,
        "measured {measured} vs predicted {gamma}: {rel:e}"
    );
}

/// The same on a 90 × 90 block (a 16 200 × 16 200 matrix, above the dense limit) with the
/// sparse path's fastest mode (one vector of a degenerate eigenspace, which grows at the
/// space's rate like any other): within the same 1e-4.
#[test]
fn a_seeded_mode_of_the_sparse_path_grows_at_its_predicted_rate() {
    let (gamma, measured) = seeded_growth(90, true);
    let rel = (measured - gamma).abs() / gamma;
    eprintln!("measured {measured} vs predicted {gamma}: {rel:e}");
    assert!(
        rel < 1e-4,
        "measured {measured} vs predicted {gamma}: {rel:e}"
    );
}

/// A uniform free square body in tension (cubic spline, h = Δx, s = 0.1): its fastest modes
/// sit on the boundary (over 90 % of their amplitude on the particles missing neighbours),
/// and the fastest bulk mode (under 30 % on the boundary) approaches the periodic lattice's
/// growth rate from below as the body grows, like the lowest commensurate wavenumber 1/N:
/// 2.9 % short at 20², 1.6 % at 30² (bounds 4 % and 2 %).
#[test]
fn a_free_body_shows_boundary_modes_and_the_bulk_tension_instability() {
    use sphstab::stability::linearised::{LinearisedDispersion, SchemeChoice};
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let lattice = Lattice::new(LatticeName::Square);
    let lin = LinearisedDispersion::continuum(&kernel, &lattice, 1.0, 0.1, SchemeChoice::default())
        .unwrap();
    let k = [std::f64::consts::PI, 0.0, 0.0];
    let lattice_rate = lin.growth_rate(&lin.omega2(&k).unwrap());
    let mut gaps = Vec::new();
    for side in [20, 30] {
        let sim = common::free_body(
            &format!("shape = \"box\"\nlo = [0.0, 0.0]\nhi = [{side}.0, {side}.0]"),
            1.0,
        );
        let p = &sim.particles;
        let links = links_of(p, &sim.neighbours());
        let a = dynamical_matrix(&sim.model.interaction(), 2, &p.x, &p.m, &links).unwrap();
        let m = modes(&a, 2, &p.m, &regions(&p.x, &links), 2 * p.len()).unwrap();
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
/// modes): the few-modes path (faer's tridiagonalisation and inverse iteration) and
/// faer's full decomposition give the same spectrum within 16 n ε ‖A‖ (each within 8 n ε ‖A‖
/// of the truth), and the same mode shapes up to sign where a mode is separated from the rest
/// of the spectrum, within 16 n ε ‖A‖ over that gap (Davis–Kahan, both sides' errors).
#[test]
fn the_few_modes_path_agrees_with_faers_full_decomposition() {
    let few = 4;
    let (few_path, faer) = few_and_all_modes(ShapeScheme::Sph, few);
    assert!(few_path.self_adjoint && faer.self_adjoint);
    let norm = faer.omega2.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let order = faer.omega2.len();
    let tol = 16.0 * order as f64 * f64::EPSILON * norm;
    for (x, y) in few_path.omega2.iter().zip(&faer.omega2) {
        assert!((x - y).abs() <= tol, "ω² {x} vs {y}");
    }
    assert_eq!(few_path.modes.len(), few);
    for (k, (t, f)) in few_path.modes.iter().zip(&faer.modes).enumerate() {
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
        let err = shape_difference(&t.shape, &f.shape);
        let bound = 4.0 * tol / gap;
        assert!(
            err <= bound,
            "mode {k}: shape {err:e} > {bound:e} (gap {gap:e})"
        );
        assert!((t.participation - f.participation).abs() <= 4.0 * bound);
        eprintln!("mode {k}: ω² {} gap {gap:e} shape error {err:e}", t.omega2);
    }
}

/// The modes of a free 13 × 10 body (h = 1.3, in tension) of `scheme`: the `few` fastest from
/// the few-modes path, and every mode from faer's full decomposition.
fn few_and_all_modes(scheme: ShapeScheme, few: usize) -> (Modes, Modes) {
    let mut sim = common::free_body("shape = \"box\"\nlo = [0.0, 0.0]\nhi = [12.0, 9.0]", 1.3);
    sim.model.scheme = scheme;
    let p = &sim.particles;
    let links = links_of(p, &sim.neighbours());
    let a = dynamical_matrix(&sim.model.interaction(), 2, &p.x, &p.m, &links).unwrap();
    let order = a.nrows();
    assert!(few <= order / FEW_MODES, "the few-modes path");
    let boundary = regions(&p.x, &links);
    (
        modes(&a, 2, &p.m, &boundary, few).unwrap(),
        modes(&a, 2, &p.m, &boundary, order).unwrap(),
    )
}

/// The largest entry of `u ∓ v` for two unit 2D mode shapes, the sign taken to match them
/// (a mode's sign is arbitrary).
fn shape_difference(u: &[sphstab::lattice::Vec3], v: &[sphstab::lattice::Vec3]) -> f64 {
    let d: f64 = u
        .iter()
        .zip(v)
        .map(|(a, b)| a[0] * b[0] + a[1] * b[1])
        .sum();
    u.iter()
        .zip(v)
        .flat_map(|(a, b)| (0..2).map(move |c| (a[c] - d.signum() * b[c]).abs()))
        .fold(0.0, f64::max)
}

/// The particles of the scene `body` (a square lattice of unit spacing, h = 1.3) and where
/// they sit.
fn scene_regions(body: &str) -> (Vec<sphstab::lattice::Vec3>, Vec<Region>) {
    let sim = common::free_body(body, 1.3);
    let p = &sim.particles;
    let links = links_of(p, &sim.neighbours());
    (p.x.clone(), regions(&p.x, &links))
}

/// A ring (radii 5 and 14, h = 1.3) has two surfaces: the particles missing neighbours
/// within a support (2h = 2.6) of the inner edge line the void, those near the outer edge
/// are its boundary. So every void particle lies inside the mid-radius 9.5 and every
/// boundary particle outside it, and the first row of sites at each edge (within one spacing)
/// is entirely void, resp. boundary. A square box has a boundary and no void, a periodic
/// block neither.
#[test]
fn a_rings_inner_edge_lines_a_void_and_its_outer_edge_is_its_boundary() {
    let (x, r) = scene_regions(
        "shape = \"ring\"\ncentre = [0.0, 0.0]\ninner_radius = 5.0\nouter_radius = 14.0",
    );
    let radius = |i: usize| x[i][0].hypot(x[i][1]);
    let (mut voids, mut boundary) = (0, 0);
    for (i, region) in r.iter().enumerate() {
        match region {
            Region::Void => {
                voids += 1;
                assert!(radius(i) < 9.5, "void particle at radius {}", radius(i));
            }
            Region::Boundary => {
                boundary += 1;
                assert!(radius(i) > 9.5, "boundary particle at radius {}", radius(i));
            }
            Region::Interior => {}
        }
        if radius(i) < 6.0 {
            assert_eq!(*region, Region::Void, "radius {}", radius(i));
        }
        if radius(i) > 13.0 {
            assert_eq!(*region, Region::Boundary, "radius {}", radius(i));
        }
    }
    eprintln!(
        "ring: {} particles, {voids} void, {boundary} boundary",
        x.len()
    );
    let (_, square) = scene_regions("shape = \"box\"\nlo = [0.0, 0.0]\nhi = [20.0, 20.0]");
    assert!(square.contains(&Region::Boundary) && !square.contains(&Region::Void));
    let block = periodic_block(LatticeName::Square, [12; 3], 1.0);
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let links = common::block_links(&block, &kernel);
    assert!(
        regions(&block.particles.x, &links)
            .iter()
            .all(|r| *r == Region::Interior)
    );
}

/// Where a particle sits does not depend on the order the particles come in (a CSV or snapshot
/// may list them in any): the ring's particles renumbered so that an inner-edge particle comes
/// first, then reversed, keep every particle's region. In 2D the z coordinates are all equal,
/// so no particle is extreme in z (counting one as such would make its patch the boundary).
#[test]
fn regions_do_not_depend_on_the_particle_order() {
    let sim = common::free_body(
        "shape = \"ring\"\ncentre = [0.0, 0.0]\ninner_radius = 5.0\nouter_radius = 14.0",
        1.3,
    );
    let p = &sim.particles;
    let links = links_of(p, &sim.neighbours());
    let r = regions(&p.x, &links);
    let n = p.len();
    let inner = (0..n)
        .find(|&i| r[i] == Region::Void)
        .expect("a void particle");
    let mut first_inner: Vec<usize> = (0..n).collect();
    first_inner.swap(0, inner);
    let reversed: Vec<usize> = (0..n).rev().collect();
    for order in [first_inner, reversed] {
        // order[new] = old; at[old] = new.
        let mut at = vec![0usize; n];
        for (new, &old) in order.iter().enumerate() {
            at[old] = new;
        }
        let x: Vec<_> = order.iter().map(|&old| p.x[old]).collect();
        let l: Vec<Vec<Link>> = order
            .iter()
            .map(|&old| {
                links[old]
                    .iter()
                    .map(|k| Link {
                        j: at[k.j as usize] as u32,
                        shift: k.shift,
                    })
                    .collect()
            })
            .collect();
        let renumbered = regions(&x, &l);
        for (new, &old) in order.iter().enumerate() {
            assert_eq!(renumbered[new], r[old], "particle {old} (now {new})");
        }
    }
}

/// A mode confined to one particle (A diagonal, −1 on that particle's x and +1 elsewhere, so
/// the fastest mode is that particle's x alone, γ = 1) carries its whole amplitude on the
/// particle's region and sits there; for each region of the ring.
#[test]
fn a_mode_on_one_particle_sits_where_the_particle_does() {
    let (x, r) = scene_regions(
        "shape = \"ring\"\ncentre = [0.0, 0.0]\ninner_radius = 5.0\nouter_radius = 14.0",
    );
    let n = x.len();
    for want in Region::ALL {
        let k = r
            .iter()
            .position(|&q| q == want)
            .expect("a particle of the region");
        let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i == j, i == 2 * k) {
            (false, _) => 0.0,
            (true, true) => -1.0,
            (true, false) => 1.0,
        });
        let m = modes(&a, 2, &vec![1.0; n], &r, 1).unwrap();
        let mode = &m.modes[0];
        assert!(
            (mode.growth_rate - 1.0).abs() < 1e-12,
            "{want:?}: γ {}",
            mode.growth_rate
        );
        assert_eq!(mode.location, want);
        let (b, v) = (mode.boundary_fraction, mode.void_fraction);
        let expected = match want {
            Region::Interior => (0.0, 0.0),
            Region::Boundary => (1.0, 0.0),
            Region::Void => (0.0, 1.0),
        };
        assert!(
            (b - expected.0).abs() < 1e-12 && (v - expected.1).abs() < 1e-12,
            "{want:?}: {b} {v}"
        );
    }
}

/// The general path reports the fastest-growing modes first, not the lowest Re ω²: with
/// eigenvalues ω² = −1 and −1/2 ± 10i (A = [−1] ⊕ [[−1/2, 10], [−10, −1/2]], not symmetric),
/// the complex pair grows at `Re √(1/2 ∓ 10i) = √((√100.25 + 1/2)/2) = 2.2927` and comes
/// first, the real mode (γ = 1) third; to 1e-12 (round-off of a 3 × 3 solve).
#[test]
fn the_general_path_ranks_modes_by_growth_rate() {
    let a = Mat::<f64>::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) => -1.0,
        (1, 1) | (2, 2) => -0.5,
        (1, 2) => 10.0,
        (2, 1) => -10.0,
        _ => 0.0,
    });
    let m = modes(&a, 1, &[1.0; 3], &[Region::Interior; 3], 3).unwrap();
    assert!(!m.self_adjoint);
    let pair = ((100.25f64.sqrt() + 0.5) / 2.0).sqrt();
    let rates: Vec<f64> = m.modes.iter().map(|x| x.growth_rate).collect();
    for (got, want) in rates.iter().zip([pair, pair, 1.0]) {
        assert!((got - want).abs() < 1e-12, "{rates:?}");
    }
    assert!((m.modes[2].omega2 + 1.0).abs() < 1e-12 && m.modes[0].omega2_imag.abs() > 9.9);
    assert_eq!(m.omega2.len(), 3);
    assert!(
        (m.omega2[0] + 1.0).abs() < 1e-12,
        "every ω², ascending: {:?}",
        m.omega2
    );
}

/// The general path's two solves (faer's eigenvalues with inverse iteration on its Hessenberg
/// form for a few modes, faer's full decomposition for many) on a free body of the corrected scheme, whose
/// matrix is not symmetric at the boundary: the same every Re ω² and the same fastest modes.
/// Both are backward stable, so eigenvalues agree within κ ε ‖A‖ (1e-8 ‖A‖ allows condition
/// numbers κ up to 10⁷, the oracle's general tolerance); shapes (both turned to the canonical
/// phase, compared up to sign) within κ ε ‖A‖ / gap for κ = 10⁴, where the mode's eigenvalue is
/// separated from the rest by at least 1e-6 ‖A‖ (the four fastest modes here: gaps of 3e-5 ‖A‖,
/// bounds near 7e-8).
#[test]
fn the_general_few_modes_path_agrees_with_faers_full_decomposition() {
    let few = 4;
    let (few_path, faer) = few_and_all_modes(ShapeScheme::Corrected, few);
    assert!(!few_path.self_adjoint && !faer.self_adjoint);
    let norm = faer.omega2.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for (x, y) in few_path.omega2.iter().zip(&faer.omega2) {
        assert!((x - y).abs() <= 1e-8 * norm, "Re ω² {x} vs {y}");
    }
    assert_eq!(few_path.modes.len(), few);
    assert!(
        few_path.modes[0].growth_rate > 0.0,
        "the tension instability is found"
    );
    let mut compared = 0;
    for (k, (t, f)) in few_path.modes.iter().zip(&faer.modes).enumerate() {
        assert!((t.growth_rate - f.growth_rate).abs() <= 1e-8 * norm.sqrt());
        let gap = faer
            .omega2
            .iter()
            .map(|w| (w - f.omega2).abs())
            .filter(|&d| d > 1e-9 * norm)
            .fold(f64::INFINITY, f64::min);
        if gap < 1e-6 * norm || (t.omega2 - f.omega2).abs() > 1e-8 * norm {
            continue;
        }
        let err = shape_difference(&t.shape, &f.shape);
        let bound = 1e4 * f64::EPSILON * norm / gap;
        eprintln!(
            "mode {k}: ω² {}, gap {gap:e}, shape error {err:e} (bound {bound:e})",
            t.omega2
        );
        assert!(err <= bound, "mode {k}: shape error {err:e} > {bound:e}");
        compared += 1;
    }
    assert_eq!(compared, few, "every shape compared");
}
