//! Reading a scene: TOML text → overrides → typed tables → validation.
//!
//! Each table is deserialized on its own with its key path known, so every error (syntax,
//! unknown key, wrong type, impossible value) is reported at a file:line:col.

use std::fmt;
use std::path::Path;

use serde::de::DeserializeOwned;

use super::keypath::{self, KeyPath};
use super::overrides;
use super::schema::*;
use super::validate;

/// A scene the user must fix: where, what, and how.
#[derive(Debug, Clone)]
pub struct SceneError {
    pub file: String,
    pub line: usize,
    pub col: usize,
    /// Key the error is about, if it is about one.
    pub path: Option<KeyPath>,
    pub message: String,
    pub fix: String,
    /// Set when the offending value came from `--set`.
    pub from_override: Option<String>,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Line 0: about the file as a whole (not found) or a command-line override.
        if self.line == 0 {
            write!(f, "{}: ", self.file)?;
        } else {
            write!(f, "{}:{}:{}: ", self.file, self.line, self.col)?;
        }
        if let Some(p) = &self.path
            && !p.0.is_empty()
        {
            write!(f, "{p}: ")?;
        }
        write!(f, "{}", self.message)?;
        if let Some(o) = &self.from_override {
            write!(f, " (value given on the command line: --set {o})")?;
        }
        write!(f, "\n  fix: {}", self.fix)
    }
}

impl std::error::Error for SceneError {}

/// The source of a scene while it is read: used to place errors.
pub struct Source<'a> {
    pub file: &'a str,
    pub text: &'a str,
    pub overrides: Vec<(KeyPath, String)>,
}

impl Source<'_> {
    /// An error about `path`, located in the text (or attributed to a `--set`).
    pub fn error(
        &self,
        path: &KeyPath,
        message: impl Into<String>,
        fix: impl Into<String>,
    ) -> SceneError {
        let (line, col) = keypath::locate(self.text, path).unwrap_or((1, 1));
        let from_override = self
            .overrides
            .iter()
            .rev()
            .find(|(p, _)| path.0.starts_with(&p.0))
            .map(|(_, spec)| spec.clone());
        SceneError {
            file: self.file.to_string(),
            line,
            col,
            path: Some(path.clone()),
            message: message.into(),
            fix: fix.into(),
            from_override,
        }
    }
}

/// Reads and validates a scene file, applying `--set key=value` overrides first.
pub fn load(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: file.clone(),
        line: 0,
        col: 0,
        path: None,
        message: if e.kind() == std::io::ErrorKind::NotFound {
            "cannot read the scene: file not found".to_string()
        } else {
            format!("cannot read the scene: {e}")
        },
        fix: "give the path of an existing scene file, e.g. inputs/dam_break_2d.toml".into(),
        from_override: None,
    })?;
    parse(&file, &text, overrides)
}

/// The scene file's table with the `--set` overrides applied, each recorded in `src` so that
/// later errors can name the override a value came from.
fn with_overrides(src: &mut Source, overrides: &[String]) -> Result<toml::Table, SceneError> {
    let (file, text) = (src.file, src.text);
    let mut root: toml::Table = toml::from_str(text).map_err(|e| {
        let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        SceneError {
            file: file.to_string(),
            line,
            col,
            path: None,
            message: format!("not valid TOML: {}", e.message().trim()),
            fix: "correct the syntax at this position (strings need quotes, tables [name], \
                  arrays of tables [[name]])"
                .into(),
            from_override: None,
        }
    })?;
    for spec in overrides {
        let bad = |msg: String| SceneError {
            file: "--set".into(),
            line: 0,
            col: 0,
            path: None,
            message: format!("`{spec}`: {msg}"),
            fix: "write --set KEY=VALUE with a key path of the scene, e.g. \
                  --set run.end_time=0.5 or --set part[0].material=water"
                .into(),
            from_override: None,
        };
        let (path, value) = overrides::parse_override(spec).map_err(bad)?;
        overrides::apply(&mut root, &path, value).map_err(bad)?;
        src.overrides.push((path, spec.clone()));
    }
    Ok(root)
}

