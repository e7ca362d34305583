//! The confirmation: the analysis' growth rates and onsets against the particle solver's
//! (`sphstab confirm`), on the chain and the square lattice, fluid and 1D elastic bar.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;

use super::{Artifacts, Check, Study, StudyError, StudyOptions, json, linspace, one_thread};
use crate::confirm::{
    BlockAnalysis, ConfirmResult, ConfirmSpec, SweepResult, confirm, sweep_stress,
};
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::plot::confirm::{ConfirmFigure, SweepPanel};
use crate::plot::save;
use crate::progress::Progress;
use crate::scheme::DensityForm;
use crate::stability::eigen::growth_rate;

const STUDY: &str = "confirmation";

/// The kernels of the growth table and the square sweeps.
const KERNELS: [KernelName; 3] = [
    KernelName::CubicSpline,
    KernelName::WendlandC2,
    KernelName::QuinticSpline,
];

/// One stress sweep across an onset: its body, kernel, lattice, spacing and cells, the
/// sweep's stress range, the result and its figure panel.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// "fluid" or "elastic bar".
    pub body: &'static str,
    /// Kernel.
    pub kernel: KernelName,
    /// Lattice.
    pub lattice: LatticeName,
    /// Spacing q.
    pub spacing: f64,
    /// Cells per axis.
    pub cells: usize,
    /// The stresses' range.
    pub range: (f64, f64),
    /// The result.
    pub result: SweepResult,
    /// The figure's panel (the analysis' rate over the range, the runs').
    pub panel: SweepPanel,
}

/// The confirmation's data.
#[derive(Clone, Debug)]
pub struct ConfirmData {
    /// Growth at q = 0.8, s = 0.05 (chain, square), one per kernel.
    pub growth: Vec<(LatticeName, KernelName, ConfirmResult)>,
    /// The Δt dependence (cubic spline, chain, q = 1, s = 0.1, k = π), one per step.
    pub dt_dependence: Vec<(f64, ConfirmResult)>,
    /// The onset sweeps on the chain.
    pub chain_sweeps: Vec<Sweep>,
    /// The onset sweeps on the square lattice.
    pub square_sweeps: Vec<Sweep>,
}

/// One onset sweep of the study: `n` stresses evenly over `range` for `spec`, with its figure
/// panel titled by `title` (given the swept mode's k, units 1/Δx).
fn onset_sweep(
    body: &'static str,
    spec: &ConfirmSpec,
    range: (f64, f64),
    n: usize,
    title: impl FnOnce(&[f64]) -> String,
) -> Result<Sweep, StudyError> {
    let sw =
        sweep_stress(spec, &linspace(range.0, range.1, n)).map_err(StudyError::failed(STUDY))?;
    let panel = sweep_panel(title(&sw.k), spec, &sw, range)?;
    Ok(Sweep {
        body,
        kernel: spec.kernel,
        lattice: spec.lattice,
        spacing: spec.spacing,
        cells: spec.cells,
        range,
        result: sw,
        panel,
    })
}

/// A confirmation panel: the analysis' growth rate of the sweep's mode over `range` (200
/// points) and the runs' measured rates.
fn sweep_panel(
    title: String,
    spec: &ConfirmSpec,
    sw: &SweepResult,
    range: (f64, f64),
) -> Result<SweepPanel, StudyError> {
    let an = BlockAnalysis::new(spec).map_err(StudyError::failed(STUDY))?;
    Ok(SweepPanel {
        title,
        predicted: linspace(range.0, range.1, 200)
            .into_iter()
            .map(|s| (s, growth_rate(an.mode_at(&sw.k, s).0)))
            .collect(),
        measured: sw
            .runs
            .iter()
            .map(|r| (r.stress, r.measured_growth_rate))
            .collect(),
        predicted_onset: sw.predicted_onset,
        simulated_onset: sw.simulated_onset,
    })
}

