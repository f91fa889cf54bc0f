//! ARAP interpolation baseline: rigid motions stay rigid, uniform scaling is interpolated
//! linearly, keys are exact, pins follow the linear blend, and the gauge is the blended
//! centroid per connected component.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use morph_core::baseline::arap::arap_path;
use morph_core::mesh::Mesh;
use morph_core::path::Path;
use std::f64::consts::PI;

/// Load a reference case: the mesh and the keys as flat coordinate vectors.
fn load(name: &str) -> (Mesh, Vec<Vec<f64>>) {
    let file = common::cases_dir().join(format!("{name}.json"));
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let quads: Vec<[usize; 4]> = v["quads"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| {
            let q = q.as_array().unwrap();
            [0, 1, 2, 3].map(|k| q[k].as_u64().unwrap() as usize)
        })
        .collect();
    let keys: Vec<Vec<f64>> = v["keys"]
        .as_array()
        .unwrap()
        .iter()
        .map(|key| {
            key.as_array()
                .unwrap()
                .iter()
                .flat_map(|p| {
                    let p = p.as_array().unwrap();
                    [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()]
                })
                .collect()
        })
        .collect();
    let n_nodes = keys[0].len() / 2;
    (Mesh::plane(quads, n_nodes), keys)
}

fn centroid(x: &[f64]) -> [f64; 2] {
    let n = x.len() / 2;
    let mut c = [0.0; 2];
    for a in 0..n {
        c[0] += x[2 * a];
        c[1] += x[2 * a + 1];
    }
    [c[0] / n as f64, c[1] / n as f64]
}

/// `x` rotated by `phi` about `c`, then translated by `shift`.
fn rotate(x: &[f64], c: [f64; 2], phi: f64, shift: [f64; 2]) -> Vec<f64> {
    let (s, co) = phi.sin_cos();
    let mut out = vec![0.0; x.len()];
    for a in 0..x.len() / 2 {
        let (dx, dy) = (x[2 * a] - c[0], x[2 * a + 1] - c[1]);
        out[2 * a] = c[0] + co * dx - s * dy + shift[0];
        out[2 * a + 1] = c[1] + s * dx + co * dy + shift[1];
    }
    out
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Largest change of any pairwise node distance between `a` and `b`.
fn rigidity_error(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() / 2;
    let d = |x: &[f64], i: usize, j: usize| (x[2 * i] - x[2 * j]).hypot(x[2 * i + 1] - x[2 * j + 1]);
    let mut err: f64 = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            err = err.max((d(a, i, j) - d(b, i, j)).abs());
        }
    }
    err
}

fn min_pair_distance(x: &[f64]) -> f64 {
    let n = x.len() / 2;
    let mut m = f64::INFINITY;
    for i in 0..n {
        for j in i + 1..n {
            m = m.min((x[2 * i] - x[2 * j]).hypot(x[2 * i + 1] - x[2 * j + 1]));
        }
    }
    m
}

fn check_shape(path: &Path, mesh: &Mesh, keys: &[Vec<f64>], steps: usize) {
    assert_eq!(path.n_nodes, mesh.n_nodes);
    assert_eq!(path.n_frames, (keys.len() - 1) * steps + 1);
    assert_eq!(path.coords.len(), path.n_frames * 2 * mesh.n_nodes);
    assert!(path.coords.iter().all(|v| v.is_finite()));
    for (k, key) in keys.iter().enumerate() {
        assert_eq!(path.frame(k * steps), &key[..], "frame of key {k} is not exact");
    }
}

#[test]
fn equal_keys_give_a_constant_path() {
    for name in ["bar-rot90", "gymnast-ab"] {
        let (mesh, keys) = load(name);
        let k0 = keys[0].clone();
        let path = arap_path(&mesh, &[k0.clone(), k0.clone()], 8, &[]);
        check_shape(&path, &mesh, &[k0.clone(), k0.clone()], 8);
        for f in 0..path.n_frames {
            assert!(max_diff(path.frame(f), &k0) < 1e-12, "{name} frame {f}");
        }
        // Also with pins.
        let path = arap_path(&mesh, &[k0.clone(), k0.clone()], 8, &[0, 3]);
        for f in 0..path.n_frames {
            assert!(max_diff(path.frame(f), &k0) < 1e-12, "{name} pinned frame {f}");
        }
    }
}

