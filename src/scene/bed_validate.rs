//! Checks of the erodible-bed tables, located at the key at fault.

use super::bed_schema::*;
use super::keypath::KeyPath;
use super::load::{SceneError, Source};
use super::schema::{GridFluidPart, Interaction, Material, Part, Scene};
use super::validate::{length, positive, vector};
use crate::peri::bed::{Bed, BedSpec};

/// Most particles of a bed (about 900 B a particle at δ = 3 Δs: 18 GB).
pub const BED_PARTICLES_MAX: usize = 20_000_000;
/// Largest horizon over spacing: a family's stencil entry is one byte (256 offsets).
pub const BED_HORIZON_MAX: f64 = 3.5;
/// Most forcing passes per sub-stage.
pub const IBM_ITERATIONS_MAX: usize = 10;
/// Most fluid steps per force pass of a Verlet bed.
pub const BED_INTERVAL_MAX: usize = 64;
/// The fastest |u|/Δx + |v|/Δy + |w|/Δz of a channel over U/Δx, U its bulk velocity (the
/// coarse erosion case's measured step, 0.064–0.068 s at cfl 0.95 and Δ = H/24 to t = 4,
/// puts it at 2.1; the laminar start's peak is 1.5): the fluid's step the check of
/// `bed_interval` assumes.
const FASTEST_OVER_BULK: f64 = 2.0;

fn root() -> KeyPath {
    KeyPath::default()
}

/// The ibm interaction that names bed `name` second, with its index.
fn coupling_of<'a>(s: &'a Scene, name: &str) -> Option<(usize, &'a IbmSpec)> {
    s.interactions
        .iter()
        .enumerate()
        .find_map(|(i, it)| match it {
            Interaction::Ibm(c) if c.between.get(1).is_some_and(|b| b == name) => Some((i, c)),
            _ => None,
        })
}

fn fluid_named<'a>(s: &'a Scene, name: &str) -> Option<&'a GridFluidPart> {
    match s.part(name) {
        Some(Part::GridFluid(g)) => Some(g),
        _ => None,
    }
}

/// The lattice spec of a validated bed entry.
pub fn spec(b: &BedPart, material: crate::peri::Pmb) -> BedSpec {
    let o = b.origin.clone().unwrap_or_else(|| vec![0.0; 3]);
    BedSpec {
        cells: [b.cells[0], b.cells[1], b.cells[2]],
        spacing: b.spacing,
        origin: [o[0], o[1], o[2]],
        horizon_ratio: b.horizon,
        fixed_layers: b.fixed_layers,
        material,
        periodic: [b.periodic[0], b.periodic[1]],
        quadrature: match b.quadrature {
            BedQuadrature::Full => crate::peri::Quadrature::Full,
            BedQuadrature::PartialVolume => crate::peri::Quadrature::PartialVolume,
        },
    }
}

