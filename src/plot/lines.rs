//! A generic figure of line panels: several labelled series per panel, optionally on
//! logarithmic axes (drawn as log10 with `1e·` tick labels) and with point markers. The
//! paper's reproductions (momentum drift, fits, balloon, three particles) are all of this kind.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Axes, Figure, PlotError, draw_err, draw_legend, line_chart, titled_area};

/// The series colours, in order (Okabe–Ito, safe for colour-blind readers; its yellow is
/// replaced by grey, which reads on white).
const COLOURS: [RGBColor; 8] = [
    RGBColor(0, 0, 0),
    RGBColor(213, 94, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(230, 159, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(128, 128, 128),
];

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A line with a marker at every point.
    LineAndPoints,
    /// Markers only.
    Points,
}

/// One labelled series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// `(x, y)` points (y > 0 on a logarithmic panel; others are dropped).
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
}

/// One panel.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Caption.
    pub caption: String,
    /// x description.
    pub x_desc: String,
    /// y description.
    pub y_desc: String,
    /// Logarithmic x axis (x > 0; others are dropped).
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
    /// Where the legend sits.
    pub legend: SeriesLabelPosition,
}

/// A figure of panels side by side (up to three per row).
pub struct LinesFigure {
    /// File-name stem and error-message name.
    pub name: String,
    /// Title above the panels.
    pub title: String,
    /// The panels.
    pub panels: Vec<Panel>,
}

impl LinesFigure {
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        (n.div_ceil(3), n.min(3))
    }
}

fn range(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 };
    (lo - pad, hi + pad)
}

fn general(v: &f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.0e}")
    } else {
        format!("{}", (v * 1000.0).round() / 1000.0)
    }
}

/// A log10 tick as `1eN` (or the value itself between decades).
fn power(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("1e{}", v.round())
    } else {
        format!("{:.0e}", 10f64.powf(*v))
    }
}

impl Figure for LinesFigure {
    fn name(&self) -> &str {
        &self.name
    }

    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        (560 * cols as u32, 430 * rows as u32 + 30)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let root = titled_area(root, &self.title, 16.0, s, self.name())?;
        let areas = root.split_evenly(self.grid());
        for (panel, area) in self.panels.iter().zip(&areas) {
            let log = |on: bool, v: f64| if on { v.log10() } else { v };
            let pts: Vec<Vec<(f64, f64)>> = panel
                .series
                .iter()
                .map(|sr| {
                    sr.points
                        .iter()
                        .filter(|p| (!panel.log_x || p.0 > 0.0) && (!panel.log_y || p.1 > 0.0))
                        .map(|&(x, y)| (log(panel.log_x, x), log(panel.log_y, y)))
                        .filter(|p| p.0.is_finite() && p.1.is_finite())
                        .collect()
                })
                .collect();
            let (x0, x1) = range(pts.iter().flatten().map(|p| p.0));
            let (x0, x1) = if panel.log_x {
                (x0.floor(), x1.ceil())
            } else {
                (x0, x1)
            };
            let (y0, y1) = range(pts.iter().flatten().map(|p| p.1));
            let (y0, y1) = if panel.log_y {
                (y0.floor(), y1.ceil())
            } else {
                (y0, y1)
            };
            let axes = Axes {
                x: x0..x1,
                y: y0..y1,
                x_desc: &panel.x_desc,
                y_desc: &panel.y_desc,
                x_fmt: if panel.log_x { &power } else { &general },
                y_fmt: if panel.log_y { &power } else { &general },
                text: 12.0,
            };
            let mut chart = line_chart(area, &panel.caption, 13.0, &axes, s, self.name())?;
            for (k, (sr, p)) in panel.series.iter().zip(&pts).enumerate() {
                let colour = COLOURS[k % COLOURS.len()];
                let stroke = colour.stroke_width((2.0 * s) as u32);
                let radius = (3.0 * s) as i32;
                let anno = if sr.style == Style::Points {
                    chart
                        .draw_series(p.iter().map(|&q| Circle::new(q, radius, colour.filled())))
                        .map_err(&e)?
                } else {
                    chart
                        .draw_series(LineSeries::new(p.clone(), stroke))
                        .map_err(&e)?
                };
                anno.label(sr.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + (20.0 * s) as i32, y)], stroke)
                });
                if sr.style == Style::LineAndPoints {
                    chart
                        .draw_series(p.iter().map(|&q| Circle::new(q, radius, colour.filled())))
                        .map_err(&e)?;
                }
            }
            draw_legend(&mut chart, panel.legend.clone(), 11.0, s, self.name())?;
        }
        Ok(())
    }
}
