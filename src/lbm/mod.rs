//! Lattice Boltzmann fluid in two dimensions (D2Q9).
//!
//! Lattice units are internal: spacing, step and reference density are 1, so the kinematic
//! viscosity is ν = (τ − ½)/3 and the sound speed 1/√3. [`units::LatticeUnits`] converts from
//! the physical viscosity, spacing and τ or Δt a scene gives. The collision is BGK or TRT
//! ([`collision`]); TRT with Λ = 3/16 is the default. [`lattice::Lattice`] holds the
//! populations and advances them with one fused stream–collide pass.

pub mod collision;
pub mod d2q9;
pub mod lattice;
pub mod part;
pub mod units;

pub use collision::{Bgk, Collision, CollisionModel, Trt};
pub use lattice::{Face, Faces, Lattice, Psm};
pub use units::LatticeUnits;
