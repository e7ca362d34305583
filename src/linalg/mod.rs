//! The linear algebra the analysis needs beyond faer's decompositions, apart from the physics:
//! eigenvectors of a few chosen eigenvalues by inverse iteration on faer's reductions
//! ([`dense`], [`inverse_iteration`], [`hessenberg_vectors`]), and the lowest eigenpairs of a
//! sparse symmetric matrix by shifted subspace iteration with faer's sparse Cholesky, certified
//! by the inertia of an `LDLᵀ` factorisation, in faer's AMD order ([`sparse`]).
//! faer offers neither: its decompositions give every eigenvector, and its sparse module has
//! factorisations but no eigen-solver.

pub mod dense;
pub mod hessenberg_vectors;
pub mod inverse_iteration;
pub mod sparse;

/// Why a solve of this module gave no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinalgError {
    /// A dense eigen-solve did not converge, or the matrix has non-finite entries.
    #[error("the eigen-solver did not converge")]
    NoConvergence,
    /// The subspace iteration did not reach its residual tolerance.
    #[error(
        "the sparse eigen-solve did not converge in {iterations} iterations (largest relative \
         residual of the wanted modes {residual:.1e}, tolerance {tolerance:.0e})"
    )]
    SparseNoConvergence {
        iterations: usize,
        residual: f64,
        tolerance: f64,
    },
    /// The inertia of `S − σI`, σ just below the last reported value, counts more eigenvalues
    /// below σ than the block found there.
    #[error(
        "the sparse eigen-solve missed eigenvalues: {below} lie below {cut:.6e} (LDLᵀ inertia) \
         but the block found {found}"
    )]
    SparseMissed {
        below: usize,
        found: usize,
        cut: f64,
    },
    /// The sparse factorisation could not be made (memory, or an index overflow).
    #[error("the sparse factorisation failed: {0}")]
    SparseFactorisation(String),
}

impl From<faer::linalg::evd::EvdError> for LinalgError {
    fn from(_: faer::linalg::evd::EvdError) -> Self {
        LinalgError::NoConvergence
    }
}
