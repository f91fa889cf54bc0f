//! Exact-Hessian Newton with Levenberg-style damping and a backtracking line search.
//!
//! Each iteration assembles the block-tridiagonal sparse Hessian (lower triangle, pattern
//! fixed per level) and factors H + μI by sparse Cholesky (faer, space-time or AMD ordering, symbolic
//! analysis done once per level). μ starts at 0 and grows ×10 while the factorisation finds
//! H + μI not positive definite (the path energy is not convex far from the optimum);
//! it shrinks ×10 after each accepted step. Convergence: the Newton decrement
//! λ² = −∇Uᵀp ≤ `rtol`·U (or ≤ `atol`), or a full undamped step taken from
//! λ² ≤ 0.1·√rtol·U (quadratic convergence then puts the next decrement below the test),
//! or U ≤ the objective's `zero_energy` (U ≥ 0: a rigid motion's optimum is U = 0, where
//! the Hessian is singular and the decrement relative to U means nothing), or
//! ‖∇U‖ ≤ its `zero_gradient` (stationary at the problem's scale).

use super::objective::{backtrack, dot, norm, Objective};
use super::ordering;
use super::{IterInfo, LevelOutcome, StopReason};
use crate::energy::HessianPattern;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::SymbolicCholesky;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

/// Sparse Cholesky of matrices with one fixed lower-triangle pattern: the fill-reducing
/// ordering and supernodal symbolic analysis once ([`ordering::analyse`]: AMD or a
/// space-time ordering, whichever needs fewer flops), then numeric factorisations into
/// reused buffers (faer).
struct Factor<'p> {
    pattern: SymbolicSparseColMatRef<'p, u32>,
    symbolic: SymbolicCholesky<u32>,
    l_values: Vec<f64>,
    mem: MemBuffer,
}

impl<'p> Factor<'p> {
    fn new(pattern: &'p HessianPattern, per_frame: usize) -> Option<Self> {
        let n = pattern.n;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        let symbolic = ordering::analyse(sym, per_frame)?.symbolic;
        let req = StackReq::or(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        );
        let mem = MemBuffer::try_new(req).ok()?;
        Some(Factor { pattern: sym, l_values: vec![0.0; symbolic.len_val()], symbolic, mem })
    }

    /// Factor the matrix with lower-triangle `values` and solve for `rhs` in place;
    /// false if it is not numerically positive definite.
    fn solve(&mut self, values: &[f64], rhs: &mut [f64]) -> bool {
        let mat = SparseColMatRef::new(self.pattern, values);
        let stack = MemStack::new(&mut self.mem);
        match self.symbolic.factorize_numeric_llt(
            &mut self.l_values,
            mat,
            Side::Lower,
            Default::default(),
            Par::Seq,
            stack,
            Default::default(),
        ) {
            Ok(llt) => {
                let n = rhs.len();
                llt.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(rhs, n, 1),
                    Par::Seq,
                    MemStack::new(&mut self.mem),
                );
                true
            }
            Err(_) => false,
        }
    }
}

/// Smallest non-zero damping, relative to the mean Hessian diagonal.
const MU_MIN: f64 = 1e-6;

/// Newton settings.
#[derive(Clone, Copy, Debug)]
pub struct NewtonSettings {
    pub max_iterations: usize,
    pub rtol: f64,
    pub atol: f64,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings { max_iterations: 200, rtol: 1e-13, atol: 1e-300 }
    }
}

