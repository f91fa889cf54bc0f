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

/// Work vectors for [`pcg`], and where its last solve stopped (for [`resume`]).
pub struct CgWork {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    /// ‖b‖, bᵀM⁻¹b, the current rᵀM⁻¹r, and the iterations done.
    bn: f64,
    rz0: f64,
    rz: f64,
    iterations: usize,
}

impl CgWork {
    pub fn new(n: usize) -> CgWork {
        CgWork {
            r: vec![0.0; n],
            z: vec![0.0; n],
            p: vec![0.0; n],
            q: vec![0.0; n],
            bn: 0.0,
            rz0: 0.0,
            rz: 0.0,
            iterations: 0,
        }
    }

    /// (bᵀM⁻¹b, rᵀM⁻¹r, iterations) of the last solve, where it stopped.
    pub fn progress(&self) -> (f64, f64, usize) {
        (self.rz0, self.rz, self.iterations)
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
    /// ‖b − (H + shift·I)x‖ / ‖b‖, the true residual (NaN where the test did not read it).
    pub relative_residual: f64,
}

/// Solve (H + shift·I) x = b by conjugate gradients preconditioned with `precond`
/// (z = M⁻¹r, M symmetric positive definite, ≈ H + shift·I) from x = 0, until `done(rz0, rz, ‖r‖/‖b‖)` holds (rz = rᵀM⁻¹r, rz0
/// its first value): checked on the recurrence's residual, then, where the test reads
/// the residual, confirmed on the true one b − (H + shift·I)x (the recurrence drifts in
/// round-off). A solve that ran out of iterations can go on with [`resume`].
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
    w.bn = dot(b, b).sqrt();
    w.iterations = 0;
    x.iter_mut().for_each(|v| *v = 0.0);
    if w.bn == 0.0 {
        return Ok(CgOutcome { iterations: 0, rz0: 0.0, rz: 0.0, relative_residual: 0.0 });
    }
    w.r.copy_from_slice(b);
    precond(&w.r, &mut w.z);
    w.rz = dot(&w.r, &w.z);
    if w.rz.is_nan() || w.rz <= 0.0 {
        return Err((CgFailure::Preconditioner, 0));
    }
    w.rz0 = w.rz;
    w.p.copy_from_slice(&w.z);
    resume(col_ptr, row_idx, values, shift, precond, b, x, done, max_iterations, w)
}

/// Continue the [`pcg`] solve that `w` and `x` hold, of the same system with the same
/// preconditioner and test, for at most `more` iterations.
#[allow(clippy::too_many_arguments)]
pub fn resume(
    col_ptr: &[u32],
    row_idx: &[u32],
    values: &[f64],
    shift: f64,
    precond: &mut dyn FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    done: &dyn Fn(f64, f64, f64) -> bool,
    more: usize,
    w: &mut CgWork,
) -> Result<CgOutcome, (CgFailure, usize)> {
    let (bn, rz0) = (w.bn, w.rz0);
    let last = w.iterations + more;
    while w.iterations < last {
        w.iterations += 1;
        let it = w.iterations;
        sym_matvec(col_ptr, row_idx, values, shift, &w.p, &mut w.q);
        let pq = dot(&w.p, &w.q);
        if pq.is_nan() || pq <= 0.0 {
            return Err((CgFailure::NegativeCurvature, it));
        }
        let alpha = w.rz / pq;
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
            // A test that passes whatever the residual (Newton's on the factor reads rz
            // only) needs no product with H to confirm it.
            let true_r = if done(rz0, rz_new, f64::INFINITY) {
                f64::NAN
            } else {
                sym_matvec(col_ptr, row_idx, values, shift, x, &mut w.q);
                b.iter().zip(&w.q).map(|(bi, qi)| (bi - qi) * (bi - qi)).sum::<f64>().sqrt() / bn
            };
            if true_r.is_nan() || done(rz0, rz_new, true_r) {
                w.rz = rz_new;
                return Ok(CgOutcome { iterations: it, rz0, rz: rz_new, relative_residual: true_r });
            }
        }
        let beta = rz_new / w.rz;
        w.rz = rz_new;
        for (pi, zi) in w.p.iter_mut().zip(&w.z) {
            *pi = zi + beta * *pi;
        }
    }
    Err((CgFailure::MaxIterations, w.iterations))
}
