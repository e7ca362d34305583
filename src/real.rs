//! The scalar the discretised equations are written in, below everything that evaluates them
//! (polynomials, kernels, schemes), so that each of those depends on it and not on each other.

/// A real scalar the discretised equations can be evaluated in: f64, or a forward-mode dual
/// number (`num_dual::Dual64`) carrying one exact directional derivative along.
pub trait Real: num_dual::DualNum<Primitive = f64> + Copy + Send + Sync {}

impl<T: num_dual::DualNum<Primitive = f64> + Copy + Send + Sync> Real for T {}
