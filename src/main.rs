//! The `rupture` command line.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

use rupture::scene;
use rupture::sim::Simulation;

/// The version with the commit it was built from (`unknown` outside a git checkout).
const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (commit ",
    env!("RUPTURE_COMMIT"),
    ")"
);

#[derive(Parser)]
#[command(
    name = "rupture",
    version = VERSION,
    about = "Explicit dynamics for fluid–structure interaction with fracture",
    after_help = "Exit status: 0 success; 1 a bad scene, a failed or interrupted run, any other \
                  error; 2 a usage error (unknown option, missing argument).\n\
                  Start with `rupture template sph > my.toml`, `rupture check my.toml`, \
                  `rupture run my.toml`; `rupture keys` lists every scene key."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene: frames, probes.csv, globals.csv, scene.toml (the scene as run) and run.log
    /// in the output folder.
    #[command(after_help = "Examples:\n  \
        rupture run inputs/dam_break_2d.toml\n  \
        rupture run inputs/dam_break_2d.toml --set run.end_time=0.5 --out out/short -q\n  \
        rupture run inputs/dam_break_2d.toml --threads 2\n  \
        rupture run inputs/dam_break_2d.toml --restart out/dam_break_2d/checkpoint.bin")]
    Run {
        /// The scene file (TOML); `rupture template KIND` prints a starter.
        scene: PathBuf,
        /// Output folder (default: [output] dir, else out/<scene name>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override a scene key, e.g. --set run.end_time=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Continue from a checkpoint written by an earlier run of the same scene.
        #[arg(long, value_name = "FILE")]
        restart: Option<PathBuf>,
        /// With --restart: continue although the scene's physics (materials, parts,
        /// resolution, ...) differs from the checkpoint's; the differences are listed.
        #[arg(long, requires = "restart")]
        allow_physics_change: bool,
        /// Worker threads (default: run.threads of the scene; 0 uses every core).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Print nothing but errors (run.log still gets everything).
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate a scene and print what it would build and what that costs, without running it.
    #[command(after_help = "Examples:\n  \
        rupture check inputs/membrane_rupture.toml\n  \
        rupture check inputs/dam_break_2d.toml --set sph.spacing=0.01")]
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Override a scene key, e.g. --set run.end_time=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Version (with the commit), models, threads and build type.
    #[command(after_help = "Example:\n  rupture info")]
    Info,
    /// Every scene key with its type, unit, default and limits, read from the code's own key
    /// tables; with TABLE (run, sph, output, material, part, interaction, probe, reference)
    /// and KIND, only that one.
    #[command(after_help = "Examples:\n  \
        rupture keys\n  \
        rupture keys part shell\n  \
        rupture keys material von_mises\n  \
        rupture keys run")]
    Keys {
        /// A table: run, sph, output, material, part, interaction, probe or reference.
        table: Option<String>,
        /// A kind of that table, e.g. sph, walls, shell, peri for `part`.
        kind: Option<String>,
    },
    /// Print a commented starter scene: sph, shell, peri or fsi.
    #[command(after_help = "Examples:\n  \
        rupture template sph > dam_break.toml && rupture run dam_break.toml\n  \
        rupture template fsi")]
    Template {
        /// sph (2-D dam break), shell (plate under pressure), peri (PD membrane), fsi (water
        /// on a plate).
        kind: String,
    },
    /// Run a scene at several resolutions: error against its [[reference]] data vs wall time;
    /// with --case, a built-in study instead of a scene.
    #[command(after_help = "Examples:\n  \
        rupture convergence inputs/dam_break_2d.toml --levels 3\n  \
        rupture convergence --case hencky\n  \
        rupture convergence inputs/membrane_rupture.toml --grid centre.z --levels 2\n  \
        rupture convergence inputs/membrane_rupture_walls.toml --grid centre.z --levels 2 --ratio 1.5\n  \
        rupture convergence inputs/membrane_rupture_walls.toml --grid centre.z --levels 3 --ratio 1.5 --diagonal")]
    Convergence {
        /// The scene (not with --case).
        scene: Option<PathBuf>,
        /// A built-in study instead of a scene: `hencky` (PD membrane, a/dx = 10, 20, 30, ...).
        #[arg(long, value_enum)]
        case: Option<rupture::convergence::Case>,
        /// Number of resolutions: the scene's spacing and `levels - 1` coarser ones (×ratio
        /// each); with --case hencky, a/dx = 10, 20, ..., 10 × levels.
        #[arg(long, default_value_t = 3)]
        levels: usize,
        /// Spacing ratio between levels (scenes only; default 2).
        #[arg(long)]
        ratio: Option<f64>,
        /// Particle spacing × element size grid (the membrane-rupture study's Table 4) instead
        /// of a reference error: the final value and the peak of this probe column per run
        /// (e.g. centre.z); the element axis coarsens every mesh.rectangle and mesh.channel.
        #[arg(long, value_name = "COLUMN")]
        grid: Option<String>,
        /// With --grid: only the pairings of equal level (particles refined with the elements)
        /// and the two neighbours of the finest, levels + 2 runs instead of levels².
        #[arg(long, requires = "grid")]
        diagonal: bool,
        /// Output folder (default: out/convergence_<scene name>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override a scene key at every level, e.g. --set run.end_time=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run a parameter scan: every point of a grid over scene keys (resumable).
    #[command(after_help = "Examples:\n  \
        rupture scan inputs/scans/membrane_scan.toml\n  \
        rupture scan inputs/scans/membrane_scan.toml --emit-jobs > jobs.txt\n  \
        rupture scan inputs/scans/membrane_scan.toml --collect")]
    Scan {
        /// The scan file (TOML): a scene, axes over its keys, results to keep.
        scan: PathBuf,
        /// Output folder (default: the scan's `out`, else out/<scan name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one `rupture run` command per point (job arrays, GNU parallel) instead of running.
        #[arg(long)]
        emit_jobs: bool,
        /// Only tabulate and plot what the points left behind.
        #[arg(long)]
        collect: bool,
    },
    /// Measure throughput: SPH particle-steps/s and pair interactions/s on a 3-D dam break;
    /// with --shell, shell element-updates/s instead (one-point and 2×2 quads, elastic and
    /// plastic plates); with --peri,
    /// peridynamics bond-updates/s; with --lbm, lattice Boltzmann MLUPS.
    #[command(after_help = "Examples:\n  \
        rupture bench --particles 100000\n  \
        rupture bench --shell --threads 1\n  \
        rupture bench --coupled --particles 250000 --steps 10\n  \
        rupture bench --grid-bed --grid-cells 144 72 54 --bed-layers 7 --steps 3\n  \
        rupture bench --lbm --threads 2")]
    Bench {
        /// Liquid particles (approximate).
        #[arg(long, default_value_t = 100_000)]
        particles: usize,
        /// Timed steps.
        #[arg(long, default_value_t = 20)]
        steps: usize,
        /// Worker threads (0: every core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Time shell steps instead (BT and 2×2 quads, elastic and plastic, 10 × steps each).
        #[arg(long)]
        shell: bool,
        /// With --shell: quads per side of the plate.
        #[arg(long, default_value_t = 100)]
        shell_cells: usize,
        /// Time peridynamics steps instead (bond-updates/s on a 2-D plate, 10 × steps).
        #[arg(long, conflicts_with = "shell")]
        peri: bool,
        /// With --peri: particles of the plate (approximate).
        #[arg(long, default_value_t = 100_000)]
        peri_particles: usize,
        /// Time coupled steps of the membrane-rupture channel instead (SPH + shell + contact),
        /// with about --particles liquid particles.
        #[arg(long, conflicts_with_all = ["shell", "peri"])]
        coupled: bool,
        /// Time RK3 steps of the grid fluid instead (turbulent channel): s per step,
        /// cell-updates/s, B/cell and the phase split.
        #[arg(long, conflicts_with_all = ["shell", "peri", "coupled"])]
        grid: bool,
        /// With --grid or --grid-bed: cells along x, y, z.
        #[arg(long, num_args = 3, default_values_t = [288, 144, 108])]
        grid_cells: Vec<usize>,
        /// Time the erosion channel's coupled RK3 step instead (grid fluid + immersed
        /// boundary + PD bed + normal probes, per phase) next to the fluid-only step on the
        /// same grid, in interleaved rounds of --steps steps each.
        #[arg(long, conflicts_with_all = ["shell", "peri", "coupled", "grid"])]
        grid_bed: bool,
        /// With --grid-bed: the bed's layers of particles (of the grid spacing; 3 fixed).
        #[arg(long, default_value_t = 14)]
        bed_layers: usize,
        /// With --grid-bed: interleaved rounds.
        #[arg(long, default_value_t = 3)]
        rounds: usize,
        /// With --grid-bed: advance the bed with velocity Verlet over the fluid's step (one
        /// bond-force pass per step) instead of the fluid's RK3.
        #[arg(long)]
        bed_verlet: bool,
        /// With --bed-verlet: one bond-force pass per this many fluid steps (the `ibm` key
        /// `bed_interval`); --steps must be a multiple of it.
        #[arg(long, default_value_t = 1, requires = "bed_verlet")]
        bed_interval: usize,
        /// Time D2Q9 lattice Boltzmann steps instead (MLUPS, TRT and BGK, f64, periodic,
        /// 5 × steps each).
        #[arg(long, conflicts_with_all = ["shell", "peri", "coupled", "grid", "grid_bed"])]
        lbm: bool,
        /// With --lbm: lattice nodes along x and y.
        #[arg(long, num_args = 2, default_values_t = [2048, 1024])]
        lbm_nodes: Vec<usize>,
        /// SPH: particle spacing of the dam break [m] instead of --particles (rounded to a
        /// whole number of particles across the 0.5 m column).
        #[arg(long)]
        spacing: Option<f64>,
        /// SPH: h / dx.
        #[arg(long, default_value_t = 1.3)]
        smoothing_ratio: f64,
        /// SPH kernel.
        #[arg(long, default_value = "cubic_spline", value_parser = ["cubic_spline", "wendland_c2"])]
        kernel: String,
        /// SPH: Tait's EOS (γ = 7) instead of the linear one.
        #[arg(long)]
        tait: bool,
        /// SPH: density-diffusion δ (off without it).
        #[arg(long)]
        delta: Option<f64>,
        /// SPH: extrapolate every wall particle, not only those within reach of the liquid
        /// (what that saves; the results are the same).
        #[arg(long)]
        all_walls: bool,
        /// SPH: pair arithmetic in f32 (`sph.pair_precision = "f32"`; state and sums in f64).
        #[arg(long)]
        f32: bool,
        /// SPH: skin of the neighbour lists in units of h (`sph.neighbour_skin`).
        #[arg(long, default_value_t = rupture::sph::verlet::DEFAULT_SKIN)]
        skin: f64,
        /// SPH: build the neighbour lists at least every N steps (to time the loop at the build
        /// rate of a faster flow).
        #[arg(long)]
        list_interval: Option<u64>,
        /// SPH: untimed steps of the dam break up to this time [s] before the timed ones.
        #[arg(long, default_value_t = 0.0)]
        settle: f64,
        /// SPH: dummy layers of the tank's walls.
        #[arg(long, default_value_t = 3)]
        wall_layers: usize,
        /// SPH: the four cases compared with DualSPHysics, one after the other (dx = 1/36 and
        /// 1/68 m, h/dx = 1.73 and 1.30, Wendland C2, Tait, δ = 0.1, 4 wall layers), --steps each.
        #[arg(long, conflicts_with_all = ["shell", "peri", "coupled", "grid", "grid_bed", "lbm", "spacing", "particles"])]
        dsph: bool,
    },
}

fn main() -> ExitCode {
    quiet_on_closed_stdout();
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// `rupture info | head -1` ends quietly when the reader leaves: the default action of
/// SIGPIPE, as for every Unix filter, instead of a panic in `println!` (Rust ignores SIGPIPE).
fn quiet_on_closed_stdout() {
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .with_context(|| format!("starting {threads} worker threads (run.threads)"))
}

fn dispatch(cmd: Command) -> Result<()> {
    match cmd {
        Command::Run {
            scene: path,
            out,
            set,
            restart,
            allow_physics_change,
            threads,
            quiet,
        } => {
            let scene = scene::load(&path, &set)?;
            // Before anything is built: the process itself is part of the estimate.
            let estimate = scene::budget::estimate(&scene);
            let out_dir = out.unwrap_or_else(|| scene::default_out_dir(&scene));
            let pool = pool(threads.unwrap_or(scene.run.threads))?;
            let invocation = Invocation {
                scene: path,
                set,
                out: out_dir.clone(),
            };
            let restart = Restart {
                from: restart,
                allow_physics_change,
            };
            pool.install(|| run(&scene, &estimate, &invocation, restart, !quiet))
        }
        Command::Check { scene: path, set } => {
            let scene = scene::load(&path, &set)?;
            let estimate = scene::budget::estimate(&scene);
            // `check` writes nothing: no output folder, no failure files.
            let mut sim = scene::build(&scene, std::env::temp_dir().join("rupture-check"));
            sim.write_files = false;
            let pool = pool(scene.run.threads)?;
            pool.install(|| -> Result<()> {
                sim.initialise().map_err(|e| located(e, &path, &set))?;
                print!("{}", plan_text(&scene, &estimate, &sim));
                Ok(())
            })?;
            println!("scene is valid: {}", path.display());
            Ok(())
        }
        Command::Info => {
            println!("rupture {VERSION}");
            println!(
                "models: weakly-compressible SPH (2-D, 3-D; cubic spline, Wendland C2; linear and Tait EOS); \
                 shells (Belytschko–Lin–Tsay, 2×2 MITC4; elastic, von Mises, Lemaitre damage, erosion); \
                 bond-based peridynamics; particle–facet contact (Lagrange, penalty)"
            );
            println!("threads available: {}", rayon::current_num_threads());
            println!(
                "build: {}",
                if cfg!(debug_assertions) {
                    "debug"
                } else {
                    "release"
                }
            );
            Ok(())
        }
        Command::Keys { table, kind } => {
            let sections = scene::keys::select(table.as_deref(), kind.as_deref())
                .map_err(anyhow::Error::msg)?;
            for (i, s) in sections.iter().enumerate() {
                if i > 0 {
                    println!();
                }
                print!("{}", s.render());
            }
            Ok(())
        }
        Command::Template { kind } => {
            print!(
                "{}",
                scene::templates::template(&kind).map_err(anyhow::Error::msg)?
            );
            Ok(())
        }
        Command::Convergence {
            scene: path,
            case,
            levels,
            ratio,
            grid,
            diagonal,
            out,
            set,
        } => {
            let path = match (path, case) {
                (Some(_), Some(_)) => {
                    bail!("give either a SCENE or --case, not both")
                }
                (None, None) => bail!("give a SCENE to refine, or a built-in study with --case"),
                (None, Some(case)) => {
                    if ratio.is_some() || !set.is_empty() || grid.is_some() {
                        bail!("--ratio, --grid and --set apply to scenes, not to --case");
                    }
                    return case_convergence(case, levels, out);
                }
                (Some(path), None) => path,
            };
            let ratio = ratio.unwrap_or(2.0);
            let out = out.unwrap_or_else(|| {
                PathBuf::from("out").join(format!(
                    "convergence_{}",
                    path.file_stem()
                        .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
                ))
            });
            if let Some(quantity) = grid {
                let table = rupture::convergence::grid_study(
                    &path, &set, levels, ratio, diagonal, &quantity, &out, true,
                )?;
                print!("{}", rupture::convergence::format_grid(&table));
                println!(
                    "written: {}, {}",
                    out.join("convergence_grid.csv").display(),
                    out.join("convergence_grid.png").display()
                );
                return Ok(());
            }
            let table = rupture::convergence::study(&path, &set, levels, ratio, &out, true)?;
            print!("{}", rupture::convergence::format_table(&table));
            println!(
                "written: {}, {}",
                out.join("convergence.csv").display(),
                out.join("convergence.png").display()
            );
            Ok(())
        }
        Command::Scan {
            scan,
            out,
            emit_jobs,
            collect,
        } => {
            let scan = rupture::scan::Scan::load(&scan, out.as_deref())?;
            if emit_jobs {
                let exe =
                    std::env::current_exe().map_or("rupture".into(), |p| p.display().to_string());
                for line in scan.job_commands(&exe) {
                    println!("{line}");
                }
                return Ok(());
            }
            let mut failed = 0;
            if !collect {
                let (ran, f) = scan.run(true)?;
                failed = f;
                eprintln!("scan: ran {ran} point(s), {failed} failed");
            }
            print!("{}", scan.collect()?);
            println!("written: {}", scan.out.join("results.csv").display());
            if failed > 0 {
                bail!(
                    "{failed} point(s) failed: see point_NNNN/failed and point.log in {}",
                    scan.out.display()
                );
            }
            Ok(())
        }
        Command::Bench {
            particles,
            steps,
            threads,
            shell,
            shell_cells,
            peri,
            peri_particles,
            coupled,
            grid,
            grid_cells,
            grid_bed,
            bed_layers,
            rounds,
            bed_verlet,
            bed_interval,
            lbm,
            lbm_nodes,
            spacing,
            smoothing_ratio,
            kernel,
            tait,
            delta,
            wall_layers,
            all_walls,
            f32,
            skin,
            list_interval,
            settle,
            dsph,
        } => {
            let pool = pool(threads)?;
            if grid_bed {
                let c = [grid_cells[0], grid_cells[1], grid_cells[2]];
                let r = pool
                    .install(|| {
                        let (st, r) = (steps.max(1), rounds.max(1));
                        let verlet = bed_verlet.then_some(bed_interval);
                        rupture::grid::bed_bench::run(c, bed_layers, st, r, verlet)
                    })
                    .map_err(anyhow::Error::msg)?;
                print!("{r}");
                return Ok(());
            }
            if grid {
                let c = [grid_cells[0], grid_cells[1], grid_cells[2]];
                let r = pool.install(|| rupture::bench::grid_step(c, steps.max(1)));
                print!("{r}");
                return Ok(());
            }
            if lbm {
                let (nx, ny) = (lbm_nodes[0], lbm_nodes[1]);
                if nx * ny == 0 || nx.saturating_mul(ny) > 1 << 28 {
                    anyhow::bail!("--lbm-nodes {nx} {ny}: give 1 to 2^28 nodes in all");
                }
                for bgk in [false, true] {
                    let r = pool.install(|| rupture::bench::lbm_step(nx, ny, 5 * steps, bgk));
                    print!("{r}");
                }
                return Ok(());
            }
            if coupled {
                let r = pool.install(|| rupture::bench::coupled_channel(particles, steps))?;
                print!("{r}");
                return Ok(());
            }
            if peri {
                let r = pool.install(|| rupture::bench::peri_plate(peri_particles, 10 * steps));
                print!("{r}");
                return Ok(());
            }
            if shell {
                for element in ["bt", "quad4"] {
                    for plastic in [false, true] {
                        let r = pool.install(|| {
                            rupture::bench::shell_plate(
                                shell_cells,
                                plastic,
                                element,
                                200,
                                10 * steps,
                            )
                        })?;
                        print!("{r}");
                    }
                }
                return Ok(());
            }
            use rupture::bench::DamBreak3d;
            let mut cases = if dsph {
                DamBreak3d::dsph_cases()
            } else {
                let mut case = DamBreak3d::with_particles(particles);
                if let Some(dx) = spacing {
                    let n = 0.5 / dx;
                    if !(n.is_finite() && (4.0..=2000.0).contains(&n.round())) {
                        anyhow::bail!(
                            "--spacing {dx}: give 0.00025 to 0.125 m (4 to 2000 particles across \
                             the 0.5 m column)"
                        );
                    }
                    case.n = n.round() as usize;
                }
                case.smoothing_ratio = smoothing_ratio;
                case.wendland = kernel == "wendland_c2";
                case.tait = tait;
                case.delta = delta;
                case.layers = wall_layers;
                vec![case]
            };
            for case in &mut cases {
                case.all_walls = all_walls;
                case.pair_f32 = f32;
                case.skin = skin;
                case.list_interval = list_interval;
                case.settle = settle;
            }
            for case in &cases {
                let report = pool.install(|| rupture::bench::sph_dam_break_3d(case, steps))?;
                print!("{report}");
            }
            Ok(())
        }
    }
}

fn case_convergence(
    case: rupture::convergence::Case,
    levels: usize,
    out: Option<PathBuf>,
) -> Result<()> {
    use rupture::convergence::{Case, format_case_table, hencky_study};
    let (rows, out) = match case {
        Case::Hencky => {
            let out = out.unwrap_or_else(|| PathBuf::from("out/convergence_hencky"));
            (hencky_study(levels, &out, true)?, out)
        }
    };
    print!("{}", format_case_table(&rows));
    println!(
        "written: {}, {}, {}",
        out.join("convergence.csv").display(),
        out.join("convergence.png").display(),
        out.join("convergence_cost.png").display()
    );
    Ok(())
}

/// What `rupture run` was asked, to write the scene as run and the command that continues it.
struct Invocation {
    scene: PathBuf,
    set: Vec<String>,
    out: PathBuf,
}

impl Invocation {
    /// `rupture run SCENE --out DIR [--set K=V]... --restart CHECKPOINT`, shell-quoted.
    fn restart_command(&self, checkpoint: &std::path::Path) -> String {
        let mut words = vec![
            "rupture".to_string(),
            "run".into(),
            quote(&self.scene.display().to_string()),
            "--out".into(),
            quote(&self.out.display().to_string()),
        ];
        for s in &self.set {
            words.push("--set".into());
            words.push(quote(s));
        }
        words.push("--restart".into());
        words.push(quote(&checkpoint.display().to_string()));
        words.join(" ")
    }
}

/// Single-quotes a word for a POSIX shell when it holds anything but plain characters.
fn quote(word: &str) -> String {
    if !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
    {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Lines for the terminal (unless quiet) and for `run.log` (always).
struct Log {
    file: Option<std::fs::File>,
    echo: bool,
}

impl Log {
    fn say(&mut self, text: &str) {
        use std::io::Write as _;
        if self.echo {
            print!("{text}");
        }
        if let Some(f) = &mut self.file {
            let _ = f.write_all(text.as_bytes());
        }
    }
}

fn plan_text(scene: &scene::Scene, estimate: &scene::budget::Estimate, sim: &Simulation) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "scene {} ({}-D)", scene.file, scene.run.dimension);
    let _ = writeln!(s, "parts and interactions built:");
    for p in &sim.parts {
        for d in p.describe() {
            let unit = if d.kind == "shell" {
                "elements "
            } else if d.kind == "grid" {
                "cells    "
            } else if d.kind == "lattice" {
                "nodes    "
            } else if d.kind == "dem" {
                "discs    "
            } else {
                "particles"
            };
            let _ = writeln!(
                s,
                "  {:<16} {:<8} {:>10} {unit}  {}",
                d.name, d.kind, d.count, d.detail
            );
        }
    }
    for note in rupture::sph::build::lattice_notes(scene) {
        let _ = writeln!(s, "  {note}");
    }
    for it in &scene.interactions {
        match it {
            scene::schema::Interaction::Gravity(g) => {
                let _ = writeln!(
                    s,
                    "  gravity          body     acceleration {:?} m/s² on {}",
                    g.acceleration,
                    g.parts
                        .as_ref()
                        .map_or("every SPH and shell part".to_string(), |p| p.join(", "))
                );
            }
            scene::schema::Interaction::Contact(c) => {
                let on_shell = scene.parts.iter().any(
                    |p| matches!(p, scene::schema::Part::Shell(sh) if sh.name == c.between[1]),
                );
                let (hold, mirror) = c.hold_and_mirror(on_shell);
                let on_off = |b: bool| if b { "on" } else { "off" };
                let _ = writeln!(
                    s,
                    "  contact          {}  {} (liquid particles) against {} (facets, both faces{}), {} sweeps, hold {}, mirror {}",
                    format!("{:?}", c.method).to_lowercase(),
                    c.between[0],
                    c.between[1],
                    if c.surface == scene::schema::ContactSurface::Mid {
                        ", at the mid-surface"
                    } else {
                        ""
                    },
                    c.iterations,
                    on_off(hold),
                    on_off(mirror)
                );
            }
            scene::schema::Interaction::Tie(t) => {
                let _ = writeln!(
                    s,
                    "  tie              {} (boundary nodes) moves with the coincident nodes of {}",
                    t.between[0], t.between[1]
                );
            }
            scene::schema::Interaction::Ibm(c) => {
                let _ = writeln!(
                    s,
                    "  ibm              coupling {} (multi-direct forcing, {} passes a sub-stage, {:?} kernel) with {} (surface particles as markers retracted {} Δx; normal probes of {} Δx, ρ_f = {} kg/m³)",
                    c.between[0],
                    c.iterations,
                    c.kernel,
                    c.between[1],
                    c.retraction,
                    c.probe_length,
                    c.fluid_density
                );
            }
            scene::schema::Interaction::LbmDem(c) => {
                let _ = writeln!(
                    s,
                    "  lbm_dem          coupling {} (partially saturated nodes, {}×{} sub-samples, fluid radius {} r) with {}",
                    c.between[0], c.samples, c.samples, c.fluid_radius, c.between[1]
                );
            }
        }
    }
    let dt = sim.dt();
    let steps = (scene.run.end_time / dt).ceil();
    // run.cfl sets the SPH step only; a grid fluid has its own Courant number (the part's
    // `cfl`); shells and peridynamic parts have their own factors.
    let grid_cfl = scene.parts.iter().find_map(|p| match p {
        scene::schema::Part::GridFluid(g) => Some(g.cfl),
        _ => None,
    });
    let cfl = match (scene.sph.is_some(), grid_cfl) {
        (true, _) => format!(" (cfl {})", scene.run.cfl),
        (false, Some(c)) => format!(" (cfl {c})"),
        (false, None) => String::new(),
    };
    let _ = writeln!(
        s,
        "stable step: {dt:.4e} s{cfl}; about {steps:.0} steps to t = {} s",
        scene.run.end_time
    );
    let substeps = sim.substeps(dt);
    let per_step: f64 = sim
        .parts
        .iter()
        .zip(&substeps)
        .map(|(p, &k)| (p.count() * k) as f64)
        .sum();
    if substeps.iter().any(|&k| k > 1) {
        s.push_str(&subcycling_text(
            sim,
            &substeps,
            scene.run.end_time,
            steps * per_step,
        ));
    } else if !scene.run.subcycle {
        s.push_str(&subcycling_hint(sim, scene.run.max_substeps));
    }
    let _ = writeln!(
        s,
        "memory: about {:.1} MiB at peak (state {:.1} MiB); work: about {:.3e} {}",
        estimate.total() / MIB,
        sim.memory_bytes() as f64 / MIB,
        steps * per_step,
        work_unit(sim)
    );
    let _ = writeln!(
        s,
        "frames every {} s ({}); probes every {} s",
        scene.run.output_interval,
        counted(
            (scene.run.end_time / scene.run.output_interval).floor() as u64 + 1,
            "frame"
        ),
        sim.probe_interval
    );
    s
}

/// `1 frame`, `0 frames`, `11 frames`: a count and its noun, plural unless one.
fn counted(n: u64, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// The plan's lines on subcycled parts: their substeps, and the steps and work the run saves
/// against every part on the smallest stable step (`work` item-steps with subcycling).
fn subcycling_text(sim: &Simulation, substeps: &[usize], end_time: f64, work: f64) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let dt = sim.dt();
    let own: Vec<f64> = sim.parts.iter().map(|p| p.stable_dt()).collect();
    for ((p, &k), o) in sim.parts.iter().zip(substeps).zip(&own) {
        if k > 1 {
            let _ = writeln!(
                s,
                "subcycling: {} takes {k} substeps of {:.4e} s per step (its stable step {o:.4e} s)",
                p.name(),
                dt / k as f64
            );
        }
    }
    let smallest = own.iter().copied().fold(f64::INFINITY, f64::min);
    let steps_without = (end_time / smallest).ceil();
    let work_without = steps_without * sim.item_count() as f64;
    let _ = writeln!(
        s,
        "  without it (run.subcycle = false): {steps_without:.0} steps of {smallest:.4e} s; \
         expected saving: {:.1}× fewer steps of the other parts, {:.1}× less work",
        dt / smallest,
        work_without / work.max(1.0)
    );
    s
}

/// With subcycling off, the parts that `run.subcycle = true` would subcycle, if any.
fn subcycling_hint(sim: &Simulation, cap: usize) -> String {
    use rupture::sim::subcycle;
    let own: Vec<f64> = sim.parts.iter().map(|p| p.stable_dt()).collect();
    let dt = subcycle::global_dt(&sim.parts, &own, cap);
    let k = subcycle::substeps(&sim.parts, &own, dt, cap, &sim.joined());
    let names: Vec<String> = sim
        .parts
        .iter()
        .zip(&k)
        .filter(|(_, k)| **k > 1)
        .map(|(p, k)| format!("{} {k} substeps", p.name()))
        .collect();
    if names.is_empty() {
        return String::new();
    }
    format!(
        "subcycling is off: run.subcycle = true would give {} in a step of {dt:.4e} s \
         (docs/subcycling.md: for slow loads, not for fast transients of light membranes)\n",
        names.join(", ")
    )
}

/// What one unit of work is: "particle-steps", "element-steps", or both kinds of item.
fn work_unit(sim: &Simulation) -> &'static str {
    let kinds: Vec<String> = sim
        .parts
        .iter()
        .flat_map(|p| p.describe())
        .map(|d| d.kind)
        .collect();
    if !kinds.is_empty() && kinds.iter().all(|k| k == "lattice" || k == "dem") {
        // Nodes are counted per driver step (a sub-cycled lattice counts its share).
        return match (
            kinds.iter().any(|k| k == "lattice"),
            kinds.iter().any(|k| k == "dem"),
        ) {
            (true, false) => "node-updates",
            (false, true) => "disc-steps",
            _ => "item-steps (lattice nodes and discs)",
        };
    }
    let shells = kinds.iter().any(|k| k == "shell");
    let grids = kinds.iter().any(|k| k == "grid");
    let particles = kinds.iter().any(|k| k != "shell" && k != "grid");
    match (particles, shells, grids) {
        (true, false, false) => "particle-steps",
        (false, true, false) => "element-steps",
        (false, false, true) => "cell-steps",
        _ => "item-steps (particles, elements and cells)",
    }
}

/// `scene.toml` in the output folder: the scene with its overrides applied, runnable as it is.
fn write_scene_as_run(inv: &Invocation) -> Result<()> {
    let text = std::fs::read_to_string(&inv.scene)
        .with_context(|| format!("reading {}", inv.scene.display()))?;
    let file = inv.scene.display().to_string();
    let resolved = scene::load::resolved_toml(&file, &text, &inv.set)?;
    let mut head = format!(
        "# The scene as run by rupture {VERSION}: {file}{}\n",
        if inv.set.is_empty() {
            String::new()
        } else {
            " with".into()
        }
    );
    for s in &inv.set {
        head.push_str(&format!("#   --set {s}\n"));
    }
    head.push_str(
        "# Comments of the original are not kept; a file path in it (mesh.gmsh) is relative to\n\
         # the original scene's folder.\n\n",
    );
    std::fs::create_dir_all(&inv.out)
        .with_context(|| format!("creating the output folder {}", inv.out.display()))?;
    std::fs::write(inv.out.join("scene.toml"), head + &resolved)
        .with_context(|| format!("writing {}", inv.out.join("scene.toml").display()))
}

const MIB: f64 = 1024.0 * 1024.0;

/// A refusal of the built model that is about a scene key, as a located scene error.
fn located(
    e: rupture::sim::RunError,
    scene_file: &std::path::Path,
    set: &[String],
) -> anyhow::Error {
    match e {
        rupture::sim::RunError::TooManySteps { .. } => scene::load::error_at(
            scene_file,
            set,
            &scene::keypath::KeyPath::default()
                .key("run")
                .key("end_time"),
            e.to_string(),
            "shorten run.end_time (and restart to go on), or coarsen the resolution or the \
             material that sets the step",
        )
        .into(),
        e => e.into(),
    }
}

/// The wall time of each phase a run has used, as a share of `wall`.
fn phase_table(timers: &rupture::sim::part::Timers, wall: std::time::Duration) -> String {
    use std::fmt::Write as _;
    let mut text = String::from("wall time per phase:\n");
    let total = wall.as_secs_f64().max(1e-9);
    // Phases a scene does not have (neighbour search without SPH) stay out.
    for (name, d) in timers.rows().into_iter().filter(|(_, d)| !d.is_zero()) {
        let _ = writeln!(
            text,
            "  {name:<20} {:>9.3} s  {:>5.1} %",
            d.as_secs_f64(),
            100.0 * d.as_secs_f64() / total
        );
    }
    text
}

/// `--restart FILE` and whether its physics may differ.
struct Restart {
    from: Option<PathBuf>,
    allow_physics_change: bool,
}

fn run(
    scene: &scene::Scene,
    estimate: &scene::budget::Estimate,
    inv: &Invocation,
    restart: Restart,
    progress: bool,
) -> Result<()> {
    let Restart {
        from: restart,
        allow_physics_change,
    } = restart;
    let out_dir = inv.out.clone();
    write_scene_as_run(inv)?;
    // A restarted run appends to the log of the run it continues.
    let log_file = std::fs::OpenOptions::new()
        .create(true)
        .append(restart.is_some())
        .write(true)
        .truncate(restart.is_none())
        .open(out_dir.join("run.log"))
        .with_context(|| format!("opening {}", out_dir.join("run.log").display()))?;
    let mut log = Log {
        file: Some(log_file),
        echo: progress,
    };
    let args: Vec<String> = std::env::args().collect();
    log.say(&format!(
        "rupture {VERSION}\ncommand: {}\nthreads: {}\n",
        args.iter().map(|a| quote(a)).collect::<Vec<_>>().join(" "),
        rayon::current_num_threads()
    ));
    let mut sim = scene::build(scene, out_dir.clone());
    sim.progress = progress;
    sim.allow_physics_change = allow_physics_change;
    let flag = sim.interrupt.clone();
    // A second Ctrl-C while the checkpoint is written still ends the process.
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    if let Some(ck) = &restart {
        sim.restore(ck)?;
        let msg = format!(
            "restarted from {} at t = {:e} s\n",
            ck.display(),
            sim.time()
        );
        eprint!("{msg}");
        if let Some(f) = &mut log.file {
            use std::io::Write as _;
            let _ = f.write_all(msg.as_bytes());
        }
    } else {
        sim.initialise()
            .map_err(|e| located(e, &inv.scene, &inv.set))?;
    }
    log.say(&plan_text(scene, estimate, &sim));
    log.say(&format!("output: {}\n", out_dir.display()));
    let started = std::time::Instant::now();
    match sim.run() {
        Ok(s) => {
            use std::fmt::Write as _;
            let mut text = String::new();
            let _ = writeln!(
                text,
                "done: t = {:.6e} s in {}, {:.2} s wall, {:.3e} {}/s, {}",
                s.time,
                counted(s.steps, "step"),
                s.wall.as_secs_f64(),
                s.item_steps as f64 / s.wall.as_secs_f64().max(1e-9),
                work_unit(&sim),
                counted(s.frames as u64, "frame")
            );
            text.push_str(&phase_table(&s.timers, s.wall));
            let _ = writeln!(
                text,
                "output: {}/frames.pvd (open in ParaView), probes.csv, globals.csv, scene.toml, run.log",
                out_dir.display()
            );
            if let Some(peak) = scene::budget::peak_bytes() {
                let _ = writeln!(text, "peak memory: {:.1} MiB", peak / MIB);
            }
            log.say(&text);
            Ok(())
        }
        Err(e) => {
            let hint = match &e {
                rupture::sim::RunError::Interrupted { checkpoint, .. } => {
                    format!("\n  continue with: {}", inv.restart_command(checkpoint))
                }
                _ => String::new(),
            };
            let e = anyhow::anyhow!("{e}{hint}");
            log.echo = false;
            // Where the time went up to the stop, so a long run that failed still says it.
            log.say(&format!(
                "error: {e:#}\n{}",
                phase_table(&sim.timers, started.elapsed())
            ));
            Err(e)
        }
    }
}
