//! Point-to-point correspondence: the inverse bilinear map on random convex and mildly
//! non-convex quads, and point → anchor → point on detailed key shapes, to 1e-9.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::bumpy_outline;

use morph_core::detail::outline::point_segment_distance;
use morph_core::detail::{invert_bilinear, sample_xi, Anchor, Boundary, DetailModel, DetailOptions, Outline};
use morph_core::element::{area, interpolate, jacobian_det};
use morph_core::problem::{classify_quad, QuadShape};
use proptest::prelude::*;

/// Corners (counter-clockwise) → the eight coordinates.
fn flat(p: [[f64; 2]; 4]) -> [f64; 8] {
    [p[0][0], p[0][1], p[1][0], p[1][1], p[2][0], p[2][1], p[3][0], p[3][1]]
}

/// Rotate by `angle`, scale by `scale`, shift by `shift`.
fn place_quad(p: [[f64; 2]; 4], angle: f64, scale: f64, shift: [f64; 2]) -> [[f64; 2]; 4] {
    let (s, c) = angle.sin_cos();
    p.map(|q| [shift[0] + scale * (c * q[0] - s * q[1]), shift[1] + scale * (s * q[0] + c * q[1])])
}

fn convex(p: &[[f64; 2]; 4]) -> bool {
    (0..4).all(|i| {
        let (a, b, c) = (p[i], p[(i + 1) % 4], p[(i + 2) % 4]);
        (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) > 0.0
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Convex quads: (ξ, η) → point → (ξ', η') recovers both to 1e-9.
    #[test]
    fn inverse_bilinear_round_trips_on_convex_quads(
        jitter in prop::array::uniform8(-0.45f64..0.45),
        angle in -3.2f64..3.2,
        scale in 0.01f64..100.0,
        shift in prop::array::uniform2(-1000.0f64..1000.0),
        xi in -1.0f64..=1.0,
        eta in -1.0f64..=1.0,
    ) {
        let sq = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        let mut p = sq;
        for a in 0..4 {
            p[a][0] += jitter[2 * a];
            p[a][1] += jitter[2 * a + 1];
        }
        let p = place_quad(p, angle, scale, shift);
        prop_assume!(convex(&p));
        prop_assume!(classify_quad(&p, 1e-12 * scale * scale) == QuadShape::Valid);
        let x = flat(p);
        let q = interpolate(&x, xi, eta);
        let r = invert_bilinear(&x, q).expect("a root");
        let back = interpolate(&x, r[0], r[1]);
        prop_assert!((back[0] - q[0]).abs() < 1e-9 && (back[1] - q[1]).abs() < 1e-9, "{q:?} → {r:?} → {back:?}");
        prop_assert!((r[0] - xi).abs() < 1e-9 && (r[1] - eta).abs() < 1e-9, "({xi}, {eta}) → {r:?}");
    }

    /// Mildly non-convex quads (a reflex corner, det J > 0 at the Gauss points, as the
    /// problem checks accept): the point round-trips to 1e-9, and where det J > 0 (the
    /// map is locally one-to-one) so does (ξ, η).
    #[test]
    fn inverse_bilinear_round_trips_on_mildly_non_convex_quads(
        push in 1.02f64..1.28,
        side in -0.3f64..0.3,
        corner in 0usize..4,
        angle in -3.2f64..3.2,
        scale in 0.01f64..100.0,
        shift in prop::array::uniform2(-1000.0f64..1000.0),
        xi in -1.0f64..=1.0,
        eta in -1.0f64..=1.0,
    ) {
        let mut p = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        // Push one corner in past the diagonal of its neighbours: a reflex corner.
        let c = p[corner];
        p[corner] = [c[0] * (1.0 - push) + side * c[1], c[1] * (1.0 - push) - side * c[0]];
        let p = place_quad(p, angle, scale, shift);
        prop_assume!(!convex(&p));
        prop_assume!(classify_quad(&p, 1e-12 * scale * scale) == QuadShape::Valid);
        let x = flat(p);
        let q = interpolate(&x, xi, eta);
        let r = invert_bilinear(&x, q).expect("a root");
        let back = interpolate(&x, r[0], r[1]);
        prop_assert!((back[0] - q[0]).abs() < 1e-9 && (back[1] - q[1]).abs() < 1e-9, "{q:?} → {r:?} → {back:?}");
        prop_assert!(r[0].abs() <= 1.0 + 1e-9 && r[1].abs() <= 1.0 + 1e-9);
        // A fold (det J = 0 along a line) leaves at most one preimage with det J > 0:
        // the one returned, so away from the fold (ξ, η) comes back too.
        if jacobian_det(&x, xi, eta) > 0.05 * area(&x) / 4.0 {
            prop_assert!((r[0] - xi).abs() < 1e-8 && (r[1] - eta).abs() < 1e-8, "({xi}, {eta}) → {r:?}");
        }
    }
}

#[test]
fn inverse_bilinear_finds_points_outside_and_rejects_degenerate_quads() {
    let x = flat([[0.0, 0.0], [2.0, 0.0], [2.5, 1.5], [0.0, 1.0]]);
    // A point beyond the quad: a root outside [−1, 1]², still exact.
    let q = interpolate(&x, 1.6, -1.3);
    let r = invert_bilinear(&x, q).unwrap();
    assert!((r[0] - 1.6).abs() < 1e-9 && (r[1] + 1.3).abs() < 1e-9, "{r:?}");
    assert_eq!(invert_bilinear(&[0.0; 8], [0.0, 0.0]), None);
    assert_eq!(invert_bilinear(&x, [f64::NAN, 0.0]), None);
}

/// Even–odd point-in-outline test.
fn in_outline(o: &Outline, p: [f64; 2]) -> bool {
    let mut odd = false;
    for (a, b) in o.segments() {
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            odd = !odd;
        }
    }
    odd
}

/// A small deterministic generator (no seeds to manage).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn shape_points_round_trip_through_anchors_on_every_key() {
    for name in ["bar-arch", "gymnast-abc"] {
        let p = common::load_case(name);
        let b = Boundary::new(&p.mesh, &p.keys[0]);
        let outlines: Vec<Outline> = p.keys.iter().map(|x| bumpy_outline(&p.mesh, &b, x, 200)).collect();
        let m =
            DetailModel::for_problem(&p, &outlines, &DetailOptions { resolution: 32, ..Default::default() }).unwrap();
        let mut rng = Lcg(7);
        for (k, x) in p.keys.iter().enumerate() {
            let values = &m.elevation_map(k).values;
            let bb = outlines[k].bbox();
            let (mut located, mut inside, mut inside_located) = (0, 0, 0);
            let mut kinds = [0usize; 3];
            for _ in 0..20_000 {
                let q = [bb[0] + (bb[2] - bb[0]) * rng.next(), bb[1] + (bb[3] - bb[1]) * rng.next()];
                let a = m.locate(k, q).unwrap();
                let is_in = in_outline(&outlines[k], q);
                inside += is_in as usize;
                if let Some(a) = a {
                    located += 1;
                    inside_located += is_in as usize;
                    let back = m.place(&a, x, values).unwrap();
                    assert!(
                        (back[0] - q[0]).abs() < 1e-9 && (back[1] - q[1]).abs() < 1e-9,
                        "{name} key {k}: {q:?} → {a:?} → {back:?}"
                    );
                    match a {
                        Anchor::Inside { xi, eta, .. } => {
                            kinds[0] += 1;
                            assert!(xi.abs() <= 1.0 && eta.abs() <= 1.0);
                        }
                        Anchor::Strip { xi, fraction, .. } => {
                            kinds[1] += 1;
                            assert!(xi.abs() <= 1.0 && (0.0..=1.0).contains(&fraction));
                            // Outside the mesh, the strip holds only points of the shape (up to
                            // the sampling error near the outline).
                            assert!(is_in || outlines[k].distance_to(q) < 0.02, "{name} key {k}: {q:?}");
                        }
                        Anchor::Corner { theta, fraction, .. } => {
                            kinds[2] += 1;
                            assert!((0.0..=1.0).contains(&theta) && (0.0..=1.0).contains(&fraction));
                        }
                    }
                }
            }
            // Almost every point of the shape is located; the rest lie within the sampling
            // error of the outline.
            assert!(inside_located as f64 >= 0.99 * inside as f64, "{name} key {k}: {inside_located} of {inside}");
            assert!(kinds[0] > 0 && kinds[1] > 0, "{name} key {k}: {kinds:?}");
            eprintln!("{name} key {k}: {located} located (inside, strip, corner = {kinds:?}), {inside} in the outline");
        }
    }
}

