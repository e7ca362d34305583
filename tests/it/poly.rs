//! Claims about the exact polynomial layer (`sphstab::poly`) and its f64 evaluation
//! (`sphstab::fastpoly`).
//!
//! Every expected value here is derived by hand (written out in the comments) or by an
//! independent computation (direct evaluation, brute-force search), never read back from the
//! code under test.

use num_bigint::BigInt;
use num_traits::{One, Signed, Zero};
use proptest::prelude::*;
use sphstab::fastpoly::FastPiecewise;
use sphstab::poly::{
    Piecewise, Poly, PolyError, ROOT_WIDTH, Rational, RealPoint, int, rat, simplest_rational_in,
    to_f64,
};

/// `Π (x − rᵢ)` for the given roots.
fn from_roots(roots: &[Rational]) -> Poly {
    roots
        .iter()
        .fold(Poly::constant(Rational::one()), |acc, r| {
            &acc * &Poly::linear(-r.clone(), Rational::one())
        })
}

/// True when the isolating interval of `p` brackets `√s` (or `−√s` when `negative`), decided
/// exactly: for `0 < lo ≤ hi`, `lo ≤ √s ≤ hi ⇔ lo² ≤ s ≤ hi²`.
fn brackets_sqrt(p: &RealPoint, s: &Rational, negative: bool) -> bool {
    let (lo, hi) = if negative {
        (-p.hi.clone(), -p.lo.clone())
    } else {
        (p.lo.clone(), p.hi.clone())
    };
    lo.is_positive() && &lo * &lo <= *s && *s <= &hi * &hi
}

/// The cubic spline shape built from its truncated powers, `¼[(2−q)₊³ − 4(1−q)₊³]`.
fn cubic_spline_shape() -> Piecewise {
    Piecewise::truncated_power(int(2), 3, int(0))
        .add(&Piecewise::truncated_power(int(1), 3, int(0)).scale(&int(-4)))
        .scale(&rat(1, 4))
}

/// `cases` random cases, with no regression file written (failures print their minimal input).
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

// ---------------------------------------------------------------------------------------------
// Root isolation
// ---------------------------------------------------------------------------------------------

#[test]
fn sturm_isolation_finds_every_distinct_root_of_a_product_with_a_double_root() {
    // (x − 1/3)(x − 1/2)²(x² − 2): distinct real roots −√2 < 1/3 < 1/2 < √2, the double root
    // 1/2 counted once.
    let p = &from_roots(&[rat(1, 3), rat(1, 2), rat(1, 2)])
        * &Poly::from_ratios(&[(-2, 1), (0, 1), (1, 1)]);
    let roots = p.real_roots(&int(-2), &int(2)).unwrap();
    assert_eq!(roots.len(), 4, "roots: {roots:?}");
    assert_eq!(roots[1].as_exact(), Some(&rat(1, 3)));
    assert_eq!(roots[2].as_exact(), Some(&rat(1, 2)));
    let two = int(2);
    for (r, negative) in [(&roots[0], true), (&roots[3], false)] {
        assert!(r.as_exact().is_none(), "√2 is irrational, got {r:?}");
        assert!(
            brackets_sqrt(r, &two, negative),
            "{r:?} does not bracket ±√2"
        );
        // Documented width: ROOT_WIDTH·max(1, |x|).
        let width = to_f64(&(&r.hi - &r.lo));
        assert!(width <= ROOT_WIDTH * std::f64::consts::SQRT_2 * (1.0 + 1e-12));
        // f64 SQRT_2 is within half an ulp (1.6e-16) of √2, the midpoint within width/2 ≈ 7e-16
        // of it, and the rounding to f64 adds half an ulp: 1e-14 is a generous bound.
        let expected = if negative {
            -std::f64::consts::SQRT_2
        } else {
            std::f64::consts::SQRT_2
        };
        assert!(
            (r.value() - expected).abs() <= 1e-14,
            "{} vs {expected}",
            r.value()
        );
    }
}

