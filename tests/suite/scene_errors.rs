//! Bad scenes: each class of mistake is an error (never a panic) at the right line and column,
//! naming the key and saying how to fix it.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::process::Command;

use rupture::scene::{self, SceneError};

use super::common;

/// A valid 2-D scene; each test breaks one thing in it.
const BASE: &str = r#"[run]
dimension = 2
end_time = 0.01
cfl = 0.25
output_interval = 0.005

[sph]
spacing = 0.01
kernel = "cubic_spline"
smoothing_ratio = 1.3

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 20.0
eos = "linear"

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

/// `BASE` with `old` (which must occur exactly once) replaced by `new`.
fn edit(old: &str, new: &str) -> String {
    assert_eq!(
        BASE.matches(old).count(),
        1,
        "`{old}` must occur once in BASE"
    );
    BASE.replacen(old, new, 1)
}

/// 1-based line and column (in characters) of the only occurrence of `needle` in `text`.
fn pos(text: &str, needle: &str) -> (usize, usize) {
    assert_eq!(
        text.matches(needle).count(),
        1,
        "`{needle}` must occur once in the scene text"
    );
    let at = text.find(needle).unwrap();
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
    (line, col)
}

/// The error of parsing `text` with `overrides`; fails the test on success or on a panic.
fn parse_err(text: &str, overrides: &[&str]) -> SceneError {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match catch_unwind(AssertUnwindSafe(|| scene::parse("bad.toml", text, &set))) {
        Ok(Ok(_)) => panic!("the scene was accepted:\n{text}\noverrides: {overrides:?}"),
        Ok(Err(e)) => e,
        Err(_) => panic!("parsing panicked instead of returning an error:\n{text}"),
    }
}

/// Checks position, key path (as displayed), that `words` appear in the message and that the
/// fix says something.
#[track_caller]
fn check(e: &SceneError, at: (usize, usize), path: &str, words: &[&str]) {
    let shown = e.to_string();
    assert_eq!((e.line, e.col), at, "wrong position:\n{shown}");
    assert_eq!(e.file, "bad.toml", "{shown}");
    assert_eq!(
        e.path.as_ref().map(|p| p.to_string()).as_deref(),
        Some(path),
        "wrong key path:\n{shown}"
    );
    assert!(
        shown.starts_with(&format!("bad.toml:{}:{}: {path}: ", at.0, at.1)),
        "the message must start with file:line:col: path:\n{shown}"
    );
    for w in words {
        assert!(
            shown.contains(w),
            "the message should mention `{w}`:\n{shown}"
        );
    }
    assert!(!e.fix.trim().is_empty(), "no fix given:\n{shown}");
    assert!(shown.contains("\n  fix: "), "{shown}");
    assert!(e.from_override.is_none(), "not from --set:\n{shown}");
}

#[test]
fn base_scene_is_valid() {
    scene::parse("bad.toml", BASE, &[]).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn toml_syntax_error() {
    let text = edit("density = 1000.0\n", "density = 1000.0 kg/m3\n");
    let e = parse_err(&text, &[]);
    let shown = e.to_string();
    // toml reads the rest of the line as an unquoted string: the whole value is at fault.
    assert_eq!((e.line, e.col), pos(&text, "1000.0 kg/m3"), "{shown}");
    assert!(e.path.is_none(), "{shown}");
    assert!(shown.contains("TOML"), "{shown}");
    assert!(!e.fix.trim().is_empty(), "{shown}");

    let text = edit("name = \"water\"", "name = \"water");
    let e = parse_err(&text, &[]);
    // The closing quote is missing at the end of the line.
    let (line, col) = pos(&text, "name = \"water\n");
    assert_eq!((e.line, e.col), (line, col + "name = \"water".len()), "{e}");

    // Columns count characters, not bytes.
    let text = edit("name = \"water\"", "name = \"eau été\" x");
    let e = parse_err(&text, &[]);
    assert_eq!((e.line, e.col), pos(&text, "x\n"), "{e}");

    let text = edit("[[part]]\nname = \"tank\"", "[[part]\nname = \"tank\"");
    let e = parse_err(&text, &[]);
    let (line, col) = pos(&text, "[[part]\n");
    assert_eq!((e.line, e.col), (line, col + "[[part]".len()), "{e}");
}

#[test]
fn unknown_top_level_table() {
    let text = format!("{BASE}\n[solver]\nsteps = 10\n");
    let e = parse_err(&text, &[]);
    let (line, col) = pos(&text, "solver");
    check(&e, (line, col), "solver", &["unknown table `solver`"]);
    // The fix lists the tables a scene may have.
    assert!(e.fix.contains("material") && e.fix.contains("part"), "{e}");
}

#[test]
fn unknown_key_in_run() {
    let text = edit("cfl = 0.25\n", "cfl = 0.25\nend_tme = 2.0\n");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "end_tme"), "run.end_tme", &["end_tme"]);
}

