//! Vector helpers and scaling with h.

use super::evaluation::Expansions;
use super::*;

/// A random separation with |r|/h in [0.1, R − 0.05], at least 1e-3 from every breakpoint
/// (so the finite-difference stencils, reaching 2·10⁻⁵ in r, stay on one polynomial piece).
fn random_separation<const D: usize>(k: &Kernel, h: f64, rng: &mut Rng) -> SVector<f64, D> {
    let breaks: Vec<f64> = k.exact(0).breaks().iter().map(to_f64).collect();
    loop {
        let q = 0.1 + rng.unit() * (k.support() - 0.15);
        if breaks.iter().any(|b| (q - b).abs() < 1e-3) {
            continue;
        }
        let v = SVector::<f64, D>::from_fn(|_, _| rng.unit() - 0.5);
        if v.norm() < 0.1 {
            continue;
        }
        return v.normalize() * (q * h);
    }
}

fn w_at<const D: usize>(k: &Kernel, x: &SVector<f64, D>, h: f64) -> f64 {
    k.radial(x.norm(), h).w
}

pub(super) fn envelope(k: &Kernel, q: f64) -> f64 {
    if k.is_gaussian() { (-q * q).exp() } else { 1.0 }
}

fn check_vector_helpers<const D: usize>(k: &Kernel, rng: &mut Rng, worst: &mut [f64; 3]) {
    let expansions = [Expansions::new(k, 0), Expansions::new(k, 1)];
    for &h in &[1.0, 0.75] {
        for _ in 0..40 {
            let r: SVector<f64, D> = random_separation(k, h, rng);
            let d = r.norm();
            let v = k.radial(d, h);
            // ∇W = W'(|r|) r/|r|, with W' taken from the scalar dw(q)/h^{d+1}: a handful of
            // roundings apart, 16ε relative to |W'|.
            let g = k.gradient(&r, h);
            let dw = k.dw(d / h) / h.powi(D as i32 + 1);
            let expected = r * (dw / d);
            assert!(
                (g - expected).norm() <= 16.0 * f64::EPSILON * dw.abs(),
                "{} {D}D gradient at {r:?}",
                k.name()
            );
            // Central differences, error c·δ² plus round-off. The truncation part is estimated
            // from the same difference at 2δ: E(2δ) ≈ 4E(δ), so |D(2δ) − D(δ)|/3 ≈ E(δ); twice
            // that is allowed. Round-off: each value is within `bound` of the truth (the f64 test
            // above: 1e-14·σ·S), and the shifted argument |r ± δe| is rounded, moving the value
            // by ≤ 4ε·|r|·|derivative|; a difference over 2δ then errs by ≤ (bound + that)/δ,
            // allowed twice. A wrong formula is off by O(|W'|/r) ≈ O(1), which this rejects.
            let delta = 1e-5;
            let q = d / h;
            let bound_of = |order: usize| {
                let s = [q - 2.0 * delta / h, q, q + 2.0 * delta / h]
                    .iter()
                    .map(|&x| to_f64(&expansions[order].condition(&exact_of(x)).0) * envelope(k, x))
                    .fold(0.0, f64::max);
                1e-14 * k.normalisation_f64() * s / h.powi(D as i32 + order as i32)
            };
            let bound = [bound_of(0), bound_of(1)];
            let tolerance = |d1: f64, d2: f64, order: usize, slope: f64| {
                2.0 * (d2 - d1).abs() / 3.0
                    + 2.0 * (bound[order] + 4.0 * f64::EPSILON * d * slope) / delta
            };
            for j in 0..D {
                let e = SVector::<f64, D>::from_fn(|i, _| if i == j { delta } else { 0.0 });
                let central = |s: f64| {
                    (w_at(k, &(r + e * s), h) - w_at(k, &(r - e * s), h)) / (2.0 * delta * s)
                };
                let (d1, d2) = (central(1.0), central(2.0));
                let err = (d1 - g[j]).abs();
                let tol = tolerance(d1, d2, 0, g.norm());
                worst[0] = worst[0].max(err);
                worst[2] = worst[2].max(err / tol);
                assert!(
                    err <= tol,
                    "{} {D}D ∂W/∂x{j}: {d1} vs {} (tol {tol:e})",
                    k.name(),
                    g[j]
                );
            }
            // Hessian against central differences of the gradient, the same way.
            let hess = k.hessian(&r, h);
            for j in 0..D {
                let e = SVector::<f64, D>::from_fn(|i, _| if i == j { delta } else { 0.0 });
                let central = |s: f64| {
                    (k.gradient(&(r + e * s), h) - k.gradient(&(r - e * s), h)) / (2.0 * delta * s)
                };
                let (c1, c2) = (central(1.0), central(2.0));
                for i in 0..D {
                    let err = (c1[i] - hess[(i, j)]).abs();
                    let tol = tolerance(c1[i], c2[i], 1, hess.norm());
                    worst[1] = worst[1].max(err);
                    worst[2] = worst[2].max(err / tol);
                    assert!(
                        err <= tol,
                        "{} {D}D H[{i},{j}]: {} vs {} (tol {tol:e})",
                        k.name(),
                        c1[i],
                        hess[(i, j)]
                    );
                }
            }
            // The Hessian is symmetric with r̂ an eigenvector of eigenvalue W''.
            assert!((hess - hess.transpose()).norm() <= 4.0 * f64::EPSILON * hess.norm());
            let n = r / d;
            assert!((hess * n - n * v.d2w).norm() <= 16.0 * f64::EPSILON * hess.norm());
        }
    }
}

