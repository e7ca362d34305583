//! The paper's section 5: the Lennard-Jones chain clumping past the inflection of the
//! potential, the analysis' onset against the solver ([`crate::paper::lj_chain`]).

use std::path::{Path, PathBuf};

use plotters::prelude::SeriesLabelPosition;
use rayon::prelude::*;
use serde::Serialize;

use super::{Artifacts, Check, Study, StudyError, StudyOptions, config, json, one_thread};
use crate::io::write_atomic;
use crate::paper::lj_chain::ChainRun;
use crate::plot::lines::{LinesFigure, Panel, Series, Style};
use crate::plot::save;
use crate::scheme::potential::{Potential, PotentialName};
use crate::stability::chain_potential::critical_spacing;

/// The chain study's data.
#[derive(Clone, Debug)]
pub struct LjChainData {
    /// The potential.
    pub potential: Potential,
    /// The critical spacing the linearisation finds (none if it found no onset).
    pub critical: Option<f64>,
    /// One solver run per spacing.
    pub runs: Vec<ChainRun>,
}

#[derive(Serialize)]
struct ChainReport {
    critical_spacing_ratio: Option<f64>,
    inflection_closed_form: Option<f64>,
    runs: Vec<ChainRow>,
}

#[derive(Serialize)]
struct ChainRow {
    spacing: f64,
    predicted_growth_rate: f64,
    measured_growth_rate: f64,
    closest_pair: f64,
}

/// The Lennard-Jones chain: the linearisation's critical spacing, and one solver run (to
/// t = 40) per spacing of `[lj_chain]` in `analysis/paper.toml` (1.05 to 1.2, eight spacings),
/// the runs in parallel. Quick mode: the spacings 1.1 (stable) and 1.15 (unstable) only.
pub fn lj_chain(opts: &StudyOptions) -> Result<Study<LjChainData>, StudyError> {
    let pot = Potential::new(PotentialName::LennardJones);
    let critical = critical_spacing(pot).map_err(StudyError::failed("Lennard-Jones chain"))?;
    let mut spacings = config::read(opts)?.lj_chain.spacings;
    if opts.quick {
        spacings.retain(|&a| a == 1.1 || a == 1.15);
    }
    let runs = spacings
        .par_iter()
        .map(|&a| one_thread(|| crate::paper::lj_chain::lj_chain(pot, a)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(StudyError::failed("Lennard-Jones chain"))?;
    let data = LjChainData {
        potential: pot,
        critical,
        runs,
    };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

/// The critical spacing is the inflection (13/7)^(1/6) (to 1e-12); each unstable run grows at
/// the predicted rate (1e-3 relative); each stable run stays uniform (1 − min r/a ≤ 1e-6).
pub fn checks(d: &LjChainData) -> Vec<Check> {
    let mut checks = vec![Check::relative(
        "Lennard-Jones chain: critical spacing = the inflection (13/7)^(1/6), found by the linearisation",
        (13.0f64 / 7.0).powf(1.0 / 6.0),
        d.critical.unwrap_or(f64::NAN),
        1e-12,
    )];
    for r in &d.runs {
        checks.push(if r.predicted_growth_rate > 0.0 {
            Check::relative(
                format!(
                    "Lennard-Jones chain at a = {}: measured growth = predicted",
                    r.spacing
                ),
                r.predicted_growth_rate,
                r.measured_growth_rate,
                1e-3,
            )
        } else {
            Check::at_most(
                format!(
                    "Lennard-Jones chain at a = {}: stable, stays uniform (1 − min r/a)",
                    r.spacing
                ),
                1.0 - r.closest_pair,
                1e-6,
            )
        });
    }
    checks
}

impl Artifacts for LjChainData {
    /// lj_chain.png/.svg (growth and closest pair against spacing) and lj_chain.json.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let pot = self.potential;
        let (lo, hi) = self
            .runs
            .iter()
            .map(|r| r.spacing)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let fine: Vec<(f64, f64)> = (0..=150)
            .map(|i| lo + (hi - lo) * f64::from(i) / 150.0)
            .map(|a| {
                let d2 = pot.d2v(a);
                (a, (-4.0 * d2).max(0.0).sqrt())
            })
            .collect();
        let fig = LinesFigure {
            name: "lj_chain".into(),
            title: format!(
                "Lennard-Jones chain: clumping past the inflection a = {:.6}",
                self.critical.unwrap_or(f64::NAN)
            ),
            panels: vec![
                Panel {
                    caption: "growth rate of the zone-boundary mode".into(),
                    legend: SeriesLabelPosition::UpperLeft,
                    x_desc: "spacing / equilibrium spacing".into(),
                    y_desc: "γ".into(),
                    log_x: false,
                    log_y: false,
                    series: vec![
                        Series {
                            label: "analysis √(−4V''(a))".into(),
                            points: fine,
                            style: Style::Line,
                        },
                        Series {
                            label: "solver".into(),
                            points: self
                                .runs
                                .iter()
                                .map(|r| (r.spacing, r.measured_growth_rate))
                                .collect(),
                            style: Style::Points,
                        },
                    ],
                },
                Panel {
                    caption: "closest pair over t ≤ 40".into(),
                    legend: SeriesLabelPosition::UpperRight,
                    x_desc: "spacing / equilibrium spacing".into(),
                    y_desc: "min r / a".into(),
                    log_x: false,
                    log_y: false,
                    series: vec![Series {
                        label: "solver".into(),
                        points: self
                            .runs
                            .iter()
                            .map(|r| (r.spacing, r.closest_pair))
                            .collect(),
                        style: Style::LineAndPoints,
                    }],
                },
            ],
        };
        let mut written = save(&fig, &out.join("lj_chain"))?;
        let report = ChainReport {
            critical_spacing_ratio: self.critical,
            inflection_closed_form: pot.inflection(),
            runs: self
                .runs
                .iter()
                .map(|r| ChainRow {
                    spacing: r.spacing,
                    predicted_growth_rate: r.predicted_growth_rate,
                    measured_growth_rate: r.measured_growth_rate,
                    closest_pair: r.closest_pair,
                })
                .collect(),
        };
        let path = out.join("lj_chain.json");
        write_atomic(&path, (json(&report)).as_bytes())?;
        written.push(path);
        Ok(written)
    }
}