#[test]
fn unknown_key_in_material() {
    let text = edit("density = 1000.0", "densty = 1000.0");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "densty"), "material[0].densty", &["densty"]);
}

#[test]
fn unknown_key_in_part() {
    let text = edit(
        "hydrostatic = true\n",
        "hydrostatic = true\ndensty = 1000.0\n",
    );
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "densty"), "part[0].densty", &["densty"]);
}

#[test]
fn wrong_type() {
    let text = edit("density = 1000.0", "density = \"heavy\"");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "density = "),
        "material[0].density",
        &["heavy"],
    );
}

#[test]
fn unknown_kernel() {
    let text = edit("kernel = \"cubic_spline\"", "kernel = \"gauss\"");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "kernel"),
        "sph.kernel",
        &["gauss", "cubic_spline", "wendland_c2"],
    );
}

#[test]
fn unknown_eos() {
    let text = edit("eos = \"linear\"", "eos = \"ideal\"");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "eos"),
        "material[0].eos",
        &["ideal", "linear", "tait"],
    );
}

#[test]
fn unknown_part_kind() {
    let text = edit("kind = \"walls\"", "kind = \"rigid\"");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "kind = \"rigid\""),
        "part[1].kind",
        &["rigid"],
    );
    assert!(e.fix.contains("sph") && e.fix.contains("walls"), "{e}");
}

#[test]
fn missing_required_key() {
    let text = edit("sound_speed = 20.0\n", "");
    let e = parse_err(&text, &[]);
    // The key is absent, so the error points at its table's header.
    check(
        &e,
        pos(&text, "[[material]]"),
        "material[0]",
        &["sound_speed"],
    );
}

#[test]
fn negative_density() {
    let text = edit("density = 1000.0", "density = -1000.0");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "density = "),
        "material[0].density",
        &["-1000", "positive"],
    );
}

#[test]
fn smoothing_length_not_positive() {
    let text = edit("smoothing_ratio = 1.3", "smoothing_ratio = 0");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "smoothing_ratio"),
        "sph.smoothing_ratio",
        &["h/dx = 0"],
    );

    let text = edit("spacing = 0.01", "spacing = -1");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "spacing"), "sph.spacing", &["positive"]);
}

#[test]
fn sound_speed_not_positive() {
    let text = edit("sound_speed = 20.0", "sound_speed = 0");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "sound_speed"),
        "material[0].sound_speed",
        &["positive"],
    );
}

#[test]
fn empty_region() {
    // max ≤ min along y: the error points at the offending component.
    let text = edit("max = [0.2, 0.2]", "max = [0.2, 0.0]");
    let e = parse_err(&text, &[]);
    let (line, col) = pos(&text, "0.0] }");
    check(&e, (line, col), "part[0].region.box.max[1]", &["empty box"]);

    // Thinner than one spacing: holds no particle.
    let text = edit("max = [0.2, 0.2]", "max = [0.2, 0.005]");
    let e = parse_err(&text, &[]);
    let (line, _) = pos(&text, "region.box");
    let col = pos(&text, "box =").1;
    check(
        &e,
        (line, col),
        "part[0].region.box",
        &["thinner than one particle spacing"],
    );
}

#[test]
fn missing_material() {
    let text = edit("material = \"water\"", "material = \"honey\"");
    let text = format!(
        "{text}\n[[material]]\nname = \"glycerol\"\nkind = \"liquid\"\ndensity = 1260.0\n\
         sound_speed = 20.0\n"
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "material = \"honey\""),
        "part[0].material",
        &["honey"],
    );
    assert!(
        e.fix.contains("water") && e.fix.contains("glycerol"),
        "the fix must list the known materials:\n{e}"
    );
}

#[test]
fn cfl_above_stable_limit() {
    let text = edit("cfl = 0.25", "cfl = 0.9");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "cfl"), "run.cfl", &["0.9", "stable"]);
}

