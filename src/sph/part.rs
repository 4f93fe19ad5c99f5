//! The SPH system as a part of the driver: stepping, checks, probes, output, state.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::kernel::Kernel;
use super::system::System;
use super::verlet::wrap_into_period;
use crate::output::vtk::{Field, FieldData, PointCloud, write_polydata};
use crate::scene::schema::{Probe, Quantity};
use crate::sim::part::{Description, Failure, FailureKind, Globals, Part, Timers};

/// Chunk size of the fixed-order reductions (energies do not depend on the thread count).
const CHUNK: usize = 4096;

impl<const D: usize, K: Kernel + 'static> System<D, K> {
    fn to3(x: &[f64; D]) -> [f64; 3] {
        let mut p = [0.0; 3];
        p[..D].copy_from_slice(x);
        p
    }

    fn liquid_cloud_write(&self, path: &Path, items: Option<&[usize]>) -> std::io::Result<()> {
        let l = &self.liquid;
        let idx: Vec<usize> = items.map_or_else(|| (0..l.len()).collect(), |s| s.to_vec());
        // Positions in the period (between builds of the lists they are kept unwrapped).
        let points: Vec<[f64; 3]> = idx
            .iter()
            .map(|&i| {
                let mut x = l.x[i];
                wrap_into_period(&mut x, &self.grid);
                Self::to3(&x)
            })
            .collect();
        let vel: Vec<[f64; 3]> = idx.iter().map(|&i| Self::to3(&l.v[i])).collect();
        let acc: Vec<[f64; 3]> = idx.iter().map(|&i| Self::to3(&l.a[i])).collect();
        let rho: Vec<f64> = idx.iter().map(|&i| l.rho[i]).collect();
        let p: Vec<f64> = idx.iter().map(|&i| l.p[i]).collect();
        let fluid: Vec<i32> = idx.iter().map(|&i| l.fluid[i] as i32).collect();
        let id: Vec<u64> = idx.iter().map(|&i| l.id[i] as u64).collect();
        let cloud = PointCloud {
            points: &points,
            fields: vec![
                Field::Vector {
                    name: "velocity",
                    data: &vel,
                },
                Field::Vector {
                    name: "acceleration",
                    data: &acc,
                },
                Field::Scalar {
                    name: "density",
                    data: FieldData::F64(&rho),
                },
                Field::Scalar {
                    name: "pressure",
                    data: FieldData::F64(&p),
                },
                Field::Scalar {
                    name: "fluid",
                    data: FieldData::I32(&fluid),
                },
                Field::Scalar {
                    name: "id",
                    data: FieldData::U64(&id),
                },
            ],
        };
        write_polydata(path, &cloud)
    }

    fn wall_cloud_write(&self, path: &Path) -> std::io::Result<()> {
        let w = &self.wall;
        let points: Vec<[f64; 3]> =
            w.x.iter()
                .map(|x| {
                    let mut x = *x;
                    wrap_into_period(&mut x, &self.grid);
                    Self::to3(&x)
                })
                .collect();
        let vel: Vec<[f64; 3]> = w.v.iter().map(Self::to3).collect();
        let part: Vec<i32> = w.part.iter().map(|&p| p as i32).collect();
        let id: Vec<u64> = w.id.iter().map(|&i| i as u64).collect();
        let cloud = PointCloud {
            points: &points,
            fields: vec![
                Field::Vector {
                    name: "velocity",
                    data: &vel,
                },
                Field::Scalar {
                    name: "density",
                    data: FieldData::F64(&w.rho),
                },
                Field::Scalar {
                    name: "pressure",
                    data: FieldData::F64(&w.p),
                },
                Field::Scalar {
                    name: "part",
                    data: FieldData::I32(&part),
                },
                Field::Scalar {
                    name: "id",
                    data: FieldData::U64(&id),
                },
            ],
        };
        write_polydata(path, &cloud)
    }

    /// v += dt/2 a and ρ += dt/2 Dρ/Dt: both half kicks of the step.
    fn half_kick(&mut self, dt: f64) {
        let half = 0.5 * dt;
        let l = &mut self.liquid;
        l.v.par_iter_mut()
            .zip(l.a.par_iter())
            .with_min_len(CHUNK)
            .for_each(|(v, a)| {
                for k in 0..D {
                    v[k] += half * a[k];
                }
            });
        l.rho
            .par_iter_mut()
            .zip(l.drho.par_iter())
            .with_min_len(CHUNK)
            .for_each(|(rho, d)| *rho += half * d);
    }

    fn stable_dt_of_state(&self) -> f64 {
        let h = self.kernel.h();
        let l = &self.liquid;
        let (acoustic, force) = (0..l.len())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|i| {
                let v2: f64 = l.v[i].iter().map(|x| x * x).sum();
                let a2: f64 = l.a[i].iter().map(|x| x * x).sum();
                (h / (l.c[i] + v2.sqrt()), (h / a2.sqrt().max(1e-300)).sqrt())
            })
            .reduce(
                || (f64::INFINITY, f64::INFINITY),
                |x, y| (x.0.min(y.0), x.1.min(y.1)),
            );
        let nu_max = self.props.iter().map(|p| p.nu).fold(0.0, f64::max);
        let viscous = if nu_max > 0.0 {
            0.125 * h * h / nu_max
        } else {
            f64::INFINITY
        };
        (self.params.cfl * acoustic.min(force)).min(viscous)
    }
}

