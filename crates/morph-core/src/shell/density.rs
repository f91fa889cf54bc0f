//! The shell's Gauss-point density φ(A, J) = det J · ψ(sym(A J⁻¹)) with its exact gradient
//! and Hessian, written through its structure: about half the instructions of
//! differentiating the analytic gradient with [`super::dual::Dual`] numbers (6.7 k against
//! 12.7 k per Gauss point, callgrind), against which it is tested to round-off.
//!
//! ψ is a quadratic form, so φ = q / d with q = ψ(sym M), M = A adj J (bilinear in A,
//! quadratic in J) and d = det J (sym(A J⁻¹) = sym M / d, and ψ is homogeneous of degree 2).
//! Write J's columns c₀, c₁, c₂ (indices mod 3): row j of adj J is bⱼ = cⱼ₊₁ × cⱼ₊₂, which
//! is also ∂d/∂cⱼ, and d = c₀ · b₀. With P = ∂q/∂M = 2λ tr M I + 4μ sym M and
//! wⱼ = Σᵢ Aᵢⱼ Pᵢ (rows of W = Aᵀ P):
//!
//!   ∂q/∂Aᵢⱼ = Pᵢ · bⱼ,  ∂q/∂c_q = c_q₊₁ × w_q₊₂ − c_q₊₂ × w_q₊₁,
//!   ∇²q = Tᵀ C T + ∇²(W : adj J)|_W,
//!
//! T = ∂m/∂v (v = (A, J) row-major), C = ∂²q/∂m² (C δM = 2λ tr δM I + 2μ (δM + δMᵀ)).
//! The directions δM are sparse: ∂M/∂Aᵢⱼ has row i = bⱼ, and ∂M/∂J_pq (component p of c_q)
//! has row i = e_p × zᵢ_q with zᵢ_q = Aᵢ,q₊₂ c_q₊₁ − Aᵢ,q₊₁ c_q₊₂. The second term is
//! Pᵢ · ∂bⱼ/∂J_pq in the (Aᵢⱼ, J_pq) entries (cross products c × Pᵢ) and, between columns
//! cⱼ₊₁ and cⱼ₊₂, the skew block E(wⱼ), E(w)_ps = Σₜ ε_pst wₜ (W : adj J is a sum of triple
//! products wⱼ · (cⱼ₊₁ × cⱼ₊₂)); ∇²d has the same blocks E(cⱼ). With ∇φ = ∇q/d − q∇d/d²,
//!
//!   ∇²φ = (∇²q − (q/d) ∇²d)/d − (∇φ ∇dᵀ + ∇d ∇φᵀ)/d,
//!
//! the quotient rule's four terms gathered, so the skew blocks merge into E(wⱼ − (q/d) cⱼ).
//! [`phi_grad_hess_upper`] folds the ∇d terms into T (T̃ = T − m ĝᵀ), which makes Tᵀ C T
//! seven weighted outer products.

/// x × y.
#[inline]
fn cross(x: [f64; 3], y: [f64; 3]) -> [f64; 3] {
    [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]
}

#[inline]
fn dot(x: [f64; 3], y: [f64; 3]) -> f64 {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}

/// e_p × z.
#[inline]
fn e_cross(p: usize, z: [f64; 3]) -> [f64; 3] {
    match p {
        0 => [0.0, -z[2], z[1]],
        1 => [z[2], 0.0, -z[0]],
        _ => [-z[1], z[0], 0.0],
    }
}

/// φ(A, J) = det J · ψ(sym(A J⁻¹)), ψ(ε) = λ (tr ε)² + 2μ |ε|², with its gradient (18:
/// ∂/∂A then ∂/∂J, each row-major) and Hessian (18×18 row-major, symmetric). The caller
/// checks det J > 0.
pub fn phi_grad_hess(
    a: &[f64; 9],
    j: &[f64; 9],
    lam: f64,
    mu: f64,
    grad: &mut [f64; 18],
    hess: &mut [f64; 324],
) -> f64 {
    let v = phi_grad_hess_upper(a, j, lam, mu, grad, hess);
    for r in 1..18 {
        for col in 0..r {
            hess[18 * r + col] = hess[18 * col + r];
        }
    }
    v
}

