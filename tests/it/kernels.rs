//! Claims about the SPH kernels (`sphstab::kernel`): exact shapes, normalisation, smoothness,
//! f64 accuracy, inflection points and the vector helpers.
//!
//! Expected values come from an independent description of docs/conventions.md's table (`Design`
//! below, evaluated from the truncated-power / Wendland formulas directly, never through the
//! crate's `Piecewise`), from hand integration (Beta integrals, worked in the comments), from
//! published constants, or from independent f64 computations written here (bisection, quadrature,
//! finite differences).

use nalgebra::{SMatrix, SVector};
use num_traits::{One, Signed, Zero};
use sphstab::kernel::{Kernel, KernelError, KernelName};
use sphstab::poly::{Poly, Rational, RealPoint, int, rat, to_f64};

const DIMS: [usize; 3] = [1, 2, 3];

fn kernel(name: KernelName, dim: usize) -> Kernel {
    Kernel::new(name, dim).expect("valid kernel and dimension")
}

fn polynomial_kernels() -> impl Iterator<Item = KernelName> {
    KernelName::ALL
        .into_iter()
        .filter(|k| *k != KernelName::Gaussian)
}

use crate::common::Rng;

fn pow(x: &Rational, n: u32) -> Rational {
    (0..n).fold(Rational::one(), |acc, _| acc * x)
}

fn factorial(n: u32) -> Rational {
    (1..=n).fold(Rational::one(), |acc, i| acc * int(i64::from(i)))
}

/// n!/(n−k)! (zero when k > n).
fn falling(n: u32, k: u32) -> Rational {
    if k > n {
        Rational::zero()
    } else {
        factorial(n) / factorial(n - k)
    }
}

/// The exact rational value of an f64 (every finite f64 is a dyadic rational).
fn exact_of(x: f64) -> Rational {
    Rational::from_float(x).expect("finite")
}

// ---------------------------------------------------------------------------------------------
// An independent description of docs/conventions.md's kernel table
// ---------------------------------------------------------------------------------------------

/// A shape from docs/conventions.md, in the form it is written there.
enum Design {
    /// `Σ cⱼ (aⱼ − q)₊ⁿ`.
    Spline {
        n: u32,
        terms: Vec<(Rational, Rational)>,
    },
    /// `(1 − q/2)₊ᵐ p(q)` with `p` given by ascending coefficients.
    Wendland { m: u32, p: Vec<Rational> },
}

fn design(name: KernelName, dim: usize) -> Design {
    let spline = |n: u32, terms: &[((i64, i64), i64)]| Design::Spline {
        n,
        terms: terms
            .iter()
            .map(|&((a, b), c)| (rat(a, b), int(c)))
            .collect(),
    };
    let wendland = |m: u32, p: &[(i64, i64)]| Design::Wendland {
        m,
        p: p.iter().map(|&(a, b)| rat(a, b)).collect(),
    };
    let one_d = dim == 1;
    match name {
        // ¼(2−q)₊³ − (1−q)₊³: equals 1 − 3/2 q² + 3/4 q³ on [0, 1) and ¼(2−q)³ on [1, 2).
        KernelName::CubicSpline => Design::Spline {
            n: 3,
            terms: vec![(int(2), rat(1, 4)), (int(1), int(-1))],
        },
        KernelName::QuarticSpline => spline(4, &[((5, 2), 1), ((3, 2), -5), ((1, 2), 10)]),
        KernelName::QuinticSpline => spline(5, &[((3, 1), 1), ((2, 1), -6), ((1, 1), 15)]),
        KernelName::WendlandC2 if one_d => wendland(3, &[(1, 1), (3, 2)]),
        KernelName::WendlandC2 => wendland(4, &[(1, 1), (2, 1)]),
        KernelName::WendlandC4 if one_d => wendland(5, &[(1, 1), (5, 2), (2, 1)]),
        KernelName::WendlandC4 => wendland(6, &[(1, 1), (3, 1), (35, 12)]),
        KernelName::WendlandC6 if one_d => wendland(7, &[(1, 1), (7, 2), (19, 4), (21, 8)]),
        KernelName::WendlandC6 => wendland(8, &[(1, 1), (4, 1), (25, 4), (4, 1)]),
        KernelName::Gaussian => unreachable!("the Gaussian is not a polynomial"),
        // Not in KernelName::ALL: tests/it/wendland.rs checks them against these closed forms.
        KernelName::WendlandC8 | KernelName::Wendland { .. } => {
            unreachable!("the recursive Wendland kernels have no closed form here")
        }
        KernelName::File(_) => unreachable!("tests/it/kernel_file.rs checks kernel files"),
    }
}

