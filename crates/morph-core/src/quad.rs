//! The reference square [−1, 1]² shared by the plane quad ([`crate::element`]) and the
//! shell ([`crate::shell`]): its four nodes, the bilinear shape functions of Eq. 9 and the
//! 2×2 Gauss points, and the ±1 moment basis of its nodes. A leaf module, so the two
//! elements depend on it and not on each other.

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

/// The moments m_β = Σₐ wₐ,β vₐ (β = 0..3) of four node values over the ±1 basis
/// wₐ = (1, ξₐ, ηₐ, ξₐηₐ) of [`NODES`]: Σₐ Nₐ(ξ, η) vₐ = ¼(m₀ + ξm₁ + ηm₂ + ξηm₃), and the
/// shape derivatives see v only through m₁, m₂, m₃ (both elements sum their Gauss points in
/// these).
#[inline]
pub fn node_moments(v: [f64; 4]) -> [f64; 4] {
    let (s02, s13) = (v[0] + v[2], v[1] + v[3]);
    [s02 + s13, (v[1] + v[2]) - (v[0] + v[3]), (v[2] + v[3]) - (v[0] + v[1]), s02 - s13]
}

/// Σ_β wₐ,β r_β (a = 0..3), the transpose of [`node_moments`]: the node values of a
/// derivative whose coefficients in the moments are r (each node meets each r_β once, ±1).
#[inline]
pub fn moment_nodes(r: [f64; 4]) -> [f64; 4] {
    let (a, b, c, e) = (r[0] + r[3], r[0] - r[3], r[1] + r[2], r[1] - r[2]);
    [a - c, b + e, a + c, b - e]
}

/// [`moment_nodes`] of (0, r₀, r₁, r₂) (no constant moment) in six additions.
#[inline]
pub fn expand(r: [f64; 3]) -> [f64; 4] {
    let (s, d) = (r[0] + r[1], r[0] - r[1]);
    [r[2] - s, d - r[2], s + r[2], -d - r[2]]
}
