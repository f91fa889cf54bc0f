//! Elevation maps and rebuilt outlines (§2.2, §3.1, §3.4): zero elevation on the mesh's own
//! boundary, an offset h gives h, key outlines round-trip within the sampling error,
//! frames blend between their segment's keys, and the named errors.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::bumpy_outline;

use morph_core::detail::outline::point_segment_distance;
use morph_core::detail::{frame_blend, sample_xi, Boundary, DetailModel, DetailOptions, Flatten, Outline};
use morph_core::path::linear_path;
use morph_core::{MorphError, Problem};

/// The mesh boundary of configuration x as an outline (one ring per loop, the nodes).
fn boundary_outline(b: &Boundary, x: &[f64]) -> Outline {
    Outline::new(
        b.loops.iter().map(|lp| lp.iter().map(|&e| [x[2 * b.edges[e].0], x[2 * b.edges[e].0 + 1]]).collect()).collect(),
    )
    .unwrap()
}

/// Largest distance from any vertex of `a` to the polyline rings of `b` (segments sorted
/// by midpoint x, scanned outwards from the point until they cannot be nearer).
fn one_sided(a: &[Vec<[f64; 2]>], b: &[Vec<[f64; 2]>]) -> f64 {
    let mut segs: Vec<(f64, [f64; 2], [f64; 2])> = b
        .iter()
        .flat_map(|r| (0..r.len()).map(move |i| (r[i], r[(i + 1) % r.len()])))
        .map(|(u, v)| (0.5 * (u[0] + v[0]), u, v))
        .collect();
    segs.sort_by(|s, t| s.0.total_cmp(&t.0));
    let half = segs.iter().map(|s| 0.5 * (s.1[0] - s.2[0]).abs()).fold(0.0, f64::max);
    a.iter()
        .flatten()
        .map(|&p| {
            let start = segs.partition_point(|s| s.0 < p[0]);
            let mut best = f64::INFINITY;
            for s in segs[start..].iter() {
                if s.0 - p[0] - half > best {
                    break;
                }
                best = best.min(point_segment_distance(p, s.1, s.2));
            }
            for s in segs[..start].iter().rev() {
                if p[0] - s.0 - half > best {
                    break;
                }
                best = best.min(point_segment_distance(p, s.1, s.2));
            }
            best
        })
        .fold(0.0, f64::max)
}

fn opts(resolution: usize) -> DetailOptions {
    DetailOptions { resolution, ..DetailOptions::default() }
}

#[test]
fn boundary_loops_are_closed_and_counter_clockwise() {
    for name in ["bar-arch", "gymnast-abc"] {
        let p = common::load_case(name);
        let b = Boundary::new(&p.mesh, &p.keys[0]);
        assert_eq!(b.edges, p.mesh.boundary_edges());
        assert_eq!(b.loops.len(), 1, "{name}");
        let lp = &b.loops[0];
        assert_eq!(lp.len(), b.len());
        for i in 0..lp.len() {
            assert_eq!(b.edges[lp[i]].1, b.edges[lp[(i + 1) % lp.len()]].0);
        }
        for x in &p.keys {
            let ring = &boundary_outline(&b, x).rings[0];
            assert!(morph_core::detail::outline::ring_area(ring) > 0.0, "{name}: outer loop runs counter-clockwise");
        }
    }
}

#[test]
fn elevation_of_the_mesh_boundary_itself_is_zero() {
    for name in ["bar-arch", "gymnast-abc"] {
        let p = common::load_case(name);
        let b = Boundary::new(&p.mesh, &p.keys[0]);
        let outlines: Vec<Outline> = p.keys.iter().map(|x| boundary_outline(&b, x)).collect();
        let m = DetailModel::for_problem(&p, &outlines, &opts(8)).unwrap();
        for k in 0..p.keys.len() {
            let map = m.elevation_map(k);
            let worst = map.values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert!(worst < 1e-12, "{name} key {k}: {worst}");
            assert!(map.missed.iter().all(|&x| !x), "{name} key {k}");
        }
    }
}

