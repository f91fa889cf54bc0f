//! The 4-node bilinear quad (Eq. 9) with 2×2 Gauss quadrature, plane stress, thickness 1.
//!
//! Element kernels are free functions over fixed-size arrays: `x` is the element's eight
//! coordinates, node-major (`x[2a], x[2a+1]` for local node a = 0..4, counter-clockwise,
//! at (ξ, η) = (−1,−1), (1,−1), (1,1), (−1,1)).
//!
//! With G = ∂N/∂(ξ, η) at a Gauss point (4×2), the previous configuration's Jacobian is
//! J = Xᵀ G and the step displacement gradient is H = A J⁻¹ with A = uᵀ G. The step energy
//! of Eq. 8 is uᵀ Kₑ(X) u = Σ_g det J · ψ(H), ψ(H) = λ*(tr H)² + 2μ |sym H|² = εᵀ D ε,
//! which equals the Gauss-integrated Bᵀ D B form (tested against [`stiffness`]).
//! Written as φ(A, J) = ψ(A adj J) / det J, its exact derivatives in (A, J) come from
//! [`density`] (Hessian) and the generated [`kernel`] (gradient, and the reference the
//! structured Hessian is tested against); chaining through G gives ∂/∂u and ∂/∂X,
//! hence ∂K/∂X. G depends on the nodes only through three [`moments`] per coordinate,
//! so the Gauss points are summed in those and expanded to the nodes once.

pub mod density;
pub mod kernel;
pub mod moments;

pub use crate::quad::{shape_derivatives, shape_functions, GAUSS_ABSCISSA, GAUSS_POINTS, NODES};

/// The element a mesh is made of: the plane-stress quad of this module (2D, two
/// coordinates per node) or the paper's shell of [`crate::shell`] (3D, a mid-surface
/// position and a director per node). Kernels below dispatch on it over slices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ElementKind {
    #[default]
    Plane,
    Shell,
}

impl ElementKind {
    /// Coordinates per node: 2, or 6 (position, director).
    pub const fn node_dofs(self) -> usize {
        match self {
            ElementKind::Plane => 2,
            ElementKind::Shell => crate::shell::element::NODE_DOFS,
        }
    }
    /// Coordinates per element.
    pub const fn element_dofs(self) -> usize {
        4 * self.node_dofs()
    }
    /// Space dimension: the number of translation coordinates per node (the first ones).
    pub const fn dim(self) -> usize {
        match self {
            ElementKind::Plane => 2,
            ElementKind::Shell => 3,
        }
    }
}

/// [`step_energy`] for either element (`x_prev`, `x_cur`: `kind.element_dofs()` values).
#[inline]
pub fn step_energy_of(kind: ElementKind, x_prev: &[f64], x_cur: &[f64], lam: f64, mu: f64) -> Option<f64> {
    match kind {
        ElementKind::Plane => step_energy(x_prev.try_into().ok()?, x_cur.try_into().ok()?, lam, mu),
        ElementKind::Shell => crate::shell::element::step_energy(x_prev, x_cur, lam, mu),
    }
}

/// [`step_energy_gradient`] for either element; `grad` holds 2·`kind.element_dofs()`.
#[inline]
pub fn step_energy_gradient_of(
    kind: ElementKind,
    x_prev: &[f64],
    x_cur: &[f64],
    lam: f64,
    mu: f64,
    grad: &mut [f64],
) -> Option<f64> {
    match kind {
        ElementKind::Plane => {
            step_energy_gradient(x_prev.try_into().ok()?, x_cur.try_into().ok()?, lam, mu, grad.try_into().ok()?)
        }
        ElementKind::Shell => crate::shell::element::step_energy_gradient(x_prev, x_cur, lam, mu, grad),
    }
}

/// [`step_energy_derivatives`] for either element; `hess` is (2·`kind.element_dofs()`)²,
/// row-major.
#[inline]
pub fn step_energy_derivatives_of(
    kind: ElementKind,
    x_prev: &[f64],
    x_cur: &[f64],
    lam: f64,
    mu: f64,
    grad: &mut [f64],
    hess: &mut [f64],
) -> Option<f64> {
    match kind {
        ElementKind::Plane => step_energy_derivatives(
            x_prev.try_into().ok()?,
            x_cur.try_into().ok()?,
            lam,
            mu,
            grad.try_into().ok()?,
            hess.try_into().ok()?,
        ),
        ElementKind::Shell => crate::shell::element::step_energy_derivatives(x_prev, x_cur, lam, mu, grad, hess),
    }
}

/// Smallest det J over the Gauss points of either element (≤ 0: inverted or collapsed).
pub fn min_gauss_det_of(kind: ElementKind, x: &[f64]) -> f64 {
    match kind {
        ElementKind::Plane => x.try_into().map(min_gauss_det).unwrap_or(f64::NAN),
        ElementKind::Shell => crate::shell::element::min_gauss_det(x),
    }
}

