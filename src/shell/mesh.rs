//! Shell meshes: node positions and counter-clockwise quads, generated (rectangle, circle,
//! channel) or read from a file ([`super::gmsh`]).

use super::element::V3;

/// Nodes and quads of a shell part; `label` says where they came from (run summary).
#[derive(Debug, Clone)]
pub struct Mesh {
    pub nodes: Vec<V3>,
    pub quads: Vec<[u32; 4]>,
    pub label: String,
    /// Named node and element sets (the physical groups of a Gmsh file).
    pub groups: Vec<Group>,
}

/// A named set of a mesh: a Gmsh physical group of points (dimension 0), curves (1) or
/// surfaces (2). `nodes` are the mesh nodes of its elements (sorted, each once), `elements`
/// the quads of a surface group (sorted; empty for points and curves).
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub name: String,
    pub dim: u8,
    pub nodes: Vec<u32>,
    pub elements: Vec<u32>,
}

impl Mesh {
    /// Edges used by one quad only, as (node, node) in the quad's order.
    pub fn boundary_edges(&self) -> Vec<[u32; 2]> {
        let mut edges: Vec<([u32; 2], [u32; 2])> = self
            .quads
            .iter()
            .flat_map(|q| (0..4).map(move |c| [q[c], q[(c + 1) % 4]]))
            .filter(|e| e[0] != e[1])
            .map(|e| ([e[0].min(e[1]), e[0].max(e[1])], e))
            .collect();
        edges.sort_unstable();
        let mut out = Vec::new();
        let mut i = 0;
        while i < edges.len() {
            let mut j = i + 1;
            while j < edges.len() && edges[j].0 == edges[i].0 {
                j += 1;
            }
            if j - i == 1 {
                out.push(edges[i].1);
            }
            i = j;
        }
        out
    }

    /// Whether each node lies on a boundary edge.
    pub fn boundary_nodes(&self) -> Vec<bool> {
        let mut on = vec![false; self.nodes.len()];
        for e in self.boundary_edges() {
            on[e[0] as usize] = true;
            on[e[1] as usize] = true;
        }
        on
    }
}

/// A flat nx × ny grid of quads in the plane z = origin[2]; node (i, j) has index
/// i + j (nx + 1).
#[derive(Debug, Clone, Copy)]
pub struct RectangleGrid {
    pub origin: V3,
    pub size: [f64; 2],
    pub cells: [usize; 2],
}

impl RectangleGrid {
    /// Node positions and counter-clockwise quads (normal +z).
    pub fn nodes_and_quads(&self) -> (Vec<V3>, Vec<[u32; 4]>) {
        let [nx, ny] = self.cells;
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push([
                    self.origin[0] + self.size[0] * i as f64 / nx as f64,
                    self.origin[1] + self.size[1] * j as f64 / ny as f64,
                    self.origin[2],
                ]);
            }
        }
        let id = |i: usize, j: usize| (i + j * (nx + 1)) as u32;
        let mut quads = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (nodes, quads)
    }

    pub fn mesh(&self) -> Mesh {
        let (nodes, quads) = self.nodes_and_quads();
        Mesh {
            nodes,
            quads,
            label: format!("{}×{} rectangle", self.cells[0], self.cells[1]),
            groups: Vec::new(),
        }
    }
}

/// A flat disc in the plane z = centre[2] by the usual "O-grid": a square core of n × n quads
/// (half-side half the radius) and four mapped blocks of n × m quads between the core's sides
/// and the quarter circles, blended linearly along each ray. Node count (n + 1)² + 4nm.
#[derive(Debug, Clone, Copy)]
pub struct CircleGrid {
    pub centre: V3,
    pub radius: f64,
    /// [n, m]: quads along a core side (and a quarter circle), quads across an outer block.
    pub cells: [usize; 2],
}

impl CircleGrid {
    pub fn mesh(&self) -> Mesh {
        let [n, m] = self.cells;
        let (r, b) = (self.radius, 0.5 * self.radius);
        let c = self.centre;
        let mut nodes = Vec::with_capacity((n + 1) * (n + 1) + 4 * n * m);
        for j in 0..=n {
            for i in 0..=n {
                let s = |k: usize| -b + 2.0 * b * k as f64 / n as f64;
                nodes.push([c[0] + s(i), c[1] + s(j), c[2]]);
            }
        }
        let core = |i: usize, j: usize| (i + j * (n + 1)) as u32;
        let ring = 4 * n;
        // Core boundary node of ring position p (counter-clockwise from the corner (−b, −b)).
        let core_at = |p: usize| {
            let (side, i) = ((p % ring) / n, (p % ring) % n);
            match side {
                0 => core(i, 0),
                1 => core(n, i),
                2 => core(n - i, n),
                _ => core(0, n - i),
            }
        };
        let base = nodes.len() as u32;
        let id = |k: usize, p: usize| {
            if k == 0 {
                core_at(p)
            } else {
                base + ((k - 1) * ring + p % ring) as u32
            }
        };
        for k in 1..=m {
            let t = k as f64 / m as f64;
            for p in 0..ring {
                let s = nodes[core_at(p) as usize];
                let angle = std::f64::consts::PI * (-0.75 + 0.5 * p as f64 / n as f64);
                let a = [c[0] + r * angle.cos(), c[1] + r * angle.sin()];
                nodes.push([
                    (1.0 - t) * s[0] + t * a[0],
                    (1.0 - t) * s[1] + t * a[1],
                    c[2],
                ]);
            }
        }
        let mut quads = Vec::with_capacity(n * n + 4 * n * m);
        for j in 0..n {
            for i in 0..n {
                quads.push([
                    core(i, j),
                    core(i + 1, j),
                    core(i + 1, j + 1),
                    core(i, j + 1),
                ]);
            }
        }
        for k in 0..m {
            for p in 0..ring {
                // Inner ring outward, then along the outer ring: counter-clockwise (+z).
                quads.push([id(k, p), id(k + 1, p), id(k + 1, p + 1), id(k, p + 1)]);
            }
        }
        Mesh {
            nodes,
            quads,
            label: format!("O-grid disc (core {n}×{n}, 4 blocks {n}×{m})"),
            groups: Vec::new(),
        }
    }
}

