//! The SPH particle system: every liquid block and wall of a scene, one neighbour search.
//!
//! All SPH parts of a scene interact through the same sums, so they live in one system with a
//! per-particle liquid index. Liquid and wall particles are separate arrays with separate cell
//! lists on one grid, so each sweep is specialised to its neighbour type (no per-pair test of
//! "is this a wall").

use rayon::prelude::*;

use super::eos::Eos;
use super::kernel::Kernel;
use super::pair_data::{LiquidNeighbour, WallNeighbour};
use super::pair_loop::{PairLoop, Scratch, Units, vector_units};
use super::pair_real::{PairPrecision, PairReal};
use super::particles::{Liquid, Wall};
use super::verlet::NeighbourLists;
use crate::geom::cells::{CellList, Grid, permute};

/// Per-liquid constants (one entry per SPH part).
#[derive(Debug, Clone)]
pub struct LiquidProps<const D: usize> {
    pub part: String,
    pub material: String,
    pub eos: Eos,
    /// Kinematic viscosity ν (0 without a laminar term).
    pub nu: f64,
    /// Body acceleration from gravity interactions.
    pub g: [f64; D],
    /// ρ0 g / c0²: hydrostatic density gradient used by the density-diffusion correction.
    pub hydro: [f64; D],
}

/// Numerical parameters of the system.
#[derive(Debug, Clone)]
pub struct Params {
    pub dx: f64,
    pub h: f64,
    pub cfl: f64,
    pub alpha: f64,
    pub beta: f64,
    pub delta: Option<f64>,
    pub p_min: Option<f64>,
    /// Volume of a wall particle, dx^D.
    pub wall_volume: f64,
    /// Skin of the neighbour lists [m] (`sph.neighbour_skin` × h): they hold the pairs within
    /// 2h + skin and are built again when a particle has moved half of it.
    pub skin: f64,
}

/// The inner box of a fixed tank: its closed faces are impermeable planes. A liquid particle
/// that reaches one (only an extreme load drives one through the dummy layers) is put back on
/// it with its velocity into the wall removed; in ordinary flows the layers keep particles
/// half a spacing off the face and this never acts.
#[derive(Debug, Clone)]
pub struct Tank<const D: usize> {
    pub min: [f64; D],
    pub max: [f64; D],
    /// closed[axis][0 low, 1 high]
    pub closed: [[bool; 2]; D],
    /// Wall thickness: particles farther out than this are outside the tank.
    pub thickness: f64,
}

impl<const D: usize> Tank<D> {
    /// Within the tank or its walls (outside beyond an open face or the wall thickness).
    fn holds(&self, x: &[f64; D]) -> bool {
        (0..D).all(|a| {
            let lo = self.min[a]
                - if self.closed[a][0] {
                    self.thickness
                } else {
                    0.0
                };
            let hi = self.max[a]
                + if self.closed[a][1] {
                    self.thickness
                } else {
                    0.0
                };
            x[a] >= lo && x[a] <= hi
        })
    }

    /// Limits the velocity of a point of another body (a shell node) so that a drift of `dt`
    /// does not take it through a closed face: the walls bound a membrane spanning the tank.
    pub fn limit_velocity(&self, x: &[f64; D], v: &mut [f64; D], dt: f64) {
        if !self.holds(x) {
            return;
        }
        for a in 0..D {
            if self.closed[a][0] {
                v[a] = v[a].max((self.min[a] - x[a]) / dt);
            }
            if self.closed[a][1] {
                v[a] = v[a].min((self.max[a] - x[a]) / dt);
            }
        }
    }

    pub fn confine(&self, x: &mut [f64; D], v: &mut [f64; D], vp: &mut [f64; D]) {
        if !self.holds(x) {
            return;
        }
        for a in 0..D {
            if self.closed[a][0] && x[a] < self.min[a] {
                x[a] = self.min[a];
                v[a] = v[a].max(0.0);
                vp[a] = vp[a].max(0.0);
            }
            if self.closed[a][1] && x[a] > self.max[a] {
                x[a] = self.max[a];
                v[a] = v[a].min(0.0);
                vp[a] = vp[a].min(0.0);
            }
        }
    }
}

