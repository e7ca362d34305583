//! sphstab: linear stability analysis of SPH and other meshless particle methods.
//!
//! Map of the crate:
//! - [`real`]: the scalar the discretised equations are written in (f64 or a dual number);
//! - [`poly`]: exact piecewise polynomials with rational coefficients, Sturm root isolation;
//! - [`fastpoly`]: their f64 evaluation, cancellation-free near the breakpoints;
//! - [`kernel`]: the seven SPH kernel families in 1D/2D/3D, exact and fast;
//! - [`kernel_report`]: the kernels' summaries and exact pieces as reports;
//! - [`lattice`]: the six lattices (unit volume per particle) and their neighbour shells;
//! - [`limits`]: the accepted range of every numeric input, and the checks across inputs;
//! - [`integrator`]: the time integrators, each defined once as a step of an abstract system
//!   (used by the stability analysis; below both solver and stability);
//! - [`random`]: the one reproducible pseudo-random generator (SplitMix64);
//! - [`progress`]: the one observer of long work;
//! - [`linalg`]: the linear algebra faer lacks (inverse iteration for a few eigenvectors, the
//!   sparse lowest eigenpairs with their inertia certificate);
//! - [`stability`]: dispersion relations D(k) in closed form and by exact linearisation,
//!   eigen-solves, leapfrog amplification, onset, maps;
//! - [`scheme`]: the discretised equations (density, equation of state, momentum forms,
//!   elasticity, artificial viscosity and stress, shape-function schemes, pair potentials),
//!   generic over the scalar so that the analysis differentiates the solver's own terms;
//! - [`solver`]: the explicit particle solver that integrates them;
//! - [`scene`]: scene files (TOML), validated, the simulation they start (a seeded mode
//!   polarised by the analysis) and its run with diagnostics, snapshots and checkpoints;
//! - [`confirm`]: predicted (analysis) against measured (solver) growth and onset;
//! - [`paper`]: the founding paper's claims reproduced (momentum, MLS fits, gas balloon, three
//!   particles, the Lennard-Jones chain);
//! - [`rings`]: the paper's solid case, colliding rubber rings with and without artificial stress;
//! - [`studies`]: the studies of `sphstab reproduce`, each its data and its verification rows,
//!   and the REPORT.md they make;
//! - [`cost`]: work-precision studies, what each digit of accuracy costs;
//! - [`plot`]: plotters figures, one function per kind of figure;
//! - [`bench_cases`]: the reference problems of `sphstab bench` and the criterion benches;
//! - [`io`]: atomic file output;
//! - [`lock`]: one writer per output directory or file (an exclusive lock, taken over from a
//!   dead holder);
//! - [`vtu`]: ParaView `.vtu` files of particles and their point data;
//! - [`snapshot`]: particle snapshots of other codes and of sphstab read and validated (PySPH
//!   HDF5, VTK legacy and XML, CSV), with a map from each quantity to the file's array;
//! - `oracle`, `verify` (feature `scipy`): the cross-checks against scipy and numpy;
//! - [`cli`]: the `sphstab` command line (argument parsing and output; no numerics).
//!
//! Conventions (units h = c = ρ_ref = 1, σ > 0 in tension, q = Δx/h) are those of
//! docs/conventions.md.
//!
//! Cargo features: `scipy` adds `oracle` (scipy/numpy cross-checks through an embedded
//! Python, pyo3) and `sphstab verify --scipy`; the default build needs no Python.

pub mod bench_cases;
pub mod cli;
pub mod confirm;
pub mod cost;
pub mod fastpoly;
pub mod integrator;
pub mod io;
pub mod kernel;
pub mod kernel_report;
pub mod lattice;
pub mod limits;
pub mod linalg;
pub mod lock;
#[cfg(feature = "scipy")]
pub mod oracle;
pub mod paper;
pub mod plot;
pub mod poly;
pub mod progress;
pub mod random;
pub mod real;
pub mod rings;
pub mod scene;
pub mod scheme;
pub mod snapshot;
pub mod solver;
pub mod stability;
pub mod studies;
#[cfg(feature = "scipy")]
pub mod verify;
pub mod vtu;
