//! Long-wavelength limit.

use super::*;

/// `q² D(k)/|k|²` at `k = kn n` (n a unit vector): ω²/|k_phys|² with k_phys = k/q.
fn scaled_d(disp: &LatticeDispersion, n: &Vec3, kn: f64, s: f64, q: f64) -> Sym3 {
    let k = n.map(|c| c * kn);
    let d = disp.modal(&k).at_stress(s);
    d.map(|row| row.map(|x| x * q * q / (kn * kn)))
}

/// Hard case k → 0: at kΔx = 1e-8, D(k)/|k|² equals the long-wave limit of the independent
/// lattice moments to 1e-12 of its size on every lattice, kernel and stress. The truncation of
/// the expansion is (kR)²/3 ≈ 1e-16 here, so what is tested is the cancellation: a 1 − cos(k·R)
/// form would lose all digits (1 − cos 1e-8 is 0 in f64), the half-angle form 2 sin²(k·R/2) none.
#[test]
fn omega2_over_k2_at_k_dx_1e_minus_8_is_the_long_wave_limit_to_1e_minus_12() {
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        let n: Vec3 = match dim {
            1 => [1.0, 0.0, 0.0],
            2 => [0.6, 0.8, 0.0],
            _ => [2.0 / 7.0, 3.0 / 7.0, 6.0 / 7.0],
        };
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.5, 1.3] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                for s in STRESSES {
                    let (limit, _) = own.long_wave(&n, s, q);
                    let d8 = scaled_d(&disp, &n, 1e-8, s, q);
                    let err = max_diff(&d8, &limit, dim) / max_abs(&limit, dim);
                    assert!(
                        err <= 1e-12,
                        "{lattice} {name} q={q} s={s}: relative {err:e}"
                    );
                }
            }
        }
    }
}

#[test]
fn long_wavelength_limit_of_omega2_over_k2_matches_independent_lattice_moments() {
    let mut worst_rel: f64 = 0.0;
    for lattice in LatticeName::ALL {
        let dim = lattice.dim();
        let mut directions: Vec<Vec3> = vec![[1.0, 0.0, 0.0]];
        match dim {
            2 => directions.push([0.6, 0.8, 0.0]),
            3 => directions.push([2.0 / 7.0, 3.0 / 7.0, 6.0 / 7.0]),
            _ => {}
        }
        for name in KernelName::ALL {
            let kern = kernel(name, dim);
            for q in [0.6, 0.9, 1.3] {
                let disp = dispersion(&kern, lattice, q);
                let own = sums(&kern, lattice, q);
                assert!((own.rho0 - disp.rho0()).abs() <= 1e-14 * own.rho0);
                for n in &directions {
                    for s in STRESSES {
                        let (limit, scale) = own.long_wave(n, s, q);
                        // Rounding: each sum of N terms errs by ≤ N ε Σ|terms| (γ_N).
                        let round = (own.terms.len() as f64 + 16.0) * EPS * scale;
                        // Truncation of the expansion at k: sin x = x(1 − θx²/6) and
                        // sin²(x/2) = (x²/4)(1 − θ'x²/12) with 0 ≤ θ, θ' ≤ 1, x = k·R ≤ k R_max,
                        // so ggᵀ errs by ≤ (kR_max)²/3 of its size and the M₂ sum by ≤ /12.
                        let trunc = |kn: f64| scale * (kn * own.r_max).powi(2) / 3.0;
                        let d6 = scaled_d(&disp, n, 1e-6, s, q);
                        let err6 = max_diff(&d6, &limit, dim);
                        assert!(
                            err6 <= trunc(1e-6) + round,
                            "{lattice} {name} q={q} s={s} n={n:?}: {d6:?} vs {limit:?}"
                        );
                        worst_rel = worst_rel.max(err6 / max_abs(&limit, dim));
                        // kΔx = 1e-4: differs from the limit by at most the O(k²) bound.
                        let d4 = scaled_d(&disp, n, 1e-4, s, q);
                        assert!(max_diff(&d4, &limit, dim) <= trunc(1e-4) + round);
                        assert!(max_diff(&d4, &d6, dim) <= trunc(1e-4) + trunc(1e-6) + 2.0 * round);
                        // Richardson from 1e-4 and 2e-4 removes the k² term; the k⁴ remainder is
                        // ≤ 4 · (x⁴/120·2 + x⁴/36 + x⁴/360) ≤ 0.2 (k R_max)⁴ of the scale at 2e-4.
                        let d2 = scaled_d(&disp, n, 2e-4, s, q);
                        let mut rich = [[0.0; 3]; 3];
                        for i in 0..dim {
                            for j in 0..dim {
                                rich[i][j] = (4.0 * d4[i][j] - d2[i][j]) / 3.0;
                            }
                        }
                        // Rounding: (4 + 1)/3 of the bound at one k.
                        let r4 = 0.2 * scale * (2e-4 * own.r_max).powi(4);
                        assert!(
                            max_diff(&rich, &limit, dim) <= r4 + 2.0 * round,
                            "{lattice} {name} q={q} s={s}: Richardson {rich:?} vs {limit:?}"
                        );
                        // The sound speed: the largest eigenvalue of the limit (nalgebra) equals
                        // ω²/|k_phys|² of the crate's eigen-solve at kΔx = 1e-6 (Weyl bound).
                        let c2 = *nalgebra_eigenvalues(&limit, dim).last().unwrap();
                        let crate_c2 = *faer_eigenvalues(&d6, dim).last().unwrap();
                        assert!(
                            (crate_c2 - c2).abs()
                                <= dim as f64 * (trunc(1e-6) + round) + 8.0 * EPS * scale,
                            "{lattice} {name} q={q} s={s}: c_eff² {crate_c2} vs {c2}"
                        );
                        assert!(c2 > 0.0 || s != 0.0);
                    }
                }
            }
        }
    }
    // Measured: 3.3e-12 relative at kΔx = 1e-6 (the O(k²) term, (kR_max)² ≤ 2.5e-11).
    assert!(worst_rel < 1e-11, "worst relative deviation {worst_rel}");
}

