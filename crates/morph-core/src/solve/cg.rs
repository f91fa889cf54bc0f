//! Preconditioned conjugate gradients for the Newton systems (H + shift·I)·p = −g: the
//! inner solver shared by Newton's reuse of an earlier factorisation and by the
//! multigrid-in-time preconditioner ([`super::timegrid`]).

use super::objective::{dot, sym_matvec};

/// Why PCG stopped without a solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CgFailure {
    /// pᵀHp ≤ 0 for a search direction: H (+ shift) is not positive definite.
    NegativeCurvature,
    /// The preconditioner gave rᵀM⁻¹r ≤ 0 (not positive definite).
    Preconditioner,
    /// The residual did not fall below the tolerance within the iteration limit.
    MaxIterations,
}

/// Work vectors for [`pcg`].
pub struct CgWork {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl CgWork {
    pub fn new(n: usize) -> CgWork {
        CgWork { r: vec![0.0; n], z: vec![0.0; n], p: vec![0.0; n], q: vec![0.0; n] }
    }
}

/// What a [`pcg`] solve reached.
#[derive(Clone, Copy, Debug)]
pub struct CgOutcome {
    pub iterations: usize,
    /// bᵀM⁻¹b, the preconditioned norm² of the right-hand side (≈ bᵀH⁻¹b when M ≈ H).
    pub rz0: f64,
    /// rᵀM⁻¹r at the last preconditioner application.
    pub rz: f64,
    /// ‖b − (H + shift·I)x‖ / ‖b‖, the true residual.
    pub relative_residual: f64,
}

/// Solve (H + shift·I) x = b by conjugate gradients preconditioned with `precond`
/// (z = M⁻¹r, M symmetric positive definite, ≈ H + shift·I) from x = 0, until `done(rz0, rz, ‖r‖/‖b‖)` holds (rz = rᵀM⁻¹r, rz0
/// its first value): checked on the recurrence's residual, then confirmed on the true
/// residual b − (H + shift·I)x (the recurrence drifts in round-off).
#[allow(clippy::too_many_arguments)]
pub fn pcg(
    col_ptr: &[u32],
    row_idx: &[u32],
    values: &[f64],
    shift: f64,
    precond: &mut dyn FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    done: &dyn Fn(f64, f64, f64) -> bool,
    max_iterations: usize,
    w: &mut CgWork,
) -> Result<CgOutcome, (CgFailure, usize)> {
    let bn = dot(b, b).sqrt();
    x.iter_mut().for_each(|v| *v = 0.0);
    if bn == 0.0 {
        return Ok(CgOutcome { iterations: 0, rz0: 0.0, rz: 0.0, relative_residual: 0.0 });
    }
    w.r.copy_from_slice(b);
    precond(&w.r, &mut w.z);
    let mut rz = dot(&w.r, &w.z);
    if rz.is_nan() || rz <= 0.0 {
        return Err((CgFailure::Preconditioner, 0));
    }
    let rz0 = rz;
    w.p.copy_from_slice(&w.z);
    for it in 1..=max_iterations {
        sym_matvec(col_ptr, row_idx, values, shift, &w.p, &mut w.q);
        let pq = dot(&w.p, &w.q);
        if pq.is_nan() || pq <= 0.0 {
            return Err((CgFailure::NegativeCurvature, it));
        }
        let alpha = rz / pq;
        for ((xi, ri), (pi, qi)) in x.iter_mut().zip(w.r.iter_mut()).zip(w.p.iter().zip(&w.q)) {
            *xi += alpha * pi;
            *ri -= alpha * qi;
        }
        precond(&w.r, &mut w.z);
        let rz_new = dot(&w.r, &w.z);
        if rz_new.is_nan() || rz_new < 0.0 {
            return Err((CgFailure::Preconditioner, it));
        }
        if done(rz0, rz_new, dot(&w.r, &w.r).sqrt() / bn) {
            sym_matvec(col_ptr, row_idx, values, shift, x, &mut w.q);
            let true_r = b.iter().zip(&w.q).map(|(bi, qi)| (bi - qi) * (bi - qi)).sum::<f64>().sqrt() / bn;
            if done(rz0, rz_new, true_r) {
                return Ok(CgOutcome { iterations: it, rz0, rz: rz_new, relative_residual: true_r });
            }
        }
        let beta = rz_new / rz;
        rz = rz_new;
        for (pi, zi) in w.p.iter_mut().zip(&w.z) {
            *pi = zi + beta * *pi;
        }
    }
    Err((CgFailure::MaxIterations, max_iterations))
}
