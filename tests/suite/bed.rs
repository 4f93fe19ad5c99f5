//! The 3-D PD bed (`rupture::peri::bed`): lattice families, the RK3 sub-stages, breaking,
//! and surface detection on the bed and on a box and a sphere.

use rupture::peri::bed::{Bed, BedSpec};
use rupture::peri::surface::{self, Dim};
use rupture::peri::{Families, Pmb, Quadrature};

const DS: f64 = 1e-3;
const E: f64 = 1e9;
const RHO: f64 = 5000.0;
const G0: f64 = 1.0;

fn spec(cells: [usize; 3], fixed: usize, periodic: [bool; 2]) -> BedSpec {
    BedSpec {
        cells,
        spacing: DS,
        origin: [0.0; 3],
        horizon_ratio: 3.0,
        fixed_layers: fixed,
        material: Pmb::solid_3d_from_youngs(E, G0, 3.0 * DS, RHO),
        periodic,
        quadrature: Quadrature::Full,
    }
}

fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
        * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    (d / l).clamp(-1.0, 1.0).acos().to_degrees()
}

/// The lattice stencil gives the families a radius search gives: on a non-periodic bed, the
/// same neighbour set per particle as the cell-list build of `Families::build`; on a periodic
/// one every particle (of a full-height column) has the interior count 122 = the lattice
/// points of a ball of radius 3 less the centre, and wrapped bonds have the short vector.
#[test]
fn bed_families_match_a_radius_search() {
    let bed = Bed::new(spec([9, 8, 7], 0, [false; 2])).unwrap();
    let vol = vec![DS.powi(3); bed.len()];
    let fam = Families::build(&bed.x0, &vol, DS, 3.0 * DS, Quadrature::Full);
    assert_eq!(fam.bond_count(), bed.bond_count());
    for i in 0..bed.len() {
        let mut a: Vec<u32> = fam.neighbour[fam.range(i)].to_vec();
        let mut b: Vec<u32> = bed.neighbour[bed.range(i)].to_vec();
        a.sort_unstable();
        b.sort_unstable();
        assert_eq!(a, b, "family of particle {i}");
    }
    assert_eq!(bed.stencil.len(), 122);
    let per = Bed::new(spec([7, 7, 7], 0, [true; 2])).unwrap();
    let mid = 7 * 7 * 3; // a particle of the middle layer at ix = iy = 0
    assert_eq!(per.range(mid).len(), 122);
    for k in per.range(mid) {
        let j = per.neighbour[k] as usize;
        let xi = per.stencil[per.entry[k] as usize].xi;
        let d = per.bond_vector(mid, k);
        assert_eq!(d, xi, "undisplaced bond is its stencil vector");
        // The neighbour's reference position is the stencil vector modulo the period.
        for (q, x) in xi.iter().enumerate().take(2) {
            let raw = per.x0[j][q] - per.x0[mid][q];
            let wrapped = raw - 7.0 * DS * (raw / (7.0 * DS)).round();
            assert!((wrapped - x).abs() < 1e-15);
        }
    }
    assert!(Bed::new(spec([6, 7, 7], 0, [true; 2])).is_err());
}

/// Max |u − u_ref| after a fixed time for a shear oscillation of a periodic bed on 3 fixed
/// layers, RK3 with `steps` steps.
fn shear_run(steps: usize, t_end: f64) -> Vec<[f64; 3]> {
    let mut bed = Bed::new(spec([8, 8, 7], 3, [true; 2])).unwrap();
    bed.spec.material = bed.spec.material.unbreakable();
    let top = 7.0 * DS;
    for i in bed.fixed()..bed.len() {
        let z = bed.x0[i][2];
        let x = bed.x0[i][0];
        let s = (0.5 * std::f64::consts::PI * (z - 3.0 * DS) / (top - 3.0 * DS)).sin();
        bed.v[i] = [
            0.5 * s,
            0.2 * s * (x / (8.0 * DS) * 2.0 * std::f64::consts::PI).cos(),
            0.1 * s,
        ];
    }
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        bed.step(dt);
    }
    assert!(bed.u[..bed.fixed()].iter().all(|u| *u == [0.0; 3]));
    bed.u
}