pub struct System<const D: usize, K: Kernel> {
    pub params: Params,
    pub kernel: K,
    pub grid: Grid<D>,
    pub domain_min: [f64; D],
    pub domain_max: [f64; D],
    pub liquid: Liquid<D>,
    pub wall: Wall<D>,
    pub props: Vec<LiquidProps<D>>,
    pub wall_names: Vec<String>,
    /// Any wall part moving: then the walls are advanced and re-sorted each step.
    pub walls_move: bool,
    /// Fixed tanks, whose closed faces liquid particles cannot pass.
    pub tanks: Vec<Tank<D>>,
    /// Faces of the domain that let liquid out (none: a particle leaving stops the run).
    pub outflow: Option<super::outflow::OpenFaces<D>>,
    pub(crate) cells_l: CellList,
    pub(crate) cells_w: CellList,
    scratch_v: Vec<[f64; D]>,
    scratch_s: Vec<f64>,
    scratch_u16: Vec<u16>,
    scratch_u32: Vec<u32>,
    scratch_i8: Vec<i8>,
    pub(crate) sorted_walls: bool,
    /// Extrapolate only the wall particles within reach of the liquid (the others get the
    /// values of a wall without liquid around it, which a full pass would give them); off only
    /// to measure or check that this changes nothing.
    pub walls_in_reach_only: bool,
    pub(crate) wall_cells: Vec<super::wall_reach::WallCell<D>>,
    pub(crate) wall_in_reach: Vec<bool>,
    /// The float type of the pair arithmetic (`sph.pair_precision`).
    pub pair_precision: PairPrecision,
    /// The pair loop's neighbour records, in the particles' (cell) order: those of the pair
    /// precision in use (the others stay empty).
    nb: Records<D, f64>,
    nb32: Records<D, f32>,
    /// The pair loop's neighbour lists (`src/sph/verlet.rs`).
    pub(crate) lists: NeighbourLists<D>,
    /// The build of the pair loop that runs ([`vector_units`]; fewer only to check that every
    /// build gives the same bits).
    pub vector_units: Units,
}

/// The neighbour records of one pair precision.
#[derive(Debug, Default)]
struct Records<const D: usize, T: PairReal> {
    liquid: Vec<LiquidNeighbour<D, T>>,
    wall: Vec<WallNeighbour<D, T>>,
}

