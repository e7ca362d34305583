//! SPH smoothing kernels as exact piecewise polynomials, with fast f64 evaluation.
//!
//! A kernel is `W(r, h) = σ_d h^{−d} f(r/h)` (docs/conventions.md, "Kernels"), with the shape `f`
//! below and `σ_d` chosen so that `W` integrates to one over `ℝ^d`:
//! `σ_d = 1 / (c_d ∫₀^R f(q) q^{d−1} dq)` with `c₁ = 2`, `c₂ = 2π`, `c₃ = 4π`, computed exactly, so
//! that `σ_d` is a rational (1D) or a rational times `1/π` (2D, 3D).
//!
//! | name | support R | 1D shape f(q) | 2D/3D shape |
//! |---|---|---|---|
//! | cubic-spline (M4) | 2 | ¼[(2−q)₊³ − 4(1−q)₊³] | same |
//! | quartic-spline (M5) | 5/2 | (5/2−q)₊⁴ − 5(3/2−q)₊⁴ + 10(1/2−q)₊⁴ | same |
//! | quintic-spline (M6) | 3 | (3−q)₊⁵ − 6(2−q)₊⁵ + 15(1−q)₊⁵ | same |
//! | wendland-c2 | 2 | (1−q/2)₊³(1 + 3q/2) | (1−q/2)₊⁴(1 + 2q) |
//! | wendland-c4 | 2 | (1−q/2)₊⁵(1 + 5q/2 + 2q²) | (1−q/2)₊⁶(1 + 3q + 35q²/12) |
//! | wendland-c6 | 2 | (1−q/2)₊⁷(1 + 7q/2 + 19q²/4 + 21q³/8) | (1−q/2)₊⁸(1 + 4q + 25q²/4 + 4q³) |
//! | wendland-c8 | 2 | ψ_{5,4}(q/2) / ψ_{5,4}(0) | ψ_{6,4}(q/2) / ψ_{6,4}(0) |
//! | wendland:L,K | 2 | ψ_{L,K}(q/2) / ψ_{L,K}(0) | same |
//! | gaussian | 3 (truncated) | exp(−q²) | same |
//! | a kernel file's name | the file's | the file's pieces | same |
//!
//! The Wendland functions (Wendland 1995, Adv. Comput. Math. 4, 389) are
//! `ψ_{ℓ,0}(r) = (1−r)₊^ℓ` and `ψ_{ℓ,k+1}(r) = ∫_r^1 t ψ_{ℓ,k}(t) dt`, computed here exactly by
//! that recursion ([`wendland_psi`]): `ψ_{ℓ,k}` is `C^{2k}`, a polynomial of degree `ℓ + 2k` on
//! `[0, 1]`, and positive definite on `ℝ^d` when `ℓ ≥ ⌊d/2⌋ + k + 1`. The named kernels
//! wendland-c2, -c4, -c6, -c8 are `k = 1, 2, 3, 4` with that smallest `ℓ`, so they differ
//! between 1D and 2D/3D; `wendland:L,K` is `ψ_{L,K}` in every dimension, positive definite or not
//! (which is what a study of the pairing instability may want), for `L, K ≥ 1` and degree
//! `L + 2K ≤ 15`.
//!
//! A kernel file ([`mod@file`], docs/guide.md "Your own kernels") gives `f` as pieces with exact
//! rational coefficients; it is registered for the process as [`KernelName::File`] and
//! normalised exactly as the polynomial kernels are. Its continuity at each breakpoint and its
//! sign, as every kernel's, are [`Kernel::continuity`] and [`Kernel::sign`] ([`analysis`]).
//!
//! The Gaussian is normalised as the untruncated Gaussian, `σ_d = π^{−d/2}`, so its truncated
//! integral falls short of one by `erfc(3) ≈ 2.2·10⁻⁵` in 1D, `e⁻⁹ ≈ 1.2·10⁻⁴` in 2D and
//! `erfc(3) + 6e⁻⁹/√π ≈ 4.4·10⁻⁴` in 3D. Its derivatives are `P_k(q) exp(−q²)` with polynomial
//! prefactors `P₀ = 1`, `P₁ = −2q`, `P₂ = 4q² − 2`, which this module stores exactly so that sign
//! and root questions (inflection, `W'' > 0`) are answered as for the polynomial kernels.
//!
//! Derivatives are radial, `dW/dr = σ_d h^{−d−1} f'(r/h)`, `d²W/dr² = σ_d h^{−d−2} f''(r/h)`; the
//! vector helpers give `∇W = W'(r) r̂` and `∇∇W = W''(r) r̂r̂ᵀ + (W'(r)/r)(I − r̂r̂ᵀ)`.