#[test]
fn gradient_and_hessian_match_finite_differences_in_every_dimension() {
    let mut rng = Rng(11);
    let mut worst = [0.0f64; 3];
    for name in KernelName::ALL {
        check_vector_helpers::<1>(&kernel(name, 1), &mut rng, &mut worst);
        check_vector_helpers::<2>(&kernel(name, 2), &mut rng, &mut worst);
        check_vector_helpers::<3>(&kernel(name, 3), &mut rng, &mut worst);
    }
    eprintln!(
        "largest finite-difference error: gradient {:e}, Hessian {:e}; largest error/tolerance {:.3}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn hessian_trace_in_3d_is_w2_plus_two_w1_over_r() {
    // The Laplacian of a radial function in 3D: W'' + 2W'/r. The trace sums three entries,
    // each two products: 16ε relative to |W''| + 2|W'|/r.
    let mut rng = Rng(13);
    for name in KernelName::ALL {
        let k = kernel(name, 3);
        for _ in 0..50 {
            let h = 0.5 + rng.unit();
            let r: SVector<f64, 3> = random_separation(&k, h, &mut rng);
            let d = r.norm();
            let v = k.radial(d, h);
            let trace = k.hessian(&r, h).trace();
            let expected = v.d2w + 2.0 * v.dw / d;
            let scale = v.d2w.abs() + 2.0 * v.dw.abs() / d;
            assert!(
                (trace - expected).abs() <= 16.0 * f64::EPSILON * scale,
                "{name}: {trace} vs {expected}"
            );
        }
    }
}

#[test]
fn vector_helpers_at_the_origin_give_zero_gradient_and_w2_times_identity() {
    for name in KernelName::ALL {
        let k = kernel(name, 3);
        let zero = SVector::<f64, 3>::zeros();
        assert_eq!(k.gradient(&zero, 1.0), zero);
        let w2 = k.d2w(0.0);
        assert!(w2 < 0.0, "{name}: W''(0) = {w2}");
        assert_eq!(k.hessian(&zero, 1.0), SMatrix::<f64, 3, 3>::identity() * w2);
        // It is the limit: W'(r)/r → W''(0) because W'(0) = 0. At |r| = 1e-6 both W'/r and
        // W'' differ from W''(0) by at most |r|·sup|W'''| near 0; sup|W'''|/|W''(0)| is 3/2 for
        // the cubic spline (f''' = 9/2, f''(0) = −3) and smaller for the others (f'''(0) = 0
        // for the smoother ones, whose difference is O(r²)). So 1e-5 relative bounds it.
        let tiny = SVector::<f64, 3>::new(1e-6, 0.0, 0.0);
        let near = k.hessian(&tiny, 1.0);
        let gap = (near - SMatrix::<f64, 3, 3>::identity() * w2).norm();
        assert!(gap <= 1e-5 * w2.abs(), "{name}: {gap:e}");
    }
}

#[test]
fn radial_values_scale_as_h_to_the_minus_d_minus_derivative_order() {
    // W(r, h) = h⁻ᵈ W(r/h, 1), W' ∝ h⁻ᵈ⁻¹, W'' ∝ h⁻ᵈ⁻². For h a power of two every scaling is
    // exact in binary floating point, so equality is exact; for other h a few roundings
    // (h^k by powi, the divisions): 16ε relative.
    let mut rng = Rng(17);
    for name in KernelName::ALL {
        for dim in DIMS {
            let k = kernel(name, dim);
            for &h in &[0.5, 2.0, 0.25, 0.75, 1.3, 3.7] {
                let dyadic = h == 0.5 || h == 2.0 || h == 0.25;
                for _ in 0..30 {
                    let r = rng.unit() * k.support() * h;
                    let q = r / h;
                    let v = k.radial(r, h);
                    let d = dim as i32;
                    let scaled = [v.w * h.powi(d), v.dw * h.powi(d + 1), v.d2w * h.powi(d + 2)];
                    let unit = [k.w(q), k.dw(q), k.d2w(q)];
                    for (order, (s, u)) in scaled.iter().zip(unit).enumerate() {
                        if dyadic {
                            assert_eq!(*s, u, "{name} {dim}D order {order} h {h} r {r}");
                        } else {
                            assert!(
                                (s - u).abs() <= 16.0 * f64::EPSILON * u.abs(),
                                "{name} {dim}D order {order} h {h} r {r}: {s} vs {u}"
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn kernel_names_round_trip_and_bad_dimensions_are_rejected() {
    for name in KernelName::ALL {
        assert_eq!(name.as_str().parse::<KernelName>(), Ok(name));
        assert_eq!(name.to_string(), name.as_str());
    }
    assert!(matches!(
        "cubic".parse::<KernelName>(),
        Err(KernelError::UnknownKernel { .. })
    ));
    for dim in [0, 4] {
        assert!(matches!(
            Kernel::new(KernelName::CubicSpline, dim),
            Err(KernelError::BadDimension { .. })
        ));
    }
}
