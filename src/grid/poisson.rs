//! Direct solver of the discrete pressure Poisson equation ∇²φ = f on the MAC mesh, by
//! eigenfunction expansion (Schumann & Sweet 1988; as in CaNS, Costa 2018): a real FFT along
//! the periodic x, an FFT (periodic) or a DCT-II (Neumann walls) along y, and for every pair
//! of wavenumbers a tridiagonal (Thomas) solve along z, whose spacing may be non-uniform.
//!
//! The eigenvalues are those of the discrete second difference, not of the continuous
//! operator, so the solve inverts the discrete Laplacian to round-off:
//! λ_x = −(2/Δx sin(πk/n_x))², λ_y = −(2/Δy sin(πk/n_y))² (periodic) or
//! −(2/Δy sin(πk/(2n_y)))² (Neumann).

use std::cell::RefCell;
use std::sync::Arc;

use rayon::prelude::*;
use realfft::num_complex::Complex64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustdct::{DctPlanner, TransformType2And3};
use rustfft::{Fft, FftPlanner};

use super::mesh::Mesh;
use super::ops::{self, Velocity};

enum YTransform {
    Fft {
        forward: Arc<dyn Fft<f64>>,
        inverse: Arc<dyn Fft<f64>>,
    },
    Dct(Arc<dyn TransformType2And3<f64>>),
}

pub struct Poisson {
    nx: usize,
    ny: usize,
    nz: usize,
    /// Complex coefficients of a real line of nx values.
    nh: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    y: YTransform,
    /// Sub- and super-diagonal of row k (0-based cells).
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// 1/pivot of the Thomas elimination per (k, kx, j); 0 on the singular mean mode.
    inv_pivot: Vec<f64>,
    /// Spectral coefficients, plane k holding (kx, j) with j fastest.
    work: Vec<Complex64>,
    /// Scratch lengths of the x and y transforms.
    x_scratch: usize,
    y_scratch: usize,
}

impl Poisson {
    pub fn new(m: &Mesh, y_periodic: bool) -> Self {
        let [nx, ny, nz] = m.n;
        let nh = nx / 2 + 1;
        let mut rp = RealFftPlanner::<f64>::new();
        let r2c = rp.plan_fft_forward(nx);
        let c2r = rp.plan_fft_inverse(nx);
        let y = if y_periodic {
            let mut p = FftPlanner::new();
            YTransform::Fft {
                forward: p.plan_fft_forward(ny),
                inverse: p.plan_fft_inverse(ny),
            }
        } else {
            YTransform::Dct(DctPlanner::new().plan_dct2(ny))
        };
        let lx: Vec<f64> = (0..nh)
            .map(|k| {
                let s = 2.0 / m.dx * (std::f64::consts::PI * k as f64 / nx as f64).sin();
                -s * s
            })
            .collect();
        let ly: Vec<f64> = (0..ny)
            .map(|k| {
                let arg = if y_periodic {
                    std::f64::consts::PI * k as f64 / ny as f64
                } else {
                    std::f64::consts::PI * k as f64 / (2 * ny) as f64
                };
                let s = 2.0 / m.dy * arg.sin();
                -s * s
            })
            .collect();
        // Row k (1-based cell k+1): (φ_{k+1} − φ_k)/dzc − (φ_k − φ_{k−1})/dzc, over dzf;
        // the wall rows lose the term across the wall (zero normal gradient).
        let mut lower = vec![0.0; nz];
        let mut upper = vec![0.0; nz];
        for r in 0..nz {
            let k = r + 1;
            if k > 1 {
                lower[r] = 1.0 / (m.dzc[k - 1] * m.dzf[k]);
            }
            if k < nz {
                upper[r] = 1.0 / (m.dzc[k] * m.dzf[k]);
            }
        }
        // Spectral planes are stored column by column (kx slowest, j fastest), so the y
        // transform of a whole plane is one batched call over contiguous columns.
        let plane = ny * nh;
        let mut inv_pivot = vec![0.0; nz * plane];
        for kx in 0..nh {
            for j in 0..ny {
                let lam = lx[kx] + ly[j];
                let mut prev = 0.0f64;
                for r in 0..nz {
                    let diag = -(lower[r] + upper[r]) + lam;
                    let beta = if r == 0 {
                        diag
                    } else {
                        diag - lower[r] * upper[r - 1] * prev
                    };
                    let singular = kx == 0 && j == 0 && r == nz - 1;
                    prev = if singular { 0.0 } else { 1.0 / beta };
                    inv_pivot[r * plane + kx * ny + j] = prev;
                }
            }
        }
        let y_scratch = match &y {
            YTransform::Fft { forward, inverse } => forward
                .get_inplace_scratch_len()
                .max(inverse.get_inplace_scratch_len()),
            YTransform::Dct(plan) => plan.get_scratch_len(),
        };
        let x_scratch = r2c.get_scratch_len().max(c2r.get_scratch_len());
        Poisson {
            nx,
            ny,
            nz,
            nh,
            r2c,
            c2r,
            y,
            lower,
            upper,
            inv_pivot,
            work: vec![Complex64::new(0.0, 0.0); nz * plane],
            x_scratch,
            y_scratch,
        }
    }