use std::fmt;
use std::str::FromStr;

use nalgebra::{SMatrix, SVector};
use num_traits::{One, Zero};

use crate::fastpoly::FastPiecewise;
use crate::poly::{Piecewise, Poly, Rational, RealPoint, int, rat, to_f64};
use crate::real::Real;

pub mod analysis;
pub mod file;

/// The kernel families of docs/conventions.md, by their CLI names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum KernelName {
    /// M4 cubic B-spline, support 2h.
    CubicSpline,
    /// M5 quartic B-spline, support 2.5h.
    QuarticSpline,
    /// M6 quintic B-spline, support 3h.
    QuinticSpline,
    /// Wendland C2, support 2h.
    WendlandC2,
    /// Wendland C4, support 2h.
    WendlandC4,
    /// Wendland C6, support 2h.
    WendlandC6,
    /// Wendland C8, support 2h.
    WendlandC8,
    /// The Wendland function `ψ_{l,k}` (support 2h, `C^{2k}`), `wendland:L,K`.
    Wendland {
        /// `ℓ`, the exponent of `(1 − r)₊^ℓ` the recursion starts from.
        l: u8,
        /// `k`, the number of integrations.
        k: u8,
    },
    /// Gaussian truncated at 3h.
    Gaussian,
    /// The kernel of a kernel file, by its index in the process's registry ([`file::load`]).
    File(u16),
}

/// The largest degree `ℓ + 2k` of `wendland:L,K`: the f64 path evaluates pieces up to this
/// degree ([`crate::fastpoly::MAX_COEFFS`]). `k ≥ 1` and `ℓ ≥ 1` too (`ψ_{ℓ,0}` has a cusp at 0).
pub const WENDLAND_MAX_DEGREE: u8 = crate::fastpoly::MAX_COEFFS as u8 - 1;

/// The name `wendland:L,K` as a `&'static str`: each distinct pair is formatted once and kept
/// for the process (fewer than 64 pairs are valid).
fn wendland_name(l: u8, k: u8) -> &'static str {
    use std::sync::Mutex;
    static NAMES: Mutex<Vec<((u8, u8), &'static str)>> = Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, n)) = names.iter().find(|(lk, _)| *lk == (l, k)) {
        return n;
    }
    let name: &'static str = Box::leak(format!("wendland:{l},{k}").into_boxed_str());
    names.push(((l, k), name));
    name
}

impl KernelName {
    /// Every kernel, in the order of docs/conventions.md.
    pub const ALL: [KernelName; 7] = [
        KernelName::CubicSpline,
        KernelName::QuarticSpline,
        KernelName::QuinticSpline,
        KernelName::WendlandC2,
        KernelName::WendlandC4,
        KernelName::WendlandC6,
        KernelName::Gaussian,
    ];