/// [`phi_grad_hess`] with only the upper triangle (r ≤ c) of the Hessian written (the
/// rest of `hess` is left as it was).
///
/// With T̃ = T − m ĝᵀ (ĝ = ∇d/d, zero on A) and 2q = mᵀ C m, the Tᵀ C T term and the
/// quotient rule's ∇d terms combine into T̃ᵀ C T̃ / d, and C splits into seven weighted
/// outer products of rows of T̃: with τᵢ the row of Mᵢᵢ, σᵢₖ the sum of the rows of Mᵢₖ
/// and Mₖᵢ (i < k) and τ = Σᵢ τᵢ,
///
///   T̃ᵀ C T̃ = 2λ ττᵀ + 4μ Σᵢ τᵢτᵢᵀ + 2μ Σᵢ<ₖ σᵢₖσᵢₖᵀ,
///
/// so ∇²φ = (Σᵣ ωᵣ vᵣvᵣᵀ + P : ∇²M − (q/d) ∇²d) / d over those seven vᵣ with weights ωᵣ.
/// The same rows give ∇φ = (Σᵣ ωᵣ sᵣ vᵣ + q ĝ)/d, sᵣ = (tr M, Mᵢᵢ, Mᵢₖ + Mₖᵢ) the matching
/// combinations of M (T̃ᵀ P = ∇q − 2q ĝ), and 2q = Σᵣ ωᵣ sᵣ².
#[inline(never)]
pub fn phi_grad_hess_upper(
    a: &[f64; 9],
    j: &[f64; 9],
    lam: f64,
    mu: f64,
    grad: &mut [f64; 18],
    hess: &mut [f64; 324],
) -> f64 {
    phi_grad_hess_upper_in(&std::array::from_fn(|i| i), a, j, lam, mu, grad, hess)
}

/// The order (l, f, k) ↦ 6l + 3f + k of the 18 variables (A then J, each row-major: index
/// 9f + 3k + l) that groups them by the column l of A and J.
pub const BY_COLUMNS: [usize; 18] = {
    let mut o = [0; 18];
    let mut i = 0;
    while i < 18 {
        o[i] = 6 * (i % 3) + i / 3;
        i += 1;
    }
    o
};

/// [`phi_grad_hess_upper`] with the Hessian's variables in the order [`BY_COLUMNS`]
/// (variable i at row and column `BY_COLUMNS[i]`, the upper triangle in that order; the
/// gradient keeps the usual order).
#[inline(never)]
pub fn phi_grad_hess_upper_by_columns(
    a: &[f64; 9],
    j: &[f64; 9],
    lam: f64,
    mu: f64,
    grad: &mut [f64; 18],
    hess: &mut [f64; 324],
) -> f64 {
    phi_grad_hess_upper_in(&BY_COLUMNS, a, j, lam, mu, grad, hess)
}

