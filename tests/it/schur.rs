//! The toolkit's general eigenvalue path (`stability::schur`: the blocked Hessenberg reduction,
//! then the multishift QR with aggressive early deflation) against exact spectra, faer's solver,
//! and the definition of the reduction (an orthogonal similarity to Hessenberg form).
//!
//! Sizes are chosen around the algorithm's switches: below 75 only the double-shift QR runs;
//! from 75 the multishift sweeps and deflation windows; from 590 the windows (96) exceed 75 and
//! are themselves reduced by the multishift QR.

use faer::{Mat, Par};
use num_complex::Complex64;
use sphstab::random::uniform;
use sphstab::stability::schur::{
    HessenbergForm, canonical_phase, general_eigenvalues, hessenberg_reduction,
};

/// Largest distance from each eigenvalue of `a` to the nearest unused one of `b` (a greedy
/// matching, so that a missing or doubled eigenvalue counts).
fn matched_distance(a: &[Complex64], b: &[Complex64]) -> f64 {
    assert_eq!(a.len(), b.len(), "spectra of different sizes");
    let mut used = vec![false; b.len()];
    let mut worst = 0.0_f64;
    for x in a {
        let (mut best, mut at) = (f64::INFINITY, 0);
        for (j, y) in b.iter().enumerate() {
            let d = (x - y).norm();
            if !used[j] && d < best {
                (best, at) = (d, j);
            }
        }
        used[at] = true;
        worst = worst.max(best);
    }
    worst
}

fn random(n: usize, seed: u64) -> Mat<f64> {
    let mut state = seed;
    Mat::from_fn(n, n, |_, _| uniform(&mut state))
}

/// A random orthogonal matrix: the Q of a random matrix's QR factorisation.
fn orthogonal(n: usize, seed: u64) -> Mat<f64> {
    random(n, seed).qr().compute_Q()
}

/// `Q D Qᵀ` for a block-diagonal `D` with real eigenvalues and 2×2 rotations-with-scaling
/// `[a b; −b a]` (eigenvalues `a ± ib`): a normal matrix with a known, perfectly conditioned
/// spectrum.
fn normal_with_spectrum(n: usize, seed: u64) -> (Mat<f64>, Vec<Complex64>) {
    let mut d = Mat::<f64>::zeros(n, n);
    let mut spectrum = Vec::new();
    let mut state = seed ^ 0x5eed;
    let mut i = 0;
    while i < n {
        let a = 3.0 * uniform(&mut state);
        if i + 1 < n && i % 3 == 0 {
            let b = 0.1 + uniform(&mut state).abs();
            d[(i, i)] = a;
            d[(i + 1, i + 1)] = a;
            d[(i, i + 1)] = b;
            d[(i + 1, i)] = -b;
            spectrum.push(Complex64::new(a, b));
            spectrum.push(Complex64::new(a, -b));
            i += 2;
        } else {
            d[(i, i)] = a;
            spectrum.push(Complex64::new(a, 0.0));
            i += 1;
        }
    }
    let q = orthogonal(n, seed);
    (&q * &d * q.transpose(), spectrum)
}

#[test]
fn a_normal_matrix_gives_its_known_spectrum_at_every_switch_of_the_algorithm() {
    // Normal, so each eigenvalue moves by at most the backward error ‖E‖₂ = O(n ε ‖A‖₂);
    // ‖A‖₂ ≤ 3.2 here and 1e-11 leaves room for n ε ≈ 1.6e-13 times a modest constant.
    for (n, seed) in [
        (1, 1),
        (2, 2),
        (3, 3),
        (40, 4),
        (74, 5),
        (76, 6),
        (300, 7),
        (700, 8),
    ] {
        let (a, exact) = normal_with_spectrum(n, seed);
        let ours = general_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
        let err = matched_distance(&ours, &exact);
        assert!(err < 1e-11, "n = {n}: eigenvalue error {err:.2e}");
    }
}

