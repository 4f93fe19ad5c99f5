//! Node sets of a shell mesh chosen by the scene: a box, an edge of the mesh's bounding
//! rectangle (an end ring of a channel), the whole boundary, a slab about a plane, or a named
//! group of the mesh (a Gmsh physical group); the elements a node set holds; and the degrees
//! of freedom a support fixes.

use super::mesh::{Group, Mesh};
use crate::scene::schema::{NodeSelector, SupportFix};

/// Nodes picked by `sel` (initial positions), in index order. Coordinates within 1e-9 of the
/// mesh size of a box face or an edge count as on it.
pub fn select(mesh: &Mesh, sel: &NodeSelector) -> Vec<usize> {
    if let Some(name) = &sel.group {
        let mut nodes: Vec<usize> = groups(mesh, name)
            .flat_map(|g| g.nodes.iter().map(|&i| i as usize))
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        return nodes;
    }
    let (lo, hi) = bounds(mesh);
    let tol = 1e-9 * (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let on = mesh.boundary_nodes();
    let keep = |i: usize| -> bool {
        let x = mesh.nodes[i];
        if let Some(b) = &sel.region {
            return (0..3).all(|k| x[k] >= b.min[k] - tol && x[k] <= b.max[k] + tol);
        }
        if let Some(e) = &sel.edge {
            let Some((k, max)) = edge_axis(e) else {
                return false;
            };
            let at = if max { hi[k] } else { lo[k] };
            return on[i] && (x[k] - at).abs() <= tol;
        }
        if let Some(p) = &sel.plane {
            let n = [p.normal[0], p.normal[1], p.normal[2]];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            let d: f64 = (0..3).map(|k| (x[k] - p.point[k]) * n[k]).sum::<f64>() / len;
            return d.abs() <= p.distance + tol;
        }
        sel.boundary == Some(true) && on[i]
    };
    (0..mesh.nodes.len()).filter(|&i| keep(i)).collect()
}

/// The mesh's groups named `name` (a name may stand for groups of several dimensions).
pub fn groups<'a>(mesh: &'a Mesh, name: &'a str) -> impl Iterator<Item = &'a Group> + 'a {
    mesh.groups.iter().filter(move |g| g.name == name)
}

/// The elements of a selection: those of its surface groups for a group that has them (exactly
/// the group's elements), else those whose four corners are all in the selected nodes.
pub fn select_elements(mesh: &Mesh, sel: &NodeSelector) -> Vec<usize> {
    if let Some(name) = &sel.group {
        let mut e: Vec<usize> = groups(mesh, name)
            .flat_map(|g| g.elements.iter().map(|&i| i as usize))
            .collect();
        if !e.is_empty() {
            e.sort_unstable();
            e.dedup();
            return e;
        }
    }
    elements_within(mesh, &select(mesh, sel))
}

/// The elements whose four corners are all among `nodes` (sorted node indices).
pub fn elements_within(mesh: &Mesh, nodes: &[usize]) -> Vec<usize> {
    let mut inside = vec![false; mesh.nodes.len()];
    for &i in nodes {
        inside[i] = true;
    }
    (0..mesh.quads.len())
        .filter(|&e| mesh.quads[e].iter().all(|&i| inside[i as usize]))
        .collect()
}

/// "-x" → (0, false), "+y" → (1, true), "+z" → (2, true); None for anything else. The
/// validator allows x and y on flat meshes and z on a channel only.
pub fn edge_axis(name: &str) -> Option<(usize, bool)> {
    match name {
        "-x" => Some((0, false)),
        "+x" => Some((0, true)),
        "-y" => Some((1, false)),
        "+y" => Some((1, true)),
        "-z" => Some((2, false)),
        "+z" => Some((2, true)),
        _ => None,
    }
}

fn bounds(mesh: &Mesh) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for x in &mesh.nodes {
        for k in 0..3 {
            lo[k] = lo[k].min(x[k]);
            hi[k] = hi[k].max(x[k]);
        }
    }
    (lo, hi)
}

/// Degrees of freedom (u, v, w, θ_x, θ_y, θ_z) a support fixes at rest; a velocity or
/// displacement support fixes none here (it prescribes them instead).
pub fn fixed_dofs(fix: &SupportFix) -> [bool; 6] {
    match fix {
        SupportFix::Clamped => [true; 6],
        SupportFix::SimplySupported => [true, true, true, false, false, false],
        // The mirror keeps the rotation about the normal and flips the two in the plane.
        SupportFix::Symmetry(k) => {
            std::array::from_fn(|d| if d < 3 { d == *k } else { d - 3 != *k })
        }
        SupportFix::Dofs(d) => *d,
        // Prescribed components are fixed by the part when it is given their histories.
        SupportFix::Velocity(_) | SupportFix::Prescribed { .. } => [false; 6],
    }
}
