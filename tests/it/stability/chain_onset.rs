//! Onset of instability on the chain.

use super::chain_tension::cubic_w;
use super::*;

#[test]
fn cubic_spline_tension_onset_interval_is_exactly_two_thirds_to_two() {
    // Σ_{n odd} f''(nq) with f'' = −3 + 9x/2 (x < 1), 3(2 − x)/2 (1 ≤ x < 2):
    // on (1/2, 2/3) it is f''(q) + f''(3q) = −3 + 9q/2 + 3 − 9q/2 ≡ 0 (no interval either way);
    // on [2/3, 1) only f''(q) = −3 + 9q/2 > 0 for q > 2/3; on [1, 2) f''(q) = 3(2 − q)/2 > 0.
    let cubic = kernel(KernelName::CubicSpline, 1);
    let iv = onset::onset_intervals(&cubic, 0.5, 2.0);
    assert_eq!(iv.tension.len(), 1, "{:?}", iv.tension);
    let (a, b) = &iv.tension[0];
    assert_eq!(a.as_exact(), Some(&rat(2, 3)));
    assert_eq!(b.as_exact(), Some(&int(2)));
    assert!(iv.compression.is_empty(), "{:?}", iv.compression);
}

/// `(a(k), b(k), b_abs(k))` on the chain from sums written here: `a = (m/ρ0)²(2 Σ W'(nq) sin nk)²`,
/// `b = 8 (m/ρ0) Σ W''(nq) sin²(nk/2)`, and `b` with |W''| (its rounding scale).
fn chain_ab(kern: &Kernel, q: f64, k: f64) -> (f64, f64, f64) {
    let mut w = kern.radial(0.0, 1.0).w;
    let (mut g, mut b, mut b_abs) = (0.0, 0.0, 0.0);
    let mut n = 1;
    while (n as f64) * q < kern.support() {
        let v = kern.radial(n as f64 * q, 1.0);
        w += 2.0 * v.w;
        g += v.dw * (n as f64 * k).sin();
        let s2 = (0.5 * n as f64 * k).sin().powi(2);
        b += v.d2w * s2;
        b_abs += v.d2w.abs() * s2;
        n += 1;
    }
    let mor = 1.0 / w;
    (4.0 * mor * mor * g * g, 8.0 * mor * b, 8.0 * mor * b_abs)
}

/// Brute-force critical stress of one sign: bisection over s of "some k of the set has
/// ω²(k, s) < −τ", τ = 64 ε ((1 + 2|s|) a + |s| b_abs) the rounding of ω² at that k (so modes
/// whose ω² is only rounding never count). The k-set: 4096 uniform points of (0, π] (π
/// included), 61 log-spaced points in [1e-7, 1e-3] (for onsets in the long-wavelength limit),
/// then 2001 points within one grid step of the first unstable k. The unstable set in s is a
/// half-line (ω² is linear in s), so bisection applies; it runs to adjacent floats.
///
/// Accuracy: for an interior minimum of a/(b − 2a) at k*, a grid of step δ errs by
/// ≤ |h''|δ²/8 ≈ 1e-13 |h''| after the zoom (δ ≈ 8e-7); in the k → 0 limit h = L + O(k²) errs by
/// O(1e-14); the threshold shifts s by τ/|b − 2a| ≈ 1e-14 relative. Hence 1e-8 is safe — except
/// where the critical mode is the k → π limit of a 0/0 ratio (b's zone-boundary sum cancelling
/// exactly), which no floating-point scan resolves; such spacings are not used here.
fn brute_critical_stress(kern: &Kernel, q: f64, sign: f64) -> Option<f64> {
    let n1 = 4096;
    let mut ks: Vec<f64> = (1..=n1).map(|j| PI * j as f64 / n1 as f64).collect();
    ks.extend((0..=60).map(|j| 10f64.powf(-7.0 + 4.0 * j as f64 / 60.0)));
    let table = |ks: &[f64]| -> Vec<(f64, f64, f64, f64)> {
        ks.iter()
            .map(|&k| {
                let (a, b, ba) = chain_ab(kern, q, k);
                (k, a, b, ba)
            })
            .collect()
    };
    let unstable_at = |t: &[(f64, f64, f64, f64)], s: f64| -> Option<f64> {
        let mut best = (0.0, 0.0);
        for &(k, a, b, ba) in t {
            let w2 = (1.0 + 2.0 * s) * a - s * b;
            let margin = w2 + 64.0 * EPS * ((1.0 + 2.0 * s.abs()) * a + s.abs() * ba);
            if margin < best.1 {
                best = (k, margin);
            }
        }
        (best.1 < 0.0).then_some(best.0)
    };
    let bisect = |t: &[(f64, f64, f64, f64)]| -> Option<(f64, f64)> {
        let far = sign * 1e6;
        unstable_at(t, far)?;
        let (mut stable, mut unstable) = (0.0f64, far);
        loop {
            let mid = 0.5 * (stable + unstable);
            if mid == stable || mid == unstable {
                break;
            }
            if unstable_at(t, mid).is_some() {
                unstable = mid;
            } else {
                stable = mid;
            }
        }
        Some((unstable, unstable_at(t, unstable).expect("unstable end")))
    };
    let (_, k1) = bisect(&table(&ks))?;
    let step = (PI / n1 as f64).min(k1);
    ks.extend(
        (0..=2000)
            .map(|j| k1 - step + 2.0 * step * j as f64 / 2000.0)
            .filter(|&k| k > 0.0 && k <= PI),
    );
    bisect(&table(&ks)).map(|(s, _)| s)
}

