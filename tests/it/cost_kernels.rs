//! Claims about the kernel-choice study (`sphstab::cost::kernels`): the SPH interpolant and
//! difference gradient it times are the sums they claim to be (against lattice sums and direct
//! double loops written here), its errors on the jittered lattice are the ones first-order
//! perturbation theory predicts, they fall with the neighbour number, and the choice table
//! reports what the curves say.

use std::f64::consts::TAU;
use std::sync::OnceLock;

use sphstab::cost::WorkPrecision;
use sphstab::cost::kernels::{
    JitteredLattice, KernelStudyError, NeighbourSum, StudyConfig, choice_table, h_over_dx_values,
    kernel_study, run_study,
};
use sphstab::kernel::{Kernel, KernelName};

fn kernel(name: KernelName) -> Kernel {
    Kernel::new(name, 2).expect("2D kernel")
}

/// The quick study, computed once for every test that reads it.
fn quick() -> &'static [WorkPrecision] {
    static STUDY: OnceLock<Vec<WorkPrecision>> = OnceLock::new();
    STUDY.get_or_init(|| kernel_study(true))
}

fn study<'a>(studies: &'a [WorkPrecision], name: &str) -> &'a WorkPrecision {
    studies
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("study {name} missing"))
}

/// Minimum-image separation `a − b` in a periodic box, written independently of the module
/// (which takes images from lattice offsets).
fn min_image(a: [f64; 2], b: [f64; 2], size: [f64; 2]) -> [f64; 2] {
    let mut d = [a[0] - b[0], a[1] - b[1]];
    for c in 0..2 {
        d[c] -= size[c] * (d[c] / size[c]).round();
    }
    d
}

#[test]
fn interpolant_of_a_constant_is_the_kernel_lattice_sum() {
    // A 16 × 16 box of spacing Δx = h/2 (8 h per side, more than twice the largest search
    // radius 3 h + 2√2 ε Δx) with a constant field c: ⟨c⟩_i = c Σ_j Δx² W(|x_i − x_j|), compared
    // (1) with a direct double loop over all particle pairs, minimum images taken here, on the
    // perfect and on a strongly jittered lattice (ε = 0.3, so the candidate margin matters), and
    // (2) on the perfect lattice, with the infinite-lattice sum Σ_{m,n} Δx² W(|(m,n)| Δx). Both are
    // sums of at most ~120 positive terms of size ≤ Δx² W(0), so they agree to a few ulps of the
    // sum; 1e-13 relative leaves a factor ~50 to the round-off.
    let c = 1.7;
    let dx = 0.5;
    for jitter in [0.0, 0.3] {
        let lattice = JitteredLattice::new(16, 16, dx, jitter, 11).unwrap();
        let size = lattice.box_size();
        let pos = lattice.positions();
        let f = vec![c; lattice.len()];
        for name in KernelName::ALL {
            let k = kernel(name);
            let sum = NeighbourSum::new(&k, &lattice, 1.0).unwrap();
            let interp = sum.interpolate(&f).unwrap();
            let mut pairs = 0usize;
            for (i, &xi) in pos.iter().enumerate() {
                let mut direct = 0.0;
                for &xj in pos {
                    let d = min_image(xi, xj, size);
                    let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                    if r < k.support() {
                        direct += dx * dx * c * k.w(r);
                        pairs += usize::from(r > 0.0);
                    }
                }
                assert!(
                    (interp[i] - direct).abs() <= 1e-13 * direct,
                    "{name} ε = {jitter}, particle {i}: {} against the double loop's {direct}",
                    interp[i]
                );
            }
            // The neighbour count is the double loop's, exactly.
            assert_eq!(
                sum.mean_neighbours(),
                pairs as f64 / lattice.len() as f64,
                "{name} ε = {jitter}: mean neighbour number"
            );
            if jitter == 0.0 {
                let m = (k.support() / dx).ceil() as i64;
                let mut lattice_sum = 0.0;
                for a in -m..=m {
                    for b in -m..=m {
                        let r = dx * ((a * a + b * b) as f64).sqrt();
                        if r < k.support() {
                            lattice_sum += dx * dx * c * k.w(r);
                        }
                    }
                }
                for (i, v) in interp.iter().enumerate() {
                    assert!(
                        (v - lattice_sum).abs() <= 1e-13 * lattice_sum,
                        "{name}, particle {i}: {v} against the lattice sum {lattice_sum}"
                    );
                }
            }
        }
    }
}

