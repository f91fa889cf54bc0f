//! Fine surfaces (OBJ, PLY, glTF readers) and 3D elevation maps over shell patches.
#![allow(clippy::cloned_ref_to_slice_refs)] // one-key models read best as `&[x.clone()]`

use morph_core::shell::default_directors;
use morph_core::surface::shapes::{cube_grid, cube_sphere, quads_to_surface};
use morph_core::surface::{
    base64_encode, hausdorff, parse_surface, write_obj, Bvh, SurfaceFormat, SurfaceModel, SurfaceOptions, TriSurface,
};
use morph_core::MorphError;

fn opts(k: usize) -> SurfaceOptions {
    SurfaceOptions { resolution: k, ..SurfaceOptions::default() }
}

/// A flat n×n grid of unit quads in z = 0 (CCW seen from +z), directors +z·h.
fn plane(n: usize, h: f64) -> (Vec<[usize; 4]>, Vec<f64>, Vec<f64>) {
    let id = |i: usize, j: usize| j * (n + 1) + i;
    let mut quads = Vec::new();
    for j in 0..n {
        for i in 0..n {
            quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let mut x = Vec::new();
    let mut d = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            x.extend_from_slice(&[i as f64, j as f64, 0.0]);
            d.extend_from_slice(&[0.0, 0.0, h]);
        }
    }
    (quads, x, d)
}

