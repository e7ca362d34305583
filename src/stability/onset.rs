//! Onset of instability on the chain: exact spacing intervals for an infinitesimal stress and
//! critical stress curves.
//!
//! On the chain (see [`super::dispersion`]) `ω²(k) = a(k) + s (2a(k) − b(k))` with
//! `a = (m/ρ0)² g² ≥ 0`, `b = 8 (m/ρ0) Σ_{n≥1} W''(nΔx) sin²(nk/2)`. It is linear in s, so the
//! set of unstable stresses is a half-line on each side of zero:
//! `s_t(q) = inf{s > 0 : γ > 0} = min over k with b > 2a of a/(b − 2a)` and
//! `s_c(q) = sup{s < 0 : γ > 0} = max over k with b < 2a of a/(b − 2a)` (none if the set is
//! empty). Both are found by a grid over `k ∈ (0, π]` refined by golden-section search.
//!
//! **Infinitesimal stress.** `s_t = 0` needs a mode with `a = 0`, i.e. `g(k) = 0`, and `b > 0`
//! (and `s_c = 0` one with `b < 0`). `g(π) = 0` always (every `sin nπ` vanishes), where
//! `sin²(nπ/2)` keeps the odd neighbours: `b(π) = 8 (m/ρ0) Σ_{n odd} W''(nΔx)` (the paper's
//! criterion generalised to many neighbours; cubic spline in tension: `(2/3, 2)`). But g can
//! also vanish inside the zone: with `x = cos k`, `g ∝ sin k · G(x)` for a polynomial G, and
//! every root of G in (−1, 1) is a further candidate (cubic spline: `(1/4, 1/2)`, where
//! `Σ_{n odd} W''(nq)` vanishes identically on `(2/5, 2/3)` and the instability comes from
//! roots of G near π). [`onset_intervals`] decides both exactly at rational q and finds the
//! interval ends as exact polynomial roots in q where it can (see there).

use num_traits::{Signed, Zero};

use super::dispersion::{LatticeDispersion, StabilityError};
use crate::kernel::Kernel;
use crate::lattice::{Lattice, LatticeName};
use crate::poly::{
    Piecewise, Poly, Rational, RealPoint, SturmChain, int, rational_near, simplest_rational_in,
    to_f64,
};

/// Spacing intervals unstable under an infinitesimal stress of each sign.
#[derive(Clone, Debug, PartialEq)]
pub struct OnsetIntervals {
    /// Open q-intervals unstable under infinitesimal tension.
    pub tension: Vec<(RealPoint, RealPoint)>,
    /// Open q-intervals unstable under infinitesimal compression.
    pub compression: Vec<(RealPoint, RealPoint)>,
}

/// Every q in `(lo, hi)` at which some `nq` crosses a breakpoint of the kernel, with both ends.
fn shell_cuts(kernel: &Kernel, lo: &Rational, hi: &Rational) -> Vec<Rational> {
    let f = kernel.exact(0);
    let mut cuts = vec![lo.clone(), hi.clone()];
    for b in f.breaks().iter().filter(|b| !b.is_zero()) {
        let mut n = 1i64;
        loop {
            let c = b / int(n);
            if &c <= lo {
                break;
            }
            if &c < hi {
                cuts.push(c);
            }
            n += 1;
        }
    }
    cuts.sort();
    cuts.dedup();
    cuts
}

/// `Σ_{n ≥ 1, nq < R} w(n) f⁽ᵈ⁾(nq)` as an exact piecewise polynomial in q on `[lo, hi)`.
fn shell_sum(
    kernel: &Kernel,
    d: usize,
    w: impl Fn(i64) -> Rational,
    lo: &Rational,
    hi: &Rational,
) -> Piecewise {
    let fd = kernel.exact(d);
    let support = fd.end().clone();
    let cuts = shell_cuts(kernel, lo, hi);
    let pieces = cuts
        .windows(2)
        .map(|c| {
            let mid = (&c[0] + &c[1]) / int(2);
            let mut p = Poly::zero();
            let mut n = 1i64;
            while int(n) * &mid < support {
                let x = int(n) * &mid;
                if let Some(pc) = fd.pieces().find(|pc| pc.lo <= &x && &x < pc.hi) {
                    p = &p
                        + &pc
                            .poly
                            .compose_affine(&int(n), &Rational::zero())
                            .scale(&w(n));
                }
                n += 1;
            }
            p
        })
        .collect();
    Piecewise::from_pieces(cuts, pieces)
}

