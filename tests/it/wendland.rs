//! The Wendland functions ψ_{ℓ,k} by their recursion (`wendland-c8`, `wendland:L,K`), checked
//! against the published closed forms of C2, C4 and C6 (the table of docs/conventions.md,
//! Dehnen & Aly 2012, Table 1), against ψ_{ℓ,k} evaluated by another formula (Cauchy's repeated
//! integral, by quadrature), their normalisation by quadrature, their smoothness at the support,
//! and the names' checks.

use std::process::Command;

use num_traits::Zero;
use sphstab::kernel::{Kernel, KernelError, KernelName};
use sphstab::poly::{Poly, Rational, int, to_f64};

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n from the Chebyshev guesses):
/// exact for polynomials of degree ≤ 2n − 1.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for j in 2..=n {
                    let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// `∫_a^b g` by 24-point Gauss–Legendre: exact (to rounding) for the polynomials of degree
/// ≤ 47 integrated here.
fn integrate(a: f64, b: f64, g: impl Fn(f64) -> f64) -> f64 {
    let (m, r) = ((a + b) / 2.0, (b - a) / 2.0);
    gauss_legendre(24)
        .iter()
        .map(|(x, w)| w * r * g(m + r * x))
        .sum()
}

/// ψ_{ℓ,k}(r) up to a constant factor by Cauchy's formula for the k-fold operator
/// (Iφ)(r) = ∫_r^1 t φ(t) dt: `I^k φ(r) = ∫_r^1 φ(t) t (t² − r²)^{k−1} dt / (2^{k−1} (k−1)!)`
/// (Wendland 2005, Scattered Data Approximation, §9.2); the constant cancels in f(q)/f(0).
fn psi_by_quadrature(l: i32, k: i32, r: f64) -> f64 {
    integrate(r, 1.0, |t| {
        (1.0 - t).powi(l) * t * (t * t - r * r).powi(k - 1)
    })
}

/// The smallest ℓ for which ψ_{ℓ,k} is positive definite on ℝ^d: ⌊d/2⌋ + k + 1.
fn smallest_l(dim: usize, k: u8) -> u8 {
    (dim / 2) as u8 + k + 1
}

/// ψ_{ℓ,k} with the smallest ℓ reproduces the closed forms of wendland-c2, -c4, -c6 in every
/// dimension exactly: the same pieces, hence the same exact σ_d.
#[test]
fn the_recursion_reproduces_the_published_c2_c4_c6_exactly() {
    let named = [
        (1, KernelName::WendlandC2),
        (2, KernelName::WendlandC4),
        (3, KernelName::WendlandC6),
    ];
    for dim in 1..=3 {
        for (k, name) in named {
            let l = smallest_l(dim, k);
            let psi = Kernel::new(KernelName::Wendland { l, k }, dim).unwrap();
            let closed = Kernel::new(name, dim).unwrap();
            for d in 0..3 {
                assert_eq!(
                    psi.exact(d),
                    closed.exact(d),
                    "{name} {dim}D, derivative {d}"
                );
            }
            assert_eq!(psi.normalisation(), closed.normalisation(), "{name} {dim}D");
        }
    }
}

