//! The amplification of one step of any integrator ([`crate::integrator`]) for one Bloch mode,
//! and the largest stable step.
//!
//! # The linear system
//!
//! A Bloch mode `u_j = U e^{i k·R_j}` obeys `Ü = −D U − C U̇` (`D = D(k)` the dynamical matrix
//! of `stability::dispersion`, units c²/h²; `C` a damping matrix, units c/h, as a linearised
//! artificial viscosity gives; `C = 0` without one). In first-order form `Y = (U, V)`,
//! `Ẏ = [[0, I], [−D, −C]] Y`. Every integrator's step is linear in `Y` for a linear system, so
//! its `2d × 2d` amplification matrix `G(Δt)` (`Y' = G Y`) is the step applied to the basis
//! vectors: column `j` of `G` is the step from `e_j`. The step is the one definition of
//! [`crate::integrator::step`]; nothing here restates an integrator.
//!
//! # Stability
//!
//! The growth per step is the largest `|λ|` of `G` (faer's general eigen-solve); a step is
//! counted stable when it is at most `1 + `[`STABILITY_TOLERANCE`]. Undamped (`C = 0`) and `D`
//! symmetric, `G` splits into one `2 × 2` block per eigenvalue `ω²` of `D`, which depends on Δt
//! only through `θ = ωΔt`: each integrator has one critical `θ_c` and the mode's limit is
//! `Δt = θ_c/ω`. [`bisected_omega_dt`] finds `θ_c` by bisection on the `2 × 2` map for every
//! integrator; [`closed_form_omega_dt`] holds the closed forms derived from the scalar maps
//! (tests/it/integrators.rs checks the bisection against them), and [`critical_omega_dt`] takes
//! the closed form where there is one:
//! - symplectic Euler, kick-drift-kick and drift-kick-drift: `det G = 1`, `tr G = 2 − θ²`, so
//!   `|λ| = 1` while `|tr G| ≤ 2`: `θ_c = 2`;
//! - rk2 (the midpoint rule): `G = (1 − θ²/2) I + Δt A`, `|λ|² = 1 + θ⁴/4 > 1` for every
//!   `θ > 0`: no stable step (`None`);
//! - rk4: `|λ|² = 1 − θ⁶/72 + θ⁸/576`, at most 1 while `θ² ≤ 8`: `θ_c = 2√2`;
//! - predictor-corrector and epec by bisection only. (Their scalar maps are drift-kick-drift's,
//!   since the force does not depend on `v`, and rk2's: the bisection gives 2 and none.)
//!
//! Modes with `ω² ≤ 0` grow (or drift linearly, `ω² = 0`) at every step: `None`.

use std::sync::OnceLock;

use faer::Mat;

use super::dispersion::StabilityError;
use crate::integrator::{IntegratorName, State, System, step};
use crate::lattice::Mat3;

/// `|λ| ≤ 1 + 1e-10` counts as stable: a growth below `e^{1e-4}` over 10⁶ steps, and far above
/// the round-off of the eigen-solve (a few ulps of `‖G‖`, ~1e-15).
pub const STABILITY_TOLERANCE: f64 = 1e-10;

/// The smallest `θ = ωΔt` (or `Δt ‖A‖` with damping) tried: an integrator unstable there is
/// "never stable" (rk2's `|λ| − 1 = θ⁴/8` is 1.25e-9 at θ = 0.01, above the tolerance).
pub const THETA_MIN: f64 = 1e-2;

/// The largest `θ` tried.
pub const THETA_MAX: f64 = 1e3;

/// `Ü = −D U − C U̇` on the leading `dim` components.
struct LinearMode<'a> {
    d: &'a Mat3,
    c: Option<&'a Mat3>,
    dim: usize,
}

impl System for LinearMode<'_> {
    type V = [f64; 3];
    type F = ();
    fn acceleration(&mut self, s: &State<[f64; 3], ()>) -> [f64; 3] {
        std::array::from_fn(|i| {
            if i >= self.dim {
                return 0.0;
            }
            let mut a = 0.0;
            for j in 0..self.dim {
                a -= self.d[i][j] * s.x[j];
                if let Some(c) = self.c {
                    a -= c[i][j] * s.v[j];
                }
            }
            a
        })
    }
    fn rates(&mut self, _: &State<[f64; 3], ()>) {}
}