/// Predicted against measured growth (chain with 20 cells and square with 16, cubic spline,
/// Wendland C2, quintic spline, q = 0.8, s = 0.05), its Δt dependence (Δt = 0.2, 0.1, 0.05,
/// 0.025), and onset sweeps: on the chain (fluid with the cubic and quartic splines, the
/// elastic bar) and on the square lattice (three kernels). Independent runs go in parallel.
/// Quick mode: the first kernel of each table and the two coarsest steps.
pub fn confirmation(
    opts: &StudyOptions,
    progress: &dyn Progress,
) -> Result<Study<ConfirmData>, StudyError> {
    let bad = StudyError::failed(STUDY);
    let take = if opts.quick { 1 } else { 3 };
    // (lattice, cells per axis, kernel)
    let growth_cases: Vec<(LatticeName, usize, KernelName)> =
        [(LatticeName::Chain, 20), (LatticeName::Square, 16)]
            .into_iter()
            .flat_map(|(lattice, cells)| {
                KERNELS
                    .into_iter()
                    .take(take)
                    .map(move |k| (lattice, cells, k))
            })
            .collect();
    let growth = growth_cases
        .par_iter()
        .map(|&(lattice, cells, k)| {
            one_thread(|| confirm(&ConfirmSpec::fluid(k, lattice, 0.8, cells), 0.05))
                .map(|r| (lattice, k, r))
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(&bad)?;
    progress.note("Δt dependence");
    let steps: Vec<f64> = [0.2, 0.1, 0.05, 0.025]
        .into_iter()
        .take(if opts.quick { 2 } else { 4 })
        .collect();
    let dt_dependence = steps
        .par_iter()
        .map(|&dt| {
            let spec = ConfirmSpec {
                dt: Some(dt),
                mode: Some([std::f64::consts::PI, 0.0, 0.0]),
                ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, 1.0, 16)
            };
            one_thread(|| confirm(&spec, 0.1)).map(|r| (dt, r))
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(&bad)?;
    progress.note("onset sweeps");
    let chain_cases: Vec<_> = [
        (KernelName::CubicSpline, 0.6, 20, 0.0, 0.05, 6, false),
        (KernelName::QuarticSpline, 0.45, 30, 0.0, 0.02, 5, false),
        (KernelName::CubicSpline, 0.6, 20, 0.0, 0.05, 6, true),
    ]
    .into_iter()
    .take(take)
    .collect();
    let chain_sweeps = chain_cases
        .par_iter()
        .map(|&(k, q, cells, lo, hi, n, bar)| {
            let spec = ConfirmSpec {
                bar,
                density: if bar {
                    DensityForm::Continuity
                } else {
                    DensityForm::Summation
                },
                ..ConfirmSpec::fluid(k, LatticeName::Chain, q, cells)
            };
            let body = if bar { "elastic bar" } else { "fluid" };
            onset_sweep(body, &spec, (lo, hi), n, |k_mode| {
                format!("{body}: {k}, chain, q = {q}, k = {:.4}", k_mode[0])
            })
        })
        .collect::<Result<Vec<_>, StudyError>>()?;
    let square_cases: Vec<_> = [
        (KernelName::CubicSpline, 1.2, 10),
        (KernelName::WendlandC2, 1.0, 12),
        (KernelName::QuinticSpline, 0.8, 16),
    ]
    .into_iter()
    .take(take)
    .collect();
    let square_sweeps = square_cases
        .par_iter()
        .map(|&(k, q, cells)| {
            let spec = ConfirmSpec::fluid(k, LatticeName::Square, q, cells);
            onset_sweep("fluid", &spec, (-0.02, 0.05), 8, |k_mode| {
                format!(
                    "fluid: {k}, square, q = {q}, k = ({:.4}, {:.4})",
                    k_mode[0], k_mode[1]
                )
            })
        })
        .collect::<Result<Vec<_>, StudyError>>()?;
    let data = ConfirmData {
        growth,
        dt_dependence,
        chain_sweeps,
        square_sweeps,
    };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

/// Growth within 1 % of the prediction; the measured rate within 1e-4 of the leapfrog's own
/// ln λ/Δt (the fit's floor is ~1e-5 relative: finite amplitude and window); chain onsets
/// within 1 %; square onsets (exactly s = 0) within 2 % of the sweep's span.
pub fn checks(d: &ConfirmData) -> Vec<Check> {
    let mut checks = Vec::new();
    for (lattice, k, r) in &d.growth {
        checks.push(Check::relative(
            format!("{lattice}, {k}, q = 0.8, s = 0.05: measured growth rate = predicted"),
            r.predicted_growth_rate,
            r.measured_growth_rate,
            1e-2,
        ));
    }
    for (dt, r) in &d.dt_dependence {
        checks.push(Check::relative(
            format!(
                "chain, cubic spline, q = 1, s = 0.1, Δt = {dt}: measured rate = leapfrog's ln λ/Δt"
            ),
            r.predicted_leapfrog_rate,
            r.measured_growth_rate,
            1e-4,
        ));
    }
    for s in &d.chain_sweeps {
        checks.push(Check::relative(
            format!(
                "{}, {}, chain, q = {}: simulated onset stress = predicted",
                s.body, s.kernel, s.spacing
            ),
            s.result.predicted_onset.unwrap_or(f64::NAN),
            s.result.simulated_onset.unwrap_or(f64::NAN),
            1e-2,
        ));
    }
    for s in &d.square_sweeps {
        checks.push(Check::absolute(
            format!(
                "fluid, {}, square, q = {}: simulated onset = predicted (to 2 % of the sweep's span)",
                s.kernel, s.spacing
            ),
            s.result.predicted_onset.unwrap_or(f64::NAN),
            s.result.simulated_onset.unwrap_or(f64::NAN),
            0.02 * (s.range.1 - s.range.0),
        ));
    }
    checks
}

#[derive(Serialize)]
struct Json<'a> {
    growth: Vec<&'a ConfirmResult>,
    dt_dependence: Vec<&'a ConfirmResult>,
    sweeps: Vec<SweepJson>,
}

#[derive(Serialize)]
struct SweepJson {
    lattice: String,
    k: Vec<f64>,
    predicted_onset: Option<f64>,
    simulated_onset: Option<f64>,
    relative_error: Option<f64>,
}

impl Artifacts for ConfirmData {
    /// confirm.md (the four tables), confirm.json and confirm.png/.svg (the sweeps' panels).
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut md = String::from(
            "# Confirmation: analysis against the particle solver\n\nGenerated by `sphstab reproduce`. Periodic blocks seeded with the fastest commensurate mode on its growing eigenmode (amplitude 1e-8 Δx), symmetric momentum, summation density, Δt = 0.05/max(γ, ω_max); growth fitted while 4e-8 Δx ≤ A ≤ 1e-4 Δx. Target: within 1 %.\n\n| lattice | kernel | q | s | k | predicted γ | measured γ | relative error |\n|---|---|---|---|---|---|---|---|\n",
        );
        for (lattice, k, r) in &self.growth {
            md += &format!(
                "| {lattice} | {k} | 0.8 | 0.05 | {:?} | {:.8} | {:.8} | {:.2e} |\n",
                r.k,
                r.predicted_growth_rate,
                r.measured_growth_rate,
                r.relative_error.unwrap_or(f64::NAN)
            );
        }
        md += "\n## Δt dependence (cubic spline, chain, q = 1, s = 0.1, k = π)\n\nThe measured rate follows the leapfrog's own rate ln λ/Δt; both approach γ as Δt², so the error falls by 4 per halving.\n\n| Δt | γ Δt | measured γ | leapfrog ln λ/Δt | error vs γ | ratio |\n|---|---|---|---|---|---|\n";
        let mut last: Option<f64> = None;
        for (dt, r) in &self.dt_dependence {
            let err = (r.measured_growth_rate - r.predicted_growth_rate).abs();
            md += &format!(
                "| {dt} | {:.4} | {:.10} | {:.10} | {err:.3e} | {} |\n",
                r.predicted_growth_rate * dt,
                r.measured_growth_rate,
                r.predicted_leapfrog_rate,
                last.map_or(String::new(), |l| format!("{:.2}", l / err))
            );
            last = Some(err);
        }
        md += "\n## Onset sweeps (chain: fluid, and the 1D elastic bar with Hooke's law dσ/dt = E ∂v/∂x)\n\n| body | kernel | q | cells | k | predicted onset s | simulated onset s | relative error |\n|---|---|---|---|---|---|---|---|\n";
        for s in &self.chain_sweeps {
            let sw = &s.result;
            md += &format!(
                "| {} | {} | {} | {} | {:.6} | {} | {} | {} |\n",
                s.body,
                s.kernel,
                s.spacing,
                s.cells,
                sw.k[0],
                sw.predicted_onset
                    .map_or("none".into(), |v| format!("{v:.8}")),
                sw.simulated_onset
                    .map_or("none".into(), |v| format!("{v:.8}")),
                sw.relative_error()
                    .map_or("-".into(), |v| format!("{v:.2e}"))
            );
        }
        md += "\n## Onset sweeps (square lattice)\n\nA fluid lattice has no shear stiffness: its density term M1(k) is of rank one (and zero at the zone boundary k = (π, 0), where every sin(k·x) vanishes), so the transverse branch has ω² = −s·(its M2 part) and goes unstable at s = 0 on one side. The onset is therefore exactly s = 0; the error is reported against the sweep's span (target: within 2 % of it).\n\n| kernel | q | cells | k | predicted onset s | simulated onset s | error / span |\n|---|---|---|---|---|---|---|\n";
        for s in &self.square_sweeps {
            let sw = &s.result;
            let (lo, hi) = s.range;
            let err = match (sw.predicted_onset, sw.simulated_onset) {
                (Some(p), Some(x)) => format!("{:.1e}", (x - p).abs() / (hi - lo)),
                _ => "-".into(),
            };
            md += &format!(
                "| {} | {} | {} | [{:.6}, {:.6}] | {} | {} | {err} |\n",
                s.kernel,
                s.spacing,
                s.cells,
                sw.k[0],
                sw.k[1],
                sw.predicted_onset
                    .map_or("none".into(), |v| format!("{v:.2e}")),
                sw.simulated_onset
                    .map_or("none".into(), |v| format!("{v:.2e}")),
            );
        }
        let sweeps = self.chain_sweeps.iter().chain(&self.square_sweeps);
        let report = Json {
            growth: self.growth.iter().map(|(_, _, r)| r).collect(),
            dt_dependence: self.dt_dependence.iter().map(|(_, r)| r).collect(),
            sweeps: sweeps
                .clone()
                .map(|s| SweepJson {
                    lattice: s.lattice.to_string(),
                    k: s.result.k[..s.lattice.dim()].to_vec(),
                    predicted_onset: s.result.predicted_onset,
                    simulated_onset: s.result.simulated_onset,
                    relative_error: s.result.relative_error(),
                })
                .collect(),
        };
        let (p_md, p_json) = (out.join("confirm.md"), out.join("confirm.json"));
        write_atomic(&p_md, md.as_bytes())?;
        write_atomic(&p_json, json(&report).as_bytes())?;
        let panels: Vec<SweepPanel> = sweeps.map(|s| s.panel.clone()).collect();
        let mut written = save(&ConfirmFigure::new(&panels), &out.join("confirm"))?;
        written.extend([p_md, p_json]);
        Ok(written)
    }
}
