//! Key paths into a scene (`material[1].density`) and their position in the TOML source.
//!
//! Deserialization errors, validation errors and `--set` overrides all speak in key paths;
//! [`locate`] turns one back into a `line:col` so messages can point at the offending text.

use std::fmt;

use toml_edit::{Array, ArrayOfTables, Item, TableLike, Value};

/// One step of a [`KeyPath`]: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

/// A path from the document root to a value, e.g. `part[0].region.box.min[2]`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    pub fn new() -> Self {
        Self::default()
    }

    /// This path extended by a table key.
    pub fn key(&self, k: impl Into<String>) -> KeyPath {
        let mut p = self.clone();
        p.0.push(Seg::Key(k.into()));
        p
    }

    /// This path extended by an array index.
    pub fn index(&self, i: usize) -> KeyPath {
        let mut p = self.clone();
        p.0.push(Seg::Index(i));
        p
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Parses `a.b[0].c`; a purely numeric segment after a dot is an index too
    /// (`material.1.density`), since that is easier to type in a shell than brackets.
    /// Keys that are not bare TOML keys can be double-quoted: `a."weird.key"`.
    pub fn parse(s: &str) -> Result<KeyPath, String> {
        let err = |msg: &str| format!("invalid key path `{s}`: {msg}");
        if s.trim().is_empty() {
            return Err(err(
                "it is empty (expected e.g. `run.end_time` or `material[0].density`)",
            ));
        }
        let chars: Vec<char> = s.chars().collect();
        let mut segs = Vec::new();
        let mut i = 0;
        // True where a key (or `[`) must come next: at the start and after a dot.
        let mut want_key = true;
        while i < chars.len() {
            match chars[i] {
                '[' => {
                    let close = chars[i..]
                        .iter()
                        .position(|&c| c == ']')
                        .map(|o| i + o)
                        .ok_or_else(|| err("unclosed `[`"))?;
                    let inner: String = chars[i + 1..close].iter().collect();
                    let idx = inner
                        .trim()
                        .parse::<usize>()
                        .map_err(|_| err(&format!("`[{inner}]` is not an array index")))?;
                    segs.push(Seg::Index(idx));
                    i = close + 1;
                    want_key = false;
                }
                '.' => {
                    if want_key {
                        return Err(err("empty segment (stray `.`)"));
                    }
                    i += 1;
                    want_key = true;
                    if i == chars.len() {
                        return Err(err("ends with `.`"));
                    }
                }
                '"' if want_key => {
                    let mut key = String::new();
                    i += 1;
                    loop {
                        match chars.get(i) {
                            None => return Err(err("unclosed `\"`")),
                            Some('"') => break,
                            Some('\\') if i + 1 < chars.len() => {
                                key.push(chars[i + 1]);
                                i += 2;
                            }
                            Some(&c) => {
                                key.push(c);
                                i += 1;
                            }
                        }
                    }
                    i += 1;
                    segs.push(Seg::Key(key));
                    want_key = false;
                }
                _ if want_key => {
                    let start = i;
                    while i < chars.len() && !matches!(chars[i], '.' | '[' | ']' | '"') {
                        i += 1;
                    }
                    let word: String = chars[start..i].iter().collect();
                    let word = word.trim();
                    if word.is_empty() {
                        return Err(err("empty segment"));
                    }
                    let after_dot = !segs.is_empty();
                    match word.parse::<usize>() {
                        Ok(n) if after_dot && word.bytes().all(|b| b.is_ascii_digit()) => {
                            segs.push(Seg::Index(n))
                        }
                        _ => segs.push(Seg::Key(word.to_string())),
                    }
                    want_key = false;
                }
                c => return Err(err(&format!("unexpected `{c}` (missing `.`?)"))),
            }
        }
        Ok(KeyPath(segs))
    }

    /// Converts the path reported by `serde_path_to_error`.
    pub fn from_serde_path(p: &serde_path_to_error::Path) -> KeyPath {
        use serde_path_to_error::Segment;
        KeyPath(
            p.iter()
                .filter_map(|s| match s {
                    Segment::Seq { index } => Some(Seg::Index(*index)),
                    Segment::Map { key } => Some(Seg::Key(key.clone())),
                    Segment::Enum { variant } => Some(Seg::Key(variant.clone())),
                    Segment::Unknown => None,
                })
                .collect(),
        )
    }
}

