//! The Gauss-point density φ(A, J) = ψ(A adj J) / det J with its exact gradient and
//! Hessian, written through its structure (a fraction of the operations of the expanded
//! sympy form in [`super::kernel`], against which it is tested).
//!
//! M = A adj J (bilinear in A and J), ψ(M) = λ*(tr M)² + 2μ|sym M|² = mᵀ C m / 2 with
//! m = vec M and C = ∂²ψ/∂m² constant; q = ψ(M), d = det J. With T = ∂m/∂v (4×8,
//! v = (A, J) row-major):
//!   ∇q = Tᵀ P (P = ∂ψ/∂m),  ∇²q = Tᵀ C T + Σ P_r ∂²m_r/∂v²  (the last term constant ±1),
//!   ∇φ = ∇q/d − q∇d/d²,
//!   ∇²φ = ∇²q/d − (∇q∇dᵀ + ∇d∇qᵀ)/d² − q∇²d/d² + 2q∇d∇dᵀ/d³.

/// Value, gradient (8) and Hessian (8×8 row-major, symmetric) of φ at (A, J); `dinv` =
/// 1 / det J.
#[inline]
pub fn phi_grad_hess(
    a: &[f64; 4],
    j: &[f64; 4],
    lam: f64,
    mu: f64,
    dinv: f64,
    grad: &mut [f64; 8],
    hess: &mut [f64; 64],
) -> f64 {
    let v = phi_grad_hess_upper(a, j, lam, mu, dinv, grad, hess);
    for r in 1..8 {
        for c in 0..r {
            hess[r * 8 + c] = hess[c * 8 + r];
        }
    }
    v
}

/// [`phi_grad_hess`] with only the upper triangle (r ≤ c) of the Hessian written.
///
/// The Tᵀ C T and ∇d terms combine into (1/d) T̃ᵀ C T̃ with T̃ = T − m ĝᵀ, ĝ = ∇d/d
/// (since 2q = mᵀ C m), and C acts on (m₀, m₃, m₁ + m₂) only: with Eᵢ those rows of
/// T̃, the Hessian is four weighted outer products, 2λ*(E₀+E₁)(E₀+E₁)ᵀ + 4μ(E₀E₀ᵀ +
/// E₁E₁ᵀ) + 2μE₂E₂ᵀ, over d, plus the sparse second-derivative terms.
/// The gradient is (T̃ᵀ P + q ĝ)/d.
#[inline]
pub fn phi_grad_hess_upper(
    a: &[f64; 4],
    j: &[f64; 4],
    lam: f64,
    mu: f64,
    dinv: f64,
    grad: &mut [f64; 8],
    hess: &mut [f64; 64],
) -> f64 {
    let [a0, a1, a2, a3] = *a;
    let [j0, j1, j2, j3] = *j;
    let m = [a0 * j3 - a1 * j2, -a0 * j1 + a1 * j0, a2 * j3 - a3 * j2, -a2 * j1 + a3 * j0];
    let tr = m[0] + m[3];
    let off = m[1] + m[2];
    let q = lam * tr * tr + 2.0 * mu * (m[0] * m[0] + m[3] * m[3] + 0.5 * off * off);
    // P = ∂ψ/∂m on (m₀, m₃, m₁ + m₂).
    let (p0, p3, p1) = (2.0 * lam * tr + 4.0 * mu * m[0], 2.0 * lam * tr + 4.0 * mu * m[3], 2.0 * mu * off);
    // ĝ on the J entries (zero on A).
    let gh = [j3 * dinv, -j2 * dinv, -j1 * dinv, j0 * dinv];
    let e0 = [j3, -j2, 0.0, 0.0, -m[0] * gh[0], -m[0] * gh[1], -a1 - m[0] * gh[2], a0 - m[0] * gh[3]];
    let e1 = [0.0, 0.0, -j1, j0, a3 - m[3] * gh[0], -a2 - m[3] * gh[1], -m[3] * gh[2], -m[3] * gh[3]];
    let e2 = [-j1, j0, j3, -j2, a1 - off * gh[0], -a0 - off * gh[1], -a3 - off * gh[2], a2 - off * gh[3]];
    let et: [f64; 8] = std::array::from_fn(|c| e0[c] + e1[c]);
    let (wt, w0, w2) = (2.0 * lam * dinv, 4.0 * mu * dinv, 2.0 * mu * dinv);
    let (vt, v0, v1, v2): ([f64; 8], [f64; 8], [f64; 8], [f64; 8]) = (
        std::array::from_fn(|c| wt * et[c]),
        std::array::from_fn(|c| w0 * e0[c]),
        std::array::from_fn(|c| w0 * e1[c]),
        std::array::from_fn(|c| w2 * e2[c]),
    );
    let qd = q * dinv;
    for r in 0..8 {
        let gh_r = if r >= 4 { gh[r - 4] } else { 0.0 };
        grad[r] = dinv * (p0 * e0[r] + p3 * e1[r] + p1 * e2[r]) + qd * gh_r;
        for c in r..8 {
            hess[r * 8 + c] = et[r] * vt[c] + e0[r] * v0[c] + e1[r] * v1[c] + e2[r] * v2[c];
        }
    }
    // Σ P_r ∂²m_r / d (pairs of an A and a J entry) and −q ∇²d / d² (pairs of J entries).
    let (pd0, pd1, pd3) = (p0 * dinv, p1 * dinv, p3 * dinv);
    let qd2 = qd * dinv;
    hess[7] += pd0;
    hess[8 + 6] -= pd0;
    hess[5] -= pd1;
    hess[8 + 4] += pd1;
    hess[16 + 7] += pd1;
    hess[24 + 6] -= pd1;
    hess[16 + 5] -= pd3;
    hess[24 + 4] += pd3;
    hess[32 + 7] -= qd2;
    hess[40 + 6] += qd2;
    qd
}
