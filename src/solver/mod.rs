//! The explicit particle solver: it integrates the same discretised equations
//! ([`crate::scheme`]) that the stability analysis linearises.
//!
//! - [`particles`]: particle state and the periodic/open box;
//! - [`neighbour_list`]: the lists of neighbour pairs the passes sum over;
//! - [`neighbours`]: cell-list neighbour search and the Verlet list, updated every step;
//! - [`model`]: what a simulation computes (material, effects) and the effect counters;
//! - [`pair_sum`]: sums over pairs, each pair evaluated once, deterministic in parallel;
//! - [`rhs`]: the density, velocity-gradient and acceleration passes;
//! - [`simulation`]: the kick-drift-kick step and the conserved quantities;
//! - [`stepper`]: the step of any other integrator of [`crate::integrator`];
//! - [`lattice_block`]: periodic blocks of the six lattices with a seeded mode;
//! - [`growth`]: measuring a mode's exponential growth rate;
//! - [`output`]: diagnostics CSV, VTK snapshots and their ParaView series (read back by
//!   [`crate::snapshot`]).
//!
//! The solver does not read scene files nor use the analysis: [`crate::scene`] sits above
//! both, builds a [`simulation::Simulation`] from a scene and runs it.

pub mod growth;
pub mod lattice_block;
pub mod model;
pub mod neighbour_list;
pub mod neighbours;
pub mod output;
pub mod pair_sum;
pub mod particles;
pub mod rhs;
pub mod simulation;
pub mod stepper;