/// The amplification matrix `G(Δt)` of one step of `name` for `Ü = −D U − C U̇` (leading
/// `dim × dim` blocks; `c = None` for no damping), on `Y = (U, V)`.
pub fn amplification_matrix(
    name: IntegratorName,
    d: &Mat3,
    c: Option<&Mat3>,
    dim: usize,
    dt: f64,
) -> Mat<f64> {
    let mut sys = LinearMode { d, c, dim };
    let n = 2 * dim;
    let mut g = Mat::<f64>::zeros(n, n);
    for col in 0..n {
        let mut s = State {
            x: [0.0; 3],
            v: [0.0; 3],
            y: (),
        };
        if col < dim {
            s.x[col] = 1.0;
        } else {
            s.v[col - dim] = 1.0;
        }
        let out = step(name, &mut sys, &s, dt);
        for r in 0..dim {
            g[(r, col)] = out.x[r];
            g[(r + dim, col)] = out.v[r];
        }
    }
    g
}

/// Moduli of `G(Δt)`'s eigenvalues (faer), descending.
pub fn amplification_moduli(
    name: IntegratorName,
    d: &Mat3,
    c: Option<&Mat3>,
    dim: usize,
    dt: f64,
) -> Result<Vec<f64>, StabilityError> {
    let mut moduli: Vec<f64> = amplification_matrix(name, d, c, dim, dt)
        .eigenvalues()?
        .iter()
        .map(|z| z.norm())
        .collect();
    moduli.sort_by(|a, b| b.total_cmp(a));
    Ok(moduli)
}

/// The growth per step (largest `|λ|`) of one undamped scalar mode `ü = −ω² u`, from the
/// `2 × 2` map's trace `T` and determinant `Δ`: `|λ| = √Δ` for a complex pair
/// (`T² < 4Δ`), else `(|T| + √(T² − 4Δ))/2`.
pub fn scalar_growth(name: IntegratorName, omega2: f64, dt: f64) -> f64 {
    let g = amplification_matrix(name, &[[omega2, 0.0, 0.0], [0.0; 3], [0.0; 3]], None, 1, dt);
    let (t, det) = (
        g[(0, 0)] + g[(1, 1)],
        g[(0, 0)] * g[(1, 1)] - g[(0, 1)] * g[(1, 0)],
    );
    let disc = t * t - 4.0 * det;
    if disc < 0.0 {
        det.sqrt()
    } else {
        0.5 * (t.abs() + disc.sqrt())
    }
}

/// The last stable value of `stable` before its first unstable one on
/// `[THETA_MIN, THETA_MAX]`: a geometric scan (factor 1.25) then bisection to a relative width
/// of 1e-15. `None` when unstable at `THETA_MIN`; `THETA_MAX` when never unstable.
fn first_crossing(mut stable: impl FnMut(f64) -> bool) -> Option<f64> {
    if !stable(THETA_MIN) {
        return None;
    }
    let mut lo = THETA_MIN;
    let hi = loop {
        let next = lo * 1.25;
        if next > THETA_MAX {
            return Some(THETA_MAX);
        }
        if !stable(next) {
            break next;
        }
        lo = next;
    };
    let mut hi = hi;
    while hi - lo > 1e-15 * hi {
        let mid = 0.5 * (lo + hi);
        if stable(mid) { lo = mid } else { hi = mid }
    }
    Some(lo)
}

/// The critical `θ_c = ωΔt` of an undamped mode in closed form, where derived (module docs):
/// `Some(Some(θ_c))`, or `Some(None)` for no stable step; `None` for the integrators whose limit
/// only [`bisected_omega_dt`] gives (predictor-corrector, epec).
pub fn closed_form_omega_dt(name: IntegratorName) -> Option<Option<f64>> {
    match name {
        IntegratorName::SymplecticEuler
        | IntegratorName::KickDriftKick
        | IntegratorName::DriftKickDrift => Some(Some(2.0)),
        IntegratorName::Rk2 => Some(None),
        IntegratorName::Rk4 => Some(Some(2.0 * std::f64::consts::SQRT_2)),
        IntegratorName::PredictorCorrector | IntegratorName::Epec => None,
    }
}

