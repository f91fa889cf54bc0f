//! Small mesh generators for tests, demos and examples: the cube-sphere quad mesh and
//! quad meshes split into triangle surfaces.

use super::TriSurface;
use std::collections::HashMap;

/// A cube with every face split into n×n quads: (quads, positions) with the nodes on the
/// cube [−1, 1]³ and the quads counter-clockwise seen from outside. 6n² quads, 6n² + 2
/// nodes.
pub fn cube_grid(n: usize) -> (Vec<[usize; 4]>, Vec<f64>) {
    let n = n.max(1);
    let mut index: HashMap<[usize; 3], usize> = HashMap::new();
    let mut positions = Vec::new();
    let mut quads = Vec::with_capacity(6 * n * n);
    // (normal axis, side, u axis, v axis) with u × v pointing outwards.
    let faces = [(0, 1, 1, 2), (0, 0, 2, 1), (1, 1, 2, 0), (1, 0, 0, 2), (2, 1, 0, 1), (2, 0, 1, 0)];
    for &(a, side, u, v) in &faces {
        let mut node = |i: usize, j: usize| -> usize {
            let mut l = [0usize; 3];
            l[a] = side * n;
            l[u] = i;
            l[v] = j;
            *index.entry(l).or_insert_with(|| {
                positions.extend(l.iter().map(|&c| 2.0 * c as f64 / n as f64 - 1.0));
                positions.len() / 3 - 1
            })
        };
        for j in 0..n {
            for i in 0..n {
                quads.push([node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)]);
            }
        }
    }
    (quads, positions)
}

/// [`cube_grid`] with the nodes moved onto the unit sphere (equal-angle: each cube
/// coordinate c becomes tan(c·π/4) before normalising, so the quads are near uniform).
pub fn cube_sphere(n: usize) -> (Vec<[usize; 4]>, Vec<f64>) {
    let (quads, mut positions) = cube_grid(n);
    for p in positions.chunks_exact_mut(3) {
        let q: Vec<f64> = p.iter().map(|&c| (c * std::f64::consts::FRAC_PI_4).tan()).collect();
        let len = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
        for k in 0..3 {
            p[k] = q[k] / len;
        }
    }
    (quads, positions)
}

/// A quad mesh as a triangle surface (each quad [a, b, c, d] → [a, b, c], [a, c, d]).
pub fn quads_to_surface(quads: &[[usize; 4]], positions: &[f64]) -> TriSurface {
    let triangles = quads
        .iter()
        .flat_map(|q| {
            let q = q.map(|a| a as u32);
            [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
        })
        .collect();
    TriSurface { positions: positions.to_vec(), triangles }
}