#[test]
fn an_outline_offset_by_h_from_straight_edges_has_elevation_h() {
    let p = common::load_case("bar-arch");
    // Key 0 is the rectangle [0, 7] × [−0.5, 0.5]; the outline [−h, 7 + h] × [−0.5 − h, 0.5 + h].
    for h in [0.05, 0.2, 0.45] {
        let rect = |h: f64| {
            Outline::new(vec![vec![[-h, -0.5 - h], [7.0 + h, -0.5 - h], [7.0 + h, 0.5 + h], [-h, 0.5 + h]]]).unwrap()
        };
        let m = DetailModel::new(&p.mesh, &p.keys[..1], &[rect(h)], &opts(10)).unwrap();
        let map = m.elevation_map(0);
        for v in &map.values {
            assert!((v - h).abs() < 1e-12, "h = {h}: {v}");
        }
        assert!(map.missed.iter().all(|&x| !x));
    }
    // Inset by 0.1: the samples at the corner nodes find no outline along their normal
    // (the inset rectangle ends 0.1 before them): flagged and filled from the neighbours.
    let inset = Outline::new(vec![vec![[0.1, -0.4], [6.9, -0.4], [6.9, 0.4], [0.1, 0.4]]]).unwrap();
    let m = DetailModel::new(&p.mesh, &p.keys[..1], &[inset], &opts(10)).unwrap();
    let map = m.elevation_map(0);
    for v in &map.values {
        assert!((v + 0.1).abs() < 1e-12, "{v}");
    }
    let b0 = m.boundary();
    let mut n_missed = 0;
    for e in 0..b0.len() {
        let g = b0.geometry(m.key(0), e);
        for j in 0..=10 {
            if map.missed[e * 11 + j] {
                n_missed += 1;
                let q = g.point(sample_xi(10, j));
                let near_corner = (q[0] < 0.1 + 1e-12 || q[0] > 6.9 - 1e-12) && q[1].abs() > 0.4 - 1e-12;
                assert!(near_corner, "missed at {q:?}");
            }
        }
    }
    assert!(n_missed >= 4, "the corner samples miss");

    // The arched key: offset every edge's line by h (miter joins). Every sample sees h,
    // except the end samples at concave corners, whose normal runs past the shortened
    // offset segment.
    let x = &p.keys[1];
    let b = Boundary::new(&p.mesh, x);
    let lp = &b.loops[0];
    let h = 0.05;
    let ring: Vec<[f64; 2]> = (0..lp.len())
        .map(|i| {
            let (ga, gb) = (b.geometry(x, lp[(i + lp.len() - 1) % lp.len()]), b.geometry(x, lp[i]));
            // Intersection of the two offset lines, through a + h·n along d.
            let pa = [ga.a[0] + h * ga.normal[0], ga.a[1] + h * ga.normal[1]];
            let pb = [gb.a[0] + h * gb.normal[0], gb.a[1] + h * gb.normal[1]];
            let den = ga.d[0] * gb.d[1] - ga.d[1] * gb.d[0];
            if den.abs() < 1e-12 * ga.len * gb.len {
                return pb;
            }
            let w = [pb[0] - pa[0], pb[1] - pa[1]];
            let s = (w[0] * gb.d[1] - w[1] * gb.d[0]) / den;
            [pa[0] + s * ga.d[0], pa[1] + s * ga.d[1]]
        })
        .collect();
    let m = DetailModel::new(&p.mesh, &p.keys[1..], &[Outline::new(vec![ring]).unwrap()], &opts(10)).unwrap();
    let map = m.elevation_map(0);
    let per = 11;
    let mut checked = 0;
    for (i, &e) in lp.iter().enumerate() {
        let prev = lp[(i + lp.len() - 1) % lp.len()];
        let next = b.next[e];
        let turn = |u: usize, v: usize| {
            let (gu, gv) = (b.geometry(x, u), b.geometry(x, v));
            gu.d[0] * gv.d[1] - gu.d[1] * gv.d[0]
        };
        for j in 0..per {
            let concave_end = (j == 0 && turn(prev, e) < -1e-12) || (j == per - 1 && turn(e, next) < -1e-12);
            if !concave_end {
                let v = map.values[e * per + j];
                assert!((v - h).abs() < 1e-12, "edge {e} sample {j}: {v}");
                checked += 1;
            }
        }
    }
    assert!(checked > per * lp.len() * 3 / 4);
}

