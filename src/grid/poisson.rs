//! Direct solver of the discrete pressure Poisson equation ∇²φ = f on the MAC mesh, by
//! eigenfunction expansion (Schumann & Sweet 1988; as in CaNS, Costa 2018): a real FFT along
//! the periodic x, an FFT (periodic) or a DCT-II (Neumann walls) along y, and for every pair
//! of wavenumbers a tridiagonal (Thomas) solve along z, whose spacing may be non-uniform.
//!
//! The eigenvalues are those of the discrete second difference, not of the continuous
//! operator, so the solve inverts the discrete Laplacian to round-off:
//! λ_x = −(2/Δx sin(πk/n_x))², λ_y = −(2/Δy sin(πk/n_y))² (periodic) or
//! −(2/Δy sin(πk/(2n_y)))² (Neumann).

use std::sync::Arc;

use rayon::prelude::*;
use realfft::num_complex::Complex64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustdct::{DctPlanner, TransformType2And3};
use rustfft::{Fft, FftPlanner};

use super::mesh::Mesh;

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
    /// 1/pivot of the Thomas elimination per (k, j, kx); 0 on the singular mean mode.
    inv_pivot: Vec<f64>,
    /// Spectral coefficients, plane k holding (j, kx) with kx fastest.
    work: Vec<Complex64>,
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
        let plane = ny * nh;
        let mut inv_pivot = vec![0.0; nz * plane];
        for j in 0..ny {
            for kx in 0..nh {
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
                    inv_pivot[r * plane + j * nh + kx] = prev;
                }
            }
        }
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
        let (nx, ny, nz, nh) = (self.nx, self.ny, self.nz, self.nh);
        let plane = ny * nh;
        let (sy, sz) = (m.sy(), m.sz());
        let (r2c, y) = (&self.r2c, &self.y);
        // x then y transforms, plane by plane.
        self.work
            .par_chunks_mut(plane)
            .enumerate()
            .for_each(|(r, spec)| {
                let k = r + 1;
                let mut line = vec![0.0; nx];
                let mut scratch = r2c.make_scratch_vec();
                for j in 0..ny {
                    let at = k * sz + (j + 1) * sy + 1;
                    line.copy_from_slice(&rhs[at..at + nx]);
                    r2c.process_with_scratch(
                        &mut line,
                        &mut spec[j * nh..(j + 1) * nh],
                        &mut scratch,
                    )
                    .expect("lengths fixed at planning");
                }
                transform_y(y, spec, ny, nh, true);
            });
        // Thomas along z: forward elimination, then back substitution, plane by plane.
        let parallel = plane >= 2 * CHUNK;
        for (c, inv) in self.work[..plane].iter_mut().zip(&self.inv_pivot[..plane]) {
            *c *= *inv;
        }
        for r in 1..nz {
            let (before, rest) = self.work.split_at_mut(r * plane);
            let a = self.lower[r];
            rows(
                &mut rest[..plane],
                &self.inv_pivot[r * plane..(r + 1) * plane],
                &before[(r - 1) * plane..],
                parallel,
                |c, inv, p| *c = (*c - p * a) * inv,
            );
        }
        for r in (0..nz.saturating_sub(1)).rev() {
            let (head, tail) = self.work.split_at_mut((r + 1) * plane);
            let c_up = self.upper[r];
            rows(
                &mut head[r * plane..],
                &self.inv_pivot[r * plane..(r + 1) * plane],
                &tail[..plane],
                parallel,
                |c, inv, n| *c -= n * (c_up * inv),
            );
        }
        // Back to physical space.
        // realfft and rustfft are unnormalised; DCT-III after DCT-II gives ny/2 times the input.
        let y_gain = match y {
            _ if ny == 1 => 1.0,
            YTransform::Fft { .. } => ny as f64,
            YTransform::Dct(_) => 0.5 * ny as f64,
        };
        let scale = 1.0 / (nx as f64 * y_gain);
        let c2r = &self.c2r;
        let mut interior: Vec<&mut [f64]> = phi.chunks_mut(sz).skip(1).take(nz).collect();
        self.work
            .par_chunks_mut(plane)
            .zip(interior.par_iter_mut())
            .for_each(|(spec, out)| {
                transform_y(y, spec, ny, nh, false);
                let mut line = vec![0.0; nx];
                let mut scratch = c2r.make_scratch_vec();
                for j in 0..ny {
                    let row = &mut spec[j * nh..(j + 1) * nh];
                    // The real-to-complex symmetry: these coefficients are real.
                    row[0].im = 0.0;
                    if nx % 2 == 0 {
                        row[nh - 1].im = 0.0;
                    }
                    c2r.process_with_scratch(row, &mut line, &mut scratch)
                        .expect("lengths fixed at planning");
                    let at = (j + 1) * sy + 1;
                    for (o, l) in out[at..at + nx].iter_mut().zip(&line) {
                        *o = l * scale;
                    }
                }
            });
        // Zero mean (the singular mode was pinned at one end): fixed-order sum.
        let partial: Vec<f64> = phi
            .par_chunks(sz)
            .skip(1)
            .take(nz)
            .map(|p| {
                (1..=ny)
                    .map(|j| p[j * sy + 1..j * sy + 1 + nx].iter().sum::<f64>())
                    .sum::<f64>()
            })
            .collect();
        // Plain mean over cells: the Neumann null space is the constant.
        let mean = partial.iter().sum::<f64>() / (nx * ny * nz) as f64;
        phi.par_chunks_mut(sz).skip(1).take(nz).for_each(|p| {
            for j in 1..=ny {
                for v in &mut p[j * sy + 1..j * sy + 1 + nx] {
                    *v -= mean;
                }
            }
        });
    }
}