#[test]
fn critical_tension_vanishes_inside_the_exact_tension_intervals() {
    // Inside an interval b(π) > 0 and a(π) = 0, so any s > 0 grows: s_t = 0 up to rounding
    // (a(π) = (m/ρ0)²(2Σ W' sin nπ)² ≈ 1e-33 with sin nπ ≈ n·1.2e-16).
    let mut checked = 0;
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        let iv = onset::onset_intervals(&kern, 0.5, kern.support());
        assert!(!iv.tension.is_empty());
        for (a, b) in &iv.tension {
            let (lo, hi) = (a.value(), b.value());
            for i in 1..10 {
                let q = lo + (hi - lo) * i as f64 / 10.0;
                let c = onset::critical_stress(&kern, q).unwrap();
                let st = c.tension.expect("unstable in tension");
                assert!((0.0..1e-12).contains(&st), "{name} q={q}: s_t = {st}");
                let brute = brute_critical_stress(&kern, q, 1.0).unwrap();
                assert!(brute < 1e-12, "{name} q={q}: brute force s_t = {brute}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 54);
}

#[test]
fn critical_tension_is_positive_outside_the_exact_tension_intervals() {
    // Spacings in [1/2, support + 1/2] at least 0.02 from every interval end (s_t → 0
    // continuously at an end, like (q − end)^p: at 1e-3 past 1/2 the quintic spline's is 1e-14).
    // Past the support nothing interacts (None).
    let mut checked = 0;
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        let (lo, hi) = (0.5, kern.support() + 0.5);
        let iv = onset::onset_intervals(&kern, 0.4, hi + 0.1);
        for i in 0..=120 {
            let q = lo + (hi - lo) * i as f64 / 120.0 + 1e-3;
            let near_or_inside = iv
                .tension
                .iter()
                .any(|(a, b)| q > a.value() - 0.02 && q < b.value() + 0.02);
            if near_or_inside {
                continue;
            }
            let c = onset::critical_stress(&kern, q).unwrap();
            if let Some(st) = c.tension {
                assert!(
                    st > 1e-12,
                    "{name} q={q}: s_t = {st} outside {:?}",
                    iv.tension
                );
            } else {
                assert!(
                    q >= kern.support(),
                    "{name} q={q}: no tension onset inside the support"
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn critical_stress_matches_a_brute_force_bisection_over_stress() {
    // Spacings whose critical modes are resolved (interior minima, zone boundary with b(π) ≠ 0,
    // or no onset): quartic spline at 0.36..0.46 has interior tension minima at k ≈ 1.9–2.1.
    let cases = [
        (KernelName::QuarticSpline, 0.3623),
        (KernelName::QuarticSpline, 0.4123),
        (KernelName::QuarticSpline, 0.4623),
        (KernelName::CubicSpline, 0.9123),
        (KernelName::CubicSpline, 1.3123),
        (KernelName::CubicSpline, 1.7123),
        (KernelName::QuinticSpline, 0.9123),
        (KernelName::QuinticSpline, 1.5123),
        (KernelName::WendlandC2, 0.8123),
        (KernelName::WendlandC2, 1.4123),
        (KernelName::WendlandC6, 0.7123),
        (KernelName::WendlandC6, 1.2123),
    ];
    let mut nontrivial = 0;
    for (name, q) in cases {
        let kern = kernel(name, 1);
        let c = onset::critical_stress(&kern, q).unwrap();
        for (sign, got) in [(1.0, c.tension), (-1.0, c.compression)] {
            let brute = brute_critical_stress(&kern, q, sign);
            match (got, brute) {
                (Some(x), Some(y)) => {
                    assert!(
                        (x - y).abs() <= 1e-8 * y.abs().max(1.0),
                        "{name} q={q} sign {sign}: {x} vs brute {y}"
                    );
                    if y.abs() > 1e-6 {
                        nontrivial += 1;
                    }
                }
                (None, None) => {}
                _ => panic!("{name} q={q} sign {sign}: crate {got:?} vs brute {brute:?}"),
            }
        }
    }
    assert_eq!(
        nontrivial, 3,
        "the quartic cases have s_t ≈ 7.8e-5, 3.0e-3, 6.6e-3"
    );
}

/// `m/ρ0` and the k → 0 moments `A0 = lim a/k² = 4(m/ρ0)²(Σ n W'(nq))²`,
/// `B0 = lim b/k² = 2 (m/ρ0) Σ n² W''(nq)` on the chain.
fn chain_moments(kern: &Kernel, q: f64) -> (f64, f64, f64) {
    let mut w = kern.radial(0.0, 1.0).w;
    let (mut g, mut b) = (0.0, 0.0);
    let mut n = 1;
    while (n as f64) * q < kern.support() {
        let v = kern.radial(n as f64 * q, 1.0);
        let x = n as f64;
        w += 2.0 * v.w;
        g += v.dw * x;
        b += v.d2w * x * x;
        n += 1;
    }
    let mor = 1.0 / w;
    (mor, 4.0 * mor * mor * g * g, 2.0 * mor * b)
}

#[test]
fn critical_compression_is_the_long_wavelength_limit_where_sound_speed_vanishes_first() {
    // s_c = sup over k of a/(b − 2a) on b < 2a, here approached as k → 0, where
    // a/(b − 2a) → A0/(B0 − 2A0): the stress at which c_eff² = (1 + 2s)A0 − s B0 vanishes.
    let cases = [
        (KernelName::CubicSpline, 0.7123),
        (KernelName::CubicSpline, 0.8123),
        (KernelName::QuinticSpline, 0.6623),
        (KernelName::WendlandC2, 1.0123),
        (KernelName::WendlandC2, 1.1623),
        (KernelName::WendlandC4, 0.8623),
    ];
    for (name, q) in cases {
        let kern = kernel(name, 1);
        let (_, a0, b0) = chain_moments(&kern, q);
        let limit = a0 / (b0 - 2.0 * a0);
        let brute = brute_critical_stress(&kern, q, -1.0).unwrap();
        assert!(
            (brute - limit).abs() <= 1e-8 * limit.abs(),
            "{name} q={q}: brute {brute} vs limit {limit}"
        );
        let got = onset::critical_stress(&kern, q)
            .unwrap()
            .compression
            .unwrap();
        assert!(
            (got - limit).abs() <= 1e-8 * limit.abs(),
            "{name} q={q}: {got} vs limit {limit}"
        );
    }
}

#[test]
fn critical_compression_is_none_where_the_cubic_spline_chain_resists_any_compression() {
    let cubic = kernel(KernelName::CubicSpline, 1);
    // (At q = 0.65 compression past s ≈ −6.09 does destabilise: the long-wavelength sound speed
    // vanishes there, which `critical_compression_is_the_long_wavelength_limit…` covers.)
    for q in [0.55, 0.6] {
        assert_eq!(brute_critical_stress(&cubic, q, -1.0), None, "q={q}");
        // Direct check at s = −0.45 (well past the reported −1/2 + ε): ω² ≥ −rounding everywhere.
        for j in 1..=4096 {
            let k = PI * j as f64 / 4096.0;
            let (a, b, ba) = chain_ab(&cubic, q, k);
            let s: f64 = -0.45;
            let w2 = (1.0 + 2.0 * s) * a - s * b;
            assert!(
                w2 >= -64.0 * EPS * ((1.0 + 2.0 * s.abs()) * a + s.abs() * ba),
                "q={q} k={k}"
            );
        }
        let got = onset::critical_stress(&cubic, q).unwrap().compression;
        assert_eq!(got, None, "q={q}");
    }
}

#[test]
fn critical_tension_of_the_cubic_spline_chain_below_two_thirds_is_the_zone_boundary_limit() {
    // On (1/2, 2/3) the neighbours are q, 2q, 3q and f''(q) + f''(3q) ≡ 0, so with k = π − ε:
    // g = Σ(−1)^{n+1} W'(nq) sin nε ≈ ε A, A = Σ(−1)^{n+1} n W'(nq) = (2/3)·3(1−2q)² = 2x²,
    // b = 8(m/ρ0) Σ(−1)^n W''(nq) sin²(nε/2) ≈ 2(m/ρ0) ε² C, C = Σ(−1)^n n² W''(nq)
    // = (2/3)(−f''(q) + 4f''(2q) − 9f''(3q)) = (2/3)·12(2q − 1) = 8x, x = 2q − 1. So
    // a/(b − 2a) → 2(m/ρ0)A²/(C − 4(m/ρ0)A²) = μx³/(1 − 2μx³), μ = m/ρ0, approached from above.
    let cubic = kernel(KernelName::CubicSpline, 1);
    for q in [0.51, 0.55, 0.6, 0.65] {
        let (mu, _, _) = chain_moments(&cubic, q);
        let x: f64 = 2.0 * q - 1.0;
        let limit = mu * x.powi(3) / (1.0 - 2.0 * mu * x.powi(3));
        // The limit from the cancellation-free sums above, at ε = 1e-6 (O(ε²) from the limit).
        let eps = 1e-6;
        let (mut g, mut b) = (0.0, 0.0);
        for n in 1..=3 {
            let (_, dw, d2w) = cubic_w(n as f64 * q);
            let sg = if n % 2 == 1 { 1.0 } else { -1.0 };
            g += sg * dw * (n as f64 * eps).sin();
            b -= sg * d2w * (0.5 * n as f64 * eps).sin().powi(2);
        }
        let (a, b) = (4.0 * mu * mu * g * g, 8.0 * mu * b);
        let near = a / (b - 2.0 * a);
        assert!(
            near >= limit && near - limit <= 1e-9 * limit,
            "q={q}: {near} vs {limit}"
        );
        // No other k does better (brute force, which cannot get closer than ~1e-4 to π).
        let brute = brute_critical_stress(&cubic, q, 1.0).unwrap();
        assert!(
            brute >= limit * (1.0 - 1e-12) && brute <= limit * (1.0 + 1e-4),
            "q={q}: {brute}"
        );
        let got = onset::critical_stress(&cubic, q).unwrap().tension.unwrap();
        assert!(
            (got - limit).abs() <= 1e-8 * limit,
            "q={q}: {got} vs {limit}"
        );
    }
}