#[test]
fn real_roots_includes_roots_lying_exactly_at_either_interval_end() {
    // (x − 1)(x − 2)(x − 3), roots 1, 2, 3.
    let p = from_roots(&[int(1), int(2), int(3)]);
    let exact = |lo: Rational, hi: Rational| -> Vec<Rational> {
        p.real_roots(&lo, &hi)
            .unwrap()
            .iter()
            .map(|r| r.as_exact().expect("integer roots are exact").clone())
            .collect()
    };
    assert_eq!(exact(int(1), int(3)), vec![int(1), int(2), int(3)]);
    assert_eq!(exact(int(1), int(2)), vec![int(1), int(2)]);
    assert_eq!(exact(int(3), int(4)), vec![int(3)]);
    assert_eq!(exact(int(0), int(1)), vec![int(1)]);
    assert_eq!(exact(int(2), int(2)), vec![int(2)]);
    assert_eq!(exact(rat(5, 2), rat(5, 2)), Vec::<Rational>::new());
    assert_eq!(exact(rat(3, 2), rat(5, 2)), vec![int(2)]);
    assert_eq!(exact(rat(-10, 3), rat(1, 7)), Vec::<Rational>::new());
    // A double root at an end: (x − 1)²(x + 1) on [1, 5] and on [−1, 1].
    let q = from_roots(&[int(1), int(1), int(-1)]);
    let ends = |lo: i64, hi: i64| -> Vec<RealPoint> { q.real_roots(&int(lo), &int(hi)).unwrap() };
    assert_eq!(ends(1, 5), vec![RealPoint::exact(int(1))]);
    assert_eq!(
        ends(-1, 1),
        vec![RealPoint::exact(int(-1)), RealPoint::exact(int(1))]
    );
}

#[test]
fn real_roots_rejects_the_zero_polynomial_and_a_reversed_interval() {
    assert_eq!(
        Poly::zero().real_roots(&int(0), &int(1)),
        Err(PolyError::ZeroPolynomial)
    );
    assert!(matches!(
        Poly::x().real_roots(&int(1), &int(0)),
        Err(PolyError::EmptyInterval { .. })
    ));
}

#[test]
fn polynomials_without_real_roots_in_the_interval_report_none() {
    // x² + 1 has no real roots; a non-zero constant none either.
    let p = Poly::from_ratios(&[(1, 1), (0, 1), (1, 1)]);
    assert!(p.real_roots(&int(-10), &int(10)).unwrap().is_empty());
    assert!(
        Poly::constant(int(5))
            .real_roots(&int(-1), &int(1))
            .unwrap()
            .is_empty()
    );
}

#[test]
fn closely_spaced_rational_roots_are_separated_and_exact() {
    // 1/1000 and 1/1001 differ by about 1e-6; 1/3 and 1/3 + 1e-9 by 1e-9 (denominators ~3e9
    // are beyond the exact-recovery range, so that pair only has to be separated).
    let p = from_roots(&[rat(1, 1000), rat(1, 1001)]);
    let r = p.real_roots(&int(0), &int(1)).unwrap();
    assert_eq!(
        r,
        vec![
            RealPoint::exact(rat(1, 1001)),
            RealPoint::exact(rat(1, 1000))
        ]
    );
    let a = rat(1, 3);
    let b = &a + rat(1, 1_000_000_000);
    let q = from_roots(&[a.clone(), b.clone()]);
    let r = q.real_roots(&int(0), &int(1)).unwrap();
    assert_eq!(r.len(), 2);
    assert!(r[0].lo <= a && a <= r[0].hi && r[0].hi < r[1].lo);
    assert!(r[1].lo <= b && b <= r[1].hi);
}

#[test]
fn wilkinson_type_polynomial_has_its_twelve_integer_roots_recovered_exactly() {
    // Π_{i=1}^{12} (x − i), Wilkinson's kind of polynomial whose roots are very sensitive to
    // perturbations of the coefficients; exact arithmetic perturbs nothing, so every root is an
    // exact integer.
    let roots: Vec<Rational> = (1..=12).map(int).collect();
    let p = from_roots(&roots);
    let got: Vec<Rational> = p
        .real_roots(&int(0), &int(13))
        .unwrap()
        .iter()
        .map(|r| r.as_exact().expect("exact").clone())
        .collect();
    assert_eq!(got, roots);
}

