//! Leapfrog.

use super::*;

/// A symmetric D with eigenvalues `w2` (length = dim) in a fixed random orthonormal basis.
fn with_spectrum(w2: &[f64], rng: &mut Rng) -> Sym3 {
    let d = w2.len();
    // Gram–Schmidt on random vectors.
    let mut basis: Vec<Vec3> = Vec::new();
    while basis.len() < d {
        let mut v = [0.0; 3];
        for c in v.iter_mut().take(d) {
            *c = rng.range(-1.0, 1.0);
        }
        for b in &basis {
            let p = dot(&v, b);
            for c in 0..3 {
                v[c] -= p * b[c];
            }
        }
        let n = norm(&v);
        if n > 0.1 {
            basis.push(v.map(|c| c / n));
        }
    }
    let mut m = [[0.0; 3]; 3];
    for (l, b) in w2.iter().zip(&basis) {
        for i in 0..d {
            for j in 0..d {
                m[i][j] += l * b[i] * b[j];
            }
        }
    }
    m
}

/// The moduli of the roots of `λ² − 2βλ + 1 = 0`, β = 1 − ω²Δt²/2, descending.
fn leapfrog_roots(w2: f64, dt: f64) -> [f64; 2] {
    let beta = 1.0 - 0.5 * w2 * dt * dt;
    if beta.abs() <= 1.0 {
        [1.0, 1.0]
    } else {
        let big = beta.abs() + (beta * beta - 1.0).sqrt();
        [big, 1.0 / big]
    }
}

#[test]
fn leapfrog_is_neutral_below_the_step_limit_and_grows_above_it() {
    // For 0 < ωΔt < 2 the pair λ = e^{±iθ}, cos θ = 1 − ω²Δt²/2, is simple and separated by
    // 2 sin θ ≥ 0.3 here (ωΔt ∈ [0.3, 1.9]); faer's general solve then errs by ≈ ε‖A‖/sin θ
    // ≲ 1e-14. Tolerance 1e-12.
    let mut rng = Rng(31);
    for dim in 1..=3 {
        for _ in 0..20 {
            let w2: Vec<f64> = (0..dim).map(|_| rng.range(0.1, 10.0)).collect();
            let wmax = w2.iter().copied().fold(0.0, f64::max).sqrt();
            let wmin = w2.iter().copied().fold(f64::INFINITY, f64::min).sqrt();
            let d = with_spectrum(&w2, &mut rng);
            for x in [0.3, 1.0, 1.9] {
                let dt = x / wmax;
                if wmin * dt < 0.3 {
                    continue;
                }
                let m = leapfrog::amplification_moduli(&d, dim, dt).unwrap();
                assert_eq!(m.len(), 2 * dim);
                for r in &m {
                    assert!((r - 1.0).abs() <= 1e-12, "ω² {w2:?} Δt {dt}: {m:?}");
                }
            }
            // Past the limit of the stiffest mode the largest modulus is |β| + √(β² − 1).
            for x in [2.1, 3.0, 5.0] {
                let dt = x / wmax;
                let m = leapfrog::amplification_moduli(&d, dim, dt).unwrap();
                let expected = leapfrog_roots(wmax * wmax, dt)[0];
                assert!(m[0] > 1.0 && (m[0] - expected).abs() <= 1e-12 * expected);
            }
            // stable_dt is 2/ω of the stiffest mode: just inside it is neutral, just outside not.
            let limit = leapfrog::stable_dt(wmax * wmax).unwrap();
            assert!((limit - 2.0 / wmax).abs() <= 4.0 * EPS * limit);
            let inside = leapfrog::amplification_moduli(&d, dim, 0.999 * limit).unwrap();
            let outside = leapfrog::amplification_moduli(&d, dim, 1.001 * limit).unwrap();
            // Inside, θ = 2 asin(0.999) is 0.09 from π: error ≲ ε/0.09 ≪ 1e-10.
            assert!((inside[0] - 1.0).abs() <= 1e-10, "{inside:?}");
            assert!(outside[0] > 1.0 + 0.05, "{outside:?}");
        }
    }
    assert_eq!(leapfrog::stable_dt(0.0), None);
    assert_eq!(leapfrog::stable_dt(-1.0), None);
}

