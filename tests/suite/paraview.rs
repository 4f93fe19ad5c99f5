//! The output as ParaView 5.11 reads it: `docs/paraview/open_run.py` run by `pvpython` under
//! `xvfb-run` on a small liquid-on-plate scene. Skipped, with a message, where ParaView is not
//! installed (`bash scripts/setup.sh --paraview` installs Debian's `paraview` and `xvfb`).

use std::path::Path;
use std::process::Command;

use super::common;
use super::output_files::Json;

/// A water column on a clamped plate with a cut hole of 2 × 2 elements, three frames.
const SCENE: &str = r#"
[run]
dimension = 3
end_time = 2.0e-3
output_interval = 1.0e-3
domain = { min = [-0.05, -0.05, -0.1], max = [0.15, 0.15, 0.2] }

[sph]
spacing = 0.01
alpha = 0.1

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 14.0

[[material]]
name = "rubber"
kind = "elastic"
density = 1000.0
young = 1.0e6
poisson = 0.3

[[part]]
name = "column"
kind = "sph"
material = "water"
region.box = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.05] }

[[part]]
name = "sides"
kind = "walls"
tank = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.1] }
open = ["-z", "+z"]

[[part]]
name = "plate"
kind = "shell"
material = "rubber"
thickness = 0.01
mesh.rectangle = { origin = [0.0, 0.0, -0.005], size = [0.1, 0.1], cells = [10, 10] }
boundary = "clamped"
holes = [{ min = [0.035, 0.035, -1.0], max = [0.055, 0.055, 1.0] }]

[[interaction]]
kind = "gravity"
acceleration = [0.0, 0.0, -9.81]

[[interaction]]
kind = "contact"
method = "lagrange"
between = ["column", "plate"]
"#;

fn found(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn run_scene(dir: &Path) {
    let scene = dir.join("scene_in.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rupture"))
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(dir.join("run"))
        .arg("-q")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "rupture run failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn paraview_opens_a_run() {
    if !found("pvpython") || !found("xvfb-run") {
        eprintln!(
            "paraview_opens_a_run: SKIPPED: pvpython or xvfb-run not found; \
             `bash scripts/setup.sh --paraview` installs them"
        );
        return;
    }
    let tmp = common::tempdir();
    run_scene(tmp.path());
    let run = tmp.path().join("run");
    let shot = tmp.path().join("view.png");
    let script = common::root().join("docs/paraview/open_run.py");
    // xvfb-run -a occasionally hands ParaView a display that is not ready yet ("bad X server
    // connection"), more often on a loaded machine: that, and only that, is retried.
    let mut tries = 0;
    let out = loop {
        let out = Command::new("xvfb-run")
            .args(["-a", "-s", "-screen 0 1280x1024x24", "pvpython"])
            .arg(&script)
            .arg(&run)
            .arg("--report")
            .arg("--screenshot")
            .arg(&shot)
            .output()
            .unwrap();
        tries += 1;
        let x_failed = String::from_utf8_lossy(&out.stderr).contains("bad X server connection");
        if out.status.success() || !x_failed || tries == 3 {
            break out;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "open_run.py failed:\n{stdout}\n{stderr}"
    );
    let line = stdout
        .lines()
        .rfind(|l| l.starts_with('{'))
        .unwrap_or_else(|| panic!("no report from open_run.py:\n{stdout}\n{stderr}"));
    let report = Json::parse(line).unwrap();
    assert_eq!(report.num_at("times"), 3.0, "{line}");
    let blocks = report.get("blocks").and_then(Json::array).unwrap();
    let names: Vec<&str> = blocks.iter().map(|b| b.str_at("name")).collect();
    assert_eq!(names, ["liquid", "walls", "plate"], "{line}");
    // 10 × 10 × 5 liquid particles; the plate's 11 × 11 nodes and 100 quads, of which the
    // 2 × 2 in the hole are hidden by the ghost flag and still carried by `eroded`.
    assert_eq!(blocks[0].num_at("points"), 500.0, "{line}");
    assert_eq!(blocks[2].num_at("points"), 121.0, "{line}");
    assert_eq!(blocks[2].num_at("cells"), 100.0, "{line}");
    assert_eq!(blocks[2].num_at("hidden_cells"), 4.0, "{line}");
    let arrays = blocks[2].get("arrays").and_then(Json::array).unwrap();
    assert!(
        arrays
            .iter()
            .any(|a| matches!(a, Json::Str(s) if s == "eroded")),
        "{line}"
    );
    let walls = blocks[1].get("arrays").and_then(Json::array).unwrap();
    assert!(
        walls
            .iter()
            .any(|a| matches!(a, Json::Str(s) if s == "pressure")),
        "{line}"
    );
    let png = std::fs::metadata(&shot).map(|m| m.len()).unwrap_or(0);
    assert!(
        png > 10_000,
        "screenshot {} has {png} bytes",
        shot.display()
    );
}
