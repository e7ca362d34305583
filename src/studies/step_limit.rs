//! Every integrator's stable step, confirmed in the solver ([`crate::confirm::step_limit`]):
//! stable at 0.99 of the analysis' limit, growing at 1.01 by the growth per step it predicts.

use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions};
use crate::confirm::step_limit::{StepLimitResult, StepLimitSpec, confirm_step_limit};
use crate::integrator::IntegratorName;
use crate::io::write_atomic;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::integrators::stable_dt_damped;

/// The blocks: the cubic-spline chain (q = 0.8: no neighbour on a knot; s = −0.1: no mode
/// grows) for every integrator, and a square and an sc block at s = 0 for kick-drift-kick and
/// rk4.
pub fn cases() -> Vec<StepLimitSpec> {
    let chain = |integrator| StepLimitSpec {
        kernel: KernelName::CubicSpline,
        lattice: LatticeName::Chain,
        spacing: 0.8,
        stress: -0.1,
        cells: 16,
        integrator,
    };
    let mut v: Vec<StepLimitSpec> = IntegratorName::ALL.into_iter().map(chain).collect();
    for integrator in [IntegratorName::KickDriftKick, IntegratorName::Rk4] {
        v.push(StepLimitSpec {
            kernel: KernelName::CubicSpline,
            lattice: LatticeName::Square,
            spacing: 0.8,
            stress: 0.0,
            cells: 12,
            integrator,
        });
        v.push(StepLimitSpec {
            kernel: KernelName::WendlandC2,
            lattice: LatticeName::Sc,
            spacing: 0.7,
            stress: 0.0,
            cells: 8,
            integrator,
        });
    }
    v
}

/// The study's data: each case and its confirmation, and the damped chain.
#[derive(Clone, Debug)]
pub struct StepLimitData {
    /// (case, result), one per [`cases`].
    pub runs: Vec<(StepLimitSpec, StepLimitResult)>,
    /// The artificial viscosity's `C(π)` on the cubic-spline chain at q = 1, α = 1.
    pub damping: f64,
    /// Symplectic Euler's largest stable step there, at s = 0 (ω² = 0), from the damped
    /// amplification.
    pub damped_stable_dt: Option<f64>,
}

/// Tolerance of the measured growth per step against the analysis' (relative): the fit
/// resolves |λ| to about 1e-9, the nonlinear terms change it by (kA)² < 1e-7 at A ≤ 1e-4 Δx
/// ([`crate::confirm::step_limit`]).
pub const GROWTH_TOLERANCE: f64 = 1e-5;

/// Runs every case (about 0.2 s each). Quick mode changes nothing.
pub fn step_limit(_opts: &StudyOptions) -> Result<Study<StepLimitData>, StudyError> {
    let bad = StudyError::failed("step limits");
    let runs = cases()
        .into_iter()
        .map(|c| Ok((c, confirm_step_limit(&c).map_err(&bad)?)))
        .collect::<Result<Vec<_>, StudyError>>()?;
    let bad_analysis = StudyError::failed("step limits");
    let kernel = Kernel::new(KernelName::CubicSpline, 1).expect("1D");
    let disp = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Chain), 1.0)
        .map_err(&bad_analysis)?;
    let k = [std::f64::consts::PI, 0.0, 0.0];
    let c = disp.viscous_damping(&k, 1.0);
    let d = disp.modal(&k).at_stress(0.0);
    let damped_stable_dt = stable_dt_damped(IntegratorName::SymplecticEuler, &d, Some(&c), 1)
        .map_err(&bad_analysis)?;
    let data = StepLimitData {
        runs,
        damping: c[0][0],
        damped_stable_dt,
    };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

fn case_name(c: &StepLimitSpec) -> String {
    format!(
        "{} on the {} {}, q = {}, s = {}",
        c.integrator, c.kernel, c.lattice, c.spacing, c.stress
    )
}

