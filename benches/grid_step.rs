//! One RK3 step (three sub-stages, three Poisson solves) of the grid fluid's turbulent channel
//! (`rupture::bench::grid_channel`); criterion's throughput is cell-updates/s (cells per
//! step). A 96 × 64 × 48 grid keeps a sample short; `rupture bench --grid` times the seed's
//! 288 × 144 × 108. `ibm_forcing_erosion_bed` times one sub-stage's immersed-boundary forcing
//! of the erosion channel at the seed's size (288 × 144 × 108 cells over the 288 × 144 × 14
//! bed: 41 472 markers retracted 0.3Δx, 3 passes, 1.58 M held points, the load by the forcing's
//! per-particle sums); its throughput is marker-passes/s.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use rupture::bench::grid_channel;
use rupture::grid::bed_bench;
use rupture::grid::bed_coupling::BedCoupling;

fn grid_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("grid_rk3_step_channel");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    let cells = [96, 64, 48];
    let mut f = grid_channel(cells);
    let dt = f.stable_dt();
    group.throughput(Throughput::Elements(
        (cells[0] * cells[1] * cells[2]) as u64,
    ));
    group.bench_function("96x64x48", |b| b.iter(|| f.step(dt)));
    group.finish();
}

fn ibm_forcing(c: &mut Criterion) {
    let mut group = c.benchmark_group("ibm_forcing_erosion_bed");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let (cells, layers) = ([288, 144, 108], 14);
    let mut bed = bed_bench::bed(cells, layers).expect("the study's bed");
    let mut f = bed_bench::fluid(cells, layers);
    let mut ibm = BedCoupling::new(&f, &bed, 3, 1.0).expect("an immersed boundary");
    ibm.retraction = 0.3 * f.mesh.dx;
    let dt = f.stable_dt();
    // The first sub-stage's forcing on the fluid's predicted velocity, again and again: the
    // same stencils and passes each time.
    f.predict_stage(0, dt);
    let passes = ibm.markers.len() * ibm.ibm.iterations;
    group.throughput(Throughput::Elements(passes as u64));
    group.bench_function("288x144x108", |b| {
        b.iter(|| ibm.force_stage(&mut f, &mut bed, 0, dt))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // Headless machines may lack the fonts criterion's plots need.
    config = Criterion::default().without_plots();
    targets = grid_step, ibm_forcing
}
criterion_main!(benches);