/// The scene as it runs: the file's keys with the overrides applied, as TOML text (comments
/// and layout of the file are not kept). Fails as [`parse`] does on bad syntax or overrides.
pub fn resolved_toml(file: &str, text: &str, overrides: &[String]) -> Result<String, SceneError> {
    let mut src = Source {
        file,
        text,
        overrides: Vec::new(),
    };
    let root = with_overrides(&mut src, overrides)?;
    toml::to_string(&root).map_err(|e| SceneError {
        file: file.to_string(),
        line: 0,
        col: 0,
        path: None,
        message: format!("cannot write the scene back as TOML: {e}"),
        fix: "report this scene: every scene that loads should write back".into(),
        from_override: None,
    })
}

/// Parses and validates scene text; `file` names it in messages.
pub fn parse(file: &str, text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
    let mut src = Source {
        file,
        text,
        overrides: Vec::new(),
    };
    let root = with_overrides(&mut src, overrides)?;
    let scene = from_table(&src, root)?;
    validate::validate(&src, &scene)?;
    Ok(scene)
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

const TOP_KEYS: &[&str] = &[
    "run",
    "sph",
    "output",
    "material",
    "part",
    "interaction",
    "probe",
    "reference",
];

fn from_table(src: &Source, mut root: toml::Table) -> Result<Scene, SceneError> {
    let top = KeyPath::default();
    for key in root.keys() {
        if !TOP_KEYS.contains(&key.as_str()) {
            return Err(src.error(
                &top.key(key),
                format!("unknown table `{key}`"),
                format!(
                    "remove it or correct the spelling; a scene has {}",
                    TOP_KEYS.join(", ")
                ),
            ));
        }
    }
    let run_value = root.remove("run").ok_or_else(|| {
        src.error(
            &top,
            "the scene has no [run] table",
            "add [run] with dimension, end_time and output_interval",
        )
    })?;
    let run: Run = typed(src, &top.key("run"), run_value)?;
    let sph: Option<Sph> = match root.remove("sph") {
        Some(v) => Some(typed(src, &top.key("sph"), v)?),
        None => None,
    };
    let output: Output = typed(
        src,
        &top.key("output"),
        root.remove("output")
            .unwrap_or(toml::Value::Table(toml::Table::new())),
    )?;
    let materials = tagged_array(
        src,
        &mut root,
        "material",
        &["liquid", "elastic", "von_mises", "peri"],
        |src, path, kind, v| match kind {
            "liquid" => Ok(Material::Liquid(typed(src, path, v)?)),
            "elastic" => Ok(Material::Elastic(typed(src, path, v)?)),
            "peri" => Ok(Material::Peri(typed(src, path, v)?)),
            "von_mises" => Ok(Material::VonMises(typed(src, path, v)?)),
            _ => unreachable!("kinds checked by tagged_array"),
        },
    )?;
    let parts = tagged_array(
        src,
        &mut root,
        "part",
        &["sph", "walls", "shell", "peri", "grid_fluid"],
        |src, path, kind, v| {
            Ok(match kind {
                "sph" => Part::Sph(typed(src, path, v)?),
                "shell" => Part::Shell(typed(src, path, v)?),
                "peri" => Part::Peri(typed(src, path, v)?),
                "grid_fluid" => Part::GridFluid(typed(src, path, v)?),
                _ => Part::Walls(typed(src, path, v)?),
            })
        },
    )?;
    let interactions = tagged_array(
        src,
        &mut root,
        "interaction",
        &["gravity", "contact"],
        |src, path, kind, v| {
            Ok(match kind {
                "gravity" => Interaction::Gravity(typed(src, path, v)?),
                _ => Interaction::Contact(typed(src, path, v)?),
            })
        },
    )?;
    let probes = tagged_array(
        src,
        &mut root,
        "probe",
        &[
            "point",
            "front",
            "wall_force",
            "node_displacement",
            "shell_energy",
            "rupture",
            "channel",
        ],
        |src, path, kind, v| {
            Ok(match kind {
                "point" => Probe::Point(typed(src, path, v)?),
                "node_displacement" => Probe::NodeDisplacement(typed(src, path, v)?),
                "shell_energy" => Probe::ShellEnergy(typed(src, path, v)?),
                "rupture" => Probe::Rupture(typed(src, path, v)?),
                "channel" => Probe::Channel(typed(src, path, v)?),
                "front" => Probe::Front(typed(src, path, v)?),
                _ => Probe::WallForce(typed(src, path, v)?),
            })
        },
    )?;
    let references = match root.remove("reference") {
        None => Vec::new(),
        Some(toml::Value::Array(items)) => items
            .into_iter()
            .enumerate()
            .map(|(i, v)| typed(src, &top.key("reference").index(i), v))
            .collect::<Result<_, _>>()?,
        Some(_) => {
            return Err(src.error(
                &top.key("reference"),
                "expected an array of tables",
                "write each reference as a [[reference]] table",
            ));
        }
    };
    Ok(Scene {
        file: src.file.to_string(),
        run,
        sph,
        materials,
        parts,
        interactions,
        probes,
        references,
        output,
    })
}

/// An array of tables whose entries are told apart by a `kind` key.
fn tagged_array<T>(
    src: &Source,
    root: &mut toml::Table,
    name: &str,
    kinds: &[&str],
    each: impl Fn(&Source, &KeyPath, &str, toml::Value) -> Result<T, SceneError>,
) -> Result<Vec<T>, SceneError> {
    let array_path = KeyPath::default().key(name);
    let Some(value) = root.remove(name) else {
        return Ok(Vec::new());
    };
    let toml::Value::Array(items) = value else {
        return Err(src.error(
            &array_path,
            "expected an array of tables",
            format!("write each entry as a [[{name}]] table"),
        ));
    };
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.into_iter().enumerate() {
        let path = array_path.index(i);
        let toml::Value::Table(mut table) = item else {
            return Err(src.error(
                &path,
                "expected a table",
                format!("write each entry as a [[{name}]] table"),
            ));
        };
        let kind = match table.remove("kind") {
            Some(toml::Value::String(k)) => k,
            Some(_) => {
                return Err(src.error(
                    &path.key("kind"),
                    "`kind` must be a string",
                    format!(
                        "write kind = \"{}\" (one of: {})",
                        kinds[0],
                        kinds.join(", ")
                    ),
                ));
            }
            None => {
                return Err(src.error(
                    &path,
                    format!("this [[{name}]] has no `kind`"),
                    format!("add kind = \"...\" with one of: {}", kinds.join(", ")),
                ));
            }
        };
        if !kinds.contains(&kind.as_str()) {
            return Err(src.error(
                &path.key("kind"),
                format!("unknown {name} kind `{kind}`"),
                format!("use one of: {}", kinds.join(", ")),
            ));
        }
        out.push(each(src, &path, &kind, toml::Value::Table(table))?);
    }
    Ok(out)
}

/// Deserializes one table, reporting the exact key of a type error or unknown field.
fn typed<T: DeserializeOwned>(
    src: &Source,
    path: &KeyPath,
    value: toml::Value,
) -> Result<T, SceneError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let mut full = path.clone();
        full.0.extend(KeyPath::from_serde_path(e.path()).0);
        let message = e.inner().to_string();
        let fix = if message.starts_with("unknown field") {
            "remove the key or correct its spelling (README.md lists every key)".to_string()
        } else if message.starts_with("missing field") {
            "add the key (README.md gives its meaning and unit)".to_string()
        } else if message.starts_with("unknown variant") {
            "use one of the values listed".to_string()
        } else {
            "give a value of the expected type (numbers without quotes, names in quotes, \
             vectors as [x, y] or [x, y, z])"
                .to_string()
        };
        src.error(&full, message.trim().to_string(), fix)
    })
}
