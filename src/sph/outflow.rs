//! Open faces of the domain: a liquid particle that passes one leaves the run, and what it
//! carried (mass, momentum, energy) is summed, so that the balances of the run stay closed:
//! mass inside + mass out = initial mass, to round-off.

use rayon::prelude::*;

use super::particles::Liquid;
use super::system::LiquidProps;
use crate::sim::part::Outflow;

/// The outflow faces of the domain box and the running totals of what left through them.
#[derive(Debug, Clone)]
pub struct OpenFaces<const D: usize> {
    pub min: [f64; D],
    pub max: [f64; D],
    /// open[axis][0 low, 1 high]
    pub open: [[bool; 2]; D],
    pub total: Outflow,
}

impl<const D: usize> OpenFaces<D> {
    fn beyond(&self, x: &[f64; D]) -> bool {
        (0..D).any(|a| {
            (self.open[a][0] && x[a] < self.min[a]) || (self.open[a][1] && x[a] > self.max[a])
        })
    }

    /// Removes the particles beyond an open face (called after the drift) and adds what they
    /// carry to the totals: momentum and kinetic energy at the half-step velocity they drifted
    /// with (after the first half kick the momentum of the whole liquid is what it was at the
    /// start of the step, so inside + out stays exact), the stored energy (elastic and −g·x,
    /// as `globals.csv` counts it) at the predicted density. Returns how many left. A step in
    /// which none leaves costs one parallel scan.
    pub fn remove(&mut self, l: &mut Liquid<D>, props: &[LiquidProps<D>]) -> usize {
        if !l.x.par_iter().with_min_len(4096).any(|x| self.beyond(x)) {
            return 0;
        }
        let keep: Vec<bool> = l.x.iter().map(|x| !self.beyond(x)).collect();
        let t = &mut self.total;
        let mut gone = 0;
        for i in (0..l.len()).filter(|&i| !keep[i]) {
            let m = l.mass[i];
            let pr = &props[l.fluid[i] as usize];
            let v2: f64 = l.v[i].iter().map(|v| v * v).sum();
            let gx: f64 = (0..D).map(|k| pr.g[k] * l.x[i][k]).sum();
            t.count += 1;
            t.mass += m;
            for k in 0..D {
                t.momentum[k] += m * l.v[i][k];
            }
            t.energy += 0.5 * m * v2 + m * (pr.eos.energy(l.rhop[i]) - gx);
            gone += 1;
        }
        for v in [&mut l.x, &mut l.v, &mut l.vp, &mut l.a] {
            retain(v, &keep);
        }
        for v in [
            &mut l.rho,
            &mut l.rhop,
            &mut l.drho,
            &mut l.p,
            &mut l.c,
            &mut l.mass,
        ] {
            retain(v, &keep);
        }
        retain(&mut l.fluid, &keep);
        retain(&mut l.id, &keep);
        retain(&mut l.side, &keep);
        gone
    }
}

/// Keeps the entries whose `keep` is true, in order (an empty array, such as the side labels
/// of a scene without screening, stays empty).
fn retain<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
    if v.is_empty() {
        return;
    }
    let mut w = 0;
    for r in 0..v.len() {
        if keep[r] {
            v[w] = v[r];
            w += 1;
        }
    }
    v.truncate(w);
}
