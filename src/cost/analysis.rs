//! Work-precision of the analysis: the growth rate and the onset stress against the k-sample
//! count and the method that evaluates `ω²(k)`.
//!
//! A map maximises the growth rate over a finite k-sample set ([`k_samples`]); the error is
//! how far that sampled maximum (or onset) lies from the exact one. Grids of resolution
//! `N = 2, 4, 8, …` are nested, so the sampled maximum can only approach the exact one: the
//! error never rises with `N`. The methods differ in what one sample costs:
//!
//! - **closed form**: `D(k) = (1 + 2s) M₁ − s M₂` from the lattice sums
//!   ([`LatticeDispersion::modal`]), eigenvalues in closed form ([`eigenvalues_small`]);
//! - **closed form, faer self-adjoint**: the same `D(k)`, faer's self-adjoint solve;
//! - **linearised, faer general**: `D(k)` assembled from the dual-number Jacobian of the
//!   solver's pair forces ([`LinearisedDispersion`]), faer's general complex solve (the
//!   construction, one Jacobian per stress, is part of the cost);
//! - **scipy eigvalsh** (feature `scipy`): the closed-form `D(k)` solved by
//!   `scipy.linalg.eigvalsh` through the embedded interpreter.
//!
//! References: the onset is [`critical_stress`] (exact pieces, minimum refined by golden
//! section to a k-bracket of 1e-12); the growth rate's maximum over the continuous zone is
//! the best sample of a 1024-grid refined by pattern search to a k-step of 1e-11 (the
//! maximum is smooth there, so γ is exact to round-off).

use super::{Curve, WorkPoint, WorkPrecision, timed};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::stability::dispersion::{LatticeDispersion, StabilityError};
use crate::stability::eigen::{eigenvalues_faer, eigenvalues_small, growth_rate};
use crate::stability::ksamples::k_samples;
use crate::stability::linearised::{LinearisedDispersion, SchemeChoice};
use crate::stability::onset::critical_stress;

/// How `ω²(k)` is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Closed-form `D(k)`, closed-form eigenvalues.
    ClosedForm,
    /// Closed-form `D(k)`, faer's self-adjoint eigen-solve.
    FaerSelfAdjoint,
    /// Dual-number linearisation of the pair forces, faer's general eigen-solve.
    Linearised,
    /// Closed-form `D(k)`, `scipy.linalg.eigvalsh`.
    #[cfg(feature = "scipy")]
    Scipy,
}

impl Method {
    /// Every method this build has.
    pub const ALL: &[Method] = &[
        Method::ClosedForm,
        Method::FaerSelfAdjoint,
        Method::Linearised,
        #[cfg(feature = "scipy")]
        Method::Scipy,
    ];

    /// Legend label.
    pub fn label(self) -> &'static str {
        match self {
            Method::ClosedForm => "closed form",
            Method::FaerSelfAdjoint => "closed form, faer self-adjoint",
            Method::Linearised => "linearised, faer general",
            #[cfg(feature = "scipy")]
            Method::Scipy => "closed form, scipy eigvalsh",
        }
    }
}

/// The smallest `ω²` at each sample of one lattice, spacing and stress, by one method.
struct Evaluator {
    method: Method,
    closed: LatticeDispersion,
    linearised: Option<LinearisedDispersion>,
    stress: f64,
}

impl Evaluator {
    fn new(
        method: Method,
        kernel: &Kernel,
        lattice: &Lattice,
        spacing: f64,
        stress: f64,
    ) -> Result<Self, StabilityError> {
        let linearised = match method {
            Method::Linearised => Some(LinearisedDispersion::continuum(
                kernel,
                lattice,
                spacing,
                stress,
                SchemeChoice::default(),
            )?),
            _ => None,
        };
        Ok(Evaluator {
            method,
            closed: LatticeDispersion::new(kernel, lattice, spacing)?,
            linearised,
            stress,
        })
    }

    /// `min Re ω²(k)`.
    fn omega2_min(&self, k: &Vec3) -> Result<f64, StabilityError> {
        let dim = self.closed.dim();
        let d = || self.closed.modal(k).at_stress(self.stress);
        Ok(match self.method {
            Method::ClosedForm => eigenvalues_small(&d(), dim)[0],
            Method::FaerSelfAdjoint => eigenvalues_faer(&d(), dim)?[0],
            Method::Linearised => {
                let lin = self.linearised.as_ref().expect("built for this method");
                lin.omega2(k)?[0].re
            }
            #[cfg(feature = "scipy")]
            Method::Scipy => {
                let a = d();
                let m = faer::Mat::<f64>::from_fn(dim, dim, |i, j| a[i][j]);
                crate::oracle::eigvalsh(&m).map_err(|_| StabilityError::NoConvergence)?[0]
            }
        })
    }
}

