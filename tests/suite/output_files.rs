//! The files a run writes, read back by independent readers: the VTK frames through the real
//! VTK library (tests/read_vtk.py), the CSV series as plain text.

use std::path::Path;
use std::process::Command;

use super::common;

/// A 0.2 m × 0.2 m water block at rest in an open tank; the clock is set per test.
const SCENE: &str = r#"[run]
dimension = 2
end_time = 1.0
output_interval = 1.0

[sph]
spacing = 0.01

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 20.0

[[part]]
name = "block"
kind = "sph"
material = "water"
hydrostatic = true
region.box = { min = [0.0, 0.0], max = [0.2, 0.2] }

[[part]]
name = "tank"
kind = "walls"
tank = { min = [0.0, 0.0], max = [0.4, 0.4] }
open = ["+y"]

[[interaction]]
kind = "gravity"
acceleration = [0.0, -9.81]
"#;

/// The columns globals.csv starts with, in this order.
const GLOBALS: [&str; 7] = [
    "time",
    "step",
    "dt",
    "kinetic",
    "potential",
    "mass",
    "max_pressure",
];

const MASS: usize = 5;
const P_MAX: usize = 6;

const SETUP_HINT: &str = "reading the VTK output back needs python3 with the `vtk` and `numpy` \
                          modules: run scripts/setup.sh";

/// Fails (never skips) when the reader cannot run here.
fn require_python_vtk() {
    match Command::new("python3")
        .args(["-c", "import numpy, vtkmodules.vtkIOXML"])
        .output()
    {
        Err(e) => panic!("{SETUP_HINT} (python3 could not be started: {e})"),
        Ok(o) if !o.status.success() => panic!(
            "{SETUP_HINT} (python3 could not import them:\n{})",
            String::from_utf8_lossy(&o.stderr)
        ),
        Ok(_) => {}
    }
}

/// One JSON object per line of `read_vtk.py PATH`.
fn read_vtk(path: &Path) -> Vec<Json> {
    require_python_vtk();
    let script = common::root().join("tests/read_vtk.py");
    let out = Command::new("python3")
        .arg(&script)
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("{SETUP_HINT} ({e})"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "VTK could not read {} ({}):\n{stderr}\n{stdout}",
        path.display(),
        out.status
    );
    stdout
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| Json::parse(l).unwrap_or_else(|e| panic!("bad JSON from read_vtk.py: {e}\n{l}")))
        .collect()
}

