//! Hand-written VTK XML PolyData (`.vtp`) writer for particle clouds.
//!
//! Layout: version 1.0, little endian, `header_type="UInt64"`, every DataArray inline
//! `format="binary"`, i.e. base64 of `[u64 byte count][raw little-endian values]` encoded as
//! one stream. Each point also gets a vertex cell (`<Verts>`), because ParaView's default
//! Surface representation draws nothing for bare points.
//!
//! Fields borrow their data, so writing a frame copies nothing but the encoded output.

use std::fmt::Write as _;
use std::io;
use std::path::Path;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD;

use super::atomic::write_atomic;

/// Particle positions plus per-point fields to write as one PolyData piece.
#[derive(Debug, Clone)]
pub struct PointCloud<'a> {
    pub points: &'a [[f64; 3]],
    /// Each field must hold exactly one value (or one 3-vector) per point.
    pub fields: Vec<Field<'a>>,
}

/// One PointData array.
#[derive(Debug, Clone)]
pub enum Field<'a> {
    /// One component per point.
    Scalar { name: &'a str, data: FieldData<'a> },
    /// Three components per point, e.g. velocity.
    Vector { name: &'a str, data: &'a [[f64; 3]] },
}

/// Element type of a scalar field; maps to the VTK types Float64, Int32, UInt64 and UInt8.
#[derive(Debug, Clone, Copy)]
pub enum FieldData<'a> {
    F64(&'a [f64]),
    I32(&'a [i32]),
    U64(&'a [u64]),
    /// VTK's ghost flags (`vtkGhostType`) must be UInt8.
    U8(&'a [u8]),
}

/// Name and flag of VTK's ghost array: a cell whose `vtkGhostType` has this bit set is hidden
/// by ParaView without a filter (vtkDataSetAttributes::HIDDENCELL).
pub const GHOST_ARRAY: &str = "vtkGhostType";
pub const HIDDEN_CELL: u8 = 32;

impl FieldData<'_> {
    fn len(&self) -> usize {
        match self {
            FieldData::F64(d) => d.len(),
            FieldData::I32(d) => d.len(),
            FieldData::U64(d) => d.len(),
            FieldData::U8(d) => d.len(),
        }
    }

    fn vtk_type(&self) -> &'static str {
        match self {
            FieldData::F64(_) => "Float64",
            FieldData::I32(_) => "Int32",
            FieldData::U64(_) => "UInt64",
            FieldData::U8(_) => "UInt8",
        }
    }

    fn le_bytes(&self) -> Vec<u8> {
        match self {
            FieldData::F64(d) => d.iter().flat_map(|v| v.to_le_bytes()).collect(),
            FieldData::I32(d) => d.iter().flat_map(|v| v.to_le_bytes()).collect(),
            FieldData::U64(d) => d.iter().flat_map(|v| v.to_le_bytes()).collect(),
            FieldData::U8(d) => d.to_vec(),
        }
    }
}

impl Field<'_> {
    pub fn name(&self) -> &str {
        match self {
            Field::Scalar { name, .. } | Field::Vector { name, .. } => name,
        }
    }

    /// Number of tuples (points) the field covers.
    pub fn len(&self) -> usize {
        match self {
            Field::Scalar { data, .. } => data.len(),
            Field::Vector { data, .. } => data.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl PointCloud<'_> {
    /// Checks that every field has one tuple per point and that names are unique and non-empty
    /// (VTK silently drops or confuses arrays otherwise).
    pub fn validate(&self) -> io::Result<()> {
        let n = self.points.len();
        for (i, f) in self.fields.iter().enumerate() {
            let bad = |msg: String| Err(io::Error::new(io::ErrorKind::InvalidInput, msg));
            if f.name().is_empty() {
                return bad(format!("field #{i} has an empty name"));
            }
            if f.len() != n {
                return bad(format!(
                    "field '{}' has {} values for {n} points",
                    f.name(),
                    f.len()
                ));
            }
            if self.fields[..i].iter().any(|g| g.name() == f.name()) {
                return bad(format!("duplicate field name '{}'", f.name()));
            }
        }
        Ok(())
    }
}

/// Renders `cloud` as a VTK XML PolyData document.
///
/// The caller is responsible for consistent lengths (see [`PointCloud::validate`]; a
/// mismatched field would produce a file VTK rejects). [`write_polydata`] checks first.
pub fn polydata_xml(cloud: &PointCloud) -> Vec<u8> {
    let n = cloud.points.len();
    let mut s = String::with_capacity(256 + n * 40 * (2 + cloud.fields.len()));
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n",
    );
    s.push_str("  <PolyData>\n");
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );

    s.push_str("      <PointData>\n");
    for f in &cloud.fields {
        match f {
            Field::Scalar { name, data } => {
                data_array(&mut s, data.vtk_type(), name, 1, &data.le_bytes())
            }
            Field::Vector { name, data } => {
                data_array(&mut s, "Float64", name, 3, &vec3_bytes(data))
            }
        }
    }
    s.push_str("      </PointData>\n");
    s.push_str("      <CellData>\n      </CellData>\n");

    s.push_str("      <Points>\n");
    data_array(&mut s, "Float64", "Points", 3, &vec3_bytes(cloud.points));
    s.push_str("      </Points>\n");

    s.push_str("      <Verts>\n");
    let conn: Vec<u8> = (0..n as i64).flat_map(|i| i.to_le_bytes()).collect();
    let offs: Vec<u8> = (1..=n as i64).flat_map(|i| i.to_le_bytes()).collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    data_array(&mut s, "Int64", "offsets", 1, &offs);
    s.push_str("      </Verts>\n");

    s.push_str("    </Piece>\n  </PolyData>\n</VTKFile>\n");
    s.into_bytes()
}

