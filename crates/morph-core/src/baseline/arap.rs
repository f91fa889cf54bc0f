//! ARAP interpolation (Alexa, Cohen-Or, Levin 2000, *As-rigid-as-possible shape
//! interpolation*) for quad meshes: a baseline path and an initial guess for the optimiser.
//!
//! Per key segment (key k → key k+1):
//!
//! 1. Every quad `[a, b, c, d]` is split into all four triangles of both diagonals,
//!    `abc, acd, abd, bcd`, so the result does not depend on a diagonal choice. Triangles
//!    that are degenerate in the source key (area ≤ 1e-12 of their squared edge lengths)
//!    are skipped; valid quads have none.
//! 2. Each triangle's affine map A (source → target) is polar-decomposed in closed form,
//!    A = R(θ) S with θ = atan2(A₁₀ − A₀₁, A₀₀ + A₁₁) and S = R(−θ) A symmetric (positive
//!    definite whenever det A > 0), and interpolated as A(t) = R(tθ) ((1−t) I + t S).
//! 3. The angles are made consistent: over the triangle adjacency (triangles sharing a
//!    node) a BFS from a seed triangle — the first triangle of each connected set, its θ in
//!    (−π, π] — moves each triangle's θ by a multiple of 2π to lie within π of the triangle
//!    it was reached from. An exact 180° rigid rotation therefore turns every triangle the
//!    same way and the interpolation stays rigid instead of collapsing.
//! 4. The frame at t minimises Σ area · ‖B(V) − A(t)‖²_F, B(V) being the affine map from the
//!    source triangle to the triangle with the unknown vertices. x and y decouple and share
//!    one matrix (a cotangent Laplacian), which depends only on the source key: it is
//!    factored once per segment and connected component (sparse Cholesky, faer).
//! 5. Gauge, per connected component ([`Mesh::components`]): pinned nodes are held on the
//!    straight line between their key positions (constant speed) and eliminated; a
//!    component without a pin is translated so that its node centroid (plain mean) is the
//!    blend (1−t) c_k + t c_{k+1} of the keys' centroids.
//!
//! Frames at keys are copies of the keys, bit for bit. Nodes in no quad move on the linear
//! blend.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};
use nalgebra::{Matrix2, Rotation2, Vector2};

use crate::mesh::Mesh;
use crate::path::Path;

/// Relative threshold below which a source triangle counts as degenerate.
const TRI_EPS: f64 = 1e-12;

/// ARAP interpolation through all keys: `steps` frame intervals per key segment; key k is frame k*steps exactly.
/// `keys[k]` is a flat coordinate vector (node a at `[2a]`, `[2a+1]`), all of length 2*mesh.n_nodes.
/// `pins`: nodes that must instead move on the straight line between their key positions at constant speed (may be empty).
///
/// The path has `(keys.len() − 1)·steps + 1` frames. Degenerate requests do not panic:
/// no keys gives an empty path, one key or `steps == 0` a single frame (the first key).
///
/// # Panics
/// If a key's length is not `2·mesh.n_nodes`, or a pin or quad node is not below
/// `mesh.n_nodes` (malformed input).
pub fn arap_path(mesh: &Mesh, keys: &[Vec<f64>], steps: usize, pins: &[usize]) -> Path {
    let n = mesh.n_nodes;
    let m = 2 * n;
    for (k, key) in keys.iter().enumerate() {
        assert_eq!(key.len(), m, "arap_path: key {k} has {} coordinates, the mesh has {n} nodes", key.len());
    }
    let mut pinned = vec![false; n];
    for &p in pins {
        assert!(p < n, "arap_path: pin {p} is not a node (n_nodes = {n})");
        pinned[p] = true;
    }
    for q in &mesh.quads {
        for &a in q {
            assert!(a < n, "arap_path: quad node {a} is not below n_nodes = {n}");
        }
    }
    if keys.is_empty() {
        return Path { n_nodes: n, n_frames: 0, coords: Vec::new() };
    }
    if keys.len() == 1 || steps == 0 {
        return Path { n_nodes: n, n_frames: 1, coords: keys[0].clone() };
    }

    let n_frames = (keys.len() - 1) * steps + 1;
    let mut coords = vec![0.0; n_frames * m];
    let topo = Topology::new(mesh, pinned);
    for k in 0..keys.len() - 1 {
        let out = &mut coords[k * steps * m..(k + 1) * steps * m];
        topo.segment(&keys[k], &keys[k + 1], steps, out);
    }
    coords[(n_frames - 1) * m..].copy_from_slice(&keys[keys.len() - 1]);
    Path { n_nodes: n, n_frames, coords }
}

