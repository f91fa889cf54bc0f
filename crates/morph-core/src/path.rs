//! Paths: all frames of a morph, back to back, their interpolation in time (the linear
//! blend, resampling, the midpoints the ladder inserts) and the translation gauge.

use crate::mesh::Mesh;

/// Frames of a morph: frame f, node a at `coords[(f·n_nodes + a)·nd ..]` with nd
/// coordinates per node (2 in the plane, 6 for shells: position and director).
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub n_nodes: usize,
    pub n_frames: usize,
    pub coords: Vec<f64>,
}

impl Path {
    /// Frame `f` as a flat coordinate slice.
    pub fn frame(&self, f: usize) -> &[f64] {
        let m = self.frame_len();
        &self.coords[f * m..(f + 1) * m]
    }

    /// Frame `f`, mutable.
    pub fn frame_mut(&mut self, f: usize) -> &mut [f64] {
        let m = self.frame_len();
        &mut self.coords[f * m..(f + 1) * m]
    }

    /// Coordinates per frame.
    pub fn frame_len(&self) -> usize {
        self.coords.len() / self.n_frames.max(1)
    }

    /// Coordinates per node.
    pub fn node_dofs(&self) -> usize {
        self.frame_len() / self.n_nodes.max(1)
    }
}

/// Frames in a path through `n_keys` keys with `steps` per segment.
pub fn frame_count(n_keys: usize, steps: usize) -> usize {
    (n_keys - 1) * steps + 1
}

/// The linear blend through the keys: frame k·steps + j is
/// (1 − j/steps)·key k + (j/steps)·key k+1, with `nd` coordinates per node.
pub fn linear_path(keys: &[Vec<f64>], steps: usize, nd: usize) -> Path {
    let m = keys[0].len();
    let n_frames = frame_count(keys.len(), steps);
    let mut coords = Vec::with_capacity(m * n_frames);
    for f in 0..n_frames {
        let (k, j) = (f / steps, f % steps);
        if k + 1 == keys.len() {
            coords.extend_from_slice(&keys[k]);
            continue;
        }
        let t = j as f64 / steps as f64;
        coords.extend(keys[k].iter().zip(&keys[k + 1]).map(|(a, b)| (1.0 - t) * a + t * b));
    }
    Path { n_nodes: m / nd, n_frames, coords }
}

/// Resample a path through `n_keys` keys to `steps` per segment, linearly in time within
/// each segment. Doubling the steps inserts midpoints (§3.3); key frames are kept exactly.
pub fn resample(path: &Path, n_keys: usize, steps: usize) -> Path {
    let old_steps = (path.n_frames - 1) / (n_keys - 1);
    let m = path.frame_len();
    let n_frames = frame_count(n_keys, steps);
    let mut coords = Vec::with_capacity(m * n_frames);
    for f in 0..n_frames {
        let (k, j) = (f / steps, f % steps);
        if k + 1 == n_keys {
            coords.extend_from_slice(path.frame(path.n_frames - 1));
            continue;
        }
        // Position in old frames.
        let s = k as f64 * old_steps as f64 + j as f64 * old_steps as f64 / steps as f64;
        let lo = (s.floor() as usize).min(path.n_frames - 2);
        let t = s - lo as f64;
        let (a, b) = (path.frame(lo), path.frame(lo + 1));
        if t == 0.0 {
            coords.extend_from_slice(a);
        } else {
            coords.extend(a.iter().zip(b).map(|(p, q)| (1.0 - t) * p + t * q));
        }
    }
    Path { n_nodes: path.n_nodes, n_frames, coords }
}

/// Nodes fixed to remove the translation null directions: for each connected component
/// without a pinned node, its lowest-numbered node (at its position in the start path).
pub fn gauge_nodes(mesh: &Mesh, pins: &[usize]) -> Vec<usize> {
    let (label, count) = mesh.components();
    let mut pinned = vec![false; count];
    for &p in pins {
        pinned[label[p]] = true;
    }
    let mut seen = vec![false; count];
    let mut out = Vec::new();
    for (a, &c) in label.iter().enumerate() {
        if !pinned[c] && !seen[c] {
            seen[c] = true;
            out.push(a);
        }
    }
    out
}