/// The zone-boundary sum `Σ_{n odd} f''(nq)` (unnormalised shape `f`) as an exact piecewise
/// polynomial in q on `[lo, hi)`.
pub fn zone_boundary_curvature(kernel: &Kernel, lo: &Rational, hi: &Rational) -> Piecewise {
    shell_sum(kernel, 2, |n| int(n % 2), lo, hi)
}

/// Which signs of an infinitesimal stress destabilise the chain at the rational spacing `q`:
/// `(tension, compression)`, decided in exact arithmetic.
///
/// With `x = cos k`: `g ∝ sin k · G(x)`, `G = Σ_n f'(nq) U_{n−1}(x)`, and
/// `b ∝ B(x) = Σ_n f''(nq) (1 − T_n(x))` (Chebyshev polynomials; `B = 2 Σ sin²(nk/2) f''`).
/// A mode with `a = 0` exists at `k = π` (x = −1) and at every root of G in (−1, 1); there
/// `ω² = −s b`, so tension destabilises iff `B > 0` at one of them and compression iff `B < 0`.
/// Roots shared by G and B (`gcd`) are neutral to first order and divided out; each remaining
/// root of G is isolated by bisection until its interval holds no root of B, so B's sign there
/// is B's sign at the root.
pub fn infinitesimal_signs(kernel: &Kernel, q: &Rational) -> (bool, bool) {
    let support = kernel.exact(0).end().clone();
    let (f1, f2) = (kernel.exact(1), kernel.exact(2));
    let (mut g, mut b) = (Poly::zero(), Poly::zero());
    let two_x = Poly::from_ratios(&[(0, 1), (2, 1)]);
    let one = Poly::constant(int(1));
    // (T_{n−1}, T_n) and (U_{n−2}, U_{n−1}), advanced by the three-term recurrences.
    let (mut t_prev, mut t) = (one.clone(), Poly::x());
    let (mut u_prev, mut u) = (Poly::zero(), one.clone());
    let mut n = 1i64;
    while int(n) * q < support {
        let x = int(n) * q;
        g = &g + &u.scale(&f1.eval(&x));
        b = &b + &(&one - &t).scale(&f2.eval(&x));
        (t_prev, t) = (t.clone(), &(&two_x * &t) - &t_prev);
        (u_prev, u) = (u.clone(), &(&two_x * &u) - &u_prev);
        n += 1;
    }
    let minus_one = int(-1);
    let at_pi = b.eval(&minus_one);
    let (mut tension, mut compression) = (at_pi.is_positive(), at_pi.is_negative());
    if g.is_zero() || b.is_zero() {
        return (tension, compression);
    }
    let mut gs = g.square_free();
    let common = Poly::gcd(&gs, &b);
    if common.degree().unwrap_or(0) > 0 {
        gs = gs.div_rem(&common).0;
    }
    let (Ok(cg), Ok(cb)) = (SturmChain::new(&gs), SturmChain::new(&b)) else {
        return (tension, compression);
    };
    let one_r = int(1);
    // Roots of G in (−1, 1): (−1, 1] less a root at 1 (k = 0, the neutral translation).
    let mut stack = vec![(minus_one, one_r.clone())];
    while let Some((lo, hi)) = stack.pop() {
        let mut count = cg.count(&lo, &hi);
        if hi == one_r && gs.eval(&hi).is_zero() {
            count -= 1;
        }
        if count == 0 {
            continue;
        }
        if count == 1 && cb.count(&lo, &hi) == 0 {
            let at = if gs.eval(&hi).is_zero() {
                hi
            } else {
                (&lo + &hi) / int(2)
            };
            let v = b.eval(&at);
            tension |= v.is_positive();
            compression |= v.is_negative();
            continue;
        }
        let mid = (&lo + &hi) / int(2);
        stack.push((lo, mid.clone()));
        stack.push((mid, hi));
    }
    (tension, compression)
}

