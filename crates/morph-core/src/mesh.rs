//! Quad meshes: connectivity shared by every key shape (§3.1).

use crate::element::ElementKind;

/// Counter-clockwise quads over `n_nodes` nodes; every configuration of the mesh is a flat
/// coordinate vector `x` with node `a` at `x[nd·a .. nd·(a+1)]`, nd = `kind.node_dofs()`
/// (plane: x, y; shell: x, y, z, then the director dx, dy, dz).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub quads: Vec<[usize; 4]>,
    pub n_nodes: usize,
    /// The element: plane quads (2 coordinates per node) or shells (6 per node).
    pub kind: ElementKind,
}

impl Mesh {
    /// A plane (2D) mesh.
    pub fn plane(quads: Vec<[usize; 4]>, n_nodes: usize) -> Mesh {
        Mesh { quads, n_nodes, kind: ElementKind::Plane }
    }

    /// A shell (3D) mesh.
    pub fn shell(quads: Vec<[usize; 4]>, n_nodes: usize) -> Mesh {
        Mesh { quads, n_nodes, kind: ElementKind::Shell }
    }

    /// Coordinates per node (see [`ElementKind::node_dofs`]).
    #[inline]
    pub fn node_dofs(&self) -> usize {
        self.kind.node_dofs()
    }

    /// Quad `q`'s coordinates in configuration `x`, node-major, into `out`
    /// (`kind.element_dofs()` values).
    #[inline]
    pub fn gather(&self, x: &[f64], q: usize, out: &mut [f64]) {
        let nd = self.node_dofs();
        for (k, &a) in self.quads[q].iter().enumerate() {
            out[nd * k..nd * (k + 1)].copy_from_slice(&x[nd * a..nd * (a + 1)]);
        }
    }

    /// The eight coordinates of quad `q` in configuration `x`, node-major.
    #[inline]
    pub fn element_coords(&self, x: &[f64], q: usize) -> [f64; 8] {
        let mut out = [0.0; 8];
        for (k, &a) in self.quads[q].iter().enumerate() {
            out[2 * k] = x[2 * a];
            out[2 * k + 1] = x[2 * a + 1];
        }
        out
    }

    /// Connected components (quads sharing a node are connected): a component label per
    /// node, and the number of components. Each component has its own translation null
    /// direction in the path energy, hence its own gauge.
    pub fn components(&self) -> (Vec<usize>, usize) {
        let mut parent: Vec<usize> = (0..self.n_nodes).collect();
        fn find(p: &mut [usize], mut a: usize) -> usize {
            while p[a] != a {
                p[a] = p[p[a]];
                a = p[a];
            }
            a
        }
        for q in &self.quads {
            for k in 1..4 {
                let (ra, rb) = (find(&mut parent, q[0]), find(&mut parent, q[k]));
                if ra != rb {
                    parent[ra] = rb;
                }
            }
        }
        let mut label = vec![usize::MAX; self.n_nodes];
        let mut root_label = vec![usize::MAX; self.n_nodes];
        let mut count = 0;
        for (a, l) in label.iter_mut().enumerate() {
            let r = find(&mut parent, a);
            if root_label[r] == usize::MAX {
                root_label[r] = count;
                count += 1;
            }
            *l = root_label[r];
        }
        (label, count)
    }

    /// Boundary edges (used by exactly one quad), each as (a, b) in the quad's
    /// counter-clockwise order, so the outward normal is on the right of a → b.
    pub fn boundary_edges(&self) -> Vec<(usize, usize)> {
        use std::collections::HashMap;
        let mut count: HashMap<(usize, usize), usize> = HashMap::new();
        for q in &self.quads {
            for k in 0..4 {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        let mut out = Vec::new();
        for q in &self.quads {
            for k in 0..4 {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                if count[&(a.min(b), a.max(b))] == 1 {
                    out.push((a, b));
                }
            }
        }
        out
    }

    /// Split every quad into four (edge midpoints and the centre, on every configuration
    /// in `configs`), keeping counter-clockwise order. Midpoints of shared edges are
    /// shared. Returns the refined mesh and configurations.
    pub fn refine(&self, configs: &[Vec<f64>]) -> (Mesh, Vec<Vec<f64>>) {
        use std::collections::HashMap;
        let mut out: Vec<Vec<f64>> = configs.to_vec();
        let mut n = self.n_nodes;
        let mut mids: HashMap<(usize, usize), usize> = HashMap::new();
        let mut quads = Vec::with_capacity(4 * self.quads.len());
        let nd = self.node_dofs();
        let add = |pts: &[usize], out: &mut Vec<Vec<f64>>, n: &mut usize| {
            for (x, c) in out.iter_mut().zip(configs) {
                for d in 0..nd {
                    let v = pts.iter().map(|&a| c[nd * a + d]).sum::<f64>() / pts.len() as f64;
                    x.push(v);
                }
            }
            *n += 1;
            *n - 1
        };
        for q in &self.quads {
            let mut m = [0usize; 4];
            for k in 0..4 {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                let key = (a.min(b), a.max(b));
                m[k] = match mids.get(&key) {
                    Some(&i) => i,
                    None => {
                        let i = add(&[a, b], &mut out, &mut n);
                        mids.insert(key, i);
                        i
                    }
                };
            }
            // The bilinear centre is the mean of the four corners.
            let c = add(&q[..], &mut out, &mut n);
            quads.push([q[0], m[0], c, m[3]]);
            quads.push([m[0], q[1], m[1], c]);
            quads.push([c, m[1], q[2], m[2]]);
            quads.push([m[3], c, m[2], q[3]]);
        }
        (Mesh { quads, n_nodes: n, kind: self.kind }, out)
    }
}
