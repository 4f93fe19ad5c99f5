//! The command line: every shipped scene checks and runs a few steps; `info` and `check` print
//! what they promise.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use super::common;

fn rupture(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rupture"))
        .args(args)
        .current_dir(common::root())
        .output()
        .expect("running the rupture binary")
}

/// Runs the binary and returns stdout; fails the test on a non-zero exit or a panic.
#[track_caller]
fn rupture_ok(args: &[&std::ffi::OsStr]) -> String {
    let out = rupture(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && !stderr.contains("panicked"),
        "rupture {args:?} failed ({}):\nstdout:\n{stdout}\nstderr:\n{stderr}",
        out.status
    );
    stdout
}

/// Every scene of inputs/, so a new scene is covered without editing this file.
fn input_scenes() -> Vec<PathBuf> {
    let dir = common::root().join("inputs");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    assert!(!scenes.is_empty(), "no scene in {}", dir.display());
    scenes
}

/// The step `rupture check` reports (`stable step: X s`).
fn stable_step(check_stdout: &str) -> f64 {
    let rest = check_stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("stable step:"))
        .unwrap_or_else(|| panic!("no `stable step:` line in:\n{check_stdout}"));
    let value = rest.split_whitespace().next().unwrap_or("");
    let dt: f64 = value
        .parse()
        .unwrap_or_else(|e| panic!("stable step `{value}`: {e}\n{check_stdout}"));
    assert!(dt.is_finite() && dt > 0.0, "stable step {dt}");
    dt
}

fn os(s: &str) -> &std::ffi::OsStr {
    s.as_ref()
}

/// Checks the scene, then runs about five steps of it with frames every two.
fn run_a_few_steps(scene: &Path) {
    let check = rupture_ok(&[os("check"), scene.as_os_str()]);
    let dt = stable_step(&check);
    let out = common::tempdir();
    let end = format!("run.end_time={:e}", 5.0 * dt);
    let every = format!("run.output_interval={:e}", 2.0 * dt);
    rupture_ok(&[
        os("run"),
        scene.as_os_str(),
        os("--out"),
        out.path().as_os_str(),
        os("-q"),
        os("--set"),
        os(&end),
        os("--set"),
        os(&every),
        // A scene may switch frames off; this test wants them.
        os("--set"),
        os("output.vtk=true"),
    ]);
    let name = scene.display();
    assert!(
        out.path().join("frames.pvd").is_file(),
        "{name}: no frames.pvd"
    );
    let globals = out.path().join("globals.csv");
    let text = std::fs::read_to_string(&globals)
        .unwrap_or_else(|e| panic!("{name}: {}: {e}", globals.display()));
    let mut lines = text.lines();
    assert!(
        lines.next().is_some_and(|h| h.starts_with("time [s],")),
        "{name}: {text}"
    );
    let rows: Vec<&str> = lines.filter(|l| !l.trim().is_empty()).collect();
    assert!(!rows.is_empty(), "{name}: globals.csv has no rows");
    for row in rows {
        for v in row.split(',') {
            let x: f64 = v
                .trim()
                .parse()
                .unwrap_or_else(|e| panic!("{name}: `{v}` in globals.csv: {e}"));
            assert!(
                x.is_finite(),
                "{name}: non-finite value in globals.csv:\n{text}"
            );
        }
    }
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: run with cargo test --release"
)]
fn every_input_scene_runs() {
    for scene in input_scenes() {
        run_a_few_steps(&scene);
    }
}

/// A run shorter than its output interval writes one frame, and says so in the singular.
#[test]
fn one_frame_is_counted_in_the_singular() {
    let out = common::tempdir();
    let scene = os("inputs/dam_break_2d.toml");
    let set = |k: &'static str| [os("--set"), os(k)];
    let check = rupture_ok(&[&[os("check"), scene][..], &set("run.end_time=1e-4")].concat());
    assert!(check.contains("(1 frame);"), "{check}");
    let run = rupture_ok(
        &[
            &[os("run"), scene, os("--out"), out.path().as_os_str()][..],
            &set("run.end_time=1e-4"),
            &set("run.output_interval=1.0"),
        ]
        .concat(),
    );
    assert!(run.contains(", 1 frame\n"), "{run}");
    assert!(
        !run.contains("1 frames") && run.contains(" steps, "),
        "{run}"
    );
}

#[test]
fn info_prints_the_version() {
    let stdout = rupture_ok(&[os("info")]);
    assert!(
        stdout.contains(&format!("rupture {}", env!("CARGO_PKG_VERSION"))),
        "{stdout}"
    );
}