#[test]
fn vectors_with_wrong_length() {
    let text = edit(
        "acceleration = [0.0, -9.81]",
        "acceleration = [0.0, -9.81, 0.0]",
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "acceleration"),
        "interaction[0].acceleration",
        &["3 components", "2-D"],
    );

    let text = edit("min = [0.0, 0.0], max = [0.2", "min = [0.0], max = [0.2");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "min = [0.0],"),
        "part[0].region.box.min",
        &["1 component", "2-D"],
    );

    let text = edit(
        "hydrostatic = true\n",
        "hydrostatic = true\nvelocity = [1.0]\n",
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "velocity"),
        "part[0].velocity",
        &["1 component", "2-D"],
    );
}

#[test]
fn hydrostatic_without_gravity() {
    let text = edit(
        "[[interaction]]\nkind = \"gravity\"\nacceleration = [0.0, -9.81]\n",
        "",
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "hydrostatic"),
        "part[0].hydrostatic",
        &["gravity"],
    );
}

#[test]
fn bad_value_from_override() {
    // An impossible value: placed at the key it replaces, attributed to the command line.
    let spec = "material[0].density=-5.0";
    let e = parse_err(BASE, &[spec]);
    let shown = e.to_string();
    assert_eq!((e.line, e.col), pos(BASE, "density = "), "{shown}");
    assert_eq!(e.from_override.as_deref(), Some(spec), "{shown}");
    assert!(shown.contains("material[0].density"), "{shown}");
    assert!(
        shown.contains("command line") && shown.contains(spec),
        "{shown}"
    );
    assert!(!e.fix.trim().is_empty(), "{shown}");

    // A value of the wrong kind, given for a key the file does not have.
    let spec = "sph.kernel=gauss";
    let text = edit("kernel = \"cubic_spline\"\n", "");
    let e = parse_err(&text, &[spec]);
    let shown = e.to_string();
    assert_eq!(e.from_override.as_deref(), Some(spec), "{shown}");
    assert!(
        shown.contains("sph.kernel") && shown.contains("gauss") && shown.contains("command line"),
        "{shown}"
    );
    // No line of the file holds the value: the error points at the table it goes in.
    assert_eq!((e.line, e.col), pos(&text, "sph]"), "{shown}");

    // An override that is itself fine does not blame the command line for a file error.
    let text = edit("cfl = 0.25", "cfl = 0.9");
    let e = parse_err(&text, &["run.end_time=0.02"]);
    assert!(e.from_override.is_none(), "{e}");
}

#[test]
fn malformed_override() {
    let e = parse_err(BASE, &["run.end_time"]);
    let shown = e.to_string();
    // Not about the file: the command line is named instead.
    assert_eq!(e.file, "--set", "{shown}");
    assert!(
        shown.contains("run.end_time") && shown.contains("no `=`"),
        "{shown}"
    );
    assert!(e.fix.contains("--set KEY=VALUE"), "{shown}");
    assert!(!e.fix.trim().is_empty(), "{shown}");

    // Array elements that do not exist cannot be created.
    let e = parse_err(BASE, &["material[3].density=1.0"]);
    assert!(e.to_string().contains("material"), "{e}");
}

#[test]
fn missing_file() {
    let dir = common::tempdir();
    let path = dir.path().join("no_such_scene.toml");
    let e = scene::load(&path, &[]).expect_err("a missing file must be an error");
    let shown = e.to_string();
    assert!(shown.contains("no_such_scene.toml"), "{shown}");
    assert!(shown.contains("cannot read"), "{shown}");
    assert!(!e.fix.trim().is_empty(), "{shown}");
}

