//! The `rupture` command line.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

use rupture::scene;
use rupture::sim::Simulation;

#[derive(Parser)]
#[command(
    name = "rupture",
    version,
    about = "Explicit dynamics for fluid–structure interaction with fracture"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene.
    Run {
        scene: PathBuf,
        /// Output folder (default: [output] dir, else out/<scene name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a scene key, e.g. --set run.end_time=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Continue from a checkpoint written by an earlier run of the same scene.
        #[arg(long)]
        restart: Option<PathBuf>,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate a scene and print what it would build, without running it.
    Check {
        scene: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Version, features and threads.
    Info,
    /// Run a scene at several resolutions: error against its [[reference]] data vs wall time;
    /// with --case, a built-in study instead of a scene.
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
        /// Particle spacing × element size grid (the seed's Table 4) instead of a reference
        /// error: the peak of this probe column per run (e.g. centre.z).
        #[arg(long)]
        grid: Option<String>,
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run a parameter scan: every point of a grid over scene keys (resumable).
    Scan {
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
    /// peridynamics bond-updates/s.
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
        /// With --grid: cells along x, y, z.
        #[arg(long, num_args = 3, default_values_t = [288, 144, 108])]
        grid_cells: Vec<usize>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")
}

fn dispatch(cmd: Command) -> Result<()> {
    match cmd {
        Command::Run {
            scene: path,
            out,
            set,
            restart,
            quiet,
        } => {
            let scene = scene::load(&path, &set)?;
            let out_dir = out.unwrap_or_else(|| scene::default_out_dir(&scene));
            let pool = pool(scene.run.threads)?;
            pool.install(|| run(&scene, out_dir, restart, !quiet))
        }
        Command::Check { scene: path, set } => {
            let scene = scene::load(&path, &set)?;
            let mut sim = scene::build(&scene, PathBuf::from("unused"));
            let pool = pool(scene.run.threads)?;
            pool.install(|| -> Result<()> {
                sim.initialise()?;
                print_plan(&scene, &sim);
                Ok(())
            })?;
            println!("scene is valid: {}", path.display());
            Ok(())
        }
        Command::Info => {
            println!("rupture {}", env!("CARGO_PKG_VERSION"));
            println!(
                "models: weakly-compressible SPH (2-D, 3-D; cubic spline, Wendland C2; linear and Tait EOS)"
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
        Command::Convergence {
            scene: path,
            case,
            levels,
            ratio,
            grid,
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
                    &path, &set, levels, ratio, &quantity, &out, true,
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
            if !collect {
                let (ran, failed) = scan.run(true)?;
                eprintln!("scan: ran {ran} point(s), {failed} failed");
            }
            print!("{}", scan.collect()?);
            println!("written: {}", scan.out.join("results.csv").display());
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
        } => {
            let pool = pool(threads)?;
            if grid {
                let c = [grid_cells[0], grid_cells[1], grid_cells[2]];
                let r = pool.install(|| rupture::bench::grid_step(c, steps.max(1)));
                print!("{r}");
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
            let report = pool.install(|| rupture::bench::sph_dam_break_3d(particles, steps))?;
            print!("{report}");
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

fn print_plan(scene: &scene::Scene, sim: &Simulation) {
    println!("scene {} ({}-D)", scene.file, scene.run.dimension);
    println!("parts and interactions built:");
    for p in &sim.parts {
        for d in p.describe() {
            let unit = if d.kind == "shell" {
                "elements "
            } else if d.kind == "grid" {
                "cells    "
            } else {
                "particles"
            };
            println!(
                "  {:<16} {:<8} {:>10} {unit}  {}",
                d.name, d.kind, d.count, d.detail
            );
        }
    }
    for it in &scene.interactions {
        match it {
            scene::schema::Interaction::Gravity(g) => {
                println!(
                    "  gravity          body     acceleration {:?} m/s² on {}",
                    g.acceleration,
                    g.parts
                        .as_ref()
                        .map_or("every SPH and shell part".to_string(), |p| p.join(", "))
                )
            }
            scene::schema::Interaction::Contact(c) => println!(
                "  contact          {:?}  {} (liquid particles) against {} (facets, both faces), {} sweeps",
                c.method, c.between[0], c.between[1], c.iterations
            ),
        }
    }
    let dt = sim.dt();
    let steps = (scene.run.end_time / dt).ceil();
    // A grid fluid's step follows its own rule and Courant number (the part's `cfl`).
    let cfl = scene
        .parts
        .iter()
        .find_map(|p| match p {
            scene::schema::Part::GridFluid(g) => Some(g.cfl),
            _ => None,
        })
        .unwrap_or(scene.run.cfl);
    println!(
        "stable step: {dt:.4e} s (cfl {cfl}); about {steps:.0} steps to t = {} s",
        scene.run.end_time
    );
    let grid = sim.parts.iter().any(|p| p.stages() > 0);
    println!(
        "memory: about {:.1} MiB; work: about {:.3e} {}",
        sim.memory_bytes() as f64 / (1024.0 * 1024.0),
        steps * sim.item_count() as f64,
        if grid { "cell-steps" } else { "particle-steps" }
    );
    println!(
        "frames every {} s ({} frames); probes every {} s",
        scene.run.output_interval,
        (scene.run.end_time / scene.run.output_interval).floor() as u64 + 1,
        sim.probe_interval
    );
}

fn run(
    scene: &scene::Scene,
    out_dir: PathBuf,
    restart: Option<PathBuf>,
    progress: bool,
) -> Result<()> {
    let mut sim = scene::build(scene, out_dir.clone());
    sim.progress = progress;
    let flag = sim.interrupt.clone();
    // A second Ctrl-C while the checkpoint is written still ends the process.
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
    if let Some(ck) = &restart {
        sim.restore(ck)?;
        eprintln!("restarted from {} at t = {:e} s", ck.display(), sim.time());
    } else {
        sim.initialise()?;
    }
    if progress {
        print_plan(scene, &sim);
        println!("output: {}", out_dir.display());
    }
    match sim.run() {
        Ok(s) => {
            let unit = if sim.parts.iter().any(|p| p.stages() > 0) {
                "cell-updates/s"
            } else {
                "particle-steps/s"
            };
            println!(
                "done: t = {:.6e} s in {} steps, {:.2} s wall, {:.3e} {unit}, {} frames",
                s.time,
                s.steps,
                s.wall.as_secs_f64(),
                s.item_steps as f64 / s.wall.as_secs_f64().max(1e-9),
                s.frames
            );
            println!("wall time per phase:");
            let total = s.wall.as_secs_f64().max(1e-9);
            for (name, d) in s.timers.rows() {
                println!(
                    "  {name:<20} {:>9.3} s  {:>5.1} %",
                    d.as_secs_f64(),
                    100.0 * d.as_secs_f64() / total
                );
            }
            println!(
                "output: {}/frames.pvd (open in ParaView), probes.csv, globals.csv",
                out_dir.display()
            );
            Ok(())
        }
        Err(e) => Err(e.into()),
    }
}
