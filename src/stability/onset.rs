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
//! **Infinitesimal stress.** `s_t = 0` needs a mode with `a = 0`, i.e. `g(k) = 0`, and `b > 0`.
//! `g(π) = 0` always (every `sin nπ` vanishes), where `sin²(nπ/2)` keeps the odd neighbours:
//! `b(π) = 8 (m/ρ0) Σ_{n odd} W''(nΔx)`. So the zone-boundary mode is unstable under an
//! infinitesimal tension exactly where `Σ_{n odd} W''(nq) > 0` and under an infinitesimal
//! compression where it is `< 0`. On each q-interval on which every `nq` stays in one piece of
//! the kernel this sum is an exact polynomial in q (the pieces of `W''` composed with `q ↦ nq`),
//! so the interval ends are its roots, isolated exactly (cubic spline, tension: `(2/3, 2)`, the
//! seed's result). Other zeros of `g` inside the zone would add unstable modes; the tests check
//! on a grid that the numerical `s_t`, `s_c` vanish exactly on the exact intervals.

use num_traits::Zero;

use super::dispersion::{LatticeDispersion, StabilityError};
use crate::kernel::Kernel;
use crate::lattice::{Lattice, LatticeName};
use crate::poly::{Piecewise, Poly, Rational, RealPoint, int, rational_near};

/// Spacing intervals unstable under an infinitesimal stress of each sign.
#[derive(Clone, Debug, PartialEq)]
pub struct OnsetIntervals {
    /// Open q-intervals unstable under infinitesimal tension.
    pub tension: Vec<(RealPoint, RealPoint)>,
    /// Open q-intervals unstable under infinitesimal compression.
    pub compression: Vec<(RealPoint, RealPoint)>,
}

/// The zone-boundary sum `Σ_{n odd} f''(nq)` (unnormalised shape `f`) as an exact piecewise
/// polynomial in q on `[lo, hi)`.
pub fn zone_boundary_curvature(kernel: &Kernel, lo: &Rational, hi: &Rational) -> Piecewise {
    let f2 = kernel.exact(2);
    let support = f2.end().clone();
    // Every q where some nq crosses a breakpoint of f''.
    let mut cuts = vec![lo.clone(), hi.clone()];
    for b in f2.breaks().iter().filter(|b| !b.is_zero()) {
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
    let pieces = cuts
        .windows(2)
        .map(|w| {
            let mid = (&w[0] + &w[1]) / int(2);
            let mut p = Poly::zero();
            let mut n = 1i64;
            while int(n) * &mid < support {
                let x = int(n) * &mid;
                if let Some(pc) = f2.pieces().find(|pc| pc.lo <= &x && &x < pc.hi) {
                    p = &p + &pc.poly.compose_affine(&int(n), &Rational::zero());
                }
                n += 2;
            }
            p
        })
        .collect();
    Piecewise::from_pieces(cuts, pieces)
}

/// Exact onset intervals for spacings in `(lo, hi)` (chain, polynomial kernels).
pub fn onset_intervals(kernel: &Kernel, lo: f64, hi: f64) -> OnsetIntervals {
    let (lo, hi) = (rational_near(lo), rational_near(hi));
    let p = zone_boundary_curvature(kernel, &lo, &hi);
    OnsetIntervals {
        tension: p.positive_intervals(),
        compression: p.scale(&int(-1)).positive_intervals(),
    }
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

/// `s_t(q)` and `s_c(q)` on the chain, to about 1e-12 in k-location (golden section) and so to
/// far better than 1e-10 in s (the minimum is quadratic in k, or at the zone boundary).
pub fn critical_stress(kernel: &Kernel, spacing: f64) -> Result<CriticalStress, StabilityError> {
    let disp = LatticeDispersion::new(kernel, &Lattice::new(LatticeName::Chain), spacing)?;
    let side = |sign: f64| -> Option<f64> {
        // h(k) = a / (sign (b − 2a)) on sign (b − 2a) > 0; s = sign · min h.
        let h = |k: f64| {
            let (a, b) = disp.chain_modal(k);
            let den = sign * (b - 2.0 * a);
            if den > 0.0 { a / den } else { f64::INFINITY }
        };
        let pi = std::f64::consts::PI;
        let ks: Vec<f64> = (1..=K_GRID)
            .map(|j| pi * j as f64 / K_GRID as f64)
            .collect();
        let hs: Vec<f64> = ks.iter().map(|&k| h(k)).collect();
        let mut best = f64::INFINITY;
        for j in 0..K_GRID {
            let left = if j == 0 { f64::INFINITY } else { hs[j - 1] };
            let right = if j + 1 == K_GRID {
                f64::INFINITY
            } else {
                hs[j + 1]
            };
            if hs[j].is_finite() && hs[j] <= left && hs[j] <= right {
                let lo = if j == 0 { ks[0] * 0.5 } else { ks[j - 1] };
                let hi = if j + 1 == K_GRID { pi } else { ks[j + 1] };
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
