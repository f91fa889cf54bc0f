//! A bounding-volume hierarchy over a triangle soup: line crossings (the elevation rays)
//! and closest points (coverage checks, Hausdorff distances).

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Relative tolerance on the barycentric coordinates of a crossing, so a line through a
/// shared edge or vertex of two fine triangles is not lost between them (it may then be
/// reported by both; callers take the nearest crossing, so the duplicate is harmless).
const BARY_EPS: f64 = 1e-9;
/// Largest triangle count of a leaf.
const LEAF: usize = 4;

#[derive(Clone, Debug)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    /// Leaf: first index into `order`; inner: index of the left child (the right is `start + 1`).
    start: u32,
    /// Triangles of a leaf; 0 for an inner node.
    count: u32,
}

/// A BVH (median split on the longest axis of the centroids, ≤ 4 triangles per leaf).
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    order: Vec<u32>,
    tris: Vec<[V3; 3]>,
}

/// One crossing of a line with a triangle: the line parameter `s` and the triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub s: f64,
    pub triangle: u32,
}

impl Bvh {
    /// Build over the triangles of `positions` (x, y, z per vertex); indices must be in range.
    pub fn new(positions: &[f64], triangles: &[[u32; 3]]) -> Bvh {
        let v = |i: u32| {
            let i = i as usize;
            V3::new(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2])
        };
        let tris: Vec<[V3; 3]> = triangles.iter().map(|t| [v(t[0]), v(t[1]), v(t[2])]).collect();
        let cent: Vec<V3> = tris.iter().map(|t| (t[0] + t[1] + t[2]) / 3.0).collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = vec![Node { lo: [0.0; 3], hi: [0.0; 3], start: 0, count: 0 }];
        // Iterative build: (node, range).
        let mut stack = vec![(0usize, 0usize, tris.len())];
        while let Some((ni, a, b)) = stack.pop() {
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            let (mut clo, mut chi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for &t in &order[a..b] {
                for p in &tris[t as usize] {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
                let c = cent[t as usize];
                for k in 0..3 {
                    clo[k] = clo[k].min(c[k]);
                    chi[k] = chi[k].max(c[k]);
                }
            }
            nodes[ni].lo = lo;
            nodes[ni].hi = hi;
            if b - a <= LEAF {
                nodes[ni].start = a as u32;
                nodes[ni].count = (b - a) as u32;
                continue;
            }
            let axis = (0..3).max_by(|&i, &j| (chi[i] - clo[i]).total_cmp(&(chi[j] - clo[j]))).unwrap_or(0);
            let mid = (a + b) / 2;
            order[a..b]
                .select_nth_unstable_by(mid - a, |&i, &j| cent[i as usize][axis].total_cmp(&cent[j as usize][axis]));
            let left = nodes.len();
            nodes.push(Node { lo: [0.0; 3], hi: [0.0; 3], start: 0, count: 0 });
            nodes.push(Node { lo: [0.0; 3], hi: [0.0; 3], start: 0, count: 0 });
            nodes[ni].start = left as u32;
            nodes[ni].count = 0;
            stack.push((left, a, mid));
            stack.push((left + 1, mid, b));
        }
        Bvh { nodes, order, tris }
    }

    /// Triangles in the tree.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Every crossing of the line o + s·d with s ∈ [s_min, s_max], in no particular order.
    pub fn crossings(&self, o: [f64; 3], d: [f64; 3], s_min: f64, s_max: f64, out: &mut Vec<Crossing>) {
        out.clear();
        if self.tris.is_empty() {
            return;
        }
        let (ov, dv) = (V3::from(o), V3::from(d));
        let mut stack = vec![0usize];
        while let Some(ni) = stack.pop() {
            let n = &self.nodes[ni];
            if !slab(n, o, d, s_min, s_max) {
                continue;
            }
            if n.count == 0 {
                stack.push(n.start as usize);
                stack.push(n.start as usize + 1);
                continue;
            }
            for &t in &self.order[n.start as usize..(n.start + n.count) as usize] {
                if let Some(s) = intersect(&self.tris[t as usize], &ov, &dv) {
                    if s >= s_min && s <= s_max {
                        out.push(Crossing { s, triangle: t });
                    }
                }
            }
        }
    }

    /// The closest point of the surface to `p`: (distance, point, triangle). `None` when empty.
    pub fn closest(&self, p: [f64; 3]) -> Option<(f64, [f64; 3], u32)> {
        self.closest_within(p, f64::INFINITY)
    }

    /// [`Bvh::closest`] among points closer than `bound`.
    pub fn closest_within(&self, p: [f64; 3], bound: f64) -> Option<(f64, [f64; 3], u32)> {
        let mut best: Option<(f64, [f64; 3], u32)> = None;
        let mut best_d2 = bound * bound;
        let pv = V3::from(p);
        let mut stack = vec![0usize];
        if self.tris.is_empty() {
            return None;
        }
        while let Some(ni) = stack.pop() {
            let n = &self.nodes[ni];
            if box_dist2(n, p) >= best_d2 {
                continue;
            }
            if n.count == 0 {
                let (l, r) = (n.start as usize, n.start as usize + 1);
                // Visit the nearer child first (pushed last).
                if box_dist2(&self.nodes[l], p) < box_dist2(&self.nodes[r], p) {
                    stack.push(r);
                    stack.push(l);
                } else {
                    stack.push(l);
                    stack.push(r);
                }
                continue;
            }
            for &t in &self.order[n.start as usize..(n.start + n.count) as usize] {
                let q = closest_point(&pv, &self.tris[t as usize]);
                let d2 = (q - pv).norm_squared();
                if d2 < best_d2 {
                    best_d2 = d2;
                    best = Some((d2.sqrt(), q.into(), t));
                }
            }
        }
        best
    }
}

fn slab(n: &Node, o: [f64; 3], d: [f64; 3], s_min: f64, s_max: f64) -> bool {
    let (mut t0, mut t1) = (s_min, s_max);
    for k in 0..3 {
        if d[k].abs() < 1e-300 {
            if o[k] < n.lo[k] || o[k] > n.hi[k] {
                return false;
            }
            continue;
        }
        let inv = 1.0 / d[k];
        let (mut a, mut b) = ((n.lo[k] - o[k]) * inv, (n.hi[k] - o[k]) * inv);
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        // Widen slightly so a line grazing a flat box (a planar fine surface) is kept.
        let pad = 1e-12 * (1.0 + a.abs().max(b.abs()));
        t0 = t0.max(a - pad);
        t1 = t1.min(b + pad);
        if t0 > t1 {
            return false;
        }
    }
    true
}

fn box_dist2(n: &Node, p: [f64; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let e = (n.lo[k] - p[k]).max(0.0).max(p[k] - n.hi[k]);
            e * e
        })
        .sum()
}