    /// The definition of a kernel file ([`mod@file`]), none for a built-in kernel.
    pub fn file_definition(self) -> Option<&'static file::KernelDefinition> {
        match self {
            KernelName::File(i) => Some(&file::get(i).definition),
            KernelName::CubicSpline
            | KernelName::QuarticSpline
            | KernelName::QuinticSpline
            | KernelName::WendlandC2
            | KernelName::WendlandC4
            | KernelName::WendlandC6
            | KernelName::WendlandC8
            | KernelName::Wendland { .. }
            | KernelName::Gaussian => None,
        }
    }

    /// The CLI name, e.g. `cubic-spline`.
    pub fn as_str(self) -> &'static str {
        match self {
            KernelName::CubicSpline => "cubic-spline",
            KernelName::QuarticSpline => "quartic-spline",
            KernelName::QuinticSpline => "quintic-spline",
            KernelName::WendlandC2 => "wendland-c2",
            KernelName::WendlandC4 => "wendland-c4",
            KernelName::WendlandC6 => "wendland-c6",
            KernelName::WendlandC8 => "wendland-c8",
            KernelName::Wendland { l, k } => wendland_name(l, k),
            KernelName::Gaussian => "gaussian",
            KernelName::File(i) => file::get(i).name,
        }
    }

    /// Support radius in units of h.
    pub fn support(self) -> Rational {
        match self {
            KernelName::QuarticSpline => rat(5, 2),
            KernelName::QuinticSpline | KernelName::Gaussian => int(3),
            KernelName::CubicSpline
            | KernelName::WendlandC2
            | KernelName::WendlandC4
            | KernelName::WendlandC6
            | KernelName::WendlandC8
            | KernelName::Wendland { .. } => int(2),
            KernelName::File(i) => file::get(i).definition.support.clone(),
        }
    }

    /// Number of continuous derivatives of W as a function of r that the family promises
    /// everywhere (splines, at their knots) or at the support radius (Wendland C2k: 2k); for a
    /// kernel file, the least over its breakpoints and the support (0 where f jumps).
    pub fn smoothness(self) -> usize {
        match self {
            KernelName::CubicSpline | KernelName::WendlandC2 => 2,
            KernelName::QuarticSpline => 3,
            KernelName::QuinticSpline | KernelName::WendlandC4 => 4,
            KernelName::WendlandC6 => 6,
            KernelName::WendlandC8 => 8,
            KernelName::Wendland { k, .. } => 2 * usize::from(k),
            KernelName::Gaussian => 0,
            KernelName::File(i) => {
                let def = &file::get(i).definition;
                let mut ends: Vec<(&Poly, Poly, &Rational)> = def
                    .pieces
                    .windows(2)
                    .map(|w| (&w[0].poly, w[1].poly.clone(), &w[1].from))
                    .collect();
                if let Some(last) = def.pieces.last() {
                    ends.push((&last.poly, Poly::zero(), &def.support));
                }
                ends.iter()
                    .map(|(l, r, b)| match analysis::continuity_at(l, r, b) {
                        analysis::Continuity::Discontinuous => 0,
                        analysis::Continuity::C(m) => m,
                        analysis::Continuity::Smooth => usize::MAX,
                    })
                    .min()
                    .unwrap_or(0)
            }
        }
    }

    /// The shape `f(q)` in the notation of docs/conventions.md, for display (the recursively
    /// computed Wendland kernels as their expanded polynomial on `[0, 2)`).
    pub fn shape_formula(self, dim: usize) -> String {
        let one_d = dim == 1;
        let expanded = || {
            let f = shape(self, dim);
            let text = f.pieces().next().map(|p| p.poly.to_text("q"));
            format!("{} (q<2)", text.unwrap_or_default())
        };
        let pieces = || {
            let f = shape(self, dim);
            let rows: Vec<String> = f
                .pieces()
                .map(|p| format!("{} ({} <= q < {})", p.poly.to_text("q"), p.lo, p.hi))
                .collect();
            rows.join("; ")
        };
        let text = match self {
            KernelName::CubicSpline => "1 - 3/2 q^2 + 3/4 q^3 (q<1); 1/4 (2-q)^3 (q<2)",
            KernelName::QuarticSpline => "(5/2-q)+^4 - 5 (3/2-q)+^4 + 10 (1/2-q)+^4",
            KernelName::QuinticSpline => "(3-q)+^5 - 6 (2-q)+^5 + 15 (1-q)+^5",
            KernelName::WendlandC2 if one_d => "(1-q/2)+^3 (1 + 3q/2)",
            KernelName::WendlandC2 => "(1-q/2)+^4 (1 + 2q)",
            KernelName::WendlandC4 if one_d => "(1-q/2)+^5 (1 + 5q/2 + 2q^2)",
            KernelName::WendlandC4 => "(1-q/2)+^6 (1 + 3q + 35/12 q^2)",
            KernelName::WendlandC6 if one_d => "(1-q/2)+^7 (1 + 7q/2 + 19/4 q^2 + 21/8 q^3)",
            KernelName::WendlandC6 => "(1-q/2)+^8 (1 + 4q + 25/4 q^2 + 4q^3)",
            KernelName::WendlandC8 | KernelName::Wendland { .. } => return expanded(),
            KernelName::Gaussian => "exp(-q^2) (q<3)",
            KernelName::File(_) => return pieces(),
        };
        text.to_string()
    }

    /// Comma-separated list of every name (for error messages), the registered kernel files'
    /// last.
    pub fn valid_names() -> String {
        let named: Vec<&str> = KernelName::ALL.iter().map(|k| k.as_str()).collect();
        let files: Vec<&str> = file::registered().iter().map(|k| k.as_str()).collect();
        let files = if files.is_empty() {
            String::new()
        } else {
            format!(", and the kernel files' {}", files.join(", "))
        };
        format!(
            "{}, wendland-c8, wendland:L,K with integers L >= 1, K >= 1, L + 2K <= \
             {WENDLAND_MAX_DEGREE}{files}",
            named.join(", "),
        )
    }

    /// The built-in kernel called `s` ([`KernelName::ALL`], `wendland-c8`, `wendland:L,K` in
    /// range), if any; kernel files' names are not looked at.
    pub fn builtin(s: &str) -> Option<KernelName> {
        if s == "wendland-c8" {
            return Some(KernelName::WendlandC8);
        }
        if let Some(lk) = s.strip_prefix("wendland:") {
            let (l, k) = lk.split_once(',')?;
            let (l, k) = (l.trim().parse::<u8>(), k.trim().parse::<u8>());
            return match (l, k) {
                (Ok(l), Ok(k))
                    if l >= 1
                        && k >= 1
                        && u32::from(l) + 2 * u32::from(k) <= u32::from(WENDLAND_MAX_DEGREE) =>
                {
                    Some(KernelName::Wendland { l, k })
                }
                _ => None,
            };
        }
        KernelName::ALL.into_iter().find(|k| k.as_str() == s)
    }
}

