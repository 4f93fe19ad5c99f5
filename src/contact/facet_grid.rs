//! The facet search structure of a contact surface: a uniform grid of facet bounding boxes,
//! kept across steps while the surface moves less than a skin, and the per-facet planes
//! whose lower bounds on a point's distance let a query skip most of its candidates.
//!
//! Every query ([`super::sides`], [`super::detect`], [`super::mirror::pairs`]) keeps its own
//! exact test, the facet's box grown by its limit about the nodes' current positions: a grid
//! whose lists hold a superset of those facets, in ascending order, gives the same answer as
//! one built for that query alone. [`FacetIndex`] builds the lists from boxes grown by the
//! widest limit asked for plus a skin s, and reuses them while no node has moved more than
//! s − (widest − limit) along any axis from where it was at the build (a box then stays
//! inside the one it was binned with) and the set of active facets is unchanged.

use crate::geom::vec3::{cross, dot, sub};

use super::Facets;

/// Facets binned in a uniform grid by their bounding boxes, each listed in every cell its box
/// overlaps, in ascending order. Cells of a quarter of the largest box: a point's cell lists
/// the facets whose boxes come within a cell of it, (1 + 1/4)² times the facets whose boxes
/// hold it on a flat surface, where cells as wide as the boxes would list 4 times as many.
pub(crate) struct FacetGrid {
    lo: [f64; 3],
    cell: f64,
    n: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl FacetGrid {
    /// Most cells: beyond this the cells widen (a surface spread far for its facets' size).
    const CELLS_MAX: f64 = 4e6;

    pub(crate) fn new(boxes: &[([f64; 3], [f64; 3])], active: &[bool]) -> Self {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut widest: f64 = 0.0;
        for (f, (a, b)) in boxes.iter().enumerate() {
            if !active[f] {
                continue;
            }
            for k in 0..3 {
                lo[k] = lo[k].min(a[k]);
                hi[k] = hi[k].max(b[k]);
                widest = widest.max(b[k] - a[k]);
            }
        }
        if widest <= 0.0 || !widest.is_finite() {
            return FacetGrid {
                lo: [0.0; 3],
                cell: 1.0,
                n: [1; 3],
                start: vec![0, 0],
                items: Vec::new(),
            };
        }
        let count = |cell: f64| {
            (0..3)
                .map(|k| (hi[k] - lo[k]) / cell + 1.0)
                .product::<f64>()
        };
        let mut cell = widest / 4.0;
        while count(cell) > Self::CELLS_MAX {
            cell *= 1.5;
        }
        let n: [usize; 3] =
            std::array::from_fn(|k| (((hi[k] - lo[k]) / cell).floor() as usize + 1).min(1 << 20));
        let ncell = n[0] * n[1] * n[2];
        let idx = |c: [usize; 3]| (c[2] * n[1] + c[1]) * n[0] + c[0];
        let coord =
            |x: f64, k: usize| (((x - lo[k]) / cell).floor().max(0.0) as usize).min(n[k] - 1);
        let range = |f: usize| -> ([usize; 3], [usize; 3]) {
            let (a, b) = boxes[f];
            (
                std::array::from_fn(|k| coord(a[k], k)),
                std::array::from_fn(|k| coord(b[k], k)),
            )
        };
        let each = |f: usize, visit: &mut dyn FnMut(usize)| {
            let (c0, c1) = range(f);
            for z in c0[2]..=c1[2] {
                for y in c0[1]..=c1[1] {
                    for x in c0[0]..=c1[0] {
                        visit(idx([x, y, z]));
                    }
                }
            }
        };
        // Counting sort by cell (facets in ascending order): two passes, no list per cell.
        let live: Vec<usize> = (0..boxes.len()).filter(|&f| active[f]).collect();
        let mut start = vec![0u32; ncell + 1];
        for &f in &live {
            each(f, &mut |i| start[i + 1] += 1);
        }
        for i in 0..ncell {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[ncell] as usize];
        for &f in &live {
            each(f, &mut |i| {
                items[fill[i] as usize] = f as u32;
                fill[i] += 1;
            });
        }
        FacetGrid {
            lo,
            cell,
            n,
            start,
            items,
        }
    }

    pub(crate) fn candidates(&self, x: &[f64; 3]) -> &[u32] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let f = ((x[k] - self.lo[k]) / self.cell).floor();
            if f < 0.0 || f >= self.n[k] as f64 {
                return &[];
            }
            c[k] = f as usize;
        }
        let i = (c[2] * self.n[1] + c[1]) * self.n[0] + c[0];
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }
}

