//! Work-precision figures: a study's error against wall time and against its accuracy knob,
//! both log-log, one line per method.

use plotters::prelude::SeriesLabelPosition;

use super::lines::{LinesFigure, Panel, Series, Style};
use crate::cost::WorkPrecision;

/// The figure of one study: error against median wall time (left) and against the knob.
pub fn work_precision_figure(study: &WorkPrecision) -> LinesFigure {
    let series = |x: &dyn Fn(&crate::cost::WorkPoint) -> f64| {
        study
            .curves
            .iter()
            .map(|c| Series {
                label: c.method.clone(),
                points: c.points.iter().map(|p| (x(p), p.error)).collect(),
                style: Style::LineAndPoints,
            })
            .collect()
    };
    let panel = |caption: &str, x_desc: &str, series| Panel {
        caption: caption.into(),
        x_desc: x_desc.into(),
        y_desc: study.error.clone(),
        log_x: true,
        log_y: true,
        series,
        legend: SeriesLabelPosition::UpperRight,
    };
    LinesFigure {
        name: study.name.clone(),
        title: study.title.clone(),
        panels: vec![
            panel(
                "error against cost",
                "median wall time [s]",
                series(&|p| p.seconds),
            ),
            panel("error against the knob", &study.knob, series(&|p| p.knob)),
        ],
    }
}