/// Keys that would not survive a round trip through [`KeyPath::parse`] unquoted.
fn needs_quotes(k: &str) -> bool {
    k.is_empty()
        || k.bytes().all(|b| b.is_ascii_digit())
        || !k
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, seg) in self.0.iter().enumerate() {
            match seg {
                Seg::Index(i) => write!(f, "[{i}]")?,
                Seg::Key(k) => {
                    if n > 0 {
                        f.write_str(".")?;
                    }
                    if needs_quotes(k) {
                        write!(f, "\"{}\"", k.replace('\\', "\\\\").replace('"', "\\\""))?;
                    } else {
                        f.write_str(k)?;
                    }
                }
            }
        }
        Ok(())
    }
}

impl std::str::FromStr for KeyPath {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        KeyPath::parse(s)
    }
}

/// A node of the span-carrying document; toml_edit stores table-likes, arrays and
/// arrays of tables behind different types, so unify them for the walk.
enum Node<'a> {
    Table(&'a dyn TableLike),
    Array(&'a Array),
    Tables(&'a ArrayOfTables),
    Leaf,
}

impl<'a> Node<'a> {
    fn of_item(item: &'a Item) -> Self {
        match item {
            Item::Table(t) => Node::Table(t),
            Item::ArrayOfTables(a) => Node::Tables(a),
            Item::Value(v) => Self::of_value(v),
            Item::None => Node::Leaf,
        }
    }

    fn of_value(v: &'a Value) -> Self {
        match v {
            Value::InlineTable(t) => Node::Table(t),
            Value::Array(a) => Node::Array(a),
            _ => Node::Leaf,
        }
    }
}

/// 1-based (line, column) of the deepest element of `path` that exists in `text`.
///
/// Keys resolve to the key's own span (so the column points at the name), array elements to
/// the value, `[[array]]` entries to their header. A missing tail falls back to the deepest
/// existing prefix; `None` only when the first segment is absent or `text` does not parse.
pub fn locate(text: &str, path: &KeyPath) -> Option<(usize, usize)> {
    let doc = toml_edit::Document::parse(text).ok()?;
    let mut node = Node::Table(doc.as_table());
    let mut found: Option<usize> = None;
    for seg in &path.0 {
        // `span` is None for implicit tables (`[a.b]` makes `a` implicit) and other
        // synthesized nodes; keep the last real position then.
        let (next, span) = match (seg, &node) {
            (Seg::Key(k), Node::Table(t)) => match t.get_key_value(k) {
                Some((key, item)) => (Node::of_item(item), key.span().or_else(|| item.span())),
                None => break,
            },
            (Seg::Index(i), Node::Array(a)) => match a.get(*i) {
                Some(v) => (Node::of_value(v), v.span()),
                None => break,
            },
            (Seg::Index(i), Node::Tables(a)) => match a.get(*i) {
                Some(t) => (Node::Table(t), t.span()),
                None => break,
            },
            _ => break,
        };
        if let Some(s) = span {
            found = Some(s.start);
        }
        node = next;
    }
    found.map(|off| line_col(text, off))
}

/// Byte offset to 1-based (line, column), counting columns in characters.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    (line, before[line_start..].chars().count() + 1)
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

    fn p(s: &str) -> KeyPath {
        KeyPath::parse(s).unwrap()
    }

    fn k(s: &str) -> Seg {
        Seg::Key(s.into())
    }

    #[test]
    fn builders_and_display() {
        let path = KeyPath::new().key("material").index(1).key("density");
        assert_eq!(path.to_string(), "material[1].density");
        let path = KeyPath::default()
            .key("part")
            .index(0)
            .key("region")
            .key("box")
            .key("min")
            .index(2);
        assert_eq!(path.to_string(), "part[0].region.box.min[2]");
        assert_eq!(KeyPath::new().to_string(), "");
        assert_eq!(KeyPath::new().index(3).key("a").to_string(), "[3].a");
        assert_eq!(
            KeyPath::new().key("a.b").key("7").to_string(),
            r#""a.b"."7""#
        );
    }

    #[test]
    fn parse_brackets_and_dots() {
        let want = KeyPath(vec![k("material"), Seg::Index(1), k("density")]);
        assert_eq!(p("material[1].density"), want);
        assert_eq!(p("material.1.density"), want);
        assert_eq!(
            p("part[0].region.box.min[2]"),
            KeyPath(vec![
                k("part"),
                Seg::Index(0),
                k("region"),
                k("box"),
                k("min"),
                Seg::Index(2)
            ])
        );
        assert_eq!(
            p("a[0][1]"),
            KeyPath(vec![k("a"), Seg::Index(0), Seg::Index(1)])
        );
        assert_eq!(p("run.end_time"), KeyPath(vec![k("run"), k("end_time")]));
        // A leading number is a key: the root is always a table.
        assert_eq!(p("1.x"), KeyPath(vec![k("1"), k("x")]));
        // Mixed alphanumerics stay keys.
        assert_eq!(p("a.1b"), KeyPath(vec![k("a"), k("1b")]));
        assert_eq!(p(r#"a."b.c".d"#), KeyPath(vec![k("a"), k("b.c"), k("d")]));
    }

    #[test]
    fn parse_display_round_trip() {
        for s in [
            "material[1].density",
            "part[0].region.box.min[2]",
            r#"a."b.c"."7"[0]"#,
            "x",
        ] {
            assert_eq!(p(s).to_string(), s);
            assert_eq!(p(&p(s).to_string()), p(s));
        }
    }

    #[test]
    fn parse_errors() {
        for bad in [
            "", "  ", "a..b", ".a", "a.", "a[", "a[x]", "a[-1]", "a]b", r#"a."b"#, "a[0]b",
        ] {
            assert!(KeyPath::parse(bad).is_err(), "{bad:?} should not parse");
        }
        assert!(KeyPath::parse("a[x]").unwrap_err().contains("a[x]"));
    }

    #[test]
    fn serde_path_conversion() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Mat {
            density: f64,
        }
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Scene {
            material: Vec<Mat>,
        }
        let text = "[[material]]\ndensity = 1.0\n[[material]]\ndensity = \"heavy\"\n";
        let de = toml::Deserializer::parse(text).unwrap();
        let err = serde_path_to_error::deserialize::<_, Scene>(de).unwrap_err();
        let path = KeyPath::from_serde_path(err.path());
        assert_eq!(path, p("material[1].density"));
        assert_eq!(locate(text, &path), Some((4, 1)));
    }

    #[test]
    fn serde_enum_and_unknown_segments() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        enum Shape {
            #[serde(rename = "box")]
            Box { min: Vec<f64> },
        }
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct Region {
            region: Shape,
        }
        let text = "region.box = { min = [0.0, \"x\"] }\n";
        let de = toml::Deserializer::parse(text).unwrap();
        let err = serde_path_to_error::deserialize::<_, Region>(de).unwrap_err();
        let path = KeyPath::from_serde_path(err.path());
        assert_eq!(path, p("region.box.min[1]"));
        assert_eq!(locate(text, &path), Some((1, 28)));
    }

    #[test]
    fn locate_scene() {
        assert_eq!(locate(SCENE, &p("material[1].density")), Some((13, 1)));
        assert_eq!(locate(SCENE, &p("material.1.density")), Some((13, 1)));
        let two = locate(SCENE, &p("part[0].region.box.max[1]")).unwrap();
        let line = SCENE.lines().nth(two.0 - 1).unwrap();
        assert_eq!(two.0, 19);
        assert!(
            line.chars()
                .skip(two.1 - 1)
                .collect::<String>()
                .starts_with("2.0] }")
        );
        assert_eq!(locate(SCENE, &p("run.cfl")), Some((3, 1)));
        assert_eq!(locate(SCENE, &p("part[0].material")), Some((18, 1)));
        // Dotted keys: each segment has its own key span.
        assert_eq!(locate(SCENE, &p("part[0].region")), Some((19, 1)));
        assert_eq!(locate(SCENE, &p("part[0].region.box")), Some((19, 8)));
        assert_eq!(locate(SCENE, &p("part[0].region.box.min")), Some((19, 16)));
        assert_eq!(
            locate(SCENE, &p("part[0].region.box.min[0]")),
            Some((19, 23))
        );
    }

    #[test]
    fn locate_array_of_tables_headers() {
        assert_eq!(locate(SCENE, &p("material[0]")), Some((5, 1)));
        assert_eq!(locate(SCENE, &p("material[1]")), Some((10, 1)));
        assert_eq!(locate(SCENE, &p("part[0]")), Some((15, 1)));
        // A plain table resolves to its name inside the header.
        assert_eq!(locate(SCENE, &p("run")), Some((1, 2)));
    }

    #[test]
    fn locate_falls_back_to_deepest_prefix() {
        // Missing key in an array-of-tables entry: the entry's header.
        assert_eq!(locate(SCENE, &p("part[0].velocity")), Some((15, 1)));
        assert_eq!(locate(SCENE, &p("material[1].viscosity")), Some((10, 1)));
        // Index past the end: the array's key.
        assert_eq!(
            locate(SCENE, &p("part[0].region.box.max[5]")),
            Some((19, 34))
        );
        assert_eq!(locate(SCENE, &p("material[7].density")), Some((5, 3)));
        // Descending below a scalar stops at the scalar.
        assert_eq!(locate(SCENE, &p("run.cfl.x")), Some((3, 1)));
        // Missing key in a plain table: the table's name.
        assert_eq!(locate(SCENE, &p("run.dt")), Some((1, 2)));
        assert_eq!(locate(SCENE, &p("output")), None);
        assert_eq!(locate(SCENE, &KeyPath::new()), None);
        assert_eq!(locate("not = [toml", &p("not")), None);
    }

    #[test]
    fn locate_implicit_and_nested_tables() {
        let text = "[sim.sph]\nkernel = \"wendland_c2\"\n\n[sim.output]\nevery = 10\n";
        assert_eq!(locate(text, &p("sim.sph.kernel")), Some((2, 1)));
        assert_eq!(locate(text, &p("sim.output.every")), Some((5, 1)));
        assert_eq!(locate(text, &p("sim.output")), Some((4, 6)));
        assert!(locate(text, &p("sim")).is_some());
        assert!(locate(text, &p("sim.missing")).is_some());
    }

    #[test]
    fn locate_value_arrays_and_inline_tables_in_arrays() {
        let text =
            "probes = [\n  { at = [0.1, 0.2] },\n  { at = [0.3, 0.4] },\n]\nxs = [1, 22, 333]\n";
        assert_eq!(locate(text, &p("xs[2]")), Some((5, 14)));
        assert_eq!(locate(text, &p("probes[1]")), Some((3, 3)));
        assert_eq!(locate(text, &p("probes[1].at[1]")), Some((3, 16)));
        assert_eq!(locate(text, &p("probes[1].nope")), Some((3, 3)));
    }

    #[test]
    fn columns_count_characters() {
        let text = "name = \"ééé\"\n[a]\nb = 1\n";
        assert_eq!(line_col(text, text.find('[').unwrap()), (2, 1));
        let text = "x = \"ééé\"; y = 1";
        // 'y' is at byte 14 but column 12 (each é is two bytes).
        assert_eq!(text.find('y'), Some(14));
        assert_eq!(line_col(text, text.find('y').unwrap()), (1, 12));
        let text = "t = { s = \"日本\", v = 3 }\n";
        assert_eq!(locate(text, &p("t.v")), Some((1, 17)));
        let crlf = "[run]\r\nend_time = 1.0\r\n";
        assert_eq!(locate(crlf, &p("run.end_time")), Some((2, 1)));
    }
}
