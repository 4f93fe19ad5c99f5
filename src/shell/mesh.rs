//! Shell meshes.

use super::element::V3;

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
}
