//! The chain's dispersion relation in closed form on the q-interval holding a spacing.
//!
//! With `m/ρ0 = 1/Σ_R W(|R|)` on the chain and `W = σ₁ f`, the normalisation cancels:
//!
//! ```text
//! ω²(k) = (1 + 2s) [Σ_{n≥1} A_n(q) sin(n k)]² / F(q)²  −  s Σ_{n≥1} B_n(q) sin²(n k/2) / F(q)
//! F(q) = f(0) + 2 Σ_n f(nq),   A_n(q) = 2 f'(nq),   B_n(q) = 8 f''(nq)
//! ```
//!
//! (c = h = 1, k in units of 1/Δx). On an interval of q on which every `nq` stays inside one
//! piece of the kernel, `F`, `A_n` and `B_n` are exact polynomials in q: the pieces composed with
//! `q ↦ nq`. The interval's ends are the nearest `b/n` (b a kernel breakpoint) around q.

use num_traits::Zero;

use crate::kernel::Kernel;
use crate::poly::{Poly, Rational, int, rational_near, to_f64};

/// The closed-form chain dispersion relation on one q-interval.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainDispersion {
    /// The interval `[lo, hi)` of spacings on which the form holds.
    pub lo: Rational,
    /// Upper end (excluded); `None` past the support, where no neighbour interacts.
    pub hi: Option<Rational>,
    /// `F(q)`.
    pub density: Poly,
    /// `A_n(q)`, n = 1, 2, …
    pub slope: Vec<Poly>,
    /// `B_n(q)`, n = 1, 2, …
    pub curvature: Vec<Poly>,
}

/// Errors of the symbolic form.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SymbolicError {
    /// The Gaussian has no polynomial pieces.
    #[error("the symbolic dispersion needs a polynomial kernel; '{kernel}' is not one")]
    NotPolynomial { kernel: String },
}

/// The closed form for `kernel` (1D) on the interval holding the spacing `q`.
pub fn chain_dispersion(kernel: &Kernel, q: f64) -> Result<ChainDispersion, SymbolicError> {
    if kernel.is_gaussian() {
        return Err(SymbolicError::NotPolynomial {
            kernel: kernel.name().to_string(),
        });
    }
    let q = rational_near(q);
    let f = [kernel.exact(0), kernel.exact(1), kernel.exact(2)];
    let support = f[0].end().clone();
    // The interval: nearest b/n at or below q and strictly above q.
    let (mut lo, mut hi): (Rational, Option<Rational>) = (Rational::zero(), None);
    for b in f[0].breaks().iter().filter(|b| !b.is_zero()) {
        for n in 1..=(to_f64(&(b / &q)).floor() as i64 + 1) {
            let c = b / int(n);
            if c <= q && c > lo {
                lo = c.clone();
            }
            if c > q && hi.as_ref().is_none_or(|h| &c < h) {
                hi = Some(c);
            }
        }
    }
    let piece_at = |d: usize, x: &Rational, n: i64| {
        f[d].pieces()
            .find(|pc| pc.lo <= x && x < pc.hi)
            .map_or_else(Poly::zero, |pc| {
                pc.poly.compose_affine(&int(n), &Rational::zero())
            })
    };
    let mut density = Poly::constant(f[0].eval(&Rational::zero()));
    let (mut slope, mut curvature) = (Vec::new(), Vec::new());
    let mut n = 1i64;
    while int(n) * &q < support {
        let x = int(n) * &q;
        density = &density + &piece_at(0, &x, n).scale(&int(2));
        slope.push(piece_at(1, &x, n).scale(&int(2)));
        curvature.push(piece_at(2, &x, n).scale(&int(8)));
        n += 1;
    }
    Ok(ChainDispersion {
        lo,
        hi,
        density,
        slope,
        curvature,
    })
}

impl ChainDispersion {
    /// `ω²` at spacing `q` (inside the interval), stress `s` and wavenumber `k` (units 1/Δx).
    pub fn omega2(&self, q: f64, s: f64, k: f64) -> f64 {
        let ev = |p: &Poly| {
            p.coeffs()
                .iter()
                .rev()
                .fold(0.0, |acc, c| acc * q + to_f64(c))
        };
        let f = ev(&self.density);
        let g: f64 = self
            .slope
            .iter()
            .enumerate()
            .map(|(i, a)| ev(a) * ((i + 1) as f64 * k).sin())
            .sum();
        let h: f64 = self
            .curvature
            .iter()
            .enumerate()
            .map(|(i, b)| ev(b) * (0.5 * (i + 1) as f64 * k).sin().powi(2))
            .sum();
        (1.0 + 2.0 * s) * g * g / (f * f) - s * h / f
    }

    /// Plain-text form.
    pub fn to_text(&self) -> String {
        let mut out = format!(
            "for {} <= q < {}:\nω²(k) = (1 + 2s) [Σ_n A_n(q) sin(n k)]² / F(q)² - s Σ_n B_n(q) sin²(n k/2) / F(q)\nF(q) = {}\n",
            self.lo,
            self.hi
                .as_ref()
                .map_or("∞".to_string(), ToString::to_string),
            self.density.to_text("q")
        );
        for (i, (a, b)) in self.slope.iter().zip(&self.curvature).enumerate() {
            out += &format!(
                "A_{n}(q) = {}\nB_{n}(q) = {}\n",
                a.to_text("q"),
                b.to_text("q"),
                n = i + 1
            );
        }
        out.trim_end().to_string()
    }

    /// LaTeX form.
    pub fn to_latex(&self) -> String {
        let frac = |x: &Rational| {
            if x.is_integer() {
                x.to_string()
            } else {
                format!("\\tfrac{{{}}}{{{}}}", x.numer(), x.denom())
            }
        };
        let sum = |terms: &[Poly], trig: &dyn Fn(usize) -> String| {
            let parts: Vec<String> = terms
                .iter()
                .enumerate()
                .map(|(i, p)| format!("\\left({}\\right) {}", p.to_latex("q"), trig(i + 1)))
                .collect();
            if parts.is_empty() {
                "0".to_string()
            } else {
                parts.join(" + ")
            }
        };
        let sn = |n: usize| {
            if n == 1 {
                "\\sin k".to_string()
            } else {
                format!("\\sin {n}k")
            }
        };
        let s2 = |n: usize| match (n % 2, n / 2) {
            (0, 1) => "\\sin^2 k".to_string(),
            (0, m) => format!("\\sin^2 {m}k"),
            (_, 0) => "\\sin^2 \\tfrac{k}{2}".to_string(),
            _ => format!("\\sin^2 \\tfrac{{{n}k}}{{2}}"),
        };
        format!(
            "\\omega^2(k) = (1 + 2s) \\frac{{\\left[{}\\right]^2}}{{\\left({}\\right)^2}} - s\\, \\frac{{{}}}{{{}}}, \\qquad {} \\le q < {}",
            sum(&self.slope, &sn),
            self.density.to_latex("q"),
            sum(&self.curvature, &s2),
            self.density.to_latex("q"),
            frac(&self.lo),
            self.hi.as_ref().map_or("\\infty".to_string(), frac)
        )
    }
}