/// A triangulated rectangle [x0, x1]×[y0, y1] at height z, m×m cells.
fn fine_plane(x0: f64, x1: f64, y0: f64, y1: f64, z: f64, m: usize) -> TriSurface {
    let mut p = Vec::new();
    let mut t = Vec::new();
    for j in 0..=m {
        for i in 0..=m {
            let (u, v) = (i as f64 / m as f64, j as f64 / m as f64);
            p.extend_from_slice(&[x0 + u * (x1 - x0), y0 + v * (y1 - y0), z]);
        }
    }
    let id = |i: usize, j: usize| (j * (m + 1) + i) as u32;
    for j in 0..m {
        for i in 0..m {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriSurface::new(p, t).unwrap()
}

/// A bumpy sphere: the cube-sphere at resolution m, radius 1 + a·f(direction).
fn bumpy_sphere(m: usize, a: f64) -> TriSurface {
    let (q, mut p) = cube_sphere(m);
    for c in p.chunks_exact_mut(3) {
        let r = 1.0 + a * ((3.0 * c[0]).sin() * (2.0 * c[1]).cos() + 0.5 * (4.0 * c[2]).sin());
        c.iter_mut().for_each(|v| *v *= r);
    }
    quads_to_surface(&q, &p)
}

fn radial_directors(x: &[f64], h: f64) -> Vec<f64> {
    x.chunks_exact(3)
        .flat_map(|p| {
            let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            [h * p[0] / l, h * p[1] / l, h * p[2] / l]
        })
        .collect()
}

#[test]
fn elevation_is_zero_on_the_patches_themselves() {
    // A flat-faced cube: the fine surface is its own quads split into triangles.
    let (quads, x) = cube_grid(2);
    let d = default_directors(&quads, &x, 0.05);
    let fine = quads_to_surface(&quads, &x);
    let m = SurfaceModel::new(&quads, &[x.clone()], &[d.clone()], &[fine], &opts(8)).unwrap();
    let e = m.elevation_map(0);
    assert_eq!(e.n_missed(), 0);
    let worst = e.values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(worst < 1e-12, "largest elevation {worst}");
    // A plane as well.
    let (quads, x, d) = plane(3, 0.1);
    let fine = fine_plane(0.0, 3.0, 0.0, 3.0, 0.0, 7);
    let m = SurfaceModel::new(&quads, &[x], &[d], &[fine], &opts(16)).unwrap();
    assert!(m.elevation_map(0).values.iter().all(|v| v.abs() < 1e-12));
}

#[test]
fn an_offset_surface_gives_its_offset() {
    let h = 0.3;
    let (quads, x, d) = plane(3, 0.1);
    for (z, want) in [(h, h), (-h, -h)] {
        let fine = fine_plane(0.0, 3.0, 0.0, 3.0, z, 5);
        let m = SurfaceModel::new(&quads, &[x.clone()], &[d.clone()], &[fine], &opts(16)).unwrap();
        let e = m.elevation_map(0);
        assert_eq!(e.n_missed(), 0);
        assert!(e.values.iter().all(|v| (v - want).abs() < 1e-12), "offset {want}");
    }
    // Curved patches: the fine surface is the patch surface offset by h along the
    // interpolated normals, p + h·n at the same grid; every elevation is h.
    let (quads, x) = cube_sphere(2);
    let d = radial_directors(&x, 0.02);
    let k = 8;
    let flat =
        SurfaceModel::new(&quads, &[x.clone()], &[d.clone()], &[quads_to_surface(&quads, &x)], &opts(k)).unwrap();
    let h = 0.07;
    let offset = flat.surface(&x, &d, &vec![h; flat.n_vertices()]).unwrap();
    let fine = TriSurface::new(offset, flat.triangles().to_vec()).unwrap();
    let m = SurfaceModel::new(&quads, &[x], &[d], &[fine], &opts(k)).unwrap();
    let e = m.elevation_map(0);
    assert_eq!(e.n_missed(), 0);
    let worst = e.values.iter().fold(0.0f64, |a, v| a.max((v - h).abs()));
    assert!(worst < 1e-9, "worst |s − h| = {worst}");
}

#[test]
fn the_rebuilt_mesh_is_closed_and_shares_edge_vertices() {
    let (quads, x) = cube_sphere(3);
    let d = default_directors(&quads, &x, 0.03);
    let fine = bumpy_sphere(24, 0.05);
    let k = 6;
    let m = SurfaceModel::new(&quads, &[x.clone()], &[d], &[fine], &opts(k)).unwrap();
    // Vertices: nodes + (k − 1) per edge + (k − 1)² per quad; a closed mesh.
    let n_edges = 2 * quads.len();
    assert_eq!(m.n_vertices(), x.len() / 3 + (k - 1) * n_edges + (k - 1) * (k - 1) * quads.len());
    let mut count = std::collections::HashMap::new();
    for t in m.triangles() {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            // Consistent orientation: the directed edge appears once.
        }
    }
    assert!(count.values().all(|&c| c == 2), "every edge of a closed surface has two triangles");
    let mut directed = std::collections::HashSet::new();
    for t in m.triangles() {
        for e in 0..3 {
            assert!(directed.insert((t[e], t[(e + 1) % 3])), "orientation is consistent");
        }
    }
    // Counter-clockwise seen from outside: the signed volume is positive.
    let s = m.key_surface(0);
    let vol: f64 = s
        .triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (s.vertex(t[0] as usize), s.vertex(t[1] as usize), s.vertex(t[2] as usize));
            (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0]))
                / 6.0
        })
        .sum();
    assert!(vol > 4.0, "volume {vol}");
}

