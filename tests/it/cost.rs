//! The work-precision studies (`sphstab cost`): every curve's error falls as its knob buys
//! accuracy, and the orders theory gives are observed.

use sphstab::cost::WorkPrecision;
use sphstab::cost::analysis::{growth_study, onset_study};
use sphstab::cost::solver::{dt_study, energy_study, resolution_study};

fn assert_monotone(s: &WorkPrecision) {
    for c in &s.curves {
        assert!(
            c.falls_with_knob(s.floor, s.slack),
            "{}: {} does not fall with {}: {:?}",
            s.name,
            c.method,
            s.knob,
            c.points
        );
        assert!(
            c.points
                .iter()
                .all(|p| p.seconds > 0.0 && p.error.is_finite())
        );
    }
}

/// Nested k grids: the sampled onset converges to the exact one as (π/N)² (the onset is the
/// k → 0 limit), every method to the same digits (they evaluate the same D(k)).
#[test]
fn onset_error_falls_as_n_squared_for_every_method() {
    let s = onset_study(true).unwrap();
    assert_monotone(&s);
    for o in s.observed_order() {
        let o = o.unwrap();
        assert!((o - 2.0).abs() < 0.05, "order {o}");
    }
    let last: Vec<f64> = s
        .curves
        .iter()
        .map(|c| c.points.last().unwrap().error)
        .collect();
    for e in &last {
        // Closed form and linearisation agree to ~1e-14 in D(k); the errors here are ~1e-2.
        assert!((e - last[0]).abs() <= 1e-9 * last[0], "{last:?}");
    }
}

#[test]
fn growth_rate_error_falls_with_the_k_resolution() {
    let s = growth_study(true).unwrap();
    assert_monotone(&s);
    // Quick: N ≤ 64; the error must have fallen by at least 10× from N = 2.
    for c in &s.curves {
        assert!(c.points.last().unwrap().error * 10.0 < c.points[0].error);
    }
}

/// The leapfrog: the measured rate's error and the energy error fall as Δt².
#[test]
fn solver_errors_fall_as_dt_squared() {
    for s in [dt_study(true).unwrap(), energy_study(true).unwrap()] {
        assert_monotone(&s);
        for o in s.observed_order() {
            let o = o.unwrap();
            assert!((o - 2.0).abs() < 0.1, "{}: order {o}", s.name);
        }
    }
}

#[test]
fn fastest_growth_converges_with_the_block_size() {
    let s = resolution_study(true).unwrap();
    assert_monotone(&s);
    let (measured, predicted) = (&s.curves[0], &s.curves[1]);
    for (m, p) in measured.points.iter().zip(&predicted.points) {
        // The solver measures the block's fastest rate to the fit's ~1e-5 relative.
        assert!((m.error - p.error).abs() < 2e-4, "{m:?} {p:?}");
    }
}