/// Element size for metrics: the area (plane) or the mid-surface area (shell).
pub fn area_of(kind: ElementKind, x: &[f64]) -> f64 {
    match kind {
        ElementKind::Plane => x.try_into().map(area).unwrap_or(f64::NAN),
        ElementKind::Shell => crate::shell::element::mid_surface_area(x),
    }
}

/// Map (ξ, η) to a point: Σ Nₐ(ξ, η) Xₐ.
#[inline]
pub fn interpolate(x: &[f64; 8], xi: f64, eta: f64) -> [f64; 2] {
    let n = shape_functions(xi, eta);
    let mut p = [0.0; 2];
    for a in 0..4 {
        p[0] += n[a] * x[2 * a];
        p[1] += n[a] * x[2 * a + 1];
    }
    p
}

/// Row-major 2×2 product Vᵀ G of eight node values with G (V = X gives the Jacobian
/// `J[k][l]` = ∂x_k/∂ξ_l; V = u gives A).
#[inline]
pub fn gradient_in_reference(v: &[f64; 8], g: &[[f64; 2]; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for a in 0..4 {
        for k in 0..2 {
            for l in 0..2 {
                out[2 * k + l] += v[2 * a + k] * g[a][l];
            }
        }
    }
    out
}

/// det J at (ξ, η).
#[inline]
pub fn jacobian_det(x: &[f64; 8], xi: f64, eta: f64) -> f64 {
    let j = gradient_in_reference(x, &shape_derivatives(xi, eta));
    j[0] * j[3] - j[1] * j[2]
}

/// Smallest det J over the four Gauss points: ≤ 0 means the element is inverted or
/// collapsed there and its stiffness is undefined.
#[inline]
pub fn min_gauss_det(x: &[f64; 8]) -> f64 {
    GAUSS_POINTS.iter().map(|&[xi, eta]| jacobian_det(x, xi, eta)).fold(f64::INFINITY, f64::min)
}

/// Area ∫ dΩ = Σ_g det J (exact for the bilinear map).
#[inline]
pub fn area(x: &[f64; 8]) -> f64 {
    GAUSS_POINTS.iter().map(|&[xi, eta]| jacobian_det(x, xi, eta)).sum()
}

/// Element stiffness Kₑ = Σ_g Bᵀ D B det J (8×8 row-major, node-major dofs), thickness 1,
/// with `d` the plane-stress D on engineering strain. `None` if det J ≤ 0 at a Gauss point.
pub fn stiffness(x: &[f64; 8], d: &[[f64; 3]; 3]) -> Option<[f64; 64]> {
    let mut k = [0.0; 64];
    for &[xi, eta] in &GAUSS_POINTS {
        let g = shape_derivatives(xi, eta);
        let j = gradient_in_reference(x, &g);
        let det = j[0] * j[3] - j[1] * j[2];
        if det.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        // ∂N/∂x = G J⁻¹.
        let inv = [j[3] / det, -j[1] / det, -j[2] / det, j[0] / det];
        let mut b = [[0.0; 8]; 3];
        for a in 0..4 {
            let nx = g[a][0] * inv[0] + g[a][1] * inv[2];
            let ny = g[a][0] * inv[1] + g[a][1] * inv[3];
            b[0][2 * a] = nx;
            b[1][2 * a + 1] = ny;
            b[2][2 * a] = ny;
            b[2][2 * a + 1] = nx;
        }
        for r in 0..8 {
            let db = [0, 1, 2].map(|s| (0..3).map(|t| d[s][t] * b[t][r]).sum::<f64>());
            for c in 0..8 {
                k[r * 8 + c] += det * (b[0][c] * db[0] + b[1][c] * db[1] + b[2][c] * db[2]);
            }
        }
    }
    Some(k)
}

/// What a Gauss point needs: J = X_prevᵀ G, det J and A = uᵀ G, from the [`moments`] of
/// X_prev and u.
struct GaussPoint {
    j: [f64; 4],
    det: f64,
    a: [f64; 4],
}

/// The [`GaussPoint`] at (ξ, η); `None` if det J ≤ 0 there.
#[inline]
fn gauss_kinematics(mx: &[f64; 6], mu: &[f64; 6], xi: f64, eta: f64) -> Option<GaussPoint> {
    let j = moments::at_point(mx, xi, eta);
    let det = j[0] * j[3] - j[1] * j[2];
    if det.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some(GaussPoint { j, det, a: moments::at_point(mu, xi, eta) })
}

/// The moments of X = x_prev and of u = x_cur − x_prev.
#[inline]
fn step_moments(x_prev: &[f64; 8], x_cur: &[f64; 8]) -> ([f64; 6], [f64; 6]) {
    let mx = moments::moments(x_prev);
    let mc = moments::moments(x_cur);
    (mx, std::array::from_fn(|i| mc[i] - mx[i]))
}

/// Step energy uᵀ Kₑ(X_prev) u with u = x_cur − x_prev (Eq. 8 for one element and step).
/// `None` if the previous configuration has det J ≤ 0 at a Gauss point.
pub fn step_energy(x_prev: &[f64; 8], x_cur: &[f64; 8], lam: f64, mu: f64) -> Option<f64> {
    let (mx, mu_) = step_moments(x_prev, x_cur);
    let mut e = 0.0;
    for &[xi, eta] in &GAUSS_POINTS {
        let GaussPoint { j, det, a } = gauss_kinematics(&mx, &mu_, xi, eta)?;
        // ψ(A adj J) / det J
        let m = [
            a[0] * j[3] - a[1] * j[2],
            -a[0] * j[1] + a[1] * j[0],
            a[2] * j[3] - a[3] * j[2],
            -a[2] * j[1] + a[3] * j[0],
        ];
        let tr = m[0] + m[3];
        let off = 0.5 * (m[1] + m[2]);
        let sym2 = m[0] * m[0] + m[3] * m[3] + 2.0 * off * off;
        e += (lam * tr * tr + 2.0 * mu * sym2) / det;
    }
    Some(e)
}

/// Add a Gauss point's φ-gradient in (A, J) (index 4p + 2k + l) to the gradient in the
/// moments of (u, X) (index 6p + 3k + β): ∂/∂m_{pk0} = φ_{pk0}, ∂/∂m_{pk1} = φ_{pk1},
/// ∂/∂m_{pk2} = η·φ_{pk0} + ξ·φ_{pk1}.
#[inline]
fn accumulate_moment_gradient(gphi: &[f64; 8], xi: f64, eta: f64, rho: &mut [f64; 12]) {
    for pk in 0..4 {
        let (g0, g1) = (gphi[2 * pk], gphi[2 * pk + 1]);
        rho[3 * pk] += g0;
        rho[3 * pk + 1] += g1;
        rho[3 * pk + 2] += eta * g0 + xi * g1;
    }
}

/// The nodal gradient in (x_prev, x_cur) of a gradient `rho` in the moments of (u, X):
/// u = x_cur − x_prev and X = x_prev give ∂/∂x_prev = ∂/∂X − ∂/∂u and ∂/∂x_cur = ∂/∂u,
/// each expanded to the nodes by ¼ W.
#[inline]
fn nodal_gradient(rho: &[f64; 12], grad: &mut [f64; 16]) {
    for k in 0..2 {
        let r = |p: usize, b: usize| rho[6 * p + 3 * k + b];
        let prev = moments::expand([0, 1, 2].map(|b| 0.25 * (r(1, b) - r(0, b))));
        let cur = moments::expand([0, 1, 2].map(|b| 0.25 * r(0, b)));
        for a in 0..4 {
            grad[2 * a + k] = prev[a];
            grad[8 + 2 * a + k] = cur[a];
        }
    }
}

/// Step energy with its exact gradient and Hessian in the 16 unknowns (x_prev, x_cur):
/// `grad[0..8]` = ∂/∂x_prev, `grad[8..16]` = ∂/∂x_cur; `hess` is 16×16 row-major,
/// symmetric. The x_prev part includes ∂Kₑ/∂X. `None` if det J ≤ 0 at a Gauss point.
///
/// Each Gauss point's 8×8 Hessian in (A, J) is summed into the 12×12 Hessian R in the
/// [`moments`] of (u, X): with Gauss points (±g, ±g), it is enough to sum the point
/// Hessians with the weights 1, sgn ξ, sgn η and sgn ξη. R is then taken to the moments
/// of (x_prev, x_cur) and expanded to the nodes (¼ W on both sides).
pub fn step_energy_derivatives(
    x_prev: &[f64; 8],
    x_cur: &[f64; 8],
    lam: f64,
    mu: f64,
    grad: &mut [f64; 16],
    hess: &mut [f64; 256],
) -> Option<f64> {
    let (mx, mu_) = step_moments(x_prev, x_cur);
    let mut e = 0.0;
    let mut rho = [0.0; 12];
    let mut gphi = [0.0; 8];
    // The point Hessians (upper triangles), in the order of GAUSS_POINTS.
    let mut hphi = [[0.0; 64]; 4];
    for (&[xi, eta], h) in GAUSS_POINTS.iter().zip(hphi.iter_mut()) {
        let GaussPoint { j, det, a } = gauss_kinematics(&mx, &mu_, xi, eta)?;
        e += density::phi_grad_hess_upper(&a, &j, lam, mu, 1.0 / det, &mut gphi, h);
        accumulate_moment_gradient(&gphi, xi, eta, &mut rho);
    }
    // Σ_g of the point Hessians with the weights 1, sgn ξ_g, sgn η_g, sgn ξ_gη_g: the
    // points are (−,−), (+,−), (+,+), (−,+).
    let mut sums = [[0.0; 64]; 4];
    for r in 0..8 {
        for c in r..8 {
            let i = r * 8 + c;
            let (h0, h1, h2, h3) = (hphi[0][i], hphi[1][i], hphi[2][i], hphi[3][i]);
            let (s, d, even, odd) = (h2 - h0, h1 - h3, h0 + h2, h1 + h3);
            sums[0][i] = even + odd;
            sums[1][i] = s + d;
            sums[2][i] = s - d;
            sums[3][i] = even - odd;
        }
    }
    nodal_gradient(&rho, grad);
    // R in the moments of (u, X), index 6p + 3k + β; φ index 4p + 2k + l.
    let c = GAUSS_ABSCISSA;
    let c2 = c * c;
    let [s0, sx, se, sxe] = &sums;
    let mut r = [[0.0; 12]; 12];
    for pk in 0..4 {
        for qm in 0..4 {
            let (i0, i1, j0, j1) = (2 * pk, 2 * pk + 1, 2 * qm, 2 * qm + 1);
            let at = |s: &[f64; 64], i: usize, j: usize| s[i.min(j) * 8 + i.max(j)];
            let (ri, rj) = (3 * pk, 3 * qm);
            r[ri][rj] = at(s0, i0, j0);
            r[ri][rj + 1] = at(s0, i0, j1);
            r[ri + 1][rj] = at(s0, i1, j0);
            r[ri + 1][rj + 1] = at(s0, i1, j1);
            r[ri][rj + 2] = c * (at(se, i0, j0) + at(sx, i0, j1));
            r[ri + 1][rj + 2] = c * (at(se, i1, j0) + at(sx, i1, j1));
            r[ri + 2][rj] = c * (at(se, i0, j0) + at(sx, i1, j0));
            r[ri + 2][rj + 1] = c * (at(se, i0, j1) + at(sx, i1, j1));
            r[ri + 2][rj + 2] = c2 * (at(s0, i0, j0) + at(s0, i1, j1) + at(sxe, i0, j1) + at(sxe, i1, j0));
        }
    }
    // (u, X) → (x_prev, x_cur) in 6×6 blocks, with the ¼·¼ of the two expansions.
    let mut rt = [[0.0; 12]; 12];
    for i in 0..6 {
        for j in 0..6 {
            let (uu, ux, xu, xx) = (r[i][j], r[i][6 + j], r[6 + i][j], r[6 + i][6 + j]);
            rt[i][j] = 0.0625 * (uu - ux - xu + xx);
            rt[i][6 + j] = 0.0625 * (xu - uu);
            rt[6 + i][j] = 0.0625 * (ux - uu);
            rt[6 + i][6 + j] = 0.0625 * uu;
        }
    }
    // Columns to nodes (12×16), then rows.
    let mut cols = [[0.0; 16]; 12];
    for (row, out) in rt.iter().zip(cols.iter_mut()) {
        for qm in 0..4 {
            let (q, m) = (qm / 2, qm % 2);
            let v = moments::expand([row[3 * qm], row[3 * qm + 1], row[3 * qm + 2]]);
            for b in 0..4 {
                out[8 * q + 2 * b + m] = v[b];
            }
        }
    }
    for pk in 0..4 {
        let (p, k) = (pk / 2, pk % 2);
        for col in 0..16 {
            let v = moments::expand([cols[3 * pk][col], cols[3 * pk + 1][col], cols[3 * pk + 2][col]]);
            for a in 0..4 {
                hess[(8 * p + 2 * a + k) * 16 + col] = v[a];
            }
        }
    }
    Some(e)
}

/// Step energy and its exact gradient in (x_prev, x_cur) (as in
/// [`step_energy_derivatives`], without the Hessian). `None` if det J ≤ 0 at a Gauss point.
pub fn step_energy_gradient(
    x_prev: &[f64; 8],
    x_cur: &[f64; 8],
    lam: f64,
    mu: f64,
    grad: &mut [f64; 16],
) -> Option<f64> {
    let (mx, mu_) = step_moments(x_prev, x_cur);
    let mut rho = [0.0; 12];
    let mut e = 0.0;
    let mut gphi = [0.0; 8];
    for &[xi, eta] in &GAUSS_POINTS {
        let GaussPoint { j, det, a } = gauss_kinematics(&mx, &mu_, xi, eta)?;
        e += kernel::phi_grad(&a, &j, lam, mu, 1.0 / det, &mut gphi);
        accumulate_moment_gradient(&gphi, xi, eta, &mut rho);
    }
    nodal_gradient(&rho, grad);
    Some(e)
}