#[test]
fn rebuilt_keys_match_their_fine_surfaces() {
    // Two keys on the 54-quad cube-sphere: a bumpy sphere and a stretched bumpy sphere.
    let (quads, x0) = cube_sphere(3);
    let x1: Vec<f64> = x0.chunks_exact(3).flat_map(|p| [1.5 * p[0], p[1], 0.8 * p[2]]).collect();
    let d0 = default_directors(&quads, &x0, 0.03);
    let d1 = default_directors(&quads, &x1, 0.03);
    let f0 = bumpy_sphere(48, 0.06);
    let mut f1 = bumpy_sphere(40, 0.04);
    for c in f1.positions.chunks_exact_mut(3) {
        c[0] *= 1.5;
        c[2] *= 0.8;
    }
    let k = 16;
    let m = SurfaceModel::new(
        &quads,
        &[x0.clone(), x1.clone()],
        &[d0.clone(), d1.clone()],
        &[f0.clone(), f1.clone()],
        &opts(k),
    )
    .unwrap();
    // Bound: 1 % of the bounding-box diagonal. One grid cell is about (patch size)/k ≈
    // 0.52/16 ≈ 0.033 across on the unit sphere, ≈ 0.9 % of the diagonal 2√3; the
    // rebuilt vertices lie on the fine surface, so both one-sided distances are chord
    // errors within a cell (≈ cell²·curvature/8 ≪ a cell). 1 % therefore fails only if
    // some part of the surface is not reproduced at all.
    for (k_, f) in [(0, &f0), (1, &f1)] {
        let e = m.elevation_map(k_);
        assert_eq!(e.n_missed(), 0, "key {k_}");
        let rebuilt = m.key_surface(k_);
        let hd = hausdorff(&rebuilt, f) / f.diagonal();
        assert!(hd < 0.01, "key {k_}: Hausdorff {hd} of the diagonal");
        // And it is far better than the bare patches.
        let bare = m.surface(m.key(k_).0, m.key(k_).1, &vec![0.0; m.n_vertices()]).unwrap();
        let bare = TriSurface::new(bare, m.triangles().to_vec()).unwrap();
        let hb = hausdorff(&bare, f) / f.diagonal();
        assert!(hb > 3.0 * hd, "key {k_}: patches {hb}, rebuilt {hd}");
    }
    // Blending: t = 0 and t = 1 are the keys' maps, t = ½ their mean.
    let b0 = m.blend(0, 0.0).unwrap();
    let b1 = m.blend(0, 1.0).unwrap();
    let bh = m.blend(0, 0.5).unwrap();
    assert_eq!(b0, m.elevation_map(0).values);
    assert_eq!(b1, m.elevation_map(1).values);
    for i in 0..bh.len() {
        assert!((bh[i] - 0.5 * (b0[i] + b1[i])).abs() < 1e-15);
    }
    let s0 = m.surface_at(&x0, &d0, 0, 0.0).unwrap();
    assert_eq!(s0, m.key_surface(0).positions);
    assert!(matches!(m.blend(1, 0.5), Err(MorphError::BadOption(_))));
    assert!(matches!(m.blend(0, 1.5), Err(MorphError::BadOption(_))));
    assert!(matches!(m.surface(&x0[3..], &d0, &b0), Err(MorphError::LengthMismatch { .. })));
}

#[test]
fn misses_are_flagged_and_filled_from_neighbours() {
    // A unit sphere with the cap z > 0.9 cut away: the rays near the pole miss.
    let (q, p) = cube_sphere(40);
    let fine = quads_to_surface(&q, &p);
    let keep: Vec<[u32; 3]> = fine
        .triangles
        .iter()
        .copied()
        .filter(|t| t.iter().all(|&i| fine.positions[3 * i as usize + 2] < 0.9))
        .collect();
    let fine = TriSurface::new(fine.positions.clone(), keep).unwrap();
    let (quads, x) = cube_sphere(3);
    let x: Vec<f64> = x.iter().map(|c| 1.1 * c).collect();
    let d = radial_directors(&x, 0.03);
    let o = SurfaceOptions { max_uncovered_fraction: 0.0, ..opts(8) };
    let m = SurfaceModel::new(&quads, &[x], &[d], &[fine], &o).unwrap();
    let e = m.elevation_map(0);
    assert!(e.n_missed() > 0);
    for v in 0..m.n_vertices() {
        // The hits are about −0.1 (the sphere is 0.1 inside the patches, less at
        // patch centres); the fill is the mean of neighbours.
        assert!(e.values[v] < 0.0 && e.values[v] > -0.11, "vertex {v}: {}", e.values[v]);
    }
}

