//! Accuracy against cost: a scene run at several resolutions, its error against the scene's
//! `[[reference]]` data and the wall time of each run.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};

use crate::output::{CsvSeries, PlotSpec, Series, SeriesStyle, plot_png};
use crate::scene::{self, schema::Reference};

/// What the levels of a study refine, which names the spacing and the count of its output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refined {
    /// The SPH particle spacing (with any shell mesh alongside).
    Particles,
    /// The shell meshes' element size.
    Elements,
    /// A grid fluid's cells; the spacing is the largest cell side.
    Cells,
}

impl Refined {
    /// Axis label of the spacing.
    pub fn spacing_label(self) -> &'static str {
        match self {
            Refined::Particles => "particle spacing dx [m]",
            Refined::Elements => "element size h [m]",
            Refined::Cells => "grid spacing Δ (largest cell side) [m]",
        }
    }

    /// Short column header of the spacing in the text table.
    fn spacing_header(self) -> &'static str {
        match self {
            Refined::Particles => "dx [m]",
            Refined::Elements => "h [m]",
            Refined::Cells => "Δ [m]",
        }
    }

    /// Name of the count: the CSV column and the table header.
    pub fn count_name(self) -> &'static str {
        match self {
            Refined::Particles => "particles",
            Refined::Elements => "elements",
            Refined::Cells => "cells",
        }
    }
}

/// One resolution of a study.
#[derive(Debug, Clone)]
pub struct Level {
    pub refined: Refined,
    pub spacing: f64,
    /// Particles, elements or cells of the level (see `refined`).
    pub particles: usize,
    pub error: f64,
    pub wall_seconds: f64,
    pub steps: u64,
}