impl fmt::Display for KernelName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for KernelName {
    type Err = KernelError;
    /// A name of [`KernelName::ALL`], `wendland-c8`, `wendland:L,K`, or of a kernel file
    /// registered in this process ([`file::load`]).
    fn from_str(s: &str) -> Result<Self, KernelError> {
        KernelName::builtin(s)
            .or_else(|| file::find(s))
            .ok_or_else(|| KernelError::UnknownKernel {
                name: s.to_string(),
            })
    }
}

/// Errors of kernel construction.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KernelError {
    /// A name that is not one of [`KernelName::ALL`], `wendland-c8`, `wendland:L,K` in range or
    /// a registered kernel file's.
    #[error("unknown kernel '{name}' (valid: {})", KernelName::valid_names())]
    UnknownKernel { name: String },
    /// A dimension other than 1, 2 or 3.
    #[error("unsupported dimension {dim} (valid: 1, 2, 3)")]
    BadDimension { dim: usize },
}

/// The normalisation `σ_d = rational · π^{−half_pi_power/2}`: exact for the polynomial kernels
/// (`half_pi_power` 0 in 1D, 2 in 2D/3D) and for the Gaussian (`π^{−d/2}`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Normalisation {
    /// The rational factor.
    pub rational: Rational,
    /// Twice the power of `1/π`.
    pub half_pi_power: u32,
}

impl Normalisation {
    /// The value in f64 (the rational and the power of π each rounded once).
    pub fn to_f64(&self) -> f64 {
        to_f64(&self.rational) * std::f64::consts::PI.powf(-f64::from(self.half_pi_power) / 2.0)
    }