#[test]
fn named_errors() {
    let (quads, x) = cube_sphere(2);
    let d = radial_directors(&x, 0.03);
    let sphere = bumpy_sphere(12, 0.0);
    // A tiny triangle far away: every ray misses.
    let far = TriSurface::new(vec![10.0, 0.0, 0.0, 10.1, 0.0, 0.0, 10.0, 0.1, 0.0], vec![[0, 1, 2]]).unwrap();
    let e = SurfaceModel::new(&quads, &[x.clone()], &[d.clone()], &[far], &opts(4)).unwrap_err();
    assert!(matches!(e, MorphError::SurfaceNotCovered { key: 0, .. }), "{e}");
    assert_eq!(e.code(), "surface-not-covered");
    // Half the sphere only: more than 25 % of the rays miss.
    let half = TriSurface::new(
        sphere.positions.clone(),
        sphere
            .triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| sphere.positions[3 * i as usize] > 0.0))
            .collect(),
    )
    .unwrap();
    let e = SurfaceModel::new(&quads, &[x.clone()], &[d.clone()], &[half], &opts(4)).unwrap_err();
    assert!(e.to_string().contains("miss"), "{e}");
    // A second sphere far away: its vertices are beyond every patch's reach.
    let mut two = sphere.clone();
    let n = two.n_vertices() as u32;
    two.positions.extend(sphere.positions.iter().enumerate().map(|(i, c)| if i % 3 == 0 { c + 5.0 } else { *c }));
    two.triangles.extend(sphere.triangles.iter().map(|t| t.map(|i| i + n)));
    let e =
        SurfaceModel::new(&quads, &[x.clone(), x.clone()], &[d.clone(), d.clone()], &[sphere.clone(), two], &opts(4))
            .unwrap_err();
    assert!(matches!(e, MorphError::SurfaceNotCovered { key: 1, .. }) && e.to_string().contains("beyond"), "{e}");
    assert_eq!(e.key(), Some(1));
    // Counts, lengths, options, mesh.
    let e = SurfaceModel::new(&quads, &[x.clone()], &[d.clone()], &[], &opts(4)).unwrap_err();
    assert!(matches!(e, MorphError::KeyCountMismatch { .. }));
    let e = SurfaceModel::new(&quads, &[x.clone()], &[d[3..].to_vec()], &[sphere.clone()], &opts(4)).unwrap_err();
    assert!(matches!(e, MorphError::LengthMismatch { .. }));
    let e = SurfaceModel::new(&quads, &[x.clone()], &[d.clone()], &[sphere.clone()], &opts(0)).unwrap_err();
    assert!(matches!(e, MorphError::BadOption(_)));
    let mut bad = quads.clone();
    bad[3][1] = 999;
    let e = SurfaceModel::new(&bad, &[x.clone()], &[d.clone()], &[sphere.clone()], &opts(4)).unwrap_err();
    assert!(matches!(e, MorphError::IndexOutOfRange { quad: 3, node: 999, .. }));
    let mut nan = x.clone();
    nan[7] = f64::NAN;
    let e = SurfaceModel::new(&quads, &[nan], &[d.clone()], &[sphere.clone()], &opts(4)).unwrap_err();
    assert!(matches!(e, MorphError::NonFiniteCoordinate { key: 0, node: 2 }));
    assert!(matches!(TriSurface::new(vec![0.0; 9], vec![]), Err(MorphError::EmptySurface { key: None })));
    assert!(matches!(TriSurface::new(vec![0.0; 9], vec![[0, 1, 3]]), Err(MorphError::MalformedSurface { .. })));
}

// ---- readers ----------------------------------------------------------------------------

fn tri_set(s: &TriSurface) -> Vec<[[i64; 3]; 3]> {
    // Triangles by their vertex coordinates (×1000, rounded), rotated to start at the
    // least vertex, sorted: equal for equal surfaces whatever the vertex numbering.
    let mut v: Vec<[[i64; 3]; 3]> = s
        .triangles
        .iter()
        .map(|t| {
            let c = t.map(|i| {
                let p = s.vertex(i as usize);
                p.map(|c| (c * 1000.0).round() as i64)
            });
            let r = (0..3).min_by_key(|&k| c[k]).unwrap();
            [c[r], c[(r + 1) % 3], c[(r + 2) % 3]]
        })
        .collect();
    v.sort();
    v
}

