//! Commented starter scenes, one per kind of study: what `rupture template KIND` prints.
//! Each is checked by the test suite (`rupture check` accepts it and runs it a few steps), so a
//! change of the schema that breaks one fails there. A new part kind adds one entry to
//! [`TEMPLATES`].

/// (kind, one-line description, scene text).
pub const TEMPLATES: &[(&str, &str, &str)] = &[
    (
        "sph",
        "a 2-D water column collapsing in a tank (SPH, walls, gravity, a front probe)",
        SPH,
    ),
    (
        "shell",
        "a clamped steel plate under a sudden pressure (shell, no fluid)",
        SHELL,
    ),
    (
        "peri",
        "a clamped peridynamic membrane under pressure, bonds that break",
        PERI,
    ),
    (
        "fsi",
        "water in a box on a clamped plate (SPH, shell, contact, gravity)",
        FSI,
    ),
];

/// The template of `kind`, or an error naming the kinds there are.
pub fn template(kind: &str) -> Result<&'static str, String> {
    TEMPLATES
        .iter()
        .find(|(k, _, _)| *k == kind)
        .map(|(_, _, text)| *text)
        .ok_or_else(|| {
            let kinds: Vec<&str> = TEMPLATES.iter().map(|(k, _, _)| *k).collect();
            format!("no template `{kind}`; there are: {}", kinds.join(", "))
        })
}

const SPH: &str = r#"# A 2-D dam break: a water column 0.5 m wide and 1 m high collapses into a tank 2 m long.
# Run it:   rupture run dam_break.toml        (frames in out/dam_break/, open frames.pvd)
# All keys: rupture keys        Units: SI (m, s, kg, Pa).

[run]
dimension = 2
end_time = 1.0              # s, simulated time
output_interval = 0.05      # s between ParaView frames
# cfl = 0.25                # Courant number of the step (0.2–0.3)
# probe_interval = 0.005    # s between rows of probes.csv and globals.csv

[sph]
spacing = 0.02              # m, particle spacing dx: halve it for 4x the particles in 2-D
kernel = "wendland_c2"      # or "cubic_spline"
smoothing_ratio = 1.5       # h / dx
alpha = 0.02                # artificial viscosity
density_diffusion = 0.1     # δ-SPH term: smoother pressure

[[material]]
name = "water"
kind = "liquid"
density = 1000.0            # kg/m³
sound_speed = 40.0          # m/s: ≥ 10 × the fastest flow (√(2 g H) ≈ 4.4 m/s here)

[[part]]
name = "column"
kind = "sph"
material = "water"
region.box = { min = [0.0, 0.0], max = [0.5, 1.0] }
hydrostatic = true          # start at the hydrostatic pressure

[[part]]
name = "tank"
kind = "walls"
tank = { min = [0.0, 0.0], max = [2.0, 1.5] }   # the inner box; walls are built outside it
open = ["+y"]

[[interaction]]
kind = "gravity"
acceleration = [0.0, -9.81]

[[probe]]
name = "front"
kind = "front"              # the liquid's largest x, in probes.csv
axis = "x"
"#;

const SHELL: &str = r#"# A clamped 50 × 50 mm steel plate, 1 mm thick, under a sudden uniform pressure of 1 MPa.
# Run it:   rupture run plate.toml
# All keys: rupture keys part shell        Units: SI (m, s, kg, Pa).

[run]
dimension = 3
end_time = 2.0e-4           # s
output_interval = 2.0e-5    # s between ParaView frames

[[material]]
name = "steel"
kind = "von_mises"
preset = "xc38"             # XC38 steel: E 200 GPa, Swift hardening, Lemaitre damage
# damage = { law = "none" } # plasticity without damage

[[part]]
name = "plate"
kind = "shell"
material = "steel"
thickness = 1.0e-3          # m
mesh.rectangle = { origin = [0.0, 0.0, 0.0], size = [0.05, 0.05], cells = [20, 20] }
boundary = "clamped"        # or "simply_supported", "free" (then add [[part.support]])
pressure = { value = 1.0e6, history = "step" }   # Pa, along +z
element = "quad4"           # 2×2 points × 5 layers; "bt" is the one-point quad
erosion = "all_points"      # remove an element once all its points failed

[[probe]]
name = "centre"
kind = "node_displacement"  # columns centre.x, centre.y, centre.z [m]
part = "plate"
position = [0.025, 0.025, 0.0]

[[probe]]
name = "energy"
kind = "shell_energy"
part = "plate"
"#;

const PERI: &str = r#"# A clamped peridynamic steel membrane (radius 25 mm, 1 mm) under a sudden 50 MPa pressure.
# Run it:   rupture run membrane.toml
# All keys: rupture keys part peri        Units: SI (m, s, kg, Pa).

[run]
dimension = 3
end_time = 2.0e-5           # s
output_interval = 2.0e-6    # s

[[material]]
name = "steel"
kind = "peri"
density = 7860.0            # kg/m³
young = 200.0e9             # Pa (bond-based: ν = 1/3 for a membrane)
fracture_energy = 1.0e4     # J/m²; leave it out and bonds never break

[[part]]
name = "membrane"
kind = "peri"
material = "steel"
thickness = 1.0e-3          # m
lattice.disc = { centre = [0.0, 0.0, 0.0], radius = 0.025, spacing = 1.0e-3 }
horizon = 3.0               # δ / dx
boundary = "clamped"
pressure = { value = 5.0e7, history = "step" }   # Pa, along +z

[[probe]]
name = "centre"
kind = "node_displacement"
part = "membrane"
position = [0.0, 0.0, 0.0]

[[probe]]
name = "rupture"
kind = "rupture"            # failed area, first failure time and where it started
part = "membrane"
"#;

const FSI: &str = r#"# Water in a 10 cm box resting on a clamped rubber plate: the plate sags under the weight.
# Run it:   rupture run water_on_plate.toml
# All keys: rupture keys        Units: SI (m, s, kg, Pa).

[run]
dimension = 3
end_time = 0.05             # s
output_interval = 0.005     # s
domain = { min = [-0.05, -0.05, -0.1], max = [0.15, 0.15, 0.2] }   # m, where particles may go

[sph]
spacing = 0.01              # m
kernel = "wendland_c2"
alpha = 0.1
density_diffusion = 0.1

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 14.0          # m/s, ≥ 10 × √(g H)

[[material]]
name = "rubber"
kind = "elastic"
density = 1000.0
young = 1.0e6               # Pa
poisson = 0.3

[[part]]
name = "water"
kind = "sph"
material = "water"
hydrostatic = true
region.box = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.05] }

[[part]]
name = "sides"
kind = "walls"
tank = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.1] }
open = ["-z", "+z"]         # the plate closes the bottom

[[part]]
name = "plate"
kind = "shell"
material = "rubber"
thickness = 0.01
mesh.rectangle = { origin = [0.0, 0.0, -0.005], size = [0.1, 0.1], cells = [10, 10] }
boundary = "clamped"
damping = 100.0             # 1/s, to settle to the static sag

[[interaction]]
kind = "gravity"
acceleration = [0.0, 0.0, -9.81]

[[interaction]]
kind = "contact"
method = "lagrange"         # exact non-penetration; or "penalty"
between = ["water", "plate"]

[[probe]]
name = "centre"
kind = "node_displacement"
part = "plate"
position = [0.05, 0.05, -0.005]
"#;
