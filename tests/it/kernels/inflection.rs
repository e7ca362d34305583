//! Inflection points and curvature.

use super::evaluation::Expansions;
use super::*;

#[test]
fn cubic_spline_inflection_is_exactly_two_thirds() {
    // f'' = −3 + 9/2 q on [0, 1): zero at q = 2/3, where |W'| is largest.
    for dim in DIMS {
        let k = kernel(KernelName::CubicSpline, dim);
        assert_eq!(k.q_max_gradient().as_exact(), Some(&rat(2, 3)), "{dim}D");
        assert_eq!(k.exact(2).roots()[0].as_exact(), Some(&rat(2, 3)), "{dim}D");
    }
}

#[test]
fn cubic_spline_curvature_is_positive_exactly_from_two_thirds_to_two() {
    // f'' = −3 + 9/2 q on [0, 1) and 3/2 (2 − q) on [1, 2): positive on (2/3, 2).
    for dim in DIMS {
        let k = kernel(KernelName::CubicSpline, dim);
        let pc = k.positive_curvature();
        assert_eq!(pc.len(), 1, "{dim}D");
        assert_eq!(pc[0].0.as_exact(), Some(&rat(2, 3)));
        assert_eq!(pc[0].1.as_exact(), Some(&int(2)));
    }
}

#[test]
fn wendland_c2_inflection_is_exactly_two_thirds_in_1d_and_one_half_in_2d_3d() {
    // 1D: f = (1 − q/2)³(1 + 3q/2), f' = −3q(1 − q/2)², f'' = 3(1 − q/2)(3q/2 − 1): zero at 2/3.
    // 2D/3D: f = (1 − q/2)⁴(1 + 2q), f' = −5q(1 − q/2)³, f'' = 5(1 − q/2)²(2q − 1): zero at 1/2.
    // In both, W'' > 0 from the inflection to the support.
    for dim in DIMS {
        let k = kernel(KernelName::WendlandC2, dim);
        let q = if dim == 1 { rat(2, 3) } else { rat(1, 2) };
        assert_eq!(k.q_max_gradient().as_exact(), Some(&q), "{dim}D");
        let pc = k.positive_curvature();
        assert_eq!(
            pc,
            vec![(RealPoint::exact(q), RealPoint::exact(int(2)))],
            "{dim}D"
        );
    }
}

