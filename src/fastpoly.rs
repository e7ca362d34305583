//! Fast f64 evaluation of exact piecewise polynomials.
//!
//! Each piece `[a, b)` of a [`Piecewise`] is stored twice, as Taylor coefficients about `a` and
//! about `b` (computed exactly, rounded once), and a point is evaluated by Horner's rule in the
//! expansion about the nearer end. A kernel piece such as `¼(2 − q)³` expanded in powers of `q`
//! loses all its digits near `q = 2` to cancellation; expanded about `q = 2` it is the single
//! term `−¼ t³` and keeps full relative accuracy up to the support radius. Horner's rule then has
//! the a-priori bound `|p̂(t) − p(t)| ≤ γ₂ₙ Σ|cᵢ||t|ⁱ` (Higham, *Accuracy and Stability of
//! Numerical Algorithms*, 2nd ed., eq. 5.3), small relative to `|p(t)|` except near interior
//! roots, where no evaluation of a rounded input can be accurate in relative terms.

use crate::poly::{Piecewise, Poly, Rational, to_f64};
use crate::real::Real;

/// Largest number of coefficients of one piece (degree 15); the named kernels need at most 15
/// (wendland-c8 in 2D/3D is of degree 14), and `wendland:L,K` is limited to it.
pub const MAX_COEFFS: usize = 16;

/// Taylor coefficients `c₀ … c_{n−1}` of a polynomial about `x0`, in f64.
#[derive(Clone, Copy, Debug)]
struct Expansion {
    x0: f64,
    c: [f64; MAX_COEFFS],
    n: usize,
}

impl Expansion {
    fn new(p: &Poly, x0: &Rational, scale: f64) -> Self {
        let t = p.taylor_at(x0);
        assert!(
            t.coeffs().len() <= MAX_COEFFS,
            "piece of degree {} exceeds the fast path's limit",
            t.coeffs().len() - 1
        );
        let mut c = [0.0; MAX_COEFFS];
        for (ci, r) in c.iter_mut().zip(t.coeffs()) {
            *ci = to_f64(r) * scale;
        }
        Expansion {
            x0: to_f64(x0),
            c,
            n: t.coeffs().len(),
        }
    }

    /// Horner's rule in `t = x − x0` over the piece's coefficients, in any [`Real`].
    #[inline(always)]
    fn eval_real<T: Real>(&self, x: T) -> T {
        let t = x - self.x0;
        self.c[..self.n]
            .iter()
            .rev()
            .fold(T::zero(), |acc, &c| acc * t + c)
    }

    /// Horner over the first `N ≥ n` coefficients, a loop the compiler unrolls. The extra
    /// coefficients are zeros at the top, which leave the sum exactly as [`Self::eval_real`]'s
    /// (`0·t + 0 = 0`, then `±0·t + c = c`).
    #[inline(always)]
    fn eval_fixed<const N: usize>(&self, x: f64) -> f64 {
        let t = x - self.x0;
        let mut acc = 0.0;
        for k in (0..N).rev() {
            acc = acc * t + self.c[k];
        }
        acc
    }

    /// [`Self::eval_real`] at f64 through the smallest fixed width of 4, 6, 8, 12 or 16 covering `width`.
    #[inline(always)]
    fn eval_width(&self, width: usize, x: f64) -> f64 {
        match width {
            0..=4 => self.eval_fixed::<4>(x),
            5..=6 => self.eval_fixed::<6>(x),
            7..=8 => self.eval_fixed::<8>(x),
            9..=12 => self.eval_fixed::<12>(x),
            _ => self.eval_fixed::<MAX_COEFFS>(x),
        }
    }
}

/// A piecewise polynomial prepared for fast f64 evaluation, zero outside its domain.
#[derive(Clone, Debug)]
pub struct FastPiecewise {
    breaks: Vec<f64>,
    /// Per piece: the expansion about its left end and about its right end.
    pieces: Vec<[Expansion; 2]>,
    /// The most coefficients of any piece.
    width: usize,
}

impl FastPiecewise {
    /// Prepares `scale · p` (e.g. a kernel shape times its normalisation) for f64 evaluation.
    pub fn new(p: &Piecewise, scale: f64) -> Self {
        let pieces: Vec<[Expansion; 2]> = p
            .pieces()
            .map(|pc| {
                [
                    Expansion::new(pc.poly, pc.lo, scale),
                    Expansion::new(pc.poly, pc.hi, scale),
                ]
            })
            .collect();
        FastPiecewise {
            breaks: p.breaks().iter().map(to_f64).collect(),
            width: pieces.iter().flatten().map(|e| e.n).max().unwrap_or(0),
            pieces,
        }
    }

    /// The values of `self` and of `other` (a piecewise polynomial on the same breaks, e.g.
    /// the derivative) at `x`, locating the piece once.
    #[inline(always)]
    pub fn eval_with(&self, other: &FastPiecewise, x: f64) -> (f64, f64) {
        debug_assert_eq!(self.breaks, other.breaks, "the same breaks");
        if x.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        let n = self.pieces.len();
        if n == 0 || x < self.breaks[0] || x >= self.breaks[n] {
            return (0.0, 0.0);
        }
        let mut i = 0;
        while x >= self.breaks[i + 1] {
            i += 1;
        }
        let side = usize::from(x - self.pieces[i][0].x0 > self.pieces[i][1].x0 - x);
        (
            self.pieces[i][side].eval_width(self.width, x),
            other.pieces[i][side].eval_width(other.width, x),
        )
    }

    /// Value at `x`: zero outside `[breaks[0], breaks[n])`; NaN in, NaN out.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.eval_real(x)
    }

    /// [`Self::eval`] in any [`Real`]: the piece is located by the real part, so a dual
    /// number carries the derivative of the piece its value lies in (at a breakpoint, the
    /// right-hand piece), and each piece is evaluated about its nearer end.
    #[inline]
    pub fn eval_real<T: Real>(&self, x: T) -> T {
        let xr = x.re();
        if xr.is_nan() {
            return T::from(f64::NAN);
        }
        let n = self.pieces.len();
        if n == 0 || xr < self.breaks[0] || xr >= self.breaks[n] {
            return T::zero();
        }
        let mut i = 0;
        while xr >= self.breaks[i + 1] {
            i += 1;
        }
        let [left, right] = &self.pieces[i];
        if xr - left.x0 <= right.x0 - xr {
            left.eval_real(x)
        } else {
            right.eval_real(x)
        }
    }
}
