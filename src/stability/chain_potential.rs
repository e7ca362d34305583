//! The onset of clumping in a pair-potential chain, from the linearised dynamical matrix
//! ([`super::linearised`]) alone: the smallest spacing past equilibrium at which the
//! zone-boundary mode (k = π, neighbours moving against each other) has ω² < 0.
//!
//! For nearest-neighbour bonds `D(π) = 4 V''(a)/m`, so the onset is the inflection of the
//! potential, `(13/7)^{1/6}` of the equilibrium spacing for Lennard-Jones; the root is found
//! here without that formula (a scan and bisection of the dual-number `D(π)`), so the two are
//! independent.

use super::dispersion::StabilityError;
use super::linearised::LinearisedDispersion;
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::potential::Potential;

/// `Re D(π)` of the chain at spacing `a`.
pub fn zone_boundary_omega2(p: Potential, a: f64) -> Result<f64, StabilityError> {
    let lin = LinearisedDispersion::potential(p, &Lattice::new(LatticeName::Chain), a)?;
    Ok(lin.matrix(&[std::f64::consts::PI, 0.0, 0.0])[0][0].re)
}

/// The critical spacing (units of the potential's length): the first sign change of `D(π)`
/// from stable to unstable on a scan from the equilibrium spacing in steps of 0.01 up to the
/// cut-off, refined by bisection to adjacent doubles. `None` when the chain has no
/// equilibrium or no such change (gravity: unstable at every spacing).
pub fn critical_spacing(p: Potential) -> Result<Option<f64>, StabilityError> {
    let Some(start) = p.equilibrium() else {
        return Ok(None);
    };
    let mut lo = start;
    if zone_boundary_omega2(p, lo)? < 0.0 {
        return Ok(None);
    }
    while lo + 0.01 < p.cutoff {
        let hi = lo + 0.01;
        if zone_boundary_omega2(p, hi)? < 0.0 {
            let (mut a, mut b) = (lo, hi);
            loop {
                let mid = 0.5 * (a + b);
                if mid <= a || mid >= b {
                    return Ok(Some(0.5 * (a + b)));
                }
                if zone_boundary_omega2(p, mid)? < 0.0 {
                    b = mid;
                } else {
                    a = mid;
                }
            }
        }
        lo = hi;
    }
    Ok(None)
}

/// The onset of a potential chain (JSON keys are a contract of `sphstab onset --potential`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct PotentialOnsetReport {
    /// Potential name.
    pub potential: &'static str,
    /// Lattice name ("chain").
    pub lattice: &'static str,
    /// Cut-off (units of the potential's length).
    pub cutoff: f64,
    /// Equilibrium spacing, if any.
    pub equilibrium_spacing: Option<f64>,
    /// [`critical_spacing`].
    pub critical_spacing: Option<f64>,
    /// Critical over equilibrium spacing.
    pub critical_spacing_ratio: Option<f64>,
    /// The inflection in closed form, if any.
    pub inflection_closed_form: Option<f64>,
    /// The criterion, in words.
    pub criterion: &'static str,
}

/// The onset report of the chain of `p`.
pub fn potential_onset_report(p: Potential) -> Result<PotentialOnsetReport, StabilityError> {
    let critical = critical_spacing(p)?;
    let eq = p.equilibrium();
    Ok(PotentialOnsetReport {
        potential: p.name.as_str(),
        lattice: "chain",
        cutoff: p.cutoff,
        equilibrium_spacing: eq,
        critical_spacing: critical,
        critical_spacing_ratio: critical.zip(eq).map(|(c, e)| c / e),
        inflection_closed_form: p.inflection(),
        criterion: "first spacing past equilibrium where the linearised zone-boundary omega2 < 0",
    })
}