#[test]
fn gaussian_maximum_gradient_is_at_one_over_root_two() {
    // W'' ∝ (4q² − 2) e^{−q²} vanishes at 1/√2. Bracketing is decided exactly: lo² ≤ 1/2 ≤ hi².
    for dim in DIMS {
        let k = kernel(KernelName::Gaussian, dim);
        let q = k.q_max_gradient();
        assert!(q.as_exact().is_none());
        assert!(
            &q.lo * &q.lo <= rat(1, 2) && rat(1, 2) <= &q.hi * &q.hi,
            "{q:?}"
        );
        // The isolating interval is ≤ 1e-15 wide, the f64 of 1/√2 within half an ulp.
        assert!((q.value() - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        assert_eq!(k.exact(2).roots(), vec![q]);
    }
}

/// Sign changes of `f` on a uniform grid of `n` cells over `[a, b)`, each refined by bisection
/// until the bracket is two adjacent f64s.
fn bisection_roots(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> Vec<f64> {
    let mut roots = Vec::new();
    let grid: Vec<f64> = (0..n).map(|i| a + (b - a) * i as f64 / n as f64).collect();
    for w in grid.windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (flo, fhi) = (f(lo), f(hi));
        if flo == 0.0 {
            roots.push(lo);
            continue;
        }
        if flo.signum() == fhi.signum() || fhi == 0.0 {
            continue;
        }
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if f(mid).signum() == flo.signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        roots.push(0.5 * (lo + hi));
    }
    roots
}

#[test]
fn second_derivative_roots_and_maximum_gradient_agree_with_an_independent_bisection() {
    // Tolerance 1e-12. Bisection on the f64 W'' converges to where the computed sign flips;
    // the computed W'' is within 1e-14·S of the true one (previous test), so the flip lies
    // within 1e-14·S/|W'''| of the true root. That window is computed exactly below for every
    // root and asserted to be under 1e-13; the exact roots are isolated to 1e-15. The grid
    // (4000 cells) is much finer than the root spacing, and a missed pair would show up as a
    // count mismatch.
    let mut worst = 0.0f64;
    let mut worst_window = 0.0f64;
    for name in KernelName::ALL {
        for dim in DIMS {
            let k = kernel(name, dim);
            let r = k.support();
            let all = k.exact(2).roots();
            let exact: Vec<&RealPoint> = all
                .iter()
                .filter(|p| p.lo.is_positive() && to_f64(&p.hi) < r)
                .collect();
            let bis = bisection_roots(|q| k.d2w(q), 0.0, r, 4000);
            assert_eq!(
                exact.len(),
                bis.len(),
                "{name} {dim}D: exact {exact:?}, bisection {bis:?}"
            );
            let exp = Expansions::new(&k, 2);
            for (e, b) in exact.iter().zip(&bis) {
                let (s, slope) = exp.condition(&e.representative());
                let window = 1e-14 * to_f64(&s) / to_f64(&slope).abs();
                assert!(
                    window < 1e-13,
                    "{name} {dim}D: sign window {window:e} at {e}"
                );
                worst_window = worst_window.max(window);
                let diff = (e.value() - b).abs();
                assert!(diff <= 1e-12, "{name} {dim}D: {e} vs {b}");
                worst = worst.max(diff);
            }
            if !k.is_gaussian() {
                // C² at the support: W'' also vanishes there (from the left), exactly.
                assert_eq!(
                    all.last().and_then(RealPoint::as_exact),
                    Some(&name.support())
                );
            }
            // The largest |W'| is at an inflection point (W' vanishes at 0 and R, W'' is
            // continuous): the bisection root with the largest |W'|.
            let q_star = bis
                .iter()
                .copied()
                .max_by(|a, b| k.dw(*a).abs().total_cmp(&k.dw(*b).abs()))
                .expect("a kernel has an inflection point");
            let q = k.q_max_gradient();
            assert!(
                (q.value() - q_star).abs() <= 1e-12,
                "{name} {dim}D: {q} vs {q_star}"
            );
            // And it is the global maximum over a fine grid (to rounding: 1e-15 relative).
            let peak = k.dw(q.value()).abs();
            for i in 0..4000 {
                let x = r * i as f64 / 4000.0;
                assert!(
                    k.dw(x).abs() <= peak * (1.0 + 1e-15),
                    "{name} {dim}D at {x}"
                );
            }
        }
    }
    eprintln!(
        "largest |exact root − bisection root| of W'': {worst:e}; largest sign window {worst_window:e}"
    );
}

#[test]
fn positive_curvature_intervals_match_the_sign_of_d2w_on_a_grid() {
    // W'' > 0 exactly inside the reported intervals. Points within 1e-12 of an interval end are
    // skipped (the sign there is within the round-off window of the previous test).
    for name in KernelName::ALL {
        for dim in DIMS {
            let k = kernel(name, dim);
            let intervals: Vec<(f64, f64)> = k
                .positive_curvature()
                .iter()
                .map(|(a, b)| (a.value(), b.value()))
                .collect();
            assert!(!intervals.is_empty(), "{name} {dim}D");
            let r = k.support();
            for i in 0..2000 {
                let x = r * (i as f64 + 0.5) / 2000.0;
                if intervals
                    .iter()
                    .any(|&(a, b)| (x - a).abs() < 1e-12 || (x - b).abs() < 1e-12)
                {
                    continue;
                }
                let inside = intervals.iter().any(|&(a, b)| a < x && x < b);
                assert_eq!(
                    k.d2w(x) > 0.0,
                    inside,
                    "{name} {dim}D at {x}: {intervals:?}"
                );
            }
        }
    }
}