#[test]
fn obj_reads_polygons_negative_indices_and_slash_forms() {
    let text = "# a unit square and a triangle\n\
                mtllib x.mtl\no thing\n\
                v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\nvt 0 0\nvn 0 0 1\n\
                g g1\nusemtl m\ns off\n\
                f 1/1/1 2/1/1 3/1/1 4/1/1\n\
                v 2 0 0.5 0.1 0.2 0.3\n\
                f -4//1 -1//1 -3//1\n\
                l 1 2\n";
    let s = parse_surface(text.as_bytes(), SurfaceFormat::Obj).unwrap();
    assert_eq!(s.n_vertices(), 5);
    assert_eq!(s.triangles, vec![[0, 1, 2], [0, 2, 3], [1, 4, 2]]);
    assert_eq!(s.vertex(4), [2.0, 0.0, 0.5]);
    // Round trip through the writer.
    let back = parse_surface(write_obj(&s, 6).as_bytes(), SurfaceFormat::Obj).unwrap();
    assert_eq!(back, s);
    // Errors with lines.
    let e = parse_surface(b"v 0 0 0\nv 1 0 0\nv 1 x 0\nf 1 2 3\n", SurfaceFormat::Obj).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(3), .. }), "{e}");
    assert!(e.to_string().contains("line 3"));
    let e = parse_surface(b"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 4\n", SurfaceFormat::Obj).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(4), .. }), "{e}");
    let e = parse_surface(b"v 0 0 0\nv 1 0 0\nf 1 2\n", SurfaceFormat::Obj).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(3), .. }), "{e}");
    let e = parse_surface(b"v 0 0 0\nf 0 1 1\n", SurfaceFormat::Obj).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(2), .. }), "{e}");
    let e = parse_surface(b"# nothing\nv 0 0 0\n", SurfaceFormat::Obj).unwrap_err();
    assert_eq!(e, MorphError::EmptySurface { key: None });
    assert!(matches!(SurfaceFormat::from_name("stl"), Err(MorphError::UnsupportedSurface { .. })));
    assert_eq!(SurfaceFormat::from_name(".GLB").unwrap(), SurfaceFormat::Glb);
}

fn ply_header(format: &str, nv: usize, nf: usize) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment test\nelement vertex {nv}\nproperty float x\nproperty float y\n\
         property float z\nproperty uchar red\nelement face {nf}\nproperty list uchar int vertex_indices\n\
         element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
    )
}

#[test]
fn ply_ascii_and_binary() {
    let square =
        TriSurface::new(vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5], vec![[0, 1, 2], [0, 2, 3]])
            .unwrap();
    let ascii = ply_header("ascii", 4, 1) + "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0.5 9\n4 0 1 2 3\n0 1\n";
    let s = parse_surface(ascii.as_bytes(), SurfaceFormat::Ply).unwrap();
    assert_eq!(s, square);
    for (fmt, le) in [("binary_little_endian", true), ("binary_big_endian", false)] {
        let mut b = ply_header(fmt, 4, 1).into_bytes();
        let f = |b: &mut Vec<u8>, v: f32| b.extend(if le { v.to_le_bytes() } else { v.to_be_bytes() });
        let i = |b: &mut Vec<u8>, v: i32| b.extend(if le { v.to_le_bytes() } else { v.to_be_bytes() });
        for p in square.positions.chunks(3) {
            for &c in p {
                f(&mut b, c as f32);
            }
            b.push(7);
        }
        b.push(4);
        for v in [0, 1, 2, 3] {
            i(&mut b, v);
        }
        i(&mut b, 0);
        i(&mut b, 1);
        assert_eq!(parse_surface(&b, SurfaceFormat::Ply).unwrap(), square, "{fmt}");
        // Truncated: the error names a byte offset.
        let e = parse_surface(&b[..b.len() - 12], SurfaceFormat::Ply).unwrap_err();
        assert!(matches!(e, MorphError::MalformedSurface { byte: Some(_), .. }), "{e}");
    }
    let e = parse_surface(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty flt x\nend_header\n", SurfaceFormat::Ply)
        .unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(4), .. }), "{e}");
    let e = parse_surface(b"obj\n", SurfaceFormat::Ply).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(1), .. }), "{e}");
    let bad = ply_header("ascii", 4, 1) + "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0.5 9\n3 0 1 7\n0 1\n";
    let e = parse_surface(bad.as_bytes(), SurfaceFormat::Ply).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(19), .. }), "{e}");
}

