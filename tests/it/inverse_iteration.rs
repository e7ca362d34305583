//! Inverse iteration for the eigenvectors of a few chosen eigenvalues (`linalg`): on the
//! symmetric tridiagonal (`inverse_iteration`, carried back through faer's tridiagonalisation by
//! `dense::lowest_symmetric_eigenpairs`) and on faer's Hessenberg form (`hessenberg_vectors`,
//! `dense::Hessenberg`), against closed-form eigenvectors, residual bounds and faer's vectors.
//!
//! Symmetric tolerances: each computed `x` is an exact eigenvector of a matrix within
//! `8 n ε ‖A‖₂` (inverse iteration stops once the residual is of that order; the
//! back-transformation is orthogonal), so `‖A x − λ x‖₂ ≤ 8 n ε ‖A‖₂`, and by the Davis–Kahan
//! sin θ theorem its angle to the true eigenvector is at most that residual over the gap to the
//! rest of the spectrum. Vectors of different clusters (gaps above 10⁻³ ‖T‖₁ ≥ 10⁻³ ‖A‖₂) are
//! then orthogonal to `2 · 8 n ε · 10³`; inside a cluster, Gram–Schmidt makes them orthogonal to
//! a few ε.

use crate::common;

use common::Rng;
use faer::{Mat, Par};
use num_complex::Complex64;
use sphstab::linalg::dense::{Hessenberg, lowest_symmetric_eigenpairs};
use sphstab::linalg::hessenberg_vectors::canonical_phase;
use sphstab::linalg::inverse_iteration::tridiagonal_eigenvectors;
use sphstab::random::uniform;

const EPS: f64 = f64::EPSILON;

/// Orders around faer's block sizes, where the blocked reduction changes path.
const ORDERS: [usize; 12] = [1, 2, 3, 5, 31, 32, 33, 63, 64, 65, 97, 200];

/// A random orthogonal matrix: the product of `n` Householder reflectors `I − 2 u uᵀ / uᵀu`
/// with random `u`, built here independently of the code under test.
fn random_orthogonal(n: usize, rng: &mut Rng) -> Mat<f64> {
    let mut q = Mat::<f64>::identity(n, n);
    for _ in 0..n.min(8) {
        let u: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
        let uu: f64 = u.iter().map(|x| x * x).sum();
        // q ← q (I − 2 u uᵀ / uᵀu)
        for r in 0..n {
            let qu: f64 = (0..n).map(|c| q[(r, c)] * u[c]).sum();
            for c in 0..n {
                q[(r, c)] -= 2.0 * qu * u[c] / uu;
            }
        }
    }
    q
}

/// `Q diag(λ) Qᵀ`, exactly symmetric (the lower triangle mirrored).
fn with_spectrum(lambda: &[f64], rng: &mut Rng) -> Mat<f64> {
    let n = lambda.len();
    let q = random_orthogonal(n, rng);
    let mut a = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        for i in j..n {
            let v: f64 = (0..n).map(|k| q[(i, k)] * lambda[k] * q[(j, k)]).sum();
            a[(i, j)] = v;
            a[(j, i)] = v;
        }
    }
    a
}