/// Minimise `obj` from its current coordinates. `on_iter` sees every iteration and may
/// cancel by returning false (then `None`).
pub fn minimize(
    obj: &mut Objective,
    pattern: &HessianPattern,
    s: &NewtonSettings,
    factorizations: &mut usize,
    on_iter: &mut dyn FnMut(&IterInfo) -> bool,
) -> Option<LevelOutcome> {
    let n = obj.fm.n_free;
    let mut x = obj.unknowns();
    if n == 0 {
        let e = obj.energy(&x).unwrap_or(f64::INFINITY);
        return Some(LevelOutcome { iterations: 0, energy: e, gradient_norm: 0.0, stop: StopReason::NoUnknowns });
    }
    let nnz = pattern.row_idx.len();
    let mut factor = Factor::new(pattern, obj.fm.per_frame)?;
    let mut g = vec![0.0; n];
    let mut values = vec![0.0; nnz];
    let mut shifted = vec![0.0; nnz];
    let mut p = vec![0.0; n];
    let mut x_new = vec![0.0; n];
    let mut mu_reg = 0.0f64;
    let mut last = (f64::INFINITY, f64::INFINITY);
    for it in 0..s.max_iterations {
        let e = obj.hessian(pattern, &x, &mut g, &mut values)?;
        let gn = norm(&g);
        last = (e, gn);
        if !on_iter(&IterInfo { iteration: it, energy: e, gradient_norm: gn }) {
            return None;
        }
        if e <= obj.zero_energy {
            // U at round-off of the problem's scale (a rigid motion): U ≥ 0, so nothing
            // can improve by more than U.
            return Some(LevelOutcome { iterations: it, energy: e, gradient_norm: gn, stop: StopReason::Converged });
        }
        if gn <= obj.zero_gradient {
            // Stationary at the problem's scale: a minimum if H is positive definite.
            *factorizations += 1;
            p.copy_from_slice(&g);
            let stop = if factor.solve(&values, &mut p) { StopReason::Converged } else { StopReason::Stationary };
            return Some(LevelOutcome { iterations: it, energy: e, gradient_norm: gn, stop });
        }
        let scale = (0..n).map(|c| values[pattern.col_ptr[c] as usize].abs()).sum::<f64>() / n as f64;
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let mut accepted = false;
        for _attempt in 0..40 {
            shifted.copy_from_slice(&values);
            if mu_reg > 0.0 {
                for c in 0..n {
                    shifted[pattern.col_ptr[c] as usize] += mu_reg * scale;
                }
            }
            *factorizations += 1;
            for i in 0..n {
                p[i] = -g[i];
            }
            if !factor.solve(&shifted, &mut p) {
                mu_reg = (mu_reg * 10.0).max(MU_MIN);
                continue;
            }
            let slope = dot(&g, &p);
            if !slope.is_finite() || slope >= 0.0 {
                mu_reg = (mu_reg * 10.0).max(MU_MIN);
                continue;
            }
            let decrement = -slope;
            // A damped decrement underestimates the true one; trust it only for tiny μ.
            if mu_reg < MU_MIN && (decrement <= s.rtol * e.abs() || decrement <= s.atol) {
                return Some(LevelOutcome {
                    iterations: it,
                    energy: e,
                    gradient_norm: gn,
                    stop: StopReason::Converged,
                });
            }
            match backtrack(obj, &x, e, &p, slope, 1.0, &mut x_new) {
                Some((alpha, e_new)) => {
                    std::mem::swap(&mut x, &mut x_new);
                    // An undamped full step from a decrement below √rtol·U lands, with
                    // Newton's quadratic convergence, at a decrement of order rtol·U or
                    // less: stop without factoring once more to confirm it.
                    if alpha == 1.0 && mu_reg == 0.0 && decrement <= s.rtol.sqrt() * 1e-1 * e.abs() {
                        let gn = obj.gradient(&x, &mut g).map(|_| norm(&g)).unwrap_or(f64::NAN);
                        return Some(LevelOutcome {
                            iterations: it + 1,
                            energy: e_new,
                            gradient_norm: gn,
                            stop: StopReason::Converged,
                        });
                    }
                    // A full step trusts the model more, a shortened one less.
                    mu_reg = if alpha == 1.0 { mu_reg / 10.0 } else { mu_reg * 10.0 };
                    if mu_reg < MU_MIN {
                        mu_reg = 0.0;
                    }
                    accepted = true;
                    break;
                }
                None => {
                    if decrement <= 1e-10 * e.abs() {
                        // Already at round-off level: no decrease is representable.
                        return Some(LevelOutcome {
                            iterations: it,
                            energy: e,
                            gradient_norm: gn,
                            stop: StopReason::Converged,
                        });
                    }
                    mu_reg = (mu_reg * 10.0).max(MU_MIN);
                }
            }
        }
        if !accepted {
            return Some(LevelOutcome {
                iterations: it,
                energy: e,
                gradient_norm: gn,
                stop: StopReason::LineSearchFailed,
            });
        }
    }
    let e = obj.energy(&x).unwrap_or(last.0);
    Some(LevelOutcome {
        iterations: s.max_iterations,
        energy: e,
        gradient_norm: last.1,
        stop: StopReason::MaxIterations,
    })
}