/// The problem sizes of a study.
fn resolutions(quick: bool, finest: usize) -> Vec<usize> {
    let top = if quick { finest.min(64) } else { finest };
    std::iter::successors(Some(2usize), |n| Some(n * 2))
        .take_while(|&n| n <= top)
        .collect()
}

/// Repetitions of each timing (the median is kept).
fn repeats(quick: bool) -> usize {
    if quick { 1 } else { 5 }
}

/// The chain's tension onset `inf_k s*(k)` over the samples `k_j = πj/N`, where
/// `ω²(k, s) = ω²(k, 0) + s (ω²(k, 1) − ω²(k, 0))` (exact: `D(k)` is linear in `s` and a
/// chain's `D` is a scalar) vanishes at `s* = ω²(k,0)/(ω²(k,0) − ω²(k,1))` where tension
/// lowers it.
fn sampled_onset(
    method: Method,
    kernel: &Kernel,
    spacing: f64,
    n: usize,
) -> Result<f64, StabilityError> {
    let chain = Lattice::new(LatticeName::Chain);
    let at0 = Evaluator::new(method, kernel, &chain, spacing, 0.0)?;
    let at1 = Evaluator::new(method, kernel, &chain, spacing, 1.0)?;
    let mut best = f64::INFINITY;
    for k in k_samples(&chain, n) {
        let (w0, w1) = (at0.omega2_min(&k)?, at1.omega2_min(&k)?);
        if w1 < w0 {
            best = best.min(w0 / (w0 - w1));
        }
    }
    Ok(best)
}

/// The sampled maximum growth rate over `k_samples(lattice, n)`.
fn sampled_growth(ev: &Evaluator, lattice: &Lattice, n: usize) -> Result<f64, StabilityError> {
    let mut best = 0.0f64;
    for k in k_samples(lattice, n) {
        best = best.max(growth_rate(ev.omega2_min(&k)?));
    }
    Ok(best)
}

/// The exact maximum growth rate over the square lattice's zone `[0, π]²`: the best sample
/// of an `n`-grid, then pattern search (±δ along the axes and diagonals, δ halved when no
/// move improves) down to `δ = 1e-11`.
fn square_growth_reference(ev: &Evaluator, n: usize) -> Result<([f64; 2], f64), StabilityError> {
    let pi = std::f64::consts::PI;
    let gamma = |k: [f64; 2]| -> Result<f64, StabilityError> {
        let k = [k[0].clamp(0.0, pi), k[1].clamp(0.0, pi)];
        Ok(growth_rate(ev.omega2_min(&[k[0], k[1], 0.0])?))
    };
    let square = Lattice::new(LatticeName::Square);
    let mut best = ([0.0, 0.0], 0.0);
    for k in k_samples(&square, n) {
        let g = gamma([k[0], k[1]])?;
        if g > best.1 {
            best = ([k[0], k[1]], g);
        }
    }
    let mut delta = pi / n as f64;
    let moves = [
        [1.0, 0.0],
        [-1.0, 0.0],
        [0.0, 1.0],
        [0.0, -1.0],
        [1.0, 1.0],
        [1.0, -1.0],
        [-1.0, 1.0],
        [-1.0, -1.0],
    ];
    while delta > 1e-11 {
        let mut moved = false;
        for m in moves {
            let k = [
                (best.0[0] + delta * m[0]).clamp(0.0, pi),
                (best.0[1] + delta * m[1]).clamp(0.0, pi),
            ];
            let g = gamma(k)?;
            if g > best.1 {
                best = (k, g);
                moved = true;
            }
        }
        if !moved {
            delta *= 0.5;
        }
    }
    Ok(best)
}

/// The onset case: cubic spline, chain, q = 0.6, whose tension onset `s_t = 0.15/31` is the
/// long-wavelength limit k → 0, which no sample reaches: the sampled onset converges as
/// `(π/N)²`.
pub const ONSET_CASE: (KernelName, f64) = (KernelName::CubicSpline, 0.6);