/// Key-independent structure: the triangles, the components and the pins.
struct Topology {
    n: usize,
    /// All four triangles of every quad (both diagonals), counter-clockwise.
    tris: Vec<[usize; 3]>,
    /// Component label per node, and the nodes of each component.
    label: Vec<usize>,
    comp_nodes: Vec<Vec<usize>>,
    pinned: Vec<bool>,
}

/// One usable triangle of a segment.
struct Tri {
    v: [usize; 3],
    /// Source area (the least-squares weight).
    w: f64,
    /// B(V) = Σᵢ vᵢ ⊗ gᵢ: gradients of the source triangle's linear shape functions.
    g: [[f64; 2]; 3],
    /// Rotation angle of the polar decomposition, on the consistent branch.
    theta: f64,
    /// The symmetric factor S.
    s: Matrix2<f64>,
}

/// How a component's nodes are obtained in a segment.
enum CompSolve {
    /// Every node on its linear blend (no usable triangle, or a singular system).
    Blend,
    Solve {
        /// The factored normal-equations matrix over the unknown nodes.
        chol: Llt<usize, f64>,
        /// Unknown nodes in local order.
        unknown: Vec<usize>,
        /// Indices into the segment's triangles of this component's triangles.
        tris: Vec<usize>,
        /// Pin-free component: the nodes translated to the blended centroid afterwards
        /// (the unknowns and the anchor); empty if the component has a pin.
        gauge: Vec<usize>,
    },
}

impl Topology {
    fn new(mesh: &Mesh, pinned: Vec<bool>) -> Self {
        let mut tris = Vec::with_capacity(4 * mesh.quads.len());
        for &[a, b, c, d] in &mesh.quads {
            tris.push([a, b, c]);
            tris.push([a, c, d]);
            tris.push([a, b, d]);
            tris.push([b, c, d]);
        }
        let (label, n_comp) = mesh.components();
        let mut comp_nodes = vec![Vec::new(); n_comp];
        for (a, &l) in label.iter().enumerate() {
            comp_nodes[l].push(a);
        }
        Topology { n: mesh.n_nodes, tris, label, comp_nodes, pinned }
    }

    /// Frames t = s/steps, s = 0..steps (the end key excluded), into `out`.
    fn segment(&self, src: &[f64], dst: &[f64], steps: usize, out: &mut [f64]) {
        let n = self.n;
        let m = 2 * n;
        out[..m].copy_from_slice(src);
        if steps < 2 {
            return;
        }

        let tris = self.segment_triangles(src, dst);
        let solves = self.factor(&tris);

        // Local index of each unknown node; usize::MAX for fixed (blended) nodes.
        let mut loc = vec![usize::MAX; n];
        for cs in &solves {
            if let CompSolve::Solve { unknown, .. } = cs {
                for (i, &a) in unknown.iter().enumerate() {
                    loc[a] = i;
                }
            }
        }

        for s in 1..steps {
            let t = s as f64 / steps as f64;
            let x = &mut out[s * m..(s + 1) * m];
            // The linear blend everywhere first: it gives the fixed nodes (pins, anchors);
            // the unknowns are overwritten.
            for i in 0..m {
                x[i] = (1.0 - t) * src[i] + t * dst[i];
            }
            for (c, cs) in solves.iter().enumerate() {
                let CompSolve::Solve { chol, unknown, tris: ctris, gauge } = cs else {
                    continue;
                };
                let mut rhs = Mat::<f64>::zeros(unknown.len(), 2);
                for &ti in ctris {
                    let tr = &tris[ti];
                    let a = interpolated_map(tr.theta, &tr.s, t);
                    for i in 0..3 {
                        let li = loc[tr.v[i]];
                        if li == usize::MAX {
                            continue;
                        }
                        let gi = tr.g[i];
                        let agi = a * Vector2::from(gi);
                        for r in 0..2 {
                            rhs[(li, r)] += tr.w * agi[r];
                        }
                        for j in 0..3 {
                            let vj = tr.v[j];
                            if loc[vj] != usize::MAX {
                                continue;
                            }
                            let gj = tr.g[j];
                            let mij = tr.w * (gi[0] * gj[0] + gi[1] * gj[1]);
                            for r in 0..2 {
                                rhs[(li, r)] -= mij * x[2 * vj + r];
                            }
                        }
                    }
                }
                chol.solve_in_place(rhs.as_mut());
                let sol = rhs;
                if !(0..unknown.len()).all(|i| sol[(i, 0)].is_finite() && sol[(i, 1)].is_finite()) {
                    continue; // keep the linear blend for this component
                }
                for (i, &a) in unknown.iter().enumerate() {
                    x[2 * a] = sol[(i, 0)];
                    x[2 * a + 1] = sol[(i, 1)];
                }
                if !gauge.is_empty() {
                    self.apply_gauge(c, gauge, src, dst, t, x);
                }
            }
        }
    }

