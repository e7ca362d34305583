//! Exact polynomials and piecewise polynomials with rational coefficients.
//!
//! The design proposed the `polynomen` crate, which is not on the registry used here. The crates
//! that are (`polynomial`, `poly_it`, `polynomen`'s forks) work in floating point and isolate no
//! roots, so this module keeps a small exact implementation on top of `num-rational`'s
//! [`BigRational`]: ring operations, composition with an affine map, derivative and integral,
//! exact evaluation, Sturm-sequence root isolation and text/LaTeX printing. Floating-point
//! evaluation for hot loops lives in [`crate::fastpoly`].
//!
//! Root isolation (Sturm's theorem): for a square-free `p` with Sturm chain
//! `p₀ = p, p₁ = p', p_{k+1} = −rem(p_{k−1}, p_k)`, the number of distinct real roots in
//! `(a, b]` is `V(a) − V(b)`, where `V(x)` counts the sign changes of the chain at `x` (zeros
//! dropped). This also holds when `a` or `b` is itself a root, which the bisection relies on.

use std::fmt::Write as _;
use std::ops::{Add, Mul, Neg, Sub};

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// Exact rational number used for every coefficient and breakpoint.
pub type Rational = BigRational;

/// Width (relative to `max(1, |x|)`) to which isolated irrational roots are refined.
pub const ROOT_WIDTH: f64 = 1e-15;

/// The rational `n/d`. Panics only if `d == 0`, which is a programming error.
pub fn rat(n: i64, d: i64) -> Rational {
    Rational::new(BigInt::from(n), BigInt::from(d))
}

/// The integer `n` as a rational.
pub fn int(n: i64) -> Rational {
    Rational::from_integer(BigInt::from(n))
}

/// Errors of exact polynomial algorithms.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PolyError {
    /// The zero polynomial vanishes everywhere: its roots cannot be isolated.
    #[error("the zero polynomial has no isolated roots")]
    ZeroPolynomial,
    /// An interval was given with its ends in the wrong order.
    #[error("empty interval [{lo}, {hi}]")]
    EmptyInterval { lo: String, hi: String },
}

/// A polynomial `Σ cᵢ xⁱ` with exact rational coefficients, stored in ascending order with no
/// trailing zero coefficient (the zero polynomial has no coefficients).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Poly {
    coeffs: Vec<Rational>,
}

impl Poly {
    /// The polynomial with the given ascending coefficients.
    pub fn new(coeffs: Vec<Rational>) -> Self {
        let mut p = Poly { coeffs };
        p.trim();
        p
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly { coeffs: Vec::new() }
    }

    /// The constant polynomial `c`.
    pub fn constant(c: Rational) -> Self {
        Poly::new(vec![c])
    }

    /// The monomial `x`.
    pub fn x() -> Self {
        Poly::new(vec![Rational::zero(), Rational::one()])
    }

    /// The linear polynomial `a + b x`.
    pub fn linear(a: Rational, b: Rational) -> Self {
        Poly::new(vec![a, b])
    }

    /// Polynomial from ascending `(numerator, denominator)` pairs.
    pub fn from_ratios(c: &[(i64, i64)]) -> Self {
        Poly::new(c.iter().map(|&(n, d)| rat(n, d)).collect())
    }

    fn trim(&mut self) {
        while self.coeffs.last().is_some_and(Zero::is_zero) {
            self.coeffs.pop();
        }
    }

    /// Ascending coefficients (empty for the zero polynomial).
    pub fn coeffs(&self) -> &[Rational] {
        &self.coeffs
    }

    /// Degree, or `None` for the zero polynomial.
    pub fn degree(&self) -> Option<usize> {
        self.coeffs.len().checked_sub(1)
    }

