//! k-samples and maps.

use super::*;

#[test]
fn k_sample_counts_are_as_documented_and_exclude_zero() {
    for n in [1usize, 2, 5, 8] {
        for lattice in LatticeName::ALL {
            let l = Lattice::new(lattice);
            let d = l.dim() as u32;
            let ks = ksamples::k_samples(&l, n);
            let expected = match lattice {
                LatticeName::Chain => n,
                LatticeName::Square | LatticeName::Sc => (n + 1).pow(d) - 1,
                _ => (2 * n).pow(d) - 1,
            };
            assert_eq!(ks.len(), expected, "{lattice} N={n}");
            for k in &ks {
                assert!(norm(k) > 1e-12, "{lattice} N={n}: k = 0 sampled");
                for c in &k[l.dim()..] {
                    assert_eq!(*c, 0.0);
                }
            }
            for (i, a) in ks.iter().enumerate() {
                for b in &ks[..i] {
                    assert!(
                        norm(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]]) > 1e-9,
                        "{lattice}: duplicate"
                    );
                }
            }
        }
        let chain = ksamples::k_samples(&Lattice::new(LatticeName::Chain), n);
        assert_eq!(chain.last().unwrap()[0], PI, "the zone boundary is sampled");
    }
}

#[test]
fn growth_map_equals_a_direct_per_cell_computation_in_kernel_spacing_stress_order() {
    // Direct: per cell, the smallest ω² over the k-samples from `modal(k).at_stress(s)` (and its
    // largest growth rate). The 3D map evaluates exactly this, so the cells agree to the last
    // bit. The chain map takes the lower envelope of the lines a + s(2a − b) and the square map
    // evaluates the entries as M₁ + s(2M₁ − M₂): the same numbers rounded differently, so there
    // the cells agree to the rounding of the entries, 8 ε of (1+2|s|)|M₁| + |s||M₂| per entry,
    // plus the eigenvalue's 8 ε ‖D‖ (Weyl).
    let kernels = vec![KernelName::CubicSpline, KernelName::WendlandC2];
    let spacings = vec![0.7, 1.0, 1.4];
    let stresses = vec![-0.3, 0.0, 0.2];
    for lattice in [LatticeName::Chain, LatticeName::Square, LatticeName::Sc] {
        let spec = map::MapSpec {
            kernels: kernels.clone(),
            lattice,
            spacings: spacings.clone(),
            stresses: stresses.clone(),
            k_samples: 5,
            branch: Branch::All,
            diffusion: None,
            transport: None,
            smoothing: sphstab::scheme::grad_h::Smoothing::Fixed,
            total_lagrangian: None,
        };
        let ticks = AtomicUsize::new(0);
        let last = AtomicUsize::new(0);
        let cells = map::growth_map(&spec, &|done: u64, total: Option<u64>| {
            ticks.fetch_add(1, Ordering::Relaxed);
            last.fetch_max(done as usize, Ordering::Relaxed);
            assert_eq!(total, Some(6), "the total is the (kernel, spacing) rows");
        })
        .unwrap();
        assert_eq!(
            (ticks.load(Ordering::Relaxed), last.load(Ordering::Relaxed)),
            (6, 6),
            "one report per (kernel, spacing) row, counting up to every row"
        );
        assert_eq!(cells.len(), 18);
        let l = Lattice::new(lattice);
        let dim = l.dim();
        let ks = ksamples::k_samples(&l, 5);
        assert_eq!(map::mode_evaluations(&spec), ks.len() * 18);
        let mut i = 0;
        for &name in &kernels {
            let kern = kernel(name, dim);
            for &q in &spacings {
                let disp = dispersion(&kern, lattice, q);
                for &s in &stresses {
                    let cell = &cells[i];
                    assert_eq!(
                        (cell.kernel, cell.spacing, cell.stress),
                        (name, q, s),
                        "order at {i}"
                    );
                    let mut w2_min = f64::INFINITY;
                    let mut gamma_max: f64 = 0.0;
                    let mut tol: f64 = 0.0;
                    for k in &ks {
                        let m = disp.modal(k);
                        let d = m.at_stress(s);
                        let w2 = eigen::min_eigenvalue(&d, dim, k, Branch::All).unwrap();
                        let entries = (1.0 + 2.0 * s.abs()) * max_abs(&m.m1, dim)
                            + s.abs() * max_abs(&m.m2, dim);
                        tol = tol.max(8.0 * EPS * (entries * dim as f64 + frobenius(&d, dim)));
                        w2_min = w2_min.min(w2);
                        gamma_max = gamma_max.max(eigen::growth_rate(w2));
                    }
                    if dim == 3 {
                        assert_eq!(cell.omega2_min, w2_min, "{lattice} {cell:?}");
                        assert_eq!(cell.growth_rate, gamma_max, "{lattice} {cell:?}");
                    } else {
                        assert!(
                            (cell.omega2_min - w2_min).abs() <= tol,
                            "{lattice} {cell:?} vs {w2_min}"
                        );
                        assert!(
                            (cell.growth_rate.powi(2) - gamma_max.powi(2)).abs() <= tol,
                            "{lattice} {cell:?}"
                        );
                    }
                    // The reported k is a sample at which the direct ω² is that minimum.
                    assert!(ks.contains(&cell.k));
                    let at = eigen::min_eigenvalue(
                        &disp.modal(&cell.k).at_stress(s),
                        dim,
                        &cell.k,
                        Branch::All,
                    )
                    .unwrap();
                    assert!(
                        (at - w2_min).abs() <= tol,
                        "{lattice} {cell:?}: ω²(k) = {at}"
                    );
                    i += 1;
                }
            }
        }
        // Tension on the cubic spline at q = 1 grows (chain: γ = √(8·0.2) exactly at k = π).
        let c = cells
            .iter()
            .find(|c| c.kernel == KernelName::CubicSpline && c.spacing == 1.0 && c.stress == 0.2)
            .unwrap();
        assert!(c.growth_rate > 0.5, "{c:?}");
        if dim == 1 {
            assert!((c.growth_rate - 1.6f64.sqrt()).abs() < 1e-12 && c.k[0] == PI);
        }
    }
}
