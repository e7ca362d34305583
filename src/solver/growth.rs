//! Measuring an exponential growth rate from a mode's amplitude history.
//!
//! The fit is least squares of `ln|A(t)|` against t over the window in which the mode is
//! established and still linear: from the first sample with `|A| ≥ 4 A0` (past the start-up,
//! where a seeded eigenmode of the semi-discrete system still carries the time-discrete
//! mismatch) to the last sample with `|A| ≤ A_max`, a small fraction of Δx (nonlinear terms are
//! of relative size `(A/Δx)²`).

/// A fitted growth rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrowthFit {
    /// The fitted rate γ (units 1/time).
    pub rate: f64,
    /// Start of the window.
    pub t_start: f64,
    /// End of the window.
    pub t_end: f64,
    /// Samples in the window.
    pub samples: usize,
}

/// Fits `ln|A| = c + γ t` over the window `4 A0 ≤ |A| ≤ a_max`; `None` with fewer than 3
/// samples in it (the mode did not grow enough).
pub fn fit_growth(history: &[(f64, f64)], a0: f64, a_max: f64) -> Option<GrowthFit> {
    let first = history
        .iter()
        .position(|&(_, a)| a.abs() >= 4.0 * a0.abs())?;
    let last = history.iter().rposition(|&(_, a)| a.abs() <= a_max)?;
    if last < first + 2 {
        return None;
    }
    let w = &history[first..=last];
    let n = w.len() as f64;
    let mt = w.iter().map(|p| p.0).sum::<f64>() / n;
    let my = w.iter().map(|p| p.1.abs().ln()).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for &(t, a) in w {
        sxy += (t - mt) * (a.abs().ln() - my);
        sxx += (t - mt) * (t - mt);
    }
    Some(GrowthFit {
        rate: sxy / sxx,
        t_start: w[0].0,
        t_end: w[w.len() - 1].0,
        samples: w.len(),
    })
}