impl Design {
    /// Interior knots and the support radius, ascending.
    fn knots(&self) -> Vec<Rational> {
        match self {
            Design::Spline { terms, .. } => {
                let mut k: Vec<Rational> = terms.iter().map(|(a, _)| a.clone()).collect();
                k.sort();
                k
            }
            Design::Wendland { .. } => vec![int(2)],
        }
    }

    fn support(&self) -> Rational {
        self.knots().last().expect("a knot").clone()
    }

    /// The k-th derivative at `x ≥ 0`, right-continuous like the kernel's pieces `[lo, hi)`.
    fn derivative_at(&self, k: u32, x: &Rational) -> Rational {
        match self {
            // dᵏ/dqᵏ (a − q)ⁿ = (−1)ᵏ n!/(n−k)! (a − q)ⁿ⁻ᵏ for q < a.
            Design::Spline { n, terms } => terms
                .iter()
                .filter(|(a, _)| x < a)
                .map(|(a, c)| {
                    let sign = pow(&int(-1), k);
                    c * sign * falling(*n, k) * pow(&(a - x), n.saturating_sub(k))
                })
                .sum(),
            // Leibniz: Σⱼ C(k, j) [dʲ (1 − q/2)ᵐ] [dᵏ⁻ʲ p],
            // dʲ (1 − q/2)ᵐ = (−1/2)ʲ m!/(m−j)! (1 − q/2)ᵐ⁻ʲ.
            Design::Wendland { m, p } => {
                if *x >= int(2) {
                    return Rational::zero();
                }
                let base = Rational::one() - x / int(2);
                let p_deriv = |order: u32| -> Rational {
                    p.iter()
                        .enumerate()
                        .map(|(i, c)| {
                            let i = i as u32;
                            if i < order {
                                Rational::zero()
                            } else {
                                c * falling(i, order) * pow(x, i - order)
                            }
                        })
                        .sum()
                };
                (0..=k)
                    .map(|j| {
                        let binom = factorial(k) / (factorial(j) * factorial(k - j));
                        let dbase = if j > *m {
                            Rational::zero()
                        } else {
                            pow(&rat(-1, 2), j) * falling(*m, j) * pow(&base, m - j)
                        };
                        binom * dbase * p_deriv(k - j)
                    })
                    .sum()
            }
        }
    }