/// A random root: an integer in [−20, 20], or a rational n/d with d < 60 (well inside the
/// exact-recovery range of denominators below ~3·10⁷).
fn root_strategy() -> impl Strategy<Value = Rational> {
    prop_oneof![
        (-20i64..=20).prop_map(int),
        (1i64..60).prop_flat_map(|d| ((-20 * d..=20 * d), Just(d)).prop_map(|(n, d)| rat(n, d))),
    ]
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn real_roots_returns_random_integer_roots_exactly_once_each(
        roots in proptest::collection::vec((-20i64..=20, 1u32..=3), 1..6),
        lead in (-5i64..=5).prop_filter("non-zero", |c| *c != 0),
    ) {
        let mut factors = Vec::new();
        for &(r, m) in &roots {
            factors.extend(std::iter::repeat_n(int(r), m as usize));
        }
        let p = from_roots(&factors).scale(&int(lead));
        let mut expected: Vec<Rational> = roots.iter().map(|&(r, _)| int(r)).collect();
        expected.sort();
        expected.dedup();
        let got: Vec<Option<Rational>> = p
            .real_roots(&int(-25), &int(25))
            .unwrap()
            .iter()
            .map(|r| r.as_exact().cloned())
            .collect();
        prop_assert_eq!(got, expected.iter().cloned().map(Some).collect::<Vec<_>>());
        // The same with the interval ends on the extreme roots.
        let (lo, hi) = (expected[0].clone(), expected[expected.len() - 1].clone());
        let got: Vec<Option<Rational>> = p
            .real_roots(&lo, &hi)
            .unwrap()
            .iter()
            .map(|r| r.as_exact().cloned())
            .collect();
        prop_assert_eq!(got, expected.into_iter().map(Some).collect::<Vec<_>>());
    }

    #[test]
    fn real_roots_returns_random_small_denominator_rational_roots_exactly(
        roots in proptest::collection::vec(root_strategy(), 1..6),
    ) {
        let p = from_roots(&roots);
        let mut expected = roots.clone();
        expected.sort();
        expected.dedup();
        let got: Vec<Option<Rational>> = p
            .real_roots(&int(-25), &int(25))
            .unwrap()
            .iter()
            .map(|r| r.as_exact().cloned())
            .collect();
        prop_assert_eq!(got, expected.into_iter().map(Some).collect::<Vec<_>>());
    }
}

// ---------------------------------------------------------------------------------------------
// Ring operations, calculus, composition, division
// ---------------------------------------------------------------------------------------------

fn rational_strategy() -> impl Strategy<Value = Rational> {
    ((-50i64..=50), (1i64..=12)).prop_map(|(n, d)| rat(n, d))
}

fn poly_strategy(max_len: usize) -> impl Strategy<Value = Poly> {
    proptest::collection::vec(rational_strategy(), 0..=max_len).prop_map(Poly::new)
}

/// `Σ cᵢ xⁱ` evaluated term by term with explicit powers (not Horner), as an independent check.
fn eval_by_powers(p: &Poly, x: &Rational) -> Rational {
    let mut power = Rational::one();
    let mut sum = Rational::zero();
    for c in p.coeffs() {
        sum += c * &power;
        power *= x;
    }
    sum
}

#[test]
fn polynomial_evaluation_matches_hand_computed_values() {
    // p(x) = 3/4 x³ − 3/2 x² + 1: p(2/3) = 3/4·8/27 − 3/2·4/9 + 1 = 2/9 − 2/3 + 1 = 5/9.
    let p = Poly::from_ratios(&[(1, 1), (0, 1), (-3, 2), (3, 4)]);
    assert_eq!(p.eval(&rat(2, 3)), rat(5, 9));
    assert_eq!(p.eval(&int(1)), rat(1, 4));
    assert_eq!(p.degree(), Some(3));
    // Trailing zero coefficients are trimmed: the zero polynomial has no degree.
    assert_eq!(Poly::from_ratios(&[(0, 1), (0, 1)]).degree(), None);
    assert!(Poly::from_ratios(&[(0, 1)]).is_zero());
    // (1 + x)³ = 1 + 3x + 3x² + x³.
    assert_eq!(
        Poly::linear(int(1), int(1)).pow(3),
        Poly::from_ratios(&[(1, 1), (3, 1), (3, 1), (1, 1)])
    );
}