#[test]
fn rigid_rotation_by_90_degrees_stays_rigid() {
    let (mesh, keys) = load("bar-rot90");
    let steps = 8;
    let path = arap_path(&mesh, &keys, steps, &[]);
    check_shape(&path, &mesh, &keys, steps);
    let c = centroid(&keys[0]);
    // The case is a 90° rotation about the centroid.
    assert!(max_diff(&rotate(&keys[0], c, PI / 2.0, [0.0; 2]), &keys[1]) < 1e-12);
    for f in 0..path.n_frames {
        let t = f as f64 / steps as f64;
        let x = path.frame(f);
        assert!(rigidity_error(x, &keys[0]) < 1e-9, "frame {f} not rigid");
        let expect = rotate(&keys[0], c, t * PI / 2.0, [0.0; 2]);
        assert!(max_diff(x, &expect) < 1e-9, "frame {f} is not the rotation by {t}·90°");
    }
}

/// An exact 180° rotation (negation about the centroid, plus a translation) must not
/// collapse: all triangles must take the same turning direction.
#[test]
fn rigid_rotation_by_180_degrees_stays_rigid_and_does_not_collapse() {
    for name in ["bar-rot90", "gymnast-ab"] {
        let (mesh, keys) = load(name);
        let k0 = keys[0].clone();
        let c = centroid(&k0);
        let shift = [2.0, -1.0];
        let k1: Vec<f64> = (0..k0.len()).map(|i| 2.0 * c[i % 2] - k0[i] + shift[i % 2]).collect();
        let keys = vec![k0.clone(), k1];
        let steps = 8;
        let path = arap_path(&mesh, &keys, steps, &[]);
        check_shape(&path, &mesh, &keys, steps);
        let min0 = min_pair_distance(&k0);
        // Which way it turns is the seed's choice; it must be one way for every frame.
        let mid = path.frame(steps / 2);
        let half = [shift[0] / 2.0, shift[1] / 2.0];
        let plus = max_diff(mid, &rotate(&k0, c, PI / 2.0, half));
        let minus = max_diff(mid, &rotate(&k0, c, -PI / 2.0, half));
        assert!(plus.min(minus) < 1e-9, "{name}: middle frame is not a 90° rotation ({plus:e}, {minus:e})");
        let sign = if plus < minus { 1.0 } else { -1.0 };
        for f in 0..path.n_frames {
            let t = f as f64 / steps as f64;
            let x = path.frame(f);
            assert!(rigidity_error(x, &k0) < 1e-9, "{name} frame {f} not rigid");
            assert!((min_pair_distance(x) - min0).abs() < 1e-9, "{name} frame {f}");
            let expect = rotate(&k0, c, sign * t * PI, [t * shift[0], t * shift[1]]);
            assert!(max_diff(x, &expect) < 1e-9, "{name} frame {f}");
        }
    }
}

#[test]
fn uniform_scaling_is_interpolated_linearly() {
    for name in ["bar-arch", "gymnast-ab"] {
        let (mesh, keys) = load(name);
        let k0 = keys[0].clone();
        let c = centroid(&k0);
        // Scaling by 2 about the origin: about the centroid, plus a centroid translation.
        let k1: Vec<f64> = k0.iter().map(|v| 2.0 * v).collect();
        let keys = vec![k0.clone(), k1];
        let steps = 10;
        let path = arap_path(&mesh, &keys, steps, &[]);
        check_shape(&path, &mesh, &keys, steps);
        for f in 0..path.n_frames {
            let t = f as f64 / steps as f64;
            let ct = [(1.0 + t) * c[0], (1.0 + t) * c[1]];
            let expect: Vec<f64> = (0..k0.len()).map(|i| ct[i % 2] + (1.0 + t) * (k0[i] - c[i % 2])).collect();
            assert!(max_diff(path.frame(f), &expect) < 1e-9, "{name} frame {f}");
        }
    }
}

