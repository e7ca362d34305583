//! Confirmation of the analysis: growth rates and onset.

use super::*;

/// Own growth rate of the fastest commensurate mode of the block: `√(−min ω²)`.
fn own_block_gamma(kern: KernelName, dim: usize, q: f64, cells: usize, s: f64) -> f64 {
    let (lo, _) = block_spectrum(&kernel(kern, dim), dim, q, cells, s);
    (-lo).max(0.0).sqrt()
}

/// The leapfrog's growth rate `ln λ / Δt`, `λ = x + √(x² − 1)`, `x = 1 + γ²Δt²/2`.
fn own_leapfrog_rate(gamma: f64, dt: f64) -> f64 {
    let x = 1.0 + 0.5 * gamma * gamma * dt * dt;
    (x + (x * x - 1.0).sqrt()).ln() / dt
}

/// Under tension s = 0.2 at q = 1.1 the blocks are tensile-unstable. The default step is
/// `0.05/max(γ, ω_max)`, so the leapfrog's own relative deviation is `γ²Δt²/24 ≤ 1.04e-4` and the
/// fit's window spans ≈ 6.6 e-folds: with the start-up transient and the other modes (seeded at
/// round-off) the error stays far under 1 %, the claim's tolerance (the analysis' rate is the
/// semi-discrete one; 1 % is what the claim states for "matches"). The predicted γ must be the own lattice sums' to
/// 1e-12 relative: both sum the same ≲ 50 shells of f64 terms (≈ 1e-15 each) and
/// differ only in summation order and kernel path (≤ 1e-14 relative), amplified by the
/// cancellation in ω² = (1 + 2s)a − s b by at most ~100 here.
#[test]
fn growth_rates_in_a_periodic_chain_and_square_block_match_the_analysis_within_one_percent() {
    let (q, s) = (1.1, 0.2);
    for kern in [
        KernelName::CubicSpline,
        KernelName::WendlandC2,
        KernelName::QuinticSpline,
    ] {
        for (lattice, cells) in [(LatticeName::Chain, 20), (LatticeName::Square, 10)] {
            let r: ConfirmResult =
                confirm(&ConfirmSpec::fluid(kern, lattice, q, cells), s).expect("confirm runs");
            let own = own_block_gamma(kern, lattice.dim(), q, cells, s);
            let err = r.relative_error.expect("an unstable mode");
            eprintln!(
                "{kern:?} {lattice:?}: γ predicted {:.6} (own {own:.6}), measured {:.6}, \
                 error {err:.2e}, {} steps",
                r.predicted_growth_rate, r.measured_growth_rate, r.steps
            );
            assert!(
                own > 0.0,
                "{kern:?} {lattice:?}: the block must be unstable"
            );
            assert!(
                (r.predicted_growth_rate - own).abs() <= 1e-12 * own,
                "{kern:?} {lattice:?}: predicted {} vs own {own}",
                r.predicted_growth_rate
            );
            assert!(err < 1e-2, "{kern:?} {lattice:?}: relative error {err:e}");
        }
    }
}

/// With an explicit step the solver grows the mode at the leapfrog's `ln λ/Δt`, not at γ. The
/// fit reproduces it to 1e-4: the seeded state differs from the leapfrog's growing eigenvector
/// by O(γ²Δt²), which excites the decaying partner `λ⁻¹` that has decayed by `λ⁻²ⁿ` ≤ e⁻²·⁸ at
/// the window's start (4 A0) and keeps falling, and nonlinear terms are (1e-4)² small. The
/// deviation γ − ln λ/Δt = γ³Δt²/24 (1 + O(γ²Δt²)) then scales with Δt²: the measured ratio
/// between γΔt = 0.4 and 0.2 must be the closed form's (≈ 3.95) to 3 %. The deviations are
/// ≈ 6.6e-3 γ and 1.7e-3 γ, so 3 % on their ratio requires the fit to be good to ≈ 4e-5 at
/// γΔt = 0.2, tighter than the 1e-4 of the first claim: the claim's budget, not a consequence.
/// The step must keep the stable modes inside the leapfrog's limit ω_max Δt < 2 (asserted).
#[test]
fn measured_growth_is_the_leapfrogs_time_discrete_rate_and_its_error_shrinks_as_dt_squared() {
    let (q, s, cells) = (1.1, 0.2, 20);
    let kern = KernelName::CubicSpline;
    let gamma = own_block_gamma(kern, 1, q, cells, s);
    let (_, w2max) = block_spectrum(&kernel(kern, 1), 1, q, cells, s);
    let mut deviation = Vec::new();
    let mut closed = Vec::new();
    for gdt in [0.4, 0.2] {
        let dt = gdt / gamma;
        // The stable modes must stay within the leapfrog's limit ω Δt < 2.
        assert!(w2max.sqrt() * dt < 2.0, "ω_max Δt = {}", w2max.sqrt() * dt);
        let spec = ConfirmSpec {
            dt: Some(dt),
            ..ConfirmSpec::fluid(kern, LatticeName::Chain, q, cells)
        };
        let r = confirm(&spec, s).expect("confirm runs");
        let leap = own_leapfrog_rate(gamma, dt);
        let rel = (r.measured_growth_rate - leap).abs() / leap;
        eprintln!(
            "γΔt = {gdt}: γ = {gamma:.6}, ln λ/Δt = {leap:.6}, measured {:.6} (rel. {rel:.2e})",
            r.measured_growth_rate
        );
        assert!(rel < 1e-4, "γΔt = {gdt}: measured vs ln λ/Δt: {rel:e}");
        deviation.push(gamma - r.measured_growth_rate);
        closed.push(gamma - leap);
    }
    let (measured, expected) = (deviation[0] / deviation[1], closed[0] / closed[1]);
    eprintln!("deviation ratio: measured {measured:.4}, closed form {expected:.4}");
    assert!(
        (measured / expected - 1.0).abs() < 0.03,
        "deviation ratio {measured} vs {expected}"
    );
}