pub fn bed_part(src: &Source, s: &Scene, p: &KeyPath, b: &BedPart) -> Result<(), SceneError> {
    if s.run.dimension != 3 {
        return Err(src.error(
            &root().key("run").key("dimension"),
            "a bed is 3-D",
            "set run.dimension = 3",
        ));
    }
    let material = match s.material(&b.material) {
        Some(Material::Peri(m)) => m,
        Some(_) => {
            return Err(src.error(
                &p.key("material"),
                format!("material `{}` is not a peridynamic solid", b.material),
                "name a [[material]] with kind = \"peri\"",
            ));
        }
        None => {
            return Err(src.error(
                &p.key("material"),
                format!("no material named `{}`", b.material),
                "add a [[material]] with kind = \"peri\" and this name",
            ));
        }
    };
    if let Some(nu) = material.poisson
        && (nu - 0.25).abs() > 1e-3
    {
        let i = s
            .materials
            .iter()
            .position(|o| o.name() == b.material)
            .unwrap_or(0);
        return Err(src.error(
            &root().key("material").index(i).key("poisson"),
            format!(
                "poisson = {nu}, but bed `{}` uses this material and a 3-D bond-based bed has ν = 1/4",
                b.name
            ),
            "write poisson = 0.25, or remove it",
        ));
    }
    if b.cells.len() != 3 {
        return Err(src.error(
            &p.key("cells"),
            format!("{} numbers; cells are [nx, ny, nz]", b.cells.len()),
            "write cells = [32, 16, 8]",
        ));
    }
    for (k, &n) in b.cells.iter().enumerate() {
        if n == 0 {
            return Err(src.error(
                &p.key("cells").index(k),
                "0 particles",
                "give at least 1 particle along each axis",
            ));
        }
    }
    let total = b.cells.iter().try_fold(1usize, |a, &n| a.checked_mul(n));
    if total.is_none_or(|t| t > BED_PARTICLES_MAX) {
        return Err(src.error(
            &p.key("cells"),
            format!(
                "{:.3e} particles (at most {BED_PARTICLES_MAX:e})",
                b.cells.iter().map(|&n| n as f64).product::<f64>()
            ),
            "use fewer particles",
        ));
    }
    if b.fixed_layers >= b.cells[2] {
        return Err(src.error(
            &p.key("fixed_layers"),
            format!(
                "{} fixed layers leave none of the {} free",
                b.fixed_layers, b.cells[2]
            ),
            format!("use fixed_layers < {}", b.cells[2]),
        ));
    }
    length(src, &p.key("spacing"), b.spacing, "the particle edge in m")?;
    let origin = b.origin.clone().unwrap_or_else(|| vec![0.0; 3]);
    if b.origin.is_some() {
        vector(src, &p.key("origin"), &origin, 3)?;
    }
    if !(b.horizon.is_finite() && (1.0..=BED_HORIZON_MAX).contains(&b.horizon)) {
        return Err(src.error(
            &p.key("horizon"),
            format!("horizon = {} spacings", b.horizon),
            format!("use δ/Δs in [1, {BED_HORIZON_MAX}] (3 is the usual choice)"),
        ));
    }
    if b.periodic.len() != 2 {
        return Err(src.error(
            &p.key("periodic"),
            format!("{} flags; periodic is [x, y]", b.periodic.len()),
            "write periodic = [true, true]",
        ));
    }
    let pmb = crate::peri::Pmb::solid_3d_from_youngs(1.0, 1.0, b.horizon * b.spacing, 1.0);
    let sp = spec(b, pmb);
    let reach = Bed::stencil(&sp)
        .iter()
        .map(|o| o.cells[0])
        .max()
        .unwrap_or(0) as usize;
    for k in 0..2 {
        if b.periodic[k] && b.cells[k] < 2 * reach + 1 {
            return Err(src.error(
                &p.key("cells").index(k),
                format!(
                    "{} particles along a periodic axis; the family reaches {reach} particles each way",
                    b.cells[k]
                ),
                format!(
                    "use at least {} particles, or periodic[{k}] = false",
                    2 * reach + 1
                ),
            ));
        }
    }
    let Some((i, c)) = coupling_of(s, &b.name) else {
        return Err(src.error(
            p,
            format!("bed `{}` is in no fluid", b.name),
            format!(
                "add [[interaction]] kind = \"ibm\" with between = [\"<grid fluid>\", \"{}\"]",
                b.name
            ),
        ));
    };
    let Some(g) = fluid_named(s, &c.between[0]) else {
        // Reported at the interaction.
        return Ok(());
    };
    let cp = root().key("interaction").index(i);
    let ds = b.spacing;
    let h = [
        g.size[0] / g.cells[0] as f64,
        g.size[1] / g.cells[1] as f64,
        g.size[2] / g.cells[2] as f64,
    ];
    let widest = h.iter().copied().fold(0.0, f64::max);
    if ds > widest * (1.0 + 1e-9) {
        return Err(src.error(
            &p.key("spacing"),
            format!(
                "Δs = {ds:e} m is wider than the fluid's cells ({widest:e} m): markers that far apart let the fluid through"
            ),
            format!("use spacing ≤ {widest:e} m (the seed: the grid spacing)"),
        ));
    }
    for k in 0..3 {
        let lo = origin[k];
        let hi = origin[k] + b.cells[k] as f64 * ds;
        let size = g.size[k];
        let periodic = k < 2 && b.periodic[k];
        if periodic {
            if k == 1 && g.y_walls.is_some() {
                return Err(src.error(
                    &p.key("periodic").index(1),
                    format!("fluid `{}` has walls along y", g.name),
                    "write periodic = [true, false], or make the fluid periodic along y",
                ));
            }
            let span = b.cells[k] as f64 * ds;
            if (span - size).abs() > 1e-9 * size {
                return Err(src.error(
                    &p.key("cells").index(k),
                    format!(
                        "{} × Δs = {span} m, but a periodic bed spans the fluid's {size} m",
                        b.cells[k]
                    ),
                    format!(
                        "use cells[{k}] = {:.0} at this spacing, or periodic[{k}] = false",
                        (size / ds).round()
                    ),
                ));
            }
        } else if lo < -1e-9 * size || hi > size * (1.0 + 1e-9) {
            return Err(src.error(
                &p.key("origin"),
                format!(
                    "the bed spans [{lo}, {hi}] m along {}, outside the fluid's [0, {size}] m",
                    ["x", "y", "z"][k]
                ),
                "move the bed inside the fluid's box",
            ));
        }
    }
    let top = origin[2] + b.cells[2] as f64 * ds + c.probe_length * h[0];
    if top >= g.size[2] {
        return Err(src.error(
            &cp.key("probe_length"),
            format!(
                "probes from the bed's top ({} m) reach {top} m, at or above the fluid's top wall",
                origin[2] + b.cells[2] as f64 * ds
            ),
            "lower the bed or shorten the probes",
        ));
    }
    Ok(())
}

