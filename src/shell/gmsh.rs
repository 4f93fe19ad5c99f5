//! Reading a Gmsh mesh (.msh, ASCII format 4.1 or 2.2): its quads, and its triangles as
//! degenerate quads (third node repeated). Lines and points (boundary entities) are not
//! elements of the shell, but they and the surfaces carry the physical groups, which become
//! the mesh's named node and element sets ([`Group`]); volume and higher-order elements are
//! refused. Hand-written: the two ASCII layouts are a few dozen lines each, and every error
//! names the line.

use std::collections::HashMap;

use super::element::V3;
use super::mesh::{Group, Mesh};

/// What is wrong with a mesh file, at a 1-based line (0: the file as a whole).
#[derive(Debug, Clone, PartialEq)]
pub struct GmshError {
    pub line: usize,
    pub message: String,
}

impl std::fmt::Display for GmshError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

fn err<T>(line: usize, message: impl Into<String>) -> Result<T, GmshError> {
    Err(GmshError {
        line,
        message: message.into(),
    })
}

/// Lines of the file with their numbers, blank lines skipped.
struct Lines<'a> {
    it: std::iter::Peekable<Box<dyn Iterator<Item = (usize, &'a str)> + 'a>>,
    last: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        let it: Box<dyn Iterator<Item = (usize, &'a str)>> = Box::new(
            text.lines()
                .enumerate()
                .map(|(i, l)| (i + 1, l.trim()))
                .filter(|(_, l)| !l.is_empty()),
        );
        Lines {
            it: it.peekable(),
            last: 0,
        }
    }

    fn next(&mut self, what: &str) -> Result<(usize, &'a str), GmshError> {
        match self.it.next() {
            Some((n, l)) => {
                self.last = n;
                Ok((n, l))
            }
            None => err(
                self.last,
                format!("the file ends where {what} was expected"),
            ),
        }
    }

    /// The next line split into numbers of type T, at least `min` of them.
    fn numbers<T: std::str::FromStr>(
        &mut self,
        what: &str,
        min: usize,
    ) -> Result<(usize, Vec<T>), GmshError> {
        let (n, l) = self.next(what)?;
        let v: Result<Vec<T>, _> = l.split_whitespace().map(str::parse).collect();
        match v {
            Ok(v) if v.len() >= min => Ok((n, v)),
            Ok(v) => err(
                n,
                format!("{what}: {} numbers, at least {min} expected", v.len()),
            ),
            Err(_) => err(n, format!("{what}: `{l}` is not a list of numbers")),
        }
    }

    fn expect(&mut self, tag: &str) -> Result<(), GmshError> {
        let (n, l) = self.next(tag)?;
        if l == tag {
            Ok(())
        } else {
            err(n, format!("`{l}` where {tag} was expected"))
        }
    }
}

/// Nodes per element of Gmsh's element types that may appear in a shell mesh.
fn element_nodes(kind: usize) -> Option<usize> {
    match kind {
        15 => Some(1), // point
        1 => Some(2),  // line
        2 => Some(3),  // triangle
        3 => Some(4),  // quadrangle
        _ => None,
    }
}

