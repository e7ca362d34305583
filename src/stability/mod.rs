//! Linear (von Neumann) stability analysis of SPH on uniform lattices: the closed-form dynamical
//! matrix, its eigen-solves, every integrator's amplification and stable step ([`integrators`],
//! [`timestep`]), k-sample sets, onset and maps; the
//! linearisation of any scheme or pair potential by dual numbers ([`linearised`]) and the
//! potential chains' onset ([`chain_potential`]); the first-order linearisation of schemes
//! with an integrated density, δ-SPH included ([`state_space`]), and of the
//! transport-velocity formulation ([`transport`]); the modes of configurations under those
//! first-order schemes ([`first_order`]).

pub mod chain_potential;
pub mod choose;
pub mod configuration;
pub mod dispersion;
pub mod dispersion_report;
pub mod eigen;
pub mod first_order;
pub mod grad_h;
pub mod integrators;
pub mod ksamples;
pub mod leapfrog;
pub mod linearised;
pub mod map;
pub mod merge;
pub mod modes;
pub mod onset;
pub mod pairing;
pub mod regions;
pub mod scheme_map;
pub mod shard;
pub mod sparse_modes;
pub mod state_space;
pub mod sweep;
pub mod symbolic;
pub mod timestep;
pub mod total_lagrangian;
pub mod transport;