/// Wray's RK3 on the bed is third order: errors against a run with 16× the steps over ~6
/// periods of the bed's fastest mode. The observed order of successive halvings must be
/// ≥ 2.8 (3 in the asymptotic range; the coarsest step is 0.5 of the stable one).
#[test]
fn bed_rk3_is_third_order() {
    let probe = Bed::new(spec([8, 8, 7], 3, [true; 2])).unwrap();
    let t_end = 20.0 * probe.stable_dt();
    let n0 = 40;
    let reference = shear_run(16 * n0, t_end);
    let err = |u: &[[f64; 3]]| {
        u.iter()
            .zip(&reference)
            .flat_map(|(a, b)| (0..3).map(move |q| (a[q] - b[q]).abs()))
            .fold(0.0, f64::max)
    };
    let e: Vec<f64> = [1, 2, 4]
        .iter()
        .map(|m| err(&shear_run(n0 * m, t_end)))
        .collect();
    let scale = reference
        .iter()
        .flat_map(|u| u.iter().map(|c| c.abs()))
        .fold(0.0, f64::max);
    let orders: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    println!(
        "bed RK3: errors {:?} (of max |u| {scale:.3e}), orders {orders:?}",
        e.iter().map(|x| x / scale).collect::<Vec<_>>()
    );
    assert!(scale > 0.0);
    for o in orders {
        assert!(o >= 2.8, "order {o}");
    }
}

/// Outward normal expected at a box particle: the sum of the outward normals of the faces
/// whose outer layer it lies in, normalised (a face, an edge's bisector, a corner's diagonal).
fn box_normal(idx: [usize; 3], n: [usize; 3]) -> Option<[f64; 3]> {
    let mut e = [0.0; 3];
    for q in 0..3 {
        if idx[q] == 0 {
            e[q] = -1.0;
        } else if idx[q] == n[q] - 1 {
            e[q] = 1.0;
        }
    }
    (e != [0.0; 3]).then_some(e)
}

/// A box of 14 × 13 × 12 particles (a non-periodic bed with no fixed layer): every particle
/// of the outer layer is found, none deeper than 2δ, and the normals of the outer layer's
/// faces, edges and corners are the face normals, the edges' bisectors and the corners'
/// diagonals within 1° (the bound). Along the middle of a face, edge or corner line
/// the family is mirror-symmetric about the expected direction, so the normal is exact up to
/// rounding there (`detect_smoothed`; the flag-weighted average of `detect` is 5.5° off at
/// x edges). Checked on the outer-layer particles beyond 2δ from every face other than
/// their own, where no further face cuts the averaging neighbourhood.
#[test]
fn box_faces_edges_corners_and_normals() {
    let n = [14, 13, 12];
    let bed = Bed::new(spec(n, 0, [false; 2])).unwrap();
    let s = surface::detect_smoothed(&bed, Dim::Three);
    let delta = bed.horizon;
    let mut worst = [0.0f64; 3]; // faces, edges, corners
    let mut found = [0usize; 3];
    let mut deep = 0;
    for i in 0..bed.len() {
        let idx = [i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1])];
        let depth = (0..3).map(|q| idx[q].min(n[q] - 1 - idx[q])).min().unwrap();
        if s.on_surface[i] && depth as f64 * DS > 2.0 * delta {
            deep += 1;
        }
        let Some(expect) = box_normal(idx, n) else {
            continue;
        };
        assert!(s.on_surface[i], "outer-layer particle {idx:?} not found");
        let kind = expect.iter().filter(|c| **c != 0.0).count() - 1;
        // Distance (in cells) to the faces it is not on: far enough that they do not cut its
        // averaging neighbourhood unevenly.
        let clear = (0..3)
            .filter(|&q| expect[q] == 0.0)
            .all(|q| idx[q].min(n[q] - 1 - idx[q]) as f64 * DS >= 2.0 * delta);
        if clear {
            found[kind] += 1;
            worst[kind] = worst[kind].max(angle_deg(s.normal[i], expect));
        }
    }
    println!(
        "box {n:?}: worst normal faces {:.2e}°, edges {:.2e}°, corners {:.2e}° ({found:?} \
         checked), {deep} deeper than 2δ",
        worst[0], worst[1], worst[2]
    );
    assert_eq!(found[2], 8);
    assert!(found[0] > 0 && found[1] > 0);
    assert_eq!(deep, 0);
    for (w, name) in worst.iter().zip(["face", "edge", "corner"]) {
        assert!(*w < 1.0, "{name} normal {w}°");
    }
}