/// Bounding boxes of the facets grown by `limit`.
pub(crate) fn grown_boxes(
    nodes: &[[f64; 3]],
    facets: &Facets,
    limit: f64,
) -> Vec<([f64; 3], [f64; 3])> {
    facets
        .tris
        .iter()
        .map(|t| {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for &n in t {
                for k in 0..3 {
                    lo[k] = lo[k].min(nodes[n as usize][k] - limit);
                    hi[k] = hi[k].max(nodes[n as usize][k] + limit);
                }
            }
            (lo, hi)
        })
        .collect()
}

/// A facet's box grown by a query's limit and its own box, side by side, so that the
/// screening's scan of a cell's candidates reads one record per facet.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FacetBoxes {
    pub grown: ([f64; 3], [f64; 3]),
    pub tight: ([f64; 3], [f64; 3]),
}

/// Per facet, its box grown by `limit` (as [`grown_boxes`], bit for bit) and its own box.
pub(crate) fn facet_boxes(nodes: &[[f64; 3]], facets: &Facets, limit: f64) -> Vec<FacetBoxes> {
    facets
        .tris
        .iter()
        .map(|t| {
            let mut b = FacetBoxes {
                grown: ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
                tight: ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
            };
            for &n in t {
                let x = nodes[n as usize];
                for k in 0..3 {
                    b.grown.0[k] = b.grown.0[k].min(x[k] - limit);
                    b.grown.1[k] = b.grown.1[k].max(x[k] + limit);
                    b.tight.0[k] = b.tight.0[k].min(x[k]);
                    b.tight.1[k] = b.tight.1[k].max(x[k]);
                }
            }
            b
        })
        .collect()
}

