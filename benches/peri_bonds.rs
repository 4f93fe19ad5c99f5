//! One bond-based PD step on a 2-D glass plate (`rupture::peri::bench_plate`), ~100k particles,
//! δ = 3 dx (28 bonds per interior particle); criterion's throughput is bond-updates/s, each
//! bond counted from both ends as the force pass evaluates it. And one force pass of the
//! erosion case's 3-D bed at the study's size (288 × 144 × 14 particles, δ = 3Δs, 65 M bonds
//! counted from both ends, each evaluated once), bond-updates/s the same way.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use rupture::grid::bed_bench;
use rupture::peri::{bench_plate, bench_step};

fn peri_bonds(c: &mut Criterion) {
    let mut group = c.benchmark_group("peri_step_plate_2d");
    group
        .sample_size(20)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let (mut body, dt) = bench_plate(100_000);
    group.throughput(Throughput::Elements(body.families.bond_count() as u64));
    bench_step(&mut body, dt); // the initial force pass is not part of a step
    group.bench_function("100k", |b| b.iter(|| bench_step(&mut body, dt)));
    group.finish();
}

fn bed_force_pass(c: &mut Criterion) {
    let mut group = c.benchmark_group("peri_bed_force_pass_3d");
    group
        .sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    let mut bed = bed_bench::bed([288, 144, 108], 14).expect("the study's bed");
    group.throughput(Throughput::Elements(bed.bond_count() as u64));
    group.bench_function("288x144x14", |b| b.iter(|| bed.compute_forces()));
    group.finish();
}

criterion_group! {
    name = benches;
    // Headless machines may lack the fonts criterion's plots need.
    config = Criterion::default().without_plots();
    targets = peri_bonds, bed_force_pass
}
criterion_main!(benches);
