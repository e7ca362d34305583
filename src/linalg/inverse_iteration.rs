//! Eigenvectors of a symmetric tridiagonal matrix for given eigenvalues, by inverse iteration
//! with reorthogonalisation inside clusters: LAPACK's `dstein` (Jessup & Ipsen, "Improving the
//! accuracy of inverse iteration", SIAM J. Sci. Stat. Comput. 13, 1992).
//!
//! For each eigenvalue `λ` (ascending), `(T − λI) x_{k+1} = x_k` is solved by Gaussian
//! elimination with partial pivoting (`dgttrf`/`dgttrs`), pivots smaller than `ε‖T‖₁` raised to
//! it. An eigenvalue accurate to `O(ε‖T‖)` makes one step grow the eigenvector's component by
//! `~1/ε`; the iteration stops two steps after the growth first exceeds `1/√(10 n)` times
//! `‖T‖₁/ε`'s scale (dstein's `dtpcrt` test on a start vector scaled to `n ε‖T‖₁`). Eigenvalues
//! closer than `10 ε |λ|` to the previous one are moved apart by that much, and each iterate
//! is orthogonalised (modified Gram–Schmidt) against the earlier vectors of its cluster, the
//! run of eigenvalues whose gaps are below `10⁻³ ‖T‖₁`.
//!
//! Why it stays: faer's self-adjoint decomposition gives all `n` eigenvectors (`O(n³)` flops
//! and an `n × n` matrix); `modes` wants a few. [`super::dense::lowest_symmetric_eigenpairs`]
//! runs this on faer's tridiagonal and carries the vectors back through faer's reflectors:
//! `O(n)` per step and `O(n²)` per vector. Measured on `sphstab modes` (docs/performance.md):
//! the free 30 × 30 body's `--path dense --top 5` took 1.98 s and 70 MiB this way against
//! 3.73 s and 173 MiB with faer's full decomposition (medians; 1.9× faster, 2.5× smaller).

use faer::linalg::evd::EvdError;

use crate::random::uniform;

/// Inverse-iteration steps allowed per eigenvector (dstein's `MAXITS`).
const MAX_STEPS: usize = 5;
/// Steps taken after the growth test first passes (dstein's `EXTRA`).
const EXTRA_STEPS: usize = 2;

/// Unit eigenvectors of the symmetric tridiagonal (`d`, `e`) for the eigenvalues `lambdas`
/// (ascending, e.g. faer's eigenvalues of the tridiagonal).
/// A vector whose iteration does not pass the growth test in `MAX_STEPS` (5) steps gives
/// `EvdError::NoConvergence`.
pub fn tridiagonal_eigenvectors(
    d: &[f64],
    e: &[f64],
    lambdas: &[f64],
) -> Result<Vec<Vec<f64>>, EvdError> {
    let n = d.len();
    assert_eq!(e.len(), n.saturating_sub(1));
    if n == 0 {
        return Ok(vec![Vec::new(); lambdas.len()]);
    }
    // ‖T‖₁, then T scaled by a power of two to ‖T‖₁ ≈ 1 (exact), so that a growth of 1/ε
    // cannot overflow.
    let norm1 = (0..n)
        .map(|i| {
            d[i].abs()
                + if i > 0 { e[i - 1].abs() } else { 0.0 }
                + if i + 1 < n { e[i].abs() } else { 0.0 }
        })
        .fold(0.0, f64::max);
    let scale = if norm1 > 0.0 {
        2.0_f64.powi(-norm1.log2().round() as i32)
    } else {
        1.0
    };
    let (d, e): (Vec<f64>, Vec<f64>) = (
        d.iter().map(|x| x * scale).collect(),
        e.iter().map(|x| x * scale).collect(),
    );
    let norm1 = norm1 * scale;
    let eps = f64::EPSILON * 0.5;
    let cluster_gap = 1e-3 * norm1;
    let criterion = (0.1 / n as f64).sqrt();
    let mut vectors: Vec<Vec<f64>> = Vec::with_capacity(lambdas.len());
    let mut cluster_start = 0;
    let mut previous = f64::NEG_INFINITY;
    let mut state = 0x5EED_u64;
    for (j, &lambda) in lambdas.iter().enumerate() {
        let mut x = lambda * scale;
        if j > 0 {
            let pert = 10.0 * (eps * x).abs();
            if x - previous < pert {
                x = previous + pert;
            }
            if x - previous > cluster_gap {
                cluster_start = j;
            }
        }
        previous = x;
        let lu = ShiftedLu::new(&d, &e, x, eps * norm1);
        let mut b: Vec<f64> = (0..n).map(|_| uniform(&mut state)).collect();
        let mut passed = 0;
        for _ in 0..MAX_STEPS {
            // Start scaled as dstein's: ‖b‖₁ = n ‖T‖₁ max(ε, |u_nn|).
            let one: f64 = b.iter().map(|v| v.abs()).sum();
            let target = n as f64 * norm1 * eps.max(lu.last_pivot().abs());
            b.iter_mut().for_each(|v| *v *= target / one);
            lu.solve(&mut b);
            for earlier in &vectors[cluster_start..j] {
                let dot: f64 = earlier.iter().zip(&b).map(|(a, c)| a * c).sum();
                b.iter_mut().zip(earlier).for_each(|(v, u)| *v -= dot * u);
            }
            let max = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if !max.is_finite() {
                return Err(EvdError::NoConvergence);
            }
            if max >= criterion {
                passed += 1;
                if passed > EXTRA_STEPS {
                    break;
                }
            }
        }
        if passed == 0 {
            return Err(EvdError::NoConvergence);
        }
        // Unit 2-norm, the largest component positive (dstein's sign convention).
        let big = b
            .iter()
            .copied()
            .max_by(|a, c| a.abs().total_cmp(&c.abs()))
            .unwrap_or(0.0);
        let norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        let f = big.signum() / norm;
        b.iter_mut().for_each(|v| *v *= f);
        vectors.push(b);
    }
    Ok(vectors)
}