#[test]
fn anchors_follow_the_mesh_and_the_blended_elevation_to_other_frames() {
    let p = common::load_case("gymnast-abc");
    let b = Boundary::new(&p.mesh, &p.keys[0]);
    let outlines: Vec<Outline> = p.keys.iter().map(|x| bumpy_outline(&p.mesh, &b, x, 100)).collect();
    let n = 16;
    let m = DetailModel::for_problem(&p, &outlines, &DetailOptions { resolution: n, ..Default::default() }).unwrap();
    let path = morph_core::path::linear_path(&p.keys, 8, 2);
    for f in [0, 3, 8, 13, 16] {
        let x = path.frame(f);
        let values = m.frame_elevations(path.n_frames, f).unwrap();
        let rings = m.outline(x, &values).unwrap();
        // The strip anchor at fraction 1 of every sample is that frame's rebuilt point.
        let mut i = 0;
        for &e in &b.loops[0] {
            for j in 0..=n {
                let a = Anchor::Strip { edge: e, xi: sample_xi(n, j), fraction: 1.0 };
                let q = m.place(&a, x, &values).unwrap();
                assert!((q[0] - rings[0][i][0]).abs() < 1e-12 && (q[1] - rings[0][i][1]).abs() < 1e-12);
                i += 1;
            }
        }
        // An element anchor is the bilinear map of the frame's element.
        let a = Anchor::Inside { element: 5, xi: 0.3, eta: -0.7 };
        let want = interpolate(&p.mesh.element_coords(x, 5), 0.3, -0.7);
        assert_eq!(m.place(&a, x, &values).unwrap(), want);
    }
    // A point of key 0's outline (a ray hit) maps onto key 1's outline at the same sample.
    let rebuilt0 = m.outline(&p.keys[0], &m.elevation_map(0).values).unwrap();
    let rebuilt1 = m.outline(&p.keys[1], &m.elevation_map(1).values).unwrap();
    let mut checked = 0;
    for (i, q) in rebuilt0[0].iter().enumerate() {
        if let Some(a) = m.locate(0, *q).unwrap() {
            let back = m.place(&a, &p.keys[1], &m.elevation_map(1).values).unwrap();
            let d = point_segment_distance(back, rebuilt1[0][i], rebuilt1[0][i]);
            // Exactly there when the anchor is in the strip; inside the mesh (negative
            // elevation) the bilinear map carries it close to it.
            if matches!(a, Anchor::Strip { .. }) {
                assert!(d < 1e-9, "sample {i}: {d}");
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "{checked}");
    // Far away points are not located; bad keys and foreign anchors are named errors.
    assert_eq!(m.locate(0, [100.0, 100.0]).unwrap(), None);
    assert_eq!(m.locate(0, [f64::NAN, 0.0]).unwrap(), None);
    assert_eq!(m.locate(7, [0.0, 0.0]).unwrap_err().code(), "bad-option");
    let bad = Anchor::Inside { element: 999, xi: 0.0, eta: 0.0 };
    assert_eq!(m.place(&bad, &p.keys[0], &m.elevation_map(0).values).unwrap_err().code(), "bad-option");
}

#[test]
fn locating_many_points_on_a_detailed_key_is_fast() {
    let p = common::load_case("gymnast-abc");
    let b = Boundary::new(&p.mesh, &p.keys[0]);
    // The paper's scale: ~100k outline vertices on a 35-quad mesh.
    let outlines: Vec<Outline> = p.keys.iter().map(|x| bumpy_outline(&p.mesh, &b, x, 100_000 / b.len() + 1)).collect();
    let t = std::time::Instant::now();
    let m = DetailModel::for_problem(&p, &outlines, &DetailOptions { resolution: 64, ..Default::default() }).unwrap();
    let build = t.elapsed();
    let bb = outlines[0].bbox();
    let mut rng = Lcg(11);
    let pts: Vec<f64> = (0..100_000)
        .flat_map(|_| [bb[0] + (bb[2] - bb[0]) * rng.next(), bb[1] + (bb[3] - bb[1]) * rng.next()])
        .collect();
    let t = std::time::Instant::now();
    let anchors = m.locate_all(0, &pts).unwrap();
    let locate = t.elapsed();
    let values = m.frame_elevations(3, 1).unwrap();
    let t = std::time::Instant::now();
    let placed = m.place_all(&anchors, &p.keys[1], &values).unwrap();
    let place = t.elapsed();
    assert_eq!(placed.len(), 100_000);
    eprintln!(
        "gymnast, {} outline vertices per key × 3 keys, {} samples per key: maps in {:.1} ms; \
         locate 100k points {:.1} ms ({} located); place them {:.1} ms",
        outlines[0].n_points(),
        b.len() * 65,
        build.as_secs_f64() * 1e3,
        locate.as_secs_f64() * 1e3,
        anchors.iter().filter(|a| a.is_some()).count(),
        place.as_secs_f64() * 1e3
    );
    assert!(build.as_secs_f64() < 5.0 && locate.as_secs_f64() < 5.0);
}

#[test]
fn anchors_are_carried_rigidly_by_a_rigid_motion_corner_wedges_included() {
    let p = common::load_case("bar-arch");
    let h = 0.2;
    let rect = vec![[-h, -0.5 - h], [7.0 + h, -0.5 - h], [7.0 + h, 0.5 + h], [-h, 0.5 + h]];
    let (s, c) = 0.5f64.sin_cos();
    let motion = |q: [f64; 2]| [3.0 + c * q[0] - s * q[1], -1.0 + s * q[0] + c * q[1]];
    let k1: Vec<f64> = p.keys[0].chunks_exact(2).flat_map(|q| motion([q[0], q[1]])).collect();
    let outlines = [
        Outline::new(vec![rect.clone()]).unwrap(),
        Outline::new(vec![rect.iter().map(|&q| motion(q)).collect()]).unwrap(),
    ];
    let m = DetailModel::new(&p.mesh, &[p.keys[0].clone(), k1.clone()], &outlines, &DetailOptions::default()).unwrap();
    let mut rng = Lcg(3);
    let mut kinds = [0usize; 4];
    for _ in 0..20_000 {
        let q = [-0.3 + 7.6 * rng.next(), -0.8 + 1.6 * rng.next()];
        let Some(a) = m.locate(0, q).unwrap() else {
            kinds[3] += 1;
            // Not located: outside the rectangle, or in the sliver a corner's chord cuts off.
            let in_rect = (-h..=7.0 + h).contains(&q[0]) && q[1].abs() <= 0.5 + h;
            if in_rect {
                let corner_dist = [[0.0, 0.5], [0.0, -0.5], [7.0, 0.5], [7.0, -0.5]]
                    .iter()
                    .map(|v| (q[0] - v[0]).abs() + (q[1] - v[1]).abs())
                    .fold(f64::INFINITY, f64::min);
                // Beyond the chord from (0, 0.5 + h) to (−h, 0.5): L¹ distance ≥ h from the node.
                assert!(corner_dist >= h - 1e-9, "{q:?} should be located");
            }
            continue;
        };
        kinds[match a {
            Anchor::Inside { .. } => 0,
            Anchor::Strip { .. } => 1,
            Anchor::Corner { .. } => 2,
        }] += 1;
        let on0 = m.place(&a, &p.keys[0], &m.elevation_map(0).values).unwrap();
        assert!((on0[0] - q[0]).abs() < 1e-9 && (on0[1] - q[1]).abs() < 1e-9, "{q:?} → {a:?} → {on0:?}");
        let on1 = m.place(&a, &k1, &m.elevation_map(1).values).unwrap();
        let want = motion(q);
        assert!((on1[0] - want[0]).abs() < 1e-9 && (on1[1] - want[1]).abs() < 1e-9, "{q:?} → {a:?} → {on1:?}");
        // Halfway through the blend the elevation is the same h: the same point.
        let mid = m.blend(0, 0.5).unwrap();
        let on_mid = m.place(&a, &k1, &mid).unwrap();
        assert!((on_mid[0] - want[0]).abs() < 1e-9 && (on_mid[1] - want[1]).abs() < 1e-9);
    }
    assert!(kinds.iter().all(|&k| k > 0), "{kinds:?}");
    // The corner wedge at (0, 0.5): the chord's midpoint and a point halfway to it.
    for (q, f) in [([-0.1, 0.6], 1.0), ([-0.05, 0.55], 0.5)] {
        match m.locate(0, q).unwrap() {
            Some(Anchor::Corner { theta, fraction, .. }) => {
                assert!((theta - 0.5).abs() < 1e-12 && (fraction - f).abs() < 1e-12, "{theta} {fraction}");
            }
            other => panic!("{q:?}: {other:?}"),
        }
    }
    assert_eq!(m.locate(0, [-0.15, 0.65]).unwrap(), None, "beyond the corner chord");
}