    /// The usable triangles of a segment with their maps' polar decompositions, angles on
    /// a consistent branch.
    fn segment_triangles(&self, src: &[f64], dst: &[f64]) -> Vec<Tri> {
        let mut tris = Vec::with_capacity(self.tris.len());
        for &v in &self.tris {
            let Some((w, g)) = source_triangle(src, v) else {
                continue;
            };
            // A = Σᵢ qᵢ ⊗ gᵢ: the affine map's linear part onto the target triangle.
            let mut a = Matrix2::zeros();
            for i in 0..3 {
                a += Vector2::new(dst[2 * v[i]], dst[2 * v[i] + 1]) * Vector2::from(g[i]).transpose();
            }
            let (theta, s) = polar(&a);
            tris.push(Tri { v, w, g, theta, s });
        }
        consistent_angles(self.n, &mut tris);
        tris
    }

    /// Per component: the gauge, the unknowns, and the factored normal equations.
    fn factor(&self, tris: &[Tri]) -> Vec<CompSolve> {
        let n_comp = self.comp_nodes.len();
        let mut comp_tris = vec![Vec::new(); n_comp];
        let mut has_tri = vec![false; self.n];
        for (ti, tr) in tris.iter().enumerate() {
            comp_tris[self.label[tr.v[0]]].push(ti);
            for &a in &tr.v {
                has_tri[a] = true;
            }
        }
        let mut loc = vec![usize::MAX; self.n];
        let mut out = Vec::with_capacity(n_comp);
        for (c, ctris) in comp_tris.into_iter().enumerate() {
            if ctris.is_empty() {
                out.push(CompSolve::Blend);
                continue;
            }
            let nodes = &self.comp_nodes[c];
            let has_pin = nodes.iter().any(|&a| has_tri[a] && self.pinned[a]);
            // A pin-free component is anchored at its first node (held on the blend while
            // solving, then the whole component is translated).
            let anchor = if has_pin { None } else { nodes.iter().copied().find(|&a| has_tri[a]) };
            let unknown: Vec<usize> =
                nodes.iter().copied().filter(|&a| has_tri[a] && !self.pinned[a] && Some(a) != anchor).collect();
            if unknown.is_empty() {
                out.push(CompSolve::Blend);
                continue;
            }
            for (i, &a) in unknown.iter().enumerate() {
                loc[a] = i;
            }
            let k = unknown.len();
            // Lower triangle of the normal-equations matrix (duplicates are summed).
            let mut entries = Vec::with_capacity(6 * ctris.len());
            for &ti in &ctris {
                let tr = &tris[ti];
                for i in 0..3 {
                    let li = loc[tr.v[i]];
                    if li == usize::MAX {
                        continue;
                    }
                    for j in 0..3 {
                        let lj = loc[tr.v[j]];
                        if lj == usize::MAX || lj > li {
                            continue;
                        }
                        let (gi, gj) = (tr.g[i], tr.g[j]);
                        entries.push(Triplet::new(li, lj, tr.w * (gi[0] * gj[0] + gi[1] * gj[1])));
                    }
                }
            }
            for &a in &unknown {
                loc[a] = usize::MAX;
            }
            let chol = SparseColMat::<usize, f64>::try_new_from_triplets(k, k, &entries)
                .ok()
                .and_then(|l| l.sp_cholesky(Side::Lower).ok());
            match chol {
                Some(chol) => {
                    let gauge = match anchor {
                        Some(a) => unknown.iter().copied().chain(Some(a)).collect(),
                        None => Vec::new(),
                    };
                    out.push(CompSolve::Solve { chol, unknown, tris: ctris, gauge });
                }
                None => out.push(CompSolve::Blend),
            }
        }
        out
    }

