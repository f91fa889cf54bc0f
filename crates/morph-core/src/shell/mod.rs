//! The paper's surface element for 3D morphing (§4.3–4.4, Eq. 10–11): a continuum-based
//! shell after Parisch (1995). Each surface node carries a mid-surface position x and a
//! thickness vector (director) d; the element is the trilinear brick whose top and bottom
//! nodes are x ± d. [`element`] holds the kernels (Eq. 10–11 and the step energy), [`density`] the
//! Gauss-point density's exact Hessian.

pub mod density;
pub mod dual;
pub mod element;

/// Unit normal of every node of a quad surface, times `half_thickness`: the default
/// directors when a problem gives none. A node's normal is the normalised sum of its
/// quads' normals (x₂ − x₀) × (x₃ − x₁), so it follows the quads' winding.
/// `positions` holds x, y, z per node.
pub fn default_directors(quads: &[[usize; 4]], positions: &[f64], half_thickness: f64) -> Vec<f64> {
    let n = positions.len() / 3;
    let p = |a: usize| [positions[3 * a], positions[3 * a + 1], positions[3 * a + 2]];
    let mut acc = vec![0.0; 3 * n];
    for q in quads {
        let (x0, x1, x2, x3) = (p(q[0]), p(q[1]), p(q[2]), p(q[3]));
        let d1 = [x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]];
        let d2 = [x3[0] - x1[0], x3[1] - x1[1], x3[2] - x1[2]];
        let nq = [d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]];
        for &a in q {
            for k in 0..3 {
                acc[3 * a + k] += nq[k];
            }
        }
    }
    for a in 0..n {
        let v = &mut acc[3 * a..3 * a + 3];
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if len > 0.0 {
            v.iter_mut().for_each(|c| *c *= half_thickness / len);
        }
    }
    acc
}