/// Mean relative deviation |sim − ref| / |ref| over the reference points inside the window,
/// the simulated column interpolated linearly in time. None if no point is covered.
pub fn reference_error(series: &CsvSeries, reference: &Reference) -> Option<f64> {
    let t = series.column("time")?;
    let y = series.column(&reference.column)?;
    let (lo, hi) = match reference.window.as_deref() {
        Some([a, b]) => (*a, *b),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let mut sum = 0.0;
    let mut n = 0;
    for (&tr, &yr) in reference.time.iter().zip(&reference.value) {
        if tr < lo || tr > hi {
            continue;
        }
        // Reference points past the end of the run do not count.
        let Some(ys) = interpolate(&t, &y, tr) else {
            continue;
        };
        sum += ((ys - yr) / yr).abs();
        n += 1;
    }
    (n > 0).then(|| sum / n as f64)
}

/// Linear interpolation of (t, y) at `at`; None outside the sampled range.
pub fn interpolate(t: &[f64], y: &[f64], at: f64) -> Option<f64> {
    let k = t.partition_point(|&x| x < at);
    if k == 0 {
        return (t.first() == Some(&at)).then(|| y[0]);
    }
    if k >= t.len() {
        return None;
    }
    let (t0, t1) = (t[k - 1], t[k]);
    let w = if t1 > t0 { (at - t0) / (t1 - t0) } else { 0.0 };
    Some(y[k - 1] + w * (y[k] - y[k - 1]))
}

/// Runs the scene at its spacing and `levels − 1` coarser ones (each `ratio` times the
/// previous), coarsest first, and writes convergence.csv and convergence.png into `out`.
pub fn study(
    path: &Path,
    overrides: &[String],
    levels: usize,
    ratio: f64,
    out: &Path,
    verbose: bool,
) -> Result<Vec<Level>> {
    if levels == 0 || ratio <= 1.0 {
        bail!("--levels must be at least 1 and --ratio above 1");
    }
    let base = scene::load(path, overrides)?;
    // What a level refines: the SPH spacing and every generated shell mesh (rectangle, or
    // disc with its core quads' size radius/n), together.
    let sph_spacing = base.sph.as_ref().map(|s| s.spacing);
    let shells: Vec<(usize, &str, [usize; 2], f64)> = base
        .parts
        .iter()
        .enumerate()
        .filter_map(|(i, p)| match p {
            scene::schema::Part::Shell(sh) => {
                let rect = sh.mesh.rectangle.as_ref().map(|r| {
                    let c = [r.cells[0], r.cells[1]];
                    (i, "rectangle", c, r.size[0] / c[0] as f64)
                });
                let disc = sh.mesh.circle.as_ref().map(|d| {
                    let c = [d.cells[0], d.cells[1]];
                    (i, "circle", c, d.radius / c[0] as f64)
                });
                rect.or(disc)
            }
            _ => None,
        })
        .collect();
    // A grid fluid is refined along every axis with more than one cell.
    let grids: Vec<(usize, Vec<usize>, f64)> = base
        .parts
        .iter()
        .enumerate()
        .filter_map(|(i, p)| match p {
            scene::schema::Part::GridFluid(g) => {
                let longest = (0..3)
                    .filter(|&k| g.cells[k] > 1)
                    .map(|k| g.size[k] / g.cells[k] as f64)
                    .fold(0.0, f64::max);
                Some((i, g.cells.clone(), longest))
            }
            _ => None,
        })
        .collect();
    if sph_spacing.is_none() && shells.is_empty() && grids.is_empty() {
        bail!(
            "{}: the scene has neither [sph] nor a shell mesh nor a grid fluid to refine",
            path.display()
        );
    }
    if base.references.is_empty() {
        bail!(
            "{}: the scene has no [[reference]] data to measure the error against; add one",
            path.display()
        );
    }
    let refined = if sph_spacing.is_some() {
        Refined::Particles
    } else if !shells.is_empty() {
        Refined::Elements
    } else {
        Refined::Cells
    };
    let mut table = Vec::new();
    for k in (0..levels).rev() {
        let coarsen = ratio.powi(k as i32);
        let mut set = overrides.to_vec();
        if let Some(dx) = sph_spacing {
            set.push(format!("sph.spacing={:e}", dx * coarsen));
        }
        for (i, kind, cells, _) in &shells {
            let c = cells.map(|n| ((n as f64 / coarsen).round() as usize).max(1));
            set.push(format!("part[{i}].mesh.{kind}.cells=[{}, {}]", c[0], c[1]));
        }
        for (i, cells, _) in &grids {
            let c: Vec<usize> = cells
                .iter()
                .map(|&n| {
                    if n > 1 {
                        ((n as f64 / coarsen).round() as usize).max(2)
                    } else {
                        1
                    }
                })
                .collect();
            set.push(format!("part[{i}].cells=[{}, {}, {}]", c[0], c[1], c[2]));
        }
        set.push("output.vtk=false".into());
        // The level's size: the particle spacing, else the element size of the first shell,
        // else the largest cell of the first grid.
        let spacing = if let Some(dx) = sph_spacing {
            dx * coarsen
        } else if let Some((_, _, cells, h)) = shells.first() {
            h * cells[0] as f64 / ((cells[0] as f64 / coarsen).round().max(1.0))
        } else {
            grids[0].2 * coarsen
        };
        let scene = scene::load(path, &set)?;
        let dir = out.join(format!("dx_{spacing:.4e}"));
        let mut sim = scene::build(&scene, dir);
        let particles = sim.item_count();
        if verbose {
            eprintln!(
                "level {} = {spacing:.4e} m: {particles} {}",
                refined.spacing_header().trim_end_matches(" [m]"),
                refined.count_name()
            );
        }
        let started = Instant::now();
        let summary = sim
            .run()
            .with_context(|| format!("run at dx = {spacing:e}"))?;
        let wall_seconds = started.elapsed().as_secs_f64();
        let series = sim
            .probe_series
            .as_ref()
            .context("the scene has no probes")?;
        let errors: Vec<f64> = scene
            .references
            .iter()
            .filter_map(|r| reference_error(series, r))
            .collect();
        if errors.is_empty() {
            bail!("no reference point is covered by the probes (check [[reference]] column names)");
        }
        let error = errors.iter().sum::<f64>() / errors.len() as f64;
        table.push(Level {
            refined,
            spacing,
            particles,
            error,
            wall_seconds,
            steps: summary.steps,
        });
    }
    let mut csv = CsvSeries::with_units([
        ("spacing", "m", false),
        (refined.count_name(), "", true),
        ("error", "1", false),
        ("wall_seconds", "s", false),
        ("steps", "", true),
    ]);
    for l in &table {
        csv.push(vec![
            l.spacing,
            l.particles as f64,
            l.error,
            l.wall_seconds,
            l.steps as f64,
        ])
        .expect("five columns");
    }
    std::fs::create_dir_all(out)?;
    csv.write(&out.join("convergence.csv"))?;
    let title = format!(
        "{}: error against reference",
        path.file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy())
    );
    plot_png(
        &out.join("convergence.png"),
        &PlotSpec {
            title: title.clone(),
            x_label: refined.spacing_label().into(),
            y_label: "mean relative error [1]".into(),
            log_x: true,
            log_y: true,
            series: vec![Series {
                label: "error".into(),
                points: table.iter().map(|l| (l.spacing, l.error)).collect(),
                style: SeriesStyle::LineMarkers,
            }],
        },
        900,
        600,
    )?;
    plot_png(
        &out.join("convergence_cost.png"),
        &PlotSpec {
            title: format!("{title}: cost"),
            x_label: "wall time [s]".into(),
            y_label: "mean relative error [1]".into(),
            log_x: true,
            log_y: true,
            series: vec![Series {
                label: "error".into(),
                points: table.iter().map(|l| (l.wall_seconds, l.error)).collect(),
                style: SeriesStyle::LineMarkers,
            }],
        },
        900,
        600,
    )?;
    Ok(table)
}

