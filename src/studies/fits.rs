//! The paper's Figure 3: SPH and MLS fits of a constant field on irregular particles with a
//! void and boundaries ([`crate::paper::fits`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::SeriesLabelPosition;

use super::{Artifacts, Check, Study, StudyError, StudyOptions, config};
use crate::io::write_atomic;
use crate::paper::fits::{Fits, VOID};
use crate::plot::lines::{LinesFigure, Panel, Series, Style};
use crate::plot::save;

/// The fits of σ ≡ 1, `[fits]` of `analysis/paper.toml` (601 grid points). Quick mode
/// changes nothing (the study takes milliseconds).
pub fn fits(opts: &StudyOptions) -> Result<Study<Fits>, StudyError> {
    let st = config::read(opts)?.fits;
    let f = crate::paper::fits::fits(st.seed, st.grid_points)
        .map_err(StudyError::failed("MLS and SPH fits"))?;
    Ok(Study {
        checks: checks(&f),
        data: f,
    })
}

/// The MLS fit is exact (to 1e-12: it reproduces constants); the SPH fit falls below 0.9
/// somewhere (at the ends and the void).
pub fn checks(f: &Fits) -> Vec<Check> {
    vec![
        Check::at_most(
            "seed (Figure 3): the MLS fit of σ ≡ 1 is exact (max |fit − 1|)",
            f.mls.iter().map(|p| (p.1 - 1.0).abs()).fold(0.0, f64::max),
            1e-12,
        ),
        Check::at_most(
            "seed (Figure 3): the SPH fit of σ ≡ 1 falls off at the ends and the void (min fit)",
            f.sph.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
            0.9,
        ),
    ]
}

impl Artifacts for Fits {
    /// fits.png/.svg and data/fits.csv (x, sph, mls).
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let f = self;
        let fig = LinesFigure {
            name: "fits".into(),
            title: format!(
                "fits of σ ≡ 1 on irregular particles, none in ({}, {}) h (the seed's Figure 3)",
                VOID.0, VOID.1
            ),
            panels: vec![Panel {
                caption: "SPH falls off at the boundaries and the void; MLS does not".into(),
                legend: SeriesLabelPosition::LowerRight,
                x_desc: "x / h".into(),
                y_desc: "fitted σ".into(),
                log_x: false,
                log_y: false,
                series: vec![
                    Series {
                        label: "SPH Σ V_J σ_J W(x − x_J)".into(),
                        points: f.sph.clone(),
                        style: Style::Line,
                    },
                    Series {
                        label: "MLS Σ φ_J(x) σ_J".into(),
                        points: f.mls.clone(),
                        style: Style::Line,
                    },
                    Series {
                        label: "particles".into(),
                        points: f.particles.iter().map(|&x| (x, 0.0)).collect(),
                        style: Style::Points,
                    },
                ],
            }],
        };
        let mut written = save(&fig, &out.join("fits"))?;
        let mut csv = String::from("x,sph,mls\n");
        for (s, m) in f.sph.iter().zip(&f.mls) {
            let _ = writeln!(csv, "{},{},{}", s.0, s.1, m.1);
        }
        let path = out.join("data").join("fits.csv");
        write_atomic(&path, csv.as_bytes())?;
        written.push(path);
        Ok(written)
    }
}
