//! Bad input never panics, aborts, hangs or passes silently: the classes of scene errors the
//! fuzzer found (each refused at its key, or at the `--set` that gave it), the memory guard
//! and its estimate, checkpoints that refuse damage and changed physics, scans that survive a
//! crashing point, a closed stdout and I/O errors.

use std::path::Path;
use std::process::{Command, Output, Stdio};

use super::common;
use rupture::scene;

fn load_err(file: &str, set: &[&str]) -> scene::SceneError {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match scene::load(&common::root().join(file), &set) {
        Ok(_) => panic!("{file} with {set:?} was accepted"),
        Err(e) => e,
    }
}

/// The error names `key`, says `what`, is located in the file (line ≥ 1) or names the
/// `--set`, and carries a fix.
#[track_caller]
fn refused(file: &str, set: &[&str], key: &str, what: &str) -> String {
    let e = load_err(file, set);
    let shown = e.to_string();
    assert!(shown.contains(key), "key `{key}` not named:\n{shown}");
    assert!(shown.contains(what), "`{what}` not said:\n{shown}");
    assert!(e.line >= 1 || e.file == "--set", "not located:\n{shown}");
    if let Some(spec) = set.last() {
        assert!(shown.contains(spec), "the --set is not named:\n{shown}");
    }
    assert!(!e.fix.is_empty());
    shown
}

const DAM: &str = "inputs/dam_break_2d.toml";
const PLATE: &str = "inputs/plate_pressure.toml";

#[test]
fn sizes_that_overflowed_are_refused_at_their_key() {
    refused(
        PLATE,
        &["part[0].mesh.rectangle.cells=[1000000000, 1000000000]"],
        "part[0].mesh.rectangle.cells",
        "shell nodes",
    );
    for dx in ["1e-300", "5e-324", "1e-15"] {
        refused(
            DAM,
            &[&format!("sph.spacing={dx}")],
            "part[0].region.box",
            "liquid particles",
        );
    }
    // A 9.2e18 m domain: cells of the neighbour search.
    refused(
        "inputs/acoustic_column.toml",
        &["run.domain.max=[9.2e18, 0.04]"],
        "run.domain",
        "search cells",
    );
    refused(
        DAM,
        &["part[1].layers=1099511627776"],
        "part[1].layers",
        "more than 16",
    );
    refused(
        DAM,
        &["run.threads=1000000"],
        "run.threads",
        "more than 1024",
    );
}

#[test]
fn memory_guard_names_the_figure_and_the_key() {
    let shown = refused(
        DAM,
        &["run.max_memory=1e6"],
        "part[0].region.box",
        "more than 976.6 KiB (run.max_memory)",
    );
    assert!(shown.contains("MiB"), "{shown}");
    // Spacings far below the scene's: refused by the memory available, not attempted.
    // 2e8 particles and 1.6e9 search cells, about 55 GiB: more than this machine has.
    let e = load_err(DAM, &["sph.spacing=1e-4"]);
    assert!(e.to_string().contains("needs about"), "{e}");
}

#[test]
fn intervals_that_hung_are_refused() {
    for key in [
        "run.probe_interval",
        "run.output_interval",
        "run.checkpoint_interval",
    ] {
        refused(DAM, &[&format!("{key}=1e-300")], key, "events");
    }
}

#[test]
fn nonsense_that_passed_is_refused() {
    refused(
        DAM,
        &["material[0].gamma=nan"],
        "material[0].gamma",
        "not a finite",
    );
    refused(
        DAM,
        &["part[0].initial_pressure=nan"],
        "part[0].initial_pressure",
        "not a finite",
    );
    refused(DAM, &["run.end_time=inf"], "run.end_time", "not a finite");
    // Hydrostatic under a zero gravity.
    refused(
        "inputs/hydrostatic_tank_2d.toml",
        &["interaction[0].acceleration=[0.0, 0.0]"],
        "hydrostatic",
        "no gravity",
    );
    let e = scene::parse(
        "only_run.toml",
        "[run]\ndimension = 2\nend_time = 1.0\noutput_interval = 0.1\n",
        &[],
    )
    .expect_err("a scene of [run] alone");
    assert!(e.message.contains("no part"), "{e}");
}