#[test]
fn check_prints_the_plan() {
    let stdout = rupture_ok(&[os("check"), os("inputs/dam_break_2d.toml")]);
    for part in ["column", "tank"] {
        let line = stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(part))
            .unwrap_or_else(|| panic!("part `{part}` not listed:\n{stdout}"));
        // `NAME KIND COUNT particles ...`: a positive count before `particles`.
        let words: Vec<&str> = line.split_whitespace().collect();
        let at = words
            .iter()
            .position(|w| *w == "particles")
            .unwrap_or_else(|| panic!("no particle count for `{part}`: {line}"));
        let count: usize = words[at - 1]
            .parse()
            .unwrap_or_else(|e| panic!("particle count of `{part}` in `{line}`: {e}"));
        assert!(count > 0, "{line}");
    }
    assert!(
        stdout
            .lines()
            .any(|l| l.trim_start().starts_with("gravity")),
        "{stdout}"
    );
    stable_step(&stdout);
}

/// The plan speaks the scene's words: the shell's `boundary` and `erosion` as written in the
/// scene, no Rust names of the model's types.
#[test]
fn plan_of_a_shell_uses_scene_words() {
    let stdout = rupture_ok(&[os("check"), os("inputs/plate_pressure.toml")]);
    assert!(
        stdout.contains("boundary = \"clamped\"") && stdout.contains("erosion = \"all_points\""),
        "{stdout}"
    );
    for rust in ["Clamped", "AllPoints", "Never", "MinStep", "Fraction("] {
        assert!(!stdout.contains(rust), "`{rust}` in the plan:\n{stdout}");
    }
}

/// A box that is not a whole number of spacings is filled to round(L/dx) spacings; the plan
/// says so with the size the particles fill (1.61 m at 15 mm: 107 spacings, 1.605 m).
#[test]
fn plan_says_when_a_box_is_rounded_to_the_lattice() {
    let stdout = rupture_ok(&[
        os("check"),
        os("inputs/dam_break_2d.toml"),
        os("--set"),
        os("sph.spacing=0.015"),
        os("--set"),
        os("part[1].tank.max=[1.61, 3.0]"),
    ]);
    let note = stdout
        .lines()
        .find(|l| l.contains("note: `tank`"))
        .unwrap_or_else(|| panic!("no note on the tank:\n{stdout}"));
    assert!(
        note.contains("1.61 × 3 m") && note.contains("1.605 × 3 m"),
        "{note}"
    );
    // The column (1 × 2 m) is a whole number of 15 mm spacings in neither direction either.
    assert!(stdout.contains("note: `column`"), "{stdout}");
    // At the scene's own 20 mm every box fits: no note.
    let stdout = rupture_ok(&[os("check"), os("inputs/dam_break_2d.toml")]);
    assert!(!stdout.contains("note:"), "{stdout}");
}