    /// LaTeX form, e.g. `\frac{10}{7\pi}`.
    pub fn to_latex(&self) -> String {
        let pi = match self.half_pi_power {
            0 => String::new(),
            1 => "\\sqrt{\\pi}".to_string(),
            2 => "\\pi".to_string(),
            p => format!("\\pi^{{{p}/2}}"),
        };
        let (n, d) = (self.rational.numer(), self.rational.denom());
        if pi.is_empty() && d.is_one() {
            n.to_string()
        } else {
            let den = if d.is_one() { pi } else { format!("{d}{pi}") };
            format!("\\frac{{{n}}}{{{den}}}")
        }
    }
}

impl fmt::Display for Normalisation {
    /// Plain form: `2/3`, `10/(7π)`, `1/π`, `1/√π`, `1/π^(3/2)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let pi = match self.half_pi_power {
            0 => return write!(f, "{}", self.rational),
            1 => "√π".to_string(),
            2 => "π".to_string(),
            p if p % 2 == 0 => format!("π^{}", p / 2),
            p => format!("π^({p}/2)"),
        };
        let (n, d) = (self.rational.numer(), self.rational.denom());
        if d.is_one() {
            write!(f, "{n}/{pi}")
        } else {
            write!(f, "{n}/({d}{pi})")
        }
    }
}

/// A kernel family in a given dimension, with its exact shape and fast evaluation.
#[derive(Clone, Debug)]
pub struct Kernel {
    name: KernelName,
    dim: usize,
    norm: Normalisation,
    norm_f64: f64,
    support: f64,
    /// `f, f', f''` exactly; for the Gaussian the polynomial prefactors of `exp(−q²)`.
    exact: [Piecewise; 3],
    /// `σ f, σ f', σ f''` (or `σ P_k`) for f64 evaluation.
    fast: [FastPiecewise; 3],
}

/// A kernel at a fixed smoothing length ([`Kernel::at`]).
#[derive(Clone, Copy, Debug)]
pub struct KernelAt<'a> {
    kernel: &'a Kernel,
    inv_h: f64,
    w_scale: f64,
    dw_scale: f64,
}

impl KernelAt<'_> {
    /// `d²W/dr²(0, h)`: the limit of `W'(r)/r` as `r → 0` (every kernel here has `W'(0) = 0`),
    /// the pair factor of two coincident particles, for which `W'(r)/r` would be 0/0.
    pub fn d2w_origin(&self) -> f64 {
        self.kernel.d2w(0.0) * self.dw_scale * self.inv_h
    }

    /// `W(r, h)` and `dW/dr (r, h)`, the piece located once.
    #[inline(always)]
    pub fn w_dw(&self, r: f64) -> (f64, f64) {
        let q = r * self.inv_h;
        let k = self.kernel;
        let (w, dw) = k.fast[0].eval_with(&k.fast[1], q);
        let e = k.envelope(q);
        (w * e * self.w_scale, dw * e * self.dw_scale)
    }
}

/// Radial values `W, W', W''` at one separation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialValues {
    /// `W(r, h)`.
    pub w: f64,
    /// `dW/dr`.
    pub dw: f64,
    /// `d²W/dr²`.
    pub d2w: f64,
}