#[test]
fn difference_gradient_of_a_constant_is_exactly_zero() {
    // Every term carries f_j − f_i = 0 exactly, on any particle set: the result is 0.0, not
    // merely small (the kernel-gradient form Σ V_j f_j ∇W_ij would give c Σ V_j ∇W_ij ≠ 0 on the
    // jittered lattice).
    for jitter in [0.0, 0.2] {
        let lattice = JitteredLattice::new(16, 16, 0.5, jitter, 3).unwrap();
        let f = vec![-2.3; lattice.len()];
        for name in KernelName::ALL {
            let k = kernel(name);
            let g = NeighbourSum::new(&k, &lattice, 1.0)
                .unwrap()
                .gradient(&f)
                .unwrap();
            assert!(
                g.iter().all(|v| v[0] == 0.0 && v[1] == 0.0),
                "{name} ε = {jitter}: a constant's gradient is not exactly zero"
            );
        }
    }
}

#[test]
fn gradient_of_a_fourier_mode_on_the_perfect_lattice_is_its_lattice_sum() {
    // On the perfect lattice x_j = x_i − R, so for f = sin(k·x)
    //   ⟨∇f⟩_i = Σ_R Δx² [sin(k·x_i − k·R) − sin(k·x_i)] ∇W(R)
    //          = −cos(k·x_i) G(k),   G(k) = Σ_{R≠0} Δx² sin(k·R) ∇W(R),
    // because the cos(k·R) − 1 part is even in R and ∇W(R) odd. G is summed here over the
    // infinite lattice (lattice vectors, not particles). Wave vectors k = 2π(m/L_x, n/L_y) fit
    // the box; the last is near the lattice's zone boundary (where G is small). Each term's
    // round-off is a few ulps of Δx² |W'(R)|, so the two sums agree to ~1e-15 of
    // S = Σ_R Δx² |W'(R)|; the tolerance is 1e-12 S.
    let (nx, ny, dx) = (18usize, 16usize, 0.5);
    let lattice = JitteredLattice::new(nx, ny, dx, 0.0, 0).unwrap();
    let size = lattice.box_size();
    for (m, n) in [(1i64, 0i64), (1, 1), (2, 3), (7, 6)] {
        let kv = [TAU * m as f64 / size[0], TAU * n as f64 / size[1]];
        let f: Vec<f64> = lattice
            .positions()
            .iter()
            .map(|p| (kv[0] * p[0] + kv[1] * p[1]).sin())
            .collect();
        for name in KernelName::ALL {
            let k = kernel(name);
            let reach = (k.support() / dx).ceil() as i64;
            let (mut big_g, mut scale) = ([0.0; 2], 0.0);
            for a in -reach..=reach {
                for b in -reach..=reach {
                    let rv = [a as f64 * dx, b as f64 * dx];
                    let r = (rv[0] * rv[0] + rv[1] * rv[1]).sqrt();
                    if r > 0.0 && r < k.support() {
                        let s = dx * dx * (kv[0] * rv[0] + kv[1] * rv[1]).sin() * k.dw(r) / r;
                        big_g[0] += s * rv[0];
                        big_g[1] += s * rv[1];
                        scale += dx * dx * k.dw(r).abs();
                    }
                }
            }
            if m + n <= 2 {
                // A long wave: G ≈ −k Ŵ(k) is far from zero, so the comparison is not empty.
                let g_norm = big_g[0].hypot(big_g[1]);
                assert!(g_norm > 0.01 * scale, "{name}: |G| = {g_norm}, S = {scale}");
            }
            let g = NeighbourSum::new(&k, &lattice, 1.0)
                .unwrap()
                .gradient(&f)
                .unwrap();
            for (i, p) in lattice.positions().iter().enumerate() {
                let c = (kv[0] * p[0] + kv[1] * p[1]).cos();
                for d in 0..2 {
                    let expect = -c * big_g[d];
                    assert!(
                        (g[i][d] - expect).abs() <= 1e-12 * scale,
                        "{name} k = ({m}, {n}), particle {i}, component {d}: {} against {expect}",
                        g[i][d]
                    );
                }
            }
        }
    }
}

/// Simpson's rule on `[0, b]` with `n` (even) intervals.
fn simpson(b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = b / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(0.0) + inner + f(b)) * h / 3.0
}

/// First-order disorder constants of a 2D kernel (h = 1): `I₁ = ∫ W'² d²r` and
/// `J = ∫ [W'² + ½ (r W'' + W')²] d²r`, by Simpson's rule (the spline kinks cost O(step²),
/// ~1e-9 relative at 60 000 steps).
fn disorder_constants(k: &Kernel) -> (f64, f64) {
    let n = 60_000;
    let i1 = simpson(k.support(), n, |r| TAU * r * k.dw(r).powi(2));
    let j = simpson(k.support(), n, |r| {
        TAU * r * (k.dw(r).powi(2) + 0.5 * (r * k.d2w(r) + k.dw(r)).powi(2))
    });
    (i1, j)
}

