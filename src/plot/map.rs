//! Growth-rate heatmaps: one panel per kernel over spacing × stress, log colour scale with a
//! colour bar, the onset contour (the boundary of γ > [`UNSTABLE`]) and the paper's criterion
//! boundary W''(Δx)·σ = 0 (the zeros of W'' and the line σ = 0).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Figure, PlotError, draw_err, draw_legend, font, tick, titled_area};
use crate::kernel::Kernel;
use crate::stability::map::{MapCell, MapSpec};

/// Growth rates above this (units c/h) count as unstable in the figures: an e-folding time of
/// a million h/c, far beyond any run, and far above the ~1e-8 round-off floor of γ = √(−ω²).
pub const UNSTABLE: f64 = 1e-6;

/// Decades of growth rate shown by the colour scale below the map's maximum.
const DECADES: f64 = 4.0;

/// A growth-rate map figure.
pub struct MapFigure<'a> {
    spec: &'a MapSpec,
    cells: &'a [MapCell],
    titles: Option<Vec<String>>,
}

impl<'a> MapFigure<'a> {
    /// The figure of a computed map.
    pub fn new(spec: &'a MapSpec, cells: &'a [MapCell]) -> Self {
        MapFigure {
            spec,
            cells,
            titles: None,
        }
    }

    /// The same figure with its own panel titles (one per entry of `spec.kernels`, e.g. a
    /// scheme each with the kernel repeated).
    pub fn with_titles(self, titles: Vec<String>) -> Self {
        MapFigure {
            titles: Some(titles),
            ..self
        }
    }

    fn cols(&self) -> usize {
        self.spec.kernels.len().clamp(1, 4)
    }

    fn rows(&self) -> usize {
        self.spec.kernels.len().div_ceil(self.cols())
    }

    /// log10 of the colour scale's ends.
    fn log_range(&self) -> (f64, f64) {
        let max = self
            .cells
            .iter()
            .map(|c| c.growth_rate)
            .fold(UNSTABLE, f64::max)
            .log10();
        let hi = max.ceil().max(UNSTABLE.log10() + 1.0);
        (hi - DECADES, hi)
    }
}

/// Viridis, sampled at nine points and interpolated linearly (t in [0, 1]).
pub fn viridis(t: f64) -> RGBColor {
    const C: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let x = t.clamp(0.0, 1.0) * 8.0;
    let i = (x.floor() as usize).min(7);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    RGBColor(
        mix(C[i].0, C[i + 1].0),
        mix(C[i].1, C[i + 1].1),
        mix(C[i].2, C[i + 1].2),
    )
}

/// Colour of stable cells.
const STABLE: RGBColor = RGBColor(235, 235, 235);

/// Cell edges of a sorted axis: midpoints, extended by half a step at the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        let w = 0.05 * v[0].abs().max(0.1);
        return vec![v[0] - w, v[0] + w];
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[v.len() - 1] + 0.5 * (v[v.len() - 1] - v[v.len() - 2]));
    e
}

/// Colour levels used for run-length merging of cells (keeps the SVG small).
const LEVELS: f64 = 96.0;

impl Figure for MapFigure<'_> {
    fn name(&self) -> &str {
        "growth-rate map"
    }

    fn size(&self) -> (u32, u32) {
        (
            (self.cols() as u32 * 420).max(560) + 120,
            self.rows() as u32 * 360 + 50,
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let title = format!(
            "{} lattice{}: growth rate γ, max over k ({} branches); grey = stable",
            self.spec.lattice,
            if self.spec.total_lagrangian.is_some() {
                ", total Lagrangian SPH (stress of the stretched solid)"
            } else {
                ""
            },
            format!("{:?}", self.spec.branch).to_lowercase()
        );
        let root = titled_area(root, &title, 16.0, s, self.name())?;
        let (w, _) = root.dim_in_pixel();
        let (main, bar) = root.split_horizontally(w - (120.0 * s) as u32);
        let panels = main.split_evenly((self.rows(), self.cols()));
        let (lo, hi) = self.log_range();
        let per_kernel = self.spec.spacings.len() * self.spec.stresses.len();
        for (i, area) in panels.iter().enumerate().take(self.spec.kernels.len()) {
            let cells = &self.cells[i * per_kernel..(i + 1) * per_kernel];
            self.draw_panel(area, i, cells, (lo, hi), s)?;
        }
        colour_bar(&bar, (lo, hi), s).map_err(&e)
    }
}