/// Parses the text of a .msh file into a mesh (node tags renumbered in file order).
pub fn parse(text: &str, label: &str) -> Result<Mesh, GmshError> {
    let mut lines = Lines::new(text);
    lines.expect("$MeshFormat")?;
    let (n, head) = lines.next("the format line")?;
    let fields: Vec<&str> = head.split_whitespace().collect();
    if fields.len() < 3 {
        return err(n, format!("`{head}` is not `version file-type data-size`"));
    }
    if fields[1] != "0" {
        return err(
            n,
            "a binary .msh file; save it as ASCII (Gmsh: File > Export, format 4.1 ASCII)",
        );
    }
    let version = fields[0];
    let v4 = match version {
        "4.1" => true,
        "2.2" => false,
        _ => {
            return err(
                n,
                format!("format {version}; version 4.1 or 2.2 is read (Gmsh: -format msh41)"),
            );
        }
    };
    lines.expect("$EndMeshFormat")?;
    let mut nodes: Vec<V3> = Vec::new();
    let mut index: HashMap<u64, u32> = HashMap::new();
    let mut quads: Vec<[u32; 4]> = Vec::new();
    let mut raw: Vec<(usize, Vec<u64>)> = Vec::new();
    let mut seen_nodes = false;
    // Physical groups: names by (dimension, tag); the physical tags of each v4 entity; and per
    // element (surface elements in `raw` order, then points and lines) its dimension, physical
    // tags and node tags.
    let mut names: HashMap<(u8, u64), String> = HashMap::new();
    let mut entities: HashMap<(u8, u64), Vec<u64>> = HashMap::new();
    let mut surface_tags: Vec<Vec<u64>> = Vec::new();
    let mut lower: Vec<(u8, Vec<u64>, Vec<u64>)> = Vec::new();
    while let Some(&(n, l)) = lines.it.peek() {
        lines.it.next();
        lines.last = n;
        match l {
            "$Nodes" if v4 => {
                let (_, h) = lines.numbers::<u64>("the $Nodes header", 4)?;
                for _ in 0..h[0] {
                    let (bn, b) = lines.numbers::<u64>("a node block header", 4)?;
                    if b[2] != 0 {
                        return err(bn, "parametric nodes; save without parametric coordinates");
                    }
                    let count = b[3] as usize;
                    let mut tags = Vec::with_capacity(count);
                    for _ in 0..count {
                        let (tn, t) = lines.numbers::<u64>("a node tag", 1)?;
                        tags.push((tn, t[0]));
                    }
                    for (tn, tag) in tags {
                        let (_, x) = lines.numbers::<f64>("node coordinates x y z", 3)?;
                        if index.insert(tag, nodes.len() as u32).is_some() {
                            return err(tn, format!("node {tag} is defined twice"));
                        }
                        nodes.push([x[0], x[1], x[2]]);
                    }
                }
                lines.expect("$EndNodes")?;
                seen_nodes = true;
            }
            "$Nodes" => {
                let (_, h) = lines.numbers::<u64>("the node count", 1)?;
                for _ in 0..h[0] {
                    let (tn, x) = lines.numbers::<f64>("a node `tag x y z`", 4)?;
                    let tag = x[0] as u64;
                    if index.insert(tag, nodes.len() as u32).is_some() {
                        return err(tn, format!("node {tag} is defined twice"));
                    }
                    nodes.push([x[1], x[2], x[3]]);
                }
                lines.expect("$EndNodes")?;
                seen_nodes = true;
            }
            "$Elements" if v4 => {
                let (_, h) = lines.numbers::<u64>("the $Elements header", 4)?;
                for _ in 0..h[0] {
                    let (bn, b) = lines.numbers::<u64>("an element block header", 4)?;
                    let kind = b[2] as usize;
                    let Some(k) = element_nodes(kind) else {
                        return err(bn, unsupported(kind));
                    };
                    let dim = b[0] as u8;
                    let phys = entities.get(&(dim, b[1])).cloned().unwrap_or_default();
                    for _ in 0..b[3] {
                        let (en, e) = lines.numbers::<u64>("an element `tag nodes...`", 1 + k)?;
                        if k >= 3 {
                            raw.push((en, e[1..1 + k].to_vec()));
                            surface_tags.push(phys.clone());
                        } else if !phys.is_empty() {
                            lower.push((dim, phys.clone(), e[1..1 + k].to_vec()));
                        }
                    }
                }
                lines.expect("$EndElements")?;
            }
            "$Elements" => {
                let (_, h) = lines.numbers::<u64>("the element count", 1)?;
                for _ in 0..h[0] {
                    let (en, e) = lines.numbers::<u64>("an element `tag type ntags ...`", 3)?;
                    let kind = e[1] as usize;
                    let Some(k) = element_nodes(kind) else {
                        return err(en, unsupported(kind));
                    };
                    let start = 3 + e[2] as usize;
                    if e.len() < start + k {
                        return err(en, format!("{} numbers, {} expected", e.len(), start + k));
                    }
                    // The first tag is the physical group (0: none).
                    let phys: Vec<u64> =
                        (e[2] > 0 && e[3] > 0).then_some(e[3]).into_iter().collect();
                    if k >= 3 {
                        raw.push((en, e[start..start + k].to_vec()));
                        surface_tags.push(phys);
                    } else if !phys.is_empty() {
                        let dim = if k == 1 { 0 } else { 1 };
                        lower.push((dim, phys, e[start..start + k].to_vec()));
                    }
                }
                lines.expect("$EndElements")?;
            }
            "$PhysicalNames" => {
                let (_, h) = lines.numbers::<u64>("the physical name count", 1)?;
                for _ in 0..h[0] {
                    let (pn, p) = lines.next("a physical name `dim tag \"name\"`")?;
                    let mut f = p.splitn(3, char::is_whitespace);
                    let dim = f.next().and_then(|d| d.parse::<u8>().ok());
                    let tag = f.next().and_then(|t| t.parse::<u64>().ok());
                    let name = f.next().map(|s| s.trim().trim_matches('"').to_string());
                    let (Some(dim), Some(tag), Some(name)) = (dim, tag, name) else {
                        return err(pn, format!("`{p}` is not `dim tag \"name\"`"));
                    };
                    names.insert((dim, tag), name);
                }
                lines.expect("$EndPhysicalNames")?;
            }
            "$Entities" if v4 => {
                let (_, h) = lines.numbers::<u64>("the $Entities header", 4)?;
                for dim in 0..4u8 {
                    // A point's physical tags follow its x y z, a curve's, surface's or
                    // volume's its bounding box.
                    let at = if dim == 0 { 4 } else { 7 };
                    for _ in 0..h[dim as usize] {
                        let (en, e) = lines.numbers::<f64>("an entity", at + 1)?;
                        let count = e[at] as usize;
                        if e.len() < at + 1 + count {
                            return err(
                                en,
                                format!("{count} physical tags announced, fewer given"),
                            );
                        }
                        let tags = e[at + 1..at + 1 + count].iter().map(|&t| t.abs() as u64);
                        entities.insert((dim, e[0] as u64), tags.collect());
                    }
                }
                lines.expect("$EndEntities")?;
            }
            _ if l.starts_with("$End") => return err(n, format!("`{l}` without its section")),
            _ if l.starts_with('$') => {
                // Another section ($Entities, $PhysicalNames, ...): skipped to its end.
                let end = format!("$End{}", &l[1..]);
                loop {
                    let (_, x) = lines.next(&end)?;
                    if x == end {
                        break;
                    }
                }
            }
            _ => return err(n, format!("`{l}` outside any section")),
        }
    }
    if !seen_nodes {
        return err(lines.last, "no $Nodes section");
    }
    for (en, tags) in raw {
        let mut q = [0u32; 4];
        for (k, t) in tags.iter().enumerate() {
            q[k] = match index.get(t) {
                Some(&i) => i,
                None => return err(en, format!("node {t} is not defined in $Nodes")),
            };
        }
        if tags.len() == 3 {
            q[3] = q[2];
        }
        quads.push(q);
    }
    if quads.is_empty() {
        return err(
            lines.last,
            "no quadrangles or triangles (a shell mesh needs 2-D elements)",
        );
    }
    // Keep only the nodes the elements use (Gmsh writes geometry points and the like too).
    let mut used = vec![u32::MAX; nodes.len()];
    let mut kept = Vec::new();
    for q in &mut quads {
        for i in q.iter_mut() {
            if used[*i as usize] == u32::MAX {
                used[*i as usize] = kept.len() as u32;
                kept.push(nodes[*i as usize]);
            }
            *i = used[*i as usize];
        }
    }
    let groups = physical_groups(&names, &surface_tags, &lower, &index, &used, &quads);
    let tris = quads.iter().filter(|q| q[2] == q[3]).count();
    Ok(Mesh {
        label: format!(
            "{label} ({} quads{})",
            quads.len() - tris,
            if tris > 0 {
                format!(", {tris} triangles as degenerate quads")
            } else {
                String::new()
            }
        ),
        nodes: kept,
        quads,
        groups,
    })
}