/// [`phi_grad_hess_upper`] with variable i at row and column `order[i]` of `hess`.
#[inline(always)]
fn phi_grad_hess_upper_in(
    order: &[usize; 18],
    a: &[f64; 9],
    j: &[f64; 9],
    lam: f64,
    mu: f64,
    grad: &mut [f64; 18],
    hess: &mut [f64; 324],
) -> f64 {
    let c: [[f64; 3]; 3] = std::array::from_fn(|q| [j[q], j[3 + q], j[6 + q]]);
    let b = [cross(c[1], c[2]), cross(c[2], c[0]), cross(c[0], c[1])];
    let d = dot(c[0], b[0]);
    let dinv = 1.0 / d;
    let row = |i: usize| [a[3 * i], a[3 * i + 1], a[3 * i + 2]];
    let ar = [row(0), row(1), row(2)];
    // M = A adj J, row i = Σⱼ Aᵢⱼ bⱼ.
    let m: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|k| ar[i][0] * b[0][k] + ar[i][1] * b[1][k] + ar[i][2] * b[2][k]));
    // T̃: row 3i + k is ∂Mᵢₖ/∂v − Mᵢₖ ĝ, with ĝ at J_pq (index 9 + 3p + q) = b_q[p] / d.
    let z: [[[f64; 3]; 3]; 3] = std::array::from_fn(|qq| {
        let (q1, q2) = ((qq + 1) % 3, (qq + 2) % 3);
        std::array::from_fn(|i| std::array::from_fn(|k| ar[i][q2] * c[q1][k] - ar[i][q1] * c[q2][k]))
    });
    let gh: [f64; 9] = std::array::from_fn(|v| b[v % 3][v / 3] * dinv);
    // (columns in the storage order).
    let mut t = [[0.0; 18]; 9];
    for i in 0..3 {
        for k in 0..3 {
            let r = &mut t[3 * i + k];
            for (jj, bj) in b.iter().enumerate() {
                r[order[3 * i + jj]] = bj[k];
            }
            let mik = m[i][k];
            for (v, &g) in gh.iter().enumerate() {
                r[order[9 + v]] = -mik * g;
            }
        }
        for qq in 0..3 {
            for pp in 0..3 {
                let e = e_cross(pp, z[qq][i]);
                let col = order[9 + 3 * pp + qq];
                for (k, &ek) in e.iter().enumerate() {
                    t[3 * i + k][col] += ek;
                }
            }
        }
    }
    let sum = |x: &[f64; 18], y: &[f64; 18]| -> [f64; 18] { std::array::from_fn(|v| x[v] + y[v]) };
    let sums = [sum(&sum(&t[0], &t[4]), &t[8]), sum(&t[1], &t[3]), sum(&t[2], &t[6]), sum(&t[5], &t[7])];
    let v: [&[f64; 18]; 7] = [&sums[0], &t[0], &t[4], &t[8], &sums[1], &sums[2], &sums[3]];
    let tr = m[0][0] + m[1][1] + m[2][2];
    let s = [tr, m[0][0], m[1][1], m[2][2], m[0][1] + m[1][0], m[0][2] + m[2][0], m[1][2] + m[2][1]];
    let (l2, m2, m4) = (2.0 * lam, 2.0 * mu, 4.0 * mu);
    let om = [l2, m4, m4, m4, m2, m2, m2];
    let q = 0.5 * (0..7).map(|r| om[r] * s[r] * s[r]).sum::<f64>();
    let qd = q * dinv;
    for (i, g) in grad.iter_mut().enumerate() {
        let lin = (0..7).map(|r| om[r] * s[r] * v[r][order[i]]).sum::<f64>();
        *g = lin * dinv + if i < 9 { 0.0 } else { qd * gh[i - 9] };
    }
    // The outer products, summed in registers.
    let u: [[f64; 7]; 18] = std::array::from_fn(|o| std::array::from_fn(|r| om[r] * dinv * v[r][o]));
    let h = hess;
    for (r, ur) in u.iter().enumerate() {
        for c in r..18 {
            h[18 * r + c] = ur[0] * v[0][c]
                + ur[1] * v[1][c]
                + ur[2] * v[2][c]
                + ur[3] * v[3][c]
                + ur[4] * v[4][c]
                + ur[5] * v[5][c]
                + ur[6] * v[6][c];
        }
    }
    let at = |i: usize, k: usize| {
        let (x, y) = (order[i], order[k]);
        18 * x.min(y) + x.max(y)
    };
    // P = ∂q/∂M and wⱼ = Σᵢ Aᵢⱼ Pᵢ, for the second derivatives of M and d, over d.
    let (lt, m4d) = (l2 * tr * dinv, m4 * dinv);
    let (p01, p02, p12) = (m2 * dinv * s[4], m2 * dinv * s[5], m2 * dinv * s[6]);
    let p = [[lt + m4d * m[0][0], p01, p02], [p01, lt + m4d * m[1][1], p12], [p02, p12, lt + m4d * m[2][2]]];
    let w: [[f64; 3]; 3] = std::array::from_fn(|jj| {
        std::array::from_fn(|k| ar[0][jj] * p[0][k] + ar[1][jj] * p[1][k] + ar[2][jj] * p[2][k])
    });
    // P : ∂²M/∂Aᵢⱼ∂J_pq: Pᵢ · (e_p × c_q₊₁) at j = q + 2, Pᵢ · (c_q₊₂ × e_p) at j = q + 1.
    for (i, pi) in p.iter().enumerate() {
        let x: [[f64; 3]; 3] = std::array::from_fn(|k| cross(c[k], *pi));
        for qq in 0..3 {
            let (q1, q2) = ((qq + 1) % 3, (qq + 2) % 3);
            for (pp, (&x1, &x2)) in x[q1].iter().zip(&x[q2]).enumerate() {
                let col = 9 + 3 * pp + qq;
                h[at(3 * i + q2, col)] += x1;
                h[at(3 * i + q1, col)] -= x2;
            }
        }
    }
    // Between c_{j+1} and c_{j+2}: E(wⱼ − (q/d) cⱼ) / d.
    let qd2 = qd * dinv;
    for jj in 0..3 {
        let (j1, j2) = ((jj + 1) % 3, (jj + 2) % 3);
        let v: [f64; 3] = std::array::from_fn(|k| w[jj][k] - qd2 * c[jj][k]);
        let e = [[0.0, v[2], -v[1]], [-v[2], 0.0, v[0]], [v[1], -v[0], 0.0]];
        for (pp, er) in e.iter().enumerate() {
            for (s, &val) in er.iter().enumerate() {
                h[at(9 + 3 * pp + j1, 9 + 3 * s + j2)] += val;
            }
        }
    }
    qd
}