/// The critical `θ_c = ωΔt` of `name` for an undamped mode by bisection on [`scalar_growth`]
/// at `ω = 1` to a relative 1e-15 (the crossing itself is resolved to ~1e-11 by the tolerance:
/// `|λ| − 1` grows like `2√(θ − θ_c)` for the symplectic ones and like `2.5 (θ − θ_c)` for
/// rk4), the last stable value. Computed once per integrator.
pub fn bisected_omega_dt(name: IntegratorName) -> Option<f64> {
    static CACHE: [OnceLock<Option<f64>>; IntegratorName::ALL.len()] =
        [const { OnceLock::new() }; IntegratorName::ALL.len()];
    let i = IntegratorName::ALL
        .iter()
        .position(|&n| n == name)
        .expect("ALL lists every integrator");
    *CACHE[i].get_or_init(|| {
        first_crossing(|theta| scalar_growth(name, 1.0, theta) <= 1.0 + STABILITY_TOLERANCE)
    })
}

/// The critical `θ_c = ωΔt` of `name`: the closed form where derived
/// ([`closed_form_omega_dt`]), else the bisection ([`bisected_omega_dt`]); tests/it check
/// that both agree wherever both exist.
pub fn critical_omega_dt(name: IntegratorName) -> Option<f64> {
    closed_form_omega_dt(name).unwrap_or_else(|| bisected_omega_dt(name))
}

/// The stable step limit `Δt = θ_c/ω` of an undamped mode with eigenvalue `ω²` under `name`;
/// `None` when `ω² ≤ 0` (growing or marginal at every step) or the integrator has no stable
/// step.
pub fn stable_dt(name: IntegratorName, omega2: f64) -> Option<f64> {
    if omega2 <= 0.0 {
        return None;
    }
    critical_omega_dt(name).map(|theta| theta / omega2.sqrt())
}

/// The largest stable step of the full (possibly damped) mode `Ü = −D U − C U̇`, by the scan
/// and bisection of [`bisected_omega_dt`] on the spectral radius of `G(Δt)`, in units of the
/// scale `τ = 1/(√‖D‖_F + ‖C‖_F)`. `None` when unstable at the smallest step tried
/// (`THETA_MIN τ`).
pub fn stable_dt_damped(
    name: IntegratorName,
    d: &Mat3,
    c: Option<&Mat3>,
    dim: usize,
) -> Result<Option<f64>, StabilityError> {
    let frob = |m: &Mat3| -> f64 {
        (0..dim)
            .flat_map(|i| (0..dim).map(move |j| m[i][j] * m[i][j]))
            .sum::<f64>()
            .sqrt()
    };
    let scale = frob(d).sqrt() + c.map_or(0.0, frob);
    if scale == 0.0 {
        return Ok(None);
    }
    let mut err = None;
    let theta =
        first_crossing(
            |theta| match amplification_moduli(name, d, c, dim, theta / scale) {
                Ok(m) => m[0] <= 1.0 + STABILITY_TOLERANCE,
                Err(e) => {
                    err = Some(e);
                    false
                }
            },
        );
    match err {
        Some(e) => Err(e),
        None => Ok(theta.map(|t| t / scale)),
    }
}

/// The rates of the first-order (state-space) problem `Ẏ = A Y`, `A = [[0, I], [−D, −C]]`
/// (`2 dim` eigenvalues `λ` of faer's general eigen-solve, units c/h): each mode's
/// `damping_rate = −Re λ` (positive when it decays), sorted ascending (the least damped, or
/// fastest growing, first), and `|Im λ|`, its angular frequency. Undamped, `λ = ±√(−ω²)`: a
/// stable mode has rate 0 and frequency ω, a growing one rates ∓γ.
pub fn state_space_rates(
    d: &Mat3,
    c: Option<&Mat3>,
    dim: usize,
) -> Result<Vec<(f64, f64)>, StabilityError> {
    let n = 2 * dim;
    let a = Mat::<f64>::from_fn(n, n, |i, j| match (i < dim, j < dim) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - dim == i)),
        (false, true) => -d[i - dim][j],
        (false, false) => -c.map_or(0.0, |c| c[i - dim][j - dim]),
    });
    let mut rates: Vec<(f64, f64)> = a
        .eigenvalues()?
        .iter()
        .map(|z| (0.0 - z.re, z.im.abs()))
        .collect();
    rates.sort_by(|x, y| x.0.total_cmp(&y.0));
    Ok(rates)
}
