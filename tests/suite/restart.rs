//! Checkpoint and restart: a continued run reaches the same state, bit for bit, as an
//! uninterrupted one.

use std::sync::atomic::Ordering;

use super::common;
use rupture::sim::RunError;

const SCENE: &[&str] = &["output.vtk=false", "sph.spacing=0.05", "run.end_time=0.2"];

fn state(sim: &rupture::sim::Simulation) -> Vec<Vec<u8>> {
    sim.parts.iter().map(|p| p.save()).collect()
}

#[test]
fn restart_from_checkpoint_equals_uninterrupted_run() {
    let dir = common::tempdir();
    let a_dir = dir.path().join("a");
    let mut set = SCENE.to_vec();
    set.push("run.checkpoint_interval=0.12");
    let mut a = common::build_file("inputs/dam_break_2d.toml", &set, &a_dir);
    a.run().expect("uninterrupted run");
    let checkpoint = a_dir.join("checkpoint.bin");
    assert!(
        checkpoint.exists(),
        "a checkpoint was written at t ≥ 0.12 s"
    );

    let b_dir = dir.path().join("b");
    std::fs::create_dir_all(&b_dir).unwrap();
    let mut b = common::build_file("inputs/dam_break_2d.toml", SCENE, &b_dir);
    b.restore(&checkpoint).expect("restore");
    assert!(
        b.time() >= 0.12 && b.time() < 0.2,
        "restored at t = {}",
        b.time()
    );
    b.run().expect("continued run");
    assert_eq!(a.step_count(), b.step_count());
    assert_eq!(a.time(), b.time());
    assert!(
        state(&a) == state(&b),
        "the continued run differs from the uninterrupted one"
    );
    let rows = |s: &rupture::sim::Simulation| s.probe_series.as_ref().unwrap().rows().to_vec();
    assert_eq!(rows(&a), rows(&b), "probe histories differ");
    assert_eq!(
        a.globals_series.rows(),
        b.globals_series.rows(),
        "globals histories differ"
    );
}

/// A probe interval shortened at the restart gives rows at the new interval from the
/// restart on, not only from the old interval's next row (which the checkpoint's clock holds).
#[test]
fn shortened_probe_interval_acts_from_the_restart() {
    let dir = common::tempdir();
    let a_dir = dir.path().join("a");
    let mut set = SCENE.to_vec();
    set.extend(["run.checkpoint_interval=0.12", "run.probe_interval=0.05"]);
    let mut a = common::build_file("inputs/dam_break_2d.toml", &set, &a_dir);
    a.run().expect("first run");
    let mut set = SCENE.to_vec();
    set.push("run.probe_interval=0.005");
    let mut b = common::build_file("inputs/dam_break_2d.toml", &set, &dir.path().join("b"));
    b.restore(&a_dir.join("checkpoint.bin")).expect("restore");
    let t0 = b.time();
    let old_next = (t0 / 0.05).floor() * 0.05 + 0.05;
    assert!(
        old_next - t0 > 0.02,
        "restored at t = {t0}: too close to the old row"
    );
    b.run().expect("continued run");
    let times: Vec<f64> = b
        .probe_series
        .as_ref()
        .unwrap()
        .rows()
        .iter()
        .map(|r| r[0])
        .collect();
    let after: Vec<f64> = times.into_iter().filter(|&t| t > t0).collect();
    // A row is written at the first step at or past its time: within one step of it.
    let bound = 0.005 + 2.0 * b.dt();
    assert!(
        after.first().is_some_and(|&t| t - t0 <= bound),
        "first row after the restart at {t0}: {:?} (the old schedule's at {old_next})",
        after.first()
    );
    assert!(
        after.windows(2).all(|w| w[1] - w[0] <= bound),
        "rows after the restart: {after:?}"
    );
}

/// Ctrl-C sets the interrupt flag: the run stops with a checkpoint, and continuing from it
/// gives the uninterrupted result.
#[test]
fn interrupted_run_continues_to_the_same_result() {
    let dir = common::tempdir();
    let mut reference =
        common::build_file("inputs/dam_break_2d.toml", SCENE, &dir.path().join("ref"));
    reference.run().expect("reference run");

    let cut_dir = dir.path().join("cut");
    let mut cut = common::build_file("inputs/dam_break_2d.toml", SCENE, &cut_dir);
    cut.end_time = 0.07;
    cut.run().expect("first leg");
    cut.end_time = 0.2;
    // The driver checks the flag before every step.
    cut.interrupt.store(true, Ordering::SeqCst);
    let checkpoint = match cut.run() {
        Err(RunError::Interrupted { checkpoint, .. }) => checkpoint,
        other => panic!("expected an interrupt, got {other:?}"),
    };
    let mut resumed = common::build_file("inputs/dam_break_2d.toml", SCENE, &cut_dir);
    resumed.restore(&checkpoint).expect("restore");
    resumed.run().expect("resumed run");
    // The first leg's last step was cut to end at 0.07 s, so the step sequence differs from
    // the reference there; compare against a reference cut the same way instead.
    let mut same = common::build_file("inputs/dam_break_2d.toml", SCENE, &dir.path().join("same"));
    same.end_time = 0.07;
    same.run().unwrap();
    same.end_time = 0.2;
    same.run().unwrap();
    assert!(state(&same) == state(&resumed), "resumed run differs");
    assert!(reference.time() == resumed.time());
}

