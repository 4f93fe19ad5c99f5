//! Geometry: particle lattices and cell lists.

pub mod cells;
pub mod lattice;