    /// Translate the `moving` nodes of component `c` so that the component's node
    /// centroid is the blend of the keys' centroids.
    fn apply_gauge(&self, c: usize, moving: &[usize], src: &[f64], dst: &[f64], t: f64, x: &mut [f64]) {
        let mut diff = [0.0; 2];
        for &a in &self.comp_nodes[c] {
            for (r, d) in diff.iter_mut().enumerate() {
                let i = 2 * a + r;
                *d += ((1.0 - t) * src[i] + t * dst[i]) - x[i];
            }
        }
        // For valid input `moving` is the whole component.
        let shift = [diff[0] / moving.len() as f64, diff[1] / moving.len() as f64];
        for &a in moving {
            x[2 * a] += shift[0];
            x[2 * a + 1] += shift[1];
        }
    }
}

/// Source triangle `v` of configuration `x`: its area and the gradients gᵢ of its linear
/// shape functions (B(V) = Σᵢ vᵢ ⊗ gᵢ), or None if it is degenerate.
fn source_triangle(x: &[f64], v: [usize; 3]) -> Option<(f64, [[f64; 2]; 3])> {
    let p = |k: usize| [x[2 * v[k]], x[2 * v[k] + 1]];
    let (p0, p1, p2) = (p(0), p(1), p(2));
    let e1 = [p1[0] - p0[0], p1[1] - p0[1]];
    let e2 = [p2[0] - p0[0], p2[1] - p0[1]];
    let det = e1[0] * e2[1] - e2[0] * e1[1];
    let scale = e1[0] * e1[0] + e1[1] * e1[1] + e2[0] * e2[0] + e2[1] * e2[1];
    if !det.is_finite() || det.abs() <= TRI_EPS * scale {
        return None;
    }
    // E = [e1 e2], E⁻¹ = [[e2y, −e2x], [−e1y, e1x]] / det; g₁, g₂ are its rows, g₀ = −g₁ − g₂.
    let g1 = [e2[1] / det, -e2[0] / det];
    let g2 = [-e1[1] / det, e1[0] / det];
    let g0 = [-g1[0] - g2[0], -g1[1] - g2[1]];
    Some((0.5 * det.abs(), [g0, g1, g2]))
}

/// Put every triangle's angle on a branch within π of the triangle it is reached from,
/// by BFS over triangles sharing a node; each BFS seed keeps its angle in (−π, π].
fn consistent_angles(n: usize, tris: &mut [Tri]) {
    use std::collections::VecDeque;
    use std::f64::consts::PI;
    let mut at_node: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (ti, tr) in tris.iter().enumerate() {
        for &a in &tr.v {
            at_node[a].push(ti);
        }
    }
    let mut seen = vec![false; tris.len()];
    let mut queue = VecDeque::new();
    for seed in 0..tris.len() {
        if seen[seed] {
            continue;
        }
        seen[seed] = true;
        if tris[seed].theta <= -PI {
            tris[seed].theta += 2.0 * PI;
        }
        queue.push_back(seed);
        while let Some(ti) = queue.pop_front() {
            let parent = tris[ti].theta;
            let v = tris[ti].v;
            for a in v {
                for &tj in &at_node[a] {
                    if seen[tj] {
                        continue;
                    }
                    seen[tj] = true;
                    let raw = tris[tj].theta;
                    tris[tj].theta = raw + 2.0 * PI * ((parent - raw) / (2.0 * PI)).round();
                    queue.push_back(tj);
                }
            }
        }
    }
}

/// A(t) = R(tθ) ((1−t) I + t S).
fn interpolated_map(theta: f64, s: &Matrix2<f64>, t: f64) -> Matrix2<f64> {
    Rotation2::new(t * theta) * (Matrix2::identity() * (1.0 - t) + s * t)
}

/// Closed-form 2×2 polar decomposition A = R(θ) S, S symmetric with non-negative trace:
/// θ ∈ [−π, π] and S = R(−θ) A (symmetrised against round-off).
fn polar(a: &Matrix2<f64>) -> (f64, Matrix2<f64>) {
    let theta = (a[(1, 0)] - a[(0, 1)]).atan2(a[(0, 0)] + a[(1, 1)]);
    let s = Rotation2::new(theta).inverse() * a;
    (theta, (s + s.transpose()) * 0.5)
}
