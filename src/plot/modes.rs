//! Mode shapes of a particle configuration: one panel per mode, particles as dots and each
//! particle's displacement as an arrow (2D/3D: the x–y projection), or the displacement
//! against position (1D).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Chart, Figure, PlotError, draw_err, font, titled_area};
use crate::lattice::Vec3;

/// One mode to draw.
#[derive(Clone, Debug)]
pub struct ModePanel {
    /// Caption (rate, participation).
    pub caption: String,
    /// Displacement of every particle (any norm).
    pub shape: Vec<Vec3>,
}

/// The figure of several modes of one configuration.
pub struct ModesFigure<'a> {
    /// Particle positions.
    pub positions: &'a [Vec3],
    /// Dimension.
    pub dim: usize,
    /// The modes.
    pub panels: Vec<ModePanel>,
}

impl ModesFigure<'_> {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        (n.div_ceil(3), n.min(3))
    }
}

/// One panel's chart: caption, ranges, axis descriptions, with or without the grid.
fn panel_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
    (x_desc, y_desc): (&str, &str),
    grid: bool,
    s: f64,
) -> Result<Chart<'a, DB>, PlotError> {
    let e = draw_err("modes");
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(13.0, s))
        .margin((8.0 * s) as i32)
        .x_label_area_size((30.0 * s) as i32)
        .y_label_area_size((40.0 * s) as i32)
        .build_cartesian_2d(x, y)
        .map_err(&e)?;
    let mut mesh = chart.configure_mesh();
    if !grid {
        mesh.disable_mesh();
    }
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(11.0, s))
        .draw()
        .map_err(&e)?;
    Ok(chart)
}

fn span(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let pad = if hi > lo { 0.08 * (hi - lo) } else { 1.0 };
    (lo - pad, hi + pad)
}

impl Figure for ModesFigure<'_> {
    fn name(&self) -> &str {
        "modes"
    }

    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (480 * cols as u32, 460 * rows as u32 + 30)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let root = titled_area(root, "fastest-growing modes", 16.0, s, self.name())?;
        let areas = root.split_evenly(self.grid());
        let (x0, x1) = span(self.positions.iter().map(|p| p[0]));
        let spacing = (x1 - x0) / (self.positions.len() as f64).powf(1.0 / self.dim as f64);
        for (panel, area) in self.panels.iter().zip(&areas) {
            let umax = panel
                .shape
                .iter()
                .map(|u| u.iter().map(|c| c * c).sum::<f64>().sqrt())
                .fold(1e-300, f64::max);
            if self.dim == 1 {
                let (y0, y1) = span(panel.shape.iter().map(|u| u[0] / umax));
                let mut chart = panel_chart(
                    area,
                    &panel.caption,
                    (x0..x1, y0..y1),
                    ("x / h", "u / max|u|"),
                    true,
                    s,
                )?;
                let pts: Vec<(f64, f64)> = self
                    .positions
                    .iter()
                    .zip(&panel.shape)
                    .map(|(p, u)| (p[0], u[0] / umax))
                    .collect();
                chart
                    .draw_series(
                        pts.iter()
                            .map(|&q| Circle::new(q, (2.5 * s) as i32, BLACK.filled())),
                    )
                    .map_err(&e)?;
                continue;
            }
            let (y0, y1) = span(self.positions.iter().map(|p| p[1]));
            let mut chart = panel_chart(
                area,
                &panel.caption,
                (x0..x1, y0..y1),
                ("x / h", "y / h"),
                false,
                s,
            )?;
            // Markers at most 0.15 of the spacing across (in pixels of this panel), so that
            // the arrows stay visible on large configurations.
            let px_per_unit = f64::from(area.dim_in_pixel().0) / (x1 - x0);
            let radius = (1.5 * s).min(0.15 * spacing * px_per_unit).max(1.0) as i32;
            chart
                .draw_series(
                    self.positions
                        .iter()
                        .map(|p| Circle::new((p[0], p[1]), radius, BLACK.filled())),
                )
                .map_err(&e)?;
            // Arrows scaled so that the largest is 0.45 of the mean spacing.
            let k = 0.45 * spacing / umax;
            let colour = RGBColor(213, 94, 0).stroke_width((1.5 * s).max(1.0) as u32);
            chart
                .draw_series(self.positions.iter().zip(&panel.shape).map(|(p, u)| {
                    PathElement::new(
                        vec![(p[0], p[1]), (p[0] + k * u[0], p[1] + k * u[1])],
                        colour,
                    )
                }))
                .map_err(&e)?;
        }
        Ok(())
    }
}
