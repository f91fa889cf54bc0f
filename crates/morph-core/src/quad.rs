//! The reference square [−1, 1]² shared by the plane quad ([`crate::element`]) and the
//! shell ([`crate::shell`]): its four nodes, the bilinear shape functions of Eq. 9 and the
//! 2×2 Gauss points. A leaf module, so the two elements depend on it and not on each other.

/// 1/√3: the 2×2 Gauss abscissa (weights are 1).
pub const GAUSS_ABSCISSA: f64 = 0.577_350_269_189_625_8;

/// Reference coordinates of the four nodes.
pub const NODES: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];

/// The four 2×2 Gauss points.
pub const GAUSS_POINTS: [[f64; 2]; 4] = [
    [-GAUSS_ABSCISSA, -GAUSS_ABSCISSA],
    [GAUSS_ABSCISSA, -GAUSS_ABSCISSA],
    [GAUSS_ABSCISSA, GAUSS_ABSCISSA],
    [-GAUSS_ABSCISSA, GAUSS_ABSCISSA],
];

/// Shape functions Nₐ(ξ, η) = ¼(1 + ξₐξ)(1 + ηₐη) (Eq. 9).
#[inline]
pub fn shape_functions(xi: f64, eta: f64) -> [f64; 4] {
    NODES.map(|[a, b]| 0.25 * (1.0 + a * xi) * (1.0 + b * eta))
}

/// ∂Nₐ/∂ξ and ∂Nₐ/∂η: row a of G.
#[inline]
pub fn shape_derivatives(xi: f64, eta: f64) -> [[f64; 2]; 4] {
    NODES.map(|[a, b]| [0.25 * a * (1.0 + b * eta), 0.25 * b * (1.0 + a * xi)])
}