/// The physical groups as named sets of the mesh's (renumbered) nodes and quads. `used` maps a
/// node's file-order index to its mesh index (u32::MAX: used by no surface element, dropped);
/// a group without a name in $PhysicalNames is named by its number.
fn physical_groups(
    names: &HashMap<(u8, u64), String>,
    surface_tags: &[Vec<u64>],
    lower: &[(u8, Vec<u64>, Vec<u64>)],
    index: &HashMap<u64, u32>,
    used: &[u32],
    quads: &[[u32; 4]],
) -> Vec<Group> {
    let mut sets: std::collections::BTreeMap<(u8, u64), (Vec<u32>, Vec<u32>)> = Default::default();
    let node = |t: &u64| {
        index
            .get(t)
            .map(|&i| used[i as usize])
            .filter(|&i| i != u32::MAX)
    };
    for (e, tags) in surface_tags.iter().enumerate() {
        for &t in tags {
            sets.entry((2, t)).or_default().1.push(e as u32);
        }
    }
    for (dim, tags, nodes) in lower {
        for &t in tags {
            let set = &mut sets.entry((*dim, t)).or_default().0;
            set.extend(nodes.iter().filter_map(node));
        }
    }
    sets.into_iter()
        .map(|((dim, tag), (mut nodes, elements))| {
            nodes.extend(elements.iter().flat_map(|&e| quads[e as usize]));
            nodes.sort_unstable();
            nodes.dedup();
            Group {
                name: names
                    .get(&(dim, tag))
                    .cloned()
                    .unwrap_or_else(|| tag.to_string()),
                dim,
                nodes,
                elements,
            }
        })
        .collect()
}