    /// True for the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.coeffs.is_empty()
    }

    fn leading(&self) -> Option<&Rational> {
        self.coeffs.last()
    }

    /// Exact value at `x` by Horner's rule.
    pub fn eval(&self, x: &Rational) -> Rational {
        self.coeffs
            .iter()
            .rev()
            .fold(Rational::zero(), |acc, c| acc * x + c)
    }

    /// `self` multiplied by the constant `c`.
    pub fn scale(&self, c: &Rational) -> Poly {
        Poly::new(self.coeffs.iter().map(|a| a * c).collect())
    }

    /// `self` raised to the power `n`.
    pub fn pow(&self, n: u32) -> Poly {
        (0..n).fold(Poly::constant(Rational::one()), |acc, _| &acc * self)
    }

    /// The derivative `p'`.
    pub fn derivative(&self) -> Poly {
        Poly::new(
            self.coeffs
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, c)| c * int(i as i64))
                .collect(),
        )
    }

    /// The antiderivative that vanishes at 0: `∫₀ˣ p`.
    pub fn integral(&self) -> Poly {
        let mut c = vec![Rational::zero()];
        c.extend(
            self.coeffs
                .iter()
                .enumerate()
                .map(|(i, a)| a / int(i as i64 + 1)),
        );
        Poly::new(c)
    }

    /// `∫ₐᵇ p(x) dx`, exactly.
    pub fn definite_integral(&self, a: &Rational, b: &Rational) -> Rational {
        let big = self.integral();
        big.eval(b) - big.eval(a)
    }

    /// The composition `p(a x + b)`: scales and shifts the argument.
    pub fn compose_affine(&self, a: &Rational, b: &Rational) -> Poly {
        let inner = Poly::linear(b.clone(), a.clone());
        self.coeffs.iter().rev().fold(Poly::zero(), |acc, c| {
            &(&acc * &inner) + &Poly::constant(c.clone())
        })
    }

    /// Taylor coefficients about `x0`: the polynomial `t ↦ p(x0 + t)`.
    pub fn taylor_at(&self, x0: &Rational) -> Poly {
        self.compose_affine(&Rational::one(), x0)
    }

    /// Euclidean division: `self = q·d + r` with `deg r < deg d`. `d` must not be zero.
    pub fn div_rem(&self, d: &Poly) -> (Poly, Poly) {
        let dl = d.leading().expect("division by the zero polynomial");
        let dd = d.coeffs.len() - 1;
        let mut r = self.coeffs.clone();
        let mut q = vec![Rational::zero(); r.len().saturating_sub(dd)];
        while r.len() > dd && !r.is_empty() {
            let k = r.len() - 1 - dd;
            let f = r.last().expect("non-empty") / dl;
            for (i, c) in d.coeffs.iter().enumerate() {
                r[k + i] -= &f * c;
            }
            q[k] = f;
            r.pop();
            while r.last().is_some_and(Zero::is_zero) {
                r.pop();
            }
        }
        (Poly::new(q), Poly::new(r))
    }

    /// Monic greatest common divisor (zero if both are zero).
    pub fn gcd(a: &Poly, b: &Poly) -> Poly {
        let (mut a, mut b) = (a.clone(), b.clone());
        while !b.is_zero() {
            let r = a.div_rem(&b).1;
            a = b;
            b = r;
        }
        a.monic()
    }

    fn monic(&self) -> Poly {
        match self.leading() {
            Some(l) => self.scale(&l.recip()),
            None => Poly::zero(),
        }
    }

    /// The square-free part `p / gcd(p, p')`: same distinct roots, all simple.
    pub fn square_free(&self) -> Poly {
        if self.degree().unwrap_or(0) == 0 {
            return self.clone();
        }
        let g = Poly::gcd(self, &self.derivative());
        self.div_rem(&g).0
    }

    /// The Sturm chain `p, p', −rem(p, p'), …` of `self`.
    pub fn sturm_chain(&self) -> Vec<Poly> {
        let mut chain = vec![self.clone(), self.derivative()];
        while !chain.last().expect("non-empty").is_zero() {
            let n = chain.len();
            let r = chain[n - 2].div_rem(&chain[n - 1]).1;
            chain.push(-&r);
        }
        chain.pop();
        chain
    }

    /// Every distinct real root in the closed interval `[lo, hi]`, in ascending order.
    ///
    /// Rational roots with a denominator below about 3·10⁷ are returned exactly (a root of width
    /// zero); the others as rational isolating intervals of width at most
    /// [`ROOT_WIDTH`]`·max(1, |x|)`.
    pub fn real_roots(&self, lo: &Rational, hi: &Rational) -> Result<Vec<RealPoint>, PolyError> {
        if self.is_zero() {
            return Err(PolyError::ZeroPolynomial);
        }
        if lo > hi {
            return Err(PolyError::EmptyInterval {
                lo: lo.to_string(),
                hi: hi.to_string(),
            });
        }
        let p = self.square_free();
        let chain = p.sturm_chain();
        let mut roots = Vec::new();
        if p.eval(lo).is_zero() {
            roots.push(RealPoint::exact(lo.clone()));
        }
        isolate(&p, &chain, lo.clone(), hi.clone(), &mut roots);
        Ok(roots)
    }

    /// Plain-text form in the variable `var`, highest power first, e.g. `3/4 q^3 - 3/2 q^2 + 1`.
    pub fn to_text(&self, var: &str) -> String {
        self.render(var, |c| c.to_string(), |v, i| format!("{v}^{i}"))
    }

    /// LaTeX form in the variable `var`, e.g. `\frac{3}{4} q^{3} - \frac{3}{2} q^{2} + 1`.
    pub fn to_latex(&self, var: &str) -> String {
        self.render(
            var,
            |c| {
                if c.is_integer() {
                    c.to_string()
                } else {
                    format!("\\frac{{{}}}{{{}}}", c.numer(), c.denom())
                }
            },
            |v, i| format!("{v}^{{{i}}}"),
        )
    }

    fn render(
        &self,
        var: &str,
        coeff: impl Fn(&Rational) -> String,
        power: impl Fn(&str, usize) -> String,
    ) -> String {
        if self.is_zero() {
            return "0".to_string();
        }
        let mut out = String::new();
        for (i, c) in self.coeffs.iter().enumerate().rev() {
            if c.is_zero() {
                continue;
            }
            let sign = if c.is_negative() { "-" } else { "+" };
            if out.is_empty() {
                if c.is_negative() {
                    out.push('-');
                }
            } else {
                let _ = write!(out, " {sign} ");
            }
            let a = c.abs();
            let mono = match i {
                0 => String::new(),
                1 => var.to_string(),
                _ => power(var, i),
            };
            if mono.is_empty() {
                out += &coeff(&a);
            } else if a.is_one() {
                out += &mono;
            } else {
                let _ = write!(out, "{} {mono}", coeff(&a));
            }
        }
        out
    }
}

