//! Tensile instability on the chain.

use super::*;

/// The cubic spline in 1D written out from docs/conventions.md: W = (2/3) f.
pub(super) fn cubic_w(q: f64) -> (f64, f64, f64) {
    let s = 2.0 / 3.0;
    if q < 1.0 {
        (
            s * (1.0 - 1.5 * q * q + 0.75 * q * q * q),
            s * (-3.0 * q + 2.25 * q * q),
            s * (-3.0 + 4.5 * q),
        )
    } else if q < 2.0 {
        let t = 2.0 - q;
        (s * 0.25 * t * t * t, -s * 0.75 * t * t, s * 1.5 * t)
    } else {
        (0.0, 0.0, 0.0)
    }
}

/// Growth rate of the chain from a uniform scan of `n` wavenumbers in (0, π], and the k of
/// the fastest mode.
fn chain_growth(disp: &LatticeDispersion, s: f64, n: usize) -> (f64, f64) {
    let mut best = (0.0, f64::INFINITY);
    for j in 1..=n {
        let k = PI * j as f64 / n as f64;
        let w2 = eigen::omega2(&disp.modal(&[k, 0.0, 0.0]), s).unwrap()[0];
        if w2 < best.1 {
            best = (k, w2);
        }
    }
    (eigen::growth_rate(best.1), best.0)
}

#[test]
fn cubic_spline_chain_at_unit_spacing_follows_the_hand_derived_dispersion() {
    // q = 1: W(0) = 2/3, W(1) = 1/6, W'(1) = −1/2, W''(1) = 1, W(2) = W'(2) = W''(2) = 0, so
    // m/ρ0 = 1/(2/3 + 2/6) = 1, a = (2 W'(1) sin k)² = sin²k, b = 8 W''(1) sin²(k/2) = 4(1 − cos k)
    // and ω² = (1 + 2s) sin²k − 4s(1 − cos k). Terms are O(1): 16 ε absolute.
    let kern = kernel(KernelName::CubicSpline, 1);
    let disp = dispersion(&kern, LatticeName::Chain, 1.0);
    for j in 0..=64 {
        let k = PI * j as f64 / 64.0;
        for s in [-0.45, -0.1, 0.0, 0.2, 1.0] {
            let expected = (1.0 + 2.0 * s) * k.sin().powi(2) - 4.0 * s * (1.0 - k.cos());
            let got = eigen::omega2(&disp.modal(&[k, 0.0, 0.0]), s).unwrap()[0];
            assert!(
                (got - expected).abs() <= 16.0 * EPS,
                "k={k} s={s}: {got} vs {expected}"
            );
        }
    }
}

#[test]
fn cubic_spline_chain_at_unit_spacing_is_unstable_in_tension_and_stable_in_compression() {
    // From ω² = (1 + 2s)(1 − cos²k) − 4s(1 − cos k), concave in cos k: its minimum over the zone
    // is at cos k = −1, ω²(π) = −8s. So every s > 0 grows at γ = √(8s) and −1/2 < s ≤ 0 is
    // stable (both terms ≥ 0).
    let kern = kernel(KernelName::CubicSpline, 1);
    let disp = dispersion(&kern, LatticeName::Chain, 1.0);
    for s in [0.01, 0.2, 1.0] {
        let (gamma, k) = chain_growth(&disp, s, 1000);
        assert!(
            (gamma - (8.0 * s).sqrt()).abs() <= 1e-12,
            "s={s}: γ = {gamma}"
        );
        assert_eq!(k, PI, "the fastest mode is the zone boundary");
    }
    for s in [-0.45, -0.3, -0.1] {
        for j in 1..=1000 {
            let k = PI * j as f64 / 1000.0;
            let w2 = eigen::omega2(&disp.modal(&[k, 0.0, 0.0]), s).unwrap()[0];
            // Round-off of O(1) terms: 16 ε.
            assert!(w2 >= -16.0 * EPS, "s={s} k={k}: ω² = {w2}");
        }
    }
}

#[test]
fn nearest_neighbour_chain_is_unstable_exactly_when_stress_times_curvature_is_positive() {
    // For support/2 ≤ q < support only the neighbour at q interacts: a = (m/ρ0)²(2W'(q) sin k)²,
    // b = 8(m/ρ0) W''(q) sin²(k/2), m/ρ0 = 1/(W(0) + 2W(q)). At k = π, a = 0 and
    // ω²(π) = −8 s W''(q)/(W(0) + 2W(q)). For s > −1/2, ω² = (1+2s)a − s b with a ≥ 0, so a mode
    // grows iff −s b(k) < 0 somewhere, i.e. iff s W''(q) > 0 (worst at k = π).
    let mut checked = 0;
    for name in KernelName::ALL {
        let kern = kernel(name, 1);
        let (lo, hi) = (kern.support() / 2.0, kern.support());
        for i in 1..20 {
            let q = lo + (hi - lo) * i as f64 / 20.0;
            let v = kern.radial(q, 1.0);
            if v.d2w.abs() < 1e-6 {
                continue;
            }
            let disp = dispersion(&kern, LatticeName::Chain, q);
            let w0 = kern.radial(0.0, 1.0).w;
            for s in [-0.4, -0.1, 0.1, 0.4] {
                let closed = -8.0 * s * v.d2w / (w0 + 2.0 * v.w);
                let got = eigen::omega2(&disp.modal(&[PI, 0.0, 0.0]), s).unwrap()[0];
                // a(π) ≈ (sin π ≈ 1.2e-16)² is negligible; rounding of O(1) terms.
                assert!(
                    (got - closed).abs() <= 1e-14 * (1.0 + closed.abs()),
                    "{name} q={q}"
                );
                let (gamma, _) = chain_growth(&disp, s, 256);
                let unstable = s * v.d2w > 0.0;
                // Stable modes have ω² ≥ −(rounding ≈ 1e-15): γ ≤ 1e-7. Unstable ones have
                // γ ≥ √|closed| ≥ √(8·0.1·1e-6/2) ≈ 6e-4.
                assert_eq!(gamma > 1e-7, unstable, "{name} q={q} s={s}: γ = {gamma}");
                if unstable {
                    assert!((gamma - closed.abs().sqrt()).abs() <= 1e-7 * gamma);
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 400);
    // The cubic spline with its closed form written out by hand (not through `Kernel`):
    // W(0) = 2/3, W(q) = (2−q)³/6, W''(q) = 2 − q on [1, 2).
    let kern = kernel(KernelName::CubicSpline, 1);
    for q in [1.1, 1.5, 1.9] {
        let (w, _, d2w) = cubic_w(q);
        assert!((d2w - (2.0 - q)).abs() < 1e-15);
        let disp = dispersion(&kern, LatticeName::Chain, q);
        for s in [-0.3, 0.2] {
            let closed = -8.0 * s * (2.0 - q) / (2.0 / 3.0 + (2.0 - q).powi(3) / 3.0);
            assert!((2.0 * w - (2.0 - q).powi(3) / 3.0).abs() < 1e-15);
            let got = eigen::omega2(&disp.modal(&[PI, 0.0, 0.0]), s).unwrap()[0];
            assert!(
                (got - closed).abs() <= 1e-14,
                "q={q} s={s}: {got} vs {closed}"
            );
        }
    }
}