impl Kernel {
    /// The kernel `name` in dimension `dim` (1, 2 or 3).
    pub fn new(name: KernelName, dim: usize) -> Result<Kernel, KernelError> {
        if !(1..=3).contains(&dim) {
            return Err(KernelError::BadDimension { dim });
        }
        let shape = shape(name, dim);
        let d1 = shape.derivative();
        let d2 = d1.derivative();
        let norm = match name {
            KernelName::Gaussian => Normalisation {
                rational: Rational::one(),
                half_pi_power: dim as u32,
            },
            _ => {
                // ∫ f q^{d−1} dq times c_d / π^{[d>1]}: 2, 2, 4.
                let measure = Poly::new(
                    std::iter::repeat_n(Rational::zero(), dim - 1)
                        .chain([Rational::one()])
                        .collect(),
                );
                let c = int(if dim == 3 { 4 } else { 2 });
                Normalisation {
                    rational: (c * shape.integrate_with_weight(&measure)).recip(),
                    half_pi_power: if dim == 1 { 0 } else { 2 },
                }
            }
        };
        let exact = match name {
            KernelName::Gaussian => {
                let on = |p: Poly| Piecewise::on_interval(p, Rational::zero(), int(3));
                [
                    on(Poly::constant(Rational::one())),
                    on(Poly::from_ratios(&[(0, 1), (-2, 1)])),
                    on(Poly::from_ratios(&[(-2, 1), (0, 1), (4, 1)])),
                ]
            }
            _ => [shape, d1, d2],
        };
        let norm_f64 = norm.to_f64();
        let fast = [0, 1, 2].map(|k| FastPiecewise::new(&exact[k], norm_f64));
        Ok(Kernel {
            name,
            dim,
            support: to_f64(&name.support()),
            norm,
            norm_f64,
            exact,
            fast,
        })
    }

    /// The family.
    pub fn name(&self) -> KernelName {
        self.name
    }

    /// The dimension (1, 2 or 3).
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Support radius in units of h.
    pub fn support(&self) -> f64 {
        self.support
    }

    /// The exact normalisation `σ_d`.
    pub fn normalisation(&self) -> &Normalisation {
        &self.norm
    }

    /// `σ_d` in f64.
    pub fn normalisation_f64(&self) -> f64 {
        self.norm_f64
    }

    /// True for the Gaussian, whose exact pieces are prefactors of `exp(−q²)`.
    pub fn is_gaussian(&self) -> bool {
        self.name == KernelName::Gaussian
    }

    /// The exact k-th derivative (k = 0, 1, 2) of the shape `f` (without `σ_d`); for the
    /// Gaussian, the polynomial prefactor `P_k` of `exp(−q²)`.
    pub fn exact(&self, k: usize) -> &Piecewise {
        &self.exact[k]
    }

    #[inline]
    fn envelope(&self, q: f64) -> f64 {
        if self.is_gaussian() {
            (-q * q).exp()
        } else {
            1.0
        }
    }

    /// `W(q)` with h = 1.
    #[inline]
    pub fn w(&self, q: f64) -> f64 {
        self.fast[0].eval(q) * self.envelope(q)
    }

    /// `dW/dq` with h = 1.
    #[inline]
    pub fn dw(&self, q: f64) -> f64 {
        self.fast[1].eval(q) * self.envelope(q)
    }

    /// `d²W/dq²` with h = 1.
    #[inline]
    pub fn d2w(&self, q: f64) -> f64 {
        self.fast[2].eval(q) * self.envelope(q)
    }

    /// `W, dW/dr, d²W/dr²` at separation `r ≥ 0` for smoothing length `h > 0`.
    #[inline]
    pub fn radial(&self, r: f64, h: f64) -> RadialValues {
        let q = r / h;
        let e = self.envelope(q);
        let hd = h.powi(self.dim as i32);
        RadialValues {
            w: self.fast[0].eval(q) * e / hd,
            dw: self.fast[1].eval(q) * e / (hd * h),
            d2w: self.fast[2].eval(q) * e / (hd * h * h),
        }
    }

    /// `W(r, h)` alone (one evaluation; [`Self::radial`] gives all three).
    #[inline]
    pub fn w_at(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        self.fast[0].eval(q) * self.envelope(q) / h.powi(self.dim as i32)
    }