/// The Sturm chain of a polynomial's square-free part, for counting distinct real roots.
#[derive(Clone, Debug)]
pub struct SturmChain {
    chain: Vec<Poly>,
}

impl SturmChain {
    /// The chain of `p`'s square-free part (`p` must not be zero).
    pub fn new(p: &Poly) -> Result<Self, PolyError> {
        if p.is_zero() {
            return Err(PolyError::ZeroPolynomial);
        }
        Ok(SturmChain {
            chain: p.square_free().sturm_chain(),
        })
    }

    /// Number of distinct real roots in `(lo, hi]` (Sturm's theorem; `lo ≤ hi`).
    pub fn count(&self, lo: &Rational, hi: &Rational) -> usize {
        sign_changes(&self.chain, lo) - sign_changes(&self.chain, hi)
    }
}

/// Sign changes of a Sturm chain at `x`, zeros dropped.
fn sign_changes(chain: &[Poly], x: &Rational) -> usize {
    let signs: Vec<bool> = chain
        .iter()
        .map(|p| p.eval(x))
        .filter(|v| !v.is_zero())
        .map(|v| v.is_positive())
        .collect();
    signs.windows(2).filter(|w| w[0] != w[1]).count()
}

/// Isolates the roots of the square-free `p` in `(lo, hi]`, appending them in ascending order.
fn isolate(p: &Poly, chain: &[Poly], lo: Rational, hi: Rational, out: &mut Vec<RealPoint>) {
    let count = sign_changes(chain, &lo) - sign_changes(chain, &hi);
    match count {
        0 => {}
        1 => out.push(refine(p, chain, lo, hi)),
        _ => {
            let mid = (&lo + &hi) / int(2);
            isolate(p, chain, lo, mid.clone(), out);
            isolate(p, chain, mid, hi, out);
        }
    }
}