#[derive(Serialize, Deserialize)]
struct State {
    dim: usize,
    x: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    rho: Vec<f64>,
    drho: Vec<f64>,
    /// The drift's predicted density, whose pressure the contact's mirror reads before the
    /// next force evaluation recomputes it: restored, a continued run sees the same pressure.
    rhop: Vec<f64>,
    mass: Vec<f64>,
    fluid: Vec<u16>,
    id: Vec<u32>,
    wall_x: Vec<f64>,
    wall_v: Vec<f64>,
    wall_part: Vec<u16>,
    wall_id: Vec<u32>,
    /// Totals of the outflow faces (none without them).
    outflow: Option<crate::sim::part::Outflow>,
    /// Positions at the last build of the neighbour lists (the walls' where they move): the
    /// particles are in the cell order of these, and a continued run builds the same lists.
    x_build: Vec<f64>,
    wall_x_build: Vec<f64>,
}

fn flat<const D: usize>(v: &[[f64; D]]) -> Vec<f64> {
    v.iter().flatten().copied().collect()
}

fn unflat<const D: usize>(v: &[f64]) -> Vec<[f64; D]> {
    v.chunks_exact(D)
        .map(|c| {
            let mut a = [0.0; D];
            a.copy_from_slice(c);
            a
        })
        .collect()
}

