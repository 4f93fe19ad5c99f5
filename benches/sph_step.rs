//! One SPH step of the 3-D dam break (`rupture::bench::dam_break_3d`), reported per liquid
//! particle: criterion's throughput is particle-steps/s.
//!
//! A step costs 0.1–1 s here, so samples are single steps (flat sampling) and few: the whole
//! bench takes a few minutes on two cores. `cargo bench --bench sph_step -- 100k` runs one size.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use rupture::sim::Simulation;

/// Liquid particles of `dam_break_3d(particles)`: a column of n × n × 2n, n = ∛(particles/2)
/// rounded (checked against the built scene).
fn liquid_count(particles: usize) -> u64 {
    let n = (particles as f64 / 2.0).cbrt().round().max(4.0) as u64;
    2 * n * n * n
}

fn sph_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("sph_step_dam_break_3d");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    for (label, n) in [("100k", 100_000), ("1M", 1_000_000)] {
        let liquid = liquid_count(n);
        group.throughput(Throughput::Elements(liquid));
        // Built on first use, so a filtered-out size costs nothing, and outside `iter`, so the
        // set-up (lattice, hydrostatic initialisation, first sort) is not timed.
        let mut sim: Option<Simulation> = None;
        group.bench_function(label, |b| {
            let sim = sim.get_or_insert_with(|| {
                let s = rupture::bench::dam_break_3d(n).expect("benchmark scene");
                assert_eq!(s.item_count() as u64, liquid, "liquid particle count");
                s
            });
            b.iter(|| {
                let dt = sim.dt();
                sim.step_once(dt).expect("step");
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // The figures are the report; criterion's plots also need system fonts, which headless
    // machines may lack (its plotting backend then panics after the measurement).
    config = Criterion::default().without_plots();
    targets = sph_step
}
criterion_main!(benches);