/// The four side walls of a rectangular tube [x, x + a] × [y, y + b] along z from z to z + L,
/// open at both ends: one ring of 2(na + nb) nodes per level (the vertical corner edges
/// shared by the two walls that meet there), nl + 1 levels. Node (p, k), p counter-clockwise
/// round the ring from the corner (x, y) seen from +z, has index p + k · 2(na + nb); quads
/// run along the ring then up, so every normal (ring tangent × e_z) points out of the tube.
#[derive(Debug, Clone, Copy)]
pub struct ChannelGrid {
    pub origin: V3,
    /// [a, b, L]
    pub size: [f64; 3],
    /// [na, nb, nl]: cells along a, b and L.
    pub cells: [usize; 3],
}

impl ChannelGrid {
    pub fn mesh(&self) -> Mesh {
        let [na, nb, nl] = self.cells;
        let [a, b, l] = self.size;
        let o = self.origin;
        let ring = 2 * (na + nb);
        // Position on the ring of node p: the -y wall, +x, +y, then -x.
        let at = |p: usize| -> [f64; 2] {
            let f = |i: usize, n: usize| i as f64 / n as f64;
            if p < na {
                [a * f(p, na), 0.0]
            } else if p < na + nb {
                [a, b * f(p - na, nb)]
            } else if p < 2 * na + nb {
                [a * (1.0 - f(p - na - nb, na)), b]
            } else {
                [0.0, b * (1.0 - f(p - 2 * na - nb, nb))]
            }
        };
        let mut nodes = Vec::with_capacity(ring * (nl + 1));
        for k in 0..=nl {
            for p in 0..ring {
                let [x, y] = at(p);
                nodes.push([o[0] + x, o[1] + y, o[2] + l * k as f64 / nl as f64]);
            }
        }
        let id = |p: usize, k: usize| (p % ring + k * ring) as u32;
        let mut quads = Vec::with_capacity(ring * nl);
        for k in 0..nl {
            for p in 0..ring {
                quads.push([id(p, k), id(p + 1, k), id(p + 1, k + 1), id(p, k + 1)]);
            }
        }
        Mesh {
            nodes,
            quads,
            label: format!("channel ({na}×{nb} across, {nl} along)"),
            groups: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed area of a quad (z-component of the two diagonals' cross product / 2).
    fn area(m: &Mesh, q: &[u32; 4]) -> f64 {
        let p = q.map(|i| m.nodes[i as usize]);
        0.5 * ((p[2][0] - p[0][0]) * (p[3][1] - p[1][1])
            - (p[2][1] - p[0][1]) * (p[3][0] - p[1][0]))
    }

    #[test]
    fn circle_covers_the_disc_counter_clockwise() {
        let g = CircleGrid {
            centre: [1.0, -2.0, 0.5],
            radius: 2.0,
            cells: [6, 3],
        };
        let m = g.mesh();
        assert_eq!(m.nodes.len(), 49 + 4 * 6 * 3);
        assert_eq!(m.quads.len(), 36 + 4 * 6 * 3);
        let total: f64 = m.quads.iter().map(|q| area(&m, q)).sum();
        assert!(m.quads.iter().all(|q| area(&m, q) > 0.0));
        // The inscribed 24-gon: (1/2) N R² sin(2π/N).
        let n = 24.0;
        let polygon = 0.5 * n * 4.0 * (2.0 * std::f64::consts::PI / n).sin();
        assert!(
            (total - polygon).abs() < 1e-12 * polygon,
            "{total} {polygon}"
        );
        let edges = m.boundary_edges();
        assert_eq!(edges.len(), 24);
        for e in edges {
            for i in e {
                let p = m.nodes[i as usize];
                let r = ((p[0] - 1.0).powi(2) + (p[1] + 2.0).powi(2)).sqrt();
                assert!((r - 2.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn rectangle_boundary_is_its_edges() {
        let m = RectangleGrid {
            origin: [0.0; 3],
            size: [2.0, 1.0],
            cells: [4, 3],
        }
        .mesh();
        let on = m.boundary_nodes();
        assert_eq!(on.iter().filter(|&&b| b).count(), 2 * (4 + 3));
        assert!(!on[1 + 5]);
    }
}
