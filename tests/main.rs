//! Verification and regression tests of rupture (one binary; heavy cases run in release only:
//! `cargo test --release`).

mod suite;