/// Möller–Trumbore: the line parameter of the crossing with triangle `t`, if any
/// (barycentrics within [`BARY_EPS`] of the triangle; lines in the triangle's plane miss).
fn intersect(t: &[V3; 3], o: &V3, d: &V3) -> Option<f64> {
    let e1 = t[1] - t[0];
    let e2 = t[2] - t[0];
    let pv = d.cross(&e2);
    let det = e1.dot(&pv);
    let scale = e1.norm() * e2.norm() * d.norm();
    if det.abs() <= 1e-14 * scale || det.is_nan() {
        return None;
    }
    let inv = 1.0 / det;
    let tv = o - t[0];
    let u = tv.dot(&pv) * inv;
    if !(-BARY_EPS..=1.0 + BARY_EPS).contains(&u) {
        return None;
    }
    let qv = tv.cross(&e1);
    let v = d.dot(&qv) * inv;
    if v < -BARY_EPS || u + v > 1.0 + BARY_EPS {
        return None;
    }
    Some(e2.dot(&qv) * inv)
}

/// The closest point of triangle `t` to `p` (Ericson, *Real-Time Collision Detection* 5.1.5).
pub fn closest_on_triangle(p: [f64; 3], t: &[[f64; 3]; 3]) -> [f64; 3] {
    closest_point(&V3::from(p), &t.map(V3::from)).into()
}

/// [`closest_on_triangle`] on nalgebra vectors.
fn closest_point(p: &V3, t: &[V3; 3]) -> V3 {
    let (a, b, c) = (t[0], t[1], t[2]);
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return a + ab * v;
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return a + ac * w;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + (c - b) * w;
    }
    let denom = va + vb + vc;
    if denom.abs() < 1e-300 {
        // Degenerate (collinear) triangle: the best of its three edges.
        let cands = [seg_closest(p, &a, &b), seg_closest(p, &b, &c), seg_closest(p, &a, &c)];
        return cands.into_iter().min_by(|x, y| (x - p).norm_squared().total_cmp(&(y - p).norm_squared())).unwrap_or(a);
    }
    let v = vb / denom;
    let w = vc / denom;
    a + ab * v + ac * w
}

fn seg_closest(p: &V3, a: &V3, b: &V3) -> V3 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    if l2 == 0.0 {
        return *a;
    }
    a + ab * ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
}