/// Validates `cloud` and writes it to `path` atomically.
pub fn write_polydata(path: &Path, cloud: &PointCloud) -> io::Result<()> {
    cloud.validate()?;
    write_atomic(path, &polydata_xml(cloud))
}

/// A mesh of quadrilaterals (VTK_QUAD, type 9) with point and cell fields, written as one
/// UnstructuredGrid piece (shell parts).
#[derive(Debug, Clone)]
pub struct QuadMesh<'a> {
    pub points: &'a [[f64; 3]],
    /// Point indices of each quad, counter-clockwise.
    pub quads: &'a [[u32; 4]],
    /// One tuple per point.
    pub point_fields: Vec<Field<'a>>,
    /// One tuple per quad.
    pub cell_fields: Vec<Field<'a>>,
}

impl QuadMesh<'_> {
    /// Checks tuple counts, name uniqueness and point indices.
    pub fn validate(&self) -> io::Result<()> {
        let bad = |msg: String| Err(io::Error::new(io::ErrorKind::InvalidInput, msg));
        for (fields, n, what) in [
            (&self.point_fields, self.points.len(), "points"),
            (&self.cell_fields, self.quads.len(), "cells"),
        ] {
            for (i, f) in fields.iter().enumerate() {
                if f.name().is_empty() {
                    return bad(format!("field #{i} has an empty name"));
                }
                if f.len() != n {
                    return bad(format!(
                        "field '{}' has {} values for {n} {what}",
                        f.name(),
                        f.len()
                    ));
                }
                if fields[..i].iter().any(|g| g.name() == f.name()) {
                    return bad(format!("duplicate field name '{}'", f.name()));
                }
            }
        }
        if let Some(q) = self
            .quads
            .iter()
            .find(|q| q.iter().any(|&i| i as usize >= self.points.len()))
        {
            return bad(format!(
                "quad {q:?} refers to a point beyond {}",
                self.points.len()
            ));
        }
        Ok(())
    }
}

pub(crate) fn fields_xml(s: &mut String, fields: &[Field]) {
    for f in fields {
        match f {
            Field::Scalar { name, data } => {
                data_array(s, data.vtk_type(), name, 1, &data.le_bytes())
            }
            Field::Vector { name, data } => data_array(s, "Float64", name, 3, &vec3_bytes(data)),
        }
    }
}

/// Renders `mesh` as a VTK XML UnstructuredGrid document (same encoding as the PolyData
/// writer). [`write_unstructured`] validates first.
pub fn unstructured_xml(mesh: &QuadMesh) -> Vec<u8> {
    let n = mesh.points.len();
    let nc = mesh.quads.len();
    let mut s = String::with_capacity(512 + (n + nc) * 40 * (2 + mesh.point_fields.len()));
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n",
    );
    s.push_str("  <UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{nc}\">"
    );
    s.push_str("      <PointData>\n");
    fields_xml(&mut s, &mesh.point_fields);
    s.push_str("      </PointData>\n");
    s.push_str("      <CellData>\n");
    fields_xml(&mut s, &mesh.cell_fields);
    s.push_str("      </CellData>\n");
    s.push_str("      <Points>\n");
    data_array(&mut s, "Float64", "Points", 3, &vec3_bytes(mesh.points));
    s.push_str("      </Points>\n");
    s.push_str("      <Cells>\n");
    let conn: Vec<u8> = mesh
        .quads
        .iter()
        .flatten()
        .flat_map(|&i| (i as i64).to_le_bytes())
        .collect();
    let offs: Vec<u8> = (1..=nc as i64)
        .flat_map(|i| (4 * i).to_le_bytes())
        .collect();
    let types: Vec<u8> = vec![9u8; nc];
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    data_array(&mut s, "Int64", "offsets", 1, &offs);
    data_array(&mut s, "UInt8", "types", 1, &types);
    s.push_str("      </Cells>\n");
    s.push_str("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    s.into_bytes()
}

