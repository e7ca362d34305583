//! Neighbour search.

use super::*;

/// Compares the list with the brute-force search: same neighbours in the same (increasing j)
/// set, separations and distances equal to round-off (both form `x_i − x_j` with one image
/// shift, so they differ by at most a few ulps of the box length).
fn assert_neighbours_match(p: &Particles, dom: &Domain, radius: f64) {
    let nl = NeighbourList::build(p, dom, radius);
    let brute = brute_pairs(&p.x, dom, radius);
    let scale = dom.length.iter().fold(radius, |a, &b| a.max(b));
    let tol = 4.0 * EPS * scale;
    let mut total = 0;
    for (i, want) in brute.iter().enumerate() {
        let mut got: Vec<_> = nl.of(i).to_vec();
        got.sort_by_key(|n| n.j);
        let got_j: Vec<usize> = got.iter().map(|n| n.j as usize).collect();
        let want_j: Vec<usize> = want.iter().map(|w| w.0).collect();
        assert_eq!(got_j, want_j, "neighbours of particle {i}");
        for (g, w) in got.iter().zip(want) {
            for c in 0..3 {
                assert!((g.dx[c] - w.1[c]).abs() <= tol, "dx of ({i}, {})", w.0);
            }
            assert!((g.r() - w.2).abs() <= tol, "r of ({i}, {})", w.0);
        }
        total += want.len();
    }
    assert_eq!(nl.pairs(), total);
}

/// The Verlet list after many small moves equals a fresh brute-force search every step: the
/// same pairs within the support, separations to round-off (tolerance as above), and kernel
/// values `W(r)`, `W'(r)/r` to 1e-14 relative (the same f64 evaluation of the same r up to a
/// few ulps of r); the skin saves rebuilds (fewer than one per five steps here) but never a pair.
#[test]
fn the_verlet_list_equals_a_fresh_search_after_every_move() {
    let kern = kernel(KernelName::CubicSpline, 2);
    let h = 0.5;
    let radius = kern.support() * h;
    for periodic in [true, false] {
        let dom = Domain {
            dim: 2,
            length: [6.0, 5.0, 0.0],
            periodic: [periodic, periodic, false],
        };
        let mut rng = Rng(77);
        let mut p = random_particles(2, &dom, 300, &mut rng);
        let v: Vec<Vec3> = (0..p.len())
            .map(|_| [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0])
            .collect();
        let mut verlet = VerletList::new(&p, &dom, &kern, h);
        let steps = 200;
        for _ in 0..steps {
            for (x, vi) in p.x.iter_mut().zip(&v) {
                x[0] += 0.002 * vi[0];
                x[1] += 0.002 * vi[1];
                dom.wrap(x);
            }
            verlet.update(&p, &dom, &kern, h);
            let nl = verlet.list().full();
            let brute = brute_pairs(&p.x, &dom, radius);
            let tol = 4.0 * EPS * 6.0;
            for (i, want) in brute.iter().enumerate() {
                let mut got: Vec<_> = nl.of(i).to_vec();
                got.sort_by_key(|n| n.j);
                let got_j: Vec<usize> = got.iter().map(|n| n.j as usize).collect();
                let want_j: Vec<usize> = want.iter().map(|w| w.0).collect();
                assert_eq!(got_j, want_j, "neighbours of particle {i}");
                for (g, w) in got.iter().zip(want) {
                    assert!((g.r() - w.2).abs() <= tol, "r of ({i}, {})", w.0);
                    for c in 0..2 {
                        assert!((g.dx[c] - w.1[c]).abs() <= tol);
                    }
                    let rv = kern.radial(w.2, h);
                    assert!((g.w - rv.w).abs() <= 1e-14 * rv.w.abs().max(1e-300) + 1e-300);
                    let dwr = rv.dw / w.2;
                    assert!(
                        (g.dwr - dwr).abs() <= 1e-13 * dwr.abs(),
                        "{} vs {dwr}",
                        g.dwr
                    );
                }
            }
        }
        assert!(verlet.skin() > 0.0);
        assert!(
            verlet.rebuilds() > 1 && verlet.rebuilds() < steps / 5,
            "{} rebuilds in {steps} steps",
            verlet.rebuilds()
        );
    }
}

fn random_particles(dim: usize, dom: &Domain, n: usize, rng: &mut Rng) -> Particles {
    let x: Vec<Vec3> = (0..n)
        .map(|_| {
            std::array::from_fn(|a| {
                if a < dim {
                    rng.range(0.0, dom.length[a])
                } else {
                    0.0
                }
            })
        })
        .collect();
    Particles {
        dim,
        v: vec![[0.0; 3]; n],
        m: vec![1.0; n],
        rho: vec![1.0; n],
        sigma: vec![0.0; n],
        dev: Vec::new(),
        x,
    }
}

/// 100 cases from a fixed seed (the same points every run, as the SplitMix64 scenes), with no
/// regression file written (failures print their minimal input).
fn neighbour_config() -> ProptestConfig {
    ProptestConfig {
        cases: 100,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_0f11),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(neighbour_config())]


    #[test]
    fn neighbour_list_equals_a_brute_force_minimum_image_search(
        dim in 1usize..=3,
        periodic in proptest::array::uniform3(any::<bool>()),
        sides in proptest::array::uniform3(2.05f64..8.0),
        radius in 0.3f64..1.5,
        n in 0usize..=60,
        seed in any::<u64>(),
    ) {
        let dom = Domain {
            dim,
            length: std::array::from_fn(|a| if a < dim { sides[a] * radius } else { 0.0 }),
            periodic: std::array::from_fn(|a| a < dim && periodic[a]),
        };
        let p = random_particles(dim, &dom, n, &mut Rng(seed));
        assert_neighbours_match(&p, &dom, radius);
    }
}

/// Axes with one or two cells (periodic boxes of 2.05–2.9 radii, open extents below two radii
/// or particles in one plane) visit every cell of the axis, without repeats.
#[test]
fn neighbour_list_equals_a_brute_force_minimum_image_search_in_boxes_with_fewer_than_three_cells_per_axis()
 {
    let cases: [(usize, Vec3, [bool; 3]); 6] = [
        (1, [2.05, 0.0, 0.0], [true, false, false]),
        (1, [1.5, 0.0, 0.0], [false, false, false]),
        (2, [2.05, 2.9, 0.0], [true, true, false]),
        (2, [2.5, 0.7, 0.0], [true, false, false]),
        (3, [2.05, 2.5, 2.9], [true, true, true]),
        (3, [0.5, 2.2, 5.0], [false, true, true]),
    ];
    for (c, (dim, length, periodic)) in cases.into_iter().enumerate() {
        let dom = Domain {
            dim,
            length,
            periodic,
        };
        for n in [0, 1, 2, 17, 60] {
            let p = random_particles(dim, &dom, n, &mut Rng(100 + c as u64));
            assert_neighbours_match(&p, &dom, 1.0);
        }
    }
}