#[test]
fn check_command_reports_position_without_panicking() {
    let dir = common::tempdir();
    let path = dir.path().join("bad_scene.toml");
    let text = edit("density = 1000.0", "density = -1000.0");
    std::fs::write(&path, &text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rupture"))
        .arg("check")
        .arg(&path)
        .output()
        .expect("running rupture");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a bad scene must fail:\n{stderr}");
    let (line, col) = pos(&text, "density = ");
    let want = format!("{}:{line}:{col}:", path.display());
    assert!(stderr.contains(&want), "expected `{want}` in:\n{stderr}");
    assert!(stderr.contains("fix:"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// A valid 3-D scene with a PD membrane; the peri tests break one thing in it.
const PERI: &str = r#"[run]
dimension = 3
end_time = 1.0e-4
output_interval = 1.0e-5

[[material]]
name = "steel"
kind = "peri"
density = 7860.0
young = 200e9
fracture_energy = 5.0e4

[[part]]
name = "membrane"
kind = "peri"
material = "steel"
thickness = 1.0e-3
lattice.rectangle = { origin = [0.0, 0.0, 0.1], size = [0.05, 0.05], spacing = 2.5e-3 }
horizon = 3.0
boundary = "clamped"
pressure = { value = 1.0e6 }

[[probe]]
name = "rupture"
kind = "rupture"
part = "membrane"
"#;

fn peri_edit(old: &str, new: &str) -> String {
    assert_eq!(
        PERI.matches(old).count(),
        1,
        "`{old}` must occur once in PERI"
    );
    PERI.replacen(old, new, 1)
}

#[test]
fn peri_scene_is_valid() {
    scene::parse("bad.toml", PERI, &[]).unwrap_or_else(|e| panic!("{e}"));
}

/// Bond-based PD fixes ν = 1/3: any other Poisson's ratio is refused where it is written.
#[test]
fn peri_poisson_other_than_one_third() {
    let text = peri_edit("young = 200e9", "young = 200e9\npoisson = 0.3");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "poisson"),
        "material[0].poisson",
        &["0.3", "1/3"],
    );
    let ok = peri_edit("young = 200e9", "young = 200e9\npoisson = 0.3333");
    scene::parse("bad.toml", &ok, &[]).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn peri_bad_values() {
    let text = peri_edit("fracture_energy = 5.0e4", "fracture_energy = -1.0");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "fracture_energy"),
        "material[0].fracture_energy",
        &["positive"],
    );

    let text = peri_edit("horizon = 3.0", "horizon = 1.0");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "horizon"), "part[0].horizon", &["outside"]);

    let text = peri_edit("thickness = 1.0e-3", "thickness = 0.0");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "thickness"),
        "part[0].thickness",
        &["positive"],
    );

    let text = peri_edit("spacing = 2.5e-3", "spacing = 0.03");
    let e = parse_err(&text, &[]);
    let (line, _) = pos(&text, "lattice.rectangle");
    check(
        &e,
        (line, pos(&text, "[0.05, 0.05]").1 + 1),
        "part[0].lattice.rectangle.size[0]",
        &["two spacings"],
    );

    let text = peri_edit("boundary = \"clamped\"", "boundary = \"glued\"");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "boundary"), "part[0].boundary", &["glued"]);
}

#[test]
fn peri_lattice_and_references() {
    // Both lattices given.
    let text = peri_edit(
        "horizon = 3.0",
        "lattice.disc = { centre = [0.0, 0.0, 0.0], radius = 0.1, spacing = 0.01 }\nhorizon = 3.0",
    );
    let e = parse_err(&text, &[]);
    let (line, _) = pos(&text, "lattice.rectangle");
    check(&e, (line, 1), "part[0].lattice", &["exactly one"]);

    // A peri part naming a liquid.
    let text = format!(
        "{}\n[[material]]\nname = \"water\"\nkind = \"liquid\"\ndensity = 1000.0\nsound_speed = 1450.0\n",
        peri_edit("material = \"steel\"", "material = \"water\"")
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "material = \"water\""),
        "part[0].material",
        &["not a peridynamic solid"],
    );

    // The rupture probe names a part that is neither a shell nor a peri part.
    let text = peri_edit("part = \"membrane\"", "part = \"plate\"");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "part = \"plate\""),
        "probe[0].part",
        &["no shell or peri part named `plate`"],
    );

    // A peri part in a 2-D scene.
    let text = peri_edit("dimension = 3", "dimension = 2");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "[[part]]"), "part[0]", &["3-D"]);
}

/// A valid 3-D PD box with a fixed set, a moving set, a body force and a set force.
const PERI_BOX: &str = r#"[run]
dimension = 3
end_time = 1.0e-5
output_interval = 1.0e-5

[[material]]
name = "solid"
kind = "peri"
density = 1000.0
young = 1.0e9
poisson = 0.25

[[part]]
name = "bar"
kind = "peri"
material = "solid"
lattice.box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.005, 0.005], spacing = 1.0e-3 }
body_force = [0.0, 0.0, -1.0e4]

[[part.fixed]]
box = { min = [0.0, 0.0, 0.0], max = [0.003, 0.005, 0.005] }

[[part.fixed]]
box = { min = [0.019, 0.0, 0.0], max = [0.02, 0.005, 0.005] }
velocity = [0.1, 0.0, 0.0]

[[part.traction]]
nodes = { box = { min = [0.01, 0.0, 0.0], max = [0.011, 0.005, 0.005] } }
force = [0.0, 1.0, 0.0]
"#;