#[test]
fn frames_and_series_read_back() {
    let out = common::tempdir();
    let dir = out.path();

    // About six steps, a frame every two: at least three frames.
    let dt = {
        let mut sim = common::build(SCENE, &[], &dir.join("unused"));
        sim.initialise().unwrap();
        sim.dt()
    };
    let end = format!("run.end_time={:e}", 6.0 * dt);
    let every = format!("run.output_interval={:e}", 2.0 * dt);
    let mut sim = common::build(SCENE, &[&end, &every], dir);
    let summary = sim.run().unwrap_or_else(|e| panic!("{e}"));
    assert!(summary.frames >= 3, "{} frames", summary.frames);
    let n_liquid = sim.item_count();
    assert_eq!(n_liquid, 20 * 20, "a 0.2 m block at 0.01 m spacing");

    // Every file was renamed into place: no temporary file is left.
    let leftovers: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");

    let pvd = dir.join("frames.pvd");
    let pvd_text = std::fs::read_to_string(&pvd).unwrap();
    let frames = read_vtk(&pvd);
    // read_vtk.py exits non-zero if any file fails, and emits one line per <DataSet>.
    assert_eq!(
        frames.len(),
        pvd_text.matches("<DataSet ").count(),
        "{pvd_text}"
    );

    assert_eq!(sim.globals_series.header()[..GLOBALS.len()], GLOBALS);

    let mut last_time = f64::NEG_INFINITY;
    let mut liquid_times = Vec::new();
    let mut wall_files = std::collections::HashSet::new();
    for f in &frames {
        let file = f.str_at("file");
        let time = f.num_at("time");
        assert!(
            time >= last_time,
            "{file}: times must not decrease in the .pvd"
        );
        last_time = time;
        let points = f.num_at("points");
        assert!(points > 0.0, "{file}: no points");
        assert_eq!(
            f.num_at("verts"),
            points,
            "{file}: one vertex cell per point"
        );
        assert_eq!(f.num_at("cells"), points, "{file}: only vertex cells");
        let bounds = f.get("bounds").and_then(Json::array).expect("bounds");
        assert_eq!(
            (bounds[4].num(), bounds[5].num()),
            (Some(0.0), Some(0.0)),
            "{file}: a 2-D scene lies in z = 0"
        );
        let arrays = f.get("arrays").expect("arrays");
        for (name, components) in [("velocity", 3.0), ("density", 1.0), ("pressure", 1.0)] {
            let a = arrays
                .get(name)
                .unwrap_or_else(|| panic!("{file}: no `{name}` array"));
            assert_eq!(a.num_at("components"), components, "{file}: {name}");
            assert_eq!(a.num_at("tuples"), points, "{file}: {name}");
            assert_eq!(a.num_at("nan_count"), 0.0, "{file}: NaN in {name}");
        }
        assert!(arrays.get("id").is_some(), "{file}: no `id` array");

        let base = Path::new(file).file_name().unwrap().to_string_lossy();
        if !base.starts_with("liquid_") {
            assert!(base.starts_with("walls_"), "unexpected frame file {file}");
            assert_eq!(f.num_at("part"), 1.0, "{file}");
            assert_eq!(f.str_at("name"), "walls", "{file}: block name");
            // Extrapolated wall fields change every step: each frame has its own wall file.
            assert!(wall_files.insert(base.to_string()), "{file} listed twice");
            continue;
        }
        assert_eq!(f.num_at("part"), 0.0, "{file}");
        assert_eq!(f.str_at("name"), "liquid", "{file}: block name");
        assert_eq!(
            points, n_liquid as f64,
            "{file}: one point per liquid particle"
        );
        let fluid = arrays.get("fluid").expect("`fluid` array");
        assert_eq!(fluid.num_at("components"), 1.0, "{file}");
        assert_eq!((fluid.num_at("min"), fluid.num_at("max")), (0.0, 0.0));
        let rho = arrays.get("density").unwrap();
        let (lo, hi) = (rho.num_at("min"), rho.num_at("max"));
        assert!(
            900.0 <= lo && lo <= hi && hi <= 1100.0,
            "{file}: density in [{lo}, {hi}]"
        );
        // The highest pressure matches the globals row sampled at the same instant.
        let row = sim
            .globals_series
            .rows()
            .iter()
            .find(|r| r[0] == time)
            .unwrap_or_else(|| panic!("{file}: no globals row at t = {time:e}"));
        let p_max = arrays.get("pressure").unwrap().num_at("max");
        assert!(
            (p_max - row[P_MAX]).abs() <= 1e-12 * row[P_MAX].abs().max(1.0),
            "{file}: max pressure {p_max} in the frame, {} in memory",
            row[P_MAX]
        );
        liquid_times.push(time);
    }
    assert!(liquid_times.len() >= 3, "{liquid_times:?}");
    assert_eq!(liquid_times[0], 0.0);
    assert!(
        liquid_times.windows(2).all(|w| w[0] < w[1]),
        "frame times must increase: {liquid_times:?}"
    );
    assert_eq!(liquid_times.len(), summary.frames);
    assert_eq!(wall_files.len(), summary.frames, "a wall file per frame");

    // globals.csv: the documented columns first (later additions go after them, so scripts
    // indexing columns keep working), a row per sample, mass conserved.
    let text = std::fs::read_to_string(dir.join("globals.csv")).unwrap();
    let mut lines = text.lines();
    let cells: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    // Units in brackets (per metre of depth in 2-D); a count has none.
    assert_eq!(
        cells[..8.min(cells.len())],
        [
            "time [s]",
            "step",
            "dt [s]",
            "kinetic [J/m]",
            "potential [J/m]",
            "mass [kg/m]",
            "max_pressure [Pa]",
            "max_speed [m/s]"
        ],
        "globals.csv header"
    );
    let header: Vec<&str> = cells
        .iter()
        .map(|c| rupture::output::column_name(c))
        .collect();
    assert_eq!(
        header[..GLOBALS.len().min(header.len())],
        GLOBALS,
        "globals.csv header: {header:?}"
    );
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("`{v}` in globals.csv: {e}"))
                })
                .collect()
        })
        .collect();
    assert!(rows.len() >= 3, "{text}");
    // The step number is written as an integer (not 6.9e1).
    for l in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let step = l.split(',').nth(1).unwrap_or("");
        assert!(
            !step.is_empty() && step.bytes().all(|b| b.is_ascii_digit()),
            "step `{step}` in globals.csv"
        );
    }
    assert_eq!(rows.len(), sim.globals_series.rows().len());
    let m0 = rows[0][MASS];
    assert!(m0 > 0.0, "{text}");
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{text}");
        assert!(r.iter().all(|x| x.is_finite()), "{text}");
        assert!(
            (r[MASS] - m0).abs() <= 1e-12 * m0,
            "mass {} at t = {} differs from {m0}",
            r[MASS],
            r[0]
        );
    }
}

