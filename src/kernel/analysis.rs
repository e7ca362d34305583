//! Continuity and sign of a kernel's shape `f`, exactly.
//!
//! Continuity at a breakpoint `b` between the pieces `p` (left) and `r` (right) is the largest
//! `m` such that `p⁽ʲ⁾(b) = r⁽ʲ⁾(b)` for `j = 0..m`, compared in rationals. Two distinct
//! polynomials of degree below [`crate::fastpoly::MAX_COEFFS`] differ in some derivative of order
//! at most their degree at any point (their Taylor expansions about `b` differ), so the search
//! stops there; identical pieces are `C^∞`. At the support the right piece is zero (W vanishes
//! beyond it). At the origin the left piece is `f(−q)`: `W(x) = f(|x|)` in ℝ^d is `C^m` at
//! `x = 0` when the even extension of `f` is, which needs the odd derivatives `f⁽²ʲ⁺¹⁾(0)`
//! below `m` to vanish (the cubic spline: `f'''(0) = 9/2`, so `C²`).
//!
//! The sign is `f`'s on `[0, R]`: the open intervals where `f < 0`, their ends exact roots
//! where rational, else isolated by Sturm sequences ([`crate::poly::Poly::real_roots`]).

use num_traits::{One, Zero};
use serde::Serialize;

use super::Kernel;
use crate::fastpoly::MAX_COEFFS;
use crate::poly::{Poly, Rational, RealPoint, to_f64};

/// How many derivatives agree at a breakpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Continuity {
    /// `f` itself jumps.
    Discontinuous,
    /// `C^m`: derivatives `0..=m` agree, the `(m+1)`-th jumps.
    C(usize),
    /// The pieces on either side are the same polynomial.
    Smooth,
}

impl Continuity {
    /// `m` of `C^m`; `-1` when discontinuous, `None` for `C^∞`.
    pub fn order(self) -> Option<i64> {
        match self {
            Continuity::Discontinuous => Some(-1),
            Continuity::C(m) => Some(m as i64),
            Continuity::Smooth => None,
        }
    }

    /// `C0`, `C2`, `C∞` or `discontinuous`.
    pub fn label(self) -> String {
        match self {
            Continuity::Discontinuous => "discontinuous".into(),
            Continuity::C(m) => format!("C{m}"),
            Continuity::Smooth => "C∞".into(),
        }
    }
}

/// The continuity of `left` and `right` at `b` (see the module's documentation).
pub fn continuity_at(left: &Poly, right: &Poly, b: &Rational) -> Continuity {
    if left == right {
        return Continuity::Smooth;
    }
    let (mut l, mut r) = (left.clone(), right.clone());
    for m in 0..=MAX_COEFFS.max(l.coeffs().len()).max(r.coeffs().len()) {
        if l.eval(b) != r.eval(b) {
            return match m {
                0 => Continuity::Discontinuous,
                _ => Continuity::C(m - 1),
            };
        }
        l = l.derivative();
        r = r.derivative();
    }
    // Distinct polynomials differ in a derivative of order at most their degree (above).
    Continuity::Smooth
}

/// Where a breakpoint is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BreakKind {
    /// q = 0, compared with the even extension f(−q).
    Origin,
    /// Between two pieces.
    Interior,
    /// The support radius, compared with zero beyond it.
    Support,
}

/// The continuity at one breakpoint.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BreakContinuity {
    /// The breakpoint q.
    pub q: Rational,
    /// Origin, interior or support.
    pub kind: BreakKind,
    /// How many derivatives agree there.
    pub continuity: Continuity,
}

/// The sign of `f` on `[0, R]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SignReport {
    /// True when `f ≥ 0` on `[0, R]`.
    pub nonnegative: bool,
    /// The open intervals where `f < 0`, adjacent ones merged.
    pub negative: Vec<(RealPoint, RealPoint)>,
}

/// The pieces of `f` as `(from, to, poly)`: a kernel file's as written, else the exact shape's.
fn pieces(k: &Kernel) -> Vec<(Rational, Rational, Poly)> {
    match k.name().file_definition() {
        Some(def) => def
            .pieces
            .iter()
            .map(|p| (p.from.clone(), p.to.clone(), p.poly.clone()))
            .collect(),
        None => k
            .exact(0)
            .pieces()
            .map(|p| (p.lo.clone(), p.hi.clone(), p.poly.clone()))
            .collect(),
    }
}

impl Kernel {
    /// The continuity of `f` at the origin (as `W(|x|)`), at each breakpoint between pieces and
    /// at the support. The Gaussian, `exp(−q²)` truncated at 3, is `C^∞` at 0 and jumps by
    /// `e⁻⁹` at 3.
    pub fn continuity(&self) -> Vec<BreakContinuity> {
        if self.is_gaussian() {
            return vec![
                BreakContinuity {
                    q: Rational::zero(),
                    kind: BreakKind::Origin,
                    continuity: Continuity::Smooth,
                },
                BreakContinuity {
                    q: self.name().support(),
                    kind: BreakKind::Support,
                    continuity: Continuity::Discontinuous,
                },
            ];
        }
        let p = pieces(self);
        let mut out = Vec::with_capacity(p.len() + 1);
        if let Some((from, _, f)) = p.first()
            && from.is_zero()
        {
            let mirrored = f.compose_affine(&-Rational::one(), &Rational::zero());
            out.push(BreakContinuity {
                q: from.clone(),
                kind: BreakKind::Origin,
                continuity: continuity_at(&mirrored, f, from),
            });
        }
        for w in p.windows(2) {
            out.push(BreakContinuity {
                q: w[1].0.clone(),
                kind: BreakKind::Interior,
                continuity: continuity_at(&w[0].2, &w[1].2, &w[1].0),
            });
        }
        if let Some((_, to, f)) = p.last() {
            out.push(BreakContinuity {
                q: to.clone(),
                kind: BreakKind::Support,
                continuity: continuity_at(f, &Poly::zero(), to),
            });
        }
        out
    }

    /// The sign of `f` on `[0, R]` (the Gaussian is positive).
    pub fn sign(&self) -> SignReport {
        if self.is_gaussian() {
            return SignReport {
                nonnegative: true,
                negative: Vec::new(),
            };
        }
        let negative = self.exact(0).scale(&-Rational::one()).positive_intervals();
        SignReport {
            nonnegative: negative.is_empty(),
            negative,
        }
    }
}

/// One breakpoint as reported (JSON keys are a contract of `sphstab kernel`).
#[derive(Clone, Debug, Serialize)]
pub struct BreakRow {
    /// q of the breakpoint.
    pub q: f64,
    /// The same exactly, e.g. "1".
    pub q_exact: String,
    /// origin, interior or support.
    pub kind: BreakKind,
    /// m of C^m: -1 when f jumps, null for C∞ (identical pieces).
    pub order: Option<i64>,
    /// "C2", "C∞" or "discontinuous".
    pub continuity: String,
}

impl BreakRow {
    /// The row of one breakpoint.
    pub fn of(b: &BreakContinuity) -> BreakRow {
        BreakRow {
            q: to_f64(&b.q),
            q_exact: b.q.to_string(),
            kind: b.kind,
            order: b.continuity.order(),
            continuity: b.continuity.label(),
        }
    }
}