/// Found by the long fuzzer run: numbers each in range whose combination stopped the run at
/// step 0 without a location.
#[test]
fn combinations_that_stopped_at_step_0_are_refused() {
    // A domain that does not hold the liquid: every particle "left" it at step 0.
    refused(
        DAM,
        &["run.domain.max=[-0.0, 6.0]"],
        "run.domain.max[0]",
        "does not hold part `column`",
    );
    // Lengths below a nanometre: a stable step of 0 or inf.
    refused(
        "inputs/circular_membrane.toml",
        &["part[0].mesh.circle.radius=1e-300"],
        "part[0].mesh.circle.radius",
        "outside [1e-9",
    );
    refused(
        "inputs/taylor_green_2d.toml",
        &["part[0].size=[6.283185307179586, 6.283185307179586, 1e-300]"],
        "part[0].size[2]",
        "outside [1e-9",
    );
    // A pressure floor far above the liquid's pressure: a stable step of 0.
    refused(
        DAM,
        &["sph.cavitation_pressure=1e300"],
        "sph.cavitation_pressure",
        "above the starting pressure",
    );
    // Re = 5e-324: U L / Re overflows to an infinite viscosity.
    refused(
        "inputs/turbulent_channel.toml",
        &["part[0].reynolds.value=5e-324"],
        "part[0].reynolds.value",
        "not a finite positive",
    );
}

/// The step count is refused from the scene's numbers, before any particle is made: a step
/// bound of cfl h / c0 for the dam break's 20 mm particles against an end time of 1e9 s.
#[test]
fn too_many_steps_are_refused_before_the_build() {
    let shown = refused(
        DAM,
        &[
            "run.output_interval=1e8",
            "run.probe_interval=1e8",
            "run.end_time=1e9",
        ],
        "run.end_time",
        "at least",
    );
    assert!(shown.contains("sph.spacing"), "{shown}");
    // A grid fluid: the diffusive bound of the channel's cells.
    refused(
        "inputs/turbulent_channel.toml",
        &[
            "run.output_interval=1e8",
            "run.probe_interval=1e8",
            "run.checkpoint_interval=1e8",
            "run.end_time=1e9",
        ],
        "run.end_time",
        "part[0].cells",
    );
}

#[test]
fn duplicate_interactions_are_refused() {
    let text = std::fs::read_to_string(common::root().join(DAM)).unwrap();
    let twice =
        format!("{text}\n[[interaction]]\nkind = \"gravity\"\nacceleration = [0.0, -9.81]\n");
    let e = scene::parse("dam.toml", &twice, &[]).expect_err("two gravities");
    assert!(
        e.to_string().contains("interaction[1]") && e.message.contains("second gravity"),
        "{e}"
    );
    let text =
        std::fs::read_to_string(common::root().join("inputs/membrane_rupture.toml")).unwrap();
    let start = text.find("kind = \"contact\"").expect("a contact");
    let block = &text[start..];
    let end = block.find("\n[").unwrap_or(block.len());
    let twice = format!("{text}\n[[interaction]]\n{}\n", &block[..end]);
    let e = scene::parse("membrane.toml", &twice, &[]).expect_err("two contacts");
    assert!(e.message.contains("second contact"), "{e}");
}

#[test]
fn locations_of_utf8_and_override_errors() {
    let dir = common::tempdir();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, b"[run]\ndimension = 2\nname = \"caf\xE9\"\n").unwrap();
    let e = scene::load(&file, &[]).expect_err("invalid UTF-8");
    assert_eq!((e.line, e.col), (3, 12), "{e}");
    refused(DAM, &["runn.end_time=1"], "runn", "unknown table");
    let e = load_err(DAM, &["run.end_time=1e999"]);
    assert!(e.to_string().contains("out of the range"), "{e}");
    assert_eq!(e.file, "--set");
}

fn rupture(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rupture"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("running rupture")
}

/// `check` of a scene that fails at its first step writes no file, anywhere.
#[test]
fn check_writes_nothing() {
    let dir = common::tempdir();
    let scene = common::root().join(DAM).display().to_string();
    // A domain that leaves the column outside: the first step fails.
    let out = rupture(
        &[
            "check",
            &scene,
            "--set",
            "run.domain={ min = [5.0, 5.0], max = [6.0, 6.0] }",
        ],
        dir.path(),
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && !stderr.contains("panicked"),
        "{stderr}"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "check wrote {left:?}");
    assert!(!std::env::temp_dir().join("rupture-check").exists());
}

#[test]
fn closed_stdout_is_a_quiet_exit() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rupture"))
        .args(["check", &common::root().join(DAM).display().to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked") && stderr.is_empty(),
        "{stderr}"
    );
}

#[test]
fn io_errors_name_the_path_once() {
    let dir = common::tempdir();
    let blocker = dir.path().join("a_file");
    std::fs::write(&blocker, "x").unwrap();
    let out_dir = blocker.join("out");
    let scene = common::root().join(DAM).display().to_string();
    let out = rupture(
        &[
            "run",
            &scene,
            "-q",
            "--out",
            &out_dir.display().to_string(),
            "--set",
            "run.end_time=0.001",
        ],
        dir.path(),
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches(&*out_dir.display().to_string()).count(),
        1,
        "{stderr}"
    );
    assert_eq!(stderr.matches("Not a directory").count(), 1, "{stderr}");
}

