//! The explicit particle solver: it integrates the same discretised equations
//! ([`crate::scheme`]) that the stability analysis linearises.
//!
//! - [`particles`]: particle state and the periodic/open box;
//! - [`neighbours`]: cell-list neighbour search, rebuilt every step;
//! - [`fluid`]: the fluid right-hand side and the kick-drift-kick step;
//! - [`lattice_block`]: periodic blocks of the six lattices with a seeded mode;
//! - [`growth`]: measuring a mode's exponential growth rate.

pub mod fluid;
pub mod growth;
pub mod lattice_block;
pub mod neighbours;
pub mod particles;
