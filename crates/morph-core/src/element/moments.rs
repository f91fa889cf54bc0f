//! The bilinear quad's shape derivatives through three moments per coordinate.
//!
//! At (ξ, η), row a of G = ∂N/∂(ξ, η) is ¼(ξₐ + ξₐηₐ·η, ηₐ + ξₐηₐ·ξ) (Eq. 9), so a nodal
//! field v (node-major, two coordinates) enters vᵀG only through its moments
//! m_k = ¼ Wᵀ v_k with W = [ξₐ, ηₐ, ξₐηₐ] (4×3, entries ±1):
//!   (vᵀG)_{k0} = m_{k0} + η·m_{k2},   (vᵀG)_{k1} = m_{k1} + ξ·m_{k2}.
//! A derivative in the moments maps back to the nodes by ¼ W, a ±1 pattern: [`expand`]
//! (from [`crate::quad`], which the shell shares) takes six additions. So the Gauss
//! points' derivatives in (A, J) are summed in the moments, and expanded to the nodes
//! once per element rather than chained through G at every Gauss point (a quarter of the
//! operations for the 16×16 Hessian).

pub use crate::quad::{expand, node_moments};

/// Moments (index 3k + β) of the eight node-major values `v`: ¼ Σₐ wₐ,β vₐ,ₖ for
/// w = (ξₐ, ηₐ, ξₐηₐ) ([`node_moments`] without the constant one).
#[inline]
pub fn moments(v: &[f64; 8]) -> [f64; 6] {
    let mut m = [0.0; 6];
    for k in 0..2 {
        let n = node_moments([v[k], v[2 + k], v[4 + k], v[6 + k]]);
        for b in 0..3 {
            m[3 * k + b] = 0.25 * n[1 + b];
        }
    }
    m
}

/// The row-major 2×2 vᵀG at (ξ, η) from the [`moments`] of v.
#[inline]
pub fn at_point(m: &[f64; 6], xi: f64, eta: f64) -> [f64; 4] {
    [m[0] + eta * m[2], m[1] + xi * m[2], m[3] + eta * m[5], m[4] + xi * m[5]]
}