/// The density's Hessian as it was before the outer-product form of
/// [`phi_grad_hess_upper`] (C applied to each δM, the quotient rule's rank-two terms
/// added last): the reference the element's derivatives are compared with to round-off.
#[cfg(all(test, not(target_arch = "wasm32")))]
pub(super) mod previous {
    use super::{cross, dot, e_cross};

    /// φ(A, J) = det J · ψ(sym(A J⁻¹)), ψ(ε) = λ (tr ε)² + 2μ |ε|², with its gradient (18:
    /// ∂/∂A then ∂/∂J, each row-major) and Hessian (18×18 row-major, symmetric). The caller
    /// checks det J > 0.
    pub fn phi_grad_hess(
        a: &[f64; 9],
        j: &[f64; 9],
        lam: f64,
        mu: f64,
        grad: &mut [f64; 18],
        hess: &mut [f64; 324],
    ) -> f64 {
        let c: [[f64; 3]; 3] = std::array::from_fn(|q| [j[q], j[3 + q], j[6 + q]]);
        let b = [cross(c[1], c[2]), cross(c[2], c[0]), cross(c[0], c[1])];
        let d = dot(c[0], b[0]);
        let dinv = 1.0 / d;
        let row = |i: usize| [a[3 * i], a[3 * i + 1], a[3 * i + 2]];
        let ar = [row(0), row(1), row(2)];
        // M = A adj J, row i = Σⱼ Aᵢⱼ bⱼ.
        let m: [[f64; 3]; 3] = std::array::from_fn(|i| {
            std::array::from_fn(|k| ar[i][0] * b[0][k] + ar[i][1] * b[1][k] + ar[i][2] * b[2][k])
        });
        let tr = m[0][0] + m[1][1] + m[2][2];
        let (s01, s02, s12) = (0.5 * (m[0][1] + m[1][0]), 0.5 * (m[0][2] + m[2][0]), 0.5 * (m[1][2] + m[2][1]));
        let ss = m[0][0] * m[0][0] + m[1][1] * m[1][1] + m[2][2] * m[2][2] + 2.0 * (s01 * s01 + s02 * s02 + s12 * s12);
        let q = lam * tr * tr + 2.0 * mu * ss;
        let (lt, m4) = (2.0 * lam * tr, 4.0 * mu);
        let p = [
            [lt + m4 * m[0][0], m4 * s01, m4 * s02],
            [m4 * s01, lt + m4 * m[1][1], m4 * s12],
            [m4 * s02, m4 * s12, lt + m4 * m[2][2]],
        ];
        // wⱼ = Σᵢ Aᵢⱼ Pᵢ.
        let w: [[f64; 3]; 3] = std::array::from_fn(|jj| {
            std::array::from_fn(|k| ar[0][jj] * p[0][k] + ar[1][jj] * p[1][k] + ar[2][jj] * p[2][k])
        });

        // ∇q and ∇d; J_pq is index 9 + 3p + q (component p of c_q).
        let mut gq = [0.0; 18];
        let mut gd = [0.0; 18];
        for i in 0..3 {
            for jj in 0..3 {
                gq[3 * i + jj] = dot(p[i], b[jj]);
            }
        }
        for qq in 0..3 {
            let (q1, q2) = ((qq + 1) % 3, (qq + 2) % 3);
            let x = cross(c[q1], w[q2]);
            let y = cross(c[q2], w[q1]);
            for pp in 0..3 {
                gq[9 + 3 * pp + qq] = x[pp] - y[pp];
                gd[9 + 3 * pp + qq] = b[qq][pp];
            }
        }
        let qd = q * dinv;
        for r in 0..18 {
            grad[r] = (gq[r] - qd * gd[r]) * dinv;
        }

        // δM for the J variables (rows e_p × zᵢ_q) and C δM for all 18.
        let z: [[[f64; 3]; 3]; 3] = std::array::from_fn(|qq| {
            let (q1, q2) = ((qq + 1) % 3, (qq + 2) % 3);
            std::array::from_fn(|i| std::array::from_fn(|k| ar[i][q2] * c[q1][k] - ar[i][q1] * c[q2][k]))
        });
        let dm: [[f64; 9]; 9] = std::array::from_fn(|v| {
            let (pp, qq) = (v / 3, v % 3);
            let rows = z[qq].map(|zi| e_cross(pp, zi));
            std::array::from_fn(|k| rows[k / 3][k % 3])
        });
        let (l2, m2) = (2.0 * lam, 2.0 * mu);
        let c_of = |x: &[f64; 9]| -> [f64; 9] {
            let t = l2 * (x[0] + x[4] + x[8]);
            std::array::from_fn(|k| {
                let (r, s) = (k / 3, k % 3);
                m2 * (x[k] + x[3 * s + r]) + if r == s { t } else { 0.0 }
            })
        };
        let n: [[f64; 9]; 18] = std::array::from_fn(|v| {
            if v < 9 {
                let (i, jj) = (v / 3, v % 3);
                c_of(&std::array::from_fn(|k| if k / 3 == i { b[jj][k % 3] } else { 0.0 }))
            } else {
                c_of(&dm[v - 9])
            }
        });

        // Upper triangle of ∇²q − (q/d) ∇²d, built in place in `hess`. Rows in A: δM has the
        // single row i = bⱼ.
        let h = hess;
        for i in 0..3 {
            for (jj, bj) in b.iter().enumerate() {
                let r = 3 * i + jj;
                for col in r..18 {
                    let nc = &n[col];
                    h[18 * r + col] = bj[0] * nc[3 * i] + bj[1] * nc[3 * i + 1] + bj[2] * nc[3 * i + 2];
                }
            }
        }
        for (v, dv) in dm.iter().enumerate() {
            let r = 9 + v;
            for u in v..9 {
                h[18 * r + 9 + u] = dv.iter().zip(&n[9 + u]).map(|(x, y)| x * y).sum::<f64>();
            }
        }
        // P : ∂²M/∂Aᵢⱼ∂J_pq: Pᵢ · (e_p × c_q₊₁) at j = q + 2, Pᵢ · (c_q₊₂ × e_p) at j = q + 1.
        for (i, pi) in p.iter().enumerate() {
            let x: [[f64; 3]; 3] = std::array::from_fn(|k| cross(c[k], *pi));
            for qq in 0..3 {
                let (q1, q2) = ((qq + 1) % 3, (qq + 2) % 3);
                for (pp, (&x1, &x2)) in x[q1].iter().zip(&x[q2]).enumerate() {
                    let col = 9 + 3 * pp + qq;
                    h[18 * (3 * i + q2) + col] += x1;
                    h[18 * (3 * i + q1) + col] -= x2;
                }
            }
        }
        // Between c_{j+1} and c_{j+2}: E(wⱼ − (q/d) cⱼ).
        for jj in 0..3 {
            let (j1, j2) = ((jj + 1) % 3, (jj + 2) % 3);
            let v: [f64; 3] = std::array::from_fn(|k| w[jj][k] - qd * c[jj][k]);
            let e = [[0.0, v[2], -v[1]], [-v[2], 0.0, v[0]], [v[1], -v[0], 0.0]];
            for (pp, er) in e.iter().enumerate() {
                for (s, &val) in er.iter().enumerate() {
                    let (r, col) = (9 + 3 * pp + j1, 9 + 3 * s + j2);
                    h[18 * r.min(col) + r.max(col)] += val;
                }
            }
        }
        for r in 0..18 {
            let (gr, dr) = (grad[r], gd[r]);
            for ((x, &gc), &dc) in h[18 * r + r..18 * r + 18].iter_mut().zip(&grad[r..]).zip(&gd[r..]) {
                *x = (*x - gr * dc - dr * gc) * dinv;
            }
        }
        for r in 1..18 {
            for col in 0..r {
                h[18 * r + col] = h[18 * col + r];
            }
        }
        qd
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::super::dual::{Dual, Scalar};
    use super::super::element::phi;
    use super::*;
    use proptest::prelude::*;

    /// φ and its gradient and Hessian by dual numbers (the reference).
    fn reference(a: &[f64; 9], j: &[f64; 9], lam: f64, mu: f64) -> (f64, [f64; 18], [f64; 324]) {
        let ad: [Dual<18>; 9] = std::array::from_fn(|i| Dual::var(a[i], i));
        let jd: [Dual<18>; 9] = std::array::from_fn(|i| Dual::var(j[i], 9 + i));
        let mut gd = [Dual::<18>::cst(0.0); 18];
        let e = phi(&ad, &jd, lam, mu, Some(&mut gd)).v;
        let mut h = [0.0; 324];
        for r in 0..18 {
            h[18 * r..18 * r + 18].copy_from_slice(&gd[r].d);
        }
        (e, gd.map(|d| d.v), h)
    }

    /// Largest |x − y| over the largest |y|.
    fn rel_err(x: &[f64], y: &[f64]) -> f64 {
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
        x.iter().zip(y).fold(0.0f64, |m, (u, v)| m.max((u - v).abs())) / scale
    }

    /// Rotation by θ about a unit-normalised axis, row-major.
    fn rotation(axis: [f64; 3], theta: f64) -> [f64; 9] {
        let n = dot(axis, axis).sqrt();
        let k = axis.map(|v| v / n);
        let (c, s) = (theta.cos(), theta.sin());
        std::array::from_fn(|i| {
            let (r, col) = (i / 3, i % 3);
            let skew = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
            (if r == col { c } else { 0.0 }) + s * skew[r][col] + (1.0 - c) * k[r] * k[col]
        })
    }

    fn matmul(x: &[f64; 9], y: &[f64; 9]) -> [f64; 9] {
        std::array::from_fn(|i| {
            let (r, c) = (i / 3, i % 3);
            x[3 * r] * y[c] + x[3 * r + 1] * y[3 + c] + x[3 * r + 2] * y[6 + c]
        })
    }

    fn check(a: &[f64; 9], j: &[f64; 9], lam: f64, mu: f64) -> Result<(), TestCaseError> {
        let (e0, g0, h0) = reference(a, j, lam, mu);
        let mut g = [0.0; 18];
        let mut h = [0.0; 324];
        let e = phi_grad_hess(a, j, lam, mu, &mut g, &mut h);
        prop_assert!((e - e0).abs() <= 1e-12 * e0.abs().max(1e-300), "φ {e} vs {e0}");
        prop_assert!(rel_err(&g, &g0) <= 1e-10, "gradient: {}", rel_err(&g, &g0));
        prop_assert!(rel_err(&h, &h0) <= 1e-10, "Hessian: {}", rel_err(&h, &h0));
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Random A and J = R (I + S) with R a rotation by up to a full turn and S a shear
        /// and stretch of up to ±0.9 per entry (kept when det J > 0.02): strongly sheared
        /// and rotated reference configurations.
        #[test]
        fn structured_derivatives_match_dual_numbers(
            a in prop::array::uniform9(-1.0f64..1.0),
            s in prop::array::uniform9(-0.9f64..0.9),
            axis in prop::array::uniform3(-1.0f64..1.0),
            theta in -std::f64::consts::PI..std::f64::consts::PI,
            scale in 0.05f64..20.0,
            nu in -0.5f64..0.45,
        ) {
            prop_assume!(dot(axis, axis) > 1e-4);
            let mut stretch = s.map(|v| scale * v);
            for k in [0, 4, 8] {
                stretch[k] += scale;
            }
            let j = matmul(&rotation(axis, theta), &stretch);
            let det = j[0] * (j[4] * j[8] - j[5] * j[7]) - j[1] * (j[3] * j[8] - j[5] * j[6])
                + j[2] * (j[3] * j[7] - j[4] * j[6]);
            prop_assume!(det > 0.02 * scale * scale * scale);
            let (lam, mu) = crate::Material::new(1.7, nu).unwrap().lame_3d();
            check(&a, &j, lam, mu)?;
        }
    }

    #[test]
    fn structured_derivatives_match_dual_numbers_on_a_thin_sheared_brick() {
        // A shell-like J: thin through the thickness, sheared in-plane, tilted director.
        let (lam, mu) = crate::Material::new(2.0, 0.3).unwrap().lame_3d();
        let j = matmul(&rotation([0.2, -0.7, 0.4], 2.1), &[1.3, 0.9, 0.02, -0.1, 0.4, 0.03, 0.05, -0.2, 0.05]);
        let a = [0.3, -0.2, 0.01, 0.5, 0.1, -0.03, -0.4, 0.7, 0.02];
        check(&a, &j, lam, mu).unwrap();
    }
}
