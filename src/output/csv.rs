//! CSV time series (one header line, then rows of numbers), rewritten whole on each write.
//!
//! Values use `{:.12e}`: 13 significant digits, enough for diagnostics and for restarts to
//! compare times, at a fixed width that keeps columns aligned; integer columns (counts) are
//! written as integers. Header names containing a comma, quote or line break are quoted
//! (RFC 4180 style).
//!
//! Units: a column with a unit is headed `name [unit]` (docs/output.md). [`read_csv`] strips
//! the bracket, so code and users look columns up by name alone.

use std::fmt;
use std::fs;
use std::io;
use std::path::Path;

use super::atomic::write_atomic;

/// A row whose length differs from the header's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("CSV row has {got} values but the header has {expected} columns")]
pub struct RowLengthError {
    pub expected: usize,
    pub got: usize,
}

impl From<RowLengthError> for io::Error {
    fn from(e: RowLengthError) -> Self {
        io::Error::new(io::ErrorKind::InvalidInput, e)
    }
}

/// Named columns of `f64`, one row per sample; column 0 is conventionally time.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvSeries {
    header: Vec<String>,
    /// Per column: its unit ("" for none), written as ` [unit]` after the name.
    units: Vec<String>,
    /// Per column: written as an integer (a count or a step number).
    integer: Vec<bool>,
    rows: Vec<Vec<f64>>,
}

impl CsvSeries {
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        let header: Vec<String> = header.into_iter().map(Into::into).collect();
        let n = header.len();
        Self {
            header,
            units: vec![String::new(); n],
            integer: vec![false; n],
            rows: Vec::new(),
        }
    }

    /// Columns with their units and integer flags: `(name, unit, integer)`, unit "" for none.
    pub fn with_units<N: Into<String>, U: Into<String>>(
        columns: impl IntoIterator<Item = (N, U, bool)>,
    ) -> Self {
        let mut s = Self::new(Vec::<String>::new());
        for (n, u, int) in columns {
            s.header.push(n.into());
            s.units.push(u.into());
            s.integer.push(int);
        }
        s
    }

    /// Reads a file written by [`write`](Self::write), e.g. to append to it after a restart.
    pub fn load(path: &Path) -> io::Result<Self> {
        let (header, rows) = read_csv(path)?;
        Ok(Self::new(header).with_rows(rows))
    }

    fn with_rows(mut self, rows: Vec<Vec<f64>>) -> Self {
        self.rows = rows;
        self
    }

    pub fn units(&self) -> &[String] {
        &self.units
    }

    /// Appends a row; rejects (and does not store) a row of the wrong length.
    pub fn push(&mut self, row: impl Into<Vec<f64>>) -> Result<(), RowLengthError> {
        let row = row.into();
        if row.len() != self.header.len() {
            return Err(RowLengthError {
                expected: self.header.len(),
                got: row.len(),
            });
        }
        self.rows.push(row);
        Ok(())
    }

    /// Drops rows whose first value is greater than `t` (restart from a checkpoint at `t`).
    pub fn truncate_after(&mut self, t: f64) {
        self.rows.retain(|r| r.first().is_some_and(|&v| v <= t));
    }

    pub fn header(&self) -> &[String] {
        &self.header
    }

    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Values of column `name`, if present.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    /// Rewrites the whole file atomically.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        write_atomic(path, self.to_string().as_bytes())
    }
}

impl fmt::Display for CsvSeries {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, h) in self.header.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            let cell = match self.units.get(i).filter(|u| !u.is_empty()) {
                Some(u) => format!("{h} [{u}]"),
                None => h.clone(),
            };
            if cell.contains([',', '"', '\n', '\r']) {
                write!(f, "\"{}\"", cell.replace('"', "\"\""))?;
            } else {
                f.write_str(&cell)?;
            }
        }
        f.write_str("\n")?;
        for row in &self.rows {
            for (i, v) in row.iter().enumerate() {
                if i > 0 {
                    f.write_str(",")?;
                }
                if self.integer.get(i) == Some(&true) && v.is_finite() {
                    write!(f, "{}", v.round() as i64)?;
                } else {
                    write!(f, "{v:.12e}")?;
                }
            }
            f.write_str("\n")?;
        }
        Ok(())
    }
}

/// Reads a header line and numeric rows. Blank lines are skipped; a malformed number or a
/// row of the wrong length is an `InvalidData` error naming the line.
pub fn read_csv(path: &Path) -> io::Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = fs::read_to_string(path)?;
    let bad = |line: usize, msg: String| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}:{line}: {msg}", path.display()),
        )
    };
    let (header, body) = split_header(&text).map_err(|m| bad(1, m))?;
    let mut rows = Vec::new();
    for (i, line) in body.lines().enumerate() {
        let lineno = i + header.lines + 1;
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let row = line
            .split(',')
            .map(|v| {
                v.trim()
                    .parse::<f64>()
                    .map_err(|e| bad(lineno, format!("bad number '{}': {e}", v.trim())))
            })
            .collect::<io::Result<Vec<f64>>>()?;
        if row.len() != header.names.len() {
            return Err(bad(
                lineno,
                format!("{} values, header has {}", row.len(), header.names.len()),
            ));
        }
        rows.push(row);
    }
    let names = header
        .names
        .iter()
        .map(|h| column_name(h).to_string())
        .collect();
    Ok((names, rows))
}