#[test]
fn random_matrices_agree_with_faer_and_their_eigenvalues_sum_to_the_trace() {
    // Random non-normal matrices: eigenvalue condition numbers grow like √n, so two
    // backward-stable solvers differ by about κ n ε ‖A‖; 1e-9 ‖A‖_F is far above that
    // (measured ≤ 5e-13 at n = 1000) and far below any real error.
    for (n, seed) in [(5, 11), (60, 12), (150, 13), (420, 14), (650, 15)] {
        let a = random(n, seed);
        let ours = general_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
        let theirs = a.eigenvalues().expect("faer converges");
        let scale = a.norm_l2();
        let err = matched_distance(&ours, &theirs) / scale;
        assert!(err < 1e-9, "n = {n}: distance to faer's {err:.2e}");
        let trace: f64 = (0..n).map(|i| a[(i, i)]).sum();
        let sum: Complex64 = ours.iter().sum();
        assert!(
            (sum.re - trace).abs() < 1e-12 * n as f64 * scale && sum.im.abs() < 1e-12 * scale,
            "n = {n}: eigenvalue sum {sum} against the trace {trace}"
        );
        // Real matrix: the spectrum is closed under conjugation.
        let conjugates: Vec<Complex64> = ours.iter().map(|z| z.conj()).collect();
        assert!(matched_distance(&ours, &conjugates) < 1e-9 * scale);
    }
}

#[test]
fn the_cyclic_shift_needs_exceptional_shifts_and_gives_the_roots_of_unity() {
    // The cyclic permutation (already Hessenberg, orthogonal): every Francis double shift from
    // its trailing 2×2 leaves it unchanged, so only the exceptional shifts make progress.
    // Its eigenvalues are the n-th roots of unity; well conditioned (normal).
    for n in [12, 100, 300] {
        let a = Mat::<f64>::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
        let ours = general_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
        let roots: Vec<Complex64> = (0..n)
            .map(|k| Complex64::from_polar(1.0, std::f64::consts::TAU * k as f64 / n as f64))
            .collect();
        let err = matched_distance(&ours, &roots);
        assert!(err < 1e-11, "n = {n}: {err:.2e}");
    }
}

#[test]
fn reducible_triangular_and_zero_matrices_are_exact() {
    // Upper triangular: the eigenvalues are the diagonal, and every subdiagonal is already
    // zero, so the QR only reads them off.
    let n = 200;
    let mut state = 21;
    let t = Mat::<f64>::from_fn(n, n, |i, j| if i <= j { uniform(&mut state) } else { 0.0 });
    let ours = general_eigenvalues(t.as_ref(), Par::Seq).expect("converges");
    let diagonal: Vec<Complex64> = (0..n).map(|i| Complex64::new(t[(i, i)], 0.0)).collect();
    assert!(matched_distance(&ours, &diagonal) < 1e-13);
    // Block diagonal of random blocks (the reduction keeps the zero couplings, the QR splits
    // there): the union of the blocks' spectra.
    let (n1, n2) = (90, 130);
    let (b1, b2) = (random(n1, 22), random(n2, 23));
    let a = Mat::<f64>::from_fn(n1 + n2, n1 + n2, |i, j| match (i < n1, j < n1) {
        (true, true) => b1[(i, j)],
        (false, false) => b2[(i - n1, j - n1)],
        _ => 0.0,
    });
    let ours = general_eigenvalues(a.as_ref(), Par::Seq).expect("converges");
    let mut union = general_eigenvalues(b1.as_ref(), Par::Seq).expect("converges");
    union.extend(general_eigenvalues(b2.as_ref(), Par::Seq).expect("converges"));
    assert!(matched_distance(&ours, &union) < 1e-11);
    // Zero and identity: exact.
    for (m, value) in [
        (Mat::<f64>::zeros(120, 120), 0.0),
        (Mat::<f64>::identity(120, 120), 1.0),
    ] {
        let ours = general_eigenvalues(m.as_ref(), Par::Seq).expect("converges");
        assert!(ours.iter().all(|z| *z == Complex64::new(value, 0.0)));
    }
}

#[test]
fn non_finite_input_is_refused() {
    let mut a = random(10, 31);
    a[(3, 4)] = f64::NAN;
    assert!(general_eigenvalues(a.as_ref(), Par::Seq).is_err());
    a[(3, 4)] = f64::INFINITY;
    assert!(general_eigenvalues(a.as_ref(), Par::Seq).is_err());
    assert!(
        general_eigenvalues(Mat::<f64>::zeros(0, 0).as_ref(), Par::Seq)
            .expect("empty")
            .is_empty()
    );
}

