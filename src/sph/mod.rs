//! Weakly-compressible SPH: kernels, equations of state, the particle system and its part.

pub mod build;
pub mod eos;
pub mod kernel;
pub mod outflow;
pub mod part;
pub mod particles;
pub mod system;
pub mod touch;