/// Hard case: the leapfrog exactly at its stability limit ωΔt = 2, where the pair λ = e^{±iθ}
/// coalesces into the defective double root λ = −1 (a Jordan block). D = diag(1, 1/4, 4) and
/// Δt = 1 put the stiffest mode exactly at ωΔt = 2 in binary. A defective pair perturbed by
/// round-off δ ≈ ε‖A‖ (‖A‖ ≤ 8) splits by √δ ≈ 6e-8: the moduli are finite and within 1e-7 of 1.
/// The powers then grow linearly, not exponentially: with ω²Δt² = 4 a step is U' = −U + ΔtV,
/// V' = −V, so from (U, V) = (0, 1) it gives U_n = (−1)ⁿ⁺¹ n, V_n = (−1)ⁿ exactly (small
/// integers: no rounding at all), which the iterated matrix must reproduce bit for bit.
#[test]
fn leapfrog_at_exactly_omega_dt_2_is_marginal_with_linear_growth() {
    for dim in 1..=3 {
        let mut d = [[0.0; 3]; 3];
        let w2 = [4.0, 1.0, 0.25];
        for (i, w) in w2.iter().take(dim).enumerate() {
            d[i][i] = *w;
        }
        let m = leapfrog::amplification_moduli(&d, dim, 1.0).unwrap();
        assert_eq!(m.len(), 2 * dim);
        for r in &m {
            assert!(r.is_finite() && (r - 1.0).abs() <= 1e-7, "dim {dim}: {m:?}");
        }
        let a = leapfrog::amplification_matrix(&d, dim, 1.0);
        // The stiffest mode's (U, V) = (0, 1): n steps of the matrix.
        let (mut u, mut v) = (0.0f64, 1.0f64);
        for n in 1..=1000u32 {
            (u, v) = (
                a[(0, 0)] * u + a[(0, dim)] * v,
                a[(dim, 0)] * u + a[(dim, dim)] * v,
            );
            let sign = if n % 2 == 1 { 1.0 } else { -1.0 };
            assert_eq!((u, v), (sign * f64::from(n), -sign), "step {n}");
        }
    }
}

#[test]
fn leapfrog_growth_per_step_converges_to_exp_gamma_dt_at_second_order() {
    // For ω² = −γ²: λ = 1 + x + √(2x + x²), x = γ²Δt²/2, i.e. ln λ = arccosh(1 + x)
    // = 2 asinh(γΔt/2), so ln|λ|/Δt = γ − γ³Δt²/24 + 3γ⁵Δt⁴/640 − …, an alternating series with
    // decreasing terms for γΔt < 1: the error after the Δt² term is below 3γ⁵Δt⁴/640.
    // Rounding: λ and 1/λ are 2γΔt apart, so faer's λ errs by ≈ ε/(γΔt), ln λ/Δt by
    // ε/(γΔt²) ≤ 1e-12 for the steps used.
    for gamma in [0.5, 1.0, 2.0] {
        let d: Sym3 = [[-gamma * gamma, 0.0, 0.0], [0.0; 3], [0.0; 3]];
        let mut previous: Option<f64> = None;
        for dt in [0.2, 0.1, 0.05, 0.025].map(|x| x / gamma) {
            let rho = leapfrog::amplification_moduli(&d, 1, dt).unwrap()[0];
            let err = rho.ln() / dt - gamma;
            let leading = -gamma.powi(3) * dt * dt / 24.0;
            let next = 3.0 * gamma.powi(5) * dt.powi(4) / 640.0;
            assert!(
                (err - leading).abs() <= next + 1e-12,
                "γ={gamma} Δt={dt}: {err} vs {leading}"
            );
            assert!((rho - (gamma * dt).exp()).abs() <= (gamma * dt).powi(3) / 24.0 * rho + 1e-12);
            if let Some(p) = previous {
                let ratio = p / err;
                assert!(
                    (ratio - 4.0).abs() < 0.05,
                    "second order: error ratio {ratio}"
                );
            }
            previous = Some(err);
        }
    }
}