    /// The kernel at a fixed smoothing length, for the solver's pair loops: `W` and `W'`
    /// together, with the powers of h precomputed.
    pub fn at(&self, h: f64) -> KernelAt<'_> {
        let hd = h.powi(self.dim as i32);
        KernelAt {
            kernel: self,
            inv_h: 1.0 / h,
            w_scale: 1.0 / hd,
            dw_scale: 1.0 / (hd * h),
        }
    }

    /// `W(r, h)` and `dW/dr (r, h)` in any [`Real`] (a dual `r` carries their derivatives
    /// along `r`'s): the same pieces and operations as the f64 path.
    #[inline]
    pub fn w_dw_real<T: Real>(&self, r: T, h: f64) -> (T, T) {
        let hd = h.powi(self.dim as i32);
        let q = r * (1.0 / h);
        let (mut w, mut dw) = (self.fast[0].eval_real(q), self.fast[1].eval_real(q));
        if self.is_gaussian() {
            let e = (-q * q).exp();
            w *= e;
            dw *= e;
        }
        (w * (1.0 / hd), dw * (1.0 / (hd * h)))
    }

    /// `W(r, h)`, `∂W/∂r` and `∂W/∂h` with both `r` and `h` in any [`Real`]: with
    /// `W = h^{−d} f(q)`, `q = r/h`, `∂W/∂r = h^{−d−1} f'(q)` and
    /// `∂W/∂h = −h^{−d−1} (d f(q) + q f'(q))` (units h^{−d}, h^{−d−1}, h^{−d−1}). The
    /// variable smoothing length of grad-h SPH ([`crate::scheme::grad_h`]) differentiates
    /// through `h` as well as `r`.
    #[inline]
    pub fn w_dw_dh<T: Real>(&self, r: T, h: T) -> (T, T, T) {
        let q = r / h;
        let (f, df) = self.w_dw_real(q, 1.0);
        let inv = h.recip();
        let hd = inv.powi(self.dim as i32);
        let w = f * hd;
        let dw = df * hd * inv;
        let dh = -(f * self.dim as f64 + q * df) * hd * inv;
        (w, dw, dh)
    }

    /// `dW/dr (r, h)` alone.
    #[inline]
    pub fn dw_at(&self, r: f64, h: f64) -> f64 {
        let q = r / h;
        self.fast[1].eval(q) * self.envelope(q) / (h.powi(self.dim as i32) * h)
    }

    /// `∇W(r)` for the separation vector `r = x_i − x_j`: `W'(|r|) r/|r|` (zero at `r = 0`).
    pub fn gradient<const D: usize>(&self, r: &SVector<f64, D>, h: f64) -> SVector<f64, D> {
        debug_assert_eq!(D, self.dim, "vector dimension differs from the kernel's");
        let d = r.norm();
        if d == 0.0 {
            return SVector::zeros();
        }
        r * (self.radial(d, h).dw / d)
    }

    /// The Hessian `∇∇W(r) = W'' r̂r̂ᵀ + (W'/|r|)(I − r̂r̂ᵀ)`; at `r = 0` its limit `W''(0) I`.
    pub fn hessian<const D: usize>(&self, r: &SVector<f64, D>, h: f64) -> SMatrix<f64, D, D> {
        debug_assert_eq!(D, self.dim, "vector dimension differs from the kernel's");
        let d = r.norm();
        let v = self.radial(d, h);
        if d == 0.0 {
            return SMatrix::identity() * v.d2w;
        }
        let n = r / d;
        let nn = n * n.transpose();
        nn * v.d2w + (SMatrix::identity() - nn) * (v.dw / d)
    }

    /// `W(0)` with h = 1 (the self contribution to a summation density).
    pub fn w0(&self) -> f64 {
        self.w(0.0)
    }

    /// The q in `[0, R]` where `|W'|` is largest: the inflection point of W, exact when rational
    /// (cubic spline: 2/3). Candidates are the zeros of `W''` and the breakpoints.
    pub fn q_max_gradient(&self) -> RealPoint {
        let mut candidates: Vec<RealPoint> = self.exact[2].roots();
        candidates.extend(self.exact[1].breaks().iter().cloned().map(RealPoint::exact));
        let slope = |p: &RealPoint| self.dw(p.value()).abs();
        candidates
            .into_iter()
            .max_by(|a, b| slope(a).total_cmp(&slope(b)))
            .expect("a kernel has breakpoints")
    }

    /// The open q-intervals where `W'' > 0` (the paper's tension-unstable spacings).
    pub fn positive_curvature(&self) -> Vec<(RealPoint, RealPoint)> {
        self.exact[2].positive_intervals()
    }
}