/// A lattice ball (R = 20 Δs about a lattice-cell corner, δ = 3Δs): the particles within Δs
/// of the outermost are all found and their normals (`detect_smoothed`) are radial within 3°
/// (the bound; measured 2.18°, against 3.14° for the flag-weighted average of
/// `detect`).
#[test]
fn sphere_normals_radial_within_3_degrees() {
    let rc = 20usize;
    let n = 2 * rc + 2;
    let mut bed = Bed::new(spec([n; 3], 0, [false; 2])).unwrap();
    let c = n as f64 * DS / 2.0;
    let r = |p: [f64; 3]| ((p[0] - c).powi(2) + (p[1] - c).powi(2) + (p[2] - c).powi(2)).sqrt();
    let inside: Vec<bool> = bed.x0.iter().map(|p| r(*p) <= rc as f64 * DS).collect();
    // Carve the ball out of the block: break every bond with an end outside it.
    for i in 0..bed.len() {
        for k in bed.range(i) {
            if !inside[i] || !inside[bed.neighbour[k] as usize] {
                bed.break_bond(i, k);
            }
        }
    }
    bed.spec.material = bed.spec.material.unbreakable();
    let s = surface::detect_smoothed(&bed, Dim::Three);
    let rmax = (0..bed.len())
        .filter(|&i| inside[i])
        .map(|i| r(bed.x0[i]))
        .fold(0.0, f64::max);
    let (mut worst, mut count) = (0.0f64, 0);
    for i in (0..bed.len()).filter(|&i| inside[i]) {
        let p = bed.x0[i];
        if rmax - r(p) < DS {
            assert!(s.on_surface[i], "rim particle {p:?} not found");
            let radial = [p[0] - c, p[1] - c, p[2] - c];
            worst = worst.max(angle_deg(s.normal[i], radial));
            count += 1;
        }
    }
    println!("sphere R = {rc} Δs: {count} outer particles, worst normal {worst:.2}° off radial");
    assert!(worst < 3.0, "normal {worst}° off radial");
}

/// Bonds break at s0 from both ends at once and never heal; a cut exposes new surface. The
/// upper half of a periodic bed (8 × 8 × 8, 2 fixed layers) is lifted by 10Δs: every bond
/// crossing the plane z = 4Δs is stretched beyond 2 ≫ s0 and breaks, no other does (their
/// stretch is zero), both halves of each pair break in the same pass, and the two faces of
/// the cut are then found with normals ∓z (exact by the lattice's symmetry: 1e-9°). Moving
/// the half back does not heal a bond.
#[test]
fn bed_bonds_break_at_s0_and_expose_new_surface() {
    let mut bed = Bed::new(spec([8, 8, 8], 2, [true; 2])).unwrap();
    let layer = 64;
    for i in 4 * layer..bed.len() {
        bed.u[i][2] = 10.0 * DS;
    }
    let broke = bed.compute_forces();
    let z = |i: usize| i / layer;
    let mut crossing = 0;
    for i in 0..bed.len() {
        for k in bed.range(i) {
            let j = bed.neighbour[k] as usize;
            let crosses = (z(i) < 4) != (z(j) < 4);
            crossing += crosses as usize;
            assert_eq!(bed.is_broken(k), crosses, "bond {i} → {j}");
        }
    }
    assert_eq!(broke, crossing);
    let s = surface::detect_smoothed(&bed, Dim::Three);
    let mut worst = 0.0f64;
    for i in 3 * layer..5 * layer {
        assert!(s.on_surface[i], "particle {i} of the cut not found");
        let expect = if z(i) == 3 {
            [0.0, 0.0, 1.0]
        } else {
            [0.0, 0.0, -1.0]
        };
        worst = worst.max(angle_deg(s.normal[i], expect));
    }
    assert!(worst < 1e-9, "cut normal {worst}°");
    for u in &mut bed.u {
        *u = [0.0; 3];
    }
    bed.compute_forces();
    assert_eq!(bed.broken_count(), crossing);
}