fn unsupported(kind: usize) -> String {
    format!(
        "element type {kind} is not read: a shell mesh has first-order quadrangles (3) or \
         triangles (2), with lines (1) and points (15) skipped; mesh the surface with order 1"
    )
}

/// Reads a .msh file; errors name the file.
pub fn read(path: &std::path::Path) -> Result<Mesh, GmshError> {
    let text = std::fs::read_to_string(path).map_err(|e| GmshError {
        line: 0,
        message: format!("cannot read it: {e}"),
    })?;
    parse(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    const V41: &str = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n\
        $Entities\n0 0 1 0\n1 0 0 0 1 1 0 0 0\n$EndEntities\n\
        $Nodes\n1 6 1 6\n2 1 0 6\n1\n2\n3\n4\n5\n6\n\
        0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n$EndNodes\n\
        $Elements\n2 3 1 3\n1 1 1 1\n3 1 2\n2 1 3 2\n1 1 2 5 4\n2 2 3 6 5\n$EndElements\n";

    #[test]
    fn reads_format_41_quads_and_triangles() {
        let m = parse(V41, "t.msh").unwrap();
        assert_eq!(m.nodes.len(), 6);
        assert_eq!(m.quads.len(), 2);
        assert_eq!(m.quads[0], [0, 1, 2, 3]);
        assert_eq!(m.quads[1], [1, 4, 5, 2]);
        assert_eq!(m.nodes[4], [2.0, 0.0, 0.0]);
    }

    #[test]
    fn reads_format_22_with_a_triangle() {
        let t = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n10 0 0 0\n11 1 0 0\n\
                 12 1 1 0\n13 0 1 0\n$EndNodes\n$Elements\n2\n1 1 2 0 1 10 11\n\
                 2 2 2 0 1 10 11 12\n$EndElements\n";
        let m = parse(t, "t.msh").unwrap();
        assert_eq!(m.quads, vec![[0, 1, 2, 2]]);
        assert_eq!(m.nodes.len(), 3);
        assert!(m.label.contains("1 triangles"), "{}", m.label);
    }

    #[test]
    fn format_22_physical_tags_make_groups() {
        // A line (physical 5, unnamed) and a quad (physical 7, "skin"); node 20 is unused.
        let t = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 7 \"skin\"\n\
                 $EndPhysicalNames\n$Nodes\n5\n10 0 0 0\n11 1 0 0\n12 1 1 0\n13 0 1 0\n\
                 20 5 5 5\n$EndNodes\n$Elements\n3\n1 1 2 5 1 10 11\n2 3 2 7 1 10 11 12 13\n\
                 3 15 2 0 1 20\n$EndElements\n";
        let m = parse(t, "t.msh").unwrap();
        let g: Vec<(&str, u8, &[u32], &[u32])> = m
            .groups
            .iter()
            .map(|g| (g.name.as_str(), g.dim, &g.nodes[..], &g.elements[..]))
            .collect();
        assert_eq!(
            g,
            [
                ("5", 1, &[0, 1][..], &[][..]),
                ("skin", 2, &[0, 1, 2, 3][..], &[0][..])
            ]
        );
    }

    #[test]
    fn errors_name_the_line() {
        let bad = V41.replace("2 2 3 6 5", "2 2 3 6 9");
        let e = parse(&bad, "t").unwrap_err();
        assert_eq!(e.line, 30, "{e}");
        assert!(e.message.contains("node 9 is not defined"), "{e}");
        let e = parse(&V41.replace("4.1 0 8", "4.1 1 8"), "t").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.message.contains("binary"));
        let e = parse(&V41.replace("2 1 3 2", "2 1 4 2"), "t").unwrap_err();
        assert!(e.message.contains("element type 4"), "{e}");
        let e = parse(&V41.replace("1 1 0\n", "1 x 0\n"), "t").unwrap_err();
        assert_eq!(e.line, 21, "{e}");
        let e = parse(&V41[..V41.len() - 13], "t").unwrap_err();
        assert!(e.message.contains("ends"), "{e}");
    }
}