#[test]
fn definite_integral_of_monomials_follows_the_power_rule() {
    // ∫ₐᵇ xⁿ dx = (bⁿ⁺¹ − aⁿ⁺¹)/(n + 1).
    let (a, b) = (rat(-2, 3), rat(7, 5));
    for n in 0..8u32 {
        let mono = Poly::x().pow(n);
        let pw = |x: &Rational| (0..=n).fold(Rational::one(), |acc, _| acc * x);
        let expected = (pw(&b) - pw(&a)) / int(i64::from(n) + 1);
        assert_eq!(mono.definite_integral(&a, &b), expected, "n = {n}");
    }
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn derivative_undoes_integral_and_integral_undoes_derivative_up_to_the_constant(
        p in poly_strategy(8),
    ) {
        prop_assert_eq!(p.integral().derivative(), p.clone());
        // ∫₀ˣ p' = p(x) − p(0).
        let p0 = Poly::constant(p.eval(&Rational::zero()));
        prop_assert_eq!(p.derivative().integral(), &p - &p0);
        // The antiderivative vanishes at 0.
        prop_assert!(p.integral().eval(&Rational::zero()).is_zero());
    }

    #[test]
    fn derivative_obeys_the_product_rule(p in poly_strategy(6), q in poly_strategy(6)) {
        let lhs = (&p * &q).derivative();
        let rhs = &(&p.derivative() * &q) + &(&p * &q.derivative());
        prop_assert_eq!(lhs, rhs);
    }

    #[test]
    fn compose_affine_matches_direct_evaluation(
        p in poly_strategy(8),
        a in rational_strategy(),
        b in rational_strategy(),
        x in rational_strategy(),
    ) {
        let composed = p.compose_affine(&a, &b);
        let direct = eval_by_powers(&p, &(&a * &x + &b));
        prop_assert_eq!(eval_by_powers(&composed, &x), direct);
        // taylor_at(x0) is t ↦ p(x0 + t).
        prop_assert_eq!(p.taylor_at(&b).eval(&x), p.eval(&(&b + &x)));
    }

    #[test]
    fn div_rem_reconstructs_the_dividend_with_a_lower_degree_remainder(
        n in poly_strategy(10),
        d in poly_strategy(5).prop_filter("non-zero divisor", |d| !d.is_zero()),
    ) {
        let (q, r) = n.div_rem(&d);
        prop_assert_eq!(&(&q * &d) + &r, n);
        let dd = d.degree().unwrap();
        prop_assert!(r.degree().is_none_or(|dr| dr < dd), "deg r = {:?}, deg d = {}", r.degree(), dd);
    }

    #[test]
    fn ring_operations_agree_with_pointwise_arithmetic(
        p in poly_strategy(6),
        q in poly_strategy(6),
        x in rational_strategy(),
    ) {
        let (px, qx) = (eval_by_powers(&p, &x), eval_by_powers(&q, &x));
        prop_assert_eq!((&p + &q).eval(&x), &px + &qx);
        prop_assert_eq!((&p - &q).eval(&x), &px - &qx);
        prop_assert_eq!((&p * &q).eval(&x), &px * &qx);
        prop_assert_eq!((-&p).eval(&x), -px);
    }
}

#[test]
fn gcd_is_the_monic_common_factor_and_square_free_keeps_each_root_once() {
    // gcd((x − 1)²(x − 2), (x − 1)(x − 3)) = x − 1.
    let a = from_roots(&[int(1), int(1), int(2)]);
    let b = from_roots(&[int(1), int(3)]).scale(&int(7));
    assert_eq!(Poly::gcd(&a, &b), from_roots(&[int(1)]));
    // (x − 1)³(x + 2)² → c·(x − 1)(x + 2).
    let p = from_roots(&[int(1), int(1), int(1), int(-2), int(-2)]).scale(&rat(3, 2));
    let sf = p.square_free();
    assert_eq!(sf.degree(), Some(2));
    let lead = sf.coeffs().last().unwrap().clone();
    assert_eq!(sf, from_roots(&[int(1), int(-2)]).scale(&lead));
}