/// The measured error over the first-order expectation `[e_theory² + e_perfect²]^½` for every
/// kernel at `h/Δx = eta` with jitter `eps` and seed `seed`: `(study, kernel, ratio)`.
fn disorder_ratios(eta: f64, eps: f64, seed: u64) -> Vec<(String, String, f64)> {
    let config = |jitter: f64| StudyConfig {
        h_over_dx: vec![eta],
        jitter,
        seed,
        repeat: 1,
        ..StudyConfig::full()
    };
    let jittered = run_study(&config(eps)).unwrap();
    let perfect = run_study(&config(0.0)).unwrap();
    let dx = 1.0 / eta;
    let mut out = Vec::new();
    for (index, name) in ["cost_kernel_interpolation", "cost_kernel_gradient"]
        .into_iter()
        .enumerate()
    {
        let (measured, base) = (study(&jittered, name), study(&perfect, name));
        for (c, c0) in measured.curves.iter().zip(&base.curves) {
            let k: KernelName = c.method.parse().unwrap();
            let (i1, j) = disorder_constants(&kernel(k));
            let constant = if index == 0 { i1 } else { j };
            let theory = eps * dx * dx * (constant / 3.0).sqrt();
            let e0 = c0.points[0].error;
            let expect = (theory * theory + e0 * e0).sqrt();
            out.push((
                name.to_string(),
                c.method.clone(),
                c.points[0].error / expect,
            ));
        }
    }
    out
}

#[test]
fn disorder_error_matches_first_order_perturbation_theory() {
    // Expanding the sums to first order in the displacements u_j (uniform in [−εΔx, εΔx] per
    // component, variance ε²Δx²/3) about the perfect lattice, the displacement of particle i
    // itself drops out (its coefficients Σ_R ∇W(R), Σ_R R ∇∇W(R) are odd sums) and each
    // neighbour contributes independently:
    //   interpolant: δ⟨f⟩_i = f_i Σ_j Δx² ∇W(R_j)·u_j  ⇒  e_f² = (ε²Δx⁴/3) ∫ W'² d²r = ε²Δx⁴ I₁/3;
    //   gradient of a locally linear f (gradient g): δ⟨∇f⟩_a = −Σ_j Δx² Q_abc g_b u_jc with
    //   Q_abc = δ_bc ∂_aW + R_b ∂_a∂_cW, and Σ_ac (Q_abc ĝ_b)² = W'² + (ĝ·r̂)² (rW'' + W')²,
    //   whose angular mean gives e_∇² = ε²Δx⁴ J/3.
    // The perfect lattice's own (aliasing) error is uncorrelated with the zero-mean disorder
    // error, so the expected measurement is [e_theory² + e_perfect²]^½, e_perfect measured by
    // the module at ε = 0 (at h/Δx = 3 it is ≤ 4e-4 for the interpolant and, for the gradient,
    // 1.7e-3 for the truncated Gaussian, ≤ 3e-4 for the others).
    //
    // Tolerance: a 200 h × 8 h box at h/Δx = 3 holds 14 400 particles whose errors are correlated
    // over ~πh² (≈ 28 particles), ~500 independent samples, so the measured rms scatters by
    // ≈ 1/√(2·500) ≈ 3 % about its expectation; the smoothing bias (≤ 2.5e-4, in quadrature),
    // the O(ε²) terms and the O(kh) curvature terms are each below 1 %. 10 % is three standard
    // deviations.
    for (study, kernel, ratio) in disorder_ratios(3.0, 0.1, StudyConfig::full().seed) {
        assert!(
            (ratio - 1.0).abs() < 0.10,
            "{study} {kernel}: measured / first-order theory = {ratio:.4}"
        );
    }
}

