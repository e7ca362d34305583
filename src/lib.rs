//! sphstab: linear stability analysis of SPH and other meshless particle methods.
//!
//! Map of the crate:
//! - [`poly`]: exact piecewise polynomials with rational coefficients, Sturm root isolation;
//! - [`fastpoly`]: their f64 evaluation, cancellation-free near the breakpoints;
//! - [`kernel`]: the seven SPH kernel families in 1D/2D/3D, exact and fast;
//! - [`lattice`]: the six lattices (unit volume per particle) and their neighbour shells;
//! - [`stability`]: dispersion relations D(k) in closed form and by exact linearisation,
//!   eigen-solves, leapfrog amplification, onset, maps;
//! - [`scheme`]: the discretised equations (density, equation of state, momentum forms,
//!   elasticity, artificial viscosity and stress, shape-function schemes, pair potentials),
//!   generic over the scalar so that the analysis differentiates the solver's own terms;
//! - [`solver`]: the explicit particle solver that integrates them;
//! - [`confirm`]: predicted (analysis) against measured (solver) growth and onset;
//! - [`seed`]: the seed's claims reproduced (momentum, MLS fits, gas balloon, three particles);
//! - [`rings`]: the seed's solid case, colliding rubber rings with and without artificial stress;
//! - [`plot`]: plotters figures, one function per kind of figure;
//! - [`io`]: atomic file output;
//! - [`vtu`]: ParaView `.vtu` files of particles and their point data;
//! - [`allocator`]: the binary's malloc policy (freed buffers kept for the next step, large
//!   blocks on huge pages);
//! - [`cli`]: the `sphstab` command line (argument parsing and output; no numerics).
//!
//! Conventions (units h = c = ρ_ref = 1, σ > 0 in tension, q = Δx/h) are those of
//! docs/conventions.md.
//!
//! Cargo features: `scipy` adds `oracle` (scipy/numpy cross-checks through an embedded
//! Python, pyo3) and `sphstab verify --scipy`; the default build needs no Python.

pub mod allocator;
pub mod cli;
pub mod confirm;
pub mod cost;
pub mod fastpoly;
pub mod io;
pub mod kernel;
pub mod lattice;
#[cfg(feature = "scipy")]
pub mod oracle;
pub mod plot;
pub mod poly;
pub mod progress;
pub mod random;
pub mod rings;
pub mod scheme;
pub mod seed;
pub mod solver;
pub mod stability;
#[cfg(feature = "scipy")]
pub mod verify;
pub mod vtu;
