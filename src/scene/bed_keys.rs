//! Key tables of the erodible bed on the grid fluid (see [`super::keys`]).

use super::keys::{Key, key};

pub const PART_BED: &[Key] = &[
    key(
        r#"name"#,
        r#"string"#,
        r#"–"#,
        r#"required"#,
        r#"part name (probes, file names)"#,
    ),
    key(
        r#"material"#,
        r#"string"#,
        r#"–"#,
        r#"required"#,
        r#"a `peri` material (density, young, fracture_energy; poisson absent or 0.25: 3-D bond-based PD has ν = 1/4); without fracture_energy bonds never break"#,
    ),
    key(
        r#"cells"#,
        r#"[nx, ny, nz]"#,
        r#"–"#,
        r#"required"#,
        r#"particles along x, y, z, each ≥ 1, nz > fixed_layers, at most 2e7 in all (about 900 B a particle at δ = 3 Δs)"#,
    ),
    key(
        r#"spacing"#,
        r#"float"#,
        r#"m"#,
        r#"required"#,
        r#"particle edge Δs > 0, at most the fluid's largest cell side (markers farther apart let the fluid through)"#,
    ),
    key(
        r#"origin"#,
        r#"[x, y, z]"#,
        r#"m"#,
        r#"[0, 0, 0]"#,
        r#"corner of the lowest particle cell; particle centres at origin + (i + ½, j + ½, k + ½) Δs; the bed lies inside the fluid's box"#,
    ),
    key(
        r#"horizon"#,
        r#"float"#,
        r#"spacings"#,
        r#"3.0"#,
        r#"δ/Δs in [1, 3.5] (families of at most 256 lattice offsets)"#,
    ),
    key(
        r#"fixed_layers"#,
        r#"integer"#,
        r#"–"#,
        r#"3"#,
        r#"bottom layers held at rest (the rigid wall the bed is attached to); less than nz"#,
    ),
    key(
        r#"periodic"#,
        r#"[bool, bool]"#,
        r#"–"#,
        r#"[true, true]"#,
        r#"periodic along x, y: the bed then spans the fluid's periodic length exactly (nx Δs = lx; along y the fluid must be periodic and ny Δs = ly), with at least 2⌊δ/Δs⌋ + 1 particles along that axis"#,
    ),
    key(
        r#"quadrature"#,
        r#"string"#,
        r#"–"#,
        r#""full""#,
        r#"`"full"` (every neighbour within δ with its whole volume) or `"partial_volume"` (cells straddling the horizon by their inside share; reach δ + Δs/2)"#,
    ),
];

pub const INTERACTION_IBM: &[Key] = &[
    key(
        r#"between"#,
        r#"[fluid, bed]"#,
        r#"–"#,
        r#"required"#,
        r#"the grid_fluid part (uniform z cells: stretching = 0), then the bed part; one ibm per bed"#,
    ),
    key(
        r#"iterations"#,
        r#"integer"#,
        r#"–"#,
        r#"3"#,
        r#"multi-direct forcing passes per RK3 sub-stage, 1–10"#,
    ),
    key(
        r#"kernel"#,
        r#"string"#,
        r#"–"#,
        r#""roma""#,
        r#"regularised delta of interpolation and spreading: `"roma"` (Roma, Peskin & Berger's three-point kernel)"#,
    ),
    key(
        r#"probe_length"#,
        r#"float"#,
        r#"cells"#,
        r#"2.0"#,
        r#"normal-probe length over Δx, in [0.5, 4]; the probes' tips stay below the top wall"#,
    ),
    key(
        r#"fluid_density"#,
        r#"float"#,
        r#"kg/m³"#,
        r#"1000"#,
        r#"ρ_f > 0: the grid fluid's pressure and viscosity are per unit density, the bed's tractions are ρ_f times them"#,
    ),
    key(
        r#"retraction"#,
        r#"float"#,
        r#"cells"#,
        r#"0.3"#,
        r#"markers sit this far inside the bed along the normal, over Δx, in [0, 1]: a direct-forcing wall lies about 0.3 Δx outside its markers, so 0.3 puts it at the surface particles, where the probes start (Breugem 2012)"#,
    ),
    key(
        r#"hold_interior"#,
        r#"bool"#,
        r#"–"#,
        r#"true"#,
        r#"hold the grid points inside the cells of the bed's interior and fixed particles (below the markers, not eroded) at their velocity in every forcing pass, so no flow passes through the bed; false forces the surface only"#,
    ),
    key(
        r#"bed_damping"#,
        r#"float"#,
        r#"1/s"#,
        r#"0"#,
        r#"mass-proportional damping ζ of the bed's free particles, a = (f + τ/Δs)/ρ_s − ζ v, in [0, 1e3]: it leaves the bed's static answer unchanged and damps the growing oscillation of the explicit traction coupling of a light, soft bed (docs/ibm.md, Coupling stability)"#,
    ),
    key(
        r#"bed_load"#,
        r#"string"#,
        r#"–"#,
        r#""forcing""#,
        r#""forcing": the bed takes the momentum the forcing of its markers and held points gave the fluid, less the change of the fluid's momentum inside it (Uhlmann 2005, Breugem 2012), stable undamped for a light, soft bed; "probe": the normal probes' tractions, explicit, which amplify such a bed's motion (docs/ibm.md, Coupling stability); the wall-stress statistics are the probes' either way"#,
    ),
    key(
        r#"bed_integrator"#,
        r#"string"#,
        r#"–"#,
        r#""rk3""#,
        r#""rk3": the bed in the fluid's RK3 sub-stages, a bond-force pass in each (the study's scheme); "verlet": velocity Verlet over the fluid's step, one bond-force pass per step, the fluid's load and the bed's drift in each sub-stage, stable to ω_max Δt = 2 (docs/ibm.md, The coupled step's cost)"#,
    ),
    key(
        r#"bed_interval"#,
        r#"integer"#,
        r#"steps"#,
        r#"1"#,
        r#"with bed_integrator = "verlet": one bond-force pass per k fluid steps (multi-rate velocity Verlet: the kicks ½KΔ a at a cycle's start and end, K the cycle's time, the fluid's load and the drift in every sub-stage), 1 to 64; k fluid steps at the bulk velocity's step must fit in 0.9 × the bed's bound 2/ω_max, and the bed holds every step below 0.9 × 2/(k ω_max) (docs/ibm.md, The bed once per k steps)"#,
    ),
];

pub const PROBE_EROSION: &[Key] = &[
    key(
        r#"name"#,
        r#"string"#,
        r#"–"#,
        r#"required"#,
        r#"column prefix in probes.csv"#,
    ),
    key(
        r#"part"#,
        r#"string"#,
        r#"–"#,
        r#"required"#,
        r#"a bed part: name.bed_volume V(t) [m³], name.eroded (count), name.eroded_volume [m³], name.eroded_fraction E(t) = (V(0) − V(t))/V(0), name.erosion_rate e(t) [1/s], name.broken_fraction, name.markers, name.shear_mean, name.shear_max, name.normal_mean [Pa], name.slip_max [m/s], name.force_x, name.force_y, name.force_z [N], name.kinetic [J]"#,
    ),
    key(
        r#"window"#,
        r#"float"#,
        r#"s"#,
        r#"required"#,
        r#"e(t) = (E(t) − E(t − window))/window (from t = 0 while t < window: E(t)/t); > 0"#,
    ),
];