impl<const D: usize, K: Kernel> System<D, K> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        params: Params,
        domain_min: [f64; D],
        domain_max: [f64; D],
        periodic: [bool; D],
        liquid: Liquid<D>,
        wall: Wall<D>,
        props: Vec<LiquidProps<D>>,
        wall_names: Vec<String>,
        walls_move: bool,
    ) -> Self {
        let kernel = K::new(params.h, D);
        // The cells reach 2h + skin (`src/sph/verlet.rs`); a periodic axis must stay three
        // reaches long (the scene's check is three supports), so the skin yields to it.
        let mut skin = params.skin.max(0.0);
        for k in 0..D {
            if periodic[k] {
                let length = domain_max[k] - domain_min[k];
                let room = length / 3.0 - kernel.radius() - 1e-9 * length;
                skin = skin.min(room.max(0.0));
            }
        }
        let grid = Grid::new(domain_min, domain_max, kernel.radius() + skin, periodic);
        let lists = NeighbourLists::new(&grid, skin);
        System {
            params,
            kernel,
            grid,
            domain_min,
            domain_max,
            liquid,
            wall,
            props,
            wall_names,
            walls_move,
            tanks: Vec::new(),
            outflow: None,
            cells_l: CellList::default(),
            cells_w: CellList::default(),
            scratch_v: Vec::new(),
            scratch_s: Vec::new(),
            scratch_u16: Vec::new(),
            scratch_u32: Vec::new(),
            scratch_i8: Vec::new(),
            sorted_walls: false,
            walls_in_reach_only: true,
            wall_cells: Vec::new(),
            wall_in_reach: Vec::new(),
            pair_precision: PairPrecision::F64,
            nb: Records::default(),
            nb32: Records::default(),
            lists,
            vector_units: vector_units(),
        }
    }

    /// Pressure and sound speed from the predicted density (cavitation floor applied).
    pub fn update_pressure(&mut self) {
        let props = &self.props;
        let p_min = self.params.p_min.unwrap_or(f64::NEG_INFINITY);
        let l = &mut self.liquid;
        (
            l.p.par_iter_mut(),
            l.c.par_iter_mut(),
            l.rhop.par_iter(),
            l.fluid.par_iter(),
        )
            .into_par_iter()
            .with_min_len(2048)
            .for_each(|(p, c, &rho, &f)| {
                let eos = &props[f as usize].eos;
                *p = eos.pressure(rho).max(p_min);
                *c = eos.sound_speed(rho);
            });
        let rho_ref = self.rho_ref();
        let floor = self.floor_densities();
        match self.pair_precision {
            PairPrecision::F64 => {
                liquid_records(&self.liquid, rho_ref, &floor, &mut self.nb.liquid)
            }
            PairPrecision::F32 => {
                liquid_records(&self.liquid, rho_ref, &floor, &mut self.nb32.liquid)
            }
        }
    }

    /// Per liquid, the density of the cavitation floor (0 without one): below it a particle
    /// counts with its volume, and its p/ρ², at that density.
    pub(crate) fn floor_densities(&self) -> Vec<f64> {
        let p_min = self.params.p_min;
        self.props
            .iter()
            .map(|pr| p_min.map_or(0.0, |p| pr.eos.density(p).max(0.0)))
            .collect()
    }

    /// The density the f32 records store ρ − ρ_ref from: the first liquid's ρ0 (0 in f64,
    /// where the records hold ρ itself).
    fn rho_ref(&self) -> f64 {
        match self.pair_precision {
            PairPrecision::F64 => 0.0,
            PairPrecision::F32 => self.props.first().map_or(0.0, |p| p.eos.rho0()),
        }
    }

    /// The walls' neighbour records from their extrapolated state.
    fn wall_records(&mut self) {
        let (rho_ref, vol) = (self.rho_ref(), self.params.wall_volume);
        match self.pair_precision {
            PairPrecision::F64 => wall_records(&self.wall, rho_ref, vol, &mut self.nb.wall),
            PairPrecision::F32 => wall_records(&self.wall, rho_ref, vol, &mut self.nb32.wall),
        }
    }

    /// Sorts both particle sets by cell and rebuilds the cell lists.
    pub fn sort(&mut self) {
        self.cells_l.build(&self.grid, &self.liquid.x);
        let order = std::mem::take(&mut self.cells_l.order);
        let l = &mut self.liquid;
        for v in [&mut l.x, &mut l.v, &mut l.vp, &mut l.a] {
            permute(v, &order, &mut self.scratch_v);
        }
        for v in [
            &mut l.rho,
            &mut l.rhop,
            &mut l.drho,
            &mut l.p,
            &mut l.c,
            &mut l.mass,
        ] {
            permute(v, &order, &mut self.scratch_s);
        }
        permute(&mut l.fluid, &order, &mut self.scratch_u16);
        permute(&mut l.id, &order, &mut self.scratch_u32);
        if !l.side.is_empty() {
            permute(&mut l.side, &order, &mut self.scratch_i8);
        }
        self.cells_l.order = order;
        if self.walls_move || !self.sorted_walls {
            self.cells_w.build(&self.grid, &self.wall.x);
            let order = std::mem::take(&mut self.cells_w.order);
            let w = &mut self.wall;
            for v in [&mut w.x, &mut w.v, &mut w.vv] {
                permute(v, &order, &mut self.scratch_v);
            }
            for v in [&mut w.p, &mut w.rho] {
                permute(v, &order, &mut self.scratch_s);
            }
            permute(&mut w.part, &order, &mut self.scratch_u16);
            permute(&mut w.id, &order, &mut self.scratch_u32);
            if !w.side.is_empty() {
                permute(&mut w.side, &order, &mut self.scratch_i8);
            }
            self.cells_w.order = order;
            self.sorted_walls = true;
            self.index_wall_cells();
        }
    }

    /// Adami's extrapolation: wall pressure from the liquid around it, corrected by the
    /// hydrostatic and inertial gradient (g − a_wall) (prescribed walls have a_wall = 0), the
    /// density from the EOS of the nearest liquid, and the no-slip velocity 2 v_wall − ṽ.
    pub fn extrapolate_walls(&mut self) {
        if self.liquid.side.is_empty() {
            self.extrapolate_walls_with::<false>()
        } else {
            self.extrapolate_walls_with::<true>()
        }
    }

    /// With `SCREEN`, liquid and wall particles on opposite sides of a surface are not
    /// neighbours.
    fn extrapolate_walls_with<const SCREEN: bool>(&mut self) {
        let k = self.kernel;
        let r2max = k.radius() * k.radius();
        let (list, shifts) = (&self.lists.wall_liquid, &self.lists.shifts);
        let l = &self.liquid;
        let props = &self.props;
        let p_min = self.params.p_min.unwrap_or(f64::NEG_INFINITY);
        let w = &mut self.wall;
        let wall_side = &w.side;
        let in_reach = &self.wall_in_reach;
        // A wall without liquid around it: the reference state of the first liquid.
        let Some(first) = props.first() else {
            return;
        };
        let eos = &first.eos;
        let p_far = eos.pressure(eos.rho0()).max(p_min);
        let rho_far = eos.density(p_far);
        (
            w.p.par_iter_mut(),
            w.rho.par_iter_mut(),
            w.vv.par_iter_mut(),
            w.x.par_iter(),
            w.v.par_iter(),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(512)
            .for_each(|(i, (pw, rhow, vvw, xw, vw))| {
                if !in_reach[i] {
                    (*pw, *rhow, *vvw) = (p_far, rho_far, *vw);
                    return;
                }
                let si = if SCREEN { wall_side[i] } else { 0 };
                let mut sw = 0.0;
                let mut sp = 0.0;
                let mut srd = [0.0; D];
                let mut sv = [0.0; D];
                let mut best = (0.0, 0u16);
                list.for_each_segment(i, |base, image, offsets| {
                    let shift = shifts.of(image);
                    for &o in offsets {
                        let j = base + o as usize;
                        let mut d = [0.0; D];
                        let mut r2 = 0.0;
                        for a in 0..D {
                            d[a] = xw[a] - l.x[j][a] - shift[a];
                            r2 += d[a] * d[a];
                        }
                        if r2 >= r2max || (SCREEN && si * l.side[j] < 0) {
                            continue;
                        }
                        let wgt = k.w(r2.sqrt());
                        sw += wgt;
                        sp += l.p[j] * wgt;
                        for a in 0..D {
                            srd[a] += l.rhop[j] * d[a] * wgt;
                            sv[a] += l.vp[j][a] * wgt;
                        }
                        if wgt > best.0 {
                            best = (wgt, l.fluid[j]);
                        }
                    }
                });
                let props = &props[best.1 as usize];
                if sw > 0.0 {
                    let mut gd = 0.0;
                    for a in 0..D {
                        gd += props.g[a] * srd[a];
                    }
                    *pw = ((sp + gd) / sw).max(p_min);
                    for a in 0..D {
                        vvw[a] = 2.0 * vw[a] - sv[a] / sw;
                    }
                } else {
                    *pw = props.eos.pressure(props.eos.rho0()).max(p_min);
                    *vvw = *vw;
                }
                *rhow = props.eos.density(*pw);
            });
        self.wall_records();
    }

    /// Accelerations and density rates of the liquid at the predicted state.
    pub fn rates(&mut self) {
        match self.pair_precision {
            PairPrecision::F64 => {
                let nb = std::mem::take(&mut self.nb);
                // Chunks of eight f64 fill a 512-bit register.
                if self.vector_units == Units::Avx512 {
                    self.rates_in::<f64, 8>(&nb);
                } else {
                    self.rates_in::<f64, 4>(&nb);
                }
                self.nb = nb;
            }
            PairPrecision::F32 => {
                let nb = std::mem::take(&mut self.nb32);
                self.rates_in::<f32, 8>(&nb);
                self.nb32 = nb;
            }
        }
    }

    /// The rates with pair arithmetic in `T` on lanes of `L` (a 256- or 512-bit register).
    fn rates_in<T: PairReal, const L: usize>(&mut self, nb: &Records<D, T>) {
        let laminar = self.props.iter().any(|p| p.nu > 0.0);
        let screen = !self.liquid.side.is_empty();
        match (laminar, self.params.delta.is_some(), screen) {
            (false, false, false) => self.rates_with::<T, L, false, false, false>(nb),
            (true, false, false) => self.rates_with::<T, L, true, false, false>(nb),
            (false, true, false) => self.rates_with::<T, L, false, true, false>(nb),
            (true, true, false) => self.rates_with::<T, L, true, true, false>(nb),
            (false, false, true) => self.rates_with::<T, L, false, false, true>(nb),
            (true, false, true) => self.rates_with::<T, L, true, false, true>(nb),
            (false, true, true) => self.rates_with::<T, L, false, true, true>(nb),
            (true, true, true) => self.rates_with::<T, L, true, true, true>(nb),
        }
    }

    /// `SCREEN`: pairs on opposite sides of a surface (a membrane with liquid on both faces)
    /// exchange no force; the surface carries the load between them through contact.
    fn rates_with<
        T: PairReal,
        const L: usize,
        const LAMINAR: bool,
        const DIFFUSION: bool,
        const SCREEN: bool,
    >(
        &mut self,
        nb: &Records<D, T>,
    ) {
        let mut a = std::mem::take(&mut self.liquid.a);
        let mut drho = std::mem::take(&mut self.liquid.drho);
        let k = self.kernel;
        let h = k.h();
        let delta_h = self.params.delta.unwrap_or(0.0) * h;
        let props = &self.props;
        // δ h c0 per liquid: the diffusion's coefficient is the liquid's reference sound speed,
        // the same for both particles of a pair (the term acts within one liquid), so the sum
        // is antisymmetric and conserves mass where Tait's c_i differ (docs/sph.md, "The
        // density diffusion's sound speed").
        let delta_h_c0: Vec<f64> = props.iter().map(|p| delta_h * p.eos.c0()).collect();
        let nu: Vec<T> = props.iter().map(|p| T::of(p.nu)).collect();
        let hydro: Vec<[T; D]> = props.iter().map(|p| p.hydro.map(T::of)).collect();
        let l = &self.liquid;
        let pairs = PairLoop {
            kernel: k,
            list_l: &self.lists.liquid,
            list_w: &self.lists.wall,
            shifts: &self.lists.shifts,
            x_l: &l.x,
            x_w: &self.wall.x,
            nb_l: &nb.liquid,
            nb_w: &nb.wall,
            rho_ref: T::of(self.rho_ref()),
            fluid: &l.fluid,
            side_l: &l.side,
            side_w: &self.wall.side,
            nu: &nu,
            hydro: &hydro,
            r2max: k.radius() * k.radius(),
            eps: T::of(0.01 * h * h),
            alpha: T::of(self.params.alpha),
            beta: T::of(self.params.beta),
            wall_volume: T::of(self.params.wall_volume),
        };
        // f32 keeps its chunks of eight in the AVX2 build where the CPU has AVX-512 too.
        let units = self.vector_units;
        a.par_iter_mut()
            .zip(drho.par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .for_each_init(Scratch::default, |scratch, (i, (ai, di))| {
                let sums = pairs.particle::<L, LAMINAR, DIFFUSION, SCREEN>(i, scratch, units);
                let pr = &props[l.fluid[i] as usize];
                for q in 0..D {
                    ai[q] = sums.acc[q] + pr.g[q];
                }
                *di = l.rhop[i] * sums.cont;
                if DIFFUSION {
                    *di += delta_h_c0[l.fluid[i] as usize] * sums.diff;
                }
            });
        self.liquid.a = a;
        self.liquid.drho = drho;
    }

    /// Force of the liquid on the wall particles of part `part` (the reaction of the
    /// pressure and viscous pair terms the liquid feels from them).
    pub fn wall_force(&self, part: u16) -> [f64; D] {
        let k = self.kernel;
        let h = k.h();
        let r2max = k.radius() * k.radius();
        let eps = 0.01 * h * h;
        let (alpha, beta) = (self.params.alpha, self.params.beta);
        let vw_vol = self.params.wall_volume;
        let floor = self.floor_densities();
        let grid = &self.grid;
        let l = &self.liquid;
        let w = &self.wall;
        let per_chunk: Vec<[f64; D]> = (0..w.len())
            .into_par_iter()
            .fold_chunks(
                1024,
                || [0.0; D],
                |mut total, j| {
                    if w.part[j] == part {
                        let xw = w.x[j];
                        let rhow = w.rho[j];
                        let mw = rhow * vw_vol;
                        let pw = w.p[j] / (rhow * rhow);
                        grid.for_each_neighbour_run(
                            &self.cells_l,
                            &grid.coords(&xw),
                            |run, shift| {
                                for i in run {
                                    let mut d = [0.0; D];
                                    let mut r2 = 0.0;
                                    for q in 0..D {
                                        d[q] = l.x[i][q] + shift[q] - xw[q];
                                        r2 += d[q] * d[q];
                                    }
                                    if r2 >= r2max {
                                        continue;
                                    }
                                    let f = k.grad_factor(r2.sqrt());
                                    let rhoi = l.rhop[i];
                                    let mut vdr = 0.0;
                                    for q in 0..D {
                                        vdr += (l.vp[i][q] - w.vv[j][q]) * d[q];
                                    }
                                    // p/ρ² as the pair loop's record has it.
                                    let rv = rhoi.max(floor[l.fluid[i] as usize]);
                                    let mut pij = l.p[i] / (rv * rv) + pw;
                                    if vdr < 0.0 {
                                        let mu = h * vdr / (r2 + eps);
                                        pij += (-alpha * l.c[i] * mu + beta * mu * mu)
                                            / (0.5 * (rhoi + rhow));
                                    }
                                    // Liquid particle i feels −m_w pij ∇W along d = x_i − x_w; the wall
                                    // feels the opposite, weighted by m_i.
                                    let s = l.mass[i] * mw * pij * f;
                                    for q in 0..D {
                                        total[q] += s * d[q];
                                    }
                                }
                            },
                        );
                    }
                    total
                },
            )
            .collect();
        let mut f = [0.0; D];
        for c in per_chunk {
            for q in 0..D {
                f[q] += c[q];
            }
        }
        f
    }

    /// Shepard-interpolated liquid quantity at a point: Σ q_j W V_j / Σ W V_j, over the
    /// particles `take` accepts.
    pub fn interpolate(
        &self,
        x: &[f64; D],
        take: impl Fn(usize) -> bool,
        q: impl Fn(usize) -> f64,
    ) -> f64 {
        let k = self.kernel;
        let r2max = k.radius() * k.radius();
        let l = &self.liquid;
        let (mut num, mut den) = (0.0, 0.0);
        self.grid
            .for_each_neighbour_run(&self.cells_l, &self.grid.coords(x), |run, shift| {
                for j in run {
                    let mut r2 = 0.0;
                    for a in 0..D {
                        let d = x[a] - l.x[j][a] - shift[a];
                        r2 += d * d;
                    }
                    if r2 < r2max && take(j) {
                        let wv = k.w(r2.sqrt()) * l.mass[j] / l.rhop[j];
                        num += q(j) * wv;
                        den += wv;
                    }
                }
            });
        if den > 0.0 { num / den } else { f64::NAN }
    }

    /// The particles a point probe of liquid `fluid` samples at `x` (every particle if None):
    /// those of that liquid, and where a surface screens pairs, of them those on the side of
    /// the one nearest to `x` (a probe at a membrane's face reads its own side only).
    pub fn probe_filter(&self, x: &[f64; D], fluid: Option<u16>) -> impl Fn(usize) -> bool {
        let l = &self.liquid;
        let mine = move |j: usize| fluid.is_none_or(|f| l.fluid[j] == f);
        let screened = fluid.is_some() && !l.side.is_empty();
        let mut side = 0;
        if screened {
            let k = self.kernel;
            let r2max = k.radius() * k.radius();
            let mut best = r2max;
            self.grid
                .for_each_neighbour_run(&self.cells_l, &self.grid.coords(x), |run, shift| {
                    for j in run {
                        let r2: f64 = (0..D).map(|a| (x[a] - l.x[j][a] - shift[a]).powi(2)).sum();
                        if r2 < best && mine(j) {
                            best = r2;
                            side = l.side[j];
                        }
                    }
                });
        }
        move |j| mine(j) && (side == 0 || l.side[j] * side >= 0)
    }

    /// Mean number of liquid and wall neighbours of a liquid particle (benchmarks).
    pub fn mean_neighbours(&self) -> f64 {
        let k = self.kernel;
        let r2max = k.radius() * k.radius();
        let grid = &self.grid;
        let l = &self.liquid;
        let count: usize = (0..l.len())
            .into_par_iter()
            .map(|i| {
                let xi = l.x[i];
                let mut n = 0;
                for (cells, xs) in [(&self.cells_l, &l.x), (&self.cells_w, &self.wall.x)] {
                    grid.for_each_neighbour_run(cells, &grid.coords(&xi), |run, shift| {
                        for j in run {
                            let mut r2 = 0.0;
                            for a in 0..D {
                                let d = xi[a] - xs[j][a] - shift[a];
                                r2 += d * d;
                            }
                            if r2 < r2max && r2 > 0.0 {
                                n += 1;
                            }
                        }
                    });
                }
                n
            })
            .sum();
        count as f64 / l.len().max(1) as f64
    }
}

fn liquid_records<const D: usize, T: PairReal>(
    l: &Liquid<D>,
    rho_ref: f64,
    floor: &[f64],
    out: &mut Vec<LiquidNeighbour<D, T>>,
) {
    out.clear();
    out.par_extend((0..l.len()).into_par_iter().with_min_len(2048).map(|i| {
        let f = floor[l.fluid[i] as usize];
        LiquidNeighbour::new(l.vp[i], l.rhop[i], rho_ref, l.mass[i], l.p[i], l.c[i], f)
    }));
}

fn wall_records<const D: usize, T: PairReal>(
    w: &Wall<D>,
    rho_ref: f64,
    volume: f64,
    out: &mut Vec<WallNeighbour<D, T>>,
) {
    out.clear();
    out.par_extend(
        (0..w.len())
            .into_par_iter()
            .with_min_len(2048)
            .map(|i| WallNeighbour::new(w.v[i], w.vv[i], w.p[i], w.rho[i], rho_ref, volume)),
    );
}