/// The 1D cubic spline with h = 1 is the cubic B-spline with unit knots, the fourfold
/// convolution of the unit box, so `Ŵ(ω) = S(u)⁴` with `u = ω/2`, `S = sin u / u`.
/// Returns `(Ŵ, ω Ŵ'(ω))` (note `ω d/dω = u d/du`).
fn bspline_hat(omega: f64) -> (f64, f64) {
    let u = 0.5 * omega;
    let s = u.sin() / u;
    let s1 = (u * u.cos() - u.sin()) / (u * u);
    (s.powi(4), u * 4.0 * s.powi(3) * s1)
}

/// ω²/|k_phys|² as k → 0 on the cubic spline chain at zero stress, by Poisson summation:
/// `q Σ_n f(nq) = Σ_m f̂(2πm/q)`. With `m/ρ0 = q/ρ0`, `ρ0 = Σ_m Ŵ(ω_m)` and
/// `g/k → Σ_n n W_x(nq) = q⁻² Σ_m φ̂(ω_m)`, `φ(x) = x W_x(x)`, `φ̂ = −(Ŵ + ω Ŵ')`, the limit
/// `q² (m/ρ0)² (g/k)²` is `(Σ_m φ̂(ω_m))² / (Σ_m Ŵ(ω_m))²`. Terms decay as m⁻³; the tail past
/// |m| = 20000 is below 4 (q/π)³ / 20000² ≈ 1e-12.
fn poisson_c2(q: f64) -> f64 {
    let (mut dens, mut phi) = (1.0, -1.0);
    for m in (1..=20000).rev() {
        let (w, dw) = bspline_hat(TAU * m as f64 / q);
        dens += 2.0 * w;
        phi -= 2.0 * (w + dw);
    }
    (phi / dens).powi(2)
}

/// A-priori bound on `|c_eff² − 1|` from the same Poisson sums: `|S| ≤ 1/u`,
/// `|S'| ≤ 1/u + 1/u²`, so `|Ŵ| ≤ u⁻⁴`, `|ωŴ'| ≤ 4(1/u³ + 1/u⁴)` at `u = π|m|/q`.
fn poisson_bound(q: f64) -> f64 {
    let (mut e_d, mut e_p) = (0.0, 0.0);
    for m in 1..=20000 {
        let u = PI * m as f64 / q;
        e_d += 2.0 / u.powi(4);
        e_p += 2.0 * (1.0 / u.powi(4) + 4.0 * (1.0 / u.powi(3) + 1.0 / u.powi(4)));
    }
    (1.0 + e_p).powi(2) / (1.0 - e_d).powi(2) - 1.0
}

