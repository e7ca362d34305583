//! Normalisation.

use super::*;

/// σ_d for every polynomial kernel, each derived by hand with the Beta integral of
/// `Design::moment` (σ = 1/(c_d M_d), c = 2, 2π, 4π), and printed form. Worked values of
/// M_d = ∫ f q^{d−1} dq:
/// - cubic: ¼[2⁴/4 − 4·1/4] = 3/4; ¼[2⁵·3!/5! − 4·3!/5!] = 7/20; ¼[2⁶·3!2!/6! − 4·3!2!/6!] = 1/4.
/// - quartic: [(5/2)⁵ − 5(3/2)⁵ + 10(1/2)⁵]/5 = 12; [⋯⁶]/30 = 1199/192; [⋯⁷]/105 = 5.
/// - quintic: [3⁶ − 6·2⁶ + 15]/6 = 60; [3⁷ − 6·2⁷ + 15]/42 = 239/7; [3⁸ − 6·2⁸ + 15]/168 = 30.
/// - Wendland C2: 1/2 + 3/2·1/5 = 4/5; 2/15 + 2·8/105 = 2/7; 8/105 + 2·2/35 = 4/21.
/// - Wendland C4: 1/3 + 5/21 + 2/21 = 2/3; 1/14 + 6/63 + 35/12·2/105 = 2/9; 64/495.
/// - Wendland C6: 32/55; 7/39; 128/1365.
///
/// The spline constants are the published ones (Monaghan 2005, Price 2012: 2/3, 10/(7π), 1/π;
/// 1/24, 96/(1199π), 1/(20π); 1/120, 7/(478π), 1/(120π)); the Wendland ones are Dehnen & Aly
/// (2012) Table 1 rescaled from support H to H = 2h (divide by 2ᵈ): e.g. 3D C2 21/(2π) → 21/(16π).
const PUBLISHED: [(KernelName, usize, i64, i64, &str); 18] = [
    (KernelName::CubicSpline, 1, 2, 3, "2/3"),
    (KernelName::CubicSpline, 2, 10, 7, "10/(7π)"),
    (KernelName::CubicSpline, 3, 1, 1, "1/π"),
    (KernelName::QuarticSpline, 1, 1, 24, "1/24"),
    (KernelName::QuarticSpline, 2, 96, 1199, "96/(1199π)"),
    (KernelName::QuarticSpline, 3, 1, 20, "1/(20π)"),
    (KernelName::QuinticSpline, 1, 1, 120, "1/120"),
    (KernelName::QuinticSpline, 2, 7, 478, "7/(478π)"),
    (KernelName::QuinticSpline, 3, 1, 120, "1/(120π)"),
    (KernelName::WendlandC2, 1, 5, 8, "5/8"),
    (KernelName::WendlandC2, 2, 7, 4, "7/(4π)"),
    (KernelName::WendlandC2, 3, 21, 16, "21/(16π)"),
    (KernelName::WendlandC4, 1, 3, 4, "3/4"),
    (KernelName::WendlandC4, 2, 9, 4, "9/(4π)"),
    (KernelName::WendlandC4, 3, 495, 256, "495/(256π)"),
    (KernelName::WendlandC6, 1, 55, 64, "55/64"),
    (KernelName::WendlandC6, 2, 39, 14, "39/(14π)"),
    (KernelName::WendlandC6, 3, 1365, 512, "1365/(512π)"),
];

#[test]
fn every_polynomial_kernel_integrates_to_exactly_one_with_the_dimensions_measure() {
    for name in polynomial_kernels() {
        for dim in DIMS {
            let norm = kernel(name, dim).normalisation().clone();
            // 1D: 2∫f dq; 2D: 2π∫f q dq; 3D: 4π∫f q² dq, with π carried symbolically: σ has
            // 1/π exactly when the measure has π (half_pi_power 2), none in 1D.
            let c = int(if dim == 3 { 4 } else { 2 });
            let moment = design(name, dim).moment(dim);
            assert_eq!(
                &norm.rational * c * moment,
                Rational::one(),
                "{name} {dim}D"
            );
            assert_eq!(
                norm.half_pi_power,
                if dim == 1 { 0 } else { 2 },
                "{name} {dim}D"
            );
        }
    }
}

