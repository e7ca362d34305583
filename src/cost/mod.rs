//! Work-precision studies: what each digit of accuracy costs in wall time.
//!
//! Each study is a [`WorkPrecision`]: one [`Curve`] per method, each point a setting of the
//! method's accuracy knob (k-sample count, Δt, resolution, neighbour number), its median wall
//! time and its error against an independent reference. [`Curve::falls_with_knob`] checks
//! what theory promises: the error does not rise as the knob buys accuracy (above the
//! round-off or fit floor the study states).
//!
//! - [`analysis`]: growth rate and onset stress against k-sample count and method;
//! - [`solver`]: measured growth rate against Δt and resolution, the leapfrog's energy error;
//! - [`kernels`]: SPH interpolation and gradient error of each kernel against neighbour number.

pub mod analysis;
pub mod kernels;
pub mod solver;

use std::time::Instant;

use serde::Serialize;

/// One setting of a method's accuracy knob.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WorkPoint {
    /// The knob's value (k-sample count, Δt, cells, neighbour number).
    pub knob: f64,
    /// Median wall time of the computation, seconds.
    pub seconds: f64,
    /// Error against the study's reference (absolute or relative, as the study states).
    pub error: f64,
}

/// One method's work-precision curve, points in the order the knob buys accuracy.
#[derive(Clone, Debug, Serialize)]
pub struct Curve {
    /// Method label (legend and CSV).
    pub method: String,
    /// The points, from the cheapest setting to the most accurate.
    pub points: Vec<WorkPoint>,
}

impl Curve {
    /// Whether the error never rises along the curve, except below `floor` (the round-off or
    /// fit level the study states, where the error is noise) and by at most the relative
    /// `slack` (for errors measured by fitting a simulation).
    pub fn falls_with_knob(&self, floor: f64, slack: f64) -> bool {
        self.points.windows(2).all(|w| {
            let (a, b) = (w[0].error, w[1].error);
            b.is_finite() && (b <= a * (1.0 + slack) || b <= floor)
        })
    }
}

/// A work-precision study: the curves of every method on one problem.
#[derive(Clone, Debug, Serialize)]
pub struct WorkPrecision {
    /// File stem of the CSV and figure.
    pub name: String,
    /// Figure title and report heading.
    pub title: String,
    /// What the knob is (axis label and CSV column meaning).
    pub knob: String,
    /// What the error is (axis label).
    pub error: String,
    /// The reference the errors are taken against.
    pub reference: String,
    /// One curve per method.
    pub curves: Vec<Curve>,
    /// The error level below which a curve is noise (round-off of the reference, the fit's
    /// floor): [`Curve::falls_with_knob`]'s `floor`.
    pub floor: f64,
    /// The relative rise a measured (fitted) error may show: [`Curve::falls_with_knob`]'s
    /// `slack`.
    pub slack: f64,
    /// The order `p` theory gives (error ∝ knob^±p), checked by [`Self::observed_order`].
    pub order: Option<f64>,
}

impl WorkPrecision {
    /// Whether every curve falls with its knob (above [`Self::floor`], within [`Self::slack`]).
    pub fn falls_with_knob(&self) -> bool {
        self.curves
            .iter()
            .all(|c| c.falls_with_knob(self.floor, self.slack))
    }

    /// The order `|ln(e_a/e_b) / ln(knob_b/knob_a)|` of each curve's finest pair of
    /// consecutive points whose finer error is still ten times the floor (`None` where no
    /// pair is).
    pub fn observed_order(&self) -> Vec<Option<f64>> {
        self.curves
            .iter()
            .map(|c| {
                c.points
                    .windows(2)
                    .rfind(|w| w[1].error >= 10.0 * self.floor)
                    .map(|w| ((w[0].error / w[1].error).ln() / (w[1].knob / w[0].knob).ln()).abs())
            })
            .collect()
    }

    /// CSV with the header `method,knob,seconds,error`.
    pub fn csv(&self) -> String {
        let mut s = String::from("method,knob,seconds,error\n");
        for c in &self.curves {
            for p in &c.points {
                s += &format!("{},{},{:e},{:e}\n", c.method, p.knob, p.seconds, p.error);
            }
        }
        s
    }
}

/// Median wall time of `repeat` runs of `f` (at least one), and the last run's result.
pub fn timed<T>(repeat: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::with_capacity(repeat.max(1));
    let mut last = None;
    for _ in 0..repeat.max(1) {
        let t = Instant::now();
        last = Some(std::hint::black_box(f()));
        times.push(t.elapsed().as_secs_f64());
    }
    (median(&mut times), last.expect("at least one run"))
}

/// The median of `t` (the upper one of an even count), sorting `t` in place.
pub fn median(t: &mut [f64]) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// One curve per `(method, label)` of `cases`, each point the median wall time (one run) and
/// error of `run(method, knob)` over `knobs`.
pub fn curves_over<M: Copy, E>(
    cases: &[(M, &str)],
    knobs: &[f64],
    run: impl Fn(M, f64) -> Result<f64, E>,
) -> Result<Vec<Curve>, E> {
    cases
        .iter()
        .map(|&(method, label)| {
            let points = knobs
                .iter()
                .map(|&knob| {
                    let (seconds, error) = timed(1, || run(method, knob));
                    Ok(WorkPoint {
                        knob,
                        seconds,
                        error: error?,
                    })
                })
                .collect::<Result<_, E>>()?;
            Ok(Curve {
                method: label.into(),
                points,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(errors: &[f64]) -> Curve {
        Curve {
            method: "m".into(),
            points: errors
                .iter()
                .enumerate()
                .map(|(i, &error)| WorkPoint {
                    knob: i as f64,
                    seconds: 1.0,
                    error,
                })
                .collect(),
        }
    }

    #[test]
    fn monotonicity_check_catches_a_rise_above_the_floor() {
        assert!(curve(&[1.0, 0.1, 0.01]).falls_with_knob(0.0, 0.0));
        assert!(!curve(&[1.0, 0.1, 0.2]).falls_with_knob(0.0, 0.0));
        assert!(curve(&[1.0, 1e-15, 3e-15]).falls_with_knob(1e-14, 0.0));
        assert!(curve(&[1.0, 0.1, 0.105]).falls_with_knob(0.0, 0.1));
        assert!(!curve(&[1.0, f64::NAN]).falls_with_knob(1.0, 0.0));
    }
}
