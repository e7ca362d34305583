//! The chart to choose by: one grid per panel, a row per scheme and kernel (or lattice and
//! kernel), a column per h/Δx; each cell coloured by its verdict in tension and compression
//! and labelled with its largest stable Courant number.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{Figure, PlotError, draw_err, font, titled_area};
use crate::stability::choose::ChooseRow;

/// The four verdicts of a row, and their colours.
fn colour(r: &ChooseRow) -> RGBColor {
    match (r.stable_tension, r.stable_compression) {
        (true, true) => RGBColor(190, 228, 190),
        (false, true) => RGBColor(245, 180, 110),
        (true, false) => RGBColor(150, 190, 240),
        (false, false) => RGBColor(225, 110, 110),
    }
}

const LEGEND: [(&str, RGBColor); 4] = [
    ("stable in tension and compression", RGBColor(190, 228, 190)),
    ("unstable in tension", RGBColor(245, 180, 110)),
    ("unstable in compression", RGBColor(150, 190, 240)),
    ("unstable in both", RGBColor(225, 110, 110)),
];

/// One grid: its title, row labels, column labels (h/Δx) and a row of the chart per cell.
pub struct ChartPanel<'a> {
    /// Title above the grid.
    pub title: String,
    /// One label per grid row.
    pub rows: Vec<String>,
    /// The h/Δx of each column.
    pub columns: Vec<f64>,
    /// `cells[row][column]`, none where not computed.
    pub cells: Vec<Vec<Option<&'a ChooseRow>>>,
}

/// The chart figure: panels side by side.
pub struct ChooseFigure<'a> {
    panels: Vec<ChartPanel<'a>>,
    title: String,
}

impl<'a> ChooseFigure<'a> {
    /// The figure of `panels` under `title`.
    pub fn new(title: String, panels: Vec<ChartPanel<'a>>) -> Self {
        ChooseFigure { panels, title }
    }

    fn grid_rows(&self) -> usize {
        self.panels.iter().map(|p| p.rows.len()).max().unwrap_or(1)
    }
}

/// Nominal height of a grid row and width of a column, in pixels.
const ROW: f64 = 17.0;
const COL: f64 = 38.0;
/// Width of the row labels.
const LABELS: f64 = 205.0;

impl Figure for ChooseFigure<'_> {
    fn name(&self) -> &str {
        "choice chart"
    }

    fn size(&self) -> (u32, u32) {
        let w: f64 = self
            .panels
            .iter()
            .map(|p| LABELS + COL * p.columns.len() as f64 + 30.0)
            .sum();
        let h = 40.0 + 60.0 + ROW * self.grid_rows() as f64 + 70.0;
        (w.max(900.0) as u32, h as u32)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let root = titled_area(root, &self.title, 16.0, s, self.name())?;
        let px = |x: f64| (x * s).round() as i32;
        let small = font(10.0, s);
        let cell_text = font(9.0, s);
        let mut x0 = 10.0;
        for p in &self.panels {
            let top = 45.0;
            root.draw_text(
                &p.title,
                &font(13.0, s).into_text_style(&root),
                (px(x0), px(top - 38.0)),
            )
            .map_err(&e)?;
            let gx = x0 + LABELS;
            for (j, c) in p.columns.iter().enumerate() {
                let style = small
                    .clone()
                    .into_text_style(&root)
                    .pos(Pos::new(HPos::Center, VPos::Bottom));
                root.draw_text(
                    &format!("{c}"),
                    &style,
                    (px(gx + COL * (j as f64 + 0.5)), px(top - 4.0)),
                )
                .map_err(&e)?;
            }
            for (i, label) in p.rows.iter().enumerate() {
                let y = top + ROW * i as f64;
                let style = small
                    .clone()
                    .into_text_style(&root)
                    .pos(Pos::new(HPos::Right, VPos::Center));
                root.draw_text(label, &style, (px(gx - 6.0), px(y + ROW / 2.0)))
                    .map_err(&e)?;
                for (j, cell) in p.cells[i].iter().enumerate() {
                    let Some(r) = cell else { continue };
                    let x = gx + COL * j as f64;
                    root.draw(&Rectangle::new(
                        [(px(x), px(y)), (px(x + COL) - 1, px(y + ROW) - 1)],
                        colour(r).filled(),
                    ))
                    .map_err(&e)?;
                    let text = r.max_courant.map_or("–".into(), |c| format!("{c:.2}"));
                    let style = cell_text
                        .clone()
                        .into_text_style(&root)
                        .pos(Pos::new(HPos::Center, VPos::Center));
                    root.draw_text(&text, &style, (px(x + COL / 2.0), px(y + ROW / 2.0)))
                        .map_err(&e)?;
                }
            }
            let bottom = top + ROW * p.rows.len() as f64;
            root.draw_text(
                "h/Δx (cell: largest stable Courant number c·Δt/h at s = 0)",
                &small.clone().into_text_style(&root),
                (px(gx), px(bottom + 6.0)),
            )
            .map_err(&e)?;
            x0 += LABELS + COL * p.columns.len() as f64 + 30.0;
        }
        let ly = 45.0 + ROW * self.grid_rows() as f64 + 30.0;
        let mut lx = 10.0 + LABELS;
        for (label, c) in LEGEND {
            root.draw(&Rectangle::new(
                [(px(lx), px(ly)), (px(lx + 24.0), px(ly + 14.0))],
                c.filled(),
            ))
            .map_err(&e)?;
            root.draw_text(
                label,
                &small.clone().into_text_style(&root),
                (px(lx + 30.0), px(ly + 1.0)),
            )
            .map_err(&e)?;
            lx += 40.0 + 6.5 * label.len() as f64;
        }
        Ok(())
    }
}
