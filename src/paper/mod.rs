//! Reproductions of the founding paper's claims (Swegle, "Conservation of momentum and tensile
//! instability in particle methods"), each a computation the `reproduce` studies draw and the
//! tests check:
//! - [`momentum`]: which shape-function schemes conserve linear momentum (section 3);
//! - [`fits`]: SPH and MLS fits of a constant field near voids and boundaries (Figure 3);
//! - [`balloon`]: a gas balloon released into vacuum, SPH against MLS;
//! - [`three_particles`]: the three-particle line in tension;
//! - [`lj_chain`]: the Lennard-Jones chain clumping past the inflection (section 5).

pub mod balloon;
pub mod fits;
pub mod lj_chain;
pub mod momentum;
pub mod three_particles;
