//! The discretised equations, defined once: the pair terms and constitutive laws that the
//! explicit solver integrates and that the stability analysis linearises (docs/conventions.md,
//! "Conventions").
//!
//! - [`fluid`]: summation and continuity density, the linear equation of state, the symmetric
//!   and the paper's EQ 11 momentum forms, Monaghan's artificial viscosity;
//! - [`continuity`]: the continuity equation and δ-SPH density diffusion (Molteni &
//!   Colagrossi 2009; Antuono et al. 2010);
//! - [`elastic`]: Hooke's law with the Jaumann stress rate and the SPH velocity gradient
//!   (Gray, Monaghan & Swift 2001);
//! - [`artificial_stress`]: Monaghan's (2000) artificial stress against the tensile
//!   instability, in principal axes as in Gray, Monaghan & Swift (2001);
//! - [`total_lagrangian`]: total Lagrangian SPH of an elastic solid (reference-configuration
//!   kernels and corrected gradients, Hooke or Saint Venant–Kirchhoff, Ganzenmüller's hourglass
//!   control);
//! - [`transport`]: the transport-velocity formulation's drift correction (Adami, Hu &
//!   Adams 2013);
//! - [`shape`]: the shape-function schemes (SPH, corrected SPH, MLS, symmetrised MLS) and
//!   [`potential`] the pair potentials (Lennard-Jones, gravity), as pair forces in
//!   [`forces`]; [`mls`] builds the moving-least-squares shape functions.
//!
//! The scalar terms are generic over [`Real`] (f64, or a dual number): the solver runs them at
//! f64 and the linearisation (`stability::linearised`) differentiates the same code exactly.

pub mod artificial_stress;
pub mod cloud;
pub mod continuity;
pub mod elastic;
pub mod fluid;
pub mod forces;
pub mod grad_h;
pub mod mls;
pub mod potential;
pub mod shape;
pub mod total_lagrangian;
pub mod transport;

pub use artificial_stress::ArtificialStress;
pub use continuity::{DensityDiffusion, DiffusionForm};
pub use elastic::Elastic;
pub use fluid::{
    ArtificialViscosity, DensityForm, LinearEos, MomentumForm, MomentumName, Paper, Symmetric,
};
pub use transport::TransportVelocity;

pub use crate::lattice::Mat3;

pub use crate::real::Real;