/// `rupture convergence` runs the levels coarse to fine and writes the table and both plots.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: run with cargo test --release"
)]
fn convergence_writes_table_and_plots() {
    let out = common::tempdir();
    let dir = out.path().to_str().unwrap();
    let stdout = rupture_ok(&[
        os("convergence"),
        os("inputs/dam_break_2d.toml"),
        os("--levels"),
        os("2"),
        os("--out"),
        os(dir),
        os("--set"),
        os("sph.spacing=0.08"),
        os("--set"),
        os("run.end_time=0.2"),
    ]);
    assert!(
        stdout.contains("particles") && stdout.contains("order"),
        "{stdout}"
    );
    let (header, rows) = rupture::output::read_csv(&out.path().join("convergence.csv")).unwrap();
    assert_eq!(
        header,
        ["spacing", "particles", "error", "wall_seconds", "steps"]
    );
    assert_eq!(rows.len(), 2);
    assert!(rows[0][0] > rows[1][0], "coarse level first");
    assert!(
        rows.iter()
            .all(|r| r[2].is_finite() && r[2] > 0.0 && r[3] > 0.0)
    );
    for png in ["convergence.png", "convergence_cost.png"] {
        let bytes = std::fs::read(out.path().join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{png} is not a PNG");
    }
}

/// `rupture convergence --grid` pairs every particle spacing with every element size (the
/// seed's Table 4 layout) and writes the grid's table and plot.
#[test]
fn convergence_grid_writes_the_table_4_layout() {
    let out = common::tempdir();
    let dir = out.path().to_str().unwrap();
    let stdout = rupture_ok(&[
        os("convergence"),
        os("inputs/membrane_rupture.toml"),
        os("--grid"),
        os("centre.z"),
        os("--levels"),
        os("2"),
        os("--out"),
        os(dir),
        os("--set"),
        os("sph.spacing=5e-3"),
        os("--set"),
        os("part.2.mesh.rectangle.cells=[10,10]"),
        os("--set"),
        os("run.end_time=3e-5"),
    ]);
    assert!(
        stdout.contains("Δ element") && stdout.contains("Δ radius") && stdout.contains("wall time"),
        "{stdout}"
    );
    let (header, rows) =
        rupture::output::read_csv(&out.path().join("convergence_grid.csv")).unwrap();
    assert_eq!(header, GRID_COLUMNS);
    assert_eq!(rows.len(), 4, "2 spacings × 2 element sizes");
    assert!(
        rows.iter()
            .all(|r| r[2] > 0.0 && r[3] >= r[2] && r[5] > 0.0),
        "{rows:?}"
    );
    let bytes = std::fs::read(out.path().join("convergence_grid.png")).unwrap();
    assert!(bytes.starts_with(b"\x89PNG"));
}

/// The columns of convergence_grid.csv.
const GRID_COLUMNS: [&str; 7] = [
    "spacing",
    "element",
    "final",
    "peak",
    "first_failure_time",
    "wall_seconds",
    "steps",
];

/// The grid study on the channel with elastic walls (a tiny one: 1 cm particles, a membrane
/// of 4 × 4 and walls of 4 × 4 × 16 elements, 20 µs): the element axis coarsens the membrane's
/// rectangle and the walls' channel together (2 × 2 and 2 × 2 × 8, the membrane's edge still
/// on the walls' nodes for the tie), the text table has the final and the peak value blocks,
/// the changes between successive pairings and the wall times, and the CSV its seven columns.
/// A ratio that leaves a tied mesh's counts fractional is refused before any run.
#[test]
fn convergence_grid_coarsens_the_channel_walls_with_the_membrane() {
    let out = common::tempdir();
    let dir = out.path().to_str().unwrap();
    let args = |ratio: &'static str| {
        [
            "convergence",
            "inputs/membrane_rupture_walls.toml",
            "--grid",
            "centre.z",
            "--levels",
            "2",
            "--ratio",
            ratio,
            "--out",
            dir,
            "--set",
            "sph.spacing=1e-2",
            "--set",
            "part.2.mesh.rectangle.cells=[4,4]",
            "--set",
            "part.3.mesh.channel.cells=[4,4,16]",
            "--set",
            "run.end_time=2e-5",
        ]
        .map(std::ffi::OsStr::new)
    };
    let run = rupture(&args("2"));
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stdout}\n{stderr}");
    for label in [
        "final (at the end time)",
        "peak;",
        "Δ element",
        "Δ radius",
        "relative change to the next coarser element size [%], final / peak",
        "relative change to the next coarser particle radius [%], final / peak",
        "wall time [s]",
    ] {
        assert!(stdout.contains(label), "no `{label}` in:\n{stdout}");
    }
    // Items per run (particles + elements): at the same spacing the finer elements add the
    // membrane's 16 − 4 and the walls' 256 − 64 elements.
    let items: Vec<usize> = stderr
        .lines()
        .filter_map(|l| l.strip_suffix(" items")?.rsplit(' ').next()?.parse().ok())
        .collect();
    assert_eq!(items.len(), 4, "{stderr}");
    assert_eq!(items[2] - items[0], 12 + 192, "{items:?}");
    assert_eq!(items[3] - items[1], 12 + 192, "{items:?}");
    let (header, rows) =
        rupture::output::read_csv(&out.path().join("convergence_grid.csv")).unwrap();
    assert_eq!(header, GRID_COLUMNS);
    assert_eq!(rows.len(), 4);
    // Coarse elements first; 25 mm and 12.5 mm, each with 2 cm and 1 cm particles.
    let sizes: Vec<[f64; 2]> = rows.iter().map(|r| [r[0], r[1]]).collect();
    assert_eq!(
        sizes,
        [
            [2e-2, 2.5e-2],
            [1e-2, 2.5e-2],
            [2e-2, 1.25e-2],
            [1e-2, 1.25e-2]
        ]
    );
    assert!(
        rows.iter()
            .all(|r| r[2] > 0.0 && r[3] >= r[2] && r[4] == -1.0 && r[5] > 0.0 && r[6] > 0.0),
        "{rows:?}"
    );
    let refused = rupture(&args("3"));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("part[2].mesh.rectangle.cells") && stderr.contains("not whole"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// `--diagonal` runs the pairings of equal level and the two neighbours of the finest one:
/// 3 levels (5, 10, 20 mm particles; 8, 4, 2 membrane cells across) give 5 runs, not 9, and
/// the table reports the changes along the diagonal; the pairings left out show `-`.
#[test]
fn convergence_grid_diagonal_runs_the_diagonal_and_the_finest_neighbours() {
    let out = common::tempdir();
    let dir = out.path().to_str().unwrap();
    let stdout = rupture_ok(
        &[
            "convergence",
            "inputs/membrane_rupture_walls.toml",
            "--grid",
            "centre.z",
            "--diagonal",
            "--levels",
            "3",
            "--out",
            dir,
            "--set",
            "sph.spacing=5e-3",
            "--set",
            "part.2.mesh.rectangle.cells=[8,8]",
            "--set",
            "part.3.mesh.channel.cells=[8,8,32]",
            "--set",
            "run.end_time=1e-5",
        ]
        .map(os),
    );
    assert!(stdout.contains("along the diagonal"), "{stdout}");
    let (header, rows) =
        rupture::output::read_csv(&out.path().join("convergence_grid.csv")).unwrap();
    assert_eq!(header, GRID_COLUMNS);
    let sizes: Vec<[f64; 2]> = rows.iter().map(|r| [r[0], r[1]]).collect();
    assert_eq!(
        sizes,
        [
            [2e-2, 2.5e-2],
            [1e-2, 1.25e-2],
            [5e-3, 1.25e-2],
            [1e-2, 6.25e-3],
            [5e-3, 6.25e-3]
        ]
    );
    assert!(
        rows.iter().all(|r| r[2].is_finite() && r[5] > 0.0),
        "{rows:?}"
    );
}

/// `rupture bench --coupled` times the membrane-rupture channel and reports its units.
#[test]
fn bench_coupled_reports_throughput() {
    let stdout = rupture_ok(&[
        os("bench"),
        os("--coupled"),
        os("--particles"),
        os("4000"),
        os("--steps"),
        os("3"),
    ]);
    for unit in ["coupled steps/s", "particle-steps/s", "shell elements"] {
        assert!(stdout.contains(unit), "{stdout}");
    }
}

/// `rupture bench --grid-bed` times the erosion channel's coupled step per phase next to the
/// fluid alone, and its phases (sub-stage parts) stay within the step; a bed too thick for
/// the grid is refused with the range.
#[test]
fn bench_grid_bed_reports_phases() {
    let args = |layers: &'static str| {
        [
            "bench",
            "--grid-bed",
            "--grid-cells",
            "16",
            "8",
            "20",
            "--bed-layers",
            layers,
            "--steps",
            "1",
            "--rounds",
            "2",
        ]
        .map(os)
    };
    let stdout = rupture_ok(&args("5"));
    for word in [
        "fluid-only step",
        "coupled step, tractions read every step",
        "coupled step as the case runs it",
        "coupled / fluid",
        "bond-updates/s",
        "forcing",
        "probes",
        "bed 0.",
        "surface detection",
    ] {
        assert!(stdout.contains(word), "no `{word}` in:\n{stdout}");
    }
    // The mean of the coupled rounds against the phases' sum (their mean over the rounds).
    let line = stdout
        .lines()
        .find(|l| l.contains("tractions read every step:"))
        .unwrap();
    let rounds: Vec<f64> = line
        .split("rounds:")
        .nth(1)
        .unwrap()
        .trim_end_matches(')')
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let mean = rounds.iter().sum::<f64>() / rounds.len() as f64;
    let line = stdout.lines().find(|l| l.contains("(sum")).unwrap();
    let phases: f64 = line
        .split("(sum")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // Rounded to 1 ms in the report.
    assert!(
        rounds.len() == 2 && phases > 0.0 && phases <= mean + 2e-3,
        "{stdout}"
    );
    let out = rupture(&args("15"));
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--bed-layers 15") && stderr.contains("4 to 12"),
        "{stderr}"
    );
}