#[test]
fn sturm_chain_starts_with_the_polynomial_and_its_derivative() {
    let p = from_roots(&[int(-1), int(0), int(2)]);
    let chain = p.sturm_chain();
    assert_eq!(chain[0], p);
    assert_eq!(chain[1], p.derivative());
    // Degrees strictly decrease down the chain, ending in a non-zero constant for square-free p.
    for w in chain.windows(2) {
        assert!(w[1].degree() < w[0].degree());
    }
    assert_eq!(chain.last().unwrap().degree(), Some(0));
}

// ---------------------------------------------------------------------------------------------
// Rationals and real points
// ---------------------------------------------------------------------------------------------

#[test]
fn simplest_rational_in_an_interval_is_found_on_known_cases() {
    assert_eq!(simplest_rational_in(&rat(3, 10), &rat(7, 20)), rat(1, 3));
    assert_eq!(simplest_rational_in(&rat(-7, 20), &rat(-3, 10)), rat(-1, 3));
    assert_eq!(simplest_rational_in(&rat(3, 10), &rat(3, 10)), rat(3, 10));
    assert_eq!(simplest_rational_in(&rat(-1, 2), &rat(1, 3)), int(0));
    assert_eq!(simplest_rational_in(&rat(5, 2), &rat(7, 2)), int(3));
    // 355/113 is the simplest rational within 3e-7 of π (continued fraction [3; 7, 15, 1]).
    assert_eq!(
        simplest_rational_in(&rat(3_141_592, 1_000_000), &rat(3_141_593, 1_000_000)),
        rat(355, 113)
    );
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn simplest_rational_has_the_smallest_denominator_by_brute_force(
        a in ((-3000i64..=3000), (1i64..=400)),
        b in ((-3000i64..=3000), (1i64..=400)),
    ) {
        let (x, y) = (rat(a.0, a.1), rat(b.0, b.1));
        let (lo, hi) = if x <= y { (x, y) } else { (y, x) };
        let s = simplest_rational_in(&lo, &hi);
        prop_assert!(lo <= s && s <= hi);
        // No denominator below s's has a multiple in [lo, hi]: ceil(lo·d) > floor(hi·d).
        let den = s.denom().clone();
        let mut d = BigInt::one();
        while d < den {
            let dr = Rational::from_integer(d.clone());
            prop_assert!((&lo * &dr).ceil() > (&hi * &dr).floor(), "denominator {} fits", d);
            d += 1;
        }
    }

    #[test]
    fn to_f64_equals_the_correctly_rounded_ieee_quotient(
        n in -(1i64 << 52)..(1i64 << 52),
        d in 1i64..(1i64 << 52),
    ) {
        // Both parts are exact in f64, so IEEE division rounds the true quotient correctly.
        prop_assert_eq!(to_f64(&rat(n, d)), n as f64 / d as f64);
        // The same quotient with parts too large for f64: scaling by 10³⁰ changes nothing.
        let big = BigInt::from(10).pow(30);
        let r = Rational::new(BigInt::from(n) * &big, BigInt::from(d) * &big);
        prop_assert_eq!(to_f64(&r), n as f64 / d as f64);
    }
}

#[test]
fn real_point_reports_exact_values_and_interval_midpoints() {
    let e = RealPoint::exact(rat(2, 3));
    assert_eq!(e.as_exact(), Some(&rat(2, 3)));
    assert_eq!(e.to_string(), "2/3");
    assert_eq!(e.value(), 2.0 / 3.0);
    let i = RealPoint {
        lo: rat(1, 4),
        hi: rat(3, 4),
    };
    assert_eq!(i.as_exact(), None);
    assert_eq!(i.value(), 0.5);
    assert_eq!(i.representative(), rat(1, 2));
    assert_eq!(i.to_string(), "0.500000000000000");
}

// ---------------------------------------------------------------------------------------------
// Printing
// ---------------------------------------------------------------------------------------------