impl<const D: usize, K: Kernel + 'static> Part for System<D, K> {
    fn name(&self) -> &str {
        "sph"
    }

    fn describe(&self) -> Vec<Description> {
        let mut out = Vec::new();
        for (f, pr) in self.props.iter().enumerate() {
            let n = self
                .liquid
                .fluid
                .iter()
                .filter(|&&x| x as usize == f)
                .count();
            let mut terms = vec![format!("{} liquid", pr.material)];
            if pr.nu > 0.0 {
                terms.push(format!("laminar viscosity ν = {:e} m²/s", pr.nu));
            }
            if pr.g.iter().any(|&g| g != 0.0) {
                terms.push(format!("gravity {:?} m/s²", pr.g));
            }
            out.push(Description {
                name: pr.part.clone(),
                kind: "sph".into(),
                count: n,
                detail: terms.join(", "),
            });
        }
        for (k, name) in self.wall_names.iter().enumerate() {
            let n = self.wall.part.iter().filter(|&&x| x as usize == k).count();
            out.push(Description {
                name: name.clone(),
                kind: "walls".into(),
                count: n,
                detail: "dummy particles, Adami pressure extrapolation".into(),
            });
        }
        out
    }

    fn count(&self) -> usize {
        self.liquid.len()
    }

    fn memory_bytes(&self) -> usize {
        let precision = self.pair_precision;
        self.liquid.len() * super::particles::Liquid::<D>::bytes_per_particle(precision)
            + self.wall.len() * super::particles::Wall::<D>::bytes_per_particle(precision)
            + self.cells_l.memory_bytes()
            + self.cells_w.memory_bytes()
            + self.lists.memory_bytes()
            + 8 * self.grid.cell_count()
    }

    fn init(&mut self, timers: &mut Timers) -> Result<(), Failure> {
        let l = &mut self.liquid;
        l.vp.clone_from(&l.v);
        l.rhop.clone_from(&l.rho);
        self.check()?;
        self.forces(timers)
    }

    fn stable_dt(&self) -> f64 {
        self.stable_dt_of_state()
    }

    fn kick(&mut self, dt: f64) {
        self.half_kick(dt);
    }

    fn drift(&mut self, dt: f64) {
        let half = 0.5 * dt;
        let grid = &self.grid;
        let tanks = &self.tanks;
        let l = &mut self.liquid;
        (
            l.x.par_iter_mut(),
            l.v.par_iter_mut(),
            l.vp.par_iter_mut(),
            l.a.par_iter(),
        )
            .into_par_iter()
            .with_min_len(CHUNK)
            .for_each(|(x, v, vp, a)| {
                for k in 0..D {
                    x[k] += dt * v[k];
                    vp[k] = v[k] + half * a[k];
                }
                // Between builds of the lists a particle keeps its position unwrapped
                // (`src/sph/verlet.rs`); the tanks see its image in the period.
                if !tanks.is_empty() {
                    let mut xw = *x;
                    wrap_into_period(&mut xw, grid);
                    let before = xw;
                    for t in tanks {
                        t.confine(&mut xw, v, vp);
                    }
                    for k in 0..D {
                        if xw[k] != before[k] {
                            x[k] = if grid.periodic[k] {
                                x[k] + (xw[k] - before[k])
                            } else {
                                xw[k]
                            };
                        }
                    }
                }
            });
        (l.rhop.par_iter_mut(), l.rho.par_iter(), l.drho.par_iter())
            .into_par_iter()
            .with_min_len(CHUNK)
            .for_each(|(rhop, rho, d)| *rhop = *rho + half * d);
        if let Some(o) = &mut self.outflow
            && o.remove(&mut self.liquid, &self.props) > 0
        {
            // The lists index the particles that were there.
            self.lists.stale = true;
        }
        // Sides are found again from the new positions before the forces.
        self.liquid.side.fill(0);
        self.wall.side.fill(0);
        if self.walls_move {
            let w = &mut self.wall;
            w.x.par_iter_mut()
                .zip(w.v.par_iter())
                .with_min_len(CHUNK)
                .for_each(|(x, v)| {
                    for k in 0..D {
                        x[k] += dt * v[k];
                    }
                });
        }
    }

    fn contact_points(&mut self) -> Option<crate::sim::part::ContactPoints<'_>> {
        if D != 3 {
            return None;
        }
        let bounds = self
            .tanks
            .iter()
            .map(|t| crate::sph::system::Tank {
                min: std::array::from_fn(|a| t.min[a]),
                max: std::array::from_fn(|a| t.max[a]),
                closed: std::array::from_fn(|a| t.closed[a]),
                thickness: t.thickness,
            })
            .collect();
        let k = self.kernel;
        let rho_floor = self.floor_densities();
        let l = &mut self.liquid;
        let (x, _) = l.x.as_flattened().as_chunks::<3>();
        let (v, _) = l.v.as_flattened_mut().as_chunks_mut::<3>();
        let (a, _) = l.a.as_flattened_mut().as_chunks_mut::<3>();
        Some(crate::sim::part::ContactPoints {
            x,
            v,
            a,
            mass: &l.mass,
            p: &l.p,
            c: &l.c,
            rho: &mut l.rho,
            fluid: &l.fluid,
            p_floor: self.params.p_min.unwrap_or(f64::NEG_INFINITY),
            rho_floor,
            kernel: Box::new(move |r| k.w(r)),
            kernel_radius: k.radius(),
            radius: 0.5 * self.params.dx,
            bounds,
        })
    }

    fn screening(&mut self) -> Option<crate::sim::part::Screening<'_>> {
        if D != 3 {
            return None;
        }
        let (liquid_x, _) = self.liquid.x.as_flattened().as_chunks::<3>();
        let (wall_x, _) = self.wall.x.as_flattened().as_chunks::<3>();
        Some(crate::sim::part::Screening {
            liquid_x,
            liquid_side: &mut self.liquid.side,
            wall_x,
            wall_side: &mut self.wall.side,
            band: self.kernel.radius(),
            over_tolerance: 0.5 * self.params.dx,
        })
    }

    fn forces(&mut self, timers: &mut Timers) -> Result<(), Failure> {
        let t0 = Instant::now();
        self.update_lists();
        let t1 = Timers::lap(&mut timers.neighbours, t0);
        self.update_pressure();
        self.extrapolate_walls();
        let t2 = Timers::lap(&mut timers.walls, t1);
        self.rates();
        Timers::lap(&mut timers.forces, t2);
        Ok(())
    }

    fn correct(&mut self, dt: f64) {
        self.half_kick(dt);
    }

    fn check(&self) -> Result<(), Failure> {
        let l = &self.liquid;
        let bad: Vec<usize> = (0..l.len())
            .into_par_iter()
            .filter(|&i| {
                !(l.rho[i].is_finite()
                    && l.x[i]
                        .iter()
                        .chain(&l.v[i])
                        .chain(&l.a[i])
                        .all(|x| x.is_finite())
                    && l.drho[i].is_finite())
            })
            .collect();
        if !bad.is_empty() {
            return Err(Failure {
                kind: FailureKind::NotFinite,
                message: format!(
                    "{} liquid particle(s) have non-finite position, velocity, density or rate (first id {})",
                    bad.len(),
                    l.id[bad[0]]
                ),
                items: bad,
            });
        }
        let (lo, hi, grid) = (self.domain_min, self.domain_max, &self.grid);
        let out: Vec<usize> = (0..l.len())
            .into_par_iter()
            .filter(|&i| {
                (0..D).any(|k| !grid.periodic[k] && (l.x[i][k] < lo[k] || l.x[i][k] > hi[k]))
            })
            .collect();
        if !out.is_empty() {
            return Err(Failure {
                kind: FailureKind::LeftDomain,
                message: format!(
                    "{} liquid particle(s) left the domain {:?}–{:?} (first id {} at {:?}); enlarge run.domain or look for a leak in the walls",
                    out.len(),
                    lo,
                    hi,
                    l.id[out[0]],
                    l.x[out[0]]
                ),
                items: out,
            });
        }
        let neg: Vec<usize> = (0..l.len())
            .into_par_iter()
            .filter(|&i| l.rho[i] <= 0.0)
            .collect();
        if !neg.is_empty() {
            return Err(Failure {
                kind: FailureKind::Unphysical,
                message: format!(
                    "{} liquid particle(s) reached zero or negative density (first id {}); lower cfl or set sph.cavitation_pressure",
                    neg.len(),
                    l.id[neg[0]]
                ),
                items: neg,
            });
        }
        Ok(())
    }

    fn probe(&self, probe: &Probe) -> Option<Vec<(String, f64)>> {
        let l = &self.liquid;
        match probe {
            Probe::Point(p) => {
                let mut x = [0.0; D];
                x.copy_from_slice(&p.position[..D]);
                let fluid = match &p.liquid {
                    Some(n) => Some(self.props.iter().position(|pr| pr.part == *n)? as u16),
                    None => None,
                };
                let take = self.probe_filter(&x, fluid);
                Some(match p.quantity {
                    Quantity::Pressure => {
                        vec![(p.name.clone(), self.interpolate(&x, &take, |j| l.p[j]))]
                    }
                    Quantity::Density => {
                        vec![(p.name.clone(), self.interpolate(&x, &take, |j| l.rhop[j]))]
                    }
                    Quantity::Velocity => (0..D)
                        .map(|k| {
                            (
                                format!("{}.{}", p.name, ["x", "y", "z"][k]),
                                self.interpolate(&x, &take, |j| l.vp[j][k]),
                            )
                        })
                        .collect(),
                })
            }
            Probe::Front(f) => {
                let axis = f.axis.index();
                let wanted: Vec<bool> = self
                    .props
                    .iter()
                    .map(|pr| f.parts.as_ref().is_none_or(|ps| ps.contains(&pr.part)))
                    .collect();
                let front = (0..l.len())
                    .into_par_iter()
                    .filter(|&i| wanted[l.fluid[i] as usize])
                    .map(|i| l.x[i][axis])
                    .reduce(|| f64::NEG_INFINITY, f64::max);
                Some(vec![(f.name.clone(), front)])
            }
            Probe::WallForce(w) => {
                let part = self.wall_names.iter().position(|n| *n == w.part)? as u16;
                let f = self.wall_force(part);
                Some(
                    (0..D)
                        .map(|k| (format!("{}.{}", w.name, ["x", "y", "z"][k]), f[k]))
                        .collect(),
                )
            }
            // Solid-part probes are answered by their part.
            Probe::NodeDisplacement(_)
            | Probe::NodeVelocity(_)
            | Probe::SweptVolume(_)
            | Probe::ShellEnergy(_)
            | Probe::Rupture(_)
            | Probe::Channel(_)
            | Probe::Lattice(_)
            | Probe::LatticeLine(_)
            | Probe::Dem(_)
            | Probe::Erosion(_) => None,
        }
    }

    fn globals(&self) -> Globals {
        let l = &self.liquid;
        let props = &self.props;
        let chunks: Vec<Globals> = (0..l.len())
            .into_par_iter()
            .fold_chunks(
                CHUNK,
                || Globals::EMPTY,
                |mut g, i| {
                    let m = l.mass[i];
                    let v2: f64 = l.v[i].iter().map(|x| x * x).sum();
                    let gx: f64 = (0..D)
                        .map(|k| props[l.fluid[i] as usize].g[k] * l.x[i][k])
                        .sum();
                    g.kinetic += 0.5 * m * v2;
                    let eos = &props[l.fluid[i] as usize].eos;
                    g.potential += m * (eos.energy(l.rho[i]) - gx);
                    g.mass += m;
                    g.max_pressure = g.max_pressure.max(l.p[i]);
                    g.max_speed = g.max_speed.max(v2.sqrt());
                    g
                },
            )
            .collect();
        chunks.into_iter().fold(Globals::EMPTY, Globals::combine)
    }

    fn liquid_volumes(&self) -> Vec<(String, f64)> {
        let l = &self.liquid;
        let n = self.props.len();
        // Fixed chunks summed in order, as in `globals`: the sums do not depend on the threads.
        let chunks: Vec<Vec<f64>> = (0..l.len())
            .into_par_iter()
            .fold_chunks(
                CHUNK,
                || vec![0.0; n],
                |mut v, i| {
                    v[l.fluid[i] as usize] += l.mass[i] / l.rho[i];
                    v
                },
            )
            .collect();
        let sums = chunks.into_iter().fold(vec![0.0; n], |a, b| {
            a.iter().zip(&b).map(|(x, y)| x + y).collect()
        });
        self.props
            .iter()
            .zip(sums)
            .map(|(p, v)| (p.part.clone(), v))
            .collect()
    }

    fn outflow(&self) -> Option<crate::sim::part::Outflow> {
        self.outflow.as_ref().map(|o| o.total)
    }

    fn write_frame(&self, dir: &Path, frame: usize) -> std::io::Result<Vec<String>> {
        let liquid = format!("liquid_{frame:06}.vtp");
        self.liquid_cloud_write(&dir.join(&liquid), None)?;
        let mut files = vec![liquid];
        // Wall pressure and density are extrapolated from the liquid at every step, so a
        // frame that reused an earlier wall file would show stale values.
        if !self.wall.is_empty() {
            let walls = format!("walls_{frame:06}.vtp");
            self.wall_cloud_write(&dir.join(&walls))?;
            files.push(walls);
        }
        Ok(files)
    }

    fn write_failure(&self, dir: &Path, failure: &Failure) -> std::io::Result<Vec<String>> {
        let offending = "failure_particles.vtp".to_string();
        self.liquid_cloud_write(&dir.join(&offending), Some(&failure.items))?;
        let state = "failure_state.vtp".to_string();
        self.liquid_cloud_write(&dir.join(&state), None)?;
        Ok(vec![offending, state])
    }

    fn mean_neighbours(&self) -> Option<f64> {
        Some(System::mean_neighbours(self))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }

    fn save(&self) -> Vec<u8> {
        let l = &self.liquid;
        let w = &self.wall;
        let s = State {
            dim: D,
            x: flat(&l.x),
            v: flat(&l.v),
            a: flat(&l.a),
            rho: l.rho.clone(),
            drho: l.drho.clone(),
            rhop: l.rhop.clone(),
            mass: l.mass.clone(),
            fluid: l.fluid.clone(),
            id: l.id.clone(),
            wall_x: flat(&w.x),
            wall_v: flat(&w.v),
            wall_part: w.part.clone(),
            wall_id: w.id.clone(),
            outflow: self.outflow.as_ref().map(|o| o.total),
            x_build: flat(&self.lists.x_liquid),
            wall_x_build: flat(&self.lists.x_wall),
        };
        postcard::to_stdvec(&s).expect("serializing plain vectors cannot fail")
    }

    fn load(&mut self, bytes: &[u8]) -> Result<(), String> {
        let s: State =
            postcard::from_bytes(bytes).map_err(|e| format!("unreadable SPH state: {e}"))?;
        let n = s.rho.len();
        // With outflow faces the checkpoint may hold fewer liquid particles than the scene
        // builds (those that left), never more.
        let fits = match &self.outflow {
            Some(_) => n <= self.liquid.len(),
            None => n == self.liquid.len(),
        };
        if s.dim != D || !fits || s.rhop.len() != n || s.wall_id.len() != self.wall.len() {
            return Err(format!(
                "the checkpoint holds {} liquid and {} wall particles in {}-D, the scene builds {} and {} in {}-D",
                n,
                s.wall_id.len(),
                s.dim,
                self.liquid.len(),
                self.wall.len(),
                D
            ));
        }
        let l = &mut self.liquid;
        l.x = unflat(&s.x);
        l.v = unflat(&s.v);
        l.a = unflat(&s.a);
        l.rho = s.rho;
        l.drho = s.drho;
        l.mass = s.mass;
        l.fluid = s.fluid;
        l.id = s.id;
        l.vp.clone_from(&l.v);
        l.rhop = s.rhop;
        l.p = vec![0.0; n];
        l.c = vec![0.0; n];
        if !l.side.is_empty() {
            l.side = vec![0; n];
        }
        match (&mut self.outflow, s.outflow) {
            (Some(o), Some(total)) => o.total = total,
            (None, None) => {}
            _ => {
                return Err(
                    "the checkpoint and the scene differ in run.outflow (one has outflow faces, the other not)"
                        .into(),
                );
            }
        }
        let w = &mut self.wall;
        w.x = unflat(&s.wall_x);
        w.v = unflat(&s.wall_v);
        w.vv.clone_from(&w.v);
        w.part = s.wall_part;
        w.id = s.wall_id;
        w.p = vec![0.0; w.x.len()];
        w.rho = vec![0.0; w.x.len()];
        self.sorted_walls = false;
        let (x_build, wall_x_build) = (unflat(&s.x_build), unflat(&s.wall_x_build));
        if x_build.len() != n || (self.walls_move && wall_x_build.len() != self.wall.len()) {
            return Err(
                "the checkpoint's neighbour-list positions do not match its particles".into(),
            );
        }
        self.rebuild_lists_at(x_build, wall_x_build);
        self.update_pressure();
        self.extrapolate_walls();
        Ok(())
    }
}