/// The strength of the wall-stress statistics (`rupture::grid::wall_stress`): a bed in simple
/// shear u_x = γ z carries τ = G γ, G = E/(2(1 + ν)), and its most stretched bonds, those at
/// 45° in the x–z plane, stretch by γ/2 (to first order; γ²/8 more, 3e-4 of s₀ here). So no
/// bond breaks at 0.99 τ_c and exactly the 45° bonds, all of them, break at 1.01 τ_c, with
/// τ_c = 2 G s₀ as `shear_strength` gives it from the micromodulus.
#[test]
fn simple_shear_breaks_bonds_at_the_stated_strength() {
    use rupture::grid::wall_stress::shear_strength;
    let s = spec([9, 9, 8], 0, [true; 2]);
    let m = s.material;
    let tc = shear_strength(m.c, 3.0 * DS, m.s0);
    let g = E / 2.5;
    assert!((tc - 2.0 * g * m.s0).abs() < 1e-9 * tc, "{tc} vs 2Gs0");
    for factor in [0.99, 1.01] {
        let mut bed = Bed::new(s.clone()).unwrap();
        let gamma = factor * tc / g;
        for i in 0..bed.len() {
            bed.u[i] = [gamma * bed.x0[i][2], 0.0, 0.0];
        }
        let broke = bed.compute_forces();
        let mut diagonal = 0;
        for i in 0..bed.len() {
            for k in bed.range(i) {
                let [a, b, c] = bed.stencil[bed.entry[k] as usize].cells;
                let at_45 = b == 0 && a == c && a != 0;
                diagonal += usize::from(at_45);
                let expect = factor > 1.0 && at_45;
                assert_eq!(bed.is_broken(k), expect, "bond {i}, offset {a} {b} {c}");
            }
        }
        assert_eq!(broke, if factor > 1.0 { diagonal } else { 0 });
    }
}

/// Deterministic values in (−1, 1) (a hash of the index).
fn noise(n: u64) -> f64 {
    rupture::grid::part::hash_noise(n)
}