/// Candidate ends of the onset intervals that are exact polynomial roots in q: the zeros of
/// `B(−1; q)` (the zone-boundary mode changes sign) and of `G(±1; q)` (a root of G enters the
/// zone through k = π or k = 0), on each shell piece.
fn exact_candidates(kernel: &Kernel, lo: &Rational, hi: &Rational) -> Vec<RealPoint> {
    let sums = [
        zone_boundary_curvature(kernel, lo, hi),
        shell_sum(kernel, 1, |n| int(if n % 2 == 1 { n } else { -n }), lo, hi),
        shell_sum(kernel, 1, int, lo, hi),
    ];
    let mut out: Vec<RealPoint> = shell_cuts(kernel, lo, hi)
        .into_iter()
        .map(RealPoint::exact)
        .collect();
    for s in &sums {
        out.extend(s.roots().into_iter().filter(|r| &r.lo > lo && &r.hi < hi));
    }
    out.sort_by(|a, b| a.lo.cmp(&b.lo));
    out.dedup();
    out
}

/// Samples per candidate interval at which the exact predicate is evaluated.
const SAMPLES: i64 = 8;

/// Exact onset intervals for spacings in `(lo, hi)` (chain, polynomial kernels).
///
/// The state (tension/compression unstable under an infinitesimal stress) can change only at
/// the exact candidates (`exact_candidates`: roots of exact polynomials in q, isolated by
/// Sturm sequences) or where a root of G meets a root of B or two roots of G merge (a resultant
/// or discriminant in q). Between consecutive exact candidates the state is evaluated exactly
/// ([`infinitesimal_signs`]) at `SAMPLES` rational points; a change between two samples is a
/// resultant-type end, located by exact bisection to [`crate::poly::ROOT_WIDTH`] and returned as
/// an isolating interval. A feature narrower than the sample spacing between two candidates
/// would be missed; the tests compare against the numerical critical stress on a fine grid.
pub fn onset_intervals(kernel: &Kernel, lo: f64, hi: f64) -> OnsetIntervals {
    let (lo, hi) = (rational_near(lo), rational_near(hi));
    let mut cands = vec![RealPoint::exact(lo.clone())];
    cands.extend(exact_candidates(kernel, &lo, &hi));
    cands.push(RealPoint::exact(hi.clone()));
    cands.dedup();
    // Segments (a, b) of constant state, each with the state's (tension, compression).
    let mut segs: Vec<(RealPoint, RealPoint, (bool, bool))> = Vec::new();
    for w in cands.windows(2) {
        let (a, b) = (w[0].hi.clone(), w[1].lo.clone());
        if a >= b {
            continue;
        }
        // Sample i: the simplest rational in the i-th of SAMPLES + 1 equal slices (small
        // denominators keep the exact predicate cheap).
        let at = |i: i64| {
            let frac =
                |j: i64| &a + (&b - &a) * Rational::new((2 * j).into(), (2 * SAMPLES + 2).into());
            simplest_rational_in(
                &(frac(i) - (&b - &a) / int(4 * SAMPLES + 4)),
                &(frac(i) + (&b - &a) / int(4 * SAMPLES + 4)),
            )
        };
        let mut start = w[0].clone();
        let mut x_prev = at(1);
        let mut state = infinitesimal_signs(kernel, &x_prev);
        for i in 2..=SAMPLES {
            let x = at(i);
            let st = infinitesimal_signs(kernel, &x);
            if st != state {
                let end = bisect_change(kernel, x_prev.clone(), x.clone(), state);
                segs.push((start, end.clone(), state));
                start = end;
                state = st;
            }
            x_prev = x;
        }
        segs.push((start, w[1].clone(), state));
    }
    let pick = |f: fn(&(bool, bool)) -> bool| {
        let mut out: Vec<(RealPoint, RealPoint)> = Vec::new();
        for (a, b, _) in segs.iter().filter(|s| f(&s.2)) {
            match out.last_mut() {
                Some(last) if last.1 == *a => last.1 = b.clone(),
                _ => out.push((a.clone(), b.clone())),
            }
        }
        out
    };
    OnsetIntervals {
        tension: pick(|s| s.0),
        compression: pick(|s| s.1),
    }
}