/// The study as an aligned text table, with the observed order between levels.
pub fn format_table(table: &[Level]) -> String {
    let refined = table.first().map_or(Refined::Particles, |l| l.refined);
    let mut s = format!(
        "{:>12} {:>10} {:>12} {:>8} {:>10} {:>8}\n",
        refined.spacing_header(),
        refined.count_name(),
        "error",
        "order",
        "wall [s]",
        "steps"
    );
    for (i, l) in table.iter().enumerate() {
        let order = if i > 0 {
            let p = &table[i - 1];
            format!(
                "{:.2}",
                (p.error / l.error).ln() / (p.spacing / l.spacing).ln()
            )
        } else {
            "-".into()
        };
        s += &format!(
            "{:>12.4e} {:>10} {:>12.4e} {:>8} {:>10.2} {:>8}\n",
            l.spacing, l.particles, l.error, order, l.wall_seconds, l.steps
        );
    }
    if table.len() > 1 {
        s += "order: log(error ratio) / log(dx ratio) against the scene's [[reference]] data; \
              against an experiment (not a converged solution) the error does not vanish as dx \
              falls, so this measures the approach to the data, not the scheme's order\n";
    }
    s
}

/// A built-in resolution study (`rupture convergence --case NAME`), no scene file needed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Case {
    /// Hencky's clamped membrane under pressure (peridynamics), a/dx = 10, 20, 30, ...
    Hencky,
}

/// The Hencky levels: a/dx = 10 k for k = 1..=levels, δ = 3 dx.
pub fn hencky_levels(levels: usize) -> Vec<crate::peri::HenckySpec> {
    (1..=levels)
        .map(|k| crate::peri::HenckySpec::new(10 * k))
        .collect()
}

/// Runs the Hencky membrane study coarse to fine and writes convergence.csv (spacing, horizon,
/// particles, error, wall_seconds), convergence.png (error vs dx) and convergence_cost.png
/// (error vs wall time) into `out`.
pub fn hencky_study(
    levels: usize,
    out: &Path,
    verbose: bool,
) -> Result<Vec<crate::peri::ConvergenceRow>> {
    if levels == 0 {
        bail!("--levels must be at least 1");
    }
    let mut rows = Vec::with_capacity(levels);
    for spec in hencky_levels(levels) {
        if verbose {
            eprintln!(
                "level a/dx = {}: dx = {:.4e} m, δ = {:.4e} m",
                spec.radius_cells,
                spec.dx(),
                spec.horizon()
            );
        }
        rows.extend(crate::peri::hencky_convergence(&[spec]));
    }
    let mut csv = CsvSeries::with_units([
        ("spacing", "m", false),
        ("horizon", "m", false),
        ("particles", "", true),
        ("error", "1", false),
        ("wall_seconds", "s", false),
    ]);
    for r in &rows {
        csv.push(vec![
            r.spacing,
            r.horizon,
            r.particles as f64,
            r.error,
            r.wall_seconds,
        ])
        .expect("five columns");
    }
    std::fs::create_dir_all(out)?;
    csv.write(&out.join("convergence.csv"))?;
    let title = "Hencky membrane (PD, δ = 3 dx): centre deflection error";
    // A zero error cannot sit on a log axis.
    let positive = |x: f64, e: f64| (e > 0.0).then_some((x, e));
    let plots = [
        (
            "convergence.png",
            "particle spacing dx [m]",
            title.to_string(),
        ),
        (
            "convergence_cost.png",
            "wall time [s]",
            format!("{title}: cost"),
        ),
    ];
    for (i, (file, x_label, title)) in plots.into_iter().enumerate() {
        let points = rows
            .iter()
            .filter_map(|r| positive(if i == 0 { r.spacing } else { r.wall_seconds }, r.error))
            .collect();
        plot_png(
            &out.join(file),
            &PlotSpec {
                title,
                x_label: x_label.into(),
                y_label: "|w0 / w0_Hencky − 1| [1]".into(),
                log_x: true,
                log_y: true,
                series: vec![Series {
                    label: "error".into(),
                    points,
                    style: SeriesStyle::LineMarkers,
                }],
            },
            900,
            600,
        )?;
    }
    Ok(rows)
}