/// Chunk of a spectral plane per task in the Thomas sweeps.
const CHUNK: usize = 2048;

/// f(cur, inv, other) over one plane: in fixed chunks over the threads when the plane is
/// large, on one thread when it is small (2-D-like meshes), where a parallel loop per plane
/// costs more than its work.
fn rows(
    cur: &mut [Complex64],
    inv: &[f64],
    other: &[Complex64],
    parallel: bool,
    f: impl Fn(&mut Complex64, f64, Complex64) + Sync,
) {
    if parallel {
        cur.par_chunks_mut(CHUNK)
            .zip(inv.par_chunks(CHUNK))
            .zip(other.par_chunks(CHUNK))
            .for_each(|((c, inv), o)| {
                for ((c, inv), o) in c.iter_mut().zip(inv).zip(o) {
                    f(c, *inv, *o);
                }
            });
    } else {
        for ((c, inv), o) in cur.iter_mut().zip(inv).zip(other) {
            f(c, *inv, *o);
        }
    }
}

/// Forward or inverse transform along y of every kx column of one spectral plane.
fn transform_y(y: &YTransform, spec: &mut [Complex64], ny: usize, nh: usize, forward: bool) {
    if ny == 1 {
        return;
    }
    match y {
        YTransform::Fft {
            forward: f,
            inverse,
        } => {
            let plan = if forward { f } else { inverse };
            let mut col = vec![Complex64::new(0.0, 0.0); ny];
            let mut scratch = vec![Complex64::new(0.0, 0.0); plan.get_inplace_scratch_len()];
            for kx in 0..nh {
                for j in 0..ny {
                    col[j] = spec[j * nh + kx];
                }
                plan.process_with_scratch(&mut col, &mut scratch);
                for j in 0..ny {
                    spec[j * nh + kx] = col[j];
                }
            }
        }
        YTransform::Dct(plan) => {
            let mut re = vec![0.0; ny];
            let mut im = vec![0.0; ny];
            let mut scratch = vec![0.0; plan.get_scratch_len()];
            for kx in 0..nh {
                for j in 0..ny {
                    re[j] = spec[j * nh + kx].re;
                    im[j] = spec[j * nh + kx].im;
                }
                if forward {
                    plan.process_dct2_with_scratch(&mut re, &mut scratch);
                    plan.process_dct2_with_scratch(&mut im, &mut scratch);
                } else {
                    plan.process_dct3_with_scratch(&mut re, &mut scratch);
                    plan.process_dct3_with_scratch(&mut im, &mut scratch);
                }
                for j in 0..ny {
                    spec[j * nh + kx] = Complex64::new(re[j], im[j]);
                }
            }
        }
    }
}