/// Validates `mesh` and writes it to `path` atomically.
pub fn write_unstructured(path: &Path, mesh: &QuadMesh) -> io::Result<()> {
    mesh.validate()?;
    write_atomic(path, &unstructured_xml(mesh))
}

pub(crate) fn vec3_bytes(v: &[[f64; 3]]) -> Vec<u8> {
    v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect()
}

pub(crate) fn data_array(s: &mut String, ty: &str, name: &str, components: usize, raw: &[u8]) {
    let _ = write!(
        s,
        "        <DataArray type=\"{ty}\" Name=\"{}\" NumberOfComponents=\"{components}\" \
         format=\"binary\">\n          ",
        xml_escape(name)
    );
    let mut payload = Vec::with_capacity(8 + raw.len());
    payload.extend_from_slice(&(raw.len() as u64).to_le_bytes());
    payload.extend_from_slice(raw);
    STANDARD.encode_string(&payload, s);
    s.push_str("\n        </DataArray>\n");
}

/// Escapes text for use inside a double-quoted XML attribute.
pub(crate) fn xml_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// A rectilinear grid (VTK RectilinearGrid, `.vtr`) with cell fields: the node coordinates
/// along each axis and one tuple per cell, x fastest.
#[derive(Debug, Clone)]
pub struct Rectilinear<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub cell_fields: Vec<Field<'a>>,
}

impl Rectilinear<'_> {
    fn cells(&self) -> usize {
        (self.x.len() - 1) * (self.y.len() - 1) * (self.z.len() - 1)
    }
}

/// Renders `grid` as a VTK XML RectilinearGrid document.
pub fn rectilinear_xml(grid: &Rectilinear) -> Vec<u8> {
    let (nx, ny, nz) = (grid.x.len() - 1, grid.y.len() - 1, grid.z.len() - 1);
    let mut s = String::with_capacity(256 + grid.cells() * 12 * (1 + grid.cell_fields.len()));
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str(
        "<VTKFile type=\"RectilinearGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n",
    );
    let _ = writeln!(
        s,
        "  <RectilinearGrid WholeExtent=\"0 {nx} 0 {ny} 0 {nz}\">"
    );
    let _ = writeln!(s, "    <Piece Extent=\"0 {nx} 0 {ny} 0 {nz}\">");
    s.push_str("      <CellData>\n");
    fields_xml(&mut s, &grid.cell_fields);
    s.push_str("      </CellData>\n      <Coordinates>\n");
    for (name, c) in [("x", grid.x), ("y", grid.y), ("z", grid.z)] {
        let raw: Vec<u8> = c.iter().flat_map(|v| v.to_le_bytes()).collect();
        data_array(&mut s, "Float64", name, 1, &raw);
    }
    s.push_str("      </Coordinates>\n    </Piece>\n  </RectilinearGrid>\n</VTKFile>\n");
    s.into_bytes()
}

