//! The linear algebra the analysis needs beyond faer's decompositions, apart from the physics:
//! eigenvectors of a few chosen eigenvalues by inverse iteration on faer's reductions
//! ([`dense`], [`inverse_iteration`], [`hessenberg_vectors`]).

pub mod dense;
pub mod hessenberg_vectors;
pub mod inverse_iteration;
