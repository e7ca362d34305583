//! f64 evaluation against exact evaluation.

use super::scaling::envelope;
use super::*;

/// Per piece of an exact `Piecewise`: its ends and its exact Taylor coefficients about each end,
/// `cᵢ = p⁽ⁱ⁾(x₀)/i!`, computed here by differentiation (not by the crate's `taylor_at`).
pub(super) struct Expansions {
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
    pub(super) fn new(k: &Kernel, order: usize) -> Self {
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
    pub(super) fn condition(&self, x: &Rational) -> (Rational, Rational) {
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
