//! The colliding rings: particle positions at several times with and without the artificial
//! stress (one row each), and the minimum pair distance against time with the clumping line.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Axes, Figure, PlotError, draw_err, draw_legend, font, line_chart, three, titled_area};
use crate::rings::{FRACTURE_DISTANCE, RingsRun};

/// The figure of two runs.
pub struct RingsFigure<'a> {
    runs: &'a [RingsRun],
}

impl<'a> RingsFigure<'a> {
    /// The figure.
    pub fn new(runs: &'a [RingsRun]) -> Self {
        RingsFigure { runs }
    }
}

fn sci(v: &f64) -> String {
    if *v == 0.0 {
        "0".into()
    } else {
        format!("{v:.1e}")
    }
}

impl Figure for RingsFigure<'_> {
    fn name(&self) -> &str {
        "rings"
    }

    fn size(&self) -> (u32, u32) {
        let cols = self.runs.first().map_or(1, |r| r.frames.len()) as u32;
        (360 * cols, 200 * self.runs.len() as u32 + 340)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let root = titled_area(
            root,
            "rubber rings colliding (Gray, Monaghan & Swift 2001): tension clumps them without artificial stress, not with total Lagrangian SPH",
            15.0,
            s,
            self.name(),
        )?;
        let rows = self.runs.len() as f64;
        let (top, bottom) = root.split_vertically(
            (root.dim_in_pixel().1 as f64 * rows * 200.0 / (rows * 200.0 + 320.0)) as u32,
        );
        let frame_rows = top.split_evenly((self.runs.len().max(1), 1));
        let colours = [
            RGBColor(0, 114, 178),
            RGBColor(213, 94, 0),
            RGBColor(0, 158, 115),
        ];
        for ((run, area), colour) in self.runs.iter().zip(&frame_rows).zip(colours) {
            let cells = area.split_evenly((1, run.frames.len().max(1)));
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for (_, pts) in &run.frames {
                for &(x, y) in pts {
                    (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                }
            }
            // Equal scales on both axes: the cells are 360 × 200 (less the caption), so the
            // y range is 0.5 of the x range.
            let half = 0.5 * (x1 - x0).max(2.0 * (y1 - y0)) * 1.02;
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            for ((t, pts), cell) in run.frames.iter().zip(&cells) {
                let mut chart = ChartBuilder::on(cell)
                    .caption(format!("{}, t = {t:.1e}", run.label), font(10.0, s))
                    .margin((4.0 * s) as i32)
                    .build_cartesian_2d(cx - half..cx + half, cy - 0.5 * half..cy + 0.5 * half)
                    .map_err(&e)?;
                chart
                    .draw_series(
                        pts.iter()
                            .map(|&p| Circle::new(p, (0.6 * s).max(1.0) as i32, colour.filled())),
                    )
                    .map_err(&e)?;
            }
        }
        let t_end = self
            .runs
            .iter()
            .flat_map(|r| r.min_pair.last().map(|p| p.0))
            .fold(1e-30, f64::max);
        let axes = Axes {
            x: 0.0..t_end,
            y: 0.0..1.05,
            x_desc: "time",
            y_desc: "min pair distance / Δx",
            x_fmt: &sci,
            y_fmt: &three,
            text: 12.0,
        };
        let mut chart = line_chart(
            &bottom,
            "closest particle pair",
            13.0,
            &axes,
            s,
            self.name(),
        )?;
        for (run, colour) in self.runs.iter().zip(colours) {
            chart
                .draw_series(LineSeries::new(
                    run.min_pair.clone(),
                    colour.stroke_width((2.0 * s) as u32),
                ))
                .map_err(&e)?
                .label(run.label)
                .legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + (20.0 * s) as i32, y)],
                        colour.stroke_width((2.0 * s) as u32),
                    )
                });
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, FRACTURE_DISTANCE), (t_end, FRACTURE_DISTANCE)],
                (6.0 * s) as u32,
                (4.0 * s) as u32,
                BLACK.stroke_width(s as u32),
            ))
            .map_err(&e)?
            .label("clumping: 0.5 Δx")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + (20.0 * s) as i32, y)], BLACK)
            });
        draw_legend(
            &mut chart,
            SeriesLabelPosition::LowerLeft,
            11.0,
            s,
            self.name(),
        )
    }
}