/// `T − λI = P L U` of a tridiagonal by partial pivoting (LAPACK `dgttrf`): `U` has the
/// diagonal `u`, the first and second superdiagonals `u1`, `u2`; `l` the multipliers and
/// `swapped[i]` whether rows `i`, `i + 1` were interchanged.
struct ShiftedLu {
    u: Vec<f64>,
    u1: Vec<f64>,
    u2: Vec<f64>,
    l: Vec<f64>,
    swapped: Vec<bool>,
}

impl ShiftedLu {
    /// Factors `T − λI`; pivots of magnitude below `tol` become `±tol` (dstein's perturbation
    /// of a singular factor, which inverse iteration wants nearly singular, never singular).
    fn new(d: &[f64], e: &[f64], lambda: f64, tol: f64) -> Self {
        let n = d.len();
        let mut u: Vec<f64> = d.iter().map(|x| x - lambda).collect();
        let mut u1 = e.to_vec();
        let mut u2 = vec![0.0; n.saturating_sub(2)];
        let mut l = e.to_vec();
        let mut swapped = vec![false; n.saturating_sub(1)];
        for i in 0..n.saturating_sub(1) {
            if u[i].abs() >= l[i].abs() {
                if u[i] != 0.0 {
                    let fact = l[i] / u[i];
                    l[i] = fact;
                    u[i + 1] -= fact * u1[i];
                } else {
                    l[i] = 0.0;
                }
            } else {
                let fact = u[i] / l[i];
                u[i] = l[i];
                l[i] = fact;
                let temp = u1[i];
                u1[i] = u[i + 1];
                u[i + 1] = temp - fact * u[i + 1];
                if i + 2 < n {
                    u2[i] = u1[i + 1];
                    u1[i + 1] *= -fact;
                }
                swapped[i] = true;
            }
        }
        for p in &mut u {
            if p.abs() < tol {
                *p = if *p < 0.0 { -tol } else { tol };
            }
        }
        ShiftedLu {
            u,
            u1,
            u2,
            l,
            swapped,
        }
    }

    /// The last pivot `u_nn`.
    fn last_pivot(&self) -> f64 {
        self.u[self.u.len() - 1]
    }

    /// `b ← (T − λI)⁻¹ b` (LAPACK `dgttrs`).
    fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        for i in 0..n.saturating_sub(1) {
            if self.swapped[i] {
                let temp = b[i];
                b[i] = b[i + 1];
                b[i + 1] = temp - self.l[i] * b[i];
            } else {
                b[i + 1] -= self.l[i] * b[i];
            }
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            if i + 1 < n {
                s -= self.u1[i] * b[i + 1];
            }
            if i + 2 < n {
                s -= self.u2[i] * b[i + 2];
            }
            b[i] = s / self.u[i];
        }
    }
}
