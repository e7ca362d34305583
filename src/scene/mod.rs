//! Scene files (TOML): a periodic lattice block or bodies (box, disc, ring, bar) cut from a
//! lattice, a fluid or an elastic solid, the initial state (background stress, velocities, a
//! seeded mode or jitter), the effects to compute, the step (fixed or CFL) and the outputs;
//! the simulation a scene starts, and its run to the end with diagnostics, snapshots and
//! checkpoints. Every key, its type, unit, default and accepted range are listed in
//! `docs/scenes.md`. Unknown keys, wrong types and out-of-range values are refused with
//! `FILE:LINE: key: message` naming the accepted range.
//!
//! This module sits above the particle solver ([`crate::solver`]) and the stability analysis
//! ([`crate::stability`]): a scene's seeded mode takes its polarisation and growth rate from
//! the analysis of the scene's lattice, and the solver integrates it. The solver itself does
//! not know about scene files.
//!
//! - `schema`: the serde types of the file, each value with its span;
//! - `error`: [`SceneError`] and how a byte offset becomes `FILE:LINE: key`;
//! - `parse`: reading the file and validating each section's values;
//! - `bodies`: validating `[[body]]` tables;
//! - `effects`: validating `[effects]` against the material and scheme;
//! - `limits`: what only the whole scene tells (size, box, mode, keys that need another);
//! - `geometry`: shapes, bodies and the lattice sites they hold;
//! - `build`: the validated [`Scene`], its model and the simulation it starts;
//! - [`run`]: running a scene to its end with diagnostics, snapshots and a summary;
//! - [`checkpoint`]: the state an interrupted run resumes from.
//!
//! What is validated, before anything is allocated:
//! - the file: at most [`MAX_SCENE_BYTES`], UTF-8 (the line and key of the first bad byte),
//!   TOML (syntax errors, duplicate keys, numbers that overflow f64 or i64, wrong types and
//!   unknown keys name their line and dotted key), and not empty;
//! - every number: finite (`nan` and `inf` are TOML floats and are refused) and in the range
//!   its message states; every vector: one component per dimension;
//! - consistency: one of spacing and h_over_dx, one of dt and cfl, a block or bodies, keys a
//!   shape or material does not take, a seeded mode that fits the periodic box, effects the
//!   material and scheme take, `grow` and `amplitude` only with a mode, `seed` only with
//!   jitter, a box longer than twice the support;
//! - size: at most [`MAX_PARTICLES`] particles, [`MAX_NEIGHBOURS`] neighbours per particle,
//!   [`MAX_PAIRS`] neighbour pairs, [`MAX_BODIES`] bodies, and at most [`MAX_STEPS`] steps (a
//!   fixed step: end/dt; a CFL step: a lower bound from Δt ≤ cfl·h/c).

mod bodies;
mod build;
pub mod checkpoint;
mod effects;
mod error;
mod geometry;
mod limits;
mod modes;
mod parse;
pub mod run;
mod schema;

pub use build::{Material, Running, Scene, Step};
pub use error::SceneError;
pub use geometry::{Body, Geometry, Shape};
pub use modes::modes_configuration;

/// Largest number of particles a scene may create (about 0.5 GiB of particle state; the
/// neighbour lists are bounded by [`MAX_PAIRS`]).
pub const MAX_PARTICLES: usize = 2_000_000;
/// Largest number of steps a scene may ask for.
pub const MAX_STEPS: f64 = 1e8;
/// Largest number of lattice sites within a particle's kernel support, V_d (R/q)^d for the
/// support R and spacing q = Δx/h (the periodic block's lattice sums hold half of them).
pub const MAX_NEIGHBOURS: f64 = 1e5;
/// Largest estimated number of neighbour pairs, particles × min(neighbours, particles − 1):
/// at 48 bytes per neighbour and 4 per Verlet candidate, about 10 GiB of neighbour lists
/// (2e6 particles with 100 neighbours each, a 3D block at h/Δx = 1.3).
pub const MAX_PAIRS: f64 = 2e8;
/// Largest number of `[[body]]` tables.
pub const MAX_BODIES: usize = 1000;
/// Largest number of lattice cells covering the bodies (their sites are generated and cut
/// to shape; four times [`MAX_PARTICLES`] leaves room for round shapes and several sites per
/// cell).
pub const MAX_BODY_CELLS: u64 = 4 * MAX_PARTICLES as u64;
/// Largest scene file: a scene is a few hundred bytes, [`MAX_BODIES`] bodies some 200 kB.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;