    pub fn memory_bytes(&self) -> usize {
        self.work.len() * 16 + self.inv_pivot.len() * 8
    }

    /// Bytes per Fourier mode and plane: a complex work entry and a real pivot.
    pub fn bytes_per_mode() -> f64 {
        24.0
    }

    /// Solves ∇²φ = f; `rhs` and `phi` are padded mesh fields (interior read / written; the
    /// mean of φ is zero). The mean of f must vanish up to round-off (a compatible source).
    pub fn solve(&mut self, m: &Mesh, rhs: &[f64], phi: &mut [f64]) {
        let (nx, sy, sz) = (m.n[0], m.sy(), m.sz());
        self.solve_with(m, phi, |k, j, line| {
            let at = k * sz + j * sy + 1;
            line.copy_from_slice(&rhs[at..at + nx]);
        });
    }

    /// Solves ∇²φ = scale · ∇·u, the divergence computed row by row as the transform reads it
    /// (no right-hand-side array).
    pub fn solve_divergence(&mut self, m: &Mesh, vel: Velocity, scale: f64, phi: &mut [f64]) {
        let (sy, sz) = (m.sy(), m.sz());
        self.solve_with(m, phi, |k, j, line| {
            ops::divergence_row(m, vel, k * sz + j * sy + 1, 1.0 / m.dzf[k], scale, line);
        });
    }

    /// The solve with the right-hand side of interior row (k, j) (1-based) written into a line
    /// of nx values by `rhs`.
    fn solve_with(
        &mut self,
        m: &Mesh,
        phi: &mut [f64],
        rhs: impl Fn(usize, usize, &mut [f64]) + Sync,
    ) {
        let (nx, ny, nz, nh) = (self.nx, self.ny, self.nz, self.nh);
        let plane = ny * nh;
        let (sy, sz) = (m.sy(), m.sz());
        let (xs, ys) = (self.x_scratch, self.y_scratch);
        let Poisson {
            r2c,
            c2r,
            y,
            work,
            lower,
            upper,
            inv_pivot,
            ..
        } = self;
        let fit = |s: &mut Scratch| s.fit(nx, ny, plane, xs, ys);
        // x then y transforms, plane by plane; one set of work buffers per task.
        work.par_chunks_mut(plane)
            .enumerate()
            .for_each(|(r, spec)| {
                SCRATCH.with_borrow_mut(|s| {
                    fit(s);
                    for j in 0..ny {
                        rhs(r + 1, j + 1, &mut s.line);
                        r2c.process_with_scratch(
                            &mut s.line,
                            &mut s.rows[j * nh..(j + 1) * nh],
                            &mut s.x,
                        )
                        .expect("lengths fixed at planning");
                    }
                    transpose(&s.rows, spec, ny, nh);
                    transform_y(y, spec, ny, s, true);
                });
            });
        thomas(work, lower, upper, inv_pivot, plane);
        // Zero mean (the singular mode was pinned at one end): the mean over the cells is the
        // mean over the planes of the (0, 0) coefficient, removed here in a fixed order.
        let mean = (0..nz).map(|r| work[r * plane].re).sum::<f64>() / nz as f64;
        for r in 0..nz {
            work[r * plane].re -= mean;
        }
        // Back to physical space.
        // realfft and rustfft are unnormalised; DCT-III after DCT-II gives ny/2 times the input.
        let y_gain = match &*y {
            _ if ny == 1 => 1.0,
            YTransform::Fft { .. } => ny as f64,
            YTransform::Dct(_) => 0.5 * ny as f64,
        };
        let scale = 1.0 / (nx as f64 * y_gain);
        let mut interior: Vec<&mut [f64]> = phi.chunks_mut(sz).skip(1).take(nz).collect();
        work.par_chunks_mut(plane)
            .zip(interior.par_iter_mut())
            .for_each(|(spec, out)| {
                SCRATCH.with_borrow_mut(|s| {
                    fit(s);
                    transform_y(y, spec, ny, s, false);
                    transpose(spec, &mut s.rows, nh, ny);
                    for j in 0..ny {
                        let row = &mut s.rows[j * nh..(j + 1) * nh];
                        // The real-to-complex symmetry: these coefficients are real.
                        row[0].im = 0.0;
                        if nx % 2 == 0 {
                            row[nh - 1].im = 0.0;
                        }
                        c2r.process_with_scratch(row, &mut s.line, &mut s.x)
                            .expect("lengths fixed at planning");
                        let at = (j + 1) * sy + 1;
                        for (o, l) in out[at..at + nx].iter_mut().zip(&s.line) {
                            *o = l * scale;
                        }
                    }
                });
            });
    }
}

