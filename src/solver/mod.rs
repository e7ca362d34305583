//! The explicit particle solver: it integrates the same discretised equations
//! ([`crate::scheme`]) that the stability analysis linearises.
//!
//! - [`particles`]: particle state and the periodic/open box;
//! - [`neighbours`]: cell-list neighbour search, rebuilt every step;
//! - [`fluid`]: the fluid right-hand side and the kick-drift-kick step;
//! - [`lattice_block`]: periodic blocks of the six lattices with a seeded mode;
//! - [`growth`]: measuring a mode's exponential growth rate;
//! - [`output`]: diagnostics CSV, VTK snapshots and their ParaView series;
//! - [`scene`]: scene files (TOML), validated, and the simulation they start.

pub mod fluid;
pub mod growth;
pub mod lattice_block;
pub mod neighbours;
pub mod output;
pub mod particles;
pub mod scene;
