//! The driver: clean stops with the offending state written, and results that do not depend
//! on the thread count.

use super::common;
use rupture::sim::RunError;

const SMALL: &[&str] = &["output.vtk=false", "sph.spacing=0.05", "run.end_time=0.1"];

/// A domain that ends inside the tank: the first particle past it stops the run, which
/// names it and writes it (and the whole liquid) to VTK files that the VTK reader opens.
#[test]
fn particle_leaving_the_domain_stops_cleanly() {
    let out = common::tempdir();
    let mut set = SMALL.to_vec();
    set.extend(["run.domain.max=[1.1, 6.0]", "run.end_time=0.5"]);
    let mut sim = common::build_file("inputs/dam_break_2d.toml", &set, out.path());
    match sim.run() {
        Err(RunError::Failed {
            message,
            files,
            time,
            ..
        }) => {
            assert!(message.contains("left the domain"), "{message}");
            assert!(time > 0.0 && time < 0.5);
            assert_eq!(files.len(), 2, "{files:?}");
            let status = std::process::Command::new("python3")
                .arg(common::root().join("tests/read_vtk.py"))
                .args(&files)
                .output()
                .expect("python3 (run scripts/setup.sh)");
            assert!(
                status.status.success(),
                "{}",
                String::from_utf8_lossy(&status.stderr)
            );
            let text = String::from_utf8_lossy(&status.stdout);
            assert!(
                !text.contains("\"points\": 0"),
                "the offending particles are written: {text}"
            );
        }
        other => panic!("expected a failure, got {other:?}"),
    }
    // The series up to the failure are on disk.
    assert!(out.path().join("globals.csv").exists());
}

/// A step floor above the stable step: the run stops at once with the collapse diagnostic.
#[test]
fn step_collapse_stops_cleanly() {
    let out = common::tempdir();
    let mut set = SMALL.to_vec();
    set.push("run.min_dt=1.0");
    let mut sim = common::build_file("inputs/dam_break_2d.toml", &set, out.path());
    match sim.run() {
        Err(RunError::Failed { message, step, .. }) => {
            assert!(message.contains("collapsed"), "{message}");
            assert_eq!(step, 1);
        }
        other => panic!("expected a failure, got {other:?}"),
    }
}

/// Gather loops and fixed-chunk reductions: 1 and 2 worker threads give bit-identical states
/// and energy series.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let out = common::tempdir();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = common::build_file("inputs/dam_break_2d.toml", SMALL, out.path());
            sim.run().expect("runs");
            (sim.parts[0].save(), sim.globals_series.rows().to_vec())
        })
    };
    let (a, ga) = run(1);
    let (b, gb) = run(2);
    assert!(a == b, "states differ between 1 and 2 threads");
    assert_eq!(ga, gb, "globals differ between 1 and 2 threads");
}