#[test]
fn a_stadium_from_svg_has_the_semicircle_as_elevation_on_the_end_edges() {
    let p = common::load_case("bar-arch");
    let d = "M0,-0.5 H7 A0.5 0.5 0 0 1 7 0.5 H0 A0.5,0.5 0 0 1 0,-0.5 Z";
    let o = Outline::from_svg(d, Flatten::Tolerance(1e-6)).unwrap();
    let m = DetailModel::new(&p.mesh, &p.keys[..1], &[o], &opts(8)).unwrap();
    let b = m.boundary();
    let map = m.elevation_map(0);
    let x = m.key(0);
    for e in 0..b.len() {
        let g = b.geometry(x, e);
        for j in 0..=8 {
            let q = g.point(sample_xi(8, j));
            let want = if g.normal[1].abs() > 0.5 { 0.0 } else { (0.25 - q[1] * q[1]).sqrt() };
            // Flattened to 1e-6 normal to the circle; along a ray meeting the circle at a
            // slant (cosine want / 0.5) the error grows by 1 / cosine.
            let tol = 1e-6 * 0.5 / want.max(0.05) + 1e-12;
            let got = map.values[e * 9 + j];
            assert!((got - want).abs() < tol, "edge {e} sample {j}: {got} vs {want}");
        }
    }
}

#[test]
fn key_outlines_round_trip_within_the_sampling_error() {
    for name in ["bar-arch", "gymnast-abc"] {
        let p = common::load_case(name);
        let b = Boundary::new(&p.mesh, &p.keys[0]);
        let outlines: Vec<Outline> = p.keys.iter().map(|x| bumpy_outline(&p.mesh, &b, x, 400)).collect();
        let mut prev_err = vec![f64::INFINITY; p.keys.len()];
        for n in [16, 32, 64] {
            let m = DetailModel::for_problem(&p, &outlines, &opts(n)).unwrap();
            for (k, x) in p.keys.iter().enumerate() {
                let rebuilt = m.outline(x, &m.elevation_map(k).values).unwrap();
                // Every rebuilt point is a ray hit: on the input outline.
                let on = one_sided(&rebuilt, &outlines[k].rings);
                assert!(on < 1e-9, "{name} key {k} n {n}: rebuilt point {on} off the outline");
                // The input lies within the chord error of the rebuilt polyline: relative
                // to the sample spacing (longest edge / n), and shrinking with n.
                let spacing = (0..b.len()).map(|e| b.geometry(x, e).len).fold(0.0, f64::max) / n as f64;
                let err = one_sided(&outlines[k].rings, &rebuilt);
                let missed = m.elevation_map(k).missed.iter().filter(|&&v| v).count();
                // Measured: 0.45, 0.25, 0.17 of the spacing at n = 16, 32, 64.
                assert!(err < 0.5 * spacing, "{name} key {k} n {n}: {err} vs spacing {spacing}, {missed} missed");
                assert!(err < 0.45 * prev_err[k], "{name} key {k} n {n}: {err} after {}", prev_err[k]);
                prev_err[k] = err;
            }
        }
    }
}

#[test]
fn frames_blend_the_elevations_of_their_key_segment() {
    let p = common::load_case("gymnast-abc");
    let b = Boundary::new(&p.mesh, &p.keys[0]);
    let outlines: Vec<Outline> = p.keys.iter().map(|x| bumpy_outline(&p.mesh, &b, x, 100)).collect();
    let m = DetailModel::for_problem(&p, &outlines, &opts(12)).unwrap();
    let path = linear_path(&p.keys, 4, 2);
    assert_eq!(path.n_frames, 9);
    assert_eq!(frame_blend(3, 9, 0).unwrap(), (0, 0.0));
    assert_eq!(frame_blend(3, 9, 2).unwrap(), (0, 0.5));
    assert_eq!(frame_blend(3, 9, 4).unwrap(), (1, 0.0));
    assert_eq!(frame_blend(3, 9, 7).unwrap(), (1, 0.75));
    assert_eq!(frame_blend(3, 9, 8).unwrap(), (1, 1.0));
    for k in 0..3 {
        let at_key = m.frame_outline(&path, 4 * k).unwrap();
        assert_eq!(at_key, m.outline(&p.keys[k], &m.elevation_map(k).values).unwrap(), "key {k}");
    }
    // Frame 6 = halfway from key 1 to key 2: its own edges, the mean elevation, and the
    // point count of every ring is the same on every frame.
    let f6 = m.frame_outline(&path, 6).unwrap();
    let e1 = &m.elevation_map(1).values;
    let e2 = &m.elevation_map(2).values;
    let mean: Vec<f64> = e1.iter().zip(e2).map(|(a, c)| 0.5 * (a + c)).collect();
    assert_eq!(m.frame_elevations(9, 6).unwrap(), mean);
    let x6 = path.frame(6);
    let per = 13;
    let mut i = 0;
    for &e in &b.loops[0] {
        let g = b.geometry(x6, e);
        for j in 0..per {
            let q = g.point(sample_xi(12, j));
            let v = mean[e * per + j];
            let want = [q[0] + v * g.normal[0], q[1] + v * g.normal[1]];
            assert!((f6[0][i][0] - want[0]).abs() < 1e-12 && (f6[0][i][1] - want[1]).abs() < 1e-12);
            i += 1;
        }
    }
    assert_eq!(f6[0].len(), b.len() * per);
}