/// A built-in study as an aligned text table, with the observed order between levels.
pub fn format_case_table(rows: &[crate::peri::ConvergenceRow]) -> String {
    let orders = crate::peri::observed_orders(rows);
    let mut s = format!(
        "{:>12} {:>12} {:>10} {:>12} {:>8} {:>10}\n",
        "dx [m]", "δ [m]", "particles", "error", "order", "wall [s]"
    );
    for (i, r) in rows.iter().enumerate() {
        let order = match i.checked_sub(1).and_then(|k| orders.get(k)) {
            Some(p) if p.is_finite() => format!("{p:.2}"),
            _ => "-".into(),
        };
        s += &format!(
            "{:>12.4e} {:>12.4e} {:>10} {:>12.4e} {:>8} {:>10.2}\n",
            r.spacing, r.horizon, r.particles, r.error, order, r.wall_seconds
        );
    }
    s
}

/// One run of a particle-spacing × element-size study.
#[derive(Debug, Clone)]
pub struct GridCell {
    pub spacing: f64,
    pub element: f64,
    pub value: f64,
    pub wall_seconds: f64,
    pub steps: u64,
}

/// The seed's Table 4 for any scene with a liquid and a generated shell mesh: every pairing of
/// `levels` particle spacings with `levels` element sizes (the scene's and coarser ones by
/// `ratio`), the peak of probe column `quantity` of each run and its wall time. Writes
/// convergence_grid.csv and convergence_grid.png (the value against the spacing, a curve per
/// element size) into `out`. No reference needed: the table shows how the answer settles.
pub fn grid_study(
    path: &Path,
    overrides: &[String],
    levels: usize,
    ratio: f64,
    quantity: &str,
    out: &Path,
    verbose: bool,
) -> Result<Vec<GridCell>> {
    if levels == 0 || ratio <= 1.0 {
        bail!("--levels must be at least 1 and --ratio above 1");
    }
    let base = scene::load(path, overrides)?;
    let dx = base
        .sph
        .as_ref()
        .map(|s| s.spacing)
        .with_context(|| format!("{}: a grid study needs [sph]", path.display()))?;
    let (index, cells, size) = base
        .parts
        .iter()
        .enumerate()
        .find_map(|(i, p)| match p {
            scene::schema::Part::Shell(sh) => sh
                .mesh
                .rectangle
                .as_ref()
                .map(|r| (i, [r.cells[0], r.cells[1]], r.size[0])),
            _ => None,
        })
        .with_context(|| {
            format!(
                "{}: a grid study needs a shell part with mesh.rectangle",
                path.display()
            )
        })?;
    let mut table = Vec::new();
    let mut unit = String::new();
    for e in (0..levels).rev() {
        let c = cells.map(|n| ((n as f64 / ratio.powi(e as i32)).round() as usize).max(1));
        let element = size / c[0] as f64;
        for s in (0..levels).rev() {
            let spacing = dx * ratio.powi(s as i32);
            let mut set = overrides.to_vec();
            set.push(format!("sph.spacing={spacing:e}"));
            set.push(format!(
                "part[{index}].mesh.rectangle.cells=[{}, {}]",
                c[0], c[1]
            ));
            set.push("output.vtk=false".into());
            let scene = scene::load(path, &set)?;
            let dir = out.join(format!("dx_{spacing:.4e}_element_{element:.4e}"));
            let mut sim = scene::build(&scene, dir);
            if verbose {
                eprintln!(
                    "particles dx = {spacing:.4e} m, elements {element:.4e} m: {} items",
                    sim.item_count()
                );
            }
            let started = Instant::now();
            let summary = sim
                .run()
                .with_context(|| format!("run at dx = {spacing:e}, element {element:e}"))?;
            let wall_seconds = started.elapsed().as_secs_f64();
            let series = sim.probe_series.as_ref();
            let column = series
                .and_then(|p| p.column(quantity))
                .with_context(|| format!("no probe column `{quantity}` in the scene"))?;
            if let Some(i) = series.and_then(|p| p.header().iter().position(|h| h == quantity)) {
                unit = series.map_or(String::new(), |p| p.units()[i].clone());
            }
            let value = column
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(f64::NAN, f64::max);
            table.push(GridCell {
                spacing,
                element,
                value,
                wall_seconds,
                steps: summary.steps,
            });
        }
    }
    // `value` has the unit of the probe column studied.
    let mut csv = CsvSeries::with_units([
        ("spacing", "m", false),
        ("element", "m", false),
        ("value", unit.as_str(), false),
        ("wall_seconds", "s", false),
        ("steps", "", true),
    ]);
    for c in &table {
        csv.push(vec![
            c.spacing,
            c.element,
            c.value,
            c.wall_seconds,
            c.steps as f64,
        ])
        .expect("five columns");
    }
    std::fs::create_dir_all(out)?;
    csv.write(&out.join("convergence_grid.csv"))?;
    let mut elements: Vec<f64> = table.iter().map(|c| c.element).collect();
    elements.dedup();
    plot_png(
        &out.join("convergence_grid.png"),
        &PlotSpec {
            title: format!("peak {quantity} by particle spacing and element size"),
            x_label: "particle spacing dx [m]".into(),
            y_label: if unit.is_empty() {
                format!("peak {quantity}")
            } else {
                format!("peak {quantity} [{unit}]")
            },
            log_x: true,
            log_y: false,
            series: elements
                .iter()
                .map(|&e| Series {
                    label: format!("elements {:.3} mm", e * 1e3),
                    points: table
                        .iter()
                        .filter(|c| c.element == e)
                        .map(|c| (c.spacing, c.value))
                        .collect(),
                    style: SeriesStyle::LineMarkers,
                })
                .collect(),
        },
        900,
        600,
    )?;
    Ok(table)
}