#[test]
fn the_hessenberg_entry_point_reads_only_the_hessenberg_part() {
    // Junk below the subdiagonal must not be read: the eigenvalues are those of the clean
    // Hessenberg matrix, which general_eigenvalues (reduction included) gives independently.
    let n = 160;
    let mut state = 41;
    let clean = Mat::<f64>::from_fn(
        n,
        n,
        |i, j| {
            if i <= j + 1 { uniform(&mut state) } else { 0.0 }
        },
    );
    let junk = Mat::<f64>::from_fn(n, n, |i, j| if i > j + 1 { 1e3 } else { clean[(i, j)] });
    let ours = sphstab::stability::schur::hessenberg_eigenvalues(junk.as_ref(), Par::Seq)
        .expect("converges");
    let reference = general_eigenvalues(clean.as_ref(), Par::Seq).expect("converges");
    assert!(matched_distance(&ours, &reference) < 1e-10);
}

#[test]
fn the_reduction_is_an_orthogonal_similarity_to_hessenberg_form() {
    // Rebuild Q = H₀ ⋯ H_{n−3} from the stored reflectors and τ, then check QᵀQ = I and
    // Q H Qᵀ = A. Householder reductions are backward stable, ‖Q H Qᵀ − A‖ ≤ c n ε ‖A‖ with a
    // modest c (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., §19.3); the
    // bound 10 n ε ‖A‖_F is loose enough for every summation order and tight enough that one
    // wrong sign or a skipped update (an O(1) error) fails. Sizes straddle the 32-column panel:
    // below it, one panel, one plus a column, and several with a remainder.
    for (n, seed) in [
        (1, 1),
        (2, 2),
        (3, 3),
        (4, 4),
        (31, 5),
        (33, 6),
        (35, 7),
        (64, 8),
        (65, 9),
        (150, 10),
    ] {
        let a = random(n, seed);
        let mut reduced = a.clone();
        let tau = hessenberg_reduction(reduced.as_mut(), Par::Seq);
        assert_eq!(tau.len(), n.saturating_sub(1));
        let mut q = Mat::<f64>::identity(n, n);
        for c in (0..n.saturating_sub(2)).rev() {
            // q ← H_c q with v = [0 … 0, 1, reduced[c+2.., c]].
            let v: Vec<f64> = (0..n)
                .map(|i| match i {
                    i if i <= c => 0.0,
                    i if i == c + 1 => 1.0,
                    i => reduced[(i, c)],
                })
                .collect();
            for j in 0..n {
                let dot: f64 = (0..n).map(|i| v[i] * q[(i, j)]).sum();
                (0..n).for_each(|i| q[(i, j)] -= tau[c] * v[i] * dot);
            }
        }
        let h = Mat::from_fn(n, n, |i, j| if i <= j + 1 { reduced[(i, j)] } else { 0.0 });
        let tolerance = 10.0 * n as f64 * f64::EPSILON * a.norm_l2().max(1.0);
        let orthogonality = (q.transpose() * &q - Mat::<f64>::identity(n, n)).norm_l2();
        let residual = (&q * &h * q.transpose() - &a).norm_l2();
        assert!(
            orthogonality <= tolerance,
            "n = {n}: ‖QᵀQ − I‖ = {orthogonality:.2e}"
        );
        assert!(
            residual <= tolerance,
            "n = {n}: ‖Q H Qᵀ − A‖ = {residual:.2e} > {tolerance:.2e}"
        );
    }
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
        let form = HessenbergForm::reduce(a.as_ref(), Par::Seq).unwrap();
        let all = form.eigenvalues(Par::Seq).unwrap();
        let chosen: Vec<Complex64> = all.iter().copied().step_by(5).collect();
        let vectors = form.eigenvectors(&chosen).unwrap();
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
    let form = HessenbergForm::reduce(a.as_ref(), Par::Seq).unwrap();
    let twos: Vec<Complex64> = form
        .eigenvalues(Par::Seq)
        .unwrap()
        .into_iter()
        .filter(|l| (l - 2.0).norm() < 1e-10)
        .collect();
    assert_eq!(twos.len(), 2, "the double eigenvalue is found twice");
    let v = form.eigenvectors(&twos).unwrap();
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
