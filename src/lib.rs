//! rupture: explicit dynamics for fluid–structure interaction with fracture.
//!
//! A scene file (TOML) names the parts and interactions to simulate; [`scene::load`] reads and
//! validates it, [`scene::build`] turns it into a [`sim::Simulation`] holding exactly those
//! parts, and [`sim::Simulation::run`] advances them with one explicit driver.

// Vector components over [f64; D] read clearest as indexed loops, which also unroll well.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod contact;
pub mod convergence;
pub mod dem;
pub mod geom;
pub mod grid;
pub mod lbm;
pub mod material;
pub mod output;
pub mod peri;
pub mod scan;
pub mod scene;
pub mod shell;
pub mod sim;
pub mod sph;
