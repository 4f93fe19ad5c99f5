//! Particle lattices: cell-centred points at spacing dx, so that a box of size L holds
//! round(L/dx) particles per axis and blocks that share a face tile without gaps or overlaps.

/// Number of lattice points along an axis of length `len`.
pub fn count(len: f64, dx: f64) -> usize {
    (len / dx).round().max(0.0) as usize
}

/// Points filling the box [min, max].
pub fn fill_box<const D: usize>(min: [f64; D], max: [f64; D], dx: f64) -> Vec<[f64; D]> {
    let lo = [0isize; D];
    let mut hi = [0isize; D];
    for k in 0..D {
        hi[k] = count(max[k] - min[k], dx) as isize;
    }
    points(min, dx, lo, hi, |_| true, &mut lo.clone())
}

/// Points filling the box [min, max] at spacing dx across `axis` and L/n along it, with
/// n = ⌊L/dx⌋ layers: both faces normal to `axis` lie half a layer spacing from the outer
/// layers whatever L is, and the layers are at most L/n − dx ≤ dx/n farther apart than dx.
/// Returns the points and the layer spacing.
pub fn fill_box_fitted<const D: usize>(
    min: [f64; D],
    max: [f64; D],
    dx: f64,
    axis: usize,
) -> (Vec<[f64; D]>, f64) {
    let len = max[axis] - min[axis];
    // The tolerance keeps a box of exactly n spacings (up to round-off) at n layers.
    let n = ((len / dx) * (1.0 + 1e-9)).floor().max(1.0);
    let dz = len / n;
    let mut top = max;
    top[axis] = min[axis] + n * dx;
    let mut pts = fill_box(min, top, dx);
    for p in &mut pts {
        p[axis] = min[axis] + (p[axis] - min[axis]) * (dz / dx);
    }
    (pts, dz)
}

/// Wall particles of a tank around the inner box [min, max]: `layers` rows outside every face
/// not listed as open (`open[axis][side]`), edges and corners included.
pub fn tank<const D: usize>(
    min: [f64; D],
    max: [f64; D],
    dx: f64,
    layers: usize,
    open: [[bool; 2]; D],
) -> Vec<[f64; D]> {
    let mut lo = [0isize; D];
    let mut hi = [0isize; D];
    let mut n = [0isize; D];
    for k in 0..D {
        n[k] = count(max[k] - min[k], dx) as isize;
        lo[k] = if open[k][0] { 0 } else { -(layers as isize) };
        hi[k] = if open[k][1] {
            n[k]
        } else {
            n[k] + layers as isize
        };
    }
    let outside = |i: &[isize; D]| (0..D).any(|k| i[k] < 0 || i[k] >= n[k]);
    points(min, dx, lo, hi, outside, &mut [0; D])
}

fn points<const D: usize>(
    min: [f64; D],
    dx: f64,
    lo: [isize; D],
    hi: [isize; D],
    keep: impl Fn(&[isize; D]) -> bool,
    idx: &mut [isize; D],
) -> Vec<[f64; D]> {
    let mut out = Vec::new();
    if (0..D).any(|k| hi[k] <= lo[k]) {
        return out;
    }
    *idx = lo;
    loop {
        if keep(idx) {
            let mut p = [0.0; D];
            for k in 0..D {
                p[k] = min[k] + (idx[k] as f64 + 0.5) * dx;
            }
            out.push(p);
        }
        // Odometer increment, x fastest.
        let mut k = 0;
        loop {
            idx[k] += 1;
            if idx[k] < hi[k] {
                break;
            }
            idx[k] = lo[k];
            k += 1;
            if k == D {
                return out;
            }
        }
    }
}
