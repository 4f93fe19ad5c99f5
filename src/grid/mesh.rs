//! The staggered (MAC) mesh: uniform along x and y, uniform or wall-clustered along z.
//!
//! Every field lives in one contiguous array over the cells plus one ghost layer on each
//! side, x fastest. Cell (i, j, k), 1 ≤ i ≤ nx, spans [(i−1)Δx, iΔx] along x; `u` of index i
//! sits on its +x face, `v` on its +y face and `w` on its +z face (at z = zf[k]); `p` at the
//! centre.

/// Geometry of the grid with its ghost layer.
#[derive(Debug, Clone)]
pub struct Mesh {
    /// Interior cells along x, y, z.
    pub n: [usize; 3],
    /// Domain size [m].
    pub length: [f64; 3],
    pub dx: f64,
    pub dy: f64,
    /// Face heights z of index k = 0..=nz+1 (zf[0] = 0, zf[nz] = lz; zf[nz+1] mirrors).
    pub zf: Vec<f64>,
    /// Centre heights of index k = 0..=nz+1 (0 and nz+1: ghosts mirrored about the walls).
    pub zc: Vec<f64>,
    /// Cell heights zf[k] − zf[k−1] (ghosts copy their neighbour).
    pub dzf: Vec<f64>,
    /// Centre distances zc[k+1] − zc[k], k = 0..=nz.
    pub dzc: Vec<f64>,
}

impl Mesh {
    /// A mesh whose z faces cluster at both walls as zf = lz/2 (1 + tanh(s(2k/nz − 1))/tanh s);
    /// `stretching` s = 0 gives uniform cells.
    pub fn new(n: [usize; 3], length: [f64; 3], stretching: f64) -> Self {
        let nz = n[2];
        let lz = length[2];
        let mut zf = vec![0.0; nz + 2];
        for (k, z) in zf.iter_mut().enumerate().take(nz + 1) {
            let r = k as f64 / nz as f64;
            *z = if stretching > 0.0 {
                0.5 * lz * (1.0 + (stretching * (2.0 * r - 1.0)).tanh() / stretching.tanh())
            } else {
                lz * r
            };
        }
        zf[0] = 0.0;
        zf[nz] = lz;
        zf[nz + 1] = lz + (zf[nz] - zf[nz - 1]);
        let mut dzf = vec![0.0; nz + 2];
        for k in 1..=nz {
            dzf[k] = zf[k] - zf[k - 1];
        }
        dzf[0] = dzf[1];
        dzf[nz + 1] = dzf[nz];
        let mut zc = vec![0.0; nz + 2];
        for k in 1..=nz {
            zc[k] = 0.5 * (zf[k] + zf[k - 1]);
        }
        zc[0] = -zc[1];
        zc[nz + 1] = 2.0 * lz - zc[nz];
        let dzc = (0..=nz).map(|k| zc[k + 1] - zc[k]).collect();
        Mesh {
            n,
            length,
            dx: length[0] / n[0] as f64,
            dy: length[1] / n[1] as f64,
            zf,
            zc,
            dzf,
            dzc,
        }
    }

    /// Stride between neighbours along y (x stride is 1).
    #[inline]
    pub fn sy(&self) -> usize {
        self.n[0] + 2
    }

    /// Stride between neighbours along z: one padded plane.
    #[inline]
    pub fn sz(&self) -> usize {
        (self.n[0] + 2) * (self.n[1] + 2)
    }

    /// Values of one padded field.
    pub fn len(&self) -> usize {
        self.sz() * (self.n[2] + 2)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    #[inline]
    pub fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.sy() * j + self.sz() * k
    }

    /// Interior cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    pub fn volume(&self) -> f64 {
        self.length[0] * self.length[1] * self.length[2]
    }

    /// Smallest spacing over the three directions.
    pub fn min_spacing(&self) -> f64 {
        let dz = self.dzf[1..=self.n[2]]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        self.dx.min(self.dy).min(dz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretched_faces_span_the_height_and_cluster_at_the_walls() {
        let m = Mesh::new([4, 4, 16], [1.0, 1.0, 2.0], 1.5);
        assert_eq!(m.zf[0], 0.0);
        assert_eq!(m.zf[16], 2.0);
        let sum: f64 = m.dzf[1..=16].iter().sum();
        assert!((sum - 2.0).abs() < 1e-14);
        assert!(m.dzf[1] < m.dzf[8]);
        // Mirror ghosts: the wall lies halfway between the ghost and first centres.
        assert!((m.zc[0] + m.zc[1]).abs() < 1e-15);
        assert!((m.dzc[0] - m.dzf[1]).abs() < 1e-15);
    }
}