/// Bisects `[lo, hi]` (state `left` at lo, different at hi) to the point where the state
/// changes, returned as an isolating interval of width [`crate::poly::ROOT_WIDTH`].
fn bisect_change(
    kernel: &Kernel,
    mut lo: Rational,
    mut hi: Rational,
    left: (bool, bool),
) -> RealPoint {
    while to_f64(&(&hi - &lo)) > crate::poly::ROOT_WIDTH * to_f64(&hi).max(1.0) {
        // The simplest rational in the middle third: the bracket still shrinks by a third or
        // more per step, and the denominators stay small.
        let third = (&hi - &lo) / int(3);
        let mid = simplest_rational_in(&(&lo + &third), &(&hi - &third));
        if infinitesimal_signs(kernel, &mid) == left {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    RealPoint { lo, hi }
}

/// The critical stresses at one spacing (`None` where no stress of that sign destabilises).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalStress {
    /// Spacing q.
    pub spacing: f64,
    /// `inf{s > 0 : γ > 0}`.
    pub tension: Option<f64>,
    /// `sup{s < 0 : γ > 0}`.
    pub compression: Option<f64>,
}

/// Grid resolution of the search over k before refinement.
const K_GRID: usize = 2048;

/// `s_t(q)` and `s_c(q)` on the chain.
///
/// With `h(k) = a/(±(b − 2a))` on the k where the denominator is positive, `s = ± inf h`.
/// The ends of the zone are taken as limits from [`LatticeDispersion::chain_ends`] (both `a`
/// and `b` vanish as k → 0, and at k = π where the odd shells cancel), never by probing k
/// near them in f64; at k = π with `b(π) ≠ 0` (beyond round-off) `a(π) = 0` exactly gives
/// `h = 0`. Inside, `h` is sampled at `π j/K` (j = 1..K−1) and every local minimum refined by
/// golden-section search to a k-bracket of 1e-12. `h` is smooth and even about both ends, so a
/// minimum within one grid step of an end is the end's limit. The minimum is quadratic in k,
/// so the k-bracket gives s far below 1e-10 relative.
pub fn critical_stress(kernel: &Kernel, spacing: f64) -> Result<CriticalStress, StabilityError> {
    let disp = LatticeDispersion::new(kernel, &Lattice::new(LatticeName::Chain), spacing)?;
    let ends = disp.chain_ends();
    let pi = std::f64::consts::PI;
    let step = pi / K_GRID as f64;
    let side = |sign: f64| -> Option<f64> {
        let ratio = |a: f64, b: f64| {
            let den = sign * (b - 2.0 * a);
            if den > 0.0 { a / den } else { f64::INFINITY }
        };
        let h = |k: f64| {
            let (a, b) = disp.chain_modal(k);
            ratio(a, b)
        };
        let mut best = ratio(ends.a0, ends.b0);
        if ends.b_pi.abs() > ends.b_pi_roundoff {
            if sign * ends.b_pi > 0.0 {
                best = 0.0;
            }
        } else {
            best = best.min(ratio(ends.a_pi, ends.b_pi2));
        }
        let hs: Vec<f64> = (1..K_GRID).map(|j| h(step * j as f64)).collect();
        let n = hs.len();
        for j in 0..n {
            let left = if j == 0 { f64::INFINITY } else { hs[j - 1] };
            let right = if j + 1 == n { f64::INFINITY } else { hs[j + 1] };
            if hs[j].is_finite() && hs[j] <= left && hs[j] <= right {
                let lo = step * j.max(1) as f64;
                let hi = step * (j + 2).min(n) as f64;
                best = best.min(golden_min(&h, lo, hi)).min(hs[j]);
            }
        }
        best.is_finite().then_some(sign * best)
    };
    Ok(CriticalStress {
        spacing,
        tension: side(1.0),
        compression: side(-1.0),
    })
}

/// Minimum of `f` on `[lo, hi]` by golden-section search, down to a bracket of 1e-12.
fn golden_min(f: &impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > 1e-12 {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
        }
    }
    f(lo).min(f(hi)).min(f1).min(f2)
}