/// The squared distance from `x` to the box (`lo`, `hi`), a lower bound on the squared
/// distance to anything inside it. Without branches: a point is below or above a box along
/// an axis, never both, and the scan's candidates fall either way at random.
#[inline(always)]
pub(crate) fn box_distance2(x: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> f64 {
    let mut s = 0.0;
    for k in 0..3 {
        let (below, above) = (lo[k] - x[k], x[k] - hi[k]);
        let below = if below > 0.0 { below } else { 0.0 };
        let above = if above > 0.0 { above } else { 0.0 };
        s += below * below + above * above;
    }
    s
}

/// A facet grid kept across steps (see the module's notes). One per contact surface, shared
/// by its screening, its mirror and its detection.
pub struct FacetIndex {
    grid: FacetGrid,
    /// Node positions and active facets at the last build.
    x0: Vec<[f64; 3]>,
    active0: Vec<bool>,
    /// The growth of the boxes the lists were built from.
    built: f64,
    /// The widest limit asked for so far.
    widest: f64,
    /// The skin as a fraction of the widest limit.
    skin: f64,
    /// Builds so far.
    pub builds: usize,
}

impl FacetIndex {
    /// The default skin, a tenth of the widest limit: a bigger skin widens the boxes (more
    /// candidates per query), a smaller one rebuilds more often (a node of a membrane at
    /// 100 m/s moves 25 µm in a step of 0.25 µs, the skin at 1.25 mm particles is 0.3 mm).
    pub const SKIN: f64 = 0.1;

    /// An index with a skin of `skin` times the widest limit (0: rebuilt whenever a node
    /// moves).
    pub fn new(skin: f64) -> Self {
        FacetIndex {
            grid: FacetGrid::new(&[], &[]),
            x0: Vec::new(),
            active0: Vec::new(),
            built: f64::NEG_INFINITY,
            widest: 0.0,
            skin,
            builds: 0,
        }
    }

    /// The grid whose cell lists hold every active facet whose box grown by `limit` about
    /// the current `nodes` contains a point of the cell; rebuilt only when the last one
    /// no longer does.
    pub(crate) fn grid(&mut self, nodes: &[[f64; 3]], facets: &Facets, limit: f64) -> &FacetGrid {
        self.widest = self.widest.max(limit);
        if !self.holds(nodes, facets.active, limit) {
            self.built = self.widest * (1.0 + self.skin);
            let boxes = grown_boxes(nodes, facets, self.built);
            self.grid = FacetGrid::new(&boxes, facets.active);
            self.x0.clear();
            self.x0.extend_from_slice(nodes);
            self.active0.clear();
            self.active0.extend_from_slice(facets.active);
            self.builds += 1;
        }
        &self.grid
    }

    fn holds(&self, nodes: &[[f64; 3]], active: &[bool], limit: f64) -> bool {
        if nodes.len() != self.x0.len() || active != self.active0.as_slice() {
            return false;
        }
        // A box grown by `limit` stays inside the one grown by `built` while no node has
        // moved further than their difference along any axis.
        let allowed = self.built - limit;
        allowed >= 0.0
            && nodes
                .iter()
                .zip(&self.x0)
                .all(|(x, x0)| (0..3).all(|k| (x[k] - x0[k]).abs() <= allowed))
    }
}

/// A facet grid over boxes a query gives (not the isotropic growth of [`FacetIndex`]), kept
/// across steps while every current box lies inside the one it was binned with (grown by a
/// skin) and the set of active facets is unchanged: then its cell lists still hold a
/// superset, in ascending order, of the facets whose current boxes hold a point.
pub struct BoxIndex {
    grid: FacetGrid,
    /// The boxes the lists were built from (grown by the skin), and the active facets then.
    built: Vec<([f64; 3], [f64; 3])>,
    active0: Vec<bool>,
    /// Builds so far.
    pub builds: usize,
}

impl BoxIndex {
    pub fn new() -> Self {
        BoxIndex {
            grid: FacetGrid::new(&[], &[]),
            built: Vec::new(),
            active0: Vec::new(),
            builds: 0,
        }
    }

    /// The grid whose cell lists hold every active facet whose box in `boxes` contains a point
    /// of the cell; rebuilt, from the boxes grown by `skin`, only when the last one no longer
    /// does.
    pub(crate) fn grid(
        &mut self,
        boxes: &[([f64; 3], [f64; 3])],
        active: &[bool],
        skin: f64,
    ) -> &FacetGrid {
        let holds = boxes.len() == self.built.len()
            && active == self.active0.as_slice()
            && boxes
                .iter()
                .zip(&self.built)
                .all(|((lo, hi), (l0, h0))| (0..3).all(|k| lo[k] >= l0[k] && hi[k] <= h0[k]));
        if !holds {
            self.built.clear();
            self.built.extend(
                boxes
                    .iter()
                    .map(|(lo, hi)| (lo.map(|x| x - skin), hi.map(|x| x + skin))),
            );
            self.grid = FacetGrid::new(&self.built, active);
            self.active0.clear();
            self.active0.extend_from_slice(active);
            self.builds += 1;
        }
        &self.grid
    }
}

impl Default for BoxIndex {
    fn default() -> Self {
        Self::new()
    }
}

/// The plane of every facet: a vertex, the unit normal (zero for a degenerate facet) and the
/// facet's own bounding box, for lower bounds on a point's distance to the facet.
pub(crate) struct Planes {
    origin: Vec<[f64; 3]>,
    normal: Vec<[f64; 3]>,
    tight: Vec<([f64; 3], [f64; 3])>,
}

impl Planes {
    pub(crate) fn new(nodes: &[[f64; 3]], facets: &Facets) -> Self {
        let normal = facets
            .tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|n| nodes[n as usize]);
                let n = cross(sub(b, a), sub(c, a));
                let len = dot(n, n).sqrt();
                if len == 0.0 {
                    [0.0; 3]
                } else {
                    n.map(|x| x / len)
                }
            })
            .collect();
        Planes {
            origin: facets.tris.iter().map(|t| nodes[t[0] as usize]).collect(),
            normal,
            tight: grown_boxes(nodes, facets, 0.0),
        }
    }

    /// Boxes of the points over each facet (the projection on its plane within `lateral` of
    /// the facet's box) within `normal` of its plane: such a point is x = x_q + d n with
    /// |d| ≤ `normal`, so along axis k it lies within `lateral` + `normal` |n_k| of the box. A
    /// facet of a wall along an axis has a box a particle's radius wider than itself in the
    /// wall's plane and the kernel radius across, where the isotropic box is the kernel
    /// radius wider every way. Grown by a thousandth for round-off in the queries' own tests.
    pub(crate) fn over_boxes(&self, lateral: f64, normal: f64) -> Vec<([f64; 3], [f64; 3])> {
        self.tight
            .iter()
            .zip(&self.normal)
            .map(|((lo, hi), n)| {
                let grow: [f64; 3] =
                    std::array::from_fn(|k| 1.001 * (lateral + normal * n[k].abs()));
                (
                    std::array::from_fn(|k| lo[k] - grow[k]),
                    std::array::from_fn(|k| hi[k] + grow[k]),
                )
            })
            .collect()
    }

    /// Lower bounds on the squared distance from `xp` to facet `f`: (to the facet, within
    /// the facet's plane from the projection of `xp`). With x_q the projection of `xp` on the
    /// plane, d its distance to it and x_c any point of the facet, |x_p − x_c|² =
    /// d² + |x_q − x_c|², and |x_q − x_c| is at least x_q's distance to the facet's box.
    /// Zero for a degenerate facet (no plane).
    #[inline(always)]
    pub(crate) fn bounds(&self, xp: &[f64; 3], f: usize) -> (f64, f64) {
        let n = self.normal[f];
        let d = dot(sub(*xp, self.origin[f]), n);
        let (lo, hi) = self.tight[f];
        let mut lateral = 0.0;
        for k in 0..3 {
            let q = xp[k] - d * n[k];
            let out = (lo[k] - q).max(q - hi[k]).max(0.0);
            lateral += out * out;
        }
        (d * d + lateral, lateral)
    }
}
