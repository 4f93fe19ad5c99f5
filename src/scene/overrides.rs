//! Command-line overrides: `--set key.path=value`, applied to the raw TOML table before it
//! is deserialized, so overridden values go through the same validation as file values.

use toml::{Table, Value};

use super::keypath::{KeyPath, Seg};

const EXAMPLE: &str = "expected KEY=VALUE, e.g. run.end_time=0.5";

/// Characters that can only start a TOML value, never a sensible bare string; a parse
/// failure there is a typo worth reporting rather than silently becoming a string.
const TOML_ONLY_START: &[char] = &['[', '{', '"', '\''];

/// Splits `key.path=value` at the first `=` and parses the value as TOML, falling back to a
/// bare string (`part.0.material=diesel`), because shells eat the quotes around strings.
pub fn parse_override(spec: &str) -> Result<(KeyPath, Value), String> {
    let Some((key, rhs)) = spec.split_once('=') else {
        return Err(format!("invalid override `{spec}`: no `=`; {EXAMPLE}"));
    };
    let key = key.trim();
    if key.is_empty() {
        return Err(format!("invalid override `{spec}`: empty key; {EXAMPLE}"));
    }
    let path = KeyPath::parse(key).map_err(|e| format!("invalid override `{spec}`: {e}"))?;
    let rhs = rhs.trim();
    if rhs.is_empty() {
        return Err(format!(
            "invalid override `{spec}`: empty value; {EXAMPLE} (write {key}='\"\"' for an empty string)"
        ));
    }
    // Parsing a one-key document keeps TOML's own value grammar (floats like 1e-3, arrays,
    // inline tables); requiring exactly that one key stops a newline in `rhs` from
    // smuggling in other keys.
    match format!("x = {rhs}").parse::<Table>() {
        Ok(mut doc) if doc.len() == 1 && doc.contains_key("x") => {
            Ok((path, doc.remove("x").expect("checked above")))
        }
        // Rust reads `1e999` as inf, TOML refuses it: a number, but out of range.
        Err(_) if rhs.parse::<f64>().is_ok_and(|x| !x.is_finite()) && !rhs.contains(['i', 'n']) => {
            Err(format!(
                "invalid override `{spec}`: `{rhs}` is out of the range of a 64-bit number (±1.8e308)"
            ))
        }
        Err(e) if rhs.starts_with(TOML_ONLY_START) => Err(format!(
            "invalid override `{spec}`: `{rhs}` is not a valid TOML value: {}",
            e.message()
        )),
        _ => Ok((path, Value::String(rhs.to_string()))),
    }
}

/// Sets `path` in `root` to `value`, creating missing intermediate tables.
///
/// Arrays are never created or extended: an index must already exist. Replacing a table (or
/// an array of tables) with a non-table, or descending below a scalar, is an error, since it
/// would silently discard a whole section of the scene.
pub fn apply(root: &mut Table, path: &KeyPath, value: Value) -> Result<(), String> {
    if path.is_empty() {
        return Err("cannot override the whole scene: the key path is empty".into());
    }
    set_in_table(root, &path.0, 0, path, value)
}

fn set_in_table(
    t: &mut Table,
    segs: &[Seg],
    depth: usize,
    full: &KeyPath,
    value: Value,
) -> Result<(), String> {
    let here = KeyPath(segs[..depth].to_vec());
    let key = match &segs[depth] {
        Seg::Key(k) => k,
        Seg::Index(i) => {
            let what = if here.is_empty() {
                "the scene root".to_string()
            } else {
                format!("`{here}`")
            };
            return Err(format!(
                "cannot set `{full}`: {what} is a table, not an array, so [{i}] does not apply"
            ));
        }
    };
    let last = depth + 1 == segs.len();
    if last {
        if let Some(old) = t.get(key) {
            check_replace(old, &value, full)?;
        }
        t.insert(key.clone(), value);
        return Ok(());
    }
    if !t.contains_key(key) {
        if let Seg::Index(i) = segs[depth + 1] {
            let arr = here.key(key.clone());
            return Err(format!(
                "cannot set `{full}`: `{arr}` does not exist, so there is no element [{i}] \
                 (overrides can only change existing array elements)"
            ));
        }
        t.insert(key.clone(), Value::Table(Table::new()));
    }
    let child = t.get_mut(key).expect("present or just inserted");
    set_in_value(child, segs, depth + 1, full, value)
}