/// wendland-c8 (ψ_{5,4} in 1D, ψ_{6,4} in 2D/3D) and two general ψ_{ℓ,k}: the shape
/// f(q)/f(0) equals ψ(q/2)/ψ(0) by Cauchy's formula, and `c_d ∫ W q^{d−1} dq = 1` by
/// quadrature to 1e-13. The 24-point quadrature of a polynomial of degree ≤ 26 is exact; the
/// tolerance of f is the rounding bound of evaluating the expanded polynomial in f64,
/// 2·deg·ε·Σ|c_i| q^i (Higham, Accuracy and Stability, §5.1), from the exact coefficients, plus
/// 1e-14 relative for the quadrature's own rounding.
#[test]
fn wendland_c8_and_general_psi_match_cauchys_formula_and_integrate_to_one() {
    let cases: Vec<(KernelName, usize, i32, i32)> = vec![
        (KernelName::WendlandC8, 1, 5, 4),
        (KernelName::WendlandC8, 2, 6, 4),
        (KernelName::WendlandC8, 3, 6, 4),
        (KernelName::Wendland { l: 4, k: 2 }, 2, 4, 2),
        (KernelName::Wendland { l: 5, k: 5 }, 3, 5, 5),
    ];
    for (name, dim, l, k) in cases {
        let kern = Kernel::new(name, dim).unwrap();
        let psi0 = psi_by_quadrature(l, k, 0.0);
        let f = kern.exact(0).pieces().next().unwrap().poly.clone();
        let degree = f.degree().unwrap() as f64;
        for q in [0.05, 0.3, 0.7, 1.0, 1.4, 1.9] {
            let expected = psi_by_quadrature(l, k, q / 2.0) / psi0;
            let got = kern.w(q) / kern.w(0.0);
            let magnitude: f64 = f
                .coeffs()
                .iter()
                .enumerate()
                .map(|(i, c)| to_f64(c).abs() * q.powi(i as i32))
                .sum();
            let tol = 2.0 * degree * f64::EPSILON * magnitude + 1e-14 * expected.abs();
            assert!(
                (got - expected).abs() <= tol,
                "{name} {dim}D q = {q}: {got} vs {expected} (tolerance {tol:e})"
            );
        }
        let c_d = [2.0, 2.0 * std::f64::consts::PI, 4.0 * std::f64::consts::PI][dim - 1];
        let total = c_d * integrate(0.0, 2.0, |q| kern.w(q) * q.powi(dim as i32 - 1));
        assert!((total - 1.0).abs() < 1e-13, "{name} {dim}D: ∫W = {total}");
        assert_eq!(kern.support(), 2.0);
    }
}

/// ψ_{ℓ,k} = (1 − r)^{ℓ+k} p(r) with p(1) ≠ 0: the shape and its first ℓ + k − 1 derivatives
/// vanish at the support q = 2, the (ℓ + k)-th does not. For wendland-c8 in 3D, derivatives
/// 0..=9 vanish: C8 at the support and more.
#[test]
fn the_wendland_shapes_vanish_to_order_l_plus_k_at_the_support() {
    for (name, dim, order, smooth) in [
        (KernelName::WendlandC8, 3, 10, 8),
        (KernelName::WendlandC8, 1, 9, 8),
        (KernelName::Wendland { l: 2, k: 3 }, 2, 5, 6),
    ] {
        let kern = Kernel::new(name, dim).unwrap();
        let piece = kern.exact(0).pieces().next().unwrap().poly.clone();
        let mut d: Poly = piece;
        for j in 0..=order {
            let at = d.eval(&int(2));
            if j < order {
                assert!(at.is_zero(), "{name} {dim}D: f^({j})(2) = {at}");
            } else {
                assert!(!at.is_zero(), "{name} {dim}D: f^({j})(2) = 0");
            }
            d = d.derivative();
        }
        assert_eq!(
            kern.exact(0)
                .pieces()
                .next()
                .unwrap()
                .poly
                .eval(&Rational::zero()),
            int(1),
            "f(0) = 1"
        );
        assert_eq!(name.smoothness(), smooth, "{name}: C^2k");
    }
}

/// `wendland:L,K` names parse in range and are refused out of it; the CLI refuses them in one
/// line naming the value and the ranges, exit code 2.
#[test]
fn wendland_names_are_checked_with_their_ranges() {
    assert_eq!(
        "wendland:3,1".parse::<KernelName>(),
        Ok(KernelName::Wendland { l: 3, k: 1 })
    );
    assert_eq!(
        "wendland-c8".parse::<KernelName>(),
        Ok(KernelName::WendlandC8)
    );
    assert_eq!(
        KernelName::Wendland { l: 12, k: 7 }.to_string(),
        "wendland:12,7"
    );
    assert_eq!(
        "wendland:13,1".parse::<KernelName>(),
        Ok(KernelName::Wendland { l: 13, k: 1 })
    );
    // L + 2K is the degree: at most 15, the f64 path's limit.
    for bad in [
        "wendland:0,1",
        "wendland:3,0",
        "wendland:14,1",
        "wendland:3,7",
        "wendland:3",
        "wendland:a,b",
        "wendland:-1,2",
    ] {
        assert!(
            matches!(
                bad.parse::<KernelName>(),
                Err(KernelError::UnknownKernel { .. })
            ),
            "{bad}"
        );
    }
    let out = Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(["kernel", "wendland:14,1", "--dim", "2"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.lines().count() == 1
            && err.contains("'wendland:14,1'")
            && err.contains("L >= 1, K >= 1, L + 2K <= 15"),
        "{err}"
    );
    assert!(to_f64(&KernelName::WendlandC8.support()) == 2.0);
}