#[test]
fn normalisations_equal_the_published_constants_and_print_as_such() {
    for (name, dim, n, d, shown) in PUBLISHED {
        let k = kernel(name, dim);
        let norm = k.normalisation();
        assert_eq!(norm.rational, rat(n, d), "{name} {dim}D");
        assert_eq!(norm.to_string(), shown, "{name} {dim}D");
        // σ in f64: the rational and π each rounded once, then one multiplication and one
        // power: a few ulps, 4ε relative covers it.
        let pi = if dim == 1 { 1.0 } else { std::f64::consts::PI };
        let expected = n as f64 / (d as f64 * pi);
        let got = k.normalisation_f64();
        assert!(
            (got - expected).abs() <= 4.0 * f64::EPSILON * expected,
            "{name} {dim}D: {got} vs {expected}"
        );
        // W(0) = σ f(0), with f(0) from the design formula (1, 115/8 or 66: exact in f64);
        // both sides are σ times f(0) to a few roundings, so 4ε again.
        let f0 = to_f64(&design(name, dim).derivative_at(0, &int(0)));
        assert!((k.w0() - expected * f0).abs() <= 4.0 * f64::EPSILON * expected * f0);
    }
    let latex = |name, dim| kernel(name, dim).normalisation().to_latex();
    assert_eq!(latex(KernelName::CubicSpline, 1), "\\frac{2}{3}");
    assert_eq!(latex(KernelName::CubicSpline, 2), "\\frac{10}{7\\pi}");
    assert_eq!(latex(KernelName::CubicSpline, 3), "\\frac{1}{\\pi}");
}

#[test]
fn gaussian_normalisation_is_pi_to_the_minus_half_dimension() {
    let shown = ["1/√π", "1/π", "1/π^(3/2)"];
    for dim in DIMS {
        let k = kernel(KernelName::Gaussian, dim);
        let norm = k.normalisation();
        assert_eq!(norm.rational, Rational::one());
        assert_eq!(norm.half_pi_power, dim as u32);
        assert_eq!(norm.to_string(), shown[dim - 1]);
        // 1/√π computed independently; dim ≤ 3 multiplications: 4ε relative.
        let expected = (1.0 / std::f64::consts::PI.sqrt()).powi(dim as i32);
        let got = k.normalisation_f64();
        assert!(
            (got - expected).abs() <= 4.0 * f64::EPSILON * expected,
            "{dim}D"
        );
    }
}

/// Composite 5-point Gauss–Legendre on `[a, b]` with `n` panels. The rule is exact for degree 9
/// on each panel and uses no end points, so a function truncated at `b` is integrated as its
/// left limit there.
fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    const X: [f64; 5] = [
        -0.906_179_845_938_664,
        -0.538_469_310_105_683_1,
        0.0,
        0.538_469_310_105_683_1,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.236_926_885_056_189_1,
        0.478_628_670_499_366_5,
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
    ];
    let h = (b - a) / n as f64;
    (0..n)
        .map(|i| {
            let mid = a + (i as f64 + 0.5) * h;
            X.iter()
                .zip(W)
                .map(|(x, w)| w * f(mid + 0.5 * h * x))
                .sum::<f64>()
                * 0.5
                * h
        })
        .sum()
}

#[test]
fn gauss_legendre_constants_integrate_polynomials_to_degree_nine_exactly() {
    // A check of the quadrature used below: ∫₋₁¹ x⁸ = 2/9, ∫₀¹ x⁹ = 1/10, ∫₀¹ x¹⁰ ≠ 1/11 on one
    // panel (so the rule really is of degree 9). Tolerances: ~10 roundings of O(1) terms.
    assert!((gauss_legendre(|x| x.powi(8), -1.0, 1.0, 1) - 2.0 / 9.0).abs() < 1e-15);
    assert!((gauss_legendre(|x| x.powi(9), 0.0, 1.0, 1) - 0.1).abs() < 1e-15);
    assert!((gauss_legendre(|x| x.powi(10), 0.0, 1.0, 1) - 1.0 / 11.0).abs() > 1e-9);
}

