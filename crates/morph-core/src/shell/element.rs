//! The shell element's kernels: free functions over one element's 24 coordinates,
//! node-major (`x[6a..6a+3]` the mid-surface position of local node a, `x[6a+3..6a+6]`
//! its director), local nodes counter-clockwise at (ξ, η) = (−1,−1), (1,−1), (1,1), (−1,1)
//! as in [`crate::quad`].
//!
//! Eq. 10–11 (after Parisch 1995): the brick's trilinear N̄ᵢ recombine into
//! Nᵢ = N̄ᵢ − N̄ᵢ₊₄ = ζ Nₐ(ξ, η) on the director and Nᵢ₊₄ = N̄ᵢ + N̄ᵢ₊₄ = Nₐ(ξ, η) on the
//! mid-surface position (the paper's nodes 1–4 lie at ζ = +1, 5–8 at ζ = −1), so
//!
//!   X(ξ, η, ζ) = Σₐ Nₐ(ξ, η) (xₐ + ζ dₐ),
//!
//! the brick whose top and bottom nodes are xₐ ± dₐ. Its 3×3 Jacobian is
//! J = Σ_v X_v ⊗ G_v over eight "vector nodes" v = (a, position | director) with
//! G = (∂Nₐ/∂ξ, ∂Nₐ/∂η, 0) for a position and (ζ∂Nₐ/∂ξ, ζ∂Nₐ/∂η, Nₐ) for a director;
//! the step displacement gradient is A = Σ_v u_v ⊗ G_v. The step energy (Eq. 8 for one
//! element, 3D isotropic linear elasticity, 2×2×2 Gauss, weights 1) is
//!
//!   uᵀ Kₑ(X) u = Σ_g det J · ψ(sym(A J⁻¹)),  ψ(ε) = λ (tr ε)² + 2μ ε:ε,
//!
//! with the 3D Lamé pair. Its gradient in (A, J) is analytic, ∂φ/∂A = det J · s J⁻ᵀ and
//! ∂φ/∂J = det J (ψ J⁻ᵀ − Hᵀ s J⁻ᵀ) with H = A J⁻¹, s = ∂ψ/∂ε = 2λ tr ε I + 4μ ε; the
//! Hessian is [`super::density::phi_grad_hess`], written through ψ's structure. Both are
//! exact and include ∂K/∂X through J. The element Hessian sums the Gauss points in the
//! moments of the nodal fields through which J and A depend on them
//! ([`step_energy_derivatives`]) and expands to the nodes once.

use super::density::phi_grad_hess_upper_by_columns;
use super::dual::Scalar;
use crate::quad::{
    expand, moment_nodes, node_moments, shape_derivatives, shape_functions, GAUSS_ABSCISSA, GAUSS_POINTS,
};

/// Coordinates per node: position (3) and director (3).
pub const NODE_DOFS: usize = 6;
/// Coordinates per element.
pub const DOFS: usize = 4 * NODE_DOFS;

/// The eight 2×2×2 Gauss points (ξ, η, ζ).
pub fn gauss_points() -> [[f64; 3]; 8] {
    let g = GAUSS_ABSCISSA;
    let mut out = [[0.0; 3]; 8];
    for (i, p) in out.iter_mut().enumerate() {
        *p = [if i & 1 == 0 { -g } else { g }, if i & 2 == 0 { -g } else { g }, if i & 4 == 0 { -g } else { g }];
    }
    out
}

/// G_v for the eight vector nodes v = 2a (position of a) and 2a + 1 (director of a).
#[inline]
pub fn vector_node_gradients(xi: f64, eta: f64, zeta: f64) -> [[f64; 3]; 8] {
    let n = shape_functions(xi, eta);
    let g = shape_derivatives(xi, eta);
    let mut out = [[0.0; 3]; 8];
    for a in 0..4 {
        out[2 * a] = [g[a][0], g[a][1], 0.0];
        out[2 * a + 1] = [zeta * g[a][0], zeta * g[a][1], n[a]];
    }
    out
}

/// Σ_v V_v ⊗ G_v (row-major 3×3) for element values `v` (24, node-major).
#[inline]
pub fn gradient_in_reference(v: &[f64], g: &[[f64; 3]; 8]) -> [f64; 9] {
    let mut out = [0.0; 9];
    for (w, gw) in g.iter().enumerate() {
        for k in 0..3 {
            let c = v[3 * w + k];
            for l in 0..3 {
                out[3 * k + l] += c * gw[l];
            }
        }
    }
    out
}

/// Determinant of a row-major 3×3 matrix.
///
/// [`det3`], `adj3` and `matmul` stay hand-written over `[T; 9]`: the density written over
/// nalgebra's `Matrix3<T>` (products fused, no transposes copied) ran 7.7 % more
/// instructions for the Hessian and 25 % more for the gradient (callgrind,
/// `benches/kernels.rs`), against a 5 % budget.
#[inline]
pub fn det3<T: Scalar>(m: &[T; 9]) -> T {
    m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6])
}