#[test]
fn errors_fall_with_neighbour_number_for_every_kernel() {
    // At fixed h the smoothing bias is fixed (≤ 2.5e-4) while the disorder error falls as
    // ε (Δx/h)² ∝ 1/N_nb (previous test): each step of the quick grid (h/Δx × 1.2 … 1.5) lowers
    // it by a factor 1.4–2.3, far beyond the few-% scatter of one realisation, and it stays above
    // the studies' floors (bias plus the truncated Gaussian's defect) over the whole range. The
    // claim is checked with no slack on the quick study and on two other jitter seeds.
    let mut runs = vec![quick().to_vec()];
    for seed in [101, 202] {
        runs.push(
            run_study(&StudyConfig {
                seed,
                ..StudyConfig::quick()
            })
            .unwrap(),
        );
    }
    for (r, studies) in runs.iter().enumerate() {
        for s in studies {
            for c in &s.curves {
                assert!(
                    c.falls_with_knob(s.floor, s.slack),
                    "run {r}, {} {}: errors {:?}",
                    s.name,
                    c.method,
                    c.points.iter().map(|p| p.error).collect::<Vec<_>>()
                );
                // And it falls by more than the scatter over the range: (3/1)² = 9 in theory,
                // more than 4 with the perfect-lattice error on top at h/Δx = 1.
                let (first, last) = (c.points[0].error, c.points[c.points.len() - 1].error);
                assert!(
                    last < first / 4.0,
                    "run {r}, {} {}: {first:.3e} → {last:.3e}",
                    s.name,
                    c.method
                );
            }
            assert!(s.falls_with_knob());
        }
    }
}

#[test]
fn cubic_spline_beats_every_wendland_kernel_at_equal_neighbours() {
    // The cubic spline and the Wendland kernels share the support 2h, so at each h/Δx they sum
    // over the same neighbours (same lattice, same jitter). Their first-order disorder
    // constants order them: I₁ = 0.68 (cubic) < 0.93 (C2) < 1.61 (C4) < 2.50 (C6), and
    // J = 1.51 < 1.86 < 3.30 < 5.14, so the expected errors differ by factors ≥ 1.1 (the square
    // roots), larger than the scatter between kernels on one realisation (their errors are
    // strongly correlated, the particles being the same). Checked at every point of the quick
    // study, whose smallest h/Δx = 1 adds the Wendlands' larger perfect-lattice errors on top.
    let wendlands = ["wendland-c2", "wendland-c4", "wendland-c6"];
    for s in quick() {
        let curve = |m: &str| s.curves.iter().find(|c| c.method == m).unwrap();
        let cubic = curve("cubic-spline");
        for w in wendlands {
            let wc = curve(w);
            for (p, q) in cubic.points.iter().zip(&wc.points) {
                assert_eq!(p.knob, q.knob, "{}: same support, same neighbours", s.name);
                assert!(
                    p.error < q.error,
                    "{} at N_nb = {:.1}: cubic {:.3e}, {w} {:.3e}",
                    s.name,
                    p.knob,
                    p.error,
                    q.error
                );
            }
        }
    }
}

#[test]
fn study_has_one_curve_per_kernel_ordered_by_neighbour_number() {
    let studies = quick();
    let names: Vec<&str> = studies.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["cost_kernel_interpolation", "cost_kernel_gradient"]);
    let etas = h_over_dx_values(true);
    for s in studies {
        let methods: Vec<&str> = s.curves.iter().map(|c| c.method.as_str()).collect();
        let expected: Vec<&str> = KernelName::ALL.iter().map(|k| k.as_str()).collect();
        assert_eq!(methods, expected, "{}", s.name);
        for c in &s.curves {
            assert_eq!(c.points.len(), etas.len(), "{} {}", s.name, c.method);
            let support = kernel(c.method.parse().unwrap()).support();
            for (p, eta) in c.points.iter().zip(&etas) {
                assert!(p.seconds > 0.0 && p.seconds.is_finite());
                assert!(p.error > 0.0 && p.error.is_finite());
                // The jittered count is close to the disc's area in cells, π (R h/Δx)² − 1
                // (within the lattice-point discrepancy, a few particles on a circle of
                // radius ≤ 9 cells, plus the jitter's smoothing).
                let area = std::f64::consts::PI * (support * eta).powi(2) - 1.0;
                assert!(
                    (p.knob - area).abs() < 0.1 * area + 3.0,
                    "{} {} h/Δx = {eta}: N_nb = {} against the area {area}",
                    s.name,
                    c.method,
                    p.knob
                );
            }
            assert!(
                c.points.windows(2).all(|w| w[1].knob > w[0].knob),
                "{} {}: points not ordered by neighbour number",
                s.name,
                c.method
            );
        }
    }
}

