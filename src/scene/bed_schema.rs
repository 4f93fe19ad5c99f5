//! Scene tables of the erodible bed on the grid fluid: `[[part]] kind = "bed"`,
//! `[[interaction]] kind = "ibm"` and `[[probe]] kind = "erosion"`.

use serde::Deserialize;

/// `[[part]]` with `kind = "bed"`: a 3-D bond-based peridynamic bed of cubic particles on a
/// lattice, its bottom layers fixed to a rigid wall, advanced in the RK3 sub-stages of the grid
/// fluid it is coupled to.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BedPart {
    pub name: String,
    /// A material with kind = "peri" (ν = 1/4).
    pub material: String,
    /// Particles along x, y, z.
    pub cells: Vec<usize>,
    /// Particle edge Δs [m].
    pub spacing: f64,
    /// Corner of the lowest particle cell [m].
    #[serde(default)]
    pub origin: Option<Vec<f64>>,
    /// Horizon δ/Δs.
    #[serde(default = "default_bed_horizon")]
    pub horizon: f64,
    /// Bottom layers held at rest.
    #[serde(default = "default_fixed_layers")]
    pub fixed_layers: usize,
    /// Periodic along x and y.
    #[serde(default = "default_bed_periodic")]
    pub periodic: Vec<bool>,
    #[serde(default)]
    pub quadrature: BedQuadrature,
}

fn default_bed_horizon() -> f64 {
    3.0
}

fn default_fixed_layers() -> usize {
    3
}

fn default_bed_periodic() -> Vec<bool> {
    vec![true, true]
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum BedQuadrature {
    #[default]
    Full,
    PartialVolume,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum IbmKernel {
    /// Roma, Peskin & Berger's three-point regularised delta.
    #[default]
    Roma,
}

/// `[[interaction]]` with `kind = "ibm"`: a bed in a grid fluid by multi-direct forcing, the
/// fluid's stresses on the bed by normal probes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IbmSpec {
    /// [grid_fluid part, bed part].
    pub between: Vec<String>,
    /// Forcing passes per sub-stage.
    #[serde(default = "default_ibm_iterations")]
    pub iterations: usize,
    #[serde(default)]
    pub kernel: IbmKernel,
    /// Normal-probe length over the grid spacing Δx.
    #[serde(default = "default_probe_cells")]
    pub probe_length: f64,
    /// ρ_f [kg/m³]: the grid fluid's pressure and viscosity are per unit density.
    #[serde(default = "default_fluid_density")]
    pub fluid_density: f64,
    /// Markers retracted into the bed along the normal, over Δx.
    #[serde(default = "default_retraction")]
    pub retraction: f64,
    /// Hold the grid points inside the bed (below the markers) at the bed's velocity.
    #[serde(default = "default_hold_interior")]
    pub hold_interior: bool,
    /// Mass-proportional damping of the bed's free particles [1/s].
    #[serde(default)]
    pub bed_damping: f64,
    /// What loads the bed: the forcing's reaction or the normal probes' tractions.
    #[serde(default)]
    pub bed_load: crate::grid::bed_coupling::BedLoad,
    /// How the bed is advanced: the fluid's RK3 or velocity Verlet over the fluid's step.
    #[serde(default)]
    pub bed_integrator: crate::grid::bed_coupling::BedIntegrator,
    /// The Verlet bed's force pass once per this many fluid steps.
    #[serde(default = "default_bed_interval")]
    pub bed_interval: usize,
}

fn default_bed_interval() -> usize {
    1
}

fn default_hold_interior() -> bool {
    true
}

fn default_retraction() -> f64 {
    0.3
}

fn default_ibm_iterations() -> usize {
    3
}

fn default_probe_cells() -> f64 {
    2.0
}

fn default_fluid_density() -> f64 {
    1000.0
}

/// `[[probe]]` with `kind = "erosion"`: the erosion of a bed (columns in the README).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ErosionProbe {
    pub name: String,
    pub part: String,
    /// The erosion rate is the eroded fraction gained over this window, over its length [s].
    pub window: f64,
}
