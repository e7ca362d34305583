//! The paper's section 3: which shape-function schemes conserve linear momentum
//! ([`crate::paper::momentum`]), against jitter.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::SeriesLabelPosition;
use rayon::prelude::*;

use super::config::{self, MomentumConfig};
use super::{Artifacts, Check, Study, StudyError, StudyOptions, json, one_thread};
use crate::io::write_atomic;
use crate::paper::momentum::{MomentumReport, MomentumSpec, run_momentum};
use crate::plot::lines::{LinesFigure, Panel, Series, Style};
use crate::plot::save;
use crate::scheme::shape::ShapeScheme;

/// Floor for exact zeros on a logarithmic axis.
pub const LOG_FLOOR: f64 = 1e-17;

/// The momentum study's data: its parameters and one report per (scheme, jitter).
#[derive(Clone, Debug)]
pub struct MomentumData {
    /// The parameters run (after quick mode).
    pub config: MomentumConfig,
    /// Scheme-major, then jitter.
    pub rows: Vec<MomentumReport>,
}

/// Momentum drift and Newton's-third-law defect of the four schemes on a periodic jittered
/// block, `[momentum]` of `analysis/paper.toml` (2D, jitters 0 to 0.4, 50 steps); the runs in
/// parallel. Quick mode: jitters 0 and 0.2 only, at most 20 steps.
pub fn momentum(opts: &StudyOptions) -> Result<Study<MomentumData>, StudyError> {
    let mut st = config::read(opts)?.momentum;
    if opts.quick {
        st.jitters.retain(|&j| j == 0.0 || j == 0.2);
        st.steps = st.steps.min(20);
    }
    let specs: Vec<MomentumSpec> = ShapeScheme::ALL
        .iter()
        .flat_map(|&scheme| {
            st.jitters.iter().map(move |&jitter| MomentumSpec {
                scheme,
                dim: st.dim,
                jitter,
                steps: st.steps,
                seed: st.seed,
                free: false,
                diffusion: None,
                transport: None,
                smoothing: crate::scheme::grad_h::Smoothing::Fixed,
            })
        })
        .collect();
    let rows = specs
        .par_iter()
        .map(|spec| one_thread(|| run_momentum(spec)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(StudyError::failed("scheme momentum"))?;
    Ok(Study {
        checks: checks(&rows, st.steps),
        data: MomentumData { config: st, rows },
    })
}

/// sph and symmetrised-mls conserve momentum (drift ≤ 1e-13: round-off of ~1e-16 per step of
/// the total over ≤ 100 steps) and obey Newton's third law (≤ 1e-14); corrected and mls do not
/// conserve it once the particles are jittered (drift ≥ 1e-5).
pub fn checks(rows: &[MomentumReport], steps: u64) -> Vec<Check> {
    let worst = |sch: ShapeScheme, f: &dyn Fn(&MomentumReport) -> f64| {
        rows.iter()
            .filter(|r| r.scheme == sch)
            .map(f)
            .fold(0.0, f64::max)
    };
    let least_jittered = |sch: ShapeScheme| {
        rows.iter()
            .filter(|r| r.scheme == sch && r.jitter > 0.0)
            .map(|r| r.relative_momentum_drift)
            .fold(f64::INFINITY, f64::min)
    };
    let mut checks = Vec::new();
    for sch in [ShapeScheme::Sph, ShapeScheme::SymmetrisedMls] {
        checks.push(Check::at_most(
            format!("seed: {sch} conserves linear momentum (max relative drift, {steps} steps)"),
            worst(sch, &|r| r.relative_momentum_drift),
            1e-13,
        ));
        checks.push(Check::at_most(
            format!(
                "seed: {sch} pair forces obey Newton's third law (max |F_IJ + F_JI| / max |F_IJ|)"
            ),
            worst(sch, &|r| r.relative_newton_defect),
            1e-14,
        ));
    }
    for sch in [ShapeScheme::Corrected, ShapeScheme::Mls] {
        checks.push(Check::at_least(
            format!("seed: {sch} does not conserve momentum on jittered particles (smallest drift at jitter > 0)"),
            least_jittered(sch),
            1e-5,
        ));
    }
    checks
}

impl Artifacts for MomentumData {
    /// momentum.png/.svg (drift and defect against jitter), momentum.json and momentum.md.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let (st, rows) = (&self.config, &self.rows);
        let series = |f: &dyn Fn(&MomentumReport) -> f64| {
            ShapeScheme::ALL
                .iter()
                .map(|&sch| Series {
                    label: sch.to_string(),
                    points: rows
                        .iter()
                        .filter(|r| r.scheme == sch)
                        .map(|r| (r.jitter, f(r).max(LOG_FLOOR)))
                        .collect(),
                    style: Style::LineAndPoints,
                })
                .collect()
        };
        let fig = LinesFigure {
            name: "momentum".into(),
            title: format!(
                "momentum conservation of the schemes: {}D periodic jittered block, {} steps \
                 (exact zeros drawn at 1e-17)",
                st.dim, st.steps
            ),
            panels: vec![
                Panel {
                    caption: "linear-momentum drift".into(),
                    legend: SeriesLabelPosition::UpperLeft,
                    x_desc: "jitter / Δx".into(),
                    y_desc: "|ΔP| / Σ m|v|".into(),
                    log_x: false,
                    log_y: true,
                    series: series(&|r| r.relative_momentum_drift),
                },
                Panel {
                    caption: "Newton's third law at t = 0".into(),
                    legend: SeriesLabelPosition::UpperLeft,
                    x_desc: "jitter / Δx".into(),
                    y_desc: "max|F_IJ + F_JI| / max|F_IJ|".into(),
                    log_x: false,
                    log_y: true,
                    series: series(&|r| r.relative_newton_defect),
                },
            ],
        };
        let mut written = save(&fig, &out.join("momentum"))?;
        let p_json = out.join("momentum.json");
        write_atomic(&p_json, json(rows).as_bytes())?;
        let mut md = format!(
            "# Momentum conservation of the shape-function schemes\n\nGenerated by `sphstab \
             reproduce` from {} (`sphstab momentum --dim {d} --scheme S --jitter J --steps \
             {n}`): a periodic {d}D block, Δx = 0.8h, continuity density from a 5 % bump, {n} steps \
             of 0.1.\n\n\
             | scheme | jitter | relative momentum drift | max |F_IJ+F_JI| / max |F_IJ| |\n\
             |---|---|---|---|\n",
            config::SHOWN,
            d = st.dim,
            n = st.steps
        );
        for r in rows {
            let _ = writeln!(
                md,
                "| {} | {} | {:.2e} | {:.2e} |",
                r.scheme, r.jitter, r.relative_momentum_drift, r.relative_newton_defect
            );
        }
        let p_md = out.join("momentum.md");
        write_atomic(&p_md, md.as_bytes())?;
        written.extend([p_json, p_md]);
        Ok(written)
    }
}