/// A flat periodic bed (12 × 12 × 8, 3 fixed layers) deformed by 1e-3 Δs is flagged as the
/// undeformed one: its top and bottom layers, nothing else, under random displacements of
/// amplitude 1e-3 Δs and under a simple shear u_x = 1e-3 z with a compression u_z = −1e-3 z.
/// Each deformation moves some second-layer bonds across the 3-D bins' edges (counted here:
/// binned by their current vectors, the second layer would leave a bin empty, the defect
/// of flags from the deformed bonds), so the test fails unless the flags come from the
/// reference vectors. The top layer's normals, from the deformed positions, stay within
/// 0.5° of +z (a 1e-3 strain tilts them by at most ~0.06°).
#[test]
fn deformed_flat_bed_flags_its_faces_only() {
    let n = [12, 12, 8];
    let layer = n[0] * n[1];
    let top = n[2] - 1;
    type Displacement<'a> = &'a dyn Fn(usize, [f64; 3]) -> [f64; 3];
    let deformations: [(&str, Displacement); 2] = [
        ("random 1e-3 Δs", &|i, _| {
            std::array::from_fn(|q| 1e-3 * DS * noise(3 * i as u64 + q as u64))
        }),
        ("shear and compression 1e-3", &|_, x| {
            [1e-3 * x[2], 0.0, -1e-3 * x[2]]
        }),
    ];
    for (name, displace) in deformations {
        let mut bed = Bed::new(spec(n, 3, [true; 2])).unwrap();
        for i in 0..bed.len() {
            bed.u[i] = displace(i, bed.x0[i]);
        }
        // The defect this guards against: binned by the current bond vectors, second-layer
        // particles leave a bin empty.
        let crossing = (layer * (top - 1)..layer * top)
            .filter(|&i| {
                let filled = bed
                    .range(i)
                    .fold(0u64, |f, k| f | 1 << surface::bin_3d(bed.bond_vector(i, k)));
                filled != u32::MAX as u64
            })
            .count();
        assert!(crossing > 0, "{name}: no bond crossed a bin edge");
        let s = surface::detect_smoothed(&bed, Dim::Three);
        let mut worst = 0.0f64;
        for i in 0..bed.len() {
            let z = i / layer;
            let face = z == 0 || z == top;
            assert_eq!(s.on_surface[i], face, "{name}: particle {i} of layer {z}");
            if z == top {
                worst = worst.max(angle_deg(s.normal[i], [0.0, 0.0, 1.0]));
            }
        }
        println!(
            "{name}: {crossing} second-layer particles with a bin empty by the deformed \
             bonds; flags: the two faces only; top normals within {worst:.2e}°"
        );
        assert!(worst < 0.5, "{name}: top normal {worst}° off +z");
    }
}

/// Breaks every bond of `bed` with both ends in the top `depth` layers and in `band` along
/// the other horizontal axis that crosses the plane between lattice indices `at − 1` and `at`
/// along `axis` (0 or 1): a slot crack down from the top.
fn slot(bed: &Bed, axis: usize, at: i32, band: std::ops::Range<usize>, depth: usize) {
    let n = bed.spec.cells;
    let idx = |i: usize| [i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1])];
    let other = 1 - axis;
    for i in 0..bed.len() {
        let p = idx(i);
        if p[2] + depth < n[2] || !band.contains(&p[other]) {
            continue;
        }
        for k in bed.range(i) {
            let j = bed.neighbour[k] as usize;
            let q = idx(j);
            let a = bed.stencil[bed.entry[k] as usize].cells[axis];
            let here = p[axis] as i32;
            let crosses = (here < at) != (here + a < at);
            if crosses && q[2] + depth >= n[2] && band.contains(&q[other]) {
                bed.break_bond(i, k);
            }
        }
    }
}

