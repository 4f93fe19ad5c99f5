//! One D2Q9 stream–collide step on a periodic 2048 × 1024 lattice (TRT and BGK, f64);
//! criterion's throughput is lattice-node updates/s.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use rupture::bench::lbm_periodic;

fn lbm_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("lbm_step_periodic_2048x1024");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    group.throughput(Throughput::Elements(2048 * 1024));
    for (name, bgk) in [("trt", false), ("bgk", true)] {
        let mut lat = lbm_periodic(2048, 1024, bgk);
        group.bench_function(name, |b| b.iter(|| lat.step()));
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // Headless machines may lack the fonts criterion's plots need.
    config = Criterion::default().without_plots();
    targets = lbm_step
}
criterion_main!(benches);
