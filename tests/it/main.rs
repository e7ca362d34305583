//! The integration tests, one binary: each module is one capability or claim (a separate
//! `tests/*.rs` crate would link the whole library again). `common` holds what they share.

mod checkpoint;
mod choose;
mod cli;
mod cli_docs;
mod common;
mod cost;
mod cost_kernels;
mod damping;
mod density_diffusion;
mod durability;
mod grad_h;
mod hard_analysis;
mod hard_cases;
mod hostile_input;
mod integrators;
mod invariants;
mod inverse_iteration;
mod kernel_file;
mod kernels;
mod linearised;
mod lock;
mod modes;
#[cfg(feature = "scipy")]
mod oracle;
mod pair_sum;
mod paper;
mod poly;
mod reproduce;
mod scenes;
mod schemes;
mod shard;
mod snapshots;
mod solid;
mod solver;
mod solver_integrators;
mod sparse_modes;
mod stability;
mod total_lagrangian;
mod transport_velocity;
mod wendland;