/// One row per run: the solver's growth per step against the analysis' within
/// [`GROWTH_TOLERANCE`], and stable exactly where the analysis says (below the limit). Two rows
/// of the damping: `C(π) = 2α/1.01` on the cubic chain at q = 1 (its one neighbour each side at
/// r = h, `W'(h) = −½`, `ρ0 = m`; docs/verification.md), and symplectic Euler's damped limit
/// `Δt = 2/C` there (ω = 0, its eigenvalues 1 and `1 − CΔt`), to the bisection's 1e-9.
pub fn checks(d: &StepLimitData) -> Vec<Check> {
    let c = 2.0 / 1.01;
    let mut v = vec![
        Check::relative(
            "artificial viscosity α = 1, cubic-spline chain, q = 1, k = π: damping C = 2α/1.01",
            c,
            d.damping,
            1e-14,
        ),
        Check::relative(
            "symplectic Euler with that damping at s = 0 (ω = 0): largest stable step 2/C",
            2.0 / c,
            d.damped_stable_dt.unwrap_or(f64::NAN),
            1e-9,
        ),
    ];
    for (c, r) in &d.runs {
        for run in &r.runs {
            let expect_stable = run.fraction.is_some_and(|f| f < 1.0);
            let at = match run.fraction {
                Some(f) => format!("{f} of the stable step"),
                None => format!("ω*Δt = {} (no stable step)", run.omega_dt),
            };
            let mut check = Check::relative(
                format!(
                    "{}: at {at} the solver's growth per step equals the analysis' and is {}",
                    case_name(c),
                    if expect_stable {
                        "1 (stable)"
                    } else {
                        "above 1 (growing)"
                    }
                ),
                run.predicted_growth_per_step,
                run.measured_growth_per_step,
                GROWTH_TOLERANCE,
            );
            check.pass &= run.stable == expect_stable;
            v.push(check);
        }
    }
    v
}

impl Artifacts for StepLimitData {
    /// step_limits.md: every run.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut md = String::from(
            "# Stable steps confirmed in the solver\n\nGenerated by `sphstab reproduce` (`sphstab confirm --step-limit`). Each block is seeded with its stiffest commensurate mode ω* at rest and run at 0.99 and 1.01 of the analysis' stable step θ_c/ω*; the measured growth per step is the largest abs(λ) of the 2 × 2 map fitted to the mode's amplitude and velocity.\n\n| integrator | kernel | lattice | q | s | ω* (c/h) | θ_c | Δt/Δt* | ω*Δt | predicted abs(λ) | measured abs(λ) | stable | steps |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for (c, r) in &self.runs {
            for run in &r.runs {
                md += &format!(
                    "| {} | {} | {} | {} | {} | {:.9} | {} | {} | {:.6} | {:.10} | {:.10} | {} | {} |\n",
                    c.integrator,
                    c.kernel,
                    c.lattice,
                    c.spacing,
                    c.stress,
                    r.omega2.sqrt(),
                    r.critical_omega_dt
                        .map_or("none".into(), |t| format!("{t:.9}")),
                    run.fraction.map_or("—".into(), |f| f.to_string()),
                    run.omega_dt,
                    run.predicted_growth_per_step,
                    run.measured_growth_per_step,
                    run.stable,
                    run.steps
                );
            }
        }
        let p = out.join("step_limits.md");
        write_atomic(&p, md.as_bytes())?;
        Ok(vec![p])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Negative control: a measured growth off by 1e-4, or a run that is stable where it
    /// should grow, makes its row FAIL.
    #[test]
    fn the_step_limit_checks_fail_on_a_wrong_growth_or_verdict() {
        let spec = cases()[1];
        assert_eq!(spec.integrator, IntegratorName::KickDriftKick);
        let r = confirm_step_limit(&spec).unwrap();
        let d = StepLimitData {
            runs: vec![(spec, r)],
            damping: 2.0 / 1.01,
            damped_stable_dt: Some(1.01),
        };
        // Rows 0 and 1 are the damping's; 2 and 3 the runs at 0.99 and 1.01.
        assert!(checks(&d).iter().all(|c| c.pass), "{:?}", checks(&d));
        let mut e = d.clone();
        e.runs[0].1.runs[1].measured_growth_per_step *= 1.0 + 1e-4;
        assert!(!checks(&e)[3].pass);
        let mut e = d.clone();
        e.runs[0].1.runs[1].stable = true;
        assert!(!checks(&e)[3].pass && checks(&e)[2].pass);
        let mut e = d.clone();
        e.damping *= 1.0 + 1e-12;
        e.damped_stable_dt = None;
        assert!(!checks(&e)[0].pass && !checks(&e)[1].pass);
    }
}