fn max_distance(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn second_difference_eigenvectors_match_their_closed_form() {
    // T = tridiag(−1, 2, −1): x_k(j) = √(2/(n+1)) sin(jkπ/(n+1)), λ_k = 4 sin²(kπ/2(n+1)).
    // Directly on T (no reduction), each within 8nε‖T‖/gap_k (‖T‖ ≤ 4) of the closed form.
    for n in [1usize, 2, 3, 5, 31, 64, 200] {
        let lambda = |k: usize| {
            let s = (k as f64 * std::f64::consts::PI / (2.0 * (n as f64 + 1.0))).sin();
            4.0 * s * s
        };
        let count = n.min(6);
        let exact: Vec<f64> = (1..=count).map(lambda).collect();
        let d = vec![2.0; n];
        let e = vec![-1.0; n - 1];
        let x = tridiagonal_eigenvectors(&d, &e, &exact).expect("converges");
        for (k, v) in x.iter().enumerate() {
            let mut closed: Vec<f64> = (1..=n)
                .map(|j| {
                    let arg = (j * (k + 1)) as f64 * std::f64::consts::PI / (n as f64 + 1.0);
                    (2.0 / (n as f64 + 1.0)).sqrt() * arg.sin()
                })
                .collect();
            if dot(&closed, v) < 0.0 {
                closed.iter_mut().for_each(|c| *c = -*c);
            }
            // The gap of λ_{k+1} to its neighbours λ_k and λ_{k+2}.
            let gap = [k, k + 2]
                .into_iter()
                .filter(|&m| (1..=n).contains(&m))
                .map(|m| (lambda(m) - lambda(k + 1)).abs())
                .fold(f64::INFINITY, f64::min);
            let err = max_distance(v, &closed);
            let tol = 8.0 * n as f64 * EPS * 4.0 / gap.min(4.0);
            assert!(err <= tol, "n = {n}, k = {}: {err:e} > {tol:e}", k + 1);
        }
    }
}

#[test]
fn eigenvectors_through_the_reduction_have_small_residuals_and_are_orthonormal() {
    // Random spectra, a triple eigenvalue and a near-double one (clusters: Gram–Schmidt), a
    // graded run; the eight lowest modes of each at orders around the panel width.
    let mut rng = Rng(31);
    for (case, n) in ORDERS.into_iter().chain([40, 90]).enumerate() {
        let lambda: Vec<f64> = (0..n)
            .map(|i| match (case % 3, i) {
                (0, _) => rng.uniform(),
                (1, 0..3) => -1.0,
                (1, 3) => -0.5,
                (1, 4) => -0.5 + 1e-13,
                (1, _) => rng.unit(),
                (_, i) => -(10f64.powi(-(i as i32 % 12))),
            })
            .collect();
        let a = with_spectrum(&lambda, &mut rng);
        let norm = lambda.iter().fold(0.0_f64, |m, l| m.max(l.abs()));
        let count = n.min(8);
        let (mut vals, u) =
            lowest_symmetric_eigenpairs(a.clone(), count, Par::Seq).expect("converges");
        vals.truncate(count);
        let x: Vec<Vec<f64>> = (0..count)
            .map(|k| (0..n).map(|r| u[(r, k)]).collect())
            .collect();
        for (k, (l, v)) in vals.iter().zip(&x).enumerate() {
            let residual = (0..n)
                .map(|r| {
                    let av: f64 = (0..n).map(|c| a[(r, c)] * v[c]).sum();
                    (av - l * v[r]).powi(2)
                })
                .sum::<f64>()
                .sqrt();
            let tol = 8.0 * n as f64 * EPS * norm;
            assert!(
                residual <= tol,
                "n = {n}, mode {k}: residual {residual:e} > {tol:e}"
            );
            for (m, w) in x.iter().enumerate().take(k + 1) {
                let g = dot(v, w) - if m == k { 1.0 } else { 0.0 };
                let tol = 2.0 * 8.0 * n as f64 * EPS * 1e3;
                assert!(g.abs() <= tol, "n = {n}, modes {k}, {m}: {g:e} > {tol:e}");
            }
        }
    }
}

fn random(n: usize, seed: u64) -> Mat<f64> {
    let mut state = seed;
    Mat::from_fn(n, n, |_, _| uniform(&mut state))
}

/// A random orthogonal matrix: the Q of a random matrix's QR factorisation.
fn orthogonal(n: usize, seed: u64) -> Mat<f64> {
    random(n, seed).qr().compute_Q()
}

/// `‖A x − λ x‖₂` for the unit `x`.
fn residual(a: &Mat<f64>, lambda: Complex64, x: &[Complex64]) -> f64 {
    let n = a.nrows();
    (0..n)
        .map(|i| {
            let ax: Complex64 = (0..n).map(|j| a[(i, j)] * x[j]).sum();
            (ax - lambda * x[i]).norm_sqr()
        })
        .sum::<f64>()
        .sqrt()
}

#[test]
fn inverse_iteration_gives_eigenvectors_of_real_and_complex_eigenvalues() {
    // Random non-normal matrices, every fifth eigenvalue (real ones and complex pairs). The
    // growth test accepts y = (H − λI)⁻¹ x only when ‖y‖₁ ≥ 0.1/√n from ‖x‖₁ = n ε ‖H‖₁, so
    // the unit vector's residual is at most 10 n^{3/2} ε ‖H‖₁ in the 1-norm (and so in the
    // 2-norm), Q being orthogonal; the solve's own backward error is smaller. Each vector is
    // also faer's up to a phase (|x^H y| = 1 to 1e-8: the eigenvalues are separated by more
    // than 1e-3 ‖A‖, so both vectors are within κ ε ‖A‖ / gap ≪ 1e-8 of the truth).
    for (n, seed) in [(3, 41), (40, 42), (120, 43)] {
        let a = random(n, seed);
        let form = Hessenberg::reduce(a.clone(), Par::Seq).unwrap();
        let all = a.eigenvalues().unwrap();
        let chosen: Vec<Complex64> = all.iter().copied().step_by(5).collect();
        let vectors = form.eigenvectors(&chosen, Par::Seq).unwrap();
        let norm1 = (0..n)
            .map(|j| (0..n).map(|i| a[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let bound = 10.0 * (n as f64).powf(1.5) * f64::EPSILON * norm1;
        let theirs = a.eigen().unwrap();
        assert!(
            chosen.iter().any(|l| l.im != 0.0),
            "n = {n}: a complex eigenvalue is tested"
        );
        for (lambda, x) in chosen.iter().zip(&vectors) {
            let unit = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            assert!((unit - 1.0).abs() < 1e-12);
            let r = residual(&a, *lambda, x);
            assert!(
                r <= bound,
                "n = {n}, λ = {lambda}: residual {r:.2e} > {bound:.2e}"
            );
            let k = (0..n)
                .min_by(|&i, &j| {
                    (theirs.S()[i] - lambda)
                        .norm()
                        .total_cmp(&(theirs.S()[j] - lambda).norm())
                })
                .unwrap();
            let gap = all
                .iter()
                .filter(|m| (*m - lambda).norm() > 1e-9 * norm1)
                .map(|m| (m - lambda).norm())
                .fold(f64::INFINITY, f64::min);
            if gap > 1e-3 * norm1 {
                let y = theirs.U().col(k);
                let ynorm = (0..n).map(|i| y[i].norm_sqr()).sum::<f64>().sqrt();
                let overlap = (0..n).map(|i| x[i].conj() * y[i]).sum::<Complex64>().norm() / ynorm;
                assert!(
                    (overlap - 1.0).abs() < 1e-8,
                    "n = {n}, λ = {lambda}: |x^H y| = {overlap}"
                );
            }
        }
    }
}

#[test]
fn a_double_eigenvalue_gets_two_independent_eigenvectors() {
    // Q diag(2, 2, 3, …) Qᵀ: the QR returns 2 twice (to round-off), and each copy's inverse
    // iteration would find the same vector were the second not orthogonalised against the
    // first inside the cluster. Both must be eigenvectors (the residual bound of the test
    // above) and orthogonal to round-off (1e-10 ≫ the √ε-cluster's effect on a normal matrix).
    let n = 30;
    let q = orthogonal(n, 51);
    let d = Mat::from_fn(n, n, |i, j| {
        if i == j {
            if i < 2 { 2.0 } else { 3.0 + i as f64 }
        } else {
            0.0
        }
    });
    let a = &q * &d * q.transpose();
    let form = Hessenberg::reduce(a.clone(), Par::Seq).unwrap();
    let twos: Vec<Complex64> = a
        .eigenvalues()
        .unwrap()
        .into_iter()
        .filter(|l| (l - 2.0).norm() < 1e-10)
        .collect();
    assert_eq!(twos.len(), 2, "the double eigenvalue is found twice");
    let v = form.eigenvectors(&twos, Par::Seq).unwrap();
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let bound = 10.0 * (n as f64).powf(1.5) * f64::EPSILON * norm1;
    for (lambda, x) in twos.iter().zip(&v) {
        assert!(residual(&a, *lambda, x) <= bound);
    }
    let overlap = v[0]
        .iter()
        .zip(&v[1])
        .map(|(x, y)| x.conj() * y)
        .sum::<Complex64>()
        .norm();
    assert!(overlap < 1e-10, "|x₁^H x₂| = {overlap:e}");
}

#[test]
fn the_canonical_phase_makes_the_sum_of_squares_real_and_keeps_real_vectors_real() {
    // i·(3, 4)/5 turns back to a real vector; a general complex vector gets Σ x_i² ≥ 0 real,
    // and the norm of its real part is the largest over 72 trial phases (to 1e-12).
    let mut x = vec![Complex64::new(0.0, 0.6), Complex64::new(0.0, 0.8)];
    canonical_phase(&mut x);
    assert!(x.iter().all(|v| v.im.abs() < 1e-15) && (x[0].re.abs() - 0.6).abs() < 1e-15);
    let mut y = vec![
        Complex64::new(0.3, 0.4),
        Complex64::new(-0.5, 0.2),
        Complex64::new(0.1, -0.6),
    ];
    canonical_phase(&mut y);
    let square: Complex64 = y.iter().map(|v| v * v).sum();
    assert!(square.im.abs() < 1e-15 && square.re >= 0.0);
    let real_norm = |t: f64| {
        y.iter()
            .map(|v| (v * Complex64::from_polar(1.0, t)).re.powi(2))
            .sum::<f64>()
    };
    let best = (0..72)
        .map(|k| real_norm(k as f64 * std::f64::consts::PI / 36.0))
        .fold(0.0, f64::max);
    assert!(real_norm(0.0) >= best - 1e-12);
}
