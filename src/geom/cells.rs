//! Cell lists for fixed-radius neighbour search.
//!
//! Particles are sorted by cell (counting sort), so the particles of one cell are a contiguous
//! range and a row of neighbour cells along x is one contiguous range too: the inner loop of a
//! neighbour sweep runs over memory in order. Cells are at least one search radius wide, so
//! the 3^D cells around a particle's cell hold all its neighbours.

/// A regular grid of cells over the domain, with optional periodic axes.
#[derive(Debug, Clone)]
pub struct Grid<const D: usize> {
    pub origin: [f64; D],
    pub cell: [f64; D],
    pub n: [usize; D],
    pub periodic: [bool; D],
    /// Domain length along each axis (the period along periodic axes).
    pub length: [f64; D],
}

impl<const D: usize> Grid<D> {
    /// Cells at least `radius` wide covering [min, max]. A periodic axis gets a whole number of
    /// cells over its length, at least three so that a particle never meets its own image.
    ///
    /// # Panics
    /// If a periodic axis is shorter than three radii (scenes are validated against this).
    pub fn new(min: [f64; D], max: [f64; D], radius: f64, periodic: [bool; D]) -> Self {
        for k in 0..D {
            assert!(
                !periodic[k] || max[k] - min[k] >= 3.0 * radius,
                "the period along axis {k} is under three search radii"
            );
        }
        let mut n = [1; D];
        let mut cell = [radius; D];
        let mut length = [0.0; D];
        for k in 0..D {
            length[k] = max[k] - min[k];
            n[k] = ((length[k] / radius).floor() as usize).max(1);
            if periodic[k] {
                n[k] = n[k].max(3);
            }
            cell[k] = length[k] / n[k] as f64;
            if !periodic[k] && cell[k] < radius {
                cell[k] = radius;
            }
        }
        Grid {
            origin: min,
            cell,
            n,
            periodic,
            length,
        }
    }

    pub fn cell_count(&self) -> usize {
        self.n.iter().product()
    }

    /// Integer cell coordinates of a point (clamped into the grid).
    #[inline]
    pub fn coords(&self, x: &[f64; D]) -> [usize; D] {
        let mut c = [0; D];
        for k in 0..D {
            let f = ((x[k] - self.origin[k]) / self.cell[k]).floor();
            c[k] = (f.max(0.0) as usize).min(self.n[k] - 1);
        }
        c
    }

    #[inline]
    pub fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for k in (0..D).rev() {
            idx = idx * self.n[k] + c[k];
        }
        idx
    }

    #[inline]
    pub fn cell_of(&self, x: &[f64; D]) -> usize {
        self.linear(&self.coords(x))
    }

    /// Shortest separation x_i − x_j under the periodic images.
    #[inline]
    pub fn separation(&self, xi: &[f64; D], xj: &[f64; D]) -> [f64; D] {
        let mut d = [0.0; D];
        for k in 0..D {
            d[k] = xi[k] - xj[k];
            if self.periodic[k] {
                d[k] -= self.length[k] * (d[k] / self.length[k]).round();
            }
        }
        d
    }

    /// Calls `f(range, shift)` for each run of particles in the cells around `c`: `shift` is
    /// added to a neighbour's position to bring it next to the particle (periodic images).
    #[inline]
    pub fn for_each_neighbour_run(
        &self,
        list: &CellList,
        c: &[usize; D],
        mut f: impl FnMut(std::ops::Range<usize>, [f64; D]),
    ) {
        // Rows along x: one contiguous run unless the row wraps or leaves the grid.
        let nx = self.n[0];
        let outer = 3usize.pow(D as u32 - 1);
        'rows: for o in 0..outer {
            let mut shift = [0.0; D];
            let mut base = [0usize; D];
            let mut rem = o;
            for k in 1..D {
                let off = (rem % 3) as isize - 1;
                rem /= 3;
                let mut ck = c[k] as isize + off;
                if ck < 0 || ck >= self.n[k] as isize {
                    if !self.periodic[k] {
                        continue 'rows;
                    }
                    let wrap = if ck < 0 { 1.0 } else { -1.0 };
                    ck = ck.rem_euclid(self.n[k] as isize);
                    // The image sits one period away, on the side of the particle.
                    shift[k] = -wrap * self.length[k];
                }
                base[k] = ck as usize;
            }
            let lo = c[0] as isize - 1;
            let hi = c[0] as isize + 1;
            if lo >= 0 && hi < nx as isize {
                base[0] = lo as usize;
                let first = self.linear(&base);
                let r = list.start[first] as usize..list.start[first + 3] as usize;
                if !r.is_empty() {
                    f(r, shift);
                }
                continue;
            }
            // Edge of the grid along x: cell by cell, wrapping if periodic.
            let span = if nx < 3 { nx as isize } else { 3 };
            let from = if nx < 3 { 0 } else { lo };
            for cx in from..from + span {
                let mut s = shift;
                let x = if cx < 0 || cx >= nx as isize {
                    if !self.periodic[0] {
                        continue;
                    }
                    s[0] = if cx < 0 {
                        -self.length[0]
                    } else {
                        self.length[0]
                    };
                    cx.rem_euclid(nx as isize) as usize
                } else {
                    cx as usize
                };
                base[0] = x;
                let cell = self.linear(&base);
                let r = list.start[cell] as usize..list.start[cell + 1] as usize;
                if !r.is_empty() {
                    f(r, s);
                }
            }
        }
    }
}

/// Particles sorted by cell: `start[c]..start[c+1]` are the sorted indices in cell `c`;
/// `order[k]` is the unsorted index of sorted particle `k`.
#[derive(Debug, Clone, Default)]
pub struct CellList {
    pub start: Vec<u32>,
    pub order: Vec<u32>,
    cells: Vec<u32>,
}

impl CellList {
    /// Counting sort of `x` by cell. Stable: particles keep their relative order within a cell,
    /// so the sorted order depends only on the positions and the previous order.
    pub fn build<const D: usize>(&mut self, grid: &Grid<D>, x: &[[f64; D]]) {
        use rayon::prelude::*;
        let nc = grid.cell_count();
        self.cells.resize(x.len(), 0);
        self.cells
            .par_iter_mut()
            .zip(x.par_iter())
            .with_min_len(4096)
            .for_each(|(c, p)| *c = grid.cell_of(p) as u32);
        self.start.clear();
        self.start.resize(nc + 1, 0);
        for &c in &self.cells {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..nc {
            self.start[c + 1] += self.start[c];
        }
        self.order.resize(x.len(), 0);
        let mut next = self.start.clone();
        for (i, &c) in self.cells.iter().enumerate() {
            let slot = &mut next[c as usize];
            self.order[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    pub fn memory_bytes(&self) -> usize {
        4 * (self.start.capacity() + self.order.capacity() + self.cells.capacity())
    }
}

/// Reorders `v` so that `v_new[k] = v_old[order[k]]`, using `scratch` as the buffer.
pub fn permute<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    use rayon::prelude::*;
    scratch.clear();
    scratch.par_extend(order.par_iter().with_min_len(4096).map(|&o| v[o as usize]));
    std::mem::swap(v, scratch);
}