#[test]
fn cubic_spline_chain_sound_speed_is_exactly_one_at_spacings_one_over_an_integer() {
    // At q = 1/M every alias ω_m = 2πmM sits on a fourfold zero of Ŵ = sinc⁴(ω/2), so the
    // Poisson sums are exact: ρ0 = 1 and c_eff = c = 1 whatever the stress (the M₂ moment
    // Σ x² W'' also aliases only onto zeros of ω²Ŵ and its derivatives).
    let kern = kernel(KernelName::CubicSpline, 1);
    for q in [1.0, 0.5, 0.25, 0.2] {
        let disp = dispersion(&kern, LatticeName::Chain, q);
        let own = sums(&kern, LatticeName::Chain, q);
        assert!(
            (disp.rho0() - 1.0).abs() < 1e-15,
            "q={q}: ρ0 = {}",
            disp.rho0()
        );
        for s in STRESSES {
            let c2 = scaled_d(&disp, &[1.0, 0.0, 0.0], 1e-6, s, q)[0][0];
            let (_, scale) = own.long_wave(&[1.0, 0.0, 0.0], s, q);
            let bound = scale * (1e-6 * own.r_max).powi(2) / 3.0 + 64.0 * EPS * scale;
            assert!((c2 - 1.0).abs() <= bound, "q={q} s={s}: c_eff² = {c2}");
        }
    }
}

#[test]
fn cubic_spline_chain_sound_speed_approaches_one_as_spacing_shrinks() {
    // Away from q = 1/M the deviation is the Poisson alias of Ŵ at 2π/q: O(q³) at zero stress.
    // Measured: c_eff − 1 = −2.75e-4 at q = 0.15 (bound 2.1e-3 on c_eff²), −2.7e-12 at q = 0.25
    // (the O(k²) truncation at kΔx = 1e-6 only).
    let kern = kernel(KernelName::CubicSpline, 1);
    let n = [1.0, 0.0, 0.0];
    let mut previous_bound = f64::INFINITY;
    for q in [0.3, 0.15, 0.11, 0.07, 0.045] {
        let disp = dispersion(&kern, LatticeName::Chain, q);
        let c2 = scaled_d(&disp, &n, 1e-6, 0.0, q)[0][0];
        let own = sums(&kern, LatticeName::Chain, q);
        let (_, scale) = own.long_wave(&n, 0.0, q);
        // Crate vs Poisson: truncation at k = 1e-6 and rounding of ~2/q terms, plus 1e-12 for
        // the Poisson tail.
        let tol = scale * (1e-6 * own.r_max).powi(2) / 3.0 + 64.0 * EPS * scale + 1e-12;
        let expected = poisson_c2(q);
        // The lattice moments written here have no k-truncation: they must match Poisson to
        // the Poisson tail plus rounding.
        let moments = own.long_wave(&n, 0.0, q).0[0][0];
        assert!(
            (moments - expected).abs() <= 1e-12 + 64.0 * EPS * scale,
            "q={q}: {moments} vs {expected}"
        );
        assert!(
            (c2 - expected).abs() <= tol,
            "q={q}: {c2} vs Poisson {expected}"
        );
        let bound = poisson_bound(q);
        assert!(
            (c2 - 1.0).abs() <= bound,
            "q={q}: |c_eff² − 1| = {} > {bound}",
            (c2 - 1.0).abs()
        );
        assert!(bound < previous_bound, "the bound shrinks with q");
        previous_bound = bound;
        if q == 0.15 {
            assert!((c2.sqrt() - 1.0).abs() < 1e-3 && (c2.sqrt() - 1.0).abs() > 1e-5);
        }
    }
    assert!(previous_bound < 1e-4);
    let c = dispersion(&kern, LatticeName::Chain, 0.25);
    let c2 = scaled_d(&c, &n, 1e-6, 0.0, 0.25)[0][0];
    assert!(
        (c2.sqrt() - 1.0).abs() < 1e-10,
        "q = 0.25: c_eff = {}",
        c2.sqrt()
    );
}