/// The unnormalised shape `f(q)` of a family in a dimension, as an exact piecewise polynomial on
/// `[0, R)`.
fn shape(name: KernelName, dim: usize) -> Piecewise {
    let zero = Rational::zero;
    let tp = |a: Rational, n: u32, c: i64| Piecewise::truncated_power(a, n, zero()).scale(&int(c));
    let wendland = |k: u32, p: &[(i64, i64)]| {
        let base = Poly::from_ratios(&[(1, 1), (-1, 2)]).pow(k);
        Piecewise::on_interval(&base * &Poly::from_ratios(p), zero(), int(2))
    };
    let one_d = dim == 1;
    match name {
        KernelName::CubicSpline => tp(int(2), 3, 1).add(&tp(int(1), 3, -4)).scale(&rat(1, 4)),
        KernelName::QuarticSpline => {
            tp(rat(5, 2), 4, 1)
                .add(&tp(rat(3, 2), 4, -5))
                .add(&tp(rat(1, 2), 4, 10))
        }
        KernelName::QuinticSpline => {
            tp(int(3), 5, 1)
                .add(&tp(int(2), 5, -6))
                .add(&tp(int(1), 5, 15))
        }
        KernelName::WendlandC2 if one_d => wendland(3, &[(1, 1), (3, 2)]),
        KernelName::WendlandC2 => wendland(4, &[(1, 1), (2, 1)]),
        KernelName::WendlandC4 if one_d => wendland(5, &[(1, 1), (5, 2), (2, 1)]),
        KernelName::WendlandC4 => wendland(6, &[(1, 1), (3, 1), (35, 12)]),
        KernelName::WendlandC6 if one_d => wendland(7, &[(1, 1), (7, 2), (19, 4), (21, 8)]),
        KernelName::WendlandC6 => wendland(8, &[(1, 1), (4, 1), (25, 4), (4, 1)]),
        KernelName::WendlandC8 => wendland_shape(dim as u32 / 2 + 5, 4),
        KernelName::Wendland { l, k } => wendland_shape(u32::from(l), u32::from(k)),
        KernelName::Gaussian => {
            Piecewise::on_interval(Poly::constant(Rational::one()), zero(), int(3))
        }
        KernelName::File(i) => file::get(i).shape.clone(),
    }
}

/// The Wendland function `ψ_{ℓ,k}` on `[0, 1]` by its recursion `ψ_{ℓ,0}(r) = (1−r)^ℓ`,
/// `ψ_{ℓ,j+1}(r) = ∫_r^1 t ψ_{ℓ,j}(t) dt = F(1) − F(r)` with `F' = t ψ_{ℓ,j}` (Wendland 1995),
/// exactly in rationals.
pub fn wendland_psi(l: u32, k: u32) -> Poly {
    let t = Poly::from_ratios(&[(0, 1), (1, 1)]);
    let mut psi = Poly::from_ratios(&[(1, 1), (-1, 1)]).pow(l);
    for _ in 0..k {
        let big = (&t * &psi).integral();
        psi = &Poly::constant(big.eval(&Rational::one())) - &big;
    }
    psi
}

/// The shape `f(q) = ψ_{ℓ,k}(q/2) / ψ_{ℓ,k}(0)` on `[0, 2)`: support 2 and `f(0) = 1`, as the
/// named Wendland kernels are written.
fn wendland_shape(l: u32, k: u32) -> Piecewise {
    let psi = wendland_psi(l, k);
    let at0 = psi.eval(&Rational::zero());
    let f = psi
        .compose_affine(&rat(1, 2), &Rational::zero())
        .scale(&at0.recip());
    Piecewise::on_interval(f, Rational::zero(), int(2))
}
