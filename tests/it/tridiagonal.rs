//! The toolkit's dense symmetric eigen path (`stability::tridiagonal`: blocked Householder
//! tridiagonalisation and the root-free QL; `stability::inverse_iteration`: eigenvectors of the
//! few wanted modes, carried back through the reflectors) against closed-form spectra and
//! eigenvectors, exact invariances and faer.
//!
//! Tolerances: Householder tridiagonalisation and the QL are backward stable, the computed
//! eigenvalues being exact for `A + E` with `‖E‖₂ ≤ c n ε ‖A‖₂` (Higham, *Accuracy and
//! Stability of Numerical Algorithms*, 2nd ed., §19.3; Parlett, *The Symmetric Eigenvalue
//! Problem*, §8.9), and Weyl's theorem bounds each eigenvalue's error by `‖E‖₂`. Forming the
//! test matrices `Q Λ Qᵀ` in floating point adds an error of the same kind. The tests allow
//! `8 n ε ‖A‖₂`; a wrong reflector, panel update or shift gives errors of order ‖A‖.
//!
//! Eigenvectors: each computed `x` is an exact eigenvector of a matrix within `8 n ε ‖A‖₂`
//! (inverse iteration stops once the residual is of that order; the back-transformation is
//! orthogonal), so `‖A x − λ x‖₂ ≤ 8 n ε ‖A‖₂`, and by the Davis–Kahan sin θ theorem its angle
//! to the true eigenvector is at most that residual over the gap to the rest of the spectrum.
//! Vectors of different clusters (gaps above 10⁻³ ‖T‖₁ ≥ 10⁻³ ‖A‖₂) are then orthogonal to
//! `2 · 8 n ε · 10³`; inside a cluster, Gram–Schmidt makes them orthogonal to a few ε.

use crate::common;

use common::Rng;
use faer::{Mat, Par, Side};
use sphstab::linalg::inverse_iteration::{lowest_eigenpairs, tridiagonal_eigenvectors};
use sphstab::stability::tridiagonal::{symmetric_eigenvalues, tridiagonal_eigenvalues};

const EPS: f64 = f64::EPSILON;

/// Orders around the panel width (32) and its multiples, where the blocked code changes path.
const ORDERS: [usize; 12] = [1, 2, 3, 5, 31, 32, 33, 63, 64, 65, 97, 200];