#[test]
fn named_errors_for_mismatched_counts_uncovered_outlines_and_bad_options() {
    let p: Problem = common::load_case("bar-arch");
    let b = Boundary::new(&p.mesh, &p.keys[0]);
    let good: Vec<Outline> = p.keys.iter().map(|x| boundary_outline(&b, x)).collect();
    // Mismatched key counts.
    let e = DetailModel::for_problem(&p, &good[..1], &opts(8)).err().unwrap();
    assert_eq!(e, MorphError::KeyCountMismatch { what: "outlines".into(), expected: 2, found: 1 });
    assert_eq!(e.code(), "key-count-mismatch");
    assert_eq!(frame_blend(3, 10, 0).unwrap_err().code(), "key-count-mismatch");
    assert_eq!(frame_blend(2, 1, 0).unwrap_err().code(), "key-count-mismatch");
    assert_eq!(frame_blend(1, 5, 0).unwrap_err().code(), "too-few-keys");
    let m = DetailModel::for_problem(&p, &good, &opts(8)).unwrap();
    let one_frame = morph_core::Path { n_nodes: p.mesh.n_nodes, n_frames: 1, coords: p.keys[0].clone() };
    assert_eq!(m.frame_outline(&one_frame, 0).unwrap_err().code(), "key-count-mismatch");
    let short = vec![p.keys[0].clone(), p.keys[1][..10].to_vec()];
    assert_eq!(DetailModel::new(&p.mesh, &short, &good, &opts(8)).err().unwrap().code(), "node-count-mismatch");
    assert_eq!(m.outline(&p.keys[0], &[0.0; 3]).unwrap_err().code(), "length-mismatch");

    // Outlines the mesh does not enclose.
    let circle = |c: [f64; 2], r: f64| {
        Outline::new(vec![(0..200)
            .map(|i| i as f64 * std::f64::consts::TAU / 200.0)
            .map(|a| [c[0] + r * a.cos(), c[1] + r * a.sin()])
            .collect()])
        .unwrap()
    };
    let cases = [
        (circle([3.5, 0.0], 6.0), "beyond every boundary strip"), // much bigger than the bar
        (circle([3.5, 0.0], 0.2), "beyond every boundary strip"), // deep inside it
        (circle([3.5, 10.0], 1.0), "beyond every boundary strip"), // somewhere else
        (circle([3.5, 0.5], 0.1), "found no outline within reach"), // near one edge only
    ];
    for (o, msg) in cases {
        let e = DetailModel::new(&p.mesh, &p.keys[..1], &[o], &opts(8)).err().unwrap();
        assert_eq!(e.code(), "outline-not-covered", "{e}");
        assert_eq!(e.key(), Some(0));
        assert!(e.to_string().contains(msg), "{e}");
    }
    // The second key's outline is the bad one: the error says so.
    let e = DetailModel::for_problem(&p, &[good[0].clone(), circle([0.0, 0.0], 20.0)], &opts(8)).err().unwrap();
    assert_eq!((e.code(), e.key()), ("outline-not-covered", Some(1)));
    // A degenerate outline built without validation is caught, with its key.
    let raw = Outline { rings: vec![vec![[0.0, 0.0], [1.0, 1.0]]] };
    let e = DetailModel::for_problem(&p, &[good[0].clone(), raw], &opts(8)).err().unwrap();
    assert_eq!((e.code(), e.key()), ("degenerate-outline", Some(1)));
    let e = DetailModel::for_problem(&p, &[good[0].clone(), Outline { rings: vec![] }], &opts(8)).err().unwrap();
    assert_eq!((e.code(), e.key()), ("empty-outline", Some(1)));
    // Options.
    for bad in [
        DetailOptions { resolution: 0, ..DetailOptions::default() },
        DetailOptions { reach_out: 0.0, ..DetailOptions::default() },
        DetailOptions { reach_in: f64::NAN, ..DetailOptions::default() },
        DetailOptions { max_miss_fraction: 1.5, ..DetailOptions::default() },
    ] {
        assert_eq!(DetailModel::for_problem(&p, &good, &bad).err().unwrap().code(), "bad-option");
    }
    // Mesh checks come from the problem validation.
    let mut cw = p.mesh.clone();
    cw.quads[0].reverse();
    assert_eq!(DetailModel::new(&cw, &p.keys, &good, &opts(8)).err().unwrap().code(), "clockwise-quad");
}

