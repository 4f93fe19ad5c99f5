//! Helpers shared by the tests.

use std::path::{Path, PathBuf};

use rupture::scene;
use rupture::sim::Simulation;

/// Folder of the crate (tests run with it as the working directory, but be explicit).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh temporary output folder.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temporary folder")
}

/// Parses scene text (with `--set` style overrides) and builds it, writing into `out`.
pub fn build(text: &str, overrides: &[&str], out: &Path) -> Simulation {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = scene::parse("test.toml", text, &set).unwrap_or_else(|e| panic!("{e}"));
    scene::build(&scene, out.to_path_buf())
}

/// Loads a scene file of inputs/ with overrides and builds it.
pub fn build_file(file: &str, overrides: &[&str], out: &Path) -> Simulation {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scene = scene::load(&root().join(file), &set).unwrap_or_else(|e| panic!("{e}"));
    scene::build(&scene, out.to_path_buf())
}

/// A column of the probe series of a finished run.
pub fn probe(sim: &Simulation, column: &str) -> Vec<f64> {
    sim.probe_series
        .as_ref()
        .and_then(|s| s.column(column))
        .unwrap_or_else(|| panic!("no probe column `{column}`"))
}

/// A column of the globals series.
pub fn global(sim: &Simulation, column: &str) -> Vec<f64> {
    sim.globals_series
        .column(column)
        .unwrap_or_else(|| panic!("no globals column `{column}`"))
}
