//! The contact screening's side labels (`rupture::contact::sides_in`) of the liquid in the
//! elastic-walls channel at full size: the four walls of a 50 mm square tube, 200 mm long, in
//! 1.67 mm quads (30 × 30 × 120, 28 800 facets), and a 100 mm length of liquid particles on
//! the 1.25 mm lattice inside (128 000), screened within the kernel radius (h = 1.3 dx) and
//! labelled only over the surface (half a spacing), as the channel's walls label them.
//! Criterion's throughput is particle labels/s. The facet grid is kept across iterations, as
//! across a run's steps (the walls barely move), so what is timed is the query.

use std::time::Duration;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use rupture::contact::{FacetIndex, Facets, sides_in};

/// The channel's walls (nodes, triangles two per quad) and the liquid lattice inside.
struct Channel {
    nodes: Vec<[f64; 3]>,
    tris: Vec<[u32; 3]>,
    points: Vec<[f64; 3]>,
}

fn channel() -> Channel {
    let (side, length, cells, along) = (0.05, 0.2, 30, 120);
    let el = side / cells as f64;
    let mut nodes = Vec::new();
    let mut tris = Vec::new();
    for face in 0..4 {
        let base = nodes.len() as u32;
        for k in 0..=along {
            for i in 0..=cells {
                let (s, z) = (i as f64 * el, k as f64 * length / along as f64);
                nodes.push(match face {
                    0 => [s, 0.0, z],
                    1 => [side, s, z],
                    2 => [side - s, side, z],
                    _ => [0.0, side - s, z],
                });
            }
        }
        let id = |i: usize, k: usize| base + (k * (cells + 1) + i) as u32;
        for k in 0..along {
            for i in 0..cells {
                let q = [id(i, k), id(i + 1, k), id(i + 1, k + 1), id(i, k + 1)];
                tris.push([q[0], q[1], q[2]]);
                tris.push([q[0], q[2], q[3]]);
            }
        }
    }
    let dx = 1.25e-3;
    let n = (side / dx).round() as usize;
    let points = (0..80)
        .flat_map(|k| {
            (0..n).flat_map(move |j| {
                (0..n).map(move |i| {
                    let at = |c: usize| (c as f64 + 0.5) * dx;
                    [at(i), at(j), 0.05 + at(k)]
                })
            })
        })
        .collect();
    Channel {
        nodes,
        tris,
        points,
    }
}

fn screening(c: &mut Criterion) {
    let mut group = c.benchmark_group("contact_screening_channel_walls");
    group
        .sample_size(20)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let Channel {
        nodes,
        tris,
        points,
    } = channel();
    let active = vec![true; tris.len()];
    let facets = Facets {
        tris: &tris,
        active: &active,
        half_thickness: 2.5e-3,
    };
    let dx = 1.25e-3;
    let (band, over) = (2.6 * dx, 0.5 * dx);
    let mut index = FacetIndex::new(FacetIndex::SKIN);
    let mut side = vec![0i8; points.len()];
    group.throughput(Throughput::Elements(points.len() as u64));
    group.bench_function("128k", |b| {
        b.iter(|| {
            side.fill(0);
            sides_in(
                &mut index,
                &points,
                &nodes,
                &facets,
                band,
                Some(over),
                &mut side,
            );
        })
    });
    // The labels: every particle within the band of a wall and over it (three layers by each
    // of the four walls, 35 520).
    assert_eq!(side.iter().filter(|&&s| s != 0).count(), 35_520);
    group.finish();
}

criterion_group! {
    name = benches;
    // Headless machines may lack the fonts criterion's plots need.
    config = Criterion::default().without_plots();
    targets = screening
}
criterion_main!(benches);