    /// `∫₀ᴿ f(q) q^{d−1} dq`, by the Beta integral
    /// `∫₀ᵃ (a − q)ⁿ qᵐ dq = a^{n+m+1} n! m! / (n+m+1)!` (substitute q = a·u), which for the
    /// Wendland base reads `∫₀² (1 − q/2)ᵏ qᵐ dq = 2^{m+1} k! m! / (k+m+1)!`.
    fn moment(&self, dim: usize) -> Rational {
        let m = dim as u32 - 1;
        match self {
            Design::Spline { n, terms } => terms
                .iter()
                .map(|(a, c)| {
                    c * pow(a, n + m + 1) * factorial(*n) * factorial(m) / factorial(n + m + 1)
                })
                .sum(),
            Design::Wendland { m: k, p } => p
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let e = m + i as u32;
                    c * pow(&int(2), e + 1) * factorial(*k) * factorial(e) / factorial(k + e + 1)
                })
                .sum(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Shapes
// ---------------------------------------------------------------------------------------------

#[test]
fn every_shape_and_its_first_two_derivatives_match_the_design_formula_at_rational_points() {
    let mut rng = Rng(1);
    for name in polynomial_kernels() {
        for dim in DIMS {
            let k = kernel(name, dim);
            let d = design(name, dim);
            let r = to_f64(&d.support());
            // Random rationals n/m in [0, R], the knots themselves, and points past the support.
            let mut points: Vec<Rational> = (0..60)
                .map(|_| {
                    let m = 1 + rng.below(997);
                    let n = rng.below((r * m as f64) as u64 + 1);
                    rat(n as i64, m as i64)
                })
                .collect();
            points.extend(d.knots());
            points.extend([int(0), d.support() + rat(1, 7), int(10)]);
            for x in &points {
                for order in 0..3 {
                    assert_eq!(
                        k.exact(order).eval(x),
                        d.derivative_at(order as u32, x),
                        "{name} {dim}D f^({order})({x})"
                    );
                }
            }
        }
    }
}

#[test]
fn cubic_spline_pieces_are_designs_explicit_form_in_every_dimension() {
    // docs/conventions.md: 1 − 3/2 q² + 3/4 q³ on [0, 1) and ¼(2 − q)³ = 2 − 3q + 3/2 q² − 1/4 q³
    // on [1, 2).
    let inner = Poly::from_ratios(&[(1, 1), (0, 1), (-3, 2), (3, 4)]);
    let outer = Poly::from_ratios(&[(2, 1), (-3, 1), (3, 2), (-1, 4)]);
    for dim in DIMS {
        let k = kernel(KernelName::CubicSpline, dim);
        let pieces: Vec<(Rational, Rational, Poly)> = k
            .exact(0)
            .pieces()
            .map(|pc| (pc.lo.clone(), pc.hi.clone(), pc.poly.clone()))
            .collect();
        assert_eq!(
            pieces,
            vec![
                (int(0), int(1), inner.clone()),
                (int(1), int(2), outer.clone())
            ],
            "{dim}D"
        );
    }
}

#[test]
fn every_kernel_has_designs_breakpoints_and_support() {
    for name in polynomial_kernels() {
        for dim in DIMS {
            let k = kernel(name, dim);
            let d = design(name, dim);
            let mut expected = vec![int(0)];
            expected.extend(d.knots());
            assert_eq!(k.exact(0).breaks(), expected.as_slice(), "{name} {dim}D");
            assert_eq!(name.support(), d.support());
            assert_eq!(k.support(), to_f64(&d.support()));
        }
    }
    assert_eq!(KernelName::Gaussian.support(), int(3));
}

// ---------------------------------------------------------------------------------------------
// Normalisation
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// Continuity and smoothness
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// f64 evaluation against exact evaluation
// ---------------------------------------------------------------------------------------------

/// Per piece of an exact `Piecewise`: its ends and its exact Taylor coefficients about each end,
/// `cᵢ = p⁽ⁱ⁾(x₀)/i!`, computed here by differentiation (not by the crate's `taylor_at`).
struct Expansions {
    pieces: Vec<(Rational, Rational, [Vec<Rational>; 2])>,
}

fn taylor_by_derivatives(p: &Poly, x0: &Rational) -> Vec<Rational> {
    let n = p.degree().map_or(0, |d| d + 1);
    let mut out = Vec::with_capacity(n);
    let mut d = p.clone();
    for i in 0..n {
        out.push(d.eval(x0) / factorial(i as u32));
        d = d.derivative();
    }
    out
}

impl Expansions {
    fn new(k: &Kernel, order: usize) -> Self {
        Expansions {
            pieces: k
                .exact(order)
                .pieces()
                .map(|pc| {
                    let about = [
                        taylor_by_derivatives(pc.poly, pc.lo),
                        taylor_by_derivatives(pc.poly, pc.hi),
                    ];
                    (pc.lo.clone(), pc.hi.clone(), about)
                })
                .collect(),
        }
    }

    /// Horner's condition term `Σ|cᵢ||t|ⁱ` (Higham, eq. 5.3) at `x`, in the expansion about
    /// the nearer end of its piece (ties to the left, as the fast path does), and the
    /// derivative `p'(x)` of the piece there.
    fn condition(&self, x: &Rational) -> (Rational, Rational) {
        let (lo, hi, about) = self
            .pieces
            .iter()
            .find(|(lo, hi, _)| lo <= x && x < hi)
            .expect("x inside the domain");
        let (x0, c) = if x - lo <= hi - x {
            (lo, &about[0])
        } else {
            (hi, &about[1])
        };
        let t = x - x0;
        let at = t.abs();
        // Both sums by Horner's rule (exact arithmetic, so the order does not matter).
        let s = c
            .iter()
            .rev()
            .fold(Rational::zero(), |acc, ci| acc * &at + ci.abs());
        let slope = c
            .iter()
            .enumerate()
            .skip(1)
            .rev()
            .fold(Rational::zero(), |acc, (i, ci)| {
                acc * &t + ci * int(i as i64)
            });
        (s, slope)
    }
}

/// Sample points in [0, R): uniform, clustered at every breakpoint (both sides, distances
/// 2⁻¹…2⁻⁴⁵), and clustered at the given roots. All are f64, hence exact dyadic rationals.
fn sample_points(k: &Kernel, roots: &[f64], rng: &mut Rng) -> Vec<f64> {
    let r = k.support();
    let breaks: Vec<f64> = k.exact(0).breaks().iter().map(to_f64).collect();
    let mut pts: Vec<f64> = (0..250).map(|_| rng.unit() * r).collect();
    pts.extend(breaks.iter().copied());
    for _ in 0..150 {
        let b = breaks[rng.below(breaks.len() as u64) as usize];
        let e = 1 + rng.below(45) as i32;
        let sign = if rng.below(2) == 0 { -1.0 } else { 1.0 };
        pts.push(b + sign * rng.unit() * 2f64.powi(-e));
    }
    for &root in roots {
        for _ in 0..20 {
            let e = 1 + rng.below(45) as i32;
            let sign = if rng.below(2) == 0 { -1.0 } else { 1.0 };
            pts.push(root + sign * rng.unit() * 2f64.powi(-e));
        }
    }
    pts.retain(|&x| (0.0..r).contains(&x));
    pts
}

#[test]
fn fast_evaluation_agrees_with_exact_evaluation_to_1e_14() {
    // Every sample point is an f64, i.e. a dyadic rational whose exact value `exact_of(x)` is
    // the very input the f64 path sees: only evaluation error is measured, not input rounding.
    // The breakpoints are dyadic too (0, 1/2, 1, 3/2, 2, 5/2, 3), and each point is within
    // half a piece of the expansion point x₀, so t = x − x₀ is exact (Sterbenz).
    //
    // Then the error is that of Horner's rule on rounded coefficients. Each coefficient is
    // rounded twice (to f64, then times σ), and Horner's rule adds γ₂ₙ (Higham eq. 5.3), so
    // |fast − exact| ≤ (2n + 2)u·S with S = σ Σ|cᵢ||t|ⁱ over the Taylor coefficients about the
    // nearer piece end, degree n ≤ 11: about 2.7e-15·S. Where the terms do not cancel,
    // S = |exact| and this is a relative bound. Near an interior root of W' or W'' (measured:
    // a few hundred of the clustered points) relative accuracy is impossible for any algorithm
    // fed rounded data, so the asserted bound is 1e-14·max(|exact|, S) (S ≥ |exact| by the
    // triangle inequality, so the max only guards rounding of S itself). For the Gaussian the
    // same holds for the prefactor P_k, times exp(−q²) from libm (< 1 ulp) on both sides.
    let mut rng = Rng(7);
    let mut worst_rel = 0.0f64; // |fast − exact|/|exact| over all points with exact ≠ 0
    let mut worst_rel_at = String::new();
    let mut worst_rel_well_conditioned = 0.0f64; // where S ≤ 2|exact|
    let mut worst_scaled = 0.0f64; // |fast − exact| / max(|exact|, S)
    let mut relative_failures = 0usize;
    let mut checked = 0usize;
    for name in KernelName::ALL {
        for dim in DIMS {
            let k = kernel(name, dim);
            let sigma = k.normalisation_f64();
            let d2_roots: Vec<f64> = k.exact(2).roots().iter().map(RealPoint::value).collect();
            let d1_roots: Vec<f64> = k.exact(1).roots().iter().map(RealPoint::value).collect();
            let pts = sample_points(&k, &[d1_roots, d2_roots].concat(), &mut rng);
            for order in 0..3 {
                let exp = Expansions::new(&k, order);
                for &x in &pts {
                    let xr = exact_of(x);
                    let env = envelope(&k, x);
                    let exact = to_f64(&k.exact(order).eval(&xr)) * sigma * env;
                    let fast = match order {
                        0 => k.w(x),
                        1 => k.dw(x),
                        _ => k.d2w(x),
                    };
                    let s = to_f64(&exp.condition(&xr).0) * sigma * env;
                    let err = (fast - exact).abs();
                    // (0/0 where the value is exactly zero, e.g. W'(0): then err must be 0.)
                    let scaled = if err == 0.0 {
                        0.0
                    } else {
                        err / exact.abs().max(s)
                    };
                    assert!(
                        scaled <= 1e-14,
                        "{name} {dim}D order {order} at q = {x:e}: fast {fast:e}, exact {exact:e}, S {s:e}"
                    );
                    worst_scaled = worst_scaled.max(scaled);
                    if exact != 0.0 {
                        let rel = err / exact.abs();
                        if rel > worst_rel {
                            worst_rel = rel;
                            worst_rel_at = format!("{name} {dim}D order {order} q = {x:e}");
                        }
                        if s <= 2.0 * exact.abs() {
                            worst_rel_well_conditioned = worst_rel_well_conditioned.max(rel);
                        }
                        if rel > 1e-14 {
                            relative_failures += 1;
                        }
                    } else {
                        assert_eq!(fast, 0.0, "{name} {dim}D order {order} at q = {x:e}");
                    }
                    checked += 1;
                }
            }
        }
    }
    eprintln!(
        "fast vs exact over {checked} points: max |err|/max(|exact|, S) = {worst_scaled:e}; \
         max relative error where S ≤ 2|exact| = {worst_rel_well_conditioned:e}; \
         max relative error anywhere = {worst_rel:e} ({worst_rel_at}); \
         points beyond 1e-14 relative: {relative_failures}"
    );
    // Where the evaluation is well conditioned it is accurate in the relative sense.
    assert!(worst_rel_well_conditioned <= 1e-14);
}

// ---------------------------------------------------------------------------------------------
// Inflection points and curvature
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// Vector helpers and scaling with h
// ---------------------------------------------------------------------------------------------

/// A random separation with |r|/h in [0.1, R − 0.05], at least 1e-3 from every breakpoint
/// (so the finite-difference stencils, reaching 2·10⁻⁵ in r, stay on one polynomial piece).
fn random_separation<const D: usize>(k: &Kernel, h: f64, rng: &mut Rng) -> SVector<f64, D> {
    let breaks: Vec<f64> = k.exact(0).breaks().iter().map(to_f64).collect();
    loop {
        let q = 0.1 + rng.unit() * (k.support() - 0.15);
        if breaks.iter().any(|b| (q - b).abs() < 1e-3) {
            continue;
        }
        let v = SVector::<f64, D>::from_fn(|_, _| rng.unit() - 0.5);
        if v.norm() < 0.1 {
            continue;
        }
        return v.normalize() * (q * h);
    }
}

fn w_at<const D: usize>(k: &Kernel, x: &SVector<f64, D>, h: f64) -> f64 {
    k.radial(x.norm(), h).w
}

fn envelope(k: &Kernel, q: f64) -> f64 {
    if k.is_gaussian() { (-q * q).exp() } else { 1.0 }
}

fn check_vector_helpers<const D: usize>(k: &Kernel, rng: &mut Rng, worst: &mut [f64; 3]) {
    let expansions = [Expansions::new(k, 0), Expansions::new(k, 1)];
    for &h in &[1.0, 0.75] {
        for _ in 0..40 {
            let r: SVector<f64, D> = random_separation(k, h, rng);
            let d = r.norm();
            let v = k.radial(d, h);
            // ∇W = W'(|r|) r/|r|, with W' taken from the scalar dw(q)/h^{d+1}: a handful of
            // roundings apart, 16ε relative to |W'|.
            let g = k.gradient(&r, h);
            let dw = k.dw(d / h) / h.powi(D as i32 + 1);
            let expected = r * (dw / d);
            assert!(
                (g - expected).norm() <= 16.0 * f64::EPSILON * dw.abs(),
                "{} {D}D gradient at {r:?}",
                k.name()
            );
            // Central differences, error c·δ² plus round-off. The truncation part is estimated
            // from the same difference at 2δ: E(2δ) ≈ 4E(δ), so |D(2δ) − D(δ)|/3 ≈ E(δ); twice
            // that is allowed. Round-off: each value is within `bound` of the truth (the f64 test
            // above: 1e-14·σ·S), and the shifted argument |r ± δe| is rounded, moving the value
            // by ≤ 4ε·|r|·|derivative|; a difference over 2δ then errs by ≤ (bound + that)/δ,
            // allowed twice. A wrong formula is off by O(|W'|/r) ≈ O(1), which this rejects.
            let delta = 1e-5;
            let q = d / h;
            let bound_of = |order: usize| {
                let s = [q - 2.0 * delta / h, q, q + 2.0 * delta / h]
                    .iter()
                    .map(|&x| to_f64(&expansions[order].condition(&exact_of(x)).0) * envelope(k, x))
                    .fold(0.0, f64::max);
                1e-14 * k.normalisation_f64() * s / h.powi(D as i32 + order as i32)
            };
            let bound = [bound_of(0), bound_of(1)];
            let tolerance = |d1: f64, d2: f64, order: usize, slope: f64| {
                2.0 * (d2 - d1).abs() / 3.0
                    + 2.0 * (bound[order] + 4.0 * f64::EPSILON * d * slope) / delta
            };
            for j in 0..D {
                let e = SVector::<f64, D>::from_fn(|i, _| if i == j { delta } else { 0.0 });
                let central = |s: f64| {
                    (w_at(k, &(r + e * s), h) - w_at(k, &(r - e * s), h)) / (2.0 * delta * s)
                };
                let (d1, d2) = (central(1.0), central(2.0));
                let err = (d1 - g[j]).abs();
                let tol = tolerance(d1, d2, 0, g.norm());
                worst[0] = worst[0].max(err);
                worst[2] = worst[2].max(err / tol);
                assert!(
                    err <= tol,
                    "{} {D}D ∂W/∂x{j}: {d1} vs {} (tol {tol:e})",
                    k.name(),
                    g[j]
                );
            }
            // Hessian against central differences of the gradient, the same way.
            let hess = k.hessian(&r, h);
            for j in 0..D {
                let e = SVector::<f64, D>::from_fn(|i, _| if i == j { delta } else { 0.0 });
                let central = |s: f64| {
                    (k.gradient(&(r + e * s), h) - k.gradient(&(r - e * s), h)) / (2.0 * delta * s)
                };
                let (c1, c2) = (central(1.0), central(2.0));
                for i in 0..D {
                    let err = (c1[i] - hess[(i, j)]).abs();
                    let tol = tolerance(c1[i], c2[i], 1, hess.norm());
                    worst[1] = worst[1].max(err);
                    worst[2] = worst[2].max(err / tol);
                    assert!(
                        err <= tol,
                        "{} {D}D H[{i},{j}]: {} vs {} (tol {tol:e})",
                        k.name(),
                        c1[i],
                        hess[(i, j)]
                    );
                }
            }
            // The Hessian is symmetric with r̂ an eigenvector of eigenvalue W''.
            assert!((hess - hess.transpose()).norm() <= 4.0 * f64::EPSILON * hess.norm());
            let n = r / d;
            assert!((hess * n - n * v.d2w).norm() <= 16.0 * f64::EPSILON * hess.norm());
        }
    }
}

#[test]
fn gradient_and_hessian_match_finite_differences_in_every_dimension() {
    let mut rng = Rng(11);
    let mut worst = [0.0f64; 3];
    for name in KernelName::ALL {
        check_vector_helpers::<1>(&kernel(name, 1), &mut rng, &mut worst);
        check_vector_helpers::<2>(&kernel(name, 2), &mut rng, &mut worst);
        check_vector_helpers::<3>(&kernel(name, 3), &mut rng, &mut worst);
    }
    eprintln!(
        "largest finite-difference error: gradient {:e}, Hessian {:e}; largest error/tolerance {:.3}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn hessian_trace_in_3d_is_w2_plus_two_w1_over_r() {
    // The Laplacian of a radial function in 3D: W'' + 2W'/r. The trace sums three entries,
    // each two products: 16ε relative to |W''| + 2|W'|/r.
    let mut rng = Rng(13);
    for name in KernelName::ALL {
        let k = kernel(name, 3);
        for _ in 0..50 {
            let h = 0.5 + rng.unit();
            let r: SVector<f64, 3> = random_separation(&k, h, &mut rng);
            let d = r.norm();
            let v = k.radial(d, h);
            let trace = k.hessian(&r, h).trace();
            let expected = v.d2w + 2.0 * v.dw / d;
            let scale = v.d2w.abs() + 2.0 * v.dw.abs() / d;
            assert!(
                (trace - expected).abs() <= 16.0 * f64::EPSILON * scale,
                "{name}: {trace} vs {expected}"
            );
        }
    }
}

#[test]
fn vector_helpers_at_the_origin_give_zero_gradient_and_w2_times_identity() {
    for name in KernelName::ALL {
        let k = kernel(name, 3);
        let zero = SVector::<f64, 3>::zeros();
        assert_eq!(k.gradient(&zero, 1.0), zero);
        let w2 = k.d2w(0.0);
        assert!(w2 < 0.0, "{name}: W''(0) = {w2}");
        assert_eq!(k.hessian(&zero, 1.0), SMatrix::<f64, 3, 3>::identity() * w2);
        // It is the limit: W'(r)/r → W''(0) because W'(0) = 0. At |r| = 1e-6 both W'/r and
        // W'' differ from W''(0) by at most |r|·sup|W'''| near 0; sup|W'''|/|W''(0)| is 3/2 for
        // the cubic spline (f''' = 9/2, f''(0) = −3) and smaller for the others (f'''(0) = 0
        // for the smoother ones, whose difference is O(r²)). So 1e-5 relative bounds it.
        let tiny = SVector::<f64, 3>::new(1e-6, 0.0, 0.0);
        let near = k.hessian(&tiny, 1.0);
        let gap = (near - SMatrix::<f64, 3, 3>::identity() * w2).norm();
        assert!(gap <= 1e-5 * w2.abs(), "{name}: {gap:e}");
    }
}

#[test]
fn radial_values_scale_as_h_to_the_minus_d_minus_derivative_order() {
    // W(r, h) = h⁻ᵈ W(r/h, 1), W' ∝ h⁻ᵈ⁻¹, W'' ∝ h⁻ᵈ⁻². For h a power of two every scaling is
    // exact in binary floating point, so equality is exact; for other h a few roundings
    // (h^k by powi, the divisions): 16ε relative.
    let mut rng = Rng(17);
    for name in KernelName::ALL {
        for dim in DIMS {
            let k = kernel(name, dim);
            for &h in &[0.5, 2.0, 0.25, 0.75, 1.3, 3.7] {
                let dyadic = h == 0.5 || h == 2.0 || h == 0.25;
                for _ in 0..30 {
                    let r = rng.unit() * k.support() * h;
                    let q = r / h;
                    let v = k.radial(r, h);
                    let d = dim as i32;
                    let scaled = [v.w * h.powi(d), v.dw * h.powi(d + 1), v.d2w * h.powi(d + 2)];
                    let unit = [k.w(q), k.dw(q), k.d2w(q)];
                    for (order, (s, u)) in scaled.iter().zip(unit).enumerate() {
                        if dyadic {
                            assert_eq!(*s, u, "{name} {dim}D order {order} h {h} r {r}");
                        } else {
                            assert!(
                                (s - u).abs() <= 16.0 * f64::EPSILON * u.abs(),
                                "{name} {dim}D order {order} h {h} r {r}: {s} vs {u}"
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn kernel_names_round_trip_and_bad_dimensions_are_rejected() {
    for name in KernelName::ALL {
        assert_eq!(name.as_str().parse::<KernelName>(), Ok(name));
        assert_eq!(name.to_string(), name.as_str());
    }
    assert!(matches!(
        "cubic".parse::<KernelName>(),
        Err(KernelError::UnknownKernel { .. })
    ));
    for dim in [0, 4] {
        assert!(matches!(
            Kernel::new(KernelName::CubicSpline, dim),
            Err(KernelError::BadDimension { .. })
        ));
    }
}
