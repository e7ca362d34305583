//! Dense eigen-solves that return every eigenvalue but the eigenvectors of only a few: faer's
//! reductions (tridiagonal, Hessenberg) and eigenvalue solvers, and inverse iteration
//! ([`super::inverse_iteration`], [`super::hessenberg_vectors`]) for the few eigenvectors, which
//! faer does not offer (its decompositions give all `n` of them, `O(n³)` flops and `n²` numbers).
//!
//! The reductions and eigenvalue solvers are faer's: a hand-written blocked
//! tridiagonalisation and multishift QR measure at most 1.43× faster on `sphstab modes` for the
//! configurations of docs/performance.md (free 70² body `--path dense`, corrected 1276-particle
//! body), below the 1.5× that would pay for them.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
use faer::linalg::evd::tridiag::{tridiag_in_place, tridiag_in_place_scratch};
use faer::linalg::evd::{EvdError, tridiagonal_self_adjoint_evd};
use faer::linalg::householder::{
    apply_block_householder_sequence_on_the_left_in_place_scratch,
    apply_block_householder_sequence_on_the_left_in_place_with_conj,
};
use faer::linalg::qr::no_pivoting::factor::recommended_block_size;
use faer::linalg::temp_mat_scratch;
use faer::{Col, Conj, Mat, Par};
use num_complex::Complex64;

use super::hessenberg_vectors::{canonical_phase, hessenberg_eigenvectors};
use super::inverse_iteration::tridiagonal_eigenvectors;

/// Non-finite entries give `EvdError::NoConvergence` (faer's reductions would carry NaN on).
fn check_finite(a: &Mat<f64>) -> Result<(), EvdError> {
    assert_eq!(a.nrows(), a.ncols(), "a square matrix");
    if a.col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
        return Err(EvdError::NoConvergence);
    }
    Ok(())
}

/// Every eigenvalue of the symmetric `a` (its lower triangle read; reduced in place, so
/// consumed), ascending, and unit eigenvectors of the `count` lowest (columns): faer's
/// blocked tridiagonalisation `A = Q T Qᵀ` and its QR on `T` for the eigenvalues, inverse
/// iteration on `T` ([`tridiagonal_eigenvectors`]) for the vectors, carried back by `Q`
/// (faer's block Householder product). `O(n³)` flops for the reduction, `O(n²)` per vector.
pub fn lowest_symmetric_eigenpairs(
    mut a: Mat<f64>,
    count: usize,
    par: Par,
) -> Result<(Vec<f64>, Mat<f64>), EvdError> {
    check_finite(&a)?;
    let n = a.nrows();
    let count = count.min(n);
    if n == 0 {
        return Ok((Vec::new(), Mat::zeros(0, 0)));
    }
    let block = recommended_block_size::<f64>(n, n);
    let mut householder = Mat::<f64>::zeros(block, n - 1);
    let mut memory = MemBuffer::try_new(StackReq::any_of(&[
        tridiag_in_place_scratch::<f64>(n, par, Default::default()),
        temp_mat_scratch::<f64>(n, 1).array(2),
        apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(n - 1, block, count),
    ]))
    .map_err(|_| EvdError::NoConvergence)?;
    let stack = MemStack::new(&mut memory);
    tridiag_in_place(
        a.as_mut(),
        householder.as_mut(),
        par,
        stack,
        Default::default(),
    );
    let d: Vec<f64> = (0..n).map(|i| a[(i, i)]).collect();
    let e: Vec<f64> = (0..n - 1).map(|i| a[(i + 1, i)]).collect();
    let (diag, sub) = (
        Col::from_fn(n, |i| d[i]),
        Col::from_fn(n, |i| e.get(i).copied().unwrap_or(0.0)),
    );
    let mut values = Col::<f64>::zeros(n);
    tridiagonal_self_adjoint_evd(
        diag.as_diagonal(),
        sub.as_diagonal(),
        values.as_diagonal_mut(),
        None,
        par,
        stack,
        Default::default(),
    )?;
    let values: Vec<f64> = values.iter().copied().collect();
    let vectors = tridiagonal_eigenvectors(&d, &e, &values[..count])?;
    let mut u = Mat::<f64>::from_fn(n, count, |r, k| vectors[k][r]);
    if n > 1 {
        apply_block_householder_sequence_on_the_left_in_place_with_conj(
            a.as_ref().submatrix(1, 0, n - 1, n - 1),
            householder.as_ref(),
            Conj::No,
            u.as_mut().subrows_mut(1, n - 1),
            par,
            stack,
        );
    }
    Ok((values, u))
}

/// The Hessenberg form `A = Q H Qᵀ` of a real square matrix by faer's blocked reduction, kept
/// for the eigenvectors of chosen eigenvalues.
pub struct Hessenberg {
    /// `H` in the upper Hessenberg part, `Q`'s reflectors below the subdiagonal.
    reduced: Mat<f64>,
    /// faer's block Householder factors of `Q`.
    householder: Mat<f64>,
}

impl Hessenberg {
    /// Reduces `a` (consumed); non-finite entries give `EvdError::NoConvergence`.
    pub fn reduce(mut a: Mat<f64>, par: Par) -> Result<Self, EvdError> {
        check_finite(&a)?;
        let n = a.nrows();
        let block = recommended_block_size::<f64>(n, n);
        let mut householder = Mat::<f64>::zeros(block, n.saturating_sub(1));
        let mut memory = MemBuffer::try_new(hessenberg_in_place_scratch::<f64>(
            n,
            block,
            par,
            Default::default(),
        ))
        .map_err(|_| EvdError::NoConvergence)?;
        hessenberg_in_place(
            a.as_mut(),
            householder.as_mut(),
            par,
            MemStack::new(&mut memory),
            Default::default(),
        );
        Ok(Hessenberg {
            reduced: a,
            householder,
        })
    }

    /// Unit right eigenvectors `x` (`A x = λ x`) for the eigenvalues `lambdas`: inverse
    /// iteration on `H` ([`hessenberg_eigenvectors`]), carried back by `Q`, each turned by
    /// [`canonical_phase`]. A failed iteration gives `EvdError::NoConvergence`.
    pub fn eigenvectors(
        &self,
        lambdas: &[Complex64],
        par: Par,
    ) -> Result<Vec<Vec<Complex64>>, EvdError> {
        let n = self.reduced.nrows();
        let mut vectors = hessenberg_eigenvectors(self.reduced.as_ref(), lambdas)?;
        if n > 1 {
            // Q applied to the real and imaginary parts, side by side.
            let k = vectors.len();
            let mut parts = Mat::<f64>::from_fn(n, 2 * k, |r, c| {
                let z = vectors[c / 2][r];
                if c % 2 == 0 { z.re } else { z.im }
            });
            let block = self.householder.nrows();
            let mut memory = MemBuffer::try_new(
                apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(
                    n - 1,
                    block,
                    2 * k,
                ),
            )
            .map_err(|_| EvdError::NoConvergence)?;
            apply_block_householder_sequence_on_the_left_in_place_with_conj(
                self.reduced.as_ref().submatrix(1, 0, n - 1, n - 1),
                self.householder.as_ref(),
                Conj::No,
                parts.as_mut().subrows_mut(1, n - 1),
                par,
                MemStack::new(&mut memory),
            );
            for (j, v) in vectors.iter_mut().enumerate() {
                for (r, z) in v.iter_mut().enumerate() {
                    *z = Complex64::new(parts[(r, 2 * j)], parts[(r, 2 * j + 1)]);
                }
            }
        }
        for x in &mut vectors {
            canonical_phase(x);
        }
        Ok(vectors)
    }
}