#[test]
fn to_text_and_to_latex_print_the_cubic_spline_inner_piece_highest_power_first() {
    let p = Poly::from_ratios(&[(1, 1), (0, 1), (-3, 2), (3, 4)]);
    assert_eq!(p.to_text("q"), "3/4 q^3 - 3/2 q^2 + 1");
    assert_eq!(
        p.to_latex("q"),
        "\\frac{3}{4} q^{3} - \\frac{3}{2} q^{2} + 1"
    );
}

#[test]
fn printing_handles_signs_unit_coefficients_linear_terms_and_zero() {
    // −x³ + x − 2.
    let p = Poly::from_ratios(&[(-2, 1), (1, 1), (0, 1), (-1, 1)]);
    assert_eq!(p.to_text("x"), "-x^3 + x - 2");
    assert_eq!(p.to_latex("x"), "-x^{3} + x - 2");
    // ¼(2 − q)³ = 2 − 3q + 3/2 q² − 1/4 q³.
    let outer = Poly::from_ratios(&[(2, 1), (-3, 1), (3, 2), (-1, 4)]);
    assert_eq!(outer.to_text("q"), "-1/4 q^3 + 3/2 q^2 - 3 q + 2");
    assert_eq!(
        outer.to_latex("q"),
        "-\\frac{1}{4} q^{3} + \\frac{3}{2} q^{2} - 3 q + 2"
    );
    assert_eq!(Poly::zero().to_text("q"), "0");
    assert_eq!(Poly::zero().to_latex("q"), "0");
    assert_eq!(Poly::constant(rat(-5, 3)).to_text("q"), "-5/3");
    assert_eq!(Poly::x().pow(12).to_latex("q"), "q^{12}");
}

#[test]
fn piecewise_printing_lists_every_piece_and_the_zero_tail() {
    let f = cubic_spline_shape();
    assert_eq!(
        f.to_text("q"),
        "  [0, 1): 3/4 q^3 - 3/2 q^2 + 1\n  [1, 2): -1/4 q^3 + 3/2 q^2 - 3 q + 2"
    );
    assert_eq!(
        f.to_latex("q"),
        "\\begin{cases} \\frac{3}{4} q^{3} - \\frac{3}{2} q^{2} + 1 & 0 \\le q < 1 \\\\ \
         -\\frac{1}{4} q^{3} + \\frac{3}{2} q^{2} - 3 q + 2 & 1 \\le q < 2 \\\\ \
         0 & q \\ge 2 \\end{cases}"
    );
}

// ---------------------------------------------------------------------------------------------
// Piecewise polynomials
// ---------------------------------------------------------------------------------------------

#[test]
fn piecewise_sum_merges_breakpoints_and_evaluates_to_zero_outside_its_domain() {
    let f = cubic_spline_shape();
    assert_eq!(f.breaks(), &[int(0), int(1), int(2)]);
    // f(1/2) = 1 − 3/2·1/4 + 3/4·1/8 = 1 − 3/8 + 3/32 = 23/32; f(3/2) = ¼(1/2)³ = 1/32.
    assert_eq!(f.eval(&rat(1, 2)), rat(23, 32));
    assert_eq!(f.eval(&rat(3, 2)), rat(1, 32));
    assert_eq!(f.eval(&int(1)), rat(1, 4));
    assert!(f.eval(&int(2)).is_zero());
    assert!(f.eval(&int(5)).is_zero());
    assert!(f.eval(&int(-1)).is_zero());
    assert_eq!((f.start(), f.end()), (&int(0), &int(2)));
}

#[test]
fn jump_is_the_right_limit_minus_the_left_limit() {
    // g = (1 − x)₊ on [0, 1): at x = 1, g jumps by 0 and g' by 0 − (−1) = +1; at the interior
    // point 1/2 nothing jumps. A step of height 2 on [0, 1) jumps by −2 at 1.
    let g = Piecewise::truncated_power(int(1), 1, int(0));
    assert!(g.jump(0, &int(1)).is_zero());
    assert_eq!(g.jump(1, &int(1)), int(1));
    assert!(g.jump(1, &rat(1, 2)).is_zero());
    let step = Piecewise::on_interval(Poly::constant(int(2)), int(0), int(1));
    assert_eq!(step.jump(0, &int(1)), int(-2));
    // The cubic spline's third derivative: 9/2 on [0, 1), −3/2 on [1, 2), so −6 at 1, 3/2 at 2.
    let f = cubic_spline_shape();
    assert_eq!(f.jump(3, &int(1)), int(-6));
    assert_eq!(f.jump(3, &int(2)), rat(3, 2));
    for k in 0..3 {
        assert!(f.jump(k, &int(1)).is_zero() && f.jump(k, &int(2)).is_zero());
    }
}