/// The tridiagonal solves along z of every (kx, j) column: forward elimination, then back
/// substitution. Each task owns a fixed block of columns through all planes (its part of
/// `work` stays in cache between the two sweeps); the block, not the thread count, fixes
/// what each value is computed from.
fn thomas(work: &mut [Complex64], lower: &[f64], upper: &[f64], inv_pivot: &[f64], plane: usize) {
    let nz = lower.len();
    let blocks = plane.div_ceil(COLUMNS);
    let mut columns: Vec<Vec<&mut [Complex64]>> =
        (0..blocks).map(|_| Vec::with_capacity(nz)).collect();
    for p in work.chunks_mut(plane) {
        for (b, piece) in p.chunks_mut(COLUMNS).enumerate() {
            columns[b].push(piece);
        }
    }
    columns.par_iter_mut().enumerate().for_each(|(b, col)| {
        let c0 = b * COLUMNS;
        let inv = |r: usize, n: usize| &inv_pivot[r * plane + c0..][..n];
        let n = col[0].len();
        for (c, i) in col[0].iter_mut().zip(inv(0, n)) {
            *c *= *i;
        }
        for r in 1..nz {
            let (before, rest) = col.split_at_mut(r);
            let a = lower[r];
            for ((c, i), p) in rest[0].iter_mut().zip(inv(r, n)).zip(before[r - 1].iter()) {
                *c = (*c - p * a) * i;
            }
        }
        for r in (0..nz.saturating_sub(1)).rev() {
            let (head, tail) = col.split_at_mut(r + 1);
            let c_up = upper[r];
            for ((c, i), nx) in head[r].iter_mut().zip(inv(r, n)).zip(tail[0].iter()) {
                *c -= nx * (c_up * i);
            }
        }
    });
}

/// Columns of a spectral plane per task in the Thomas sweeps: 256 columns × 16 B × n_z planes
/// (≈ 0.4 MB at n_z = 108) plus their pivots stay in a core's L2 cache.
const COLUMNS: usize = 256;

thread_local! {
    /// Work buffers of the transforms, one set per thread, kept between solves so that a
    /// step allocates nothing.
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Per-thread buffers of the transforms.
#[derive(Default)]
struct Scratch {
    line: Vec<f64>,
    /// One plane in row order (j slowest, kx fastest), as the x transforms produce it.
    rows: Vec<Complex64>,
    x: Vec<Complex64>,
    y: Vec<Complex64>,
    re: Vec<f64>,
    im: Vec<f64>,
    y_real: Vec<f64>,
}

impl Scratch {
    /// Sizes the buffers for a solver (no reallocation once they are large enough).
    fn fit(&mut self, nx: usize, ny: usize, plane: usize, xs: usize, ys: usize) {
        let zero = Complex64::new(0.0, 0.0);
        self.line.resize(nx, 0.0);
        self.rows.resize(plane, zero);
        self.x.resize(xs, zero);
        self.y.resize(ys, zero);
        self.re.resize(ny, 0.0);
        self.im.resize(ny, 0.0);
        self.y_real.resize(ys, 0.0);
    }
}

/// dst[c · rows + r] = src[r · cols + c] for an array of `rows` × `cols`, in tiles that stay in
/// cache on both sides.
fn transpose(src: &[Complex64], dst: &mut [Complex64], rows: usize, cols: usize) {
    const T: usize = 16;
    for r0 in (0..rows).step_by(T) {
        for c0 in (0..cols).step_by(T) {
            for r in r0..(r0 + T).min(rows) {
                for c in c0..(c0 + T).min(cols) {
                    dst[c * rows + r] = src[r * cols + c];
                }
            }
        }
    }
}

/// Forward or inverse transform along y of every kx column of one spectral plane (columns
/// contiguous, ny values each).
fn transform_y(y: &YTransform, spec: &mut [Complex64], ny: usize, s: &mut Scratch, forward: bool) {
    if ny == 1 {
        return;
    }
    match y {
        YTransform::Fft {
            forward: f,
            inverse,
        } => {
            let plan = if forward { f } else { inverse };
            // rustfft transforms every consecutive ny-long chunk of the buffer.
            plan.process_with_scratch(spec, &mut s.y);
        }
        YTransform::Dct(plan) => {
            for col in spec.chunks_mut(ny) {
                for ((c, re), im) in col.iter().zip(&mut s.re).zip(&mut s.im) {
                    *re = c.re;
                    *im = c.im;
                }
                if forward {
                    plan.process_dct2_with_scratch(&mut s.re, &mut s.y_real);
                    plan.process_dct2_with_scratch(&mut s.im, &mut s.y_real);
                } else {
                    plan.process_dct3_with_scratch(&mut s.re, &mut s.y_real);
                    plan.process_dct3_with_scratch(&mut s.im, &mut s.y_real);
                }
                for ((c, re), im) in col.iter_mut().zip(&s.re).zip(&s.im) {
                    *c = Complex64::new(*re, *im);
                }
            }
        }
    }
}
