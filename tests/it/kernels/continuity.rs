//! Continuity and smoothness.

use super::*;

#[test]
fn w_dw_d2w_are_exactly_continuous_at_every_knot_and_the_support() {
    for name in polynomial_kernels() {
        for dim in DIMS {
            let k = kernel(name, dim);
            for b in design(name, dim).knots() {
                for order in 0..3 {
                    // Both through the shape's k-th derivative and through the stored W', W''
                    // that the f64 path evaluates.
                    assert!(
                        k.exact(0).jump(order, &b).is_zero(),
                        "{name} {dim}D f^({order}) at {b}"
                    );
                    assert!(
                        k.exact(order).jump(0, &b).is_zero(),
                        "{name} {dim}D stored f^({order}) at {b}"
                    );
                }
            }
        }
    }
}

#[test]
fn splines_are_exactly_c2_c3_c4_at_every_knot_and_no_smoother() {
    // A B-spline of degree n is C^{n−1} at its knots, its n-th derivative jumping there:
    // M4 (n = 3) C², M5 (n = 4) C³, M6 (n = 5) C⁴.
    for (name, c) in [
        (KernelName::CubicSpline, 2usize),
        (KernelName::QuarticSpline, 3),
        (KernelName::QuinticSpline, 4),
    ] {
        assert_eq!(name.smoothness(), c, "{name}");
        for dim in DIMS {
            let f = kernel(name, dim).exact(0).clone();
            for b in design(name, dim).knots() {
                for order in 0..=c {
                    assert!(
                        f.jump(order, &b).is_zero(),
                        "{name} {dim}D f^({order}) at {b}"
                    );
                }
                assert!(
                    !f.jump(c + 1, &b).is_zero(),
                    "{name} {dim}D f^({}) at {b}",
                    c + 1
                );
            }
        }
    }
}

#[test]
fn wendland_kernels_vanish_at_the_support_to_their_exact_order() {
    // Wendland C2k has 2k continuous derivatives at the support: (1 − q/2)₊ᵐ with m = 3, 5, 7
    // in 1D (so f^(2k+1) jumps there) and m = 4, 6, 8 in 2D/3D (f^(m) is the first to jump).
    for (name, two_k, m_1d, m_nd) in [
        (KernelName::WendlandC2, 2usize, 3usize, 4usize),
        (KernelName::WendlandC4, 4, 5, 6),
        (KernelName::WendlandC6, 6, 7, 8),
    ] {
        assert_eq!(name.smoothness(), two_k, "{name}");
        for dim in DIMS {
            let f = kernel(name, dim).exact(0).clone();
            let m = if dim == 1 { m_1d } else { m_nd };
            let two = int(2);
            for order in 0..=two_k {
                assert!(f.jump(order, &two).is_zero(), "{name} {dim}D f^({order})");
            }
            for order in two_k + 1..m {
                assert!(f.jump(order, &two).is_zero(), "{name} {dim}D f^({order})");
            }
            assert!(!f.jump(m, &two).is_zero(), "{name} {dim}D f^({m})");
            if dim == 1 {
                assert_eq!(m, two_k + 1);
            }
        }
    }
}

#[test]
fn truncated_gaussian_is_smooth_inside_and_jumps_at_its_cut() {
    // One piece on [0, 3): no interior breakpoint; the prefactors P₀ = 1, P₁ = −2q,
    // P₂ = 4q² − 2 jump at q = 3 by −1, 6, −34.
    for dim in DIMS {
        let k = kernel(KernelName::Gaussian, dim);
        for order in 0..3 {
            assert_eq!(k.exact(order).breaks(), &[int(0), int(3)]);
        }
        assert_eq!(k.exact(0).jump(0, &int(3)), int(-1));
        assert_eq!(k.exact(1).jump(0, &int(3)), int(6));
        assert_eq!(k.exact(2).jump(0, &int(3)), int(-34));
    }
}