fn set_in_value(
    v: &mut Value,
    segs: &[Seg],
    depth: usize,
    full: &KeyPath,
    value: Value,
) -> Result<(), String> {
    let here = KeyPath(segs[..depth].to_vec());
    match v {
        Value::Table(t) => set_in_table(t, segs, depth, full, value),
        Value::Array(a) => {
            let i = match &segs[depth] {
                Seg::Index(i) => *i,
                Seg::Key(k) => {
                    return Err(format!(
                        "cannot set `{full}`: `{here}` is an array, so it has no key `{k}`; \
                         index it, e.g. `{}`",
                        here.index(0).key(k.clone())
                    ));
                }
            };
            let len = a.len();
            let Some(elem) = a.get_mut(i) else {
                return Err(format!(
                    "cannot set `{full}`: index {i} is out of range, `{here}` has {len} element{} \
                     (overrides can only change existing array elements)",
                    if len == 1 { "" } else { "s" }
                ));
            };
            if depth + 1 == segs.len() {
                check_replace(elem, &value, full)?;
                *elem = value;
                Ok(())
            } else {
                set_in_value(elem, segs, depth + 1, full, value)
            }
        }
        scalar => Err(format!(
            "cannot set `{full}`: `{here}` is {} {} ({scalar}), not a table or array",
            article(scalar.type_str()),
            scalar.type_str()
        )),
    }
}

fn is_array_of_tables(v: &Value) -> bool {
    matches!(v, Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_table))
}

fn check_replace(old: &Value, new: &Value, full: &KeyPath) -> Result<(), String> {
    let clash = (old.is_table() && !new.is_table()) || (is_array_of_tables(old) && !new.is_array());
    if clash {
        let (old_kind, instead) = if old.is_table() {
            ("a table", "one of its keys")
        } else {
            ("an array of tables", "a key of one of its entries")
        };
        return Err(format!(
            "cannot set `{full}`: it is {old_kind}, and replacing it with {} {} would drop \
             all of its entries; set {instead} instead, e.g. `{}`",
            article(new.type_str()),
            new.type_str(),
            example_child(old, full)
        ));
    }
    Ok(())
}

/// A concrete key path below `old`, to show what the user probably meant.
fn example_child(old: &Value, full: &KeyPath) -> String {
    let first_key = |t: &Table| t.keys().next().cloned().unwrap_or_else(|| "KEY".into());
    let child = match old {
        Value::Table(t) => full.key(first_key(t)),
        Value::Array(a) => full.index(0).key(
            a.first()
                .and_then(Value::as_table)
                .map_or_else(|| "KEY".into(), first_key),
        ),
        _ => full.clone(),
    };
    format!("{child}=...")
}

fn article(type_str: &str) -> &'static str {
    if type_str.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = r#"[run]
end_time = 0.5
cfl = 0.25

[[material]]
name = "water"
kind = "liquid"
density = 1000.0

[[material]]
name = "diesel"
kind = "liquid"
density = -900.0