impl MapFigure<'_> {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: usize,
        cells: &[MapCell],
        (lo, hi): (f64, f64),
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let kernel = self.spec.kernels[panel];
        let legend = panel == 0;
        let title = self
            .titles
            .as_ref()
            .and_then(|t| t.get(panel).cloned())
            .unwrap_or_else(|| kernel.as_str().to_string());
        let (qs, ss) = (&self.spec.spacings, &self.spec.stresses);
        let (qe, se) = (edges(qs), edges(ss));
        let mut chart = ChartBuilder::on(area)
            .caption(&title, font(16.0, s))
            .margin((8.0 * s) as i32)
            .x_label_area_size((36.0 * s) as i32)
            .y_label_area_size((48.0 * s) as i32)
            .build_cartesian_2d(qe[0]..qe[qe.len() - 1], se[0]..se[se.len() - 1])
            .map_err(&e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("spacing q = Δx/h")
            .y_desc("stress s = σ0/(ρ0c²)")
            .label_style(font(12.0, s))
            .axis_desc_style(font(13.0, s))
            .x_labels(6)
            .y_labels(6)
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(&e)?;
        let nq = qs.len();
        let level = |c: &MapCell| {
            (c.growth_rate > UNSTABLE).then(|| {
                (((c.growth_rate.log10() - lo) / (hi - lo)).clamp(0.0, 1.0) * LEVELS).round() as i64
            })
        };
        // Cells are spacing-major: cells[i * n_stress + j]. Merge runs along the spacing axis.
        let at = |i: usize, j: usize| &cells[i * ss.len() + j];
        let mut rects = Vec::new();
        for j in 0..ss.len() {
            let mut start = 0;
            for i in 1..=nq {
                if i == nq || level(at(i, j)) != level(at(start, j)) {
                    let colour = level(at(start, j)).map_or(STABLE, |l| viridis(l as f64 / LEVELS));
                    rects.push(Rectangle::new(
                        [(qe[start], se[j]), (qe[i], se[j + 1])],
                        colour.filled(),
                    ));
                    start = i;
                }
            }
        }
        chart.draw_series(rects).map_err(&e)?;
        // Onset contour: cell edges between stable and unstable neighbours.
        let unstable = |i: usize, j: usize| at(i, j).growth_rate > UNSTABLE;
        let mut segs = Vec::new();
        for i in 0..nq {
            for j in 0..ss.len() {
                if i + 1 < nq && unstable(i, j) != unstable(i + 1, j) {
                    segs.push(vec![(qe[i + 1], se[j]), (qe[i + 1], se[j + 1])]);
                }
                if j + 1 < ss.len() && unstable(i, j) != unstable(i, j + 1) {
                    segs.push(vec![(qe[i], se[j + 1]), (qe[i + 1], se[j + 1])]);
                }
            }
        }
        let contour = BLACK.stroke_width((2.0 * s) as u32);
        let mut first = true;
        for seg in segs {
            let series = chart
                .draw_series(LineSeries::new(seg, contour))
                .map_err(&e)?;
            if legend && first {
                series.label("onset: γ > 1e-6").legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + (20.0 * s) as i32, y)], contour)
                });
                first = false;
            }
        }
        // The paper's criterion W''(Δx)σ > 0: its boundary is σ = 0 and the zeros of W''.
        let k = Kernel::new(kernel, self.spec.lattice.dim()).expect("dimension 1..=3");
        let dash = RGBColor(220, 30, 30).stroke_width((2.0 * s) as u32);
        let (q0, q1) = (qe[0], qe[qe.len() - 1]);
        // Eulerian SPH's criterion only: total Lagrangian SPH has no kernel in the current
        // configuration.
        let mut lines = vec![vec![(q0, 0.0), (q1, 0.0)]];
        if self.spec.total_lagrangian.is_some() {
            lines.clear();
        }
        for r in k
            .exact(2)
            .roots()
            .into_iter()
            .filter(|_| self.spec.total_lagrangian.is_none())
        {
            let q = r.value();
            if q > q0 && q < q1 {
                lines.push(vec![(q, se[0]), (q, se[se.len() - 1])]);
            }
        }
        for (n, l) in lines.into_iter().enumerate() {
            let series = chart
                .draw_series(DashedLineSeries::new(
                    l,
                    (7.0 * s) as u32,
                    (5.0 * s) as u32,
                    dash,
                ))
                .map_err(&e)?;
            if legend && n == 0 {
                series.label("seed: W''(Δx)σ = 0").legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + (20.0 * s) as i32, y)], dash)
                });
            }
        }
        if legend {
            draw_legend(
                &mut chart,
                SeriesLabelPosition::UpperRight,
                11.0,
                s,
                self.name(),
            )?;
        }
        Ok(())
    }
}

fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (lo, hi): (f64, f64),
    s: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(area)
        .margin_top((40.0 * s) as i32)
        .margin_bottom((50.0 * s) as i32)
        .margin_right((8.0 * s) as i32)
        .y_label_area_size((70.0 * s) as i32)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("γ [c/h]")
        .y_labels((hi - lo) as usize + 1)
        .y_label_formatter(&|v| format!("1e{}", v.round() as i64))
        .label_style(font(12.0, s))
        .axis_desc_style(font(13.0, s))
        .draw()?;
    let n = 200;
    chart.draw_series((0..n).map(|i| {
        let a = lo + (hi - lo) * i as f64 / n as f64;
        let b = lo + (hi - lo) * (i + 1) as f64 / n as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            viridis((i as f64 + 0.5) / n as f64).filled(),
        )
    }))?;
    Ok(())
}