/// A glTF buffer with 4 float positions and 6 u16 indices, and its JSON.
fn gltf_parts(uri: Option<&str>) -> (Vec<u8>, String) {
    let pos: [f32; 12] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5];
    let idx: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut buf: Vec<u8> = pos.iter().flat_map(|v| v.to_le_bytes()).collect();
    buf.extend(idx.iter().flat_map(|v| v.to_le_bytes()));
    let uri = match uri {
        Some(u) => format!(r#""uri":"{u}","#),
        None => String::new(),
    };
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"}},
{{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":12}}],
"buffers":[{{{uri}"byteLength":{}}}]}}"#,
        buf.len()
    );
    (buf, json)
}

#[test]
fn gltf_embedded_and_glb() {
    let want =
        TriSurface::new(vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5], vec![[0, 1, 2], [0, 2, 3]])
            .unwrap();
    let (buf, _) = gltf_parts(None);
    let uri = format!("data:application/octet-stream;base64,{}", base64_encode(&buf));
    let (_, json) = gltf_parts(Some(&uri));
    assert_eq!(parse_surface(json.as_bytes(), SurfaceFormat::Gltf).unwrap(), want);
    // GLB: header, JSON chunk (padded with spaces), BIN chunk.
    let (buf, json) = gltf_parts(None);
    let mut j = json.into_bytes();
    while j.len() % 4 != 0 {
        j.push(b' ');
    }
    let mut b = Vec::new();
    let total = 12 + 8 + j.len() + 8 + buf.len();
    b.extend(b"glTF");
    b.extend(2u32.to_le_bytes());
    b.extend((total as u32).to_le_bytes());
    b.extend((j.len() as u32).to_le_bytes());
    b.extend(0x4E4F534Au32.to_le_bytes());
    b.extend(&j);
    b.extend((buf.len() as u32).to_le_bytes());
    b.extend(0x004E4942u32.to_le_bytes());
    b.extend(&buf);
    assert_eq!(parse_surface(&b, SurfaceFormat::Glb).unwrap(), want);
    // Errors.
    let e = parse_surface(&b[..30], SurfaceFormat::Glb).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { byte: Some(_), .. }), "{e}");
    let e = parse_surface(b"GLTF....", SurfaceFormat::Glb).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { byte: Some(0), .. }), "{e}");
    let (_, ext) = gltf_parts(Some("mesh.bin"));
    let e = parse_surface(ext.as_bytes(), SurfaceFormat::Gltf).unwrap_err();
    assert!(matches!(e, MorphError::UnsupportedSurface { .. }), "{e}");
    let e = parse_surface(b"{\"asset\":\n{\"version\": 2.0,,}}", SurfaceFormat::Gltf).unwrap_err();
    assert!(matches!(e, MorphError::MalformedSurface { line: Some(2), .. }), "{e}");
    let draco = r#"{"asset":{"version":"2.0"},"extensionsRequired":["KHR_draco_mesh_compression"],"meshes":[]}"#;
    assert!(matches!(parse_surface(draco.as_bytes(), SurfaceFormat::Gltf), Err(MorphError::UnsupportedSurface { .. })));
    let none = r#"{"asset":{"version":"2.0"}}"#;
    assert!(matches!(parse_surface(none.as_bytes(), SurfaceFormat::Gltf), Err(MorphError::EmptySurface { .. })));
}

#[test]
fn readers_agree_on_one_surface() {
    // The same bumpy sphere through OBJ and binary PLY.
    let s = bumpy_sphere(6, 0.05);
    let obj = parse_surface(write_obj(&s, 6).as_bytes(), SurfaceFormat::Obj).unwrap();
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        s.n_vertices(),
        s.triangles.len()
    )
    .into_bytes();
    for c in &s.positions {
        b.extend(c.to_le_bytes());
    }
    for t in &s.triangles {
        b.push(3);
        for i in t {
            b.extend(i.to_le_bytes());
        }
    }
    let ply = parse_surface(&b, SurfaceFormat::Ply).unwrap();
    assert_eq!(ply, s);
    assert_eq!(tri_set(&obj), tri_set(&s));
}