/// Adjugate (transposed cofactor matrix) of a row-major 3×3 matrix: M adj M = det M · I.
#[inline]
fn adj3<T: Scalar>(m: &[T; 9]) -> [T; 9] {
    [
        m[4] * m[8] - m[5] * m[7],
        m[2] * m[7] - m[1] * m[8],
        m[1] * m[5] - m[2] * m[4],
        m[5] * m[6] - m[3] * m[8],
        m[0] * m[8] - m[2] * m[6],
        m[2] * m[3] - m[0] * m[5],
        m[3] * m[7] - m[4] * m[6],
        m[1] * m[6] - m[0] * m[7],
        m[0] * m[4] - m[1] * m[3],
    ]
}

#[inline]
fn matmul<T: Scalar>(a: &[T; 9], b: &[T; 9]) -> [T; 9] {
    std::array::from_fn(|i| {
        let (r, c) = (i / 3, i % 3);
        a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c]
    })
}

/// det J at (ξ, η, ζ) for element coordinates `x` (24).
pub fn jacobian_det(x: &[f64], xi: f64, eta: f64, zeta: f64) -> f64 {
    det3(&gradient_in_reference(x, &vector_node_gradients(xi, eta, zeta)))
}

/// Smallest det J over the Gauss points (≤ 0: inverted or collapsed, stiffness undefined).
pub fn min_gauss_det(x: &[f64]) -> f64 {
    gauss_points().iter().map(|&[a, b, c]| jacobian_det(x, a, b, c)).fold(f64::INFINITY, f64::min)
}

/// Brick volume ∫ dV = Σ_g det J.
pub fn volume(x: &[f64]) -> f64 {
    gauss_points().iter().map(|&[a, b, c]| jacobian_det(x, a, b, c)).sum()
}