#[test]
fn smoothing_is_optional_and_keeps_constant_elevations() {
    let p = common::load_case("bar-arch");
    let h = 0.1;
    let rect =
        Outline::new(vec![vec![[-h, -0.5 - h], [7.0 + h, -0.5 - h], [7.0 + h, 0.5 + h], [-h, 0.5 + h]]]).unwrap();
    let o = DetailOptions { smoothing: 5, ..opts(8) };
    let m = DetailModel::new(&p.mesh, &p.keys[..1], &[rect], &o).unwrap();
    assert!(m.elevation_map(0).values.iter().all(|v| (v - h).abs() < 1e-12));
    let b = Boundary::new(&p.mesh, &p.keys[0]);
    let bumpy = bumpy_outline(&p.mesh, &b, &p.keys[0], 50);
    let raw = DetailModel::new(&p.mesh, &p.keys[..1], std::slice::from_ref(&bumpy), &opts(8)).unwrap();
    let smooth = DetailModel::new(&p.mesh, &p.keys[..1], &[bumpy], &o).unwrap();
    let tv = |v: &[f64]| v.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>();
    assert!(tv(&smooth.elevation_map(0).values) < tv(&raw.elevation_map(0).values));
}

/// The performance case: thousands of outline vertices on a few dozen quads.
#[test]
fn ten_thousand_vertex_outline_on_the_bar_is_fast() {
    let p = common::load_case("bar-arch");
    let b = Boundary::new(&p.mesh, &p.keys[0]);
    let outlines: Vec<Outline> = p.keys.iter().map(|x| bumpy_outline(&p.mesh, &b, x, 10_000 / b.len() + 1)).collect();
    assert!(outlines[0].n_points() >= 10_000);
    let t = std::time::Instant::now();
    let m = DetailModel::for_problem(&p, &outlines, &opts(64)).unwrap();
    let build = t.elapsed();
    let t = std::time::Instant::now();
    let o = m.outline(&p.keys[1], &m.elevation_map(1).values).unwrap();
    let rebuild = t.elapsed();
    assert_eq!(o[0].len(), b.len() * 65);
    eprintln!(
        "bar, {} outline vertices per key, {} samples per key: maps for 2 keys in {:.2} ms, one rebuild in {:.1} µs",
        outlines[0].n_points(),
        b.len() * 65,
        build.as_secs_f64() * 1e3,
        rebuild.as_secs_f64() * 1e6
    );
    assert!(build.as_secs_f64() < 2.0, "{build:?}");
}

/// Long diagonal segments next to thousands of short ones (the spatial index registers
/// segments piecewise): a rotated, offset rectangle whose top side is split 5000 times.
#[test]
fn long_and_short_segments_mixed_on_a_rotated_key() {
    let p = common::load_case("bar-arch");
    let (s, c) = 0.7f64.sin_cos();
    let motion = |q: [f64; 2]| [c * q[0] - s * q[1], s * q[0] + c * q[1]];
    let x: Vec<f64> = p.keys[0].chunks_exact(2).flat_map(|q| motion([q[0], q[1]])).collect();
    let h = 0.15;
    let mut ring = vec![[-h, -0.5 - h], [7.0 + h, -0.5 - h]];
    ring.extend((0..=5000).map(|i| [7.0 + h - (7.0 + 2.0 * h) * i as f64 / 5000.0, 0.5 + h]));
    let o = Outline::new(vec![ring.into_iter().map(motion).collect()]).unwrap();
    let m = DetailModel::new(&p.mesh, &[x], &[o], &opts(16)).unwrap();
    for v in &m.elevation_map(0).values {
        assert!((v - h).abs() < 1e-9, "{v}");
    }
}