[[part]]
name = "column"
kind = "sph"
material = "water"
region.box = { min = [0.0, 0.0], max = [1.0, 2.0] }
"#;

    fn scene() -> Table {
        SCENE.parse().unwrap()
    }

    fn kp(s: &str) -> KeyPath {
        KeyPath::parse(s).unwrap()
    }

    fn set(root: &mut Table, spec: &str) -> Result<(), String> {
        let (path, value) = parse_override(spec)?;
        apply(root, &path, value)
    }

    #[test]
    fn parse_values() {
        assert_eq!(
            parse_override("run.end_time=1e-3").unwrap(),
            (kp("run.end_time"), Value::Float(1e-3))
        );
        assert_eq!(
            parse_override("part.0.material=diesel").unwrap(),
            (kp("part[0].material"), Value::String("diesel".into()))
        );
        assert_eq!(
            parse_override(r#"sph.kernel="wendland_c2""#).unwrap(),
            (kp("sph.kernel"), Value::String("wendland_c2".into()))
        );
        assert_eq!(
            parse_override("part[0].region.box.max=[1.0,2.0]").unwrap(),
            (
                kp("part[0].region.box.max"),
                Value::Array(vec![Value::Float(1.0), Value::Float(2.0)])
            )
        );
        assert_eq!(parse_override("a=3").unwrap().1, Value::Integer(3));
        assert_eq!(parse_override("a = true").unwrap().1, Value::Boolean(true));
        assert_eq!(
            parse_override("a='x=y'").unwrap().1,
            Value::String("x=y".into())
        );
        // Only the first `=` splits.
        assert_eq!(
            parse_override("a=b=c").unwrap(),
            (kp("a"), Value::String("b=c".into()))
        );
        let (_, t) = parse_override("run={ end_time = 2.0 }").unwrap();
        assert_eq!(t.get("end_time"), Some(&Value::Float(2.0)));
        // Bare strings with spaces or odd characters survive.
        assert_eq!(
            parse_override("name=my run").unwrap().1,
            Value::String("my run".into())
        );
        assert_eq!(
            parse_override("out=./res/a.vtk").unwrap().1,
            Value::String("./res/a.vtk".into())
        );
    }

    #[test]
    fn newline_cannot_inject_keys() {
        let (_, v) = parse_override("a=1\nb = 2").unwrap();
        assert_eq!(v, Value::String("1\nb = 2".into()));
    }

    #[test]
    fn parse_errors_suggest_the_fix() {
        for bad in ["run.end_time", "=0.5", "  =1", "run.end_time="] {
            let e = parse_override(bad).unwrap_err();
            assert!(
                e.contains("expected KEY=VALUE, e.g. run.end_time=0.5"),
                "{bad:?}: {e}"
            );
        }
        assert!(parse_override("a..b=1").unwrap_err().contains("a..b"));
        // Looks like TOML but is broken: report instead of turning it into a string.
        assert!(
            parse_override("x=[1.0, 2.0")
                .unwrap_err()
                .contains("not a valid TOML value")
        );
        assert!(parse_override("x=\"open").is_err());
    }

    #[test]
    fn apply_existing_and_indexed() {
        let mut t = scene();
        set(&mut t, "run.end_time=1e-3").unwrap();
        assert_eq!(t["run"]["end_time"], Value::Float(1e-3));
        set(&mut t, "material.1.density=900.0").unwrap();
        assert_eq!(t["material"][1]["density"], Value::Float(900.0));
        assert_eq!(t["material"][0]["density"], Value::Float(1000.0));
        set(&mut t, "part[0].material=diesel").unwrap();
        assert_eq!(t["part"][0]["material"], Value::String("diesel".into()));
        set(&mut t, "part[0].region.box.max=[3.0,4.0]").unwrap();
        assert_eq!(
            t["part"][0]["region"]["box"]["max"],
            Value::Array(vec![Value::Float(3.0), Value::Float(4.0)])
        );
        set(&mut t, "part[0].region.box.min[1]=0.5").unwrap();
        assert_eq!(t["part"][0]["region"]["box"]["min"][1], Value::Float(0.5));
        // Table replaced by a table is fine.
        set(&mut t, "run={ end_time = 2.0 }").unwrap();
        assert_eq!(t["run"].as_table().unwrap().len(), 1);
    }

    #[test]
    fn apply_creates_intermediate_tables() {
        let mut t = scene();
        set(&mut t, "sph.kernel=wendland_c2").unwrap();
        assert_eq!(t["sph"]["kernel"], Value::String("wendland_c2".into()));
        set(&mut t, "output.vtk.every=10").unwrap();
        assert_eq!(t["output"]["vtk"]["every"], Value::Integer(10));
        set(&mut t, "part[0].velocity.x=1.5").unwrap();
        assert_eq!(t["part"][0]["velocity"]["x"], Value::Float(1.5));
        let mut empty = Table::new();
        apply(&mut empty, &kp("a.b.c"), Value::Integer(1)).unwrap();
        assert_eq!(empty["a"]["b"]["c"], Value::Integer(1));
    }

    #[test]
    fn apply_index_must_exist() {
        let mut t = scene();
        let e = set(&mut t, "material[2].density=1.0").unwrap_err();
        assert!(e.contains("`material` has 2 elements"), "{e}");
        let e = set(&mut t, "part.3.name=x").unwrap_err();
        assert!(e.contains("`part` has 1 element "), "{e}");
        let e = set(&mut t, "part[0].region.box.max[2]=1.0").unwrap_err();
        assert!(e.contains("has 2 elements"), "{e}");
        let e = set(&mut t, "wall[0].name=x").unwrap_err();
        assert!(e.contains("`wall` does not exist"), "{e}");
        assert!(!t.contains_key("wall"));
    }

    #[test]
    fn apply_type_clashes() {
        let mut t = scene();
        let e = set(&mut t, "run=0.5").unwrap_err();
        assert!(
            e.contains("`run`") && e.contains("a table") && e.contains("e.g. `run.cfl=...`"),
            "{e}"
        );
        let e = set(&mut t, "material=water").unwrap_err();
        assert!(
            e.contains("array of tables") && e.contains("e.g. `material[0].density=...`"),
            "{e}"
        );
        let e = set(&mut t, "part[0].region=1").unwrap_err();
        assert!(e.contains("a table"), "{e}");
        let e = set(&mut t, "material[0]=1").unwrap_err();
        assert!(e.contains("`material[0]`") && e.contains("a table"), "{e}");
        let e = set(&mut t, "run.end_time.x=1").unwrap_err();
        assert!(e.contains("`run.end_time` is a float (0.5)"), "{e}");
        let e = set(&mut t, "part[0].name.first=1").unwrap_err();
        assert!(e.contains("is a string"), "{e}");
        let e = set(&mut t, "material.density=1").unwrap_err();
        assert!(
            e.contains("is an array") && e.contains("material[0].density"),
            "{e}"
        );
        let e = set(&mut t, "run[0]=1").unwrap_err();
        assert!(e.contains("`run` is a table, not an array"), "{e}");
        assert!(apply(&mut t, &KeyPath::new(), Value::Integer(1)).is_err());
        // Nothing was changed by the failed attempts.
        assert_eq!(t, scene());
    }
}