#[test]
fn frames_at_keys_are_exact_and_centroids_follow_the_blend() {
    for name in ["bar-arch", "bar-rot90", "gymnast-ab", "gymnast-abc"] {
        let (mesh, keys) = load(name);
        for steps in [1, 2, 5, 16] {
            let path = arap_path(&mesh, &keys, steps, &[]);
            check_shape(&path, &mesh, &keys, steps);
            for f in 0..path.n_frames {
                let (k, s) = ((f / steps).min(keys.len() - 2), f - (f / steps).min(keys.len() - 2) * steps);
                let t = s as f64 / steps as f64;
                let (ca, cb) = (centroid(&keys[k]), centroid(&keys[k + 1]));
                let c = centroid(path.frame(f));
                for r in 0..2 {
                    let want = (1.0 - t) * ca[r] + t * cb[r];
                    assert!((c[r] - want).abs() < 1e-9, "{name} steps {steps} frame {f}");
                }
            }
        }
    }
}

#[test]
fn arch_path_keeps_the_bar_from_collapsing() {
    // The linear blend collapses the bar's width to zero halfway; ARAP must not.
    let (mesh, keys) = load("bar-arch");
    let steps = 16;
    let path = arap_path(&mesh, &keys, steps, &[]);
    check_shape(&path, &mesh, &keys, steps);
    let width = |x: &[f64], a: usize, b: usize| (x[2 * a] - x[2 * b]).hypot(x[2 * a + 1] - x[2 * b + 1]);
    for f in 0..path.n_frames {
        let x = path.frame(f);
        for q in &mesh.quads {
            // Every quad keeps a positive signed area (stays counter-clockwise).
            let p = |k: usize| [x[2 * q[k]], x[2 * q[k] + 1]];
            let (a, b, c, d) = (p(0), p(1), p(2), p(3));
            let area = 0.5 * ((c[0] - a[0]) * (d[1] - b[1]) - (d[0] - b[0]) * (c[1] - a[1]));
            assert!(area > 0.1, "frame {f}: quad area {area}");
        }
        // The bar's end widths (nodes 0–2 and 21–23) stay near 1.
        assert!((width(x, 0, 2) - 1.0).abs() < 0.1, "frame {f}");
        assert!((width(x, 21, 23) - 1.0).abs() < 0.1, "frame {f}");
    }
}

#[test]
fn three_keys_pass_through_the_middle_key() {
    let (mesh, keys) = load("gymnast-abc");
    assert_eq!(keys.len(), 3);
    let steps = 6;
    let path = arap_path(&mesh, &keys, steps, &[]);
    check_shape(&path, &mesh, &keys, steps);
    assert_eq!(path.frame(steps), &keys[1][..]);
    assert_eq!(path.frame(2 * steps), &keys[2][..]);

    // A rigid 0° → 90° → 180° rotation through three keys: rigid throughout, and the
    // second segment continues in the same direction (each segment is only 90°).
    let (mesh, bar) = load("bar-rot90");
    let c = centroid(&bar[0]);
    let keys = vec![bar[0].clone(), rotate(&bar[0], c, PI / 2.0, [0.0; 2]), rotate(&bar[0], c, PI, [0.0; 2])];
    let path = arap_path(&mesh, &keys, steps, &[]);
    check_shape(&path, &mesh, &keys, steps);
    for f in 0..path.n_frames {
        let t = f as f64 / steps as f64;
        let x = path.frame(f);
        assert!(rigidity_error(x, &bar[0]) < 1e-9, "frame {f}");
        assert!(max_diff(x, &rotate(&bar[0], c, t * PI / 2.0, [0.0; 2])) < 1e-9, "frame {f}");
    }
}

#[test]
fn pinned_nodes_move_on_their_linear_blend() {
    for (name, pins) in [("bar-rot90", vec![0]), ("bar-arch", vec![1, 22]), ("gymnast-ab", vec![0, 5, 17])] {
        let (mesh, keys) = load(name);
        let steps = 8;
        let path = arap_path(&mesh, &keys, steps, &pins);
        check_shape(&path, &mesh, &keys, steps);
        for f in 0..path.n_frames {
            let t = f as f64 / steps as f64;
            let x = path.frame(f);
            for &p in &pins {
                for r in 0..2 {
                    let want = (1.0 - t) * keys[0][2 * p + r] + t * keys[1][2 * p + r];
                    assert!((x[2 * p + r] - want).abs() < 1e-12, "{name} frame {f} pin {p}");
                }
            }
        }
    }
    // A pinned rigid rotation is no longer rigid, but it must differ from the unpinned
    // path only because of the pin: unpinned nodes are solved, not blended.
    let (mesh, keys) = load("bar-rot90");
    let free = arap_path(&mesh, &keys, 8, &[]);
    let pinned = arap_path(&mesh, &keys, 8, &[10]);
    let lin: Vec<f64> = (0..keys[0].len()).map(|i| 0.5 * (keys[0][i] + keys[1][i])).collect();
    assert!(max_diff(pinned.frame(4), &lin) > 0.5);
    assert!(max_diff(pinned.frame(4), free.frame(4)) > 1e-3);
}