#[test]
fn bvh_crossings_and_closest_points() {
    let s = fine_plane(0.0, 1.0, 0.0, 1.0, 0.25, 4);
    let bvh = Bvh::new(&s.positions, &s.triangles);
    let mut out = Vec::new();
    // Through a shared vertex of several triangles: found (possibly more than once).
    bvh.crossings([0.5, 0.5, 0.0], [0.0, 0.0, 1.0], -1.0, 1.0, &mut out);
    assert!(!out.is_empty() && out.iter().all(|c| (c.s - 0.25).abs() < 1e-15));
    bvh.crossings([0.5, 0.5, 0.0], [0.0, 0.0, 1.0], -1.0, 0.2, &mut out);
    assert!(out.is_empty());
    let (d, p, _) = bvh.closest([2.0, 0.5, 0.25]).unwrap();
    assert!((d - 1.0).abs() < 1e-12 && (p[0] - 1.0).abs() < 1e-12);
}

#[cfg(not(target_arch = "wasm32"))]
mod fuzz {
    use super::*;
    use proptest::prelude::*;

    fn samples() -> Vec<(Vec<u8>, SurfaceFormat)> {
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -1 -2 -3\n".to_vec();
        let ply = (ply_header("ascii", 4, 1) + "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0.5 9\n4 0 1 2 3\n0 1\n").into_bytes();
        let mut bply = ply_header("binary_little_endian", 4, 1).into_bytes();
        for i in 0..4 {
            for c in [i as f32, 0.5, 1.0] {
                bply.extend(c.to_le_bytes());
            }
            bply.push(1);
        }
        bply.push(3);
        for v in [0i32, 1, 2, 0, 1] {
            bply.extend(v.to_le_bytes());
        }
        let (buf, _) = gltf_parts(None);
        let uri = format!("data:application/octet-stream;base64,{}", base64_encode(&buf));
        let (_, gltf) = gltf_parts(Some(&uri));
        vec![
            (obj, SurfaceFormat::Obj),
            (ply, SurfaceFormat::Ply),
            (bply, SurfaceFormat::Ply),
            (gltf.into_bytes(), SurfaceFormat::Gltf),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 400 * std::env::var("MORPH_FUZZ_SCALE").ok().and_then(|v| v.parse::<u32>().ok()).unwrap_or(1).max(1),
            ..ProptestConfig::default()
        })]

        /// Mutated files give a surface or a named error, never a panic.
        #[test]
        fn mutated_files_never_panic(which in 0usize..4, edits in prop::collection::vec((any::<usize>(), any::<u8>()), 1..8), cut in any::<usize>()) {
            let (mut bytes, f) = samples().swap_remove(which);
            for (at, b) in edits {
                let i = at % bytes.len();
                bytes[i] = b;
            }
            bytes.truncate(cut % (bytes.len() + 1));
            let _ = parse_surface(&bytes, f);
            let _ = parse_surface(&bytes, SurfaceFormat::Glb);
        }

        #[test]
        fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
            for f in [SurfaceFormat::Obj, SurfaceFormat::Ply, SurfaceFormat::Gltf, SurfaceFormat::Glb] {
                let _ = parse_surface(&bytes, f);
            }
        }
    }

    #[test]
    fn huge_counts_are_refused_without_allocating() {
        let json = r#"{"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
            "accessors":[{"componentType":5126,"count":99999999999,"type":"VEC3"}]}"#;
        assert!(matches!(parse_surface(json.as_bytes(), SurfaceFormat::Gltf), Err(MorphError::TooLarge(_))));
        let json = r#"{"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
            "accessors":[{"bufferView":0,"byteOffset":18446744073709551615,"componentType":5126,"count":3,"type":"VEC3"}],
            "bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"uri":"data:application/octet-stream;base64,AAAA","byteLength":3}]}"#;
        assert!(parse_surface(json.as_bytes(), SurfaceFormat::Gltf).is_err());
        let ply = "ply\nformat binary_little_endian 1.0\nelement vertex 40000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        assert!(matches!(
            parse_surface(ply.as_bytes(), SurfaceFormat::Ply),
            Err(MorphError::MalformedSurface { byte: Some(_), .. })
        ));
    }
}
