//! Fuzzed scenes: a seeded mutator over the ready scenes (inputs/*.toml) and their keys.
//! Every mutated scene must give a clean, located error (`FILE:LINE:COL: ...` or
//! `--set ...`) or a valid build from `rupture check`; no panic, no abort, no hang.
//!
//! `check` runs in a child process, so that an abort (out of memory, stack overflow) is seen
//! as a signal instead of taking the test down, under `ulimit -v` (an allocation the memory
//! guard should have refused then aborts) and with a time limit (a hang is a time-out). The
//! limit the guard works to is `run.max_memory`, given as a `--set` on every case.
//!
//! The CI case count is small; a long run (figures in the README):
//! `RUPTURE_FUZZ_CASES=5000 cargo test --release fuzz_scenes_long -- --ignored --nocapture`
//! (`RUPTURE_FUZZ_SEED` picks another sequence).

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use toml::Value;

use super::common;

/// splitmix64: a small seeded generator, so that a failing case is reproducible from its seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone)]
enum Seg {
    Key(String),
    Index(usize),
}

fn path_text(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Paths of every value below `v` (tables, arrays and scalars), depth first.
fn paths(v: &Value, here: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                here.push(Seg::Key(k.clone()));
                out.push(here.clone());
                paths(x, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                here.push(Seg::Index(i));
                out.push(here.clone());
                paths(x, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut node = v;
    for seg in path {
        node = match (seg, node) {
            (Seg::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Seg::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(node)
}

/// A value meant to break something: extremes, non-finite numbers, wrong types, huge counts.
fn nasty(rng: &mut Rng, old: &Value) -> Value {
    let floats = [
        0.0,
        -0.0,
        -1.0,
        1e-300,
        5e-324,
        1e-15,
        1e-10,
        1e-5,
        1e5,
        1e9,
        9.2e18,
        1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let ints = [
        0i64,
        -1,
        1,
        2,
        100_000,
        1 << 31,
        1 << 32,
        1 << 40,
        1_000_000_000,
        i64::MAX,
    ];
    match (rng.below(10), old) {
        (0..=3, Value::Float(x)) => Value::Float(match rng.below(3) {
            0 => *rng.pick(&floats),
            1 => x * 10f64.powi(rng.below(13) as i32 - 6),
            _ => -x,
        }),
        (0..=3, Value::Integer(n)) => Value::Integer(match rng.below(3) {
            0 => *rng.pick(&ints),
            1 => n.saturating_mul(1 << rng.below(40)),
            _ => -n,
        }),
        (0..=3, Value::Array(a)) if !a.is_empty() => {
            let mut a = a.clone();
            match rng.below(3) {
                0 => {
                    a.pop();
                }
                1 => a.push(a[0].clone()),
                _ => {
                    for x in a.iter_mut() {
                        *x = nasty(rng, x);
                    }
                }
            }
            Value::Array(a)
        }
        (4, _) => Value::Float(*rng.pick(&floats)),
        (5, _) => Value::Integer(*rng.pick(&ints)),
        (6, _) => Value::String(rng.pick(&["", "x", "water", "-x", "nonsense"]).to_string()),
        (7, _) => Value::Boolean(rng.below(2) == 0),
        (8, _) => Value::Array(vec![Value::Integer(1_000_000_000); 2 + rng.below(2)]),
        _ => Value::Array(Vec::new()),
    }
}

/// What a mutated case is: its text and its `--set` overrides.
struct Case {
    text: Vec<u8>,
    set: Vec<String>,
}

fn mutate(rng: &mut Rng, scene: &Value) -> Case {
    let mut v = scene.clone();
    let mut set = Vec::new();
    for _ in 0..1 + rng.below(3) {
        let mut all = Vec::new();
        paths(&v, &mut Vec::new(), &mut all);
        if all.is_empty() {
            break;
        }
        let path = rng.pick(&all).clone();
        match rng.below(8) {
            // Remove a key or an array entry.
            0 => {
                let (last, parent) = path.split_last().expect("non-empty path");
                if let Some(p) = get_mut(&mut v, parent) {
                    match (last, p) {
                        (Seg::Key(k), Value::Table(t)) => {
                            t.remove(k);
                        }
                        (Seg::Index(i), Value::Array(a)) => {
                            a.remove(*i);
                        }
                        _ => {}
                    }
                }
            }
            // Duplicate an array entry ([[part]], [[interaction]], ...).
            1 => {
                let (last, parent) = path.split_last().expect("non-empty path");
                if let (Seg::Index(i), Some(Value::Array(a))) = (last, get_mut(&mut v, parent)) {
                    let copy = a[*i].clone();
                    a.push(copy);
                }
            }
            // The same value change given on the command line instead.
            2 => {
                if let Some(old) = get_mut(&mut v, &path) {
                    let new = nasty(rng, old);
                    set.push(format!("{}={}", path_text(&path), new));
                }
            }
            _ => {
                if let Some(old) = get_mut(&mut v, &path) {
                    *old = nasty(rng, old);
                }
            }
        }
    }
    let mut text = toml::to_string(&v)
        .expect("a TOML value serializes")
        .into_bytes();
    // Now and then a damaged byte: syntax and UTF-8 errors.
    if rng.below(12) == 0 && !text.is_empty() {
        let i = rng.below(text.len());
        text[i] = *rng.pick(&[0xFF, 0xC3, b'[', b'"', b'=', b'\n', 0]);
    }
    Case { text, set }
}

#[derive(Debug, Default)]
struct Tally {
    tried: usize,
    errors: usize,
    accepted: usize,
    panics: usize,
    aborts: usize,
    hangs: usize,
    unlocated: usize,
    /// The first bad cases, to reproduce.
    bad: Vec<String>,
    /// One line per bad case: what, which case, the first line of its error.
    lines: Vec<String>,
}

/// Memory the guard works to in these cases, and the address-space limit of the child: an
/// allocation past what the guard let through aborts.
const MAX_MEMORY: f64 = 1.0e9;
const ULIMIT_KB: u64 = 6_000_000;
const TIME_LIMIT: Duration = Duration::from_secs(30);

/// Whether an error message is located: `FILE:LINE:COL: ` with a line, or `--set ...`.
fn located(stderr: &str) -> bool {
    let Some(first) = stderr.lines().find(|l| l.starts_with("error: ")) else {
        return false;
    };
    let msg = &first["error: ".len()..];
    if msg.starts_with("--set") {
        return true;
    }
    // FILE:LINE:COL: with LINE ≥ 1.
    msg.split(": ").next().is_some_and(|loc| {
        let mut parts = loc.rsplitn(3, ':');
        let col = parts.next().and_then(|c| c.parse::<usize>().ok());
        let line = parts.next().and_then(|l| l.parse::<usize>().ok());
        matches!((line, col), (Some(l), Some(_)) if l >= 1)
    })
}

fn run_case(dir: &Path, n: usize, case: &Case, t: &mut Tally) {
    let file = dir.join(format!("case_{n}.toml"));
    std::fs::write(&file, &case.text).expect("writing a case");
    let mut args = vec![
        "check".to_string(),
        file.display().to_string(),
        "--set".into(),
        format!("run.max_memory={MAX_MEMORY:e}"),
    ];
    for s in &case.set {
        args.push("--set".into());
        args.push(s.clone());
    }
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {ULIMIT_KB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_rupture"))
        .args(&args)
        .env("RAYON_NUM_THREADS", "1")
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting rupture check");
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("waiting for rupture check") {
            break Some(s);
        }
        if started.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut stdout = String::new();
    let mut stderr = String::new();
    if let Some(mut o) = child.stdout.take() {
        let _ = o.read_to_string(&mut stdout);
    }
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut stderr);
    }
    t.tried += 1;
    let what = match status {
        None => {
            t.hangs += 1;
            "hang"
        }
        Some(_) if stderr.contains("panicked") => {
            t.panics += 1;
            "panic"
        }
        Some(s) if s.code().is_none() => {
            t.aborts += 1;
            "abort"
        }
        Some(s) if s.success() && stdout.contains("scene is valid") => {
            t.accepted += 1;
            return;
        }
        Some(s) if s.code() == Some(1) && located(&stderr) => {
            t.errors += 1;
            return;
        }
        Some(_) => {
            t.unlocated += 1;
            "unlocated or unclean error"
        }
    };
    t.lines.push(format!(
        "{what}: case {n}: {}",
        stderr.lines().next().unwrap_or("(no message)")
    ));
    if t.bad.len() < 5 {
        t.bad.push(format!(
            "{what}: case {n}, --set {:?}\n--- scene ---\n{}\n--- stderr ---\n{}",
            case.set,
            String::from_utf8_lossy(&case.text),
            stderr.lines().take(12).collect::<Vec<_>>().join("\n")
        ));
    }
}

fn ready_scenes() -> Vec<(PathBuf, Value)> {
    let dir = common::root().join("inputs");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("inputs/")
        .map(|e| e.expect("an entry of inputs/").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("a ready scene");
            let v: Value = toml::from_str(&text).expect("ready scenes are valid TOML");
            (p, v)
        })
        .collect()
}

fn fuzz(cases: usize, seed: u64) -> Tally {
    let scenes = ready_scenes();
    let dir = common::tempdir();
    let mut rng = Rng(seed);
    let mut t = Tally::default();
    for n in 0..cases {
        let (_, scene) = &scenes[n % scenes.len()];
        let case = mutate(&mut rng, scene);
        run_case(dir.path(), n, &case, &mut t);
    }
    // `check` writes nothing, not even beside the scene.
    let stray: Vec<_> = std::fs::read_dir(dir.path())
        .expect("the case folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with("case_"))
        .collect();
    assert!(stray.is_empty(), "check wrote into its folder: {stray:?}");
    t
}

fn env_or(key: &str, default: u64) -> u64 {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn assert_clean(t: &Tally) {
    eprintln!(
        "fuzz: {} scenes tried, {} clean errors, {} accepted, {} panics, {} aborts, {} hangs, {} unlocated",
        t.tried, t.errors, t.accepted, t.panics, t.aborts, t.hangs, t.unlocated
    );
    assert!(
        t.panics + t.aborts + t.hangs + t.unlocated == 0,
        "{}\n\n{}",
        t.lines.join("\n"),
        t.bad.join("\n\n")
    );
    // The mutator must reach both outcomes, or it tests nothing.
    assert!(t.errors > 0 && t.accepted > 0, "{t:?}");
}

/// 150 cases (about 20 s in release on two cores): every ready scene mutated about ten times.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "release only: run with cargo test --release"
)]
fn fuzz_scenes() {
    let t = fuzz(
        env_or("RUPTURE_FUZZ_CASES", 150) as usize,
        env_or("RUPTURE_FUZZ_SEED", 15),
    );
    assert_clean(&t);
}

/// The long run (figures in the README); see the module comment for the command.
#[test]
#[ignore = "long: RUPTURE_FUZZ_CASES=5000 cargo test --release fuzz_scenes_long -- --ignored"]
fn fuzz_scenes_long() {
    let t = fuzz(
        env_or("RUPTURE_FUZZ_CASES", 5000) as usize,
        env_or("RUPTURE_FUZZ_SEED", 1515),
    );
    assert_clean(&t);
}

#[test]
fn located_errors_are_told_apart() {
    assert!(located(
        "error: a.toml:3:7: run.end_time: -1 must be positive\n"
    ));
    assert!(located("error: --set:0:0: `x`: no `=`\n"));
    assert!(!located("error: a.toml:0:0: not UTF-8\n"));
    assert!(!located(
        "error: the run stopped at t = 0 s (step 0): sph: NaN\n"
    ));
}
