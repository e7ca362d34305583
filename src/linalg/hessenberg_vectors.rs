//! Right eigenvectors of an upper Hessenberg matrix for given eigenvalues, by inverse iteration
//! (LAPACK's `dhsein` with `dlaein`; Wilkinson, The Algebraic Eigenvalue Problem, 1965, ch. 9):
//! `O(n²)` per vector, against the `O(n³)` of every eigenvector.
//!
//! For an eigenvalue `λ` the Hessenberg `B = H − λI` is factorised `P L U` by Gaussian
//! elimination with partial pivoting, which on a Hessenberg matrix only ever exchanges
//! neighbouring rows; it is done column by column (each column takes the earlier steps' row
//! exchanges and eliminations, then gives its own), so that every access is down a column.
//! Pivots smaller than `ε₃ = ε ‖H‖₁` are raised to it. From the start vector with every entry
//! `ε₃`, one solve `B y = x` makes `‖y‖₁ ≥ 0.1/√n` when `λ` is an eigenvalue accurate to
//! `O(ε ‖H‖)` (the growth test of `dlaein`); if it does not, the next start vector of `dlaein`'s
//! sequence is tried. Eigenvalues within `√ε ‖H‖₁` of an earlier one of the list are a cluster
//! (a multiple eigenvalue computed twice): each of their iterates is orthogonalised against the
//! cluster's earlier vectors, so that a multiple eigenvalue gets independent vectors of its
//! eigenspace.
//!
//! Why it stays: faer's general decomposition gives every eigenvector (an `n × n` complex
//! matrix); `modes` wants a few. Measured on `sphstab modes corrected1276.toml --scheme
//! corrected --top 5` (docs/performance.md): 35.0 s and 221 MiB with faer's eigenvalues,
//! faer's Hessenberg reduction and this inverse iteration, against 35.5 s and 380 MiB with
//! faer's `eigen` (medians; 1.7× smaller).

use faer::MatRef;
use faer::linalg::evd::EvdError;
use num_complex::Complex64;

/// The unit roundoff as LAPACK's `dlamch('P')` takes it.
const ULP: f64 = f64::EPSILON;
/// The smallest normal number (`dlamch('S')`).
const SAFE_MIN: f64 = f64::MIN_POSITIVE;

/// Start vectors tried per eigenvalue before giving up.
const MAX_STARTS: usize = 5;

/// `|re| + |im|`, LAPACK's `cabs1`: the pivoting and growth measure.
fn abs1(z: Complex64) -> f64 {
    z.re.abs() + z.im.abs()
}

/// The factors of `H − λI`: `U` packed by columns (column j holds rows `0..=j`), and for each
/// elimination step whether rows j and j + 1 were exchanged and the multiplier.
struct Factors {
    u: Vec<Complex64>,
    exchanged: Vec<bool>,
    multiplier: Vec<Complex64>,
}

impl Factors {
    /// Factorises `H − λI` for the Hessenberg part of `h`, pivots raised to `eps3`.
    fn new(h: MatRef<'_, f64>, lambda: Complex64, eps3: f64) -> Self {
        let n = h.nrows();
        let mut f = Factors {
            u: Vec::with_capacity(n * (n + 1) / 2),
            exchanged: vec![false; n],
            multiplier: vec![Complex64::ZERO; n],
        };
        let mut column = vec![Complex64::ZERO; n];
        for j in 0..n {
            let rows = (j + 2).min(n);
            for (i, x) in column[..rows].iter_mut().enumerate() {
                *x = Complex64::from(h[(i, j)]);
            }
            column[j] -= lambda;
            for i in 0..j {
                if f.exchanged[i] {
                    column.swap(i, i + 1);
                }
                let above = column[i];
                column[i + 1] -= f.multiplier[i] * above;
            }
            if j + 1 < n && abs1(column[j + 1]) > abs1(column[j]) {
                f.exchanged[j] = true;
                column.swap(j, j + 1);
            }
            if abs1(column[j]) < eps3 {
                column[j] = Complex64::from(eps3);
            }
            if j + 1 < n {
                f.multiplier[j] = column[j + 1] / column[j];
            }
            f.u.extend_from_slice(&column[..=j]);
        }
        f
    }