/// Just enough JSON for read_vtk.py's lines.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Json {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

impl Json {
    pub(super) fn parse(text: &str) -> Result<Json, String> {
        let mut p = JsonParser {
            s: text.as_bytes(),
            i: 0,
        };
        let v = p.value()?;
        p.ws();
        if p.i != p.s.len() {
            return Err(format!("trailing text at byte {}", p.i));
        }
        Ok(v)
    }

    pub(super) fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Obj(kv) => kv.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    pub(super) fn num(&self) -> Option<f64> {
        match self {
            Json::Num(x) => Some(*x),
            _ => None,
        }
    }

    pub(super) fn array(&self) -> Option<&[Json]> {
        match self {
            Json::Arr(a) => Some(a),
            _ => None,
        }
    }

    #[track_caller]
    pub(super) fn num_at(&self, key: &str) -> f64 {
        self.get(key)
            .and_then(Json::num)
            .unwrap_or_else(|| panic!("no number `{key}` in {self:?}"))
    }

    #[track_caller]
    pub(super) fn str_at(&self, key: &str) -> &str {
        match self.get(key) {
            Some(Json::Str(s)) => s,
            _ => panic!("no string `{key}` in {self:?}"),
        }
    }
}

struct JsonParser<'a> {
    s: &'a [u8],
    i: usize,
}

impl JsonParser<'_> {
    fn ws(&mut self) {
        while self.s.get(self.i).is_some_and(|b| b.is_ascii_whitespace()) {
            self.i += 1;
        }
    }

    fn eat(&mut self, b: u8) -> Result<(), String> {
        self.ws();
        if self.s.get(self.i) == Some(&b) {
            self.i += 1;
            Ok(())
        } else {
            Err(format!("expected `{}` at byte {}", b as char, self.i))
        }
    }

    fn value(&mut self) -> Result<Json, String> {
        self.ws();
        match self.s.get(self.i) {
            Some(b'{') => {
                self.i += 1;
                let mut kv = Vec::new();
                self.ws();
                if self.s.get(self.i) == Some(&b'}') {
                    self.i += 1;
                    return Ok(Json::Obj(kv));
                }
                loop {
                    self.ws();
                    let k = self.string()?;
                    self.eat(b':')?;
                    kv.push((k, self.value()?));
                    self.ws();
                    match self.s.get(self.i) {
                        Some(b',') => self.i += 1,
                        Some(b'}') => {
                            self.i += 1;
                            return Ok(Json::Obj(kv));
                        }
                        _ => return Err(format!("expected `,` or `}}` at byte {}", self.i)),
                    }
                }
            }
            Some(b'[') => {
                self.i += 1;
                let mut items = Vec::new();
                self.ws();
                if self.s.get(self.i) == Some(&b']') {
                    self.i += 1;
                    return Ok(Json::Arr(items));
                }
                loop {
                    items.push(self.value()?);
                    self.ws();
                    match self.s.get(self.i) {
                        Some(b',') => self.i += 1,
                        Some(b']') => {
                            self.i += 1;
                            return Ok(Json::Arr(items));
                        }
                        _ => return Err(format!("expected `,` or `]` at byte {}", self.i)),
                    }
                }
            }
            Some(b'"') => Ok(Json::Str(self.string()?)),
            Some(_) => {
                for (word, v) in [
                    ("true", Json::Bool(true)),
                    ("false", Json::Bool(false)),
                    ("null", Json::Null),
                ] {
                    if self.s[self.i..].starts_with(word.as_bytes()) {
                        self.i += word.len();
                        return Ok(v);
                    }
                }
                let start = self.i;
                while self
                    .s
                    .get(self.i)
                    .is_some_and(|b| b"+-.eE0123456789".contains(b))
                {
                    self.i += 1;
                }
                let t = std::str::from_utf8(&self.s[start..self.i]).unwrap();
                t.parse()
                    .map(Json::Num)
                    .map_err(|e| format!("bad number `{t}` at byte {start}: {e}"))
            }
            None => Err("unexpected end".into()),
        }
    }

    fn hex4(&mut self) -> Result<u32, String> {
        let h = self
            .s
            .get(self.i..self.i + 4)
            .and_then(|h| std::str::from_utf8(h).ok())
            .and_then(|h| u32::from_str_radix(h, 16).ok())
            .ok_or_else(|| format!("bad \\u escape at byte {}", self.i))?;
        self.i += 4;
        Ok(h)
    }

    fn string(&mut self) -> Result<String, String> {
        self.eat(b'"')?;
        let mut out = Vec::new();
        loop {
            let Some(&b) = self.s.get(self.i) else {
                return Err("unclosed string".into());
            };
            self.i += 1;
            match b {
                b'"' => break,
                b'\\' => {
                    let Some(&e) = self.s.get(self.i) else {
                        return Err("unclosed string".into());
                    };
                    self.i += 1;
                    let c = match e {
                        b'"' => '"',
                        b'\\' => '\\',
                        b'/' => '/',
                        b'b' => '\u{8}',
                        b'f' => '\u{c}',
                        b'n' => '\n',
                        b'r' => '\r',
                        b't' => '\t',
                        b'u' => {
                            let hi = self.hex4()?;
                            // A surrogate pair encodes one character beyond the BMP.
                            let code = if (0xD800..0xDC00).contains(&hi)
                                && self.s[self.i..].starts_with(b"\\u")
                            {
                                self.i += 2;
                                let lo = self.hex4()?;
                                0x10000 + ((hi - 0xD800) << 10) + (lo.wrapping_sub(0xDC00) & 0x3FF)
                            } else {
                                hi
                            };
                            char::from_u32(code).unwrap_or('\u{FFFD}')
                        }
                        _ => return Err(format!("bad escape at byte {}", self.i)),
                    };
                    let mut buf = [0; 4];
                    out.extend_from_slice(c.encode_utf8(&mut buf).as_bytes());
                }
                _ => out.push(b),
            }
        }
        String::from_utf8(out).map_err(|e| e.to_string())
    }
}

