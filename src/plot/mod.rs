//! plotters figures, one module per kind of figure. Every figure is drawn twice from the same
//! code: a PNG at twice the nominal size (plotters does not anti-alias lines) and an SVG at the
//! nominal size, both with the embedded DejaVu Sans font so that they are identical on every
//! machine, and both written atomically.

pub mod choose;
pub mod confirm;
pub mod kernels;
pub mod lines;
pub mod map;
pub mod modes;
pub mod onset;
pub mod pairing;
pub mod rings;
pub mod work_precision;

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::io::{OutputError, write_atomic, write_with};
use crate::kernel::KernelName;

/// The font family every figure uses (DejaVu Sans, embedded).
pub const FONT: &str = "sans-serif";

/// A figure that could not be drawn or saved.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed while drawing.
    #[error("drawing {figure} failed: {message}")]
    Draw { figure: String, message: String },
    /// The file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Converts a plotters error into a [`PlotError`] naming the figure.
pub fn draw_err<E: std::fmt::Display>(figure: &str) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw {
        figure: figure.to_string(),
        message: e.to_string(),
    }
}

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for (style, bytes) in [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
            (FontStyle::Italic, dejavu::sans::oblique()),
        ] {
            // The embedded font is valid by construction: a failure is a packaging bug.
            plotters::style::register_font(FONT, style, bytes)
                .unwrap_or_else(|_| panic!("embedded DejaVu font"));
        }
    });
}

/// A figure drawable on any plotters backend at a given scale (1 = nominal size).
pub trait Figure {
    /// Short name used in error messages.
    fn name(&self) -> &str;
    /// Nominal size in pixels (the SVG's size; the PNG is twice as large).
    fn size(&self) -> (u32, u32);
    /// Draws the figure; font sizes and line widths are multiplied by `scale`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        scale: f64,
    ) -> Result<(), PlotError>;
}

/// Writes `stem.png` (2× size) and `stem.svg` (1×) atomically; returns the paths written.
pub fn save(fig: &impl Figure, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    register_fonts();
    let (w, h) = fig.size();
    let png = stem.with_extension("png");
    write_with(&png, |tmp| {
        let root = BitMapBackend::new(tmp, (2 * w, 2 * h)).into_drawing_area();
        fig.draw(&root, 2.0)?;
        root.present().map_err(draw_err(fig.name()))
    })?;
    let svg = stem.with_extension("svg");
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        fig.draw(&root, 1.0)?;
        root.present().map_err(draw_err(fig.name()))?;
    }
    write_atomic(&svg, text.as_bytes())?;
    Ok(vec![png, svg])
}

/// A font of `size` nominal points scaled by `scale`.
pub fn font(size: f64, scale: f64) -> TextStyle<'static> {
    (FONT, size * scale).into_font().into()
}

/// The colour of each kernel in every figure (Okabe–Ito palette, safe for colour-blind readers).
pub fn kernel_colour(k: KernelName) -> RGBColor {
    match k {
        KernelName::CubicSpline => RGBColor(0, 0, 0),
        KernelName::QuarticSpline => RGBColor(230, 159, 0),
        KernelName::QuinticSpline => RGBColor(86, 180, 233),
        KernelName::WendlandC2 => RGBColor(0, 158, 115),
        KernelName::WendlandC4 => RGBColor(0, 114, 178),
        KernelName::WendlandC6 => RGBColor(213, 94, 0),
        // Not among the figures' kernels (`KernelName::ALL`): grey.
        KernelName::WendlandC8 | KernelName::Wendland { .. } | KernelName::File(_) => {
            RGBColor(120, 120, 120)
        }
        KernelName::Gaussian => RGBColor(204, 121, 167),
    }
}

/// The chart type of every figure: f64 on both axes.
pub type Chart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The axes of a line chart: ranges, descriptions, tick formatters and the tick font size.
pub struct Axes<'a> {
    /// x range.
    pub x: std::ops::Range<f64>,
    /// y range.
    pub y: std::ops::Range<f64>,
    /// x description.
    pub x_desc: &'a str,
    /// y description.
    pub y_desc: &'a str,
    /// x tick labels.
    pub x_fmt: &'a dyn Fn(&f64) -> String,
    /// y tick labels.
    pub y_fmt: &'a dyn Fn(&f64) -> String,
    /// Tick font size (nominal points; descriptions are one point larger).
    pub text: f64,
}

/// A line chart on `area` in the figures' common layout: caption, margins and label areas
/// sized from the fonts, no minor grid lines.
pub fn line_chart<'a, DB: DrawingBackend + 'a>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    caption_size: f64,
    axes: &Axes<'_>,
    s: f64,
    figure: &str,
) -> Result<Chart<'a, DB>, PlotError> {
    let e = draw_err(figure);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, font(caption_size, s))
        .margin((10.0 * s) as i32)
        .x_label_area_size((3.3 * axes.text * s) as i32)
        .y_label_area_size((4.6 * axes.text * s) as i32)
        .build_cartesian_2d(axes.x.clone(), axes.y.clone())
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .x_label_formatter(axes.x_fmt)
        .y_label_formatter(axes.y_fmt)
        .label_style(font(axes.text, s))
        .axis_desc_style(font(axes.text + 1.0, s))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(&e)?;
    Ok(chart)
}

/// Clears `root` to white and gives it the figure's title (font `size` points): the area below.
pub fn titled_area<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    size: f64,
    s: f64,
    figure: &str,
) -> Result<DrawingArea<DB, Shift>, PlotError> {
    let e = draw_err(figure);
    root.fill(&WHITE).map_err(&e)?;
    root.titled(title, font(size, s)).map_err(&e)
}

/// Plain tick labels (plotters' default form).
pub fn plain(v: &f64) -> String {
    format!("{v}")
}

/// Tick labels with three decimals.
pub fn three(v: &f64) -> String {
    format!("{v:.3}")
}

/// Draws the series labels of `chart` in the figures' common style (font `size` points,
/// translucent white box) at `position`.
pub fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
    size: f64,
    s: f64,
    figure: &str,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(font(size, s))
        .legend_area_size(((size + 15.0) * s) as i32)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
        .map_err(draw_err(figure))
}

/// A tick label with one decimal and no negative zero.
pub fn tick1(v: &f64) -> String {
    tick(*v)
}

/// A tick label with one decimal and no negative zero.
pub fn tick(v: f64) -> String {
    let s = format!("{v:.1}");
    if s == "-0.0" { "0.0".to_string() } else { s }
}