// ---- checkpoints ----

const SMALL: &[&str] = &[
    "output.vtk=false",
    "sph.spacing=0.05",
    "run.end_time=0.01",
    "run.checkpoint_interval=0.005",
];

fn with(extra: &[&'static str]) -> Vec<&'static str> {
    let mut v = SMALL.to_vec();
    v.extend_from_slice(extra);
    v
}

#[test]
fn damaged_checkpoints_are_refused() {
    let dir = common::tempdir();
    let mut a = common::build_file(DAM, SMALL, dir.path());
    a.run().unwrap();
    let good = std::fs::read(dir.path().join("checkpoint.bin")).unwrap();
    let mut b = common::build_file(DAM, SMALL, &dir.path().join("b"));
    let bad = dir.path().join("bad.bin");
    // 60 flips at spread positions (a fixed stride walks the whole file), and a truncation.
    for k in 0..60usize {
        let mut bytes = good.clone();
        let at = (k * 7919 + 13) % bytes.len();
        bytes[at] ^= 1 << (k % 8);
        std::fs::write(&bad, &bytes).unwrap();
        let err = b.restore(&bad).expect_err("a damaged checkpoint");
        let msg = err.to_string();
        assert!(
            msg.contains("checksum") || msg.contains("not a checkpoint"),
            "flip at byte {at}: {msg}"
        );
    }
    std::fs::write(&bad, &good[..good.len() / 2]).unwrap();
    assert!(b.restore(&bad).is_err(), "a truncated checkpoint");
    b.restore(&dir.path().join("checkpoint.bin"))
        .expect("the intact one");
}

#[test]
fn changed_physics_is_refused_unless_allowed() {
    let dir = common::tempdir();
    let mut a = common::build_file(DAM, SMALL, dir.path());
    a.run().unwrap();
    let ck = dir.path().join("checkpoint.bin");
    let mut b = common::build_file(
        DAM,
        &with(&["material[0].density=1100.0"]),
        &dir.path().join("b"),
    );
    let msg = b.restore(&ck).expect_err("another density").to_string();
    assert!(
        msg.contains("material[0].density: 1000.0 in the checkpoint, 1100.0 in the scene"),
        "{msg}"
    );
    b.allow_physics_change = true;
    b.restore(&ck).expect("allowed with the flag");
    // Run control may change without the flag.
    let mut c = common::build_file(
        DAM,
        &with(&["run.end_time=0.02", "run.output_interval=0.01"]),
        &dir.path().join("c"),
    );
    c.restore(&ck).expect("a longer run of the same physics");
}

#[test]
fn restart_removes_temp_files_of_a_killed_run() {
    let dir = common::tempdir();
    let mut a = common::build_file(DAM, SMALL, dir.path());
    a.run().unwrap();
    // A temp file of a process that no longer exists (pid beyond pid_max), and one of ours.
    let stale = dir.path().join(".checkpoint.bin.tmp-4194999-0");
    let ours = dir
        .path()
        .join(format!(".probes.csv.tmp-{}-7", std::process::id()));
    std::fs::write(&stale, "partial").unwrap();
    std::fs::write(&ours, "partial").unwrap();
    let mut b = common::build_file(DAM, SMALL, dir.path());
    b.restore(&dir.path().join("checkpoint.bin")).unwrap();
    assert!(!stale.exists(), "the killed run's temp file is left");
    assert!(ours.exists(), "a live process's temp file was removed");
}

// ---- scans ----

/// A point whose process is killed (as by the out-of-memory killer) is marked failed with
/// the signal; the other points run, results.csv exists before the last point, and
/// `rupture scan` exits with status 1.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: run with cargo test --release"
)]
fn scan_survives_a_killed_point() {
    let dir = common::tempdir();
    let out = dir.path().join("out");
    let scan_path = dir.path().join("scan.toml");
    std::fs::write(
        &scan_path,
        format!(
            "scene = \"{}\"\nparallel = 1\nset = [\"output.vtk=false\", \"run.end_time=0.002\"]\n\
             [[axis]]\nkey = \"material[0].sound_speed\"\nvalues = [80.0, 90.0, 100.0]\n",
            common::root().join("inputs/acoustic_column.toml").display()
        ),
    )
    .unwrap();
    // Point 1 is killed; point 2 saves the results.csv it finds when it starts.
    let wrapper = dir.path().join("rupture-wrapper");
    std::fs::write(
        &wrapper,
        format!(
            "#!/bin/sh\ncase \"$*\" in\n  *sound_speed=90.0*) kill -9 $$ ;;\n  \
             *sound_speed=100.0*) cp {out}/results.csv {dir}/seen.csv ;;\nesac\nexec {exe} \"$@\"\n",
            out = out.display(),
            dir = dir.path().display(),
            exe = env!("CARGO_BIN_EXE_rupture")
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::set_permissions(&wrapper, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mut scan = rupture::scan::Scan::load(&scan_path, Some(&out)).unwrap();
    scan.exe = wrapper;
    assert_eq!(scan.run(false).unwrap(), (3, 1));
    match scan.status(1) {
        rupture::scan::Status::Failed(m) => assert!(m.contains("signal 9"), "{m}"),
        s => panic!("point 1: {s:?}"),
    }
    assert!(matches!(scan.status(2), rupture::scan::Status::Done));
    let seen = std::fs::read_to_string(dir.path().join("seen.csv")).expect("results.csv mid-scan");
    assert!(
        seen.contains(",done,") && seen.contains(",failed,"),
        "{seen}"
    );
    // The command line: the failed point is retried (and fails again) and the exit status is 1.
    let cli = rupture(
        &[
            "scan",
            &scan_path.display().to_string(),
            "--out",
            &out.display().to_string(),
        ],
        dir.path(),
    );
    // The real binary runs point 1 fine: no failure left, status 0.
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    std::fs::write(
        &scan_path,
        format!(
            "scene = \"{}\"\nset = [\"output.vtk=false\", \"run.end_time=0.002\"]\n\
             [[axis]]\nkey = \"run.min_dt\"\nvalues = [1.0]\n",
            common::root().join("inputs/acoustic_column.toml").display()
        ),
    )
    .unwrap();
    let cli = rupture(
        &[
            "scan",
            &scan_path.display().to_string(),
            "--out",
            &dir.path().join("o2").display().to_string(),
        ],
        dir.path(),
    );
    assert_eq!(
        cli.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
}

// ---- the memory estimate ----

/// The estimate `check` and `run` print is within 25 % of the peak resident memory of a short
/// run (a few steps and one frame: the state, the frame buffers, the program) on every ready
/// scene. 25 %: the estimate counts the arrays by their sizes, not the allocator's rounding
/// and the transient buffers of the neighbour search, a few per cent of the state.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: run with cargo test --release"
)]
fn memory_estimate_matches_the_peak() {
    let dir = common::tempdir();
    let inputs = common::root().join("inputs");
    let mut scenes: Vec<_> = std::fs::read_dir(&inputs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    scenes.sort();
    let mib = |text: &str, prefix: &str| -> f64 {
        let line = text
            .lines()
            .find_map(|l| l.trim().strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no `{prefix}` in:\n{text}"));
        line.split_whitespace().next().unwrap().parse().unwrap()
    };
    let mut report = Vec::new();
    for scene in &scenes {
        let name = scene.file_stem().unwrap().to_string_lossy().into_owned();
        // The estimate models SPH, walls, shell, peri and grid parts; other kinds not yet.
        let table: toml::Table = toml::from_str(&std::fs::read_to_string(scene).unwrap()).unwrap();
        let kinds: Vec<String> = table
            .get("part")
            .and_then(|p| p.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|p| p.get("kind").and_then(|k| k.as_str()).map(str::to_string))
                    .collect()
            })
            .unwrap_or_default();
        if let Some(k) = kinds
            .iter()
            .find(|k| !["sph", "walls", "shell", "peri", "grid_fluid"].contains(&k.as_str()))
        {
            report.push(format!("{name}: not estimated (part kind `{k}`)"));
            continue;
        }
        let check = rupture(&["check", &scene.display().to_string()], dir.path());
        let text = String::from_utf8_lossy(&check.stdout).into_owned();
        let dt = mib(&text, "stable step:");
        let out = rupture(
            &[
                "run",
                &scene.display().to_string(),
                "--out",
                &dir.path().join(&name).display().to_string(),
                "--set",
                &format!("run.end_time={:e}", 3.0 * dt),
            ],
            dir.path(),
        );
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let estimate = mib(&text, "memory: about");
        let peak = mib(&text, "peak memory:");
        let off = estimate / peak - 1.0;
        report.push(format!(
            "{name}: estimate {estimate} MiB, peak {peak} MiB ({:+.1} %){}",
            100.0 * off,
            if off.abs() <= 0.25 {
                ""
            } else {
                "  <-- beyond 25 %"
            }
        ));
    }
    let report = report.join("\n");
    eprintln!("{report}");
    assert!(!report.contains("beyond"), "{report}");
}
