//! ParaView `.pvd` collection: an index of frame files by time and part.
//!
//! The whole file is rewritten (atomically) after every frame, so ParaView can open a run
//! that is still going, and a killed run leaves a valid index of the frames written so far.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use super::atomic::write_atomic;
use super::vtk::xml_escape;

/// One `<DataSet>` line: simulation time, part index, file path relative to the `.pvd`.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdEntry {
    pub time: f64,
    pub part: usize,
    pub file: String,
}

/// In-memory `.pvd` collection bound to its output path.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdCollection {
    path: PathBuf,
    entries: Vec<PvdEntry>,
}

impl PvdCollection {
    /// Empty collection that [`write`](Self::write) will store at `path`.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            entries: Vec::new(),
        }
    }

    /// Reads a collection previously written by [`write`](Self::write), e.g. to resume a run.
    pub fn load(path: impl Into<PathBuf>) -> io::Result<Self> {
        let path = path.into();
        let text = fs::read_to_string(&path)?;
        let entries = parse(&text).map_err(|msg| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {msg}", path.display()),
            )
        })?;
        Ok(Self { path, entries })
    }

    /// Adds a frame; `file` is relative to the `.pvd` file's directory.
    pub fn push(&mut self, time: f64, part: usize, file: impl Into<String>) {
        self.entries.push(PvdEntry {
            time,
            part,
            file: file.into(),
        });
    }

    /// Drops entries later than `time` (restart from a checkpoint at `time`).
    pub fn truncate_after(&mut self, time: f64) {
        self.entries.retain(|e| e.time <= time);
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The document [`write`](Self::write) stores. Fails on a non-finite time, which ParaView
    /// cannot order.
    pub fn to_xml(&self) -> io::Result<String> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <Collection>\n",
        );
        for e in &self.entries {
            if !e.time.is_finite() {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("non-finite time {} for {}", e.time, e.file),
                ));
            }
            // `{:e}` is the shortest representation that parses back to the same f64.
            s.push_str(&format!(
                "    <DataSet timestep=\"{:e}\" group=\"\" part=\"{}\" name=\"{}\" file=\"{}\"/>\n",
                e.time,
                e.part,
                xml_escape(&block_name(&e.file)),
                xml_escape(&e.file)
            ));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        Ok(s)
    }

    /// Rewrites the whole `.pvd` file atomically.
    pub fn write(&self) -> io::Result<()> {
        write_atomic(&self.path, self.to_xml()?.as_bytes())
    }
}

/// The name ParaView shows for a frame file's block: the file name without its folder,
/// extension and `_NNNNNN` frame number (`membrane_000012.vtu` → `membrane`).
pub fn block_name(file: &str) -> String {
    let base = file.rsplit('/').next().unwrap_or(file);
    let stem = base.split_once('.').map_or(base, |(s, _)| s);
    match stem.rsplit_once('_') {
        Some((name, n)) if !name.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => name.into(),
        _ => stem.into(),
    }
}

/// Line-based parser for the format [`PvdCollection::to_xml`] emits (one `<DataSet>` per line).
fn parse(text: &str) -> Result<Vec<PvdEntry>, String> {
    if !text.contains("type=\"Collection\"") {
        return Err("not a VTK Collection file".into());
    }
    let mut entries = Vec::new();
    for (lineno, line) in text.lines().enumerate() {
        let line = line.trim();
        let Some(tag) = line.strip_prefix("<DataSet ") else {
            continue;
        };
        let err = |what: &str| format!("line {}: {what}", lineno + 1);
        let time = attr(tag, "timestep")
            .ok_or_else(|| err("missing timestep"))?
            .parse::<f64>()
            .map_err(|e| err(&format!("bad timestep: {e}")))?;
        let part = match attr(tag, "part") {
            Some(p) => p
                .parse::<usize>()
                .map_err(|e| err(&format!("bad part: {e}")))?,
            None => 0,
        };
        let file = attr(tag, "file").ok_or_else(|| err("missing file"))?;
        entries.push(PvdEntry { time, part, file });
    }
    Ok(entries)
}

/// Value of ` name="..."` inside a tag, unescaped.
fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let start = tag
        .match_indices(&key)
        .find(|(i, _)| *i == 0 || tag.as_bytes()[i - 1].is_ascii_whitespace())?
        .0
        + key.len();
    let len = tag[start..].find('"')?;
    Some(xml_unescape(&tag[start..start + len]))
}

fn xml_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_names_drop_folder_extension_and_frame_number() {
        assert_eq!(block_name("liquid_000012.vtp"), "liquid");
        assert_eq!(block_name("frames/my_shell_000000.vtu"), "my_shell");
        assert_eq!(block_name("walls.vtp"), "walls");
        assert_eq!(block_name("_000001.vtp"), "_000001");
    }

    #[test]
    fn round_trips_through_load() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.pvd");
        let mut pvd = PvdCollection::new(&path);
        let times = [0.0, 1e-7, 0.1 + 0.2, 1.0 / 3.0, 12345.678];
        for (i, &t) in times.iter().enumerate() {
            pvd.push(t, 0, format!("frames/fluid_{i:06}.vtp"));
            pvd.push(t, 1, format!("frames/solid & \"x\"_{i:06}.vtp"));
        }
        pvd.write().unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.contains(
            "<DataSet timestep=\"1e-7\" group=\"\" part=\"0\" name=\"fluid\" file=\"frames/fluid_000001.vtp\"/>"
        ));
        let loaded = PvdCollection::load(&path).unwrap();
        assert_eq!(loaded, pvd);
        // Exact f64 round trip, not just approximate.
        for (a, b) in loaded.entries().iter().zip(pvd.entries()) {
            assert_eq!(a.time.to_bits(), b.time.to_bits());
        }
    }

    #[test]
    fn truncate_after_keeps_earlier_frames() {
        let mut pvd = PvdCollection::new("x.pvd");
        for i in 0..5 {
            pvd.push(i as f64 * 0.5, 0, format!("f{i}.vtp"));
        }
        pvd.truncate_after(1.0);
        let times: Vec<f64> = pvd.entries().iter().map(|e| e.time).collect();
        assert_eq!(times, [0.0, 0.5, 1.0]);
    }

    #[test]
    fn empty_collection_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let pvd = PvdCollection::new(dir.path().join("e.pvd"));
        pvd.write().unwrap();
        assert!(PvdCollection::load(pvd.path()).unwrap().is_empty());
    }

    #[test]
    fn rejects_bad_input() {
        let mut pvd = PvdCollection::new("x.pvd");
        pvd.push(f64::NAN, 0, "a.vtp");
        assert!(pvd.to_xml().is_err());

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.pvd");
        fs::write(
            &path,
            "<VTKFile type=\"Collection\">\n<DataSet timestep=\"abc\" file=\"a.vtp\"/>\n",
        )
        .unwrap();
        assert!(PvdCollection::load(&path).is_err());
        assert!(PvdCollection::load(dir.path().join("missing.pvd")).is_err());
    }
}
