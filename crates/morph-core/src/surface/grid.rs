//! The sample grid over all shell patches: (k+1)×(k+1) samples per quad in (ξ, η), with
//! the samples on shared edges and corners merged into one vertex, and its triangles.

use crate::error::MorphError;
use crate::quad::shape_functions;
use std::collections::HashMap;

/// Sample grid of a quad surface mesh at resolution k (see the [module docs](super)).
///
/// Vertex numbering: the mesh nodes first (vertex a = node a), then k − 1 samples per
/// mesh edge (edges in order of first appearance, samples from the lower to the higher
/// node index), then (k − 1)² interior samples per quad (row-major in (ξ, η)).
#[derive(Clone, Debug)]
pub struct PatchGrid {
    pub resolution: usize,
    pub n_nodes: usize,
    /// Per vertex: the owner quad's four nodes and their shape-function weights at the
    /// vertex's (ξ, η) in that quad (the first quad that has the vertex).
    pub(crate) nodes: Vec<[u32; 4]>,
    pub(crate) weights: Vec<[f64; 4]>,
    /// Per vertex: the owner quad.
    pub(crate) owner: Vec<u32>,
    /// Per quad, the (k+1)² vertex ids of its samples, index j·(k+1) + i for (ξᵢ, ηⱼ).
    pub(crate) quad_vertices: Vec<u32>,
    /// Two triangles per grid cell, counter-clockwise like the quads; quad q's
    /// triangles are 2k²·q .. 2k²·(q+1).
    pub triangles: Vec<[u32; 3]>,
    /// Grid neighbours of every vertex (CSR): `adj[adj_start[v]..adj_start[v + 1]]`.
    pub(crate) adj_start: Vec<u32>,
    pub(crate) adj: Vec<u32>,
}

/// ξᵢ = −1 + 2i/k.
#[inline]
pub fn sample_coord(k: usize, i: usize) -> f64 {
    -1.0 + 2.0 * i as f64 / k as f64
}