#[test]
fn components_get_their_own_gauge() {
    // Two separate unit squares: the first rotates by 90° with one corner pinned, the
    // second (no pin) rotates by 180° and translates.
    let mesh = Mesh::plane(vec![[0, 1, 2, 3], [4, 5, 6, 7]], 8);
    let sq = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    let mut k0 = sq.to_vec();
    k0.extend(sq.iter().enumerate().map(|(i, v)| v + if i % 2 == 0 { 5.0 } else { 0.0 }));
    let first = rotate(&k0[..8], [0.0, 0.0], PI / 2.0, [0.0; 2]);
    let second = rotate(&k0[8..], [5.5, 0.5], PI, [1.0, 2.0]);
    let k1: Vec<f64> = first.into_iter().chain(second).collect();
    let keys = vec![k0.clone(), k1.clone()];
    let steps = 4;
    let path = arap_path(&mesh, &keys, steps, &[2]);
    check_shape(&path, &mesh, &keys, steps);
    for f in 0..path.n_frames {
        let t = f as f64 / steps as f64;
        let x = path.frame(f);
        for r in 0..2 {
            let want = (1.0 - t) * k0[4 + r] + t * k1[4 + r];
            assert!((x[4 + r] - want).abs() < 1e-12, "frame {f}: pin");
        }
        // The free square is rigid and its centroid follows the blend.
        assert!(rigidity_error(&x[8..], &k0[8..]) < 1e-9, "frame {f}");
        let (c, ca, cb) = (centroid(&x[8..]), centroid(&k0[8..]), centroid(&k1[8..]));
        for r in 0..2 {
            assert!((c[r] - ((1.0 - t) * ca[r] + t * cb[r])).abs() < 1e-12, "frame {f}");
        }
    }
}

#[test]
fn result_does_not_depend_on_quad_numbering() {
    // Starting each quad at another corner swaps which diagonal comes first; with all four
    // triangles the result must be the same.
    let (mesh, keys) = load("gymnast-ab");
    let rolled = Mesh {
        quads: mesh
            .quads
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let k = i % 4;
                [q[k], q[(k + 1) % 4], q[(k + 2) % 4], q[(k + 3) % 4]]
            })
            .collect(),
        n_nodes: mesh.n_nodes,
        kind: mesh.kind,
    };
    let a = arap_path(&mesh, &keys, 8, &[]);
    let b = arap_path(&rolled, &keys, 8, &[]);
    assert!(max_diff(&a.coords, &b.coords) < 1e-10);
}

#[test]
fn degenerate_requests_do_not_panic() {
    let (mesh, keys) = load("bar-rot90");
    let p = arap_path(&mesh, &keys[..1], 8, &[]);
    assert_eq!(p.n_frames, 1);
    assert_eq!(p.frame(0), &keys[0][..]);
    let p = arap_path(&mesh, &keys, 0, &[]);
    assert_eq!(p.n_frames, 1);
    let p = arap_path(&mesh, &[], 8, &[]);
    assert_eq!(p.n_frames, 0);
    // One step per segment: only the keys.
    let p = arap_path(&mesh, &keys, 1, &[0]);
    assert_eq!(p.n_frames, 2);
    assert_eq!(p.frame(1), &keys[1][..]);
    // A node in no quad moves on its blend.
    let mut keys2: Vec<Vec<f64>> = keys.clone();
    keys2[0].extend([10.0, 10.0]);
    keys2[1].extend([12.0, 14.0]);
    let mesh2 = Mesh::plane(mesh.quads.clone(), mesh.n_nodes + 1);
    let p = arap_path(&mesh2, &keys2, 2, &[]);
    let a = mesh.n_nodes;
    assert_eq!(&p.frame(1)[2 * a..], &[11.0, 12.0]);
    assert!(p.coords.iter().all(|v| v.is_finite()));
}