    /// `x ← (H − λI)⁻¹ x`.
    fn solve(&self, x: &mut [Complex64]) {
        let n = x.len();
        for i in 0..n.saturating_sub(1) {
            if self.exchanged[i] {
                x.swap(i, i + 1);
            }
            let above = x[i];
            x[i + 1] -= self.multiplier[i] * above;
        }
        for j in (0..n).rev() {
            let column = &self.u[j * (j + 1) / 2..][..=j];
            x[j] /= column[j];
            let xj = x[j];
            for (xi, uij) in x[..j].iter_mut().zip(column) {
                *xi -= xj * uij;
            }
        }
    }
}

/// Unit right eigenvectors of the Hessenberg part of `h` for `lambdas`, in the basis of `h`
/// (not yet carried back through the reduction). A vector that fails the growth test from
/// every start gives `EvdError::NoConvergence`.
pub fn hessenberg_eigenvectors(
    h: MatRef<'_, f64>,
    lambdas: &[Complex64],
) -> Result<Vec<Vec<Complex64>>, EvdError> {
    assert_eq!(h.nrows(), h.ncols(), "a square matrix");
    let n = h.nrows();
    let norm1 = (0..n)
        .map(|j| (0..(j + 2).min(n)).map(|i| h[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let eps3 = (ULP * norm1).max(SAFE_MIN);
    let cluster_gap = ULP.sqrt() * norm1;
    let root_n = (n as f64).sqrt();
    let mut vectors: Vec<Vec<Complex64>> = Vec::with_capacity(lambdas.len());
    for (k, &lambda) in lambdas.iter().enumerate() {
        let cluster: Vec<usize> = (0..k)
            .filter(|&i| (lambdas[i] - lambda).norm() <= cluster_gap)
            .collect();
        let factors = Factors::new(h, lambda, eps3);
        let mut accepted = None;
        for start in 0..MAX_STARTS {
            // dlaein's start vectors: all ε₃, then ε₃ (1, 1/(√n+1), …) with one entry
            // lowered by ε₃ √n, a different one each time.
            let mut x = vec![Complex64::from(eps3); n];
            if start > 0 {
                x[1..]
                    .iter_mut()
                    .for_each(|v| *v = Complex64::from(eps3 / (root_n + 1.0)));
                x[(n - start % n) % n] -= eps3 * root_n;
            }
            factors.solve(&mut x);
            for &i in &cluster {
                orthogonalise(&mut x, &vectors[i]);
            }
            let growth: f64 = x.iter().map(|v| abs1(*v)).sum();
            if !growth.is_finite() {
                return Err(EvdError::NoConvergence);
            }
            if growth >= 0.1 / root_n {
                accepted = Some(x);
                break;
            }
        }
        let mut x = accepted.ok_or(EvdError::NoConvergence)?;
        let norm = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        x.iter_mut().for_each(|v| *v /= norm);
        vectors.push(x);
    }
    Ok(vectors)
}

/// `x ← x − q (q^H x)` for the unit `q`.
fn orthogonalise(x: &mut [Complex64], q: &[Complex64]) {
    let dot: Complex64 = q.iter().zip(x.iter()).map(|(q, x)| q.conj() * x).sum();
    for (x, q) in x.iter_mut().zip(q) {
        *x -= dot * q;
    }
}

/// Turns the unit `x` by the phase that makes `Σ x_i²` real and non-negative, which gives the
/// real part `Re x` its largest norm over all phases (`‖Re(e^{iθ} x)‖² = (1 + Re(e^{2iθ} Σ x_i²))
/// / 2`): a mode shape that does not depend on the solver's arbitrary phase. A real vector is
/// left real (its sign is the solver's).
pub fn canonical_phase(x: &mut [Complex64]) {
    let square: Complex64 = x.iter().map(|v| v * v).sum();
    if square.norm() > 0.0 {
        let turn = Complex64::from_polar(1.0, -0.5 * square.arg());
        x.iter_mut().for_each(|v| *v *= turn);
    }
}