/// Mid-surface area ∫ |x_ξ × x_η| dξ dη (2×2 Gauss).
pub fn mid_surface_area(x: &[f64]) -> f64 {
    GAUSS_POINTS
        .iter()
        .map(|&[xi, eta]| {
            let g = shape_derivatives(xi, eta);
            let mut t = [[0.0; 3]; 2];
            for a in 0..4 {
                for k in 0..3 {
                    t[0][k] += g[a][0] * x[6 * a + k];
                    t[1][k] += g[a][1] * x[6 * a + k];
                }
            }
            let c = [
                t[0][1] * t[1][2] - t[0][2] * t[1][1],
                t[0][2] * t[1][0] - t[0][0] * t[1][2],
                t[0][0] * t[1][1] - t[0][1] * t[1][0],
            ];
            (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
        })
        .sum()
}

/// φ(A, J) = det J · ψ(sym(A J⁻¹)) and, when `grad` is given, its gradient
/// (∂φ/∂A, ∂φ/∂J), both row-major 3×3. The caller checks det J > 0. Generic so that
/// [`super::dual::Dual`] numbers differentiate it in the density's tests.
#[inline]
pub(super) fn phi<T: Scalar>(a: &[T; 9], j: &[T; 9], lam: f64, mu: f64, grad: Option<&mut [T; 18]>) -> T {
    let det = det3(j);
    let adj = adj3(j);
    let inv_det = T::cst(1.0) / det;
    let ginv: [T; 9] = adj.map(|v| v * inv_det);
    let h = matmul(a, &ginv);
    let e: [T; 9] = std::array::from_fn(|i| (h[i] + h[3 * (i % 3) + i / 3]).scale(0.5));
    let tr = e[0] + e[4] + e[8];
    let mut ee = T::cst(0.0);
    for v in &e {
        ee = ee + *v * *v;
    }
    let psi = (tr * tr).scale(lam) + ee.scale(2.0 * mu);
    if let Some(g) = grad {
        // s = 2λ tr ε I + 4μ ε; sGt = s J⁻ᵀ.
        let mut s: [T; 9] = e.map(|v| v.scale(4.0 * mu));
        for d in [0, 4, 8] {
            s[d] = s[d] + tr.scale(2.0 * lam);
        }
        let sgt: [T; 9] = std::array::from_fn(|i| {
            let (k, l) = (i / 3, i % 3);
            s[3 * k] * ginv[3 * l] + s[3 * k + 1] * ginv[3 * l + 1] + s[3 * k + 2] * ginv[3 * l + 2]
        });
        for i in 0..9 {
            g[i] = det * sgt[i];
        }
        // ∂φ/∂J = det (ψ J⁻ᵀ − Hᵀ s J⁻ᵀ).
        for i in 0..9 {
            let (k, l) = (i / 3, i % 3);
            let hts = h[k] * sgt[l] + h[3 + k] * sgt[3 + l] + h[6 + k] * sgt[6 + l];
            g[9 + i] = det * (psi * ginv[3 * l + k] - hts);
        }
    }
    psi * det
}

/// u = x_cur − x_prev.
#[inline]
fn displacement(x_prev: &[f64], x_cur: &[f64]) -> [f64; DOFS] {
    std::array::from_fn(|i| x_cur[i] - x_prev[i])
}

/// What a Gauss point needs: the vector-node gradients G, J = Σ X_v ⊗ G_v of the previous
/// configuration and A = Σ u_v ⊗ G_v (row-major 3×3).
struct GaussPoint {
    g: [[f64; 3]; 8],
    j: [f64; 9],
    a: [f64; 9],
}

/// [`GaussPoint`] at (ξ, η, ζ); `None` if det J ≤ 0 there.
#[inline]
fn gauss_kinematics(x_prev: &[f64], u: &[f64], xi: f64, eta: f64, zeta: f64) -> Option<GaussPoint> {
    let g = vector_node_gradients(xi, eta, zeta);
    let j = gradient_in_reference(x_prev, &g);
    if det3(&j).partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let a = gradient_in_reference(u, &g);
    Some(GaussPoint { g, j, a })
}

/// Step energy uᵀ Kₑ(X_prev) u (Eq. 8 for one shell element and step), `None` if the
/// previous configuration has det J ≤ 0 at a Gauss point.
pub fn step_energy(x_prev: &[f64], x_cur: &[f64], lam: f64, mu: f64) -> Option<f64> {
    let u = displacement(x_prev, x_cur);
    let mut e = 0.0;
    for [xi, eta, zeta] in gauss_points() {
        let GaussPoint { j, a, .. } = gauss_kinematics(x_prev, &u, xi, eta, zeta)?;
        e += phi(&a, &j, lam, mu, None);
    }
    Some(e)
}

/// Chain a (A, J) gradient through G into the (u, X) nodal gradient (48: u then X).
#[inline]
fn accumulate_gradient(gphi: &[f64; 18], g: &[[f64; 3]; 8], gux: &mut [f64; 2 * DOFS]) {
    for p in 0..2 {
        for (v, gv) in g.iter().enumerate() {
            for k in 0..3 {
                let r = &gphi[9 * p + 3 * k..9 * p + 3 * k + 3];
                gux[DOFS * p + 3 * v + k] += r[0] * gv[0] + r[1] * gv[1] + r[2] * gv[2];
            }
        }
    }
}

/// (u, X) → (x_prev, x_cur) for a gradient: u = x_cur − x_prev, X = x_prev.
#[inline]
fn to_prev_cur(gux: &[f64; 2 * DOFS], grad: &mut [f64]) {
    for i in 0..DOFS {
        grad[i] = gux[DOFS + i] - gux[i];
        grad[DOFS + i] = gux[i];
    }
}

/// Step energy and its exact gradient in (x_prev, x_cur) (`grad`: 48 values, ∂/∂x_prev
/// first). `None` if det J ≤ 0 at a Gauss point of x_prev.
pub fn step_energy_gradient(x_prev: &[f64], x_cur: &[f64], lam: f64, mu: f64, grad: &mut [f64]) -> Option<f64> {
    let u = displacement(x_prev, x_cur);
    let mut gux = [0.0; 2 * DOFS];
    let mut e = 0.0;
    let mut gphi = [0.0; 18];
    for [xi, eta, zeta] in gauss_points() {
        let GaussPoint { g, j, a } = gauss_kinematics(x_prev, &u, xi, eta, zeta)?;
        e += phi(&a, &j, lam, mu, Some(&mut gphi));
        accumulate_gradient(&gphi, &g, &mut gux);
    }
    to_prev_cur(&gux, grad);
    Some(e)
}

/// The moments through which a field's 24 node values enter Σ_v V_v ⊗ G_v: ¼ of the
/// [`node_moments`] of each coordinate, the positions' P₁, P₂, P₃ and the directors' D₀, D₁,
/// D₂, D₃ (`[μ][k]` in that order; P₀ is a translation, which G does not see). Since
/// Σₐ Nₐ vₐ = m₀ + ξ m₁ + η m₂ + ξη m₃ and Σₐ ∂Nₐ/∂ξ vₐ = m₁ + η m₃,
///
///   J = [P₁ + ηP₃ + ζ(D₁ + ηD₃) | P₂ + ξP₃ + ζ(D₂ + ξD₃) | D₀ + ξD₁ + ηD₂ + ξηD₃],
///
/// twelve terms c_t(ξ, η, ζ) M_{μₜ} ⊗ e_{lₜ}, listed in [`TERMS`].
#[inline]
fn field_moments(v: &[f64]) -> [[f64; 3]; 7] {
    let mut out = [[0.0; 3]; 7];
    for k in 0..3 {
        let p = node_moments([0, 1, 2, 3].map(|a| 0.25 * v[6 * a + k]));
        let d = node_moments([0, 1, 2, 3].map(|a| 0.25 * v[6 * a + 3 + k]));
        for b in 0..3 {
            out[b][k] = p[1 + b];
        }
        for b in 0..4 {
            out[3 + b][k] = d[b];
        }
    }
    out
}

/// The terms of J in the [`field_moments`]: (moment μ, column l, monomial), the monomial
/// c_t the product of the coordinates in its mask (bit 0 ξ, bit 1 η, bit 2 ζ).
const TERMS: [(usize, usize, usize); 12] = [
    (0, 0, 0),
    (1, 1, 0),
    (2, 0, 2),
    (2, 1, 1),
    (3, 2, 0),
    (4, 0, 4),
    (4, 2, 1),
    (5, 1, 4),
    (5, 2, 2),
    (6, 0, 6),
    (6, 1, 5),
    (6, 2, 3),
];

/// The monomials c_t of [`TERMS`] at a point.
#[inline]
fn term_coefficients(p: [f64; 3]) -> [f64; 12] {
    TERMS.map(|(_, _, mask)| (0..3).filter(|i| mask & (1 << i) != 0).map(|i| p[i]).product())
}

/// Row-major Σ_t c_t M_{μₜ} ⊗ e_{lₜ} (J from the moments of X, A from those of u).
#[inline]
fn at_point(m: &[[f64; 3]; 7], c: &[f64; 12]) -> [f64; 9] {
    let mut out = [0.0; 9];
    for (&(mu, l, _), &ct) in TERMS.iter().zip(c) {
        for k in 0..3 {
            out[3 * k + l] += ct * m[mu][k];
        }
    }
    out
}

/// Σ_g s_g^α x_g for α = 0..8 over the eight points g (s_g = +1 in the coordinates of the
/// bits set in g, −1 in the others): three butterfly stages (hi + lo, hi − lo).
#[inline(always)]
fn hadamard8(x: [f64; 8]) -> [f64; 8] {
    let y = [x[1] + x[0], x[1] - x[0], x[3] + x[2], x[3] - x[2], x[5] + x[4], x[5] - x[4], x[7] + x[6], x[7] - x[6]];
    let z = [y[2] + y[0], y[3] + y[1], y[2] - y[0], y[3] - y[1], y[6] + y[4], y[7] + y[5], y[6] - y[4], y[7] - y[5]];
    [z[4] + z[0], z[5] + z[1], z[6] + z[2], z[7] + z[3], z[4] - z[0], z[5] - z[1], z[6] - z[2], z[7] - z[3]]
}

/// The terms of each moment μ: `TERMS[MOMENT_TERMS[μ].0..MOMENT_TERMS[μ].1]`.
const MOMENT_TERMS: [(usize, usize); 7] = [(0, 1), (1, 2), (2, 4), (4, 5), (5, 7), (7, 9), (9, 12)];

/// The node values (positions, directors) of one coordinate's derivative in its seven
/// moments (P₁, P₂, P₃, D₀, …, D₃): [`moment_nodes`] of (0, r_P₁, r_P₂, r_P₃) (that is,
/// [`expand`]) and of r_D.
#[inline]
fn to_nodes(v: &[f64; 7]) -> ([f64; 4], [f64; 4]) {
    (expand([v[0], v[1], v[2]]), moment_nodes([v[3], v[4], v[5], v[6]]))
}

/// Step energy with its exact gradient (48) and Hessian (48×48 row-major, symmetric) in
/// (x_prev, x_cur). `None` if det J ≤ 0 at a Gauss point of x_prev.
///
/// J and A are linear in the 21 moments of X = x_prev and of u = x_cur − x_prev
/// (`field_moments`), with the coefficients c_t of `TERMS`, so the derivatives are summed in those 42
/// moments (index 6μ + 3f + k: moment μ, field f = u, X, coordinate k):
///
///   R[(μ, f, k), (ν, f', m)] = Σ_g Σ_{t ∈ μ, t' ∈ ν} c_t c_t' hφ_g[(f, k, lₜ), (f', m, lₜ')].
///
/// At the Gauss points g·(s_ξ, s_η, s_ζ) (s = ±1, g = 1/√3), c_t c_t' is g^(deg t + deg t')
/// times the sign monomial s^(mask t xor mask t'), so R needs only the eight Hadamard sums
/// S_α = Σ_g s_g^α hφ_g of the point Hessians; with those in the order
/// [`BY_COLUMNS`](super::density::BY_COLUMNS) (grouped by the column l), each (t, t') adds
/// one 6×6 block of an S_α to one of R. R is then taken to the moments of (x_prev, x_cur)
/// (u = x_cur − x_prev, X = x_prev) and expanded to the nodes by the ±1 patterns of
/// `moment_nodes` on both sides, with the ¼·¼ of the moments.
pub fn step_energy_derivatives(
    x_prev: &[f64],
    x_cur: &[f64],
    lam: f64,
    mu: f64,
    grad: &mut [f64],
    hess: &mut [f64],
) -> Option<f64> {
    const N: usize = 2 * DOFS;
    const M: usize = 42;
    let mx = field_moments(x_prev);
    let mc = field_moments(x_cur);
    let mu_: [[f64; 3]; 7] = std::array::from_fn(|b| std::array::from_fn(|k| mc[b][k] - mx[b][k]));
    let mut e = 0.0;
    // ρ: the gradient in the moments of (u, X).
    let mut rho = [0.0; M];
    let mut gphi = [0.0; 18];
    // The point Hessians (upper triangles); point i has +g in the coordinates of its set bits.
    let mut hp = [[0.0; 324]; 8];
    for (p, h) in gauss_points().into_iter().zip(hp.iter_mut()) {
        let c = term_coefficients(p);
        let j = at_point(&mx, &c);
        if det3(&j).partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let a = at_point(&mu_, &c);
        e += phi_grad_hess_upper_by_columns(&a, &j, lam, mu, &mut gphi, h);
        // φ index 9f + 3k + l = 3β + l with β = 3f + k.
        for (&(m, l, _), &ct) in TERMS.iter().zip(&c) {
            for b in 0..6 {
                rho[6 * m + b] += ct * gphi[3 * b + l];
            }
        }
    }
    // Hadamard sums in place: hp[α] = Σ_g s_g^α hφ_g (s = +1 where the point's bit is set),
    // then the lower triangles.
    for r in 0..18 {
        for i in 18 * r + r..18 * r + 18 {
            let x: [f64; 8] = std::array::from_fn(|g| hp[g][i]);
            for (h, y) in hp.iter_mut().zip(hadamard8(x)) {
                h[i] = y;
            }
        }
    }
    for s in hp.iter_mut() {
        for r in 1..18 {
            for c in 0..r {
                s[18 * r + c] = s[18 * c + r];
            }
        }
    }
    // R (with the ¼·¼ of the expansions): blocks μ ≤ ν summed, the others mirrored.
    let g = GAUSS_ABSCISSA;
    let deg = |mask: usize| (mask & 1) + (mask >> 1 & 1) + (mask >> 2);
    let weight: [[f64; 12]; 12] =
        std::array::from_fn(|t| std::array::from_fn(|u| 0.0625 * g.powi((deg(TERMS[t].2) + deg(TERMS[u].2)) as i32)));
    let mut r = [[0.0; M]; M];
    for m1 in 0..7 {
        for m2 in m1..7 {
            for b1 in 0..6 {
                let mut acc = [0.0; 6];
                for t in MOMENT_TERMS[m1].0..MOMENT_TERMS[m1].1 {
                    let (_, l1, k1) = TERMS[t];
                    for u in MOMENT_TERMS[m2].0..MOMENT_TERMS[m2].1 {
                        let (_, l2, k2) = TERMS[u];
                        let w = weight[t][u];
                        let row = &hp[k1 ^ k2][18 * (6 * l1 + b1) + 6 * l2..][..6];
                        for (x, y) in acc.iter_mut().zip(row) {
                            *x += w * y;
                        }
                    }
                }
                r[6 * m1 + b1][6 * m2..6 * m2 + 6].copy_from_slice(&acc);
            }
            if m2 > m1 {
                for b1 in 0..6 {
                    for b2 in 0..6 {
                        r[6 * m2 + b2][6 * m1 + b1] = r[6 * m1 + b1][6 * m2 + b2];
                    }
                }
            }
        }
    }
    // Per coordinate k: the columns of R's rows (μ, f, k) to the nodes of (x_prev, x_cur)
    // (∂/∂x_prev = ∂/∂X − ∂/∂u, ∂/∂x_cur = ∂/∂u), then those rows the same way.
    let hess = &mut hess[..N * N];
    let mut cols = [[0.0; N]; 14];
    for k in 0..3 {
        for (i, out) in cols.iter_mut().enumerate() {
            let row = &r[6 * (i / 2) + 3 * (i % 2) + k];
            for m in 0..3 {
                let cur: [f64; 7] = std::array::from_fn(|b| row[6 * b + m]);
                let prev: [f64; 7] = std::array::from_fn(|b| row[6 * b + 3 + m] - cur[b]);
                for (p, v) in [prev, cur].iter().enumerate() {
                    let (pos, dir) = to_nodes(v);
                    for a in 0..4 {
                        out[DOFS * p + 6 * a + m] = pos[a];
                        out[DOFS * p + 6 * a + 3 + m] = dir[a];
                    }
                }
            }
        }
        for col in 0..N {
            let cur: [f64; 7] = std::array::from_fn(|b| cols[2 * b][col]);
            let prev: [f64; 7] = std::array::from_fn(|b| cols[2 * b + 1][col] - cur[b]);
            for (p, v) in [prev, cur].iter().enumerate() {
                let (pos, dir) = to_nodes(v);
                for a in 0..4 {
                    hess[(DOFS * p + 6 * a + k) * N + col] = pos[a];
                    hess[(DOFS * p + 6 * a + 3 + k) * N + col] = dir[a];
                }
            }
        }
    }
    // The gradient the same way, with ¼.
    for k in 0..3 {
        let cur: [f64; 7] = std::array::from_fn(|b| 0.25 * rho[6 * b + k]);
        let prev: [f64; 7] = std::array::from_fn(|b| 0.25 * rho[6 * b + 3 + k] - cur[b]);
        for (p, v) in [prev, cur].iter().enumerate() {
            let (pos, dir) = to_nodes(v);
            for a in 0..4 {
                grad[DOFS * p + 6 * a + k] = pos[a];
                grad[DOFS * p + 6 * a + 3 + k] = dir[a];
            }
        }
    }
    Some(e)
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::super::density::previous;
    use super::super::dual::{Dual, Scalar};
    use super::*;
    use proptest::prelude::*;

    /// hp + sign · hm, an (A, J) Hessian (18×18), in (α, β) = (G x_prev, G x_cur): A = β − α
    /// and J = α, so H_αα = H_AA − H_AJ − H_JA + H_JJ, H_αβ = H_JA − H_AA, H_βα = H_AJ − H_AA,
    /// H_ββ = H_AA.
    #[inline]
    fn to_prev_cur_hessian(hp: &[f64; 18 * 18], hm: &[f64; 18 * 18], sign: f64) -> [f64; 18 * 18] {
        let mut out = [0.0; 18 * 18];
        for r in 0..9 {
            let (a, j) = (18 * r, 18 * (9 + r));
            let (pa, pj, ma, mj) = (&hp[a..a + 18], &hp[j..j + 18], &hm[a..a + 18], &hm[j..j + 18]);
            let (oa, oj) = out.split_at_mut(j);
            let (oa, oj) = (&mut oa[a..a + 18], &mut oj[..18]);
            for c in 0..9 {
                let aa = pa[c] + sign * ma[c];
                let aj = pa[9 + c] + sign * ma[9 + c];
                let ja = pj[c] + sign * mj[c];
                let jj = pj[9 + c] + sign * mj[9 + c];
                oa[c] = aa - aj - ja + jj;
                oa[9 + c] = ja - aa;
                oj[c] = aj - aa;
                oj[9 + c] = aa;
            }
        }
        out
    }

    /// [`step_energy_derivatives`] as it was before the moments (the reference it is compared
    /// with to round-off), on the density of [`previous::phi_grad_hess`].
    ///
    /// The (A, J) Hessians hφ± of the two Gauss points ζ = ±g over each (ξ, η) are chained
    /// through G together: a director's G is G⁰ ± g G¹ with G⁰ = (0, 0, Nₐ) and
    /// G¹ = (∂Nₐ/∂ξ, ∂Nₐ/∂η, 0), a position's G⁰ = (∂Nₐ/∂ξ, ∂Nₐ/∂η, 0) has no G¹, so
    ///
    ///   Σ± 𝒢±ᵀ hφ± 𝒢± = [𝒢⁰; g𝒢¹]ᵀ [[S, D], [D, S]] [𝒢⁰; g𝒢¹],  S = hφ₊ + hφ₋, D = hφ₊ − hφ₋,
    ///
    /// where g𝒢¹ keeps only its 12 non-zero rows (l < 2). Each coordinate then meets 2
    /// (position) or 3 (director) rows of the stacked map instead of 4 or 6, which halves the
    /// outer product; only its upper triangle is formed, mirrored at the end. S and D are first
    /// taken from (A, J) to (α, β) = (G x_prev, G x_cur) (A = β − α, J = α), so the product
    /// lands in (x_prev, x_cur) directly.
    fn previous_step_energy_derivatives(
        x_prev: &[f64],
        x_cur: &[f64],
        lam: f64,
        mu: f64,
        grad: &mut [f64],
        hess: &mut [f64],
    ) -> Option<f64> {
        const N: usize = 2 * DOFS;
        /// Rows of the stacked map: 9p + 3k + l for 𝒢⁰, 18 + 6p + 2k + l (l < 2) for g𝒢¹.
        const R: usize = 30;
        let zg = GAUSS_ABSCISSA;
        let u = displacement(x_prev, x_cur);
        let mut gux = [0.0; N];
        let hess = &mut hess[..N * N];
        hess.fill(0.0);
        let mut e = 0.0;
        let mut gphi = [0.0; 18];
        let mut hp = [0.0; 18 * 18];
        let mut hm = [0.0; 18 * 18];
        let mut t = [[0.0; N]; R];
        for &[xi, eta] in &GAUSS_POINTS {
            for (zeta, h) in [(-zg, &mut hm), (zg, &mut hp)] {
                let GaussPoint { g, j, a } = gauss_kinematics(x_prev, &u, xi, eta, zeta)?;
                e += previous::phi_grad_hess(&a, &j, lam, mu, &mut gphi, h);
                accumulate_gradient(&gphi, &g, &mut gux);
            }
            let sum = to_prev_cur_hessian(&hp, &hm, 1.0);
            let dif = to_prev_cur_hessian(&hp, &hm, -1.0);
            let n = shape_functions(xi, eta);
            let gn = shape_derivatives(xi, eta);
            let gz = gn.map(|[x, y]| [zg * x, zg * y]);
            // t[r][(q, w, m)] = Σ_s K[r][s] 𝒢[s][(q, w, m)], K = [[S, D], [D, S]].
            for (r, tr) in t.iter_mut().enumerate() {
                let (r0, first) =
                    if r < 18 { (r, true) } else { (9 * ((r - 18) / 6) + 3 * ((r - 18) % 6 / 2) + r % 2, false) };
                let (k0, k1) = if first { (&sum, &dif) } else { (&dif, &sum) };
                let (a0, a1) = (&k0[18 * r0..18 * r0 + 18], &k1[18 * r0..18 * r0 + 18]);
                for q in 0..2 {
                    for a in 0..4 {
                        for m in 0..3 {
                            let c = 9 * q + 3 * m;
                            let col = DOFS * q + 6 * a + m;
                            tr[col] = a0[c] * gn[a][0] + a0[c + 1] * gn[a][1];
                            tr[col + 3] = a0[c + 2] * n[a] + a1[c] * gz[a][0] + a1[c + 1] * gz[a][1];
                        }
                    }
                }
            }
            // hess[row][c] += Σ_r 𝒢[r][row] t[r][c] for c ≥ row = (p, v, k).
            for p in 0..2 {
                for a in 0..4 {
                    for k in 0..3 {
                        let (r0, r1) = (9 * p + 3 * k, 18 + 6 * p + 2 * k);
                        let row = DOFS * p + 6 * a + k;
                        let (t0, t1) = (&t[r0][row..], &t[r0 + 1][row..]);
                        let out = &mut hess[row * N + row..(row + 1) * N];
                        let (g0, g1) = (gn[a][0], gn[a][1]);
                        for ((o, x), y) in out.iter_mut().zip(t0).zip(t1) {
                            *o += g0 * x + g1 * y;
                        }
                        let row = row + 3;
                        let (t0, t1, t2) = (&t[r0 + 2][row..], &t[r1][row..], &t[r1 + 1][row..]);
                        let out = &mut hess[row * N + row..(row + 1) * N];
                        let (g0, g1, g2) = (n[a], gz[a][0], gz[a][1]);
                        for (((o, x), y), z) in out.iter_mut().zip(t0).zip(t1).zip(t2) {
                            *o += g0 * x + g1 * y + g2 * z;
                        }
                    }
                }
            }
        }
        to_prev_cur(&gux, grad);
        for r in 1..N {
            for c in 0..r {
                hess[r * N + c] = hess[c * N + r];
            }
        }
        Some(e)
    }

    /// Energy, gradient and Hessian by dual numbers through φ and the chain rule written
    /// out entry by entry: ∂A/∂x_cur = G, ∂A/∂x_prev = −G, ∂J/∂x_prev = G.
    fn reference(x_prev: &[f64], x_cur: &[f64], lam: f64, mu: f64) -> (f64, Vec<f64>, Vec<f64>) {
        const N: usize = 2 * DOFS;
        let u = displacement(x_prev, x_cur);
        let (mut e, mut grad, mut hess) = (0.0, vec![0.0; N], vec![0.0; N * N]);
        for [xi, eta, zeta] in gauss_points() {
            let GaussPoint { g, j, a } = gauss_kinematics(x_prev, &u, xi, eta, zeta).unwrap();
            let ad: [Dual<18>; 9] = std::array::from_fn(|i| Dual::var(a[i], i));
            let jd: [Dual<18>; 9] = std::array::from_fn(|i| Dual::var(j[i], 9 + i));
            let mut gd = [Dual::<18>::cst(0.0); 18];
            e += phi(&ad, &jd, lam, mu, Some(&mut gd)).v;
            let dv: Vec<[f64; 18]> = (0..N)
                .map(|i| {
                    let (cur, v, k) = (i >= DOFS, (i % DOFS) / 3, i % 3);
                    let mut out = [0.0; 18];
                    for l in 0..3 {
                        out[3 * k + l] = if cur { g[v][l] } else { -g[v][l] };
                        out[9 + 3 * k + l] = if cur { 0.0 } else { g[v][l] };
                    }
                    out
                })
                .collect();
            for r in 0..N {
                grad[r] += (0..18).map(|s| gd[s].v * dv[r][s]).sum::<f64>();
                for c in 0..N {
                    let mut h = 0.0;
                    for s in 0..18 {
                        for t in 0..18 {
                            h += dv[r][s] * gd[s].d[t] * dv[c][t];
                        }
                    }
                    hess[r * N + c] += h;
                }
            }
        }
        (e, grad, hess)
    }

    /// A jittered curved element with tilted directors, turned by the rotation θ about
    /// `axis`, and a current configuration 0.2 r away (`r`: 48 values in [−1, 1]); `None`
    /// if the axis is too short or det J ≤ 10⁻³ somewhere. `thin` scales the directors.
    fn element(r: &[f64], axis: [f64; 3], theta: f64, thin: f64) -> Option<([f64; DOFS], Vec<f64>)> {
        let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if n <= 1e-2 {
            return None;
        }
        let k = axis.map(|v| v / n);
        let (c, s) = (theta.cos(), theta.sin());
        let rot = |v: [f64; 3]| {
            let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
            let cr = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
            [0, 1, 2].map(|i| v[i] * c + cr[i] * s + k[i] * kv * (1.0 - c))
        };
        let mut xp = [0.0; DOFS];
        for (a, [px, py]) in [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].into_iter().enumerate() {
            let q = &r[6 * a..6 * a + 6];
            xp[6 * a..6 * a + 3].copy_from_slice(&rot([px + 0.3 * q[0], py + 0.3 * q[1], 0.4 * q[2]]));
            let d = [0.05 * q[3], 0.05 * q[4], 0.1 + 0.04 * q[5]].map(|v| thin * v);
            xp[6 * a + 3..6 * a + 6].copy_from_slice(&rot(d));
        }
        if min_gauss_det(&xp) <= 1e-3 * thin {
            return None;
        }
        let xc = xp.iter().zip(&r[24..]).map(|(a, b)| a + 0.2 * b).collect();
        Some((xp, xc))
    }

    /// Largest |x − y| over the largest |y|.
    fn rel_err(x: &[f64], y: &[f64]) -> f64 {
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        x.iter().zip(y).fold(0.0f64, |m, (u, v)| m.max((u - v).abs())) / scale
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn derivatives_match_the_dual_number_chain_rule(
            r in prop::collection::vec(-1.0f64..1.0, 48),
            axis in prop::array::uniform3(-1.0f64..1.0),
            theta in -3.1f64..3.1,
        ) {
            let Some((xp, xc)) = element(&r, axis, theta, 1.0) else { return Err(TestCaseError::reject("degenerate")) };
            let (mut g, mut h) = ([0.0; 2 * DOFS], vec![0.0; 4 * DOFS * DOFS]);
            let e = step_energy_derivatives(&xp, &xc, 1.1, 0.7, &mut g, &mut h).unwrap();
            let (e0, g0, h0) = reference(&xp, &xc, 1.1, 0.7);
            prop_assert!((e - e0).abs() <= 1e-12 * e0.abs());
            prop_assert!(rel_err(&g, &g0) <= 1e-10, "gradient: {}", rel_err(&g, &g0));
            prop_assert!(rel_err(&h, &h0) <= 1e-10, "Hessian: {}", rel_err(&h, &h0));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// The moment form equals the chain through G at each Gauss point on the previous
        /// density to round-off, on thick and thin (directors down to 1 %) elements and
        /// any ν.
        #[test]
        fn moment_form_matches_the_previous_chain_through_g(
            r in prop::collection::vec(-1.0f64..1.0, 48),
            axis in prop::array::uniform3(-1.0f64..1.0),
            theta in -3.1f64..3.1,
            thin in prop::sample::select(vec![1.0, 0.3, 0.01]),
            nu in -0.9f64..0.49,
        ) {
            let Some((xp, xc)) = element(&r, axis, theta, thin) else { return Err(TestCaseError::reject("degenerate")) };
            let (lam, mu) = crate::Material::new(1.3, nu).unwrap().lame_3d();
            let (mut g, mut h) = ([0.0; 2 * DOFS], vec![0.0; 4 * DOFS * DOFS]);
            let (mut g0, mut h0) = ([0.0; 2 * DOFS], vec![0.0; 4 * DOFS * DOFS]);
            let e = step_energy_derivatives(&xp, &xc, lam, mu, &mut g, &mut h).unwrap();
            let e0 = previous_step_energy_derivatives(&xp, &xc, lam, mu, &mut g0, &mut h0).unwrap();
            prop_assert!((e - e0).abs() <= 1e-12 * e0.abs(), "energy {e} vs {e0}");
            prop_assert!(rel_err(&g, &g0) <= 1e-12, "gradient: {}", rel_err(&g, &g0));
            prop_assert!(rel_err(&h, &h0) <= 1e-12, "Hessian: {}", rel_err(&h, &h0));
        }
    }
}
