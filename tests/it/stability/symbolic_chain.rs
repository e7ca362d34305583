//! Symbolic chain dispersion.

use super::*;

/// Interior breakpoints and support of each polynomial kernel's shape (docs/conventions.md's
/// table).
fn breakpoints(name: KernelName) -> Vec<Rational> {
    match name {
        KernelName::CubicSpline => vec![int(1), int(2)],
        KernelName::QuarticSpline => vec![rat(1, 2), rat(3, 2), rat(5, 2)],
        KernelName::QuinticSpline => vec![int(1), int(2), int(3)],
        KernelName::WendlandC2
        | KernelName::WendlandC4
        | KernelName::WendlandC6
        | KernelName::WendlandC8
        | KernelName::Wendland { .. } => vec![int(2)],
        KernelName::Gaussian | KernelName::File(_) => unreachable!(),
    }
}

#[test]
fn symbolic_interval_ends_are_the_nearest_breakpoint_fractions() {
    // lo = max{b/n ≤ q}, hi = min{b/n > q} over breakpoints b and n ≥ 1 (none past the support).
    // (2/3 is left out: see the ignored test below.)
    let spacings = [
        rat(1, 5),
        rat(3, 10),
        rat(1, 2),
        rat(4, 5),
        rat(1, 1),
        rat(6, 5),
        rat(7, 4),
        rat(11, 5),
        rat(27, 10),
        rat(16, 5),
    ];
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        let bps = breakpoints(name);
        for q in &spacings {
            let mut lo = int(0);
            let mut hi: Option<Rational> = None;
            for b in &bps {
                for n in 1..200 {
                    let c = b / int(n);
                    if &c <= q && c > lo {
                        lo = c.clone();
                    }
                    if &c > q && hi.as_ref().is_none_or(|h| &c < h) {
                        hi = Some(c);
                    }
                }
            }
            let cd = symbolic::chain_dispersion(&kern, to_f64(q)).unwrap();
            assert_eq!(cd.lo, lo, "{name} q={q}");
            assert_eq!(cd.hi, hi, "{name} q={q}");
        }
    }
    let cubic = kernel(KernelName::CubicSpline, 1);
    let cd = symbolic::chain_dispersion(&cubic, 0.8).unwrap();
    assert_eq!((cd.lo, cd.hi), (rat(2, 3), Some(int(1))));
    assert!(symbolic::chain_dispersion(&kernel(KernelName::Gaussian, 1), 1.0).is_err());
}

#[test]
fn symbolic_interval_of_the_spacing_two_thirds_starts_at_two_thirds() {
    // 2/3 is the simplest rational that rounds to the f64 2.0/3.0 (the doc's definition).
    assert_eq!(to_f64(&rat(2, 3)), 2.0 / 3.0);
    assert_eq!(sphstab::poly::rational_near(2.0 / 3.0), rat(2, 3));
    let cd = symbolic::chain_dispersion(&kernel(KernelName::CubicSpline, 1), 2.0 / 3.0).unwrap();
    assert_eq!((cd.lo, cd.hi), (rat(2, 3), Some(int(1))));
}

/// Horner's a-priori bound for a polynomial with f64 coefficients c_i at x:
/// `|p̂(x) − p(x)| ≤ γ_{2n} Σ|c_i||x|^i` (Higham eq. 5.3), plus the rounding of the c_i.
fn horner_bound(p: &sphstab::poly::Poly, x: f64) -> f64 {
    let c = p.coeffs();
    let sum: f64 = c
        .iter()
        .enumerate()
        .map(|(i, ci)| to_f64(ci).abs() * x.abs().powi(i as i32))
        .sum();
    (2.0 * c.len() as f64 + 2.0) * EPS * sum
}

#[test]
fn symbolic_chain_dispersion_matches_the_lattice_sums_across_its_interval() {
    // ω² = (1 + 2s) G²/F² − s H/F with G = Σ A_n sin nk, H = Σ B_n sin²(nk/2). The tolerance
    // propagates the Horner bounds δF, δG, δH to first order, plus 16 ε of the term scale for
    // the lattice-sum side. Measured worst: 1.2e-12 absolute (Wendland C6, large coefficients).
    let mut rng = Rng(41);
    for name in polynomial_kernels() {
        let kern = kernel(name, 1);
        for q0 in [0.3, 0.55, 0.8, 1.2, 1.7, 2.2] {
            let cd = symbolic::chain_dispersion(&kern, q0).unwrap();
            let lo = to_f64(&cd.lo);
            let hi = cd.hi.as_ref().map_or(lo + 1.0, to_f64);
            for _ in 0..40 {
                let q = rng.range(lo, hi);
                let (s, k) = (rng.range(-0.5, 0.5), rng.range(0.0, PI));
                let disp = dispersion(&kern, LatticeName::Chain, q);
                let (a, b) = disp.chain_modal(k);
                let expected = (1.0 + 2.0 * s) * a - s * b;
                let got = cd.omega2(q, s, k);
                let ev = |p: &sphstab::poly::Poly| -> f64 {
                    p.coeffs()
                        .iter()
                        .rev()
                        .fold(0.0, |acc, c| acc * q + to_f64(c))
                };
                let f = ev(&cd.density);
                let g: f64 = cd
                    .slope
                    .iter()
                    .enumerate()
                    .map(|(i, p)| ev(p) * ((i + 1) as f64 * k).sin())
                    .sum();
                let h: f64 = cd
                    .curvature
                    .iter()
                    .enumerate()
                    .map(|(i, p)| ev(p) * (0.5 * (i + 1) as f64 * k).sin().powi(2))
                    .sum();
                let df = horner_bound(&cd.density, q);
                let dg: f64 =
                    cd.slope.iter().map(|p| horner_bound(p, q)).sum::<f64>() + 8.0 * EPS * g.abs();
                let dh: f64 = cd.curvature.iter().map(|p| horner_bound(p, q)).sum::<f64>()
                    + 8.0 * EPS * h.abs();
                let sym_bound = (1.0 + 2.0 * s.abs())
                    * (2.0 * g.abs() * dg / (f * f) + 2.0 * g * g * df / f.powi(3))
                    + s.abs() * (dh / f + h.abs() * df / (f * f));
                let own = sums(&kern, LatticeName::Chain, q);
                let tol = 2.0 * sym_bound + 16.0 * EPS * own.abs_scale(&[k, 0.0, 0.0], s) + 1e-300;
                assert!(
                    (got - expected).abs() <= tol,
                    "{name} q={q} in [{}, {:?}) s={s} k={k}: {got} vs {expected} (tol {tol:e})",
                    cd.lo,
                    cd.hi
                );
            }
        }
    }
}