/// A checkpoint of another scene is refused with a message, not a panic.
#[test]
fn checkpoint_of_another_scene_is_refused() {
    let dir = common::tempdir();
    let mut a = common::build_file(
        "inputs/dam_break_2d.toml",
        &[
            "output.vtk=false",
            "sph.spacing=0.05",
            "run.end_time=0.01",
            "run.checkpoint_interval=0.005",
        ],
        dir.path(),
    );
    a.run().unwrap();
    let mut b = common::build_file(
        "inputs/hydrostatic_tank_2d.toml",
        &["output.vtk=false"],
        &dir.path().join("b"),
    );
    let err = b
        .restore(&dir.path().join("checkpoint.bin"))
        .expect_err("another scene");
    assert!(err.to_string().contains("particles"), "{err}");
}

/// A checkpoint written before `globals.csv` had the `volume.<liquid>` columns (its rows one
/// value short per liquid) restarts with its rows kept, the volumes NaN where they were not
/// recorded, and the later rows those of the uninterrupted run.
#[test]
fn checkpoint_without_volume_columns_keeps_its_globals_rows() {
    use rupture::output::{CsvSeries, read_csv};
    let dir = common::tempdir();
    let mut set = SCENE.to_vec();
    set.push("run.checkpoint_interval=0.12");
    let mut a = common::build_file("inputs/dam_break_2d.toml", &set, &dir.path().join("a"));
    a.run().expect("uninterrupted run");

    // The old checkpoint: the same state, its globals without the volume columns.
    let mut old = common::build_file("inputs/dam_break_2d.toml", SCENE, &dir.path().join("o"));
    old.restore(&dir.path().join("a/checkpoint.bin"))
        .expect("restore");
    let g = &old.globals_series;
    let keep = g
        .header()
        .iter()
        .take_while(|h| !h.starts_with("volume."))
        .count();
    assert_eq!(keep + 1, g.header().len(), "one liquid, its volume last");
    let mut stripped = CsvSeries::with_units(
        (0..keep).map(|k| (g.header()[k].clone(), g.units()[k].clone(), false)),
    );
    for r in g.rows() {
        stripped.push(r[..keep].to_vec()).unwrap();
    }
    let restored_rows = g.rows().len();
    assert!(restored_rows > 0);
    old.globals_series = stripped;
    let old_checkpoint = dir.path().join("old.bin");
    old.write_checkpoint(&old_checkpoint).unwrap();

    let b_dir = dir.path().join("b");
    std::fs::create_dir_all(&b_dir).unwrap();
    let mut b = common::build_file("inputs/dam_break_2d.toml", SCENE, &b_dir);
    b.restore(&old_checkpoint)
        .expect("restore from the old checkpoint");
    b.run().expect("continued run");
    let (ra, rb) = (a.globals_series.rows(), b.globals_series.rows());
    assert_eq!(ra.len(), rb.len(), "rows kept");
    for (k, (x, y)) in ra.iter().zip(rb).enumerate() {
        assert_eq!(x[..keep], y[..keep], "row {k}");
        if k < restored_rows {
            assert!(
                y[keep].is_nan(),
                "row {k}: volume {} not recorded then",
                y[keep]
            );
        } else {
            assert_eq!(x[keep], y[keep], "row {k}");
        }
    }
    // The file reads back, NaN and all.
    let (header, rows) = read_csv(&b_dir.join("globals.csv")).unwrap();
    assert_eq!(header.len(), keep + 1);
    assert_eq!(rows.len(), rb.len());
    assert!(rows[0][keep].is_nan() && rows[rows.len() - 1][keep].is_finite());

    // Rows of any other width are refused, with what to do.
    let mut other = common::build_file("inputs/dam_break_2d.toml", SCENE, &dir.path().join("x"));
    other.restore(&old_checkpoint).unwrap();
    let mut short = CsvSeries::new(other.globals_series.header()[..keep - 1].to_vec());
    for r in other.globals_series.rows() {
        short.push(r[..keep - 1].to_vec()).unwrap();
    }
    other.globals_series = short;
    let bad = dir.path().join("bad.bin");
    other.write_checkpoint(&bad).unwrap();
    let mut c = common::build_file("inputs/dam_break_2d.toml", SCENE, &dir.path().join("c"));
    let err = c.restore(&bad).expect_err("rows of another width");
    assert!(err.to_string().contains("from the start"), "{err}");
}