impl PatchGrid {
    /// Check the quads (`EmptyMesh`, `IndexOutOfRange`, `RepeatedNode`, `UnusedNode`) and
    /// number the grid.
    pub fn new(quads: &[[usize; 4]], n_nodes: usize, k: usize) -> Result<PatchGrid, MorphError> {
        if quads.is_empty() {
            return Err(MorphError::EmptyMesh);
        }
        let mut used = vec![false; n_nodes];
        for (qi, q) in quads.iter().enumerate() {
            for (a, &n) in q.iter().enumerate() {
                if n >= n_nodes {
                    return Err(MorphError::IndexOutOfRange { quad: qi, node: n, n_nodes });
                }
                if q[..a].contains(&n) {
                    return Err(MorphError::RepeatedNode { quad: qi, node: n });
                }
                used[n] = true;
            }
        }
        if let Some(n) = used.iter().position(|u| !u) {
            return Err(MorphError::UnusedNode { node: n });
        }
        let per = k + 1;
        let inner = k.saturating_sub(1);
        let mut edges: HashMap<(usize, usize), usize> = HashMap::new();
        let mut n_edges = 0usize;
        for q in quads {
            for e in 0..4 {
                let (a, b) = (q[e], q[(e + 1) % 4]);
                edges.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    n_edges += 1;
                    n_edges - 1
                });
            }
        }
        let edge_base = n_nodes;
        let quad_base = edge_base + n_edges * inner;
        let n_vertices = quad_base + quads.len() * inner * inner;
        let mut nodes = vec![[0u32; 4]; n_vertices];
        let mut weights = vec![[0.0; 4]; n_vertices];
        let mut owner = vec![u32::MAX; n_vertices];
        let mut quad_vertices = vec![0u32; quads.len() * per * per];
        // Sample m (1..k−1) of the edge from node a (at m = 0) to node b (at m = k).
        let edge_vertex = |a: usize, b: usize, m: usize| -> u32 {
            let e = edges[&(a.min(b), a.max(b))];
            let slot = if a < b { m - 1 } else { k - m - 1 };
            (edge_base + e * inner + slot) as u32
        };
        for (qi, q) in quads.iter().enumerate() {
            for j in 0..per {
                for i in 0..per {
                    let v = match (i, j) {
                        (0, 0) => q[0] as u32,
                        (i, 0) if i == k => q[1] as u32,
                        (i, j) if i == k && j == k => q[2] as u32,
                        (0, j) if j == k => q[3] as u32,
                        (i, 0) => edge_vertex(q[0], q[1], i),
                        (i, j) if j == k => edge_vertex(q[3], q[2], i),
                        (0, j) => edge_vertex(q[0], q[3], j),
                        (i, j) if i == k => edge_vertex(q[1], q[2], j),
                        (i, j) => (quad_base + qi * inner * inner + (j - 1) * inner + (i - 1)) as u32,
                    };
                    quad_vertices[qi * per * per + j * per + i] = v;
                    let vu = v as usize;
                    if owner[vu] == u32::MAX {
                        owner[vu] = qi as u32;
                        nodes[vu] = q.map(|n| n as u32);
                        let mut w = shape_functions(sample_coord(k, i), sample_coord(k, j));
                        // Exact weights on edges and corners, so shared samples agree.
                        for c in w.iter_mut() {
                            if c.abs() < 1e-15 {
                                *c = 0.0;
                            }
                        }
                        weights[vu] = w;
                    }
                }
            }
        }
        let mut triangles = Vec::with_capacity(quads.len() * 2 * k * k);
        let mut nb: Vec<Vec<u32>> = vec![Vec::new(); n_vertices];
        for qi in 0..quads.len() {
            let qv = &quad_vertices[qi * per * per..(qi + 1) * per * per];
            for j in 0..k {
                for i in 0..k {
                    let v00 = qv[j * per + i];
                    let v10 = qv[j * per + i + 1];
                    let v11 = qv[(j + 1) * per + i + 1];
                    let v01 = qv[(j + 1) * per + i];
                    triangles.push([v00, v10, v11]);
                    triangles.push([v00, v11, v01]);
                    for (a, b) in [(v00, v10), (v10, v11), (v11, v01), (v01, v00)] {
                        nb[a as usize].push(b);
                        nb[b as usize].push(a);
                    }
                }
            }
        }
        let mut adj_start = Vec::with_capacity(n_vertices + 1);
        let mut adj = Vec::new();
        adj_start.push(0);
        for mut l in nb {
            l.sort_unstable();
            l.dedup();
            adj.extend_from_slice(&l);
            adj_start.push(adj.len() as u32);
        }
        Ok(PatchGrid { resolution: k, n_nodes, nodes, weights, owner, quad_vertices, triangles, adj_start, adj })
    }

    /// The vertex of sample (ξᵢ, ηⱼ) of quad q.
    pub fn quad_vertex(&self, q: usize, i: usize, j: usize) -> u32 {
        let per = self.resolution + 1;
        self.quad_vertices[q * per * per + j * per + i]
    }

    /// The quad that owns vertex v (whose patch gives its point, normal and reach).
    pub fn owner(&self, v: usize) -> usize {
        self.owner[v] as usize
    }

    /// Merged grid vertices.
    pub fn n_vertices(&self) -> usize {
        self.nodes.len()
    }

    pub(crate) fn neighbours(&self, v: usize) -> &[u32] {
        &self.adj[self.adj_start[v] as usize..self.adj_start[v + 1] as usize]
    }

    /// The patch point p = Σ Nₐ xₐ and the unit normal n = normalise(Σ Nₐ dₐ) of vertex v
    /// in configuration (x, d) (x, y, z per node); n = 0 where the interpolated director
    /// vanishes.
    #[inline]
    pub fn frame(&self, x: &[f64], d: &[f64], v: usize) -> ([f64; 3], [f64; 3]) {
        let (nd, w) = (&self.nodes[v], &self.weights[v]);
        let mut p = [0.0; 3];
        let mut n = [0.0; 3];
        for a in 0..4 {
            if w[a] == 0.0 {
                continue;
            }
            let b = 3 * nd[a] as usize;
            for c in 0..3 {
                p[c] += w[a] * x[b + c];
                n[c] += w[a] * d[b + c];
            }
        }
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len > 1e-300 {
            n.iter_mut().for_each(|c| *c /= len);
        } else {
            n = [0.0; 3];
        }
        (p, n)
    }

    /// The rebuilt surface: vertex v at p + s·n with s = `values[v]` (x, y, z per vertex).
    pub fn rebuild(&self, x: &[f64], d: &[f64], values: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(3 * self.n_vertices());
        for (v, &s) in values.iter().enumerate().take(self.n_vertices()) {
            let (p, n) = self.frame(x, d, v);
            out.extend_from_slice(&[p[0] + s * n[0], p[1] + s * n[1], p[2] + s * n[2]]);
        }
        out
    }
}