/// Checks one tuple per cell and writes `grid` to `path` atomically.
pub fn write_rectilinear(path: &Path, grid: &Rectilinear) -> io::Result<()> {
    let n = grid.cells();
    if let Some(f) = grid.cell_fields.iter().find(|f| f.len() != n) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("field '{}' has {} values for {n} cells", f.name(), f.len()),
        ));
    }
    write_atomic(path, &rectilinear_xml(grid))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimal view of one DataArray element: attributes and decoded payload.
    struct Array {
        attrs: String,
        payload: Vec<u8>,
    }

    fn arrays(xml: &str) -> Vec<Array> {
        let mut out = Vec::new();
        let mut rest = xml;
        while let Some(start) = rest.find("<DataArray ") {
            let after = &rest[start..];
            let open_end = after.find('>').unwrap();
            let close = after.find("</DataArray>").unwrap();
            let body = after[open_end + 1..close].trim();
            let bytes = STANDARD.decode(body).unwrap();
            let len = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
            assert_eq!(len, bytes.len() - 8, "header byte count must match payload");
            out.push(Array {
                attrs: after[..open_end].to_string(),
                payload: bytes[8..].to_vec(),
            });
            rest = &after[close + 1..];
        }
        out
    }

    fn f64s(b: &[u8]) -> Vec<f64> {
        b.chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    fn i64s(b: &[u8]) -> Vec<i64> {
        b.chunks(8)
            .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    /// Checks tag nesting: every opened element is closed in order.
    fn assert_well_formed(xml: &str) {
        assert!(xml.starts_with("<?xml version=\"1.0\"?>"));
        let mut stack: Vec<String> = Vec::new();
        let mut rest = &xml[xml.find("?>").unwrap() + 2..];
        while let Some(lt) = rest.find('<') {
            let gt = rest[lt..].find('>').unwrap() + lt;
            let tag = &rest[lt + 1..gt];
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop().as_deref(), Some(name), "mismatched </{name}>");
            } else if !tag.ends_with('/') {
                stack.push(tag.split_whitespace().next().unwrap().to_string());
            }
            rest = &rest[gt + 1..];
        }
        assert!(stack.is_empty(), "unclosed: {stack:?}");
    }

    #[test]
    fn polydata_payloads_decode_to_input() {
        let points = [[0.0, 1.0, 2.0], [3.5, -4.25, 1e-300]];
        let rho = [1000.0, 999.5];
        let id = [7_i32, -3];
        let tag = [u64::MAX, 42];
        let vel = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let cloud = PointCloud {
            points: &points,
            fields: vec![
                Field::Scalar {
                    name: "rho",
                    data: FieldData::F64(&rho),
                },
                Field::Scalar {
                    name: "id",
                    data: FieldData::I32(&id),
                },
                Field::Scalar {
                    name: "tag<&>",
                    data: FieldData::U64(&tag),
                },
                Field::Vector {
                    name: "vel",
                    data: &vel,
                },
            ],
        };
        cloud.validate().unwrap();
        let xml = String::from_utf8(polydata_xml(&cloud)).unwrap();
        assert_well_formed(&xml);
        assert!(xml.contains("type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\""));
        assert!(xml.contains("header_type=\"UInt64\""));
        assert!(xml.contains("NumberOfPoints=\"2\" NumberOfVerts=\"2\""));
        assert!(xml.contains("Name=\"tag&lt;&amp;&gt;\""));

        let a = arrays(&xml);
        let names: Vec<&str> = a
            .iter()
            .map(|x| {
                let i = x.attrs.find("Name=\"").unwrap() + 6;
                &x.attrs[i..i + x.attrs[i..].find('"').unwrap()]
            })
            .collect();
        assert_eq!(
            names,
            [
                "rho",
                "id",
                "tag&lt;&amp;&gt;",
                "vel",
                "Points",
                "connectivity",
                "offsets"
            ]
        );
        assert_eq!(f64s(&a[0].payload), rho);
        assert!(a[1].attrs.contains("type=\"Int32\""));
        let ids: Vec<i32> = a[1]
            .payload
            .chunks(4)
            .map(|c| i32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(ids, id);
        assert!(a[2].attrs.contains("type=\"UInt64\""));
        let tags: Vec<u64> = a[2]
            .payload
            .chunks(8)
            .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(tags, tag);
        assert!(a[3].attrs.contains("NumberOfComponents=\"3\""));
        assert_eq!(f64s(&a[3].payload), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(f64s(&a[4].payload), [0.0, 1.0, 2.0, 3.5, -4.25, 1e-300]);
        assert!(a[5].attrs.contains("type=\"Int64\""));
        assert_eq!(i64s(&a[5].payload), [0, 1]);
        assert_eq!(i64s(&a[6].payload), [1, 2]);
    }

    #[test]
    fn empty_cloud_is_valid() {
        let cloud = PointCloud {
            points: &[],
            fields: vec![Field::Scalar {
                name: "rho",
                data: FieldData::F64(&[]),
            }],
        };
        cloud.validate().unwrap();
        let xml = String::from_utf8(polydata_xml(&cloud)).unwrap();
        assert_well_formed(&xml);
        assert!(xml.contains("NumberOfPoints=\"0\" NumberOfVerts=\"0\""));
        let a = arrays(&xml);
        assert_eq!(a.len(), 4);
        assert!(a.iter().all(|x| x.payload.is_empty()));
    }

    #[test]
    fn validate_rejects_bad_fields() {
        let points = [[0.0; 3]; 2];
        let short = [1.0];
        let ok = [1.0, 2.0];
        let mismatched = PointCloud {
            points: &points,
            fields: vec![Field::Scalar {
                name: "a",
                data: FieldData::F64(&short),
            }],
        };
        assert!(mismatched.validate().is_err());
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.vtp");
        assert!(write_polydata(&path, &mismatched).is_err());
        assert!(!path.exists());
        let dup = PointCloud {
            points: &points,
            fields: vec![
                Field::Scalar {
                    name: "a",
                    data: FieldData::F64(&ok),
                },
                Field::Scalar {
                    name: "a",
                    data: FieldData::F64(&ok),
                },
            ],
        };
        assert!(dup.validate().is_err());
    }

    #[test]
    fn write_polydata_writes_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("frames/f.vtp");
        let points = [[1.0, 2.0, 3.0]];
        let cloud = PointCloud {
            points: &points,
            fields: vec![],
        };
        write_polydata(&path, &cloud).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), polydata_xml(&cloud));
    }
}