#[test]
fn leapfrog_amplification_eigenvalues_are_the_roots_of_the_characteristic_quadratic() {
    // Per eigenvalue ω² of D, the pair of roots of λ² − 2(1 − ω²Δt²/2)λ + 1 = 0. Cases with
    // |β| within 1e-2 of 1 (a double root, where eigenvalues are only √ε-conditioned) are
    // excluded; elsewhere faer's moduli agree to 1e-11 of the largest.
    let mut rng = Rng(32);
    let mut cases = 0;
    for dim in 1..=3 {
        for _ in 0..60 {
            let w2: Vec<f64> = (0..dim).map(|_| rng.range(-4.0, 9.0)).collect();
            let dt = rng.range(0.05, 1.5);
            let betas: Vec<f64> = w2.iter().map(|w| 1.0 - 0.5 * w * dt * dt).collect();
            if betas.iter().any(|b| (b.abs() - 1.0).abs() < 1e-2) {
                continue;
            }
            let d = with_spectrum(&w2, &mut rng);
            let got = leapfrog::amplification_moduli(&d, dim, dt).unwrap();
            let mut expected: Vec<f64> = w2.iter().flat_map(|&w| leapfrog_roots(w, dt)).collect();
            expected.sort_by(|a, b| b.total_cmp(a));
            for (g, e) in got.iter().zip(&expected) {
                assert!(
                    (g - e).abs() <= 1e-11 * expected[0],
                    "ω² {w2:?} Δt {dt}: {got:?} vs {expected:?}"
                );
            }
            // The complex eigenvalues themselves (phases too): β ± √(β² − 1), or β ± i√(1 − β²),
            // matched greedily to faer's general solve of the amplification matrix.
            let mut solved: Vec<(f64, f64)> = leapfrog::amplification_matrix(&d, dim, dt)
                .eigenvalues()
                .unwrap()
                .iter()
                .map(|z| (z.re, z.im))
                .collect();
            for beta in &betas {
                let roots = if beta.abs() > 1.0 {
                    let r = (beta * beta - 1.0).sqrt();
                    [(beta + r, 0.0), (beta - r, 0.0)]
                } else {
                    let r = (1.0 - beta * beta).sqrt();
                    [(*beta, r), (*beta, -r)]
                };
                for (re, im) in roots {
                    let dist = |z: &(f64, f64)| (z.0 - re).hypot(z.1 - im);
                    let (at, best) = solved
                        .iter()
                        .enumerate()
                        .min_by(|a, b| dist(a.1).total_cmp(&dist(b.1)))
                        .map(|(i, z)| (i, dist(z)))
                        .unwrap();
                    assert!(
                        best <= 1e-11 * expected[0],
                        "ω² {w2:?} Δt {dt}: root ({re}, {im}) vs {solved:?}"
                    );
                    solved.remove(at);
                }
            }
            cases += 1;
        }
    }
    assert!(cases > 100);
    // A physical mode: the cubic spline chain at q = 1 under s = 0.2, k = π has ω² = −1.6.
    let kern = kernel(KernelName::CubicSpline, 1);
    let d = dispersion(&kern, LatticeName::Chain, 1.0)
        .modal(&[PI, 0.0, 0.0])
        .at_stress(0.2);
    let got = leapfrog::amplification_moduli(&d, 1, 0.1).unwrap()[0];
    assert!((got - leapfrog_roots(-1.6, 0.1)[0]).abs() <= 1e-12);
}
