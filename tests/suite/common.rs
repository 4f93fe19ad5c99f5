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

/// A free 2 cm block of water (linear EOS, Wendland C2, spacing 2 mm) with no gravity, for
/// tests that set the particles' densities by hand: density diffusion, the cavitation floor
/// and the equation of state come from each test's overrides.
pub const WATER_BLOCK: &str = r#"
[run]
dimension = 3
end_time = 1.0
cfl = 0.25
output_interval = 1.0
domain = { min = [-0.05, -0.05, -0.05], max = [0.07, 0.07, 0.07] }

[sph]
spacing = 2.0e-3
kernel = "wendland_c2"
smoothing_ratio = 1.3
alpha = 0.1

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 1450.0

[[part]]
name = "block"
kind = "sph"
material = "water"
region.box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.02] }

[output]
vtk = false
"#;

/// Sets the density (and the predictor's) of every particle of [`water_block`]'s liquid to
/// `rho` at its position, before `initialise`.
pub fn set_block_densities(sim: &mut Simulation, rho: impl Fn(&[f64; 3]) -> f64) {
    let l = &mut water_block(sim).liquid;
    for i in 0..l.len() {
        let r = rho(&l.x[i]);
        l.rho[i] = r;
        l.rhop[i] = r;
    }
}

/// The liquid of a scene whose first part is a 3-D Wendland C2 SPH system ([`WATER_BLOCK`]).
pub fn water_block(
    sim: &mut Simulation,
) -> &mut rupture::sph::system::System<3, rupture::sph::kernel::WendlandC2> {
    sim.parts[0]
        .as_any_mut()
        .and_then(|a| a.downcast_mut())
        .expect("the first part is a 3-D Wendland C2 SPH system")
}