pub fn coupling(src: &Source, s: &Scene, p: &KeyPath, c: &IbmSpec) -> Result<(), SceneError> {
    if c.between.len() != 2 {
        return Err(src.error(
            &p.key("between"),
            format!("{} names; ibm pairs two parts", c.between.len()),
            "write between = [\"<grid fluid>\", \"<bed>\"]",
        ));
    }
    let Some(g) = fluid_named(s, &c.between[0]) else {
        return Err(src.error(
            &p.key("between").index(0),
            format!("no grid_fluid part named `{}`", c.between[0]),
            "name the grid fluid first",
        ));
    };
    if !matches!(s.part(&c.between[1]), Some(Part::Bed(_))) {
        return Err(src.error(
            &p.key("between").index(1),
            format!("no bed part named `{}`", c.between[1]),
            "name a part with kind = \"bed\" second",
        ));
    }
    let first = s
        .interactions
        .iter()
        .position(|it| matches!(it, Interaction::Ibm(o) if o.between.get(1) == c.between.get(1)));
    if first.is_some_and(|f| *p != root().key("interaction").index(f)) {
        return Err(src.error(
            &p.key("between").index(1),
            format!("a second ibm for bed `{}`", c.between[1]),
            "couple each bed to one fluid, or remove this one",
        ));
    }
    if g.stretching != 0.0 {
        return Err(src.error(
            &p.key("between").index(0),
            format!(
                "fluid `{}` has stretching = {}: the immersed boundary's delta needs uniform z cells",
                g.name, g.stretching
            ),
            "set the fluid's stretching = 0",
        ));
    }
    if !(1..=IBM_ITERATIONS_MAX).contains(&c.iterations) {
        return Err(src.error(
            &p.key("iterations"),
            format!("{} forcing passes", c.iterations),
            format!("use 1 to {IBM_ITERATIONS_MAX} (the seed: 3)"),
        ));
    }
    if !(c.probe_length.is_finite() && (0.5..=4.0).contains(&c.probe_length)) {
        return Err(src.error(
            &p.key("probe_length"),
            format!("probe_length = {} cells", c.probe_length),
            "use 0.5 to 4 grid spacings (the seed: 2)",
        ));
    }
    if !(c.retraction.is_finite() && (0.0..=1.0).contains(&c.retraction)) {
        return Err(src.error(
            &p.key("retraction"),
            format!("retraction = {} cells", c.retraction),
            "use 0 to 1 grid spacings (Breugem: 0.3)",
        ));
    }
    if !(c.bed_damping.is_finite() && (0.0..=1e3).contains(&c.bed_damping)) {
        return Err(src.error(
            &p.key("bed_damping"),
            format!("bed_damping = {} 1/s", c.bed_damping),
            "use 0 to 1e3 per second (0: an undamped bed)",
        ));
    }
    positive(
        src,
        &p.key("fluid_density"),
        c.fluid_density,
        "the fluid's density in kg/m³, e.g. fluid_density = 1000.0",
    )?;
    bed_interval(src, s, p, c, g)
}

