//! The pairing chart: longitudinal growth rate under pressure against h/Δx, one panel per cubic
//! lattice and smoothing (fixed h above, grad-h below), one curve per kernel.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    Axes, Figure, PlotError, draw_err, draw_legend, kernel_colour, line_chart, tick1, titled_area,
};
use crate::kernel::KernelName;
use crate::scheme::grad_h::Smoothing;
use crate::stability::pairing::{LATTICES, PairingPoint};

/// The pairing chart of computed points at stress `stress`.
pub struct PairingFigure<'a> {
    points: &'a [PairingPoint],
    stress: f64,
}

impl<'a> PairingFigure<'a> {
    /// The figure.
    pub fn new(points: &'a [PairingPoint], stress: f64) -> Self {
        PairingFigure { points, stress }
    }
}

impl Figure for PairingFigure<'_> {
    fn name(&self) -> &str {
        "pairing chart"
    }

    fn size(&self) -> (u32, u32) {
        (1500, 960)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let title = format!(
            "pairing: longitudinal growth rate γ [c/h] under pressure, s = {} (lines [100], [110], [111])",
            self.stress
        );
        let root = titled_area(root, &title, 17.0, s, self.name())?;
        let smoothings = [Smoothing::Fixed, Smoothing::GradH];
        let panels = root.split_evenly((smoothings.len(), LATTICES.len()));
        let (x0, x1) = self
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.h_over_dx), b.max(p.h_over_dx))
            });
        let ymax = self
            .points
            .iter()
            .map(|p| p.growth_rate)
            .fold(0.1, f64::max)
            * 1.08;
        let cells = smoothings
            .iter()
            .flat_map(|sm| LATTICES.iter().map(move |l| (*sm, *l)));
        for (n, ((smoothing, lattice), area)) in cells.zip(&panels).enumerate() {
            let axes = Axes {
                x: x0..x1,
                y: 0.0..ymax,
                x_desc: "neighbour number h/Δx",
                y_desc: "γ [c/h]",
                x_fmt: &tick1,
                y_fmt: &tick1,
                text: 12.0,
            };
            let caption = match smoothing {
                Smoothing::Fixed => format!("{lattice}, fixed h"),
                Smoothing::GradH => format!("{lattice}, grad-h"),
            };
            let mut chart = line_chart(area, &caption, 16.0, &axes, s, self.name())?;
            for k in KernelName::ALL {
                let pts: Vec<(f64, f64)> = self
                    .points
                    .iter()
                    .filter(|p| p.lattice == lattice && p.kernel == k && p.smoothing == smoothing)
                    .map(|p| (p.h_over_dx, p.growth_rate))
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                let c = kernel_colour(k);
                let series = chart
                    .draw_series(LineSeries::new(pts, c.stroke_width((2.0 * s) as u32)))
                    .map_err(&e)?;
                if n == 0 {
                    series.label(k.as_str()).legend(move |(x, y)| {
                        PathElement::new(
                            vec![(x, y), (x + (20.0 * s) as i32, y)],
                            c.stroke_width((3.0 * s) as u32),
                        )
                    });
                }
            }
            if n == 0 {
                draw_legend(
                    &mut chart,
                    SeriesLabelPosition::UpperLeft,
                    11.0,
                    s,
                    self.name(),
                )?;
            }
        }
        Ok(())
    }
}