/// The local re-detection (`redetect_smoothed`, what the coupling runs after broken bonds)
/// equals a global detection after cracks, flags, normals and raw normals to the bit, on a
/// periodic 16 × 16 × 8 bed (3 fixed) displaced randomly by 1e-3 Δs: a slot crack 3 layers
/// deep and 8 particles wide, then a second slot and an eroded top particle together before
/// one detection. Each crack adds surface particles, and the re-detected region (the cracked
/// particles and their families) is a fraction of the bed. The first crack's ring grows from
/// fewer seeds than an eighth of the bed (marked from the seeds' families) and its second ring
/// from more (each particle looks for a seed in its own family): both ways are checked.
#[test]
fn local_redetection_agrees_with_global_after_cracks() {
    let n = [16, 16, 8];
    let mut bed = Bed::new(spec(n, 3, [true; 2])).unwrap();
    for i in 0..bed.len() {
        bed.u[i] = std::array::from_fn(|q| 1e-3 * DS * noise(7 * i as u64 + q as u64));
    }
    let mut s = surface::detect_smoothed(&bed, Dim::Three);
    assert!(bed.take_cracked().is_empty());
    let flagged = |s: &surface::Surface| s.on_surface.iter().filter(|&&f| f).count();
    let mut before = flagged(&s);
    let top = n[0] * n[1] * (n[2] - 1);
    let cracks: [&dyn Fn(&Bed); 2] = [&|b| slot(b, 0, 8, 4..12, 3), &|b| {
        slot(b, 1, 3, 2..6, 2);
        let p = top + 12 + n[0] * 12;
        for k in b.range(p) {
            b.break_bond(p, k);
        }
    }];
    for (round, crack) in cracks.iter().enumerate() {
        crack(&bed);
        let cracked = bed.take_cracked();
        let near = surface::redetect_smoothed(&bed, Dim::Three, &mut s, &cracked);
        let global = surface::detect_smoothed(&bed, Dim::Three);
        assert_eq!(s.on_surface, global.on_surface, "round {round}: flags");
        assert_eq!(s.normal, global.normal, "round {round}: normals");
        assert_eq!(
            s.raw_normal, global.raw_normal,
            "round {round}: raw normals"
        );
        let after = flagged(&s);
        println!(
            "round {round}: {} particles cracked, {near} re-detected of {}; surface {before} → \
             {after}",
            cracked.len(),
            bed.len()
        );
        assert!(
            after > before,
            "round {round}: the crack exposed no surface"
        );
        assert!(near < bed.len() / 2, "round {round}: {near} re-detected");
        before = after;
    }
}

/// The force pass evaluates each bond once and gives its force to both ends; it must equal
/// the direct sum over every particle's full family, a_i = Σ_k c s_k β_k V/|η_k| η_k/ρ
/// (+ b/ρ), on a bed with periodic x, clipped y and z, 2 fixed layers, some bonds broken
/// beforehand (skipped from both ends) and random displacements of 1e-4 Δs, to 1e-12 of the
/// largest acceleration (the two sums differ only in their order: ~1e-16 per term, ~100
/// terms). Fixed particles keep a = 0, and no bond breaks (a stretch of at most 2e-4, below
/// s₀: checked).
#[test]
fn one_sided_force_pass_equals_the_full_family_sum() {
    let mut bed = Bed::new(spec([9, 8, 8], 2, [true, false])).unwrap();
    let m = bed.spec.material;
    assert!(m.s0 > 2e-4, "s0 = {}", m.s0);
    for i in 0..bed.len() {
        bed.u[i] = std::array::from_fn(|q| 1e-4 * DS * noise(3 * i as u64 + q as u64));
        bed.body_force[i] = [0.0, 0.0, 1e3 * noise(7 * i as u64)];
    }
    for i in (bed.fixed()..bed.len()).step_by(37) {
        let k = bed.range(i).start + 5;
        bed.break_bond(i, k);
    }
    let broken = bed.broken_count();
    assert_eq!(bed.compute_forces(), 0);
    assert_eq!(bed.broken_count(), broken);
    let mut worst = 0.0f64;
    let mut largest = 0.0f64;
    for i in 0..bed.len() {
        let mut f = [0.0; 3];
        if i >= bed.fixed() {
            for k in bed.range(i).filter(|&k| !bed.is_broken(k)) {
                let o = &bed.stencil[bed.entry[k] as usize];
                let d = bed.bond_vector(i, k);
                let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let g = m.c * ((l - o.length) / o.length) * o.weight / l;
                for (fr, dr) in f.iter_mut().zip(d) {
                    *fr += g * dr;
                }
            }
            for (fr, b) in f.iter_mut().zip(bed.body_force[i]) {
                *fr = (*fr + b) / m.density;
            }
        }
        for (a, fr) in bed.a[i].iter().zip(f) {
            worst = worst.max((a - fr).abs());
            largest = largest.max(fr.abs());
        }
    }
    assert!(largest > 0.0);
    assert!(worst <= 1e-12 * largest, "{worst} against {largest}");
}