/// `∫ W(r, h) dⁿr` over ℝᵈ by quadrature of `c_d r^{d−1} W(r, h)`, with panels aligned to the
/// kernel's breakpoints (scaled by h) so each panel sees one polynomial piece.
fn total_mass(k: &Kernel, h: f64) -> f64 {
    let c = [2.0, 2.0 * std::f64::consts::PI, 4.0 * std::f64::consts::PI][k.dim() - 1];
    let breaks: Vec<f64> = k.exact(0).breaks().iter().map(|b| to_f64(b) * h).collect();
    breaks
        .windows(2)
        .map(|w| {
            gauss_legendre(
                |r| c * r.powi(k.dim() as i32 - 1) * k.radial(r, h).w,
                w[0],
                w[1],
                64,
            )
        })
        .sum()
}

#[test]
fn polynomial_kernels_integrate_to_one_in_f64_at_a_non_unit_smoothing_length() {
    // With h = 3/4 this checks σ_d in f64 and the h⁻ᵈ of `radial` together. On each panel the
    // integrand is one polynomial of degree ≤ 13; the 5-point rule's error per panel is
    // ≈ 4e-13·width¹¹·|f⁽¹⁰⁾| with width ≤ 0.75·1/64, far below 1e-20. What remains is
    // round-off: ≤ 960 positive terms, each with relative error ≲ 1e-15, so < 1e-12.
    for name in polynomial_kernels() {
        for dim in DIMS {
            let mass = total_mass(&kernel(name, dim), 0.75);
            assert!((mass - 1.0).abs() < 1e-12, "{name} {dim}D: {mass}");
        }
    }
}

#[test]
fn gaussian_truncated_integral_falls_short_of_one_by_the_documented_deficit() {
    // The mass beyond q = 3 of the untruncated Gaussian (kernel.rs docs):
    // 1D (2/√π)∫₃^∞ e^{−q²} = erfc(3); 2D 2∫₃^∞ q e^{−q²} = e⁻⁹;
    // 3D (4/√π)∫₃^∞ q² e^{−q²} = erfc(3) + 6e⁻⁹/√π.
    // erfc(3) = 2.209049699858544e-5 (computed outside this crate: Python's math.erfc(3)).
    let erfc3 = 2.209_049_699_858_544e-5;
    let e9 = (-9.0f64).exp();
    let sqrt_pi = std::f64::consts::PI.sqrt();
    let deficit = [erfc3, e9, erfc3 + 6.0 * e9 / sqrt_pi];
    // kernel.rs states them to two digits.
    let documented = [2.2e-5, 1.2e-4, 4.4e-4];
    for dim in DIMS {
        let k = kernel(KernelName::Gaussian, dim);
        // 64 Gauss–Legendre panels of width 3/64 on [0, 3): the 5-point rule's error per panel
        // is ≈ 4e-13·width¹¹·|f⁽¹⁰⁾| ≈ 1e-27·10⁵ for f = q^{d−1}e^{−q²}, negligible; round-off of
        // 320 positive terms is < 1e-13. The comparison uses 1e-12.
        let mass = total_mass(&k, 1.0);
        let short = 1.0 - mass;
        assert!(
            (short - deficit[dim - 1]).abs() < 1e-12,
            "{dim}D: 1 − mass = {short:e}, expected {:e}",
            deficit[dim - 1]
        );
        let doc = documented[dim - 1];
        assert!(
            (deficit[dim - 1] - doc).abs() <= 0.05 * doc,
            "{dim}D: documented {doc:e}, derived {:e}",
            deficit[dim - 1]
        );
    }
}

#[test]
fn every_kernel_is_positive_inside_its_support_and_exactly_zero_from_it_on() {
    // W > 0 on [0, R) (B-splines and Wendland functions are positive inside their support,
    // the Gaussian everywhere); W, W', W'' are 0 at q = R and beyond, the Gaussian included
    // (it is truncated at 3, where its untruncated value e⁻⁹σ is not zero).
    for name in KernelName::ALL {
        for dim in DIMS {
            let k = kernel(name, dim);
            let r = k.support();
            for i in 0..1000 {
                let q = r * i as f64 / 1000.0;
                assert!(k.w(q) > 0.0, "{name} {dim}D W({q}) = {}", k.w(q));
            }
            assert!(
                k.w(r * (1.0 - f64::EPSILON)) > 0.0,
                "{name} {dim}D just inside R"
            );
            for q in [r, r + 1e-12, 2.0 * r, 1e300, f64::INFINITY] {
                assert_eq!(
                    [k.w(q), k.dw(q), k.d2w(q)],
                    [0.0; 3],
                    "{name} {dim}D at {q}"
                );
            }
        }
    }
}