/// The grid study laid out as the seed's Table 4: a row per element size, a column per
/// particle radius (dx/2), the relative change to the next finer element size at the finest
/// particles on the right and to the next finer particles at the finest elements below; the
/// wall time of each run in a second block.
pub fn format_grid(table: &[GridCell]) -> String {
    let mut spacings: Vec<f64> = table.iter().map(|c| c.spacing).collect();
    spacings.sort_by(|a, b| b.total_cmp(a));
    spacings.dedup();
    let mut elements: Vec<f64> = table.iter().map(|c| c.element).collect();
    elements.sort_by(|a, b| b.total_cmp(a));
    elements.dedup();
    let at = |e: f64, s: f64| {
        table
            .iter()
            .find(|c| c.element == e && c.spacing == s)
            .map(|c| (c.value, c.wall_seconds))
    };
    let rel = |a: f64, b: f64| format!("{:.1} %", 100.0 * ((b - a) / a).abs());
    let finest_s = *spacings.last().unwrap_or(&f64::NAN);
    let finest_e = *elements.last().unwrap_or(&f64::NAN);
    let mut out = String::from("peak value; element size [mm] down, particle radius [mm] across\n");
    out += &format!("{:>10}", "element");
    for s in &spacings {
        out += &format!(" {:>11.3}", s * 500.0);
    }
    out += &format!(" {:>10}\n", "Δ element");
    for (i, &e) in elements.iter().enumerate() {
        out += &format!("{:>10.3}", e * 1e3);
        for &s in &spacings {
            out += &at(e, s).map_or(format!(" {:>11}", "-"), |v| format!(" {:>11.4e}", v.0));
        }
        let change = match (i.checked_sub(1).map(|k| elements[k]), at(e, finest_s)) {
            (Some(prev), Some(v)) => at(prev, finest_s).map_or("-".into(), |p| rel(p.0, v.0)),
            _ => "-".into(),
        };
        out += &format!(" {change:>10}\n");
    }
    out += &format!("{:>10}", "Δ radius");
    for (j, &s) in spacings.iter().enumerate() {
        let change = match (j.checked_sub(1).map(|k| spacings[k]), at(finest_e, s)) {
            (Some(prev), Some(v)) => at(finest_e, prev).map_or("-".into(), |p| rel(p.0, v.0)),
            _ => "-".into(),
        };
        out += &format!(" {change:>11}");
    }
    out += "\nwall time [s]\n";
    for &e in &elements {
        out += &format!("{:>10.3}", e * 1e3);
        for &s in &spacings {
            out += &at(e, s).map_or(format!(" {:>11}", "-"), |v| format!(" {:>11.2}", v.1));
        }
        out.push('\n');
    }
    out
}