/// Most lattice shells within the support at the smallest spacing of an onset analysis
/// (R/q ≤ 16: q ≥ 0.125 for a support of 2 h, 0.1875 for 3 h). The exact analysis isolates the
/// roots of Σ W''(nq) over the shells n ≤ R/q; its cost grows steeply with their number (the
/// quintic spline takes about 20 s at R/q = 15 and 90 s at R/q = 20).
pub const MAX_SHELLS: f64 = 16.0;

/// One point of a critical-stress curve (JSON keys are a contract of `sphstab onset`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct CurveRow {
    /// q.
    pub spacing: f64,
    /// s_t(q), none where no tension destabilises.
    pub tension: Option<f64>,
    /// s_c(q), none where no compression destabilises.
    pub compression: Option<f64>,
}

/// The onset of a kernel's chain on a spacing range (JSON keys are a contract of
/// `sphstab onset`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct OnsetReport {
    /// Kernel name.
    pub kernel: String,
    /// Lattice name ("chain").
    pub lattice: String,
    /// The spacing range (lo, hi).
    pub range: [f64; 2],
    /// The criterion, in words.
    pub criterion: &'static str,
    /// Intervals unstable under infinitesimal tension (f64 ends).
    pub tension: Vec<[f64; 2]>,
    /// Intervals unstable under infinitesimal compression.
    pub compression: Vec<[f64; 2]>,
    /// The same intervals with exact ends.
    pub tension_exact: Vec<String>,
    /// The same intervals with exact ends.
    pub compression_exact: Vec<String>,
    /// s_t(q), s_c(q) on the spacings asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curve: Option<Vec<CurveRow>>,
}

/// Why an onset report cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OnsetError {
    /// The Gaussian has no exact pieces.
    #[error("onset needs a polynomial kernel, not gaussian")]
    Gaussian,
    /// An empty range.
    #[error("the spacing range ({lo}, {hi}) is empty")]
    Empty {
        /// lo.
        lo: f64,
        /// hi.
        hi: f64,
    },
    /// More than [`MAX_SHELLS`] shells in the support at the smallest spacing.
    #[error(
        "at q = {lo} the support {support} h spans {:.0} lattice shells, more than the limit \
         {MAX_SHELLS} of the exact analysis (q >= {} for this kernel)",
        support / lo,
        support / MAX_SHELLS
    )]
    TooManyShells {
        /// The smallest spacing.
        lo: f64,
        /// The kernel's support.
        support: f64,
    },
    /// A critical stress failed.
    #[error(transparent)]
    Stability(#[from] StabilityError),
}

/// The onset intervals of `kernel` (1D) on `(lo, hi)` and, for `curve`, the critical stresses
/// at each spacing there.
pub fn onset_report(
    kernel: &Kernel,
    lo: f64,
    hi: f64,
    curve: Option<&[f64]>,
) -> Result<OnsetReport, OnsetError> {
    if kernel.is_gaussian() {
        return Err(OnsetError::Gaussian);
    }
    if lo >= hi {
        return Err(OnsetError::Empty { lo, hi });
    }
    let support = kernel.support();
    if support / lo > MAX_SHELLS {
        return Err(OnsetError::TooManyShells { lo, support });
    }
    let iv = onset_intervals(kernel, lo, hi);
    let curve = match curve {
        Some(qs) => Some(
            qs.iter()
                .map(|&q| {
                    critical_stress(kernel, q).map(|c| CurveRow {
                        spacing: q,
                        tension: c.tension,
                        compression: c.compression,
                    })
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    let pairs = |v: &[(RealPoint, RealPoint)]| -> Vec<[f64; 2]> {
        v.iter().map(|(a, b)| [a.value(), b.value()]).collect()
    };
    let exact = |v: &[(RealPoint, RealPoint)]| -> Vec<String> {
        v.iter().map(|(a, b)| format!("({a}, {b})")).collect()
    };
    Ok(OnsetReport {
        kernel: kernel.name().to_string(),
        lattice: LatticeName::Chain.to_string(),
        range: [lo, hi],
        criterion: "a mode with g(k) = 0 (k = pi, or a root of G(cos k) inside the zone) and s * b(k) > 0",
        tension: pairs(&iv.tension),
        compression: pairs(&iv.compression),
        tension_exact: exact(&iv.tension),
        compression_exact: exact(&iv.compression),
        curve,
    })
}
