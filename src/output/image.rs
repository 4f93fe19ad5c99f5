//! VTK XML ImageData (`.vti`) for lattices and PolyData with lines (`.vtp`) for discs joined
//! by bonds, in the encoding of [`super::vtk`] (inline base64 binary, UInt64 headers).

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use super::atomic::write_atomic;
use super::vtk::{Field, data_array, fields_xml, vec3_bytes};

/// A uniform grid of points (VTK ImageData) with one tuple per point, x fastest.
#[derive(Debug, Clone)]
pub struct Image<'a> {
    /// Position of the first point, m.
    pub origin: [f64; 3],
    pub spacing: [f64; 3],
    /// Points along x, y, z (each ≥ 1).
    pub points: [usize; 3],
    pub point_fields: Vec<Field<'a>>,
}

pub fn image_xml(img: &Image) -> Vec<u8> {
    let [nx, ny, nz] = img.points.map(|n| n.max(1) - 1);
    let n = img.points.iter().product::<usize>();
    let mut s = String::with_capacity(512 + n * 12 * (1 + img.point_fields.len()));
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n",
    );
    let [ox, oy, oz] = img.origin;
    let [dx, dy, dz] = img.spacing;
    let _ = writeln!(
        s,
        "  <ImageData WholeExtent=\"0 {nx} 0 {ny} 0 {nz}\" Origin=\"{ox:e} {oy:e} {oz:e}\" \
         Spacing=\"{dx:e} {dy:e} {dz:e}\">"
    );
    let _ = writeln!(s, "    <Piece Extent=\"0 {nx} 0 {ny} 0 {nz}\">");
    s.push_str("      <PointData>\n");
    fields_xml(&mut s, &img.point_fields);
    s.push_str("      </PointData>\n      <CellData>\n      </CellData>\n");
    s.push_str("    </Piece>\n  </ImageData>\n</VTKFile>\n");
    s.into_bytes()
}

/// Checks one tuple per point and writes `img` atomically.
pub fn write_image(path: &Path, img: &Image) -> io::Result<()> {
    let n: usize = img.points.iter().product();
    if let Some(f) = img.point_fields.iter().find(|f| f.len() != n) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("field '{}' has {} values for {n} points", f.name(), f.len()),
        ));
    }
    write_atomic(path, &image_xml(img))
}

/// Points with a vertex each and straight lines between pairs of them (discs and bonds).
#[derive(Debug, Clone)]
pub struct PointsAndLines<'a> {
    pub points: &'a [[f64; 3]],
    pub lines: &'a [[u32; 2]],
    pub point_fields: Vec<Field<'a>>,
}

pub fn points_and_lines_xml(p: &PointsAndLines) -> Vec<u8> {
    let n = p.points.len();
    let m = p.lines.len();
    let mut s = String::with_capacity(512 + (n + m) * 40 * (2 + p.point_fields.len()));
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n  <PolyData>\n",
    );
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"{m}\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s.push_str("      <PointData>\n");
    fields_xml(&mut s, &p.point_fields);
    s.push_str("      </PointData>\n      <CellData>\n      </CellData>\n      <Points>\n");
    data_array(&mut s, "Float64", "Points", 3, &vec3_bytes(p.points));
    s.push_str("      </Points>\n      <Verts>\n");
    let conn: Vec<u8> = (0..n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let offs: Vec<u8> = (1..=n as i64).flat_map(|i| i.to_le_bytes()).collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    data_array(&mut s, "Int64", "offsets", 1, &offs);
    s.push_str("      </Verts>\n      <Lines>\n");
    let conn: Vec<u8> = p
        .lines
        .iter()
        .flatten()
        .flat_map(|&i| i64::from(i).to_le_bytes())
        .collect();
    let offs: Vec<u8> = (1..=m as i64).flat_map(|i| (2 * i).to_le_bytes()).collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    data_array(&mut s, "Int64", "offsets", 1, &offs);
    s.push_str("      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    s.into_bytes()
}

/// Checks tuple counts and point indices and writes atomically.
pub fn write_points_and_lines(path: &Path, p: &PointsAndLines) -> io::Result<()> {
    let n = p.points.len();
    let bad = |msg: String| Err(io::Error::new(io::ErrorKind::InvalidInput, msg));
    if let Some(f) = p.point_fields.iter().find(|f| f.len() != n) {
        return bad(format!(
            "field '{}' has {} values for {n} points",
            f.name(),
            f.len()
        ));
    }
    if p.lines.iter().flatten().any(|&i| i as usize >= n) {
        return bad(format!("a line names a point beyond the {n} points"));
    }
    write_atomic(path, &points_and_lines_xml(p))
}
