//! One RK3 step (three sub-stages, three Poisson solves) of the grid fluid's turbulent channel
//! (`rupture::bench::grid_channel`); criterion's throughput is cell-updates/s (cells per
//! step). A 96 × 64 × 48 grid keeps a sample short; `rupture bench --grid` times the seed's
//! 288 × 144 × 108.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use rupture::bench::grid_channel;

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

criterion_group! {
    name = benches;
    // Headless machines may lack the fonts criterion's plots need.
    config = Criterion::default().without_plots();
    targets = grid_step
}
criterion_main!(benches);
