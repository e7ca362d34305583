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

mod continuity;
mod evaluation;
mod inflection;
mod normalisation;
mod scaling;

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