/// `bed_interval`: 1 to [`BED_INTERVAL_MAX`], more than 1 only for the Verlet bed, and k
/// of the fluid's steps at its bulk velocity within 0.9 × the bed's Verlet bound (with fewer
/// steps than that the bed would hold the fluid's step below its own, and the run would be
/// slower than with a smaller k). The bed's bound holds in the run whatever the flow does: it
/// keeps the step below 0.9 × 2/(k ω_max).
fn bed_interval(
    src: &Source,
    s: &Scene,
    p: &KeyPath,
    c: &IbmSpec,
    g: &GridFluidPart,
) -> Result<(), SceneError> {
    use crate::grid::bed_coupling::BedIntegrator;
    let k = c.bed_interval;
    let key = p.key("bed_interval");
    if !(1..=BED_INTERVAL_MAX).contains(&k) {
        return Err(src.error(
            &key,
            format!("bed_interval = {k} steps"),
            format!("use 1 to {BED_INTERVAL_MAX} fluid steps per force pass of the bed"),
        ));
    }
    if k == 1 {
        return Ok(());
    }
    if c.bed_integrator != BedIntegrator::Verlet {
        return Err(src.error(
            &key,
            format!("bed_interval = {k}, but the RK3 bed takes a force pass in every sub-stage"),
            "set bed_integrator = \"verlet\", or bed_interval = 1",
        ));
    }
    let (Some(Part::Bed(b)), Some(nu)) = (s.part(&c.between[1]), grid_viscosity(g)) else {
        return Ok(());
    };
    let Some(Material::Peri(m)) = s.material(&b.material) else {
        return Ok(());
    };
    let horizon = b.horizon * b.spacing;
    let pmb = crate::peri::Pmb::solid_3d_from_youngs(m.young, 1.0, horizon, m.density);
    let bound =
        crate::grid::bed_part::SAFETY * Bed::verlet_stable_dt_of(&spec(b, pmb), c.bed_damping);
    let (step, speed) = fluid_step_at_bulk(g, nu);
    if k as f64 * step > bound {
        let most = ((bound / step).floor() as usize).max(1);
        return Err(src.error(
            &key,
            format!(
                "bed_interval = {k}: {k} fluid steps of {step:.3e} s (cfl {} at {FASTEST_OVER_BULK} × \
                 the bulk velocity {speed} m/s) make {:.3e} s, above 0.9 × the bed's Verlet bound \
                 2/ω_max ({bound:.3e} s): the bed would hold the fluid's step below its own",
                g.cfl,
                k as f64 * step
            ),
            format!("use bed_interval ≤ {most}"),
        ));
    }
    Ok(())
}

/// ν of a grid fluid entry (None where it is invalid: reported at the part).
fn grid_viscosity(g: &GridFluidPart) -> Option<f64> {
    match (g.viscosity, &g.reynolds) {
        (Some(nu), _) => Some(nu),
        (None, Some(r)) => Some(r.velocity * r.length / r.value),
        (None, None) => None,
    }
}

/// The fluid's step by the CaNS rule ([`crate::grid::Fluid::stable_dt`]) where its fastest
/// |u|/Δx + |v|/Δy + |w|/Δz is [`FASTEST_OVER_BULK`] U/Δx, U the largest of the flow rate,
/// the Reynolds velocity and the walls' speeds (the viscous bound alone at U = 0); and U.
fn fluid_step_at_bulk(g: &GridFluidPart, nu: f64) -> (f64, f64) {
    let walls = g.z_walls.iter().chain(g.y_walls.iter().flatten());
    let wall_speed = walls
        .filter_map(|w| w.velocity.as_ref())
        .map(|v| v.iter().map(|c| c * c).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let speed = [
        g.flow_rate.unwrap_or(0.0).abs(),
        g.reynolds.as_ref().map_or(0.0, |r| r.velocity.abs()),
        wall_speed,
    ]
    .into_iter()
    .fold(0.0, f64::max);
    let h: Vec<f64> = (0..3).map(|k| g.size[k] / g.cells[k] as f64).collect();
    let smallest = h.iter().copied().fold(f64::INFINITY, f64::min);
    let rate = FASTEST_OVER_BULK * speed / h[0];
    let adv = if rate > 0.0 {
        3f64.sqrt() / rate
    } else {
        f64::INFINITY
    };
    let diff = 1.65 / 12.0 * smallest * smallest / nu;
    (g.cfl * adv.min(diff), speed)
}

pub fn probe(src: &Source, s: &Scene, p: &KeyPath, e: &ErosionProbe) -> Result<(), SceneError> {
    if !matches!(s.part(&e.part), Some(Part::Bed(_))) {
        return Err(src.error(
            &p.key("part"),
            format!("no bed part named `{}`", e.part),
            "name a part with kind = \"bed\"",
        ));
    }
    positive(
        src,
        &p.key("window"),
        e.window,
        "the erosion rate's window in s, e.g. a tenth of the run",
    )
}
