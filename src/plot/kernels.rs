//! The kernel figure: W, W', W'' of every kernel in 1D against q, and the interaction strength
//! |A_IJ| = Vol_I Vol_J |∇W| of a particle pair against their separation (Swegle's "area vector",
//! whose magnitude peaks at the inflection point of W: past it, pulling two particles apart
//! weakens the force between them, which is the source of the tensile instability).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    Axes, Figure, PlotError, draw_err, draw_legend, font, kernel_colour, line_chart, plain, tick1,
};
use crate::kernel::{Kernel, KernelName};

/// W, W', W'' and |A_IJ| of every kernel in one dimension.
pub struct KernelFigure {
    kernels: Vec<Kernel>,
}

impl KernelFigure {
    /// The figure for every kernel in 1D.
    pub fn one_d() -> Self {
        KernelFigure {
            kernels: KernelName::ALL
                .iter()
                .map(|&n| Kernel::new(n, 1).expect("1D exists"))
                .collect(),
        }
    }
}

/// Samples per curve.
const SAMPLES: usize = 601;
/// Largest q drawn (the widest support).
const Q_MAX: f64 = 3.0;

/// One panel: a title, a y-axis label and the function of (kernel, q) drawn.
struct Panel {
    title: &'static str,
    y_label: &'static str,
    f: fn(&Kernel, f64) -> f64,
}

const PANELS: [Panel; 3] = [
    Panel {
        title: "(a) kernel W(q), 1D",
        y_label: "W  [1/h]",
        f: Kernel::w,
    },
    Panel {
        title: "(b) slope W'(q), 1D",
        y_label: "dW/dr  [1/h²]",
        f: Kernel::dw,
    },
    Panel {
        title: "(c) curvature W''(q), 1D",
        y_label: "d²W/dr²  [1/h³]",
        f: Kernel::d2w,
    },
];

impl Figure for KernelFigure {
    fn name(&self) -> &str {
        "kernels"
    }

    fn size(&self) -> (u32, u32) {
        (1400, 1000)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        root.fill(&WHITE).map_err(&e)?;
        let areas = root.split_evenly((2, 2));
        for (panel, area) in PANELS.iter().zip(&areas) {
            self.draw_function(panel, area, s, panel.title.starts_with("(a)"))?;
        }
        self.draw_interaction(&areas[3], s)
    }
}

fn qs() -> impl Iterator<Item = f64> + Clone {
    (0..SAMPLES).map(|i| Q_MAX * i as f64 / (SAMPLES - 1) as f64)
}

impl KernelFigure {
    fn draw_function<DB: DrawingBackend>(
        &self,
        panel: &Panel,
        area: &DrawingArea<DB, Shift>,
        s: f64,
        legend: bool,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let values: Vec<f64> = self
            .kernels
            .iter()
            .flat_map(|k| qs().map(move |q| (panel.f)(k, q)))
            .collect();
        let lo = values.iter().copied().fold(0.0_f64, f64::min);
        let hi = values.iter().copied().fold(0.0_f64, f64::max);
        let pad = 0.06 * (hi - lo);
        let axes = Axes {
            x: 0.0..Q_MAX,
            y: (lo - pad)..(hi + pad),
            x_desc: "q = r/h",
            y_desc: panel.y_label,
            x_fmt: &plain,
            y_fmt: &tick1,
            text: 15.0,
        };
        let mut chart = line_chart(area, panel.title, 20.0, &axes, s, self.name())?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, 0.0), (Q_MAX, 0.0)],
                BLACK.mix(0.4).stroke_width(s as u32),
            ))
            .map_err(&e)?;
        for k in &self.kernels {
            let c = kernel_colour(k.name());
            let style = c.stroke_width((2.0 * s) as u32);
            let series = chart
                .draw_series(LineSeries::new(qs().map(|q| (q, (panel.f)(k, q))), style))
                .map_err(&e)?;
            if legend {
                series.label(k.name().as_str()).legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + (26.0 * s) as i32, y)],
                        c.stroke_width((3.0 * s) as u32),
                    )
                });
            }
        }
        if legend {
            draw_legend(
                &mut chart,
                SeriesLabelPosition::UpperRight,
                15.0,
                s,
                self.name(),
            )?;
        }
        Ok(())
    }

    /// |A_IJ| / max|A_IJ| against r/h with each maximum (at the inflection point q*) marked.
    fn draw_interaction<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), PlotError> {
        let e = draw_err(self.name());
        let axes = Axes {
            x: 0.0..Q_MAX,
            y: 0.0..1.12,
            x_desc: "separation r/h",
            y_desc: "|A_IJ| / max |A_IJ|",
            x_fmt: &plain,
            y_fmt: &tick1,
            text: 15.0,
        };
        let mut chart = line_chart(
            area,
            "(d) pair interaction |A_IJ| = V_I V_J |∇W| (scaled to max 1), 1D",
            20.0,
            &axes,
            s,
            self.name(),
        )?;
        for k in &self.kernels {
            let c = kernel_colour(k.name());
            let q_star = k.q_max_gradient().value();
            let peak = k.dw(q_star).abs();
            chart
                .draw_series(LineSeries::new(
                    qs().map(|q| (q, k.dw(q).abs() / peak)),
                    c.stroke_width((2.0 * s) as u32),
                ))
                .map_err(&e)?;
            chart
                .draw_series(DashedLineSeries::new(
                    [(q_star, 0.0), (q_star, 1.0)],
                    (6.0 * s) as u32,
                    (4.0 * s) as u32,
                    c.stroke_width(s as u32),
                ))
                .map_err(&e)?;
            chart
                .draw_series([Circle::new((q_star, 1.0), (6.0 * s) as i32, c.filled())])
                .map_err(&e)?;
        }
        let note = font(15.0, s);
        for (i, line) in [
            "dots: maximum of |A_IJ|, at the",
            "inflection point q* of W (W'' = 0).",
            "Past q* the pair force weakens as",
            "the particles separate: in tension",
            "(σ W'' > 0) they clump, the paper's",
            "tensile instability.",
        ]
        .iter()
        .enumerate()
        {
            chart
                .draw_series([Text::new(
                    *line,
                    (1.75, 0.92 - 0.065 * i as f64),
                    note.clone(),
                )])
                .map_err(&e)?;
        }
        Ok(())
    }
}