/// Coordinates fixed in every frame: all of each pinned node's, and the positions (not a
/// shell's director) of each [`gauge_nodes`] node; indices within a frame.
pub fn fixed_coordinates(mesh: &Mesh, pins: &[usize]) -> Vec<usize> {
    let (nd, dim) = (mesh.node_dofs(), mesh.kind.dim());
    let mut out: Vec<usize> = pins.iter().flat_map(|&a| nd * a..nd * (a + 1)).collect();
    out.extend(gauge_nodes(mesh, pins).into_iter().flat_map(|a| nd * a..nd * a + dim));
    out
}

/// The translation gauge reported to users: in every frame, the node centroid of each
/// unpinned connected component follows the linear blend of its key centroids. Translating
/// a component of one frame changes no Uⁱ, so this changes no energy. Only positions
/// move (a shell's directors are not translated).
pub fn apply_centroid_gauge(mesh: &Mesh, path: &mut Path, keys: &[Vec<f64>], steps: usize, pins: &[usize]) {
    let (nd, dim) = (mesh.node_dofs(), mesh.kind.dim());
    let (label, count) = mesh.components();
    let mut pinned = vec![false; count];
    for &p in pins {
        pinned[label[p]] = true;
    }
    let mut size = vec![0usize; count];
    for &c in &label {
        size[c] += 1;
    }
    let centroids = |x: &[f64]| {
        let mut c = vec![[0.0f64; 3]; count];
        for a in 0..mesh.n_nodes {
            for d in 0..dim {
                c[label[a]][d] += x[nd * a + d];
            }
        }
        for (ci, &s) in c.iter_mut().zip(&size) {
            ci.iter_mut().for_each(|v| *v /= s as f64);
        }
        c
    };
    let key_c: Vec<_> = keys.iter().map(|k| centroids(k)).collect();
    for f in 0..path.n_frames {
        let (k, j) = (f / steps, f % steps);
        if j == 0 {
            continue;
        }
        let t = j as f64 / steps as f64;
        let cur = centroids(path.frame(f));
        let x = path.frame_mut(f);
        for a in 0..mesh.n_nodes {
            let c = label[a];
            if pinned[c] {
                continue;
            }
            for d in 0..dim {
                let target = (1.0 - t) * key_c[k][c][d] + t * key_c[k + 1][c][d];
                x[nd * a + d] += target - cur[c][d];
            }
        }
    }
}

/// Double the steps (§3.3): the old frames are kept and a frame is inserted at each
/// midpoint in time, placed by 4-point (cubic) interpolation within its key segment
/// (3-point at the segment ends). On a rotating limb the straight average of two frames
/// cuts the chord and shrinks the limb; the cubic midpoint follows the arc, which starts
/// Newton closer to the next optimum (4 instead of 7 iterations on the bar at 64 steps).
pub fn insert_midpoints(path: &Path, n_keys: usize) -> Path {
    let old = (path.n_frames - 1) / (n_keys - 1);
    let m = path.frame_len();
    let n_frames = frame_count(n_keys, 2 * old);
    let mut coords = vec![0.0; m * n_frames];
    for f in 0..path.n_frames {
        coords[2 * f * m..(2 * f + 1) * m].copy_from_slice(path.frame(f));
    }
    for k in 0..n_keys - 1 {
        for j in 0..old {
            let f = k * old + j;
            let out = &mut coords[(2 * f + 1) * m..(2 * f + 2) * m];
            let (a, b) = (path.frame(f), path.frame(f + 1));
            if old == 1 {
                for c in 0..m {
                    out[c] = 0.5 * (a[c] + b[c]);
                }
            } else if j == 0 {
                let c2 = path.frame(f + 2);
                for c in 0..m {
                    out[c] = (3.0 * a[c] + 6.0 * b[c] - c2[c]) / 8.0;
                }
            } else if j == old - 1 {
                let z = path.frame(f - 1);
                for c in 0..m {
                    out[c] = (-z[c] + 6.0 * a[c] + 3.0 * b[c]) / 8.0;
                }
            } else {
                let (z, c2) = (path.frame(f - 1), path.frame(f + 2));
                for c in 0..m {
                    out[c] = (-z[c] + 9.0 * a[c] + 9.0 * b[c] - c2[c]) / 16.0;
                }
            }
        }
    }
    Path { n_nodes: path.n_nodes, n_frames, coords }
}