fn box_edit(old: &str, new: &str) -> String {
    assert_eq!(
        PERI_BOX.matches(old).count(),
        1,
        "`{old}` must occur once in PERI_BOX"
    );
    PERI_BOX.replacen(old, new, 1)
}

#[test]
fn peri_box_scene_is_valid() {
    scene::parse("bad.toml", PERI_BOX, &[]).unwrap_or_else(|e| panic!("{e}"));
}

/// A box is 3-D bond-based PD, ν = 1/4: a material written with the membrane's 1/3 is refused
/// at its `poisson`, naming the part.
#[test]
fn peri_box_poisson_must_be_one_quarter() {
    let text = box_edit("poisson = 0.25", "poisson = 0.3333");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "poisson"),
        "material[0].poisson",
        &["1/4", "`bar`"],
    );
}

#[test]
fn peri_box_bad_keys() {
    let text = box_edit(
        "material = \"solid\"",
        "material = \"solid\"\nthickness = 1.0e-3",
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "thickness"),
        "part[0].thickness",
        &["no thickness"],
    );

    let text = box_edit(
        "material = \"solid\"",
        "material = \"solid\"\nboundary = \"clamped\"",
    );
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "boundary"), "part[0].boundary", &["no edge"]);

    let text = box_edit(
        "body_force = [0.0, 0.0, -1.0e4]",
        "body_force = [0.0, -1.0e4]",
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "body_force"),
        "part[0].body_force",
        &["2 components"],
    );

    let text = box_edit("force = [0.0, 1.0, 0.0]", "force = [1.0]");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "force = [1.0]"),
        "part[0].traction[0].force",
        &["1 components"],
    );

    // A fixed set outside the lattice holds no particle.
    let text = box_edit(
        "box = { min = [0.0, 0.0, 0.0], max = [0.003, 0.005, 0.005] }",
        "box = { min = [0.1, 0.0, 0.0], max = [0.2, 0.005, 0.005] }",
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "box = { min = [0.1"),
        "part[0].fixed[0].box",
        &["no particle"],
    );

    // An empty box.
    let text = box_edit(
        "max = [0.02, 0.005, 0.005], spacing",
        "max = [0.02, 0.0, 0.005], spacing",
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        (
            pos(&text, "lattice.box").0,
            pos(&text, "0.0, 0.005], spacing").1,
        ),
        "part[0].lattice.box.max[1]",
        &["empty box"],
    );

    // A box has no facets to contact.
    let text = format!(
        "{PERI_BOX}\n[[interaction]]\nkind = \"contact\"\nmethod = \"lagrange\"\nbetween = [\"water\", \"bar\"]\n\n[sph]\nspacing = 1.0e-3\n\n[[material]]\nname = \"w\"\nkind = \"liquid\"\ndensity = 1000.0\nsound_speed = 100.0\n\n[[part]]\nname = \"water\"\nkind = \"sph\"\nmaterial = \"w\"\nregion = {{ box = {{ min = [0.0, 0.0, 0.01], max = [0.01, 0.01, 0.02] }} }}\n"
    );
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "\"bar\"]"),
        "interaction[0].between[1]",
        &["no facets"],
    );

    // A membrane needs its boundary.
    let text = peri_edit("boundary = \"clamped\"\n", "");
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "[[part]]"), "part[0]", &["boundary"]);
}

#[test]
fn outflow_faces_are_checked() {
    let text = edit("cfl = 0.25\n", "cfl = 0.25\noutflow = [\"+y\", \"+z\"]\n");
    let e = parse_err(&text, &[]);
    check(
        &e,
        pos(&text, "\"+z\""),
        "run.outflow[1]",
        &["\"+z\"", "2-D"],
    );

    let text = edit("cfl = 0.25\n", "cfl = 0.25\noutflow = [\"+y\", \"+y\"]\n");
    let e = parse_err(&text, &[]);
    let (line, col) = pos(&text, "\"+y\", \"+y\"");
    check(&e, (line, col + 6), "run.outflow[1]", &["twice"]);

    let text = edit(
        "cfl = 0.25\n",
        "cfl = 0.25\ndomain = { min = [-0.1, -0.1], max = [0.5, 0.5] }\nperiodic = [\"x\"]\noutflow = [\"-x\"]\n",
    );
    let e = parse_err(&text, &[]);
    check(&e, pos(&text, "\"-x\""), "run.outflow[0]", &["periodic"]);
}