#[test]
fn json_reader() {
    let v = Json::parse(
        r#"{"file": "a\/b \"c\" \u00e9\ud83d\ude00", "n": -1.5e3, "ok": true, "x": null,
            "a": [1, [], {}], "o": {"k": 2}}"#,
    )
    .unwrap();
    assert_eq!(v.str_at("file"), "a/b \"c\" é😀");
    assert_eq!(v.num_at("n"), -1500.0);
    assert_eq!(v.get("ok"), Some(&Json::Bool(true)));
    assert_eq!(v.get("x"), Some(&Json::Null));
    assert_eq!(v.get("a").and_then(Json::array).map(<[Json]>::len), Some(3));
    assert_eq!(v.get("o").unwrap().num_at("k"), 2.0);
    assert!(Json::parse("{\"a\": 1").is_err());
    assert!(Json::parse("[1, 2] x").is_err());
}

/// A peri part's frames: PolyData with one point and one vertex cell per particle and the
/// fields `displacement`, `velocity` (3 components) and `damage` (in [0, 1]), read back by VTK.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn peri_frames_read_back() {
    let out = common::tempdir();
    let dir = out.path();
    let mut sim = common::build(
        super::peri_part::SQUARE,
        &[
            "run.end_time=3.0e-5",
            "run.output_interval=1.0e-5",
            "output.vtk=true",
        ],
        dir,
    );
    sim.run().unwrap_or_else(|e| panic!("{e}"));
    let n = sim.item_count() as f64;
    let frames = read_vtk(&dir.join("frames.pvd"));
    assert_eq!(frames.len(), 4, "frames at 0, 10, 20, 30 µs");
    for f in &frames {
        let file = f.str_at("file");
        assert!(file.contains("membrane_"), "{file}");
        assert_eq!(f.num_at("points"), n, "{file}: one point per particle");
        assert_eq!(f.num_at("verts"), n, "{file}: one vertex cell per point");
        let arrays = f.get("arrays").expect("arrays");
        for (name, components) in [("displacement", 3.0), ("velocity", 3.0), ("damage", 1.0)] {
            let a = arrays
                .get(name)
                .unwrap_or_else(|| panic!("{file}: no `{name}` array"));
            assert_eq!(a.num_at("components"), components, "{file}: {name}");
            assert_eq!(a.num_at("tuples"), n, "{file}: {name}");
            assert_eq!(a.num_at("nan_count"), 0.0, "{file}: NaN in {name}");
        }
        let d = arrays.get("damage").unwrap();
        assert!(d.num_at("min") >= 0.0 && d.num_at("max") <= 1.0, "{file}");
    }
    // The last frame (30 µs, after the first failure at ≈ 14 µs) shows the damage.
    let d = frames[3].get("arrays").unwrap().get("damage").unwrap();
    assert!(d.num_at("max") >= 0.5, "no damage in the last frame");
}
