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
//! hence ∂K/∂X.

pub mod density;
pub mod kernel;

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

/// u = x_cur − x_prev.
#[inline]
fn step_displacement(x_prev: &[f64; 8], x_cur: &[f64; 8]) -> [f64; 8] {
    std::array::from_fn(|i| x_cur[i] - x_prev[i])
}

/// What a Gauss point needs: G = ∂N/∂(ξ, η), J = X_prevᵀ G, det J and A = uᵀ G.
struct GaussPoint {
    g: [[f64; 2]; 4],
    j: [f64; 4],
    det: f64,
    a: [f64; 4],
}

/// The [`GaussPoint`] at (ξ, η); `None` if det J ≤ 0 there.
#[inline]
fn gauss_kinematics(x_prev: &[f64; 8], u: &[f64; 8], xi: f64, eta: f64) -> Option<GaussPoint> {
    let g = shape_derivatives(xi, eta);
    let j = gradient_in_reference(x_prev, &g);
    let det = j[0] * j[3] - j[1] * j[2];
    if det.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some(GaussPoint { g, j, det, a: gradient_in_reference(u, &g) })
}

/// Step energy uᵀ Kₑ(X_prev) u with u = x_cur − x_prev (Eq. 8 for one element and step).
/// `None` if the previous configuration has det J ≤ 0 at a Gauss point.
pub fn step_energy(x_prev: &[f64; 8], x_cur: &[f64; 8], lam: f64, mu: f64) -> Option<f64> {
    let u = step_displacement(x_prev, x_cur);
    let mut e = 0.0;
    for &[xi, eta] in &GAUSS_POINTS {
        let GaussPoint { j, det, a, .. } = gauss_kinematics(x_prev, &u, xi, eta)?;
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

/// Step energy with its exact gradient and Hessian in the 16 unknowns (x_prev, x_cur):
/// `grad[0..8]` = ∂/∂x_prev, `grad[8..16]` = ∂/∂x_cur; `hess` is 16×16 row-major,
/// symmetric. The x_prev part includes ∂Kₑ/∂X. `None` if det J ≤ 0 at a Gauss point.
pub fn step_energy_derivatives(
    x_prev: &[f64; 8],
    x_cur: &[f64; 8],
    lam: f64,
    mu: f64,
    grad: &mut [f64; 16],
    hess: &mut [f64; 256],
) -> Option<f64> {
    let u = step_displacement(x_prev, x_cur);
    // Accumulate in the variables (u, X): index p·8 + 2a + k, p = 0 for u, 1 for X.
    let mut gux = [0.0; 16];
    let mut hux = [0.0; 256];
    let mut e = 0.0;
    let mut gphi = [0.0; 8];
    let mut hphi = [0.0; 64];
    for &[xi, eta] in &GAUSS_POINTS {
        let GaussPoint { g, j, det, a } = gauss_kinematics(x_prev, &u, xi, eta)?;
        e += density::phi_grad_hess(&a, &j, lam, mu, 1.0 / det, &mut gphi, &mut hphi);
        // φ-variable index: 4p + 2k + l; nodal index: 8p + 2a + k.
        accumulate_gradient(&gphi, &g, &mut gux);
        // Block (p,k; q,m) of hphi is 2×2 over (l, n); nodal block is G B Gᵀ.
        for p in 0..2 {
            for k in 0..2 {
                let r0 = 4 * p + 2 * k;
                for q in 0..2 {
                    for m in 0..2 {
                        let c0 = 4 * q + 2 * m;
                        let b = [
                            hphi[r0 * 8 + c0],
                            hphi[r0 * 8 + c0 + 1],
                            hphi[(r0 + 1) * 8 + c0],
                            hphi[(r0 + 1) * 8 + c0 + 1],
                        ];
                        for a_ in 0..4 {
                            let ga = g[a_];
                            let t0 = ga[0] * b[0] + ga[1] * b[2];
                            let t1 = ga[0] * b[1] + ga[1] * b[3];
                            let row = 8 * p + 2 * a_ + k;
                            for (b_, gb) in g.iter().enumerate() {
                                hux[row * 16 + 8 * q + 2 * b_ + m] += t0 * gb[0] + t1 * gb[1];
                            }
                        }
                    }
                }
            }
        }
    }
    // (u, X) → (x_prev, x_cur): u = x_cur − x_prev, X = x_prev.
    //   ∂/∂x_prev = ∂/∂X − ∂/∂u,  ∂/∂x_cur = ∂/∂u.
    for i in 0..8 {
        grad[i] = gux[8 + i] - gux[i];
        grad[8 + i] = gux[i];
    }
    for r in 0..8 {
        for c in 0..8 {
            let uu = hux[r * 16 + c];
            let ux = hux[r * 16 + 8 + c];
            let xu = hux[(8 + r) * 16 + c];
            let xx = hux[(8 + r) * 16 + 8 + c];
            hess[r * 16 + c] = uu - ux - xu + xx;
            hess[r * 16 + 8 + c] = xu - uu;
            hess[(8 + r) * 16 + c] = ux - uu;
            hess[(8 + r) * 16 + 8 + c] = uu;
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
    let u = step_displacement(x_prev, x_cur);
    let mut gux = [0.0; 16];
    let mut e = 0.0;
    let mut gphi = [0.0; 8];
    for &[xi, eta] in &GAUSS_POINTS {
        let GaussPoint { g, j, det, a } = gauss_kinematics(x_prev, &u, xi, eta)?;
        e += kernel::phi_grad(&a, &j, lam, mu, 1.0 / det, &mut gphi);
        accumulate_gradient(&gphi, &g, &mut gux);
    }
    for i in 0..8 {
        grad[i] = gux[8 + i] - gux[i];
        grad[8 + i] = gux[i];
    }
    Some(e)
}

/// Chain a φ-gradient in (A, J) through G into the (u, X) nodal gradient:
/// ∂φ/∂v_{a,k} = Σ_l ∂φ/∂M_{kl} G_{a,l} for M = A (p = 0) or J (p = 1).
#[inline]
fn accumulate_gradient(gphi: &[f64; 8], g: &[[f64; 2]; 4], gux: &mut [f64; 16]) {
    for p in 0..2 {
        for (a, ga) in g.iter().enumerate() {
            for k in 0..2 {
                gux[8 * p + 2 * a + k] += gphi[4 * p + 2 * k] * ga[0] + gphi[4 * p + 2 * k + 1] * ga[1];
            }
        }
    }
}