/// `rupture bench` reports the throughput in the field's units.
#[test]
fn bench_reports_throughput() {
    let stdout = rupture_ok(&[
        os("bench"),
        os("--particles"),
        os("2000"),
        os("--steps"),
        os("2"),
    ]);
    for unit in [
        "particle-steps/s",
        "pair interactions/s",
        "mean neighbours",
        "B/particle",
    ] {
        assert!(stdout.contains(unit), "no `{unit}` in:\n{stdout}");
    }
}

/// `rupture bench --peri` reports the peridynamics throughput.
#[test]
fn bench_peri_reports_bond_updates() {
    let stdout = rupture_ok(&[
        os("bench"),
        os("--peri"),
        os("--peri-particles"),
        os("5000"),
        os("--steps"),
        os("2"),
    ]);
    for unit in [
        "bond-updates/s",
        "particles",
        "bonds",
        "thread",
        "wall time",
    ] {
        assert!(stdout.contains(unit), "no `{unit}` in:\n{stdout}");
    }
    let rate: f64 = stdout
        .lines()
        .find_map(|l| l.trim().strip_prefix("bond-updates/s"))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("no bond-updates/s figure in:\n{stdout}"));
    assert!(rate.is_finite() && rate > 0.0, "{rate}");
}

/// `rupture convergence --case hencky` runs the built-in membrane study coarse to fine: the
/// error falls with dx, and the table and both plots are written.
#[test]
fn convergence_hencky_case_writes_table_and_plots() {
    let out = common::tempdir();
    let dir = out.path().to_str().unwrap();
    let stdout = rupture_ok(&[
        os("convergence"),
        os("--case"),
        os("hencky"),
        os("--levels"),
        os("2"),
        os("--out"),
        os(dir),
    ]);
    assert!(
        stdout.contains("particles") && stdout.contains("order"),
        "{stdout}"
    );
    let (header, rows) = rupture::output::read_csv(&out.path().join("convergence.csv")).unwrap();
    assert_eq!(
        header,
        ["spacing", "horizon", "particles", "error", "wall_seconds"]
    );
    assert_eq!(rows.len(), 2);
    assert!(rows[0][0] > rows[1][0], "coarse level first");
    assert!(
        rows.iter()
            .all(|r| r[3].is_finite() && r[3] > 0.0 && r[4] > 0.0),
        "{rows:?}"
    );
    assert!(rows[1][3] < rows[0][3], "error decreases with dx: {rows:?}");
    for png in ["convergence.png", "convergence_cost.png"] {
        let bytes = std::fs::read(out.path().join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{png} is not a PNG");
    }
}

/// `rupture convergence` wants exactly one of SCENE and --case.
#[test]
fn convergence_wants_a_scene_or_a_case() {
    for args in [
        vec![os("convergence")],
        vec![
            os("convergence"),
            os("inputs/dam_break_2d.toml"),
            os("--case"),
            os("hencky"),
        ],
    ] {
        let out = rupture(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(
            stderr.contains("SCENE") && stderr.contains("--case") && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
}

/// Ctrl-C (SIGINT) stops a run after the current step with a checkpoint and the command that
/// continues it.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: run with cargo test --release"
)]
fn sigint_writes_a_checkpoint() {
    let out = common::tempdir();
    let child = Command::new(env!("CARGO_BIN_EXE_rupture"))
        .args([
            "run",
            "inputs/dam_break_2d.toml",
            "-q",
            "--set",
            "output.vtk=false",
            "--out",
        ])
        .arg(out.path())
        .current_dir(common::root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("start rupture");
    // Long enough for the run to be stepping (the full run takes tens of seconds).
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let result = child.wait_with_output().expect("rupture ends");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        !result.status.success(),
        "an interrupted run exits non-zero"
    );
    assert!(
        stderr.contains("interrupted") && stderr.contains("--restart"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.path().join("checkpoint.bin").exists());
}

/// `rupture convergence` on a shell scene refines the mesh: the error of the clamped plate
/// against Kirchhoff's static deflection falls from 4 × 4 to 10 × 10 elements.
#[test]
fn convergence_refines_a_shell_mesh() {
    let out = common::tempdir();
    let dir = out.path().to_str().unwrap();
    rupture_ok(&[
        os("convergence"),
        os("inputs/plate_pressure_elastic.toml"),
        os("--levels"),
        os("2"),
        os("--ratio"),
        os("2.5"),
        os("--out"),
        os(dir),
        os("--set"),
        os("part[0].mesh.rectangle.cells=[10, 10]"),
    ]);
    let (_, rows) = rupture::output::read_csv(&out.path().join("convergence.csv")).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][1], 16.0, "4 × 4 elements first");
    assert_eq!(rows[1][1], 100.0);
    assert!(
        rows[1][2] < rows[0][2],
        "the error falls with refinement: {rows:?}"
    );
}