/// The unit of a header cell: `time [s]` → `s`; none without a bracket.
pub fn column_unit(cell: &str) -> Option<&str> {
    let cell = cell.trim();
    match cell.strip_suffix(']').and_then(|c| c.rsplit_once(" [")) {
        Some((name, unit)) if !name.is_empty() => Some(unit),
        _ => None,
    }
}

/// A header cell without its unit: `time [s]` → `time`; a cell without a bracket is kept.
pub fn column_name(cell: &str) -> &str {
    let cell = cell.trim();
    match cell.strip_suffix(']').and_then(|c| c.rsplit_once(" [")) {
        Some((name, _unit)) if !name.is_empty() => name,
        _ => cell,
    }
}

struct Header {
    names: Vec<String>,
    /// Physical lines the header spans (a quoted name may contain a line break).
    lines: usize,
}

/// Parses the header record (quoted fields allowed) and returns the remaining text.
fn split_header(text: &str) -> Result<(Header, &str), String> {
    if text.is_empty() {
        return Err("empty file".into());
    }
    let mut names = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut lines = 1;
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek().is_some_and(|&(_, n)| n == '"') => {
                chars.next();
                cur.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => {
                if c == '\n' {
                    lines += 1;
                }
                cur.push(c);
            }
            (false, '"') if cur.is_empty() => quoted = true,
            (false, ',') => names.push(std::mem::take(&mut cur)),
            (false, '\n') => {
                names.push(std::mem::take(&mut cur).trim_end_matches('\r').to_string());
                return Ok((Header { names, lines }, &text[i + 1..]));
            }
            (false, c) => cur.push(c),
        }
    }
    if quoted {
        return Err("unterminated quote in header".into());
    }
    names.push(cur.trim_end_matches('\r').to_string());
    Ok((Header { names, lines }, ""))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_in_the_header_integers_as_integers_and_readers_strip_the_bracket() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("g.csv");
        let mut s = CsvSeries::with_units([
            ("time", "s", false),
            ("step", "", true),
            ("area", "1", false),
        ]);
        s.push([0.5, 69.0, 0.25]).unwrap();
        s.write(&path).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "time [s],step,area [1]\n5.000000000000e-1,69,2.500000000000e-1\n"
        );
        let (names, rows) = read_csv(&path).unwrap();
        assert_eq!(names, ["time", "step", "area"]);
        assert_eq!(rows, [[0.5, 69.0, 0.25]]);
        assert_eq!(column_name("a.b [m/s]"), "a.b");
        assert_eq!(column_name("[odd]"), "[odd]");
        assert_eq!(column_name("plain"), "plain");
    }

    #[test]
    fn round_trips_through_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("series/energy.csv");
        let mut s = CsvSeries::new(["t", "kinetic", "odd, \"name\""]);
        let rows = [
            vec![0.0, 1.0, -2.5],
            vec![1e-7, 1.0 / 3.0, 6.02214076e23],
            vec![0.25, f64::NAN, f64::INFINITY],
        ];
        for r in &rows {
            s.push(r.clone()).unwrap();
        }
        s.write(&path).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("t,kinetic,\"odd, \"\"name\"\"\"\n0.000000000000e0,"));

        let (header, back) = read_csv(&path).unwrap();
        assert_eq!(header, s.header());
        assert_eq!(back.len(), rows.len());
        for (a, b) in back.iter().flatten().zip(rows.iter().flatten()) {
            if b.is_nan() {
                assert!(a.is_nan());
            } else if b.is_infinite() {
                assert_eq!(a, b);
            } else {
                assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
            }
        }
        let loaded = CsvSeries::load(&path).unwrap();
        assert_eq!(loaded.header(), s.header());
        assert_eq!(loaded.column("t").unwrap(), [0.0, 1e-7, 0.25]);
    }

    #[test]
    fn push_rejects_wrong_length() {
        let mut s = CsvSeries::new(["t", "x"]);
        assert_eq!(
            s.push([1.0]),
            Err(RowLengthError {
                expected: 2,
                got: 1
            })
        );
        assert!(s.push(vec![1.0, 2.0, 3.0]).is_err());
        assert!(s.rows().is_empty());
        s.push([1.0, 2.0]).unwrap();
        assert_eq!(s.rows().len(), 1);
    }

    #[test]
    fn truncate_after_first_column() {
        let mut s = CsvSeries::new(["t", "x"]);
        for i in 0..6 {
            s.push([i as f64 / 10.0, i as f64]).unwrap();
        }
        s.truncate_after(0.3);
        assert_eq!(s.column("x").unwrap(), [0.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn read_reports_bad_data() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.csv");
        fs::write(&path, "t,x\n1,2\n\n3,oops\n").unwrap();
        let err = read_csv(&path).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        assert!(err.to_string().contains(":4:"), "{err}");
        fs::write(&path, "t,x\r\n1,2\r\n3\r\n").unwrap();
        assert!(read_csv(&path).is_err());
        fs::write(&path, "t,x\r\n1,2\r\n").unwrap();
        assert_eq!(
            read_csv(&path).unwrap(),
            (vec!["t".into(), "x".into()], vec![vec![1.0, 2.0]])
        );
        fs::write(&path, "").unwrap();
        assert!(read_csv(&path).is_err());
    }

    #[test]
    fn header_only_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h.csv");
        CsvSeries::new(["t"]).write(&path).unwrap();
        assert_eq!(read_csv(&path).unwrap(), (vec!["t".to_string()], vec![]));
    }
}