/// Refines the single root of `p` in `(lo, hi]` by bisection to [`ROOT_WIDTH`].
fn refine(p: &Poly, chain: &[Poly], mut lo: Rational, mut hi: Rational) -> RealPoint {
    if p.eval(&hi).is_zero() {
        return RealPoint::exact(hi);
    }
    let v_lo = sign_changes(chain, &lo);
    loop {
        let width = (&hi - &lo).to_f64().unwrap_or(f64::INFINITY);
        let scale = hi.abs().to_f64().unwrap_or(f64::INFINITY).max(1.0);
        if width <= ROOT_WIDTH * scale {
            break;
        }
        let mid = (&lo + &hi) / int(2);
        if p.eval(&mid).is_zero() {
            return RealPoint::exact(mid);
        }
        if v_lo - sign_changes(chain, &mid) == 1 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // Two rationals a/b ≠ c/d differ by at least 1/(bd): in an interval this narrow the simplest
    // rational is the root itself whenever the root is rational with a denominator below ~3e7.
    let simplest = simplest_rational_in(&lo, &hi);
    if simplest > lo && p.eval(&simplest).is_zero() {
        return RealPoint::exact(simplest);
    }
    RealPoint { lo, hi }
}

/// The rational with the smallest denominator in the closed interval `[lo, hi]` (Stern–Brocot
/// descent by continued fractions).
pub fn simplest_rational_in(lo: &Rational, hi: &Rational) -> Rational {
    debug_assert!(lo <= hi);
    if lo.is_negative() && hi.is_positive() || lo.is_zero() || hi.is_zero() {
        return Rational::zero();
    }
    if hi.is_negative() {
        return -simplest_rational_in(&-hi, &-lo);
    }
    let fl = lo.floor();
    if fl == *lo {
        return fl;
    }
    if &(&fl + Rational::one()) <= hi {
        return fl + Rational::one();
    }
    // lo and hi share the integer part: recurse on the reciprocals of the fractional parts.
    let inner = simplest_rational_in(&(hi - &fl).recip(), &(lo - &fl).recip());
    fl + inner.recip()
}

/// A real number known exactly (`lo == hi`, a rational) or isolated in a rational interval
/// `[lo, hi]` of width at most [`ROOT_WIDTH`]`·max(1, |x|)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RealPoint {
    /// Lower end of the isolating interval.
    pub lo: Rational,
    /// Upper end of the isolating interval.
    pub hi: Rational,
}

impl RealPoint {
    /// The rational `x`, known exactly.
    pub fn exact(x: Rational) -> Self {
        RealPoint {
            lo: x.clone(),
            hi: x,
        }
    }

    /// The exact value when rational.
    pub fn as_exact(&self) -> Option<&Rational> {
        (self.lo == self.hi).then_some(&self.lo)
    }

    /// Nearest f64 (the midpoint of the isolating interval).
    pub fn value(&self) -> f64 {
        let mid: Rational = (&self.lo + &self.hi) / int(2);
        to_f64(&mid)
    }

    /// A representative rational: the exact value or the isolating interval's midpoint.
    pub fn representative(&self) -> Rational {
        (&self.lo + &self.hi) / int(2)
    }
}