/// The growth case: quintic spline, square lattice, q = 0.7 under compression s = −0.1, whose
/// fastest mode lies inside the zone, off every dyadic grid.
pub const GROWTH_CASE: (KernelName, f64, f64) = (KernelName::QuinticSpline, 0.7, -0.1);

/// One curve per method: the relative error of `estimate(method, n)` against `exact` and its
/// median time over `repeat` runs, at each knob value `n`.
fn method_curves(
    knobs: Vec<usize>,
    repeat: usize,
    exact: f64,
    estimate: impl Fn(Method, usize) -> Result<f64, StabilityError>,
) -> Result<Vec<Curve>, StabilityError> {
    Method::ALL
        .iter()
        .map(|&method| {
            let points = knobs
                .iter()
                .map(|&n| {
                    let (seconds, value) = timed(repeat, || estimate(method, n));
                    Ok(WorkPoint {
                        knob: n as f64,
                        seconds,
                        error: ((value? - exact) / exact).abs(),
                    })
                })
                .collect::<Result<_, StabilityError>>()?;
            Ok(Curve {
                method: method.label().into(),
                points,
            })
        })
        .collect()
}

/// Error of the chain's sampled tension onset against the exact one, per method, against
/// the k-sample count N = 2 … 1024 (`quick`: … 64).
pub fn onset_study(quick: bool) -> Result<WorkPrecision, StabilityError> {
    let (name, spacing) = ONSET_CASE;
    let kernel = Kernel::new(name, 1).expect("every kernel exists in 1D");
    let exact = critical_stress(&kernel, spacing)?
        .tension
        .expect("the onset case is unstable in tension");
    let curves = method_curves(
        resolutions(quick, 1024),
        repeats(quick),
        exact,
        |method, n| sampled_onset(method, &kernel, spacing, n),
    )?;
    Ok(WorkPrecision {
        name: "cost_onset".into(),
        title: format!("Onset stress on the chain ({name}, q = {spacing}): error against cost"),
        knob: "k samples N".into(),
        error: "relative error of the onset stress".into(),
        reference: format!(
            "exact onset s_t = {exact:.15} (critical_stress: exact pieces, golden section to a k-bracket of 1e-12)"
        ),
        curves,
        // The exact onset is good to ~1e-12 relative; nested grids never raise the error.
        floor: 1e-11,
        slack: 0.0,
        order: Some(2.0),
    })
}

/// Error of the square lattice's sampled maximum growth rate against the exact maximum, per
/// method, against the k-sample resolution N = 2 … 256 (`quick`: … 64).
pub fn growth_study(quick: bool) -> Result<WorkPrecision, StabilityError> {
    let (name, spacing, stress) = GROWTH_CASE;
    growth_case(name, spacing, stress, quick)
}

/// [`growth_study`] for any kernel, spacing and stress on the square lattice.
pub fn growth_case(
    name: KernelName,
    spacing: f64,
    stress: f64,
    quick: bool,
) -> Result<WorkPrecision, StabilityError> {
    let square = Lattice::new(LatticeName::Square);
    let kernel = Kernel::new(name, 2).expect("every kernel exists in 2D");
    let reference = Evaluator::new(Method::ClosedForm, &kernel, &square, spacing, stress)?;
    let (k_max, exact) = square_growth_reference(&reference, 1024)?;
    let curves = method_curves(
        resolutions(quick, 256),
        repeats(quick),
        exact,
        |method, n| {
            Evaluator::new(method, &kernel, &square, spacing, stress)
                .and_then(|ev| sampled_growth(&ev, &square, n))
        },
    )?;
    Ok(WorkPrecision {
        name: "cost_growth".into(),
        title: format!(
            "Maximum growth rate, square lattice ({name}, q = {spacing}, s = {stress}): error against cost"
        ),
        knob: "k-sample resolution N (per axis)".into(),
        error: "relative error of the maximum growth rate".into(),
        reference: format!(
            "exact maximum γ = {exact:.15} c/h at k = ({:.6}, {:.6})/Δx (1024-grid refined by pattern search to δk = 1e-11)",
            k_max[0], k_max[1]
        ),
        curves,
        // The refined maximum is exact to round-off; nested grids never raise the error.
        floor: 1e-11,
        slack: 0.0,
        order: None,
    })
}