/// On the chain at fixed k, `ω² = (1 + 2s) a − s b` is linear in s, so `γ² = s(b − 2a) − a`
/// and the onset is `s* = a/(b − 2a)` (checked against own lattice sums to 1e-10, a sum of a
/// few f64 shells with one cancellation). At the default step the measured γ² carries the
/// leapfrog's relative deviation `−γ²Δt²/12 ≤ 2e-4` and the fit's error: a deviation of the
/// same relative size at every point only rescales the line and leaves its zero in place, so
/// the onset moves by the spread of the relative errors over the 0.1 s* lever arm, ≲ 1e-2 s*
/// even if they spread by 1e-3. 2 % is the claim's budget.
#[test]
fn simulated_onset_of_the_cubic_spline_chain_is_within_two_percent_of_the_predicted_stress() {
    let (q, cells) = (0.6, 20);
    let k = TAU * 9.0 / cells as f64;
    assert!((k - 0.9 * PI).abs() < 1e-15);
    let kern = kernel(KernelName::CubicSpline, 1);
    let disp = LatticeDispersion::new(&kern, &Lattice::new(LatticeName::Chain), q).expect("sums");
    let (a, b) = disp.chain_modal(k);
    let predicted = a / (b - 2.0 * a);
    // Own onset from own lattice sums: D(s) = D(0) + s (D(1) − D(0)).
    let d0 = own_dynamical(&kern, 1, q, &[k, 0.0, 0.0], 0.0)[0][0];
    let d1 = own_dynamical(&kern, 1, q, &[k, 0.0, 0.0], 1.0)[0][0];
    let own = -d0 / (d1 - d0);
    assert!(
        (predicted - own).abs() <= 1e-10 * own.abs(),
        "analysis onset {predicted} vs own {own}"
    );
    let spec = ConfirmSpec {
        mode: Some([k, 0.0, 0.0]),
        ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, q, cells)
    };
    let points: Vec<(f64, f64)> = [1.1, 1.25, 1.5, 2.0]
        .iter()
        .map(|f| {
            let s = f * predicted;
            let r = confirm(&spec, s).expect("confirm runs");
            assert!(r.measured_growth_rate > 0.0, "s = {s}: no growth measured");
            (s, r.measured_growth_rate.powi(2))
        })
        .collect();
    let n = points.len() as f64;
    let ms = points.iter().map(|p| p.0).sum::<f64>() / n;
    let mg = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - ms) * (p.1 - mg)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - ms).powi(2)).sum();
    let slope = sxy / sxx;
    let onset = ms - mg / slope;
    let rel = (onset - predicted).abs() / predicted.abs();
    eprintln!(
        "chain onset: predicted s* = {predicted:.6} (own {own:.6}), simulated {onset:.6}, \
         error {rel:.2e}; slope {slope:.5} vs b − 2a = {:.5}",
        b - 2.0 * a
    );
    assert!(predicted > 0.0, "onset in tension expected: {predicted}");
    assert!(rel < 0.02, "simulated onset {onset} vs {predicted}");
}

/// On the square lattice the fluid's onset is exactly s = 0: at the zone boundary k = (π, 0)
/// every `sin(k·x_j)` vanishes, so the density term M1(k) = 0 and `D(k) = −s M2(k)` — both
/// branches are linear through zero (checked here on own lattice sums), and the transverse one
/// is unstable for s > 0. The sweep across it must find the simulated onset within 2 % of the
/// swept span of zero (the relative target has no meaning at zero).
#[test]
fn the_square_lattice_fluid_goes_unstable_at_zero_stress_in_analysis_and_simulation() {
    let (q, cells) = (1.2, 10);
    let kern = kernel(KernelName::CubicSpline, 2);
    let k = [PI, 0.0, 0.0];
    let d0 = own_dynamical(&kern, 2, q, &k, 0.0);
    let d1 = own_dynamical(&kern, 2, q, &k, 1.0);
    assert!(
        d0.iter().flatten().all(|x| x.abs() < 1e-12),
        "D(π, 0) at s = 0: {d0:?}"
    );
    assert!(
        d1[1][1] < 0.0,
        "the transverse branch must soften in tension: {d1:?}"
    );
    let (lo, hi) = (-0.02, 0.05);
    let sw = sphstab::confirm::sweep_stress(
        &ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Square, q, cells),
        &[lo, 0.0, 0.01, 0.02, 0.035, hi],
    )
    .expect("runs");
    let (p, s) = (
        sw.predicted_onset.expect("an onset in the sweep"),
        sw.simulated_onset.expect("a simulated onset"),
    );
    assert!(p.abs() < 1e-12, "predicted {p}");
    assert!(
        (s - p).abs() < 0.02 * (hi - lo),
        "simulated {s}, predicted {p}"
    );
}