#[test]
fn truncated_power_is_empty_when_its_root_is_left_of_the_domain() {
    let t = Piecewise::truncated_power(int(1), 3, int(2));
    assert_eq!(t.pieces().count(), 0);
    assert!(t.eval(&rat(5, 2)).is_zero());
}

#[test]
fn integrate_with_weight_sums_each_piece_exactly() {
    // 1 on [0, 1) plus 2 on [1, 3): ∫ f = 1 + 4 = 5, ∫ f x dx = 1/2 + 2·(9 − 1)/2 = 17/2.
    let f = Piecewise::on_interval(Poly::constant(int(1)), int(0), int(1)).add(
        &Piecewise::on_interval(Poly::constant(int(2)), int(1), int(3)),
    );
    assert_eq!(f.integrate_with_weight(&Poly::constant(int(1))), int(5));
    assert_eq!(f.integrate_with_weight(&Poly::x()), rat(17, 2));
}

#[test]
fn positive_intervals_and_roots_of_a_piecewise_are_exact() {
    // x² − 1/4 on [0, 2): negative on [0, 1/2), positive on (1/2, 2).
    let f = Piecewise::on_interval(
        Poly::from_ratios(&[(-1, 4), (0, 1), (1, 1)]),
        int(0),
        int(2),
    );
    assert_eq!(
        f.positive_intervals(),
        vec![(RealPoint::exact(rat(1, 2)), RealPoint::exact(int(2)))]
    );
    assert_eq!(f.roots(), vec![RealPoint::exact(rat(1, 2))]);
    // The cubic spline's second derivative, −3 + 9/2 q on [0, 1) and 3 − 3/2 q on [1, 2), is
    // positive on (2/3, 2), vanishes at 2/3 and (from the left) at 2.
    let d2 = cubic_spline_shape().derivative().derivative();
    assert_eq!(
        d2.positive_intervals(),
        vec![(RealPoint::exact(rat(2, 3)), RealPoint::exact(int(2)))]
    );
    assert_eq!(
        d2.roots(),
        vec![RealPoint::exact(rat(2, 3)), RealPoint::exact(int(2))]
    );
}

#[test]
fn fast_piecewise_scales_is_zero_outside_its_domain_and_propagates_nan() {
    let f = cubic_spline_shape();
    let fast = FastPiecewise::new(&f, 2.0);
    // 2·f(1/2) = 23/16 and 2·f(3/2) = 1/16, exactly representable and exactly computed (all
    // Taylor coefficients and t are dyadic with few bits).
    assert_eq!(fast.eval(0.5), 23.0 / 16.0);
    assert_eq!(fast.eval(1.5), 1.0 / 16.0);
    assert_eq!(fast.eval(2.0), 0.0);
    assert_eq!(fast.eval(-0.1), 0.0);
    assert_eq!(fast.eval(f64::INFINITY), 0.0);
    assert!(fast.eval(f64::NAN).is_nan());
    // Near the support the expansion about q = 2 is the single term −¼t³·2: full relative
    // accuracy where the power basis would cancel to nothing. At q = 2 − 2⁻²⁰ the value is
    // 2·¼·2⁻⁶⁰ = 2⁻⁶¹ exactly.
    assert_eq!(fast.eval(2.0 - 2f64.powi(-20)), 2f64.powi(-61));
}

#[test]
fn piecewise_from_equal_adjacent_pieces_is_merged() {
    // x on [0, 1) plus x on [1, 2) is the single piece x on [0, 2).
    let f = Piecewise::on_interval(Poly::x(), int(0), int(1)).add(&Piecewise::on_interval(
        Poly::x(),
        int(1),
        int(2),
    ));
    assert_eq!(f.breaks(), &[int(0), int(2)]);
    assert_eq!(f.pieces().count(), 1);
}