impl std::fmt::Display for RealPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.as_exact() {
            Some(x) => write!(f, "{x}"),
            None => write!(f, "{:.15}", self.value()),
        }
    }
}

/// The simplest rational (smallest denominator) that rounds to the finite f64 `x`: `0.3` gives
/// `3/10`, `2.0/3.0` gives `2/3`. The reals that round to `x` fill the interval between the
/// midpoints to its neighbouring floats (ends included or not by round-half-even, so they are
/// left out here); its simplest rational is the intended value of a decimal or a ratio typed or
/// computed by a user.
pub fn rational_near(x: f64) -> Rational {
    let exact = |v: f64| Rational::from_float(v).expect("finite");
    let x_r = exact(x);
    let (below, above) = (exact(x.next_down()), exact(x.next_up()));
    // Shrink the half-gaps by a hair so that the midpoints themselves (which may round away)
    // are excluded.
    let shrink = rat(1, 1 << 20);
    let lo = &x_r - (&x_r - below) / int(2) * (int(1) - &shrink);
    let hi = &x_r + (above - &x_r) / int(2) * (int(1) - &shrink);
    let r = simplest_rational_in(&lo, &hi);
    if to_f64(&r) == x { r } else { x_r }
}

/// Correctly rounded f64 of a rational (via the numerator and denominator; exact for the
/// rationals used here, whose parts fit in f64 or whose ratio is well scaled).
pub fn to_f64(x: &Rational) -> f64 {
    x.to_f64().unwrap_or(f64::NAN)
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, o: &Poly) -> Poly {
        let n = self.coeffs.len().max(o.coeffs.len());
        let zero = Rational::zero();
        Poly::new(
            (0..n)
                .map(|i| self.coeffs.get(i).unwrap_or(&zero) + o.coeffs.get(i).unwrap_or(&zero))
                .collect(),
        )
    }
}

impl Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        Poly::new(self.coeffs.iter().map(|c| -c).collect())
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, o: &Poly) -> Poly {
        self + &(-o)
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, o: &Poly) -> Poly {
        if self.is_zero() || o.is_zero() {
            return Poly::zero();
        }
        let mut c = vec![Rational::zero(); self.coeffs.len() + o.coeffs.len() - 1];
        for (i, a) in self.coeffs.iter().enumerate() {
            for (j, b) in o.coeffs.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
}

/// A piecewise polynomial: `pieces[i]` holds on `[breaks[i], breaks[i+1])`, and the function is
/// zero outside `[breaks[0], breaks[n])`. Breakpoints are strictly increasing rationals.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Piecewise {
    breaks: Vec<Rational>,
    pieces: Vec<Poly>,
}

/// One piece of a [`Piecewise`]: a polynomial on `[lo, hi)`.
#[derive(Clone, Copy, Debug)]
pub struct Piece<'a> {
    /// Left end (included).
    pub lo: &'a Rational,
    /// Right end (excluded).
    pub hi: &'a Rational,
    /// The polynomial on `[lo, hi)`.
    pub poly: &'a Poly,
}

impl Piecewise {
    /// The polynomial `p` on `[lo, hi)`, zero elsewhere.
    pub fn on_interval(p: Poly, lo: Rational, hi: Rational) -> Self {
        assert!(lo < hi, "a piece needs lo < hi");
        Piecewise {
            breaks: vec![lo, hi],
            pieces: vec![p],
        }
    }

    /// The pieces `pieces[i]` on `[breaks[i], breaks[i+1])`, zero elsewhere. Breakpoints must be
    /// strictly increasing and one more than the pieces.
    pub fn from_pieces(breaks: Vec<Rational>, pieces: Vec<Poly>) -> Self {
        assert_eq!(breaks.len(), pieces.len() + 1, "one more break than pieces");
        assert!(
            breaks.windows(2).all(|w| w[0] < w[1]),
            "breaks must increase"
        );
        Piecewise { breaks, pieces }.simplified()
    }