#[test]
fn choice_table_reports_the_first_point_below_each_threshold() {
    // A synthetic study with known crossings: method a falls below 1e-2 at its second point
    // and below 1e-3 at its third (rising again after, which must not matter); b never
    // reaches 1e-3 and is missing from the gradient study.
    use sphstab::cost::{Curve, WorkPoint};
    let curve = |method: &str, errors: &[f64]| Curve {
        method: method.into(),
        points: errors
            .iter()
            .enumerate()
            .map(|(n, &error)| WorkPoint {
                knob: 10.0 * (n + 1) as f64,
                seconds: 1e-7 * (n + 1) as f64,
                error,
            })
            .collect(),
    };
    let wp = |name: &str, curves: Vec<Curve>| WorkPrecision {
        name: name.into(),
        title: String::new(),
        knob: String::new(),
        error: String::new(),
        reference: String::new(),
        curves,
        floor: 0.0,
        slack: 0.0,
        order: None,
    };
    let studies = [
        wp(
            "cost_kernel_interpolation",
            vec![
                curve("a", &[0.1, 5e-3, 5e-4, 2e-3]),
                curve("b", &[0.2, 0.05, 0.02, 9e-3]),
            ],
        ),
        wp(
            "cost_kernel_gradient",
            vec![curve("a", &[0.2, 0.1, 0.05, 0.02])],
        ),
    ];
    let table = choice_table(&studies, &[1.0, 1.5, 2.0, 2.5]);
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(
        rows[0],
        "| kernel | interpolation < 1e-2 | interpolation < 1e-3 | gradient < 1e-2 | gradient < 1e-3 |"
    );
    assert_eq!(
        rows[2],
        "| a | 20 (h/Δx 1.5), 200 ns | 30 (h/Δx 2), 300 ns | not reached (N_nb ≤ 40) | not reached (N_nb ≤ 40) |"
    );
    assert_eq!(
        rows[3],
        "| b | 40 (h/Δx 2.5), 400 ns | not reached (N_nb ≤ 40) | – | – |"
    );
    // The real study's table has a row per kernel.
    let table = choice_table(quick(), &h_over_dx_values(true));
    for k in KernelName::ALL {
        assert!(table.contains(&format!("| {k} |")), "{k} missing:\n{table}");
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    assert!(matches!(
        JitteredLattice::new(0, 4, 1.0, 0.0, 0),
        Err(KernelStudyError::BadLattice { .. })
    ));
    assert!(matches!(
        JitteredLattice::new(4, 4, 1.0, 0.5, 0),
        Err(KernelStudyError::BadJitter { .. })
    ));
    // 8 × 8 cells of Δx = 0.5: 4 h per side, less than twice the quintic's 3 h.
    let small = JitteredLattice::new(8, 8, 0.5, 0.0, 0).unwrap();
    let quintic = kernel(KernelName::QuinticSpline);
    assert!(matches!(
        NeighbourSum::new(&quintic, &small, 1.0),
        Err(KernelStudyError::BoxTooSmall { .. })
    ));
    let cubic = kernel(KernelName::CubicSpline);
    let sum = NeighbourSum::new(&cubic, &small, 0.9).unwrap();
    assert!(matches!(
        sum.interpolate(&[1.0; 3]),
        Err(KernelStudyError::FieldLength {
            got: 3,
            expected: 64
        })
    ));
    let three_d = Kernel::new(KernelName::CubicSpline, 3).unwrap();
    assert!(matches!(
        NeighbourSum::new(&three_d, &small, 1.0),
        Err(KernelStudyError::KernelDimension { dim: 3 })
    ));
    let odd = StudyConfig {
        h_over_dx: vec![1.0, 1.3],
        ..StudyConfig::quick()
    };
    assert!(matches!(
        run_study(&odd),
        Err(KernelStudyError::NotCommensurate { .. })
    ));
    let unordered = StudyConfig {
        h_over_dx: vec![2.0, 1.0],
        ..StudyConfig::quick()
    };
    assert!(matches!(
        run_study(&unordered),
        Err(KernelStudyError::BadKnob { .. })
    ));
}

/// The full study (about 7 s): its curves fall with the neighbour number. With `--nocapture`
/// it prints its CSVs, its table and the run times of the full and quick studies.
#[test]
fn full_study_falls_with_neighbour_number() {
    let t = std::time::Instant::now();
    let studies = kernel_study(false);
    let elapsed = t.elapsed().as_secs_f64();
    for s in &studies {
        println!("{}\n{}", s.name, s.csv());
        println!("observed orders {:?}", s.observed_order());
        assert!(s.falls_with_knob(), "{}", s.name);
    }
    println!("{}", choice_table(&studies, &h_over_dx_values(false)));
    let t = std::time::Instant::now();
    let quick = kernel_study(true);
    println!(
        "full study: {elapsed:.2} s, quick study: {:.2} s",
        t.elapsed().as_secs_f64()
    );
    println!("{}", choice_table(&quick, &h_over_dx_values(true)));
}