/// A random orthogonal matrix: the product of `n` Householder reflectors `I − 2 u uᵀ / uᵀu`
/// with random `u`, built here independently of the code under test.
fn random_orthogonal(n: usize, rng: &mut Rng) -> Mat<f64> {
    let mut q = Mat::<f64>::identity(n, n);
    for _ in 0..n.min(8) {
        let u: Vec<f64> = (0..n).map(|_| rng.symmetric()).collect();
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

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

fn max_distance(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn second_difference_matrix_matches_its_closed_form_spectrum() {
    // T = tridiag(−1, 2, −1) of order n has λ_k = 4 sin²(kπ / 2(n+1)), k = 1..n; rotated by a
    // random Q so that the reduction has work to do.
    let mut rng = Rng(11);
    for n in ORDERS {
        let exact: Vec<f64> = (1..=n)
            .map(|k| {
                let s = (k as f64 * std::f64::consts::PI / (2.0 * (n as f64 + 1.0))).sin();
                4.0 * s * s
            })
            .collect();
        let a = with_spectrum(&exact, &mut rng);
        let ours = symmetric_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
        let err = max_distance(&ours, &sorted(exact));
        let tol = 8.0 * n as f64 * EPS * 4.0;
        assert!(err <= tol, "n = {n}: error {err:e} > {tol:e}");
    }
}

#[test]
fn kac_matrix_has_its_integer_spectrum() {
    // The Sylvester–Kac matrix, symmetrised: zero diagonal, e_i = √(i (n − i)); its
    // eigenvalues are the integers −(n−1), −(n−3), …, n−1. Directly through the root-free QL,
    // and rotated through the whole path.
    let mut rng = Rng(5);
    for n in [1usize, 2, 3, 4, 10, 33, 100, 400] {
        let exact: Vec<f64> = (0..n).map(|k| 2.0 * k as f64 - (n as f64 - 1.0)).collect();
        let mut d = vec![0.0; n];
        let mut e: Vec<f64> = (1..n).map(|i| ((i * (n - i)) as f64).sqrt()).collect();
        tridiagonal_eigenvalues(&mut d, &mut e).expect("converges");
        let norm = (n as f64 - 1.0).max(1.0);
        let err = max_distance(&d, &exact);
        assert!(err <= 8.0 * n as f64 * EPS * norm, "QL, n = {n}: {err:e}");
        if n <= 100 {
            let a = with_spectrum(&exact, &mut rng);
            let ours = symmetric_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
            let err = max_distance(&ours, &exact);
            assert!(
                err <= 8.0 * n as f64 * EPS * norm,
                "dense, n = {n}: {err:e}"
            );
        }
    }
}

#[test]
fn a_diagonal_matrix_comes_back_exactly() {
    // Every reflector is the identity (τ = 0) and every off-diagonal is zero, so nothing is
    // rounded: the eigenvalues are the diagonal entries, sorted, bit for bit.
    let mut rng = Rng(2);
    for n in ORDERS {
        let diag: Vec<f64> = (0..n)
            .map(|i| match i % 4 {
                0 => 0.0,
                1 => -rng.symmetric().abs() * 1e-300,
                _ => rng.symmetric() * 1e3,
            })
            .collect();
        let a = Mat::from_fn(n, n, |r, c| if r == c { diag[r] } else { 0.0 });
        let ours = symmetric_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
        assert_eq!(ours, sorted(diag), "n = {n}");
    }
}

#[test]
fn clustered_zero_and_graded_spectra_are_resolved() {
    // Ten eigenvalues within 1e-12 of 1, five exact zeros, a graded run 10^-k and negatives.
    let mut rng = Rng(8);
    for n in [70usize, 150] {
        let lambda: Vec<f64> = (0..n)
            .map(|i| match i {
                0..10 => 1.0 + 1e-12 * i as f64,
                10..15 => 0.0,
                15..40 => 10f64.powi(-((i - 15) as i32)),
                _ => -(i as f64) / n as f64,
            })
            .collect();
        let a = with_spectrum(&lambda, &mut rng);
        let ours = symmetric_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
        let err = max_distance(&ours, &sorted(lambda));
        let tol = 8.0 * n as f64 * EPS * 1.0;
        assert!(err <= tol, "n = {n}: {err:e} > {tol:e}");
    }
}

#[test]
fn agrees_with_faer_on_random_symmetric_matrices() {
    let mut rng = Rng(17);
    for case in 0..40 {
        let n = 1 + (rng.next_u64() % 130) as usize;
        let m = Mat::<f64>::from_fn(n, n, |_, _| rng.symmetric());
        let a = Mat::from_fn(n, n, |r, c| 0.5 * (m[(r, c)] + m[(c, r)]));
        let ours = symmetric_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
        let faer = a.self_adjoint_eigenvalues(Side::Lower).expect("converges");
        let norm = faer.iter().fold(0.0_f64, |x, l| x.max(l.abs()));
        let err = max_distance(&ours, &faer);
        // Both are within 8 n ε ‖A‖ of the truth.
        let tol = 16.0 * n as f64 * EPS * norm;
        assert!(err <= tol, "case {case}, n = {n}: {err:e} > {tol:e}");
    }
}

#[test]
fn power_of_two_scaling_commutes_exactly() {
    // Reflectors, panel updates and the QL's own power-of-two block scaling are all
    // homogeneous, so eig(2^p A) = 2^p eig(A) bit for bit while nothing overflows or
    // underflows, here at 2^±900.
    let mut rng = Rng(23);
    let n = 75;
    let m = Mat::<f64>::from_fn(n, n, |_, _| rng.symmetric());
    let a = Mat::from_fn(n, n, |r, c| 0.5 * (m[(r, c)] + m[(c, r)]));
    let base = symmetric_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
    for p in [900, -900] {
        let s = 2f64.powi(p);
        let scaled = Mat::from_fn(n, n, |r, c| a[(r, c)] * s);
        let ours = symmetric_eigenvalues(scaled.as_ref(), Par::Seq).expect("converges");
        let expect: Vec<f64> = base.iter().map(|l| l * s).collect();
        assert_eq!(ours, expect, "2^{p}");
    }
}

#[test]
fn parallel_panel_updates_give_the_same_spectrum() {
    let mut rng = Rng(29);
    let n = 300;
    let m = Mat::<f64>::from_fn(n, n, |_, _| rng.symmetric());
    let a = Mat::from_fn(n, n, |r, c| 0.5 * (m[(r, c)] + m[(c, r)]));
    let seq = symmetric_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
    let par = symmetric_eigenvalues(a.as_ref(), Par::rayon(2)).expect("converges");
    let norm = seq.iter().fold(0.0_f64, |x, l| x.max(l.abs()));
    assert!(max_distance(&seq, &par) <= 8.0 * n as f64 * EPS * norm);
}

#[test]
fn non_finite_entries_are_refused_and_empty_input_is_empty() {
    for bad in [f64::NAN, f64::INFINITY] {
        let mut a = Mat::<f64>::identity(40, 40);
        a[(30, 3)] = bad;
        assert!(symmetric_eigenvalues(a.as_ref(), Par::Seq).is_err());
    }
    let empty = Mat::<f64>::zeros(0, 0);
    assert!(
        symmetric_eigenvalues(empty.as_ref(), Par::Seq)
            .expect("empty")
            .is_empty()
    );
    let one = Mat::from_fn(1, 1, |_, _| -3.5);
    assert_eq!(
        symmetric_eigenvalues(one.as_ref(), Par::Seq).expect("1 × 1"),
        vec![-3.5]
    );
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
                (0, _) => rng.symmetric(),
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
        let (mut vals, x) = lowest_eigenpairs(a.as_ref(), count, Par::Seq).expect("converges");
        vals.truncate(count);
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