    /// The truncated power `(a − x)₊ⁿ` restricted to `[from, ∞)`: zero if `a ≤ from`.
    pub fn truncated_power(a: Rational, n: u32, from: Rational) -> Self {
        if a <= from {
            return Piecewise::zero_on(from);
        }
        let p = Poly::linear(a.clone(), -Rational::one()).pow(n);
        Piecewise::on_interval(p, from, a)
    }

    fn zero_on(at: Rational) -> Self {
        Piecewise {
            breaks: vec![at],
            pieces: Vec::new(),
        }
    }

    /// The pieces in ascending order.
    pub fn pieces(&self) -> impl Iterator<Item = Piece<'_>> {
        self.pieces.iter().enumerate().map(|(i, poly)| Piece {
            lo: &self.breaks[i],
            hi: &self.breaks[i + 1],
            poly,
        })
    }

    /// Breakpoints, ascending (the ends of the domain included).
    pub fn breaks(&self) -> &[Rational] {
        &self.breaks
    }

    /// Left end of the domain.
    pub fn start(&self) -> &Rational {
        &self.breaks[0]
    }

    /// Right end of the domain (the support radius of a kernel).
    pub fn end(&self) -> &Rational {
        self.breaks.last().expect("at least one break")
    }

    /// Index of the piece holding `x`, if `x` is in the domain.
    fn piece_index(&self, x: &Rational) -> Option<usize> {
        if x < self.start() || x >= self.end() {
            return None;
        }
        Some(self.breaks.partition_point(|b| b <= x) - 1)
    }

    /// Exact value at `x` (zero outside the domain).
    pub fn eval(&self, x: &Rational) -> Rational {
        self.piece_index(x)
            .map_or_else(Rational::zero, |i| self.pieces[i].eval(x))
    }

    /// Pointwise sum (breakpoints merged; the domain is the union of both).
    pub fn add(&self, o: &Piecewise) -> Piecewise {
        let mut breaks: Vec<Rational> = self.breaks.iter().chain(&o.breaks).cloned().collect();
        breaks.sort();
        breaks.dedup();
        let pieces = breaks
            .windows(2)
            .map(|w| &self.poly_at(&w[0]) + &o.poly_at(&w[0]))
            .collect();
        Piecewise { breaks, pieces }.simplified()
    }

    /// The polynomial in force at `x` (zero outside the domain).
    fn poly_at(&self, x: &Rational) -> Poly {
        self.piece_index(x)
            .map_or_else(Poly::zero, |i| self.pieces[i].clone())
    }

    /// Each piece multiplied by the polynomial `p`.
    pub fn mul_poly(&self, p: &Poly) -> Piecewise {
        self.map(|q| q * p)
    }

    /// Each piece multiplied by the constant `c`.
    pub fn scale(&self, c: &Rational) -> Piecewise {
        self.map(|q| q.scale(c))
    }

    /// Piecewise derivative (point masses at jumps are not represented).
    pub fn derivative(&self) -> Piecewise {
        self.map(Poly::derivative)
    }

    fn map(&self, f: impl Fn(&Poly) -> Poly) -> Piecewise {
        Piecewise {
            breaks: self.breaks.clone(),
            pieces: self.pieces.iter().map(f).collect(),
        }
        .simplified()
    }

    /// `∫ f(x) w(x) dx` over the domain, for a polynomial weight `w` (e.g. the dimension's measure
    /// `2πx` or `4πx²` with the π kept outside).
    pub fn integrate_with_weight(&self, w: &Poly) -> Rational {
        self.pieces()
            .map(|pc| (pc.poly * w).definite_integral(pc.lo, pc.hi))
            .sum()
    }

    /// The jump `f⁽ᵏ⁾(b⁺) − f⁽ᵏ⁾(b⁻)` of the k-th derivative at `b` (zero outside the domain).
    pub fn jump(&self, k: usize, b: &Rational) -> Rational {
        let dk = |i: usize| {
            (0..k)
                .fold(self.pieces[i].clone(), |q, _| q.derivative())
                .eval(b)
        };
        let right = self.piece_index(b).map(dk).unwrap_or_default();
        let left = self.piece_left_of(b).map(dk).unwrap_or_default();
        right - left
    }

    /// Index of the piece `(breaks[i], breaks[i+1]]` holding `x` from the left.
    fn piece_left_of(&self, x: &Rational) -> Option<usize> {
        if x <= self.start() || x > self.end() {
            return None;
        }
        Some(self.breaks.partition_point(|b| b < x) - 1)
    }

    /// Sub-intervals of the domain on which the function is strictly positive, with exact or
    /// isolated ends, adjacent intervals merged.
    pub fn positive_intervals(&self) -> Vec<(RealPoint, RealPoint)> {
        let mut out: Vec<(RealPoint, RealPoint)> = Vec::new();
        for pc in self.pieces() {
            if pc.poly.is_zero() {
                continue;
            }
            let mut cuts = vec![RealPoint::exact(pc.lo.clone())];
            let roots = pc.poly.real_roots(pc.lo, pc.hi).expect("non-zero piece");
            cuts.extend(roots.into_iter().filter(|r| r.lo > *pc.lo && r.hi < *pc.hi));
            cuts.push(RealPoint::exact(pc.hi.clone()));
            for w in cuts.windows(2) {
                let probe = (&w[0].hi + &w[1].lo) / int(2);
                if !pc.poly.eval(&probe).is_positive() {
                    continue;
                }
                match out.last_mut() {
                    Some(last) if last.1 == w[0] => last.1 = w[1].clone(),
                    _ => out.push((w[0].clone(), w[1].clone())),
                }
            }
        }
        out
    }

    /// Every distinct zero in the interior of some piece or at a breakpoint where the function
    /// vanishes from the left or right, ascending; identically zero pieces are skipped.
    pub fn roots(&self) -> Vec<RealPoint> {
        let mut out: Vec<RealPoint> = Vec::new();
        for pc in self.pieces().filter(|pc| !pc.poly.is_zero()) {
            for r in pc.poly.real_roots(pc.lo, pc.hi).expect("non-zero piece") {
                if out.last() != Some(&r) {
                    out.push(r);
                }
            }
        }
        out
    }

    /// Plain-text listing, one piece per line: `[lo, hi): poly`.
    pub fn to_text(&self, var: &str) -> String {
        self.pieces()
            .map(|pc| format!("  [{}, {}): {}", pc.lo, pc.hi, pc.poly.to_text(var)))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// LaTeX `cases` environment, one piece per row, with `0` beyond the domain.
    pub fn to_latex(&self, var: &str) -> String {
        let frac = |x: &Rational| {
            if x.is_integer() {
                x.to_string()
            } else {
                format!("\\tfrac{{{}}}{{{}}}", x.numer(), x.denom())
            }
        };
        let mut rows: Vec<String> = self
            .pieces()
            .map(|pc| {
                format!(
                    "{} & {} \\le {var} < {}",
                    pc.poly.to_latex(var),
                    frac(pc.lo),
                    frac(pc.hi)
                )
            })
            .collect();
        rows.push(format!("0 & {var} \\ge {}", frac(self.end())));
        format!("\\begin{{cases}} {} \\end{{cases}}", rows.join(" \\\\ "))
    }

    /// Merges adjacent equal pieces and drops zero pieces at either end.
    fn simplified(mut self) -> Piecewise {
        while self.pieces.last().is_some_and(Poly::is_zero) {
            self.pieces.pop();
            self.breaks.pop();
        }
        while self.pieces.first().is_some_and(Poly::is_zero) {
            self.pieces.remove(0);
            self.breaks.remove(0);
        }
        let mut i = 1;
        while i < self.pieces.len() {
            if self.pieces[i] == self.pieces[i - 1] {
                self.pieces.remove(i);
                self.breaks.remove(i);
            } else {
                i += 1;
            }
        }
        self
    }
}
