//! Confirmation figure: predicted growth rate against stress (lines, the analysis at the seeded
//! mode) and the rates measured in the solver (dots), one panel per stress sweep, with the
//! predicted and simulated onset stresses.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Axes, Figure, PlotError, draw_err, draw_legend, line_chart, three, titled_area};

/// One sweep: title, predicted curve, measured points, predicted and simulated onset.
#[derive(Clone, Debug)]
pub struct SweepPanel {
    /// Panel title.
    pub title: String,
    /// `(s, γ_predicted)` on a fine grid.
    pub predicted: Vec<(f64, f64)>,
    /// `(s, γ_measured)` of the runs.
    pub measured: Vec<(f64, f64)>,
    /// Predicted onset stress.
    pub predicted_onset: Option<f64>,
    /// Simulated onset stress.
    pub simulated_onset: Option<f64>,
}

/// The figure of several sweeps.
pub struct ConfirmFigure<'a> {
    panels: &'a [SweepPanel],
}

impl<'a> ConfirmFigure<'a> {
    /// The figure.
    pub fn new(panels: &'a [SweepPanel]) -> Self {
        ConfirmFigure { panels }
    }
}

impl ConfirmFigure<'_> {
    /// Rows and columns: three panels per row.
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        (n.div_ceil(3), n.min(3))
    }
}

impl Figure for ConfirmFigure<'_> {
    fn name(&self) -> &str {
        "confirmation"
    }

    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (600 * cols as u32, 460 * rows as u32 + 30)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let root = titled_area(
            root,
            "growth rate: analysis (line) against the particle solver (dots)",
            16.0,
            s,
            self.name(),
        )?;
        let areas = root.split_evenly(self.grid());
        for (p, area) in self.panels.iter().zip(&areas) {
            let (x0, x1) = p
                .predicted
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q.0), b.max(q.0))
                });
            let ymax = p
                .predicted
                .iter()
                .chain(&p.measured)
                .map(|q| q.1)
                .fold(1e-6, f64::max)
                * 1.1;
            let axes = Axes {
                x: x0..x1,
                y: 0.0..ymax,
                x_desc: "stress s = σ0/(ρ0c²)",
                y_desc: "growth rate γ [c/h]",
                x_fmt: &three,
                y_fmt: &three,
                text: 12.0,
            };
            let mut chart = line_chart(area, &p.title, 14.0, &axes, s, self.name())?;
            let blue = RGBColor(0, 114, 178);
            let red = RGBColor(213, 94, 0);
            chart
                .draw_series(LineSeries::new(
                    p.predicted.clone(),
                    blue.stroke_width((2.0 * s) as u32),
                ))
                .map_err(&e)?
                .label("analysis, seeded mode")
                .legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + (20.0 * s) as i32, y)],
                        blue.stroke_width((2.0 * s) as u32),
                    )
                });
            chart
                .draw_series(
                    p.measured
                        .iter()
                        .map(|&q| Circle::new(q, (5.0 * s) as i32, red.filled())),
                )
                .map_err(&e)?
                .label("solver, fitted")
                .legend(move |(x, y)| {
                    Circle::new((x + (10.0 * s) as i32, y), (5.0 * s) as i32, red.filled())
                });
            for (onset, style, label) in [
                (
                    p.predicted_onset,
                    blue.stroke_width(s as u32),
                    "predicted onset",
                ),
                (
                    p.simulated_onset,
                    red.stroke_width(s as u32),
                    "simulated onset",
                ),
            ] {
                if let Some(o) = onset {
                    chart
                        .draw_series(DashedLineSeries::new(
                            [(o, 0.0), (o, ymax)],
                            (6.0 * s) as u32,
                            (4.0 * s) as u32,
                            style,
                        ))
                        .map_err(&e)?
                        .label(format!("{label} s = {o:.5}"))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + (20.0 * s) as i32, y)], style)
                        });
                }
            }
            draw_legend(
                &mut chart,
                SeriesLabelPosition::UpperLeft,
                11.0,
                s,
                self.name(),
            )?;
        }
        Ok(())
    }
}
