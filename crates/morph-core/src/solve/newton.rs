//! Exact-Hessian Newton with Levenberg-style damping and a backtracking line search
//! (which extends a damped step that did what its model said: [`EXTRA_AGREE`]).
//!
//! Each iteration assembles the block-tridiagonal sparse Hessian (lower triangle, pattern
//! fixed per level) and factors H + μI by sparse Cholesky (faer, space-time or AMD ordering, symbolic
//! analysis done once per level). μ starts at 0 and grows ×10 while the factorisation finds
//! H + μI not positive definite (the path energy is not convex far from the optimum),
//! the first time from 0 to [`NewtonSettings::first_damping`] (a ladder level's
//! predecessor's μ) or [`MU_MIN`]; it shrinks ×10 after each accepted step full-length,
//! to 0 below MU_MIN (below [`CRAWL_MU_MIN`] once H was indefinite at μ = 0 after a
//! step had been accepted). While μ = 0
//! the Hessian is first tried without factoring it: conjugate gradients on the exact H,
//! preconditioned by the last factorisation (of an earlier iterate's H), which near the
//! optimum changes little; a few iterations cost far less than a factorisation, and when they do not converge (or
//! meet non-positive curvature) the step is factored as before; near the optimum a solve
//! that ran out of iterations goes on if its rate so far reaches the tolerance within as
//! many again (`grace`). The stop tests below read
//! a CG step only when it was solved to 1 % of the test's own threshold (see
//! `newton_cg`). Levels whose factorisation has at least [`SINGLE_PRECISION_FLOPS`]
//! multiply-adds factor H + μI in single precision instead (half the memory traffic, twice
//! the SIMD lanes) and solve every step by CG on the double-precision H preconditioned with
//! it, to the same tolerances; a level whose Hessians single precision does not serve (CG
//! not converging in `SINGLE_MAX_ITERATIONS` = 30 iterations) goes back to double-precision factors.
//! Levels whose space-time factorisation would be expensive (at least
//! [`NewtonSettings::time_grid_flops_ratio`] multiply-adds per frame and spatial block
//! factor entry: large 2D meshes at many steps) never factor the space-time matrix: each
//! step is solved by conjugate gradients preconditioned with multigrid in time
//! ([`timegrid`]: only every frame's spatial block is factored, single-threaded), damped by the same μ when a block or H is not positive
//! definite, and read by the stop tests only when solved to a relative residual of 1e-6
//! and within 1 % of their threshold (`time_grid_step`). The preconditioner is set up
//! afresh for every step: kept from the previous iterate (as the factor is) it cost more
//! PCG iterations than the setups it saved (swirl256: 6.1 s instead of 3.9 s).
//! A warm-started re-solve with the pattern of the solve before it (an editor drag) starts
//! from that solve's last undamped factor as the CG preconditioner
//! ([`NewtonSettings::kept_factor`]) and factors only when CG on it fails.
//! Convergence: the Newton decrement
//! λ² = −∇Uᵀp ≤ `rtol`·U (or ≤ `atol`), or a full undamped step taken from
//! λ² ≤ 0.1·√rtol·U (quadratic convergence then puts the next decrement below the test),
//! or U ≤ the objective's `zero_energy` (U ≥ 0: a rigid motion's optimum is U = 0, where
//! the Hessian is singular and the decrement relative to U means nothing), or
//! ‖∇U‖ ≤ its `zero_gradient` (stationary at the problem's scale).

use super::cg;
use super::objective::{backtrack, dot, norm, Assembled, Objective};
use super::ordering;
use super::split::Split;
use super::timegrid::{self, TimeGrid};
use super::{IterInfo, LevelOutcome, StopReason};
use crate::energy::HessianPattern;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky};
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Conj, MatMut, Par};
use std::cell::RefCell;
use std::rc::Rc;

/// Sparse Cholesky of matrices with one fixed lower-triangle pattern: the fill-reducing
/// ordering and supernodal symbolic analysis once (or reused: [`analysis`]) ([`ordering::analyse`]: AMD or a
/// space-time ordering, whichever needs fewer flops), then numeric factorisations into
/// reused buffers (faer), in double precision or, as a preconditioner only, in single
/// precision ([`Factor::factor_single`]).
struct Factor<'p> {
    pattern: SymbolicSparseColMatRef<'p, u32>,
    symbolic: Rc<SymbolicCholesky<u32>>,
    /// The double-precision factor; allocated on first use.
    l_values: Vec<f64>,
    /// The single-precision factor and the matrix rounded to single; allocated on first use.
    l_single: Vec<f32>,
    a_single: Vec<f32>,
    /// Right-hand sides rounded to single.
    rhs_single: Vec<f32>,
    mem: MemBuffer,
    /// Which factor holds the last successful factorisation (a failed one overwrites it).
    valid: Precision,
    /// Whether that factorisation was of H itself (μ = 0): only such a factor preconditions
    /// CG steps before a factorisation is tried, and only such a factor is kept.
    undamped: bool,
    /// The split factorisation over two threads, which then replaces faer's factor
    /// ([`super::split`], [`SPLIT_FLOPS`]).
    split: Option<Box<Split>>,
}

/// Levels whose factorisation needs at least this many multiply-adds factor by [`super::split`]
/// on two threads when the solve has them ([`NewtonSettings::threads`]), if the split's
/// larger half needs at most [`SPLIT_SHARE`] of them.
pub const SPLIT_FLOPS: f64 = 2.0e8;

/// The largest share of the whole factor's multiply-adds the split's larger half may need.
pub const SPLIT_SHARE: f64 = 0.75;

/// Which factor of a [`Factor`] is valid.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Precision {
    None,
    Double,
    Single,
}

/// The last symbolic analysis and the pattern it is of. Re-solves of one problem at one
/// step count (the editor's drags) have the same pattern: they skip the ordering and the
/// analysis (about a third of a 16-step gymnast re-solve), and start from the last
/// factor of that pattern as the CG preconditioner instead of factoring at once.
struct LastAnalysis {
    per_frame: usize,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    symbolic: Rc<SymbolicCholesky<u32>>,
    /// The ordering it was analysed with ([`ordering::Analysis::chosen`]).
    chosen: &'static str,
    /// The last valid factor of a level with this analysis (left by [`Factor`]'s drop).
    factor: Option<KeptFactor>,
}

/// A factor's values and their precision, kept between solves.
struct KeptFactor {
    valid: Precision,
    l_values: Vec<f64>,
    l_single: Vec<f32>,
}

thread_local! {
    static LAST_ANALYSIS: RefCell<Option<LastAnalysis>> = const { RefCell::new(None) };
}

/// Patterns up to this many stored entries are kept for [`analysis`] (4 MB of row indices;
/// an editor mesh at a drag's 16 steps is far below, a large ladder level is not kept).
const LAST_ANALYSIS_MAX_ENTRIES: usize = 1 << 20;

/// Factors up to this many entries are kept with their analysis (16 MB in double
/// precision; the gymnast at a drag's 16 steps has 0.19 M).
const KEPT_FACTOR_MAX_ENTRIES: usize = 1 << 21;

/// What [`analysis`] gives a level.
struct LevelAnalysis {
    symbolic: Rc<SymbolicCholesky<u32>>,
    /// The ordering's name.
    chosen: &'static str,
    /// The last factor of this analysis, if one was kept.
    kept: Option<KeptFactor>,
}

/// The analysis of `pattern`: the last one if it was of the same pattern (with the last
/// factor of it, if one was kept), else a new one (which then becomes the last, if its
/// pattern is small enough to keep a copy of), with the name of its ordering.
/// `time_major_only`: a new analysis tries no other space-time ordering.
fn analysis(pattern: &HessianPattern, per_frame: usize, time_major_only: bool) -> Option<LevelAnalysis> {
    let same =
        |l: &LastAnalysis| l.per_frame == per_frame && l.col_ptr == pattern.col_ptr && l.row_idx == pattern.row_idx;
    let last = LAST_ANALYSIS.with(|c| c.borrow_mut().take());
    if let Some(mut hit) = last.filter(|l| same(l)) {
        let (symbolic, chosen) = (hit.symbolic.clone(), hit.chosen);
        let kept = hit.factor.take();
        LAST_ANALYSIS.with(|c| *c.borrow_mut() = Some(hit));
        return Some(LevelAnalysis { symbolic, chosen, kept });
    }
    let n = pattern.n;
    let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
    let analysed = ordering::analyse(sym, per_frame, time_major_only)?;
    let (symbolic, chosen) = (Rc::new(analysed.symbolic), analysed.chosen);
    if pattern.row_idx.len() <= LAST_ANALYSIS_MAX_ENTRIES {
        LAST_ANALYSIS.with(|c| {
            *c.borrow_mut() = Some(LastAnalysis {
                per_frame,
                col_ptr: pattern.col_ptr.clone(),
                row_idx: pattern.row_idx.clone(),
                symbolic: symbolic.clone(),
                chosen,
                factor: None,
            })
        });
    }
    Some(LevelAnalysis { symbolic, chosen, kept: None })
}

/// A factor whose analysis is the kept one leaves its values there when it is dropped.
impl Drop for Factor<'_> {
    fn drop(&mut self) {
        if self.split.is_some()
            || self.valid == Precision::None
            || !self.undamped
            || self.symbolic.len_val() > KEPT_FACTOR_MAX_ENTRIES
        {
            return;
        }
        LAST_ANALYSIS.with(|c| {
            if let Some(last) = c.borrow_mut().as_mut().filter(|l| Rc::ptr_eq(&l.symbolic, &self.symbolic)) {
                last.factor = Some(KeptFactor {
                    valid: self.valid,
                    l_values: std::mem::take(&mut self.l_values),
                    l_single: std::mem::take(&mut self.l_single),
                });
            }
        });
    }
}

impl<'p> Factor<'p> {
    fn new(pattern: &'p HessianPattern, symbolic: Rc<SymbolicCholesky<u32>>, split: Option<Split>) -> Option<Self> {
        let par = Par::Seq;
        let n = pattern.n;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
        // A split factor has its own scratch.
        let req = if split.is_some() {
            StackReq::EMPTY
        } else {
            StackReq::any_of(&[
                symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
                symbolic.solve_in_place_scratch::<f64>(1, par),
                symbolic.factorize_numeric_llt_scratch::<f32>(par, Default::default()),
                symbolic.solve_in_place_scratch::<f32>(1, par),
            ])
        };
        let mem = MemBuffer::try_new(req).ok()?;
        Some(Factor {
            pattern: sym,
            l_values: Vec::new(),
            l_single: Vec::new(),
            a_single: Vec::new(),
            rhs_single: Vec::new(),
            symbolic,
            mem,
            valid: Precision::None,
            undamped: false,
            split: split.map(Box::new),
        })
    }

    /// Take a kept factor (of an earlier solve with this analysis) as the last one (not
    /// into a split factor, which keeps none).
    fn adopt(&mut self, kept: KeptFactor) {
        if self.split.is_some() {
            return;
        }
        (self.valid, self.l_values, self.l_single) = (kept.valid, kept.l_values, kept.l_single);
        self.undamped = true;
    }

    /// Solve with the last successful factorisation in place (M⁻¹·rhs, a preconditioner).
    fn apply(&mut self, rhs: &mut [f64]) {
        if let Some(split) = &mut self.split {
            split.apply(rhs, self.valid == Precision::Single);
            return;
        }
        let n = rhs.len();
        match self.valid {
            Precision::Double => LltRef::new(&self.symbolic, &self.l_values).solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(rhs, n, 1),
                Par::Seq,
                MemStack::new(&mut self.mem),
            ),
            Precision::Single => {
                self.rhs_single.clear();
                self.rhs_single.extend(rhs.iter().map(|&v| v as f32));
                LltRef::new(&self.symbolic, &self.l_single).solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(&mut self.rhs_single, n, 1),
                    Par::Seq,
                    MemStack::new(&mut self.mem),
                );
                for (r, &v) in rhs.iter_mut().zip(&self.rhs_single) {
                    *r = v as f64;
                }
            }
            Precision::None => unreachable!("apply needs a factorisation"),
        }
    }

    /// Factor the matrix with lower-triangle `values` and solve for `rhs` in place;
    /// false if it is not numerically positive definite.
    fn solve(&mut self, values: &[f64], rhs: &mut [f64]) -> bool {
        let ok = if let Some(split) = &mut self.split {
            split.factor(values, 0.0, false)
        } else {
            if self.l_values.is_empty() {
                self.l_values = vec![0.0; self.symbolic.len_val()];
            }
            ordering::factorize(&self.symbolic, self.pattern, values, &mut self.l_values, &mut self.mem)
        };
        self.valid = if ok { Precision::Double } else { Precision::None };
        if ok {
            self.apply(rhs);
        }
        ok
    }

    /// Factor the matrix with lower-triangle `values` plus `shift`·I (every column holds its
    /// diagonal first), rounded to single precision (half the memory traffic and twice the
    /// SIMD lanes of [`Factor::solve`]), for use through [`Factor::apply`] as a
    /// preconditioner; false if it is not positive definite in single precision.
    fn factor_single(&mut self, values: &[f64], shift: f64) -> bool {
        if let Some(split) = &mut self.split {
            let ok = split.factor(values, shift, true);
            self.valid = if ok { Precision::Single } else { Precision::None };
            return ok;
        }
        if self.l_single.is_empty() {
            self.l_single = vec![0.0; self.symbolic.len_val()];
        }
        self.a_single.clear();
        self.a_single.extend(values.iter().map(|&v| v as f32));
        if shift > 0.0 {
            for &d in &self.pattern.col_ptr()[..self.pattern.ncols()] {
                let d = d as usize;
                self.a_single[d] = (values[d] + shift) as f32;
            }
        }
        let ok = ordering::factorize(&self.symbolic, self.pattern, &self.a_single, &mut self.l_single, &mut self.mem);
        self.valid = if ok { Precision::Single } else { Precision::None };
        ok
    }
}

/// Relative residual (in the preconditioner's norm) at which a conjugate-gradient Newton
/// step counts as solved away from the optimum (an inexact Newton step: the iteration
/// counts of exact Newton were unchanged on the reference and scale cases).
const CG_TOL: f64 = 1e-2;

/// Conjugate-gradient iterations tried before a Newton step is factored instead. One
/// iteration (two triangular solves with the factor, one product with H: memory-bound)
/// measured 1/12–1/22 of a numeric factorisation from bar-arch to bar224 at 64 steps, so
/// a failed attempt costs at most about half a factorisation.
const CG_MAX_ITERATIONS: usize = 6;

/// The work buffers of a level's conjugate-gradient Newton steps (either preconditioner).
struct NewtonCg {
    work: cg::CgWork,
    /// The right-hand side −g.
    rhs: Vec<f64>,
}

impl NewtonCg {
    fn new(n: usize) -> NewtonCg {
        NewtonCg { work: cg::CgWork::new(n), rhs: vec![0.0; n] }
    }

    /// [`cg::pcg`] on (H + shift·I)·p = −g; `Err` with why it stopped and the iterations it took.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &mut self,
        pattern: &HessianPattern,
        values: &[f64],
        shift: f64,
        g: &[f64],
        p: &mut [f64],
        precond: &mut dyn FnMut(&[f64], &mut [f64]),
        done: &dyn Fn(f64, f64, f64) -> bool,
        max_iterations: usize,
    ) -> Result<cg::CgOutcome, (cg::CgFailure, usize)> {
        for (bi, gi) in self.rhs.iter_mut().zip(g) {
            *bi = -gi;
        }
        let (cp, ri) = (&pattern.col_ptr, &pattern.row_idx);
        cg::pcg(cp, ri, values, shift, precond, &self.rhs, p, done, max_iterations, &mut self.work)
    }

    /// [`cg::resume`] the last [`NewtonCg::solve`] for at most `more` iterations.
    #[allow(clippy::too_many_arguments)]
    fn resume(
        &mut self,
        pattern: &HessianPattern,
        values: &[f64],
        shift: f64,
        p: &mut [f64],
        precond: &mut dyn FnMut(&[f64], &mut [f64]),
        done: &dyn Fn(f64, f64, f64) -> bool,
        more: usize,
    ) -> Result<cg::CgOutcome, (cg::CgFailure, usize)> {
        let (cp, ri) = (&pattern.col_ptr, &pattern.row_idx);
        cg::resume(cp, ri, values, shift, precond, &self.rhs, p, done, more, &mut self.work)
    }
}

/// The iterations a conjugate-gradient Newton step that ran out of them (`work`) goes on
/// for: near the optimum (bᵀM⁻¹b ≤ `tight_below`, where a failed step is factored
/// again), those its mean rate so far needs to reach its tolerance (`target` of bᵀM⁻¹b),
/// if no more than it took; else none. Factoring costs more than the iterations allowed
/// (`CG_MAX_ITERATIONS`), and the vase at 16 and 32 steps and swirl64 at 64 each factored
/// once more because CG stopped one to four iterations short (rz 1.6e-19 against 7.2e-20).
fn grace(work: &cg::CgWork, tight_below: f64, target: impl Fn(f64) -> f64) -> Option<usize> {
    let (rz0, rz, k) = work.progress();
    let more = iterations_to(rz0, rz, k, target(rz0)).ceil();
    (rz0 <= tight_below && more <= k as f64).then_some(more as usize)
}

/// Iterations the mean rate so far (rz falling from `rz0` to `rz` in `k` iterations) needs
/// to take rz to `target` (∞ if it is not falling).
pub fn iterations_to(rz0: f64, rz: f64, k: usize, target: f64) -> f64 {
    let rate = (rz / rz0).ln() / k as f64;
    if rate < 0.0 && rate.is_finite() {
        ((target / rz).ln() / rate).max(0.0)
    } else {
        f64::INFINITY
    }
}

/// Solve (H + shift·I)·p = −g by conjugate gradients ([`cg::pcg`]) preconditioned with the
/// last factorisation M (of an earlier iterate's Hessian, or of this one in single
/// precision) within `max_iterations` (or more: [`grace`]), until the residual r has rᵀM⁻¹r ≤
/// `CG_TOL`²·gᵀM⁻¹g, or ≤ min(that, `tight`) once gᵀM⁻¹g is below `tight_below` (near the
/// optimum, where the caller's stop tests may pass). `Err` if H shows a direction of
/// non-positive curvature or the residual does not fall that far in time: then the caller
/// factors H itself in double precision. Either way, the iterations it took.
///
/// `Ok((k, exact))`: `exact` says the caller's stop tests may read this step. The
/// decrement −gᵀp of CG is a lower bound of the exact gᵀH⁻¹g, short by ‖p − p*‖²_H =
/// rᵀH⁻¹r; with M ≈ H that is ≈ rᵀM⁻¹r ≤ `tight`. M ≈ H along g is checked: −gᵀp within
/// a factor 2 of gᵀM⁻¹g (a stale M stiffer than H, which would hide a decrement, fails it).
#[allow(clippy::too_many_arguments)]
fn newton_cg(
    factor: &mut Factor,
    pattern: &HessianPattern,
    values: &[f64],
    shift: f64,
    g: &[f64],
    p: &mut [f64],
    ncg: &mut NewtonCg,
    (tight_below, tight): (f64, f64),
    max_iterations: usize,
) -> Result<(usize, bool), usize> {
    let target = |rz0: f64| if rz0 <= tight_below { (CG_TOL * CG_TOL * rz0).min(tight) } else { CG_TOL * CG_TOL * rz0 };
    let done = |rz0: f64, rz: f64, _: f64| rz <= target(rz0);
    let mut precond = |r: &[f64], z: &mut [f64]| {
        z.copy_from_slice(r);
        factor.apply(z);
    };
    let out = match ncg.solve(pattern, values, shift, g, p, &mut precond, &done, max_iterations) {
        Err((cg::CgFailure::MaxIterations, _)) => match grace(&ncg.work, tight_below, target) {
            Some(more) => ncg.resume(pattern, values, shift, p, &mut precond, &done, more).map_err(|(_, k)| k)?,
            None => return Err(ncg.work.progress().2),
        },
        out => out.map_err(|(_, k)| k)?,
    };
    let decrement = -dot(g, p);
    Ok((out.iterations, out.rz0 <= tight_below && decrement >= 0.5 * out.rz0 && decrement <= 2.0 * out.rz0))
}

/// Levels whose space-time factorisation needs at least this many multiply-adds
/// ([`ordering::cholesky_flops`]) factor in single precision and solve each Newton step by
/// CG preconditioned with that factor ([`NewtonSettings::single_precision_flops`]).
/// Measured with `examples/factor_precision.rs`: from 2e7 flops up (the gymnast at 16
/// steps to the 3D shells at 64) single precision factored 1.3–1.8× and solved 1.3–2.8×
/// faster; below, both take under a millisecond and the CG iteration a step then needs
/// (one product with H) eats the gain. Whole solves (`scripts/bench-solve.py`): gymnast
/// −10 %, vase −15 %, heads −28 %, swirl64 −18 %, the iterations unchanged.
pub const SINGLE_PRECISION_FLOPS: f64 = 3.0e7;

/// [`SINGLE_PRECISION_FLOPS`] for a warm-started solve (an editor drag): every level
/// factors in single precision, since its steps are mostly CG preconditioned by an earlier
/// path's factor anyway. The gymnast's drag (16 steps, 1.7e7 flops) in wasm: 11–15 % less
/// time, the same CG iterations ±1 (`scripts/bench-wasm.mjs`); the bar's the same.
pub const WARM_SINGLE_PRECISION_FLOPS: f64 = 0.0;

/// CG iterations a step preconditioned by its own single-precision factor may take before
/// the level falls back to double-precision factors (the single factor then is too far
/// from H: an ill-conditioned Hessian).
const SINGLE_MAX_ITERATIONS: usize = 30;

/// The ratio of the space-time factorisation's multiply-adds ([`ordering::cholesky_flops`]
/// of the chosen ordering) to the free frames × one frame's spatial block factor entries
/// ([`timegrid::block_factor_entries`], what a V-cycle's block solves cost per frame) from
/// which a level solves its Newton systems by multigrid-in-time PCG ([`timegrid`]) instead
/// of the direct factor. Measured per level at 16–64 steps (docs/benchmarks.md): the time
/// grid was faster from ≈ 5e3 (bar224 at 32 and 64 steps: 5.9e3, 8.6e3; swirl256 at 16–64:
/// 4.8e3–1.25e4, 2.2–2.7×; the 1000-quad bar at 64: 4e4, 2.7×) and slower at ≤ 3.7e3 on the
/// 3D shells (heads 2.8e3–2.9e3: 1.6–2.1× slower; vase 3.5e3–3.7e3: mixed), whose
/// direct factor, reused as a CG preconditioner, is cheap next to their dense spatial blocks.
pub const TIME_GRID_FLOPS_RATIO: f64 = 4.0e3;

/// Relative true residual to which a multigrid-in-time PCG step is solved where the stop
/// tests may read it (the decrement −gᵀp then agreed with the factored one to ≤ 4e-9
/// relative on the reference and scale cases).
const TIME_GRID_RTOL: f64 = 1e-6;

/// PCG iterations before a multigrid-in-time solve counts as failed (then μ grows).
const TIME_GRID_MAX_ITERATIONS: usize = 200;

/// Solve (H + shift·I)·p = −g by PCG with the multigrid-in-time preconditioner `tg`,
/// after setting it up for this matrix. Away from the optimum (gᵀM⁻¹g above
/// `tight_below`) an inexact Newton step: rᵀM⁻¹r ≤ `CG_TOL`²·gᵀM⁻¹g, as [`newton_cg`].
/// Near it, the true residual to [`TIME_GRID_RTOL`] and rᵀM⁻¹r ≤ `tight` both, and
/// `Ok((k, true))`: the stop tests may read the step. `Err(k)` if a spatial block or H
/// itself is not positive definite (or PCG does not converge): the caller raises μ.
#[allow(clippy::too_many_arguments)]
fn time_grid_step(
    tg: &mut TimeGrid,
    pattern: &HessianPattern,
    values: &[f64],
    shift: f64,
    g: &[f64],
    p: &mut [f64],
    ncg: &mut NewtonCg,
    (tight_below, tight): (f64, f64),
) -> Result<(usize, bool), usize> {
    if !tg.setup(&pattern.col_ptr, values, shift) {
        return Err(0);
    }
    let done = |rz0: f64, rz: f64, rel: f64| {
        if rz0 <= tight_below {
            rel <= TIME_GRID_RTOL && rz <= tight
        } else {
            rz <= CG_TOL * CG_TOL * rz0
        }
    };
    let mut precond = |r: &[f64], z: &mut [f64]| tg.apply(r, z);
    let out =
        ncg.solve(pattern, values, shift, g, p, &mut precond, &done, TIME_GRID_MAX_ITERATIONS).map_err(|(_, k)| k)?;
    Ok((out.iterations, out.rz0 <= tight_below))
}

/// How a level solves its Newton systems.
enum Inner<'p> {
    /// The space-time sparse Cholesky factor (and CG preconditioned by the last one).
    Direct(Factor<'p>),
    /// PCG with multigrid in time.
    TimeGrid(Box<TimeGrid>),
}

/// The decrement below which an undamped full Newton step ends the level without another
/// iteration to confirm it: 0.1·√rtol·|U|. From there Newton's quadratic convergence
/// reaches a decrement of order rtol·U. CG steps are solved tightly (to 1 % of rtol·U)
/// only where this test or the decrement test may read them, below twice this (a CG
/// decrement is within a factor 2 of gᵀM⁻¹g where the tests trust it). Below √rtol·U,
/// as before, the vase at 32 and 64 steps solved its third step tightly (6–7 CG iterations
/// against 3) for a decrement 3–9 times too large to stop on. CG iterations over the
/// ladder: vase 85 → 80, bar-arch 62 → 56, swirl64 74 → 70, bar224 136 → 126 (one Newton
/// iteration more), gymnast-ab 67 → 72 with one factorisation fewer; same energies.
fn shortcut_below(rtol: f64, e: f64) -> f64 {
    1e-1 * rtol.sqrt() * e.abs()
}

/// The stop after a full step ([`shortcut_below`]) needs the decrement to have fallen to
/// at most this fraction of the step's before, as it does where Newton converges fast (the
/// vase at 64 steps: 3.2e-12 → 3.4e-17; swirl256's inexact multigrid-in-time steps: ×0.03).
/// In a flat valley Newton converges linearly and each decrement is most of the last one:
/// the vase with its keys reversed stopped at 64 steps on a decrement of 2.8e-8·U after
/// one of 8.4e-8·U, with |∇U| = 3.6e-5 (6e-10 forward), its energy ≈ 3e-8 relative above
/// the level's minimum; with this test it goes on to |∇U| = 3.3e-9 and that minimum
/// (136 → 144 iterations at 64 steps). A hundredth instead cost swirl256 a ninth iteration
/// at 64 steps and the ν = 0.45 variants of swirl64 and the vase one more each; with a
/// tenth the reference, scale, 3D and variant cases do the iterations they did before,
/// but for the reversed heads' crawl (106 → 112, with the tighter CG switch above).
const SUPERLINEAR: f64 = 1e-1;

/// A damped step (μ > 0) taken at full length whose decrease of U is at least this
/// fraction of its decrement −gᵀp is tried again at twice, four times, … its length (up to
/// 2^[`EXTRA_MAX`]) while U keeps falling. Such agreement means the damping, not the model,
/// limits the step: on a saddle's slope, where H is indefinite and μ settles just above
/// what makes H + μI positive definite, the damped steps crawled at a near-constant length
/// (the vase's 2-step level: 30 iterations each lowering U by 1e-4 relative, each with one
/// failed factorisation at μ/10). Measured over the ladder (iterations, same energies to
/// 12 digits or more): vase 88 → 59, vase ν = 0.45 218 → 164, the reversed vase 351 → 307
/// and heads 136 → 124, bar224 48 → 45, bar-arch 34 → 33, bar-arch ν = 0.45 36 → 40; the
/// others unchanged. A fraction of 0.5 or 0.9, or at most four doublings, did less.
pub const EXTRA_AGREE: f64 = 0.75;

/// The most doublings of an extrapolated step ([`EXTRA_AGREE`]).
pub const EXTRA_MAX: usize = 8;

/// Smallest non-zero damping, relative to the mean Hessian diagonal.
pub const MU_MIN: f64 = 1e-6;

/// The damping after H + μI was found not positive definite (or its step did not
/// descend): ×10, or from μ = 0 to `jump` (at least [`MU_MIN`]).
fn raise(mu: f64, jump: f64) -> f64 {
    if mu == 0.0 {
        jump.max(MU_MIN)
    } else {
        mu * 10.0
    }
}

/// [`raise`] within a level: from μ = 0 to `jump` while no step has been accepted (`jump`
/// is `Some`), else to [`MU_MIN`], and then (H at μ = 0 did not serve after a step: not
/// positive definite, or its step no descent) the level's floor for a shrinking μ drops to
/// [`CRAWL_MU_MIN`]. Returns (μ, floor).
fn raise_in(mu: f64, jump: Option<f64>, floor: f64) -> (f64, f64) {
    let floor = if mu == 0.0 && jump.is_none() { CRAWL_MU_MIN } else { floor };
    (raise(mu, jump.unwrap_or(0.0)), floor)
}

/// The floor of a shrinking μ in a level where H was found indefinite at μ = 0 after a
/// step had been accepted: a flat, slightly non-convex valley, where H's least eigenvalue
/// is a small negative multiple of its mean diagonal. With the floor at [`MU_MIN`] every
/// iteration there took a step damped by MU_MIN (the model's own curvature along the
/// valley swamped by it) after a failed factorisation at 0: the heads demo with its keys
/// reversed (`scripts/gen-variants.py`) crawled 200 iterations at 64 steps, U falling
/// 4e-6 relative per step, and stopped unconverged after 72 s; with this floor μ settles
/// near the valley's own curvature and the level converges in 106 iterations (26 s). Of
/// the reference, scale and 3D cases only the vase's 2-step level (one iteration fewer)
/// and the 1 000-quad bar (one more) meet it.
pub const CRAWL_MU_MIN: f64 = 1e-10;

/// Work counted over one level.
#[derive(Clone, Copy, Debug, Default)]
pub struct NewtonStats {
    /// Numeric factorisations, failed ones (H + μI not positive definite) included; on a
    /// multigrid-in-time level, its setups (each factors every frame's spatial block).
    pub factorizations: usize,
    /// Conjugate-gradient iterations (each: two triangular solves and one product with H;
    /// on a multigrid-in-time level, one V-cycle and one product with H).
    pub cg_iterations: usize,
    /// Whether the level solved its steps by multigrid in time (else the direct factor).
    pub time_grid: bool,
    /// Whether its direct factor was the split one on two threads ([`super::split`]).
    pub split: bool,
    /// The space-time analysis's ordering ([`ordering::Analysis::chosen`]), if analysed.
    pub ordering: Option<&'static str>,
    /// The damping μ (relative to the mean Hessian diagonal) of the first accepted step.
    pub first_damping: f64,
}

/// Newton settings.
#[derive(Clone, Copy, Debug)]
pub struct NewtonSettings {
    pub max_iterations: usize,
    pub rtol: f64,
    pub atol: f64,
    /// Levels whose factorisation needs at least this many multiply-adds per free frame and
    /// spatial block factor entry solve by multigrid-in-time PCG ([`TIME_GRID_FLOPS_RATIO`];
    /// 0: every level, ∞: none).
    pub time_grid_flops_ratio: f64,
    /// Levels whose factorisation needs at least this many multiply-adds factor in single
    /// precision, as the CG preconditioner of each step ([`SINGLE_PRECISION_FLOPS`]; 0:
    /// every direct level, ∞: none).
    pub single_precision_flops: f64,
    /// Analyse the time-major ordering only, not the dissection (the ladder's levels above
    /// one that chose it: [`ordering::ladder_keeps_time_major`]).
    pub time_major_only: bool,
    /// Start from the last factor kept for this Hessian pattern (by an earlier solve in this
    /// thread, see `LastAnalysis`) as the CG preconditioner, instead of factoring at once.
    /// The ladder sets it for warm-started solves, whose result depends on the solve
    /// before them anyway; a cold solve is then independent of what ran before it.
    pub kept_factor: bool,
    /// The damping μ (relative to the mean Hessian diagonal) the first iteration goes to
    /// from μ = 0 when H itself is not positive definite, instead of [`MU_MIN`] (then ×10
    /// as always). The ladder passes a tenth of the μ its previous level's first step was
    /// accepted at ([`NewtonStats::first_damping`]): twisting morphs' levels all start on
    /// an indefinite Hessian that needs μ ≈ 1e-4, and climbing there from 1e-6 cost two
    /// failed factorisations per level (swirl64: 42 → 36 factorisations, 432 → 389 ms;
    /// the same iterations on every reference, scale and 3D case; the full μ instead of a
    /// tenth took more iterations on swirl16, swirl64 and the vase).
    pub first_damping: f64,
    /// Levels with at least this many steps per key segment solve by multigrid in time
    /// whatever their flops: the work budget sets it where the direct factor would not fit
    /// (`usize::MAX`: none).
    pub time_grid_from_steps: usize,
    /// Threads for the Hessian assembly ([`crate::energy::HessianPattern::assemble_on`]) and
    /// the direct factor ([`super::split`]), two at most: 1 is single-threaded (the
    /// default, and the only choice without the crate's `threads` feature), 0 all cores.
    /// faer's own parallelism (`Par::rayon`) was slower on every case measured (the vase
    /// 1.45–1.62 s → 1.97–2.19 s; swirl64 385–479 ms → 1 063–1 089 ms), so faer's
    /// factorisations and solves each run on one thread.
    pub threads: usize,
    /// Levels whose factorisation needs at least this many multiply-adds factor by
    /// [`super::split`] when `threads` is not 1 ([`SPLIT_FLOPS`]; ∞: none). Without the crate's
    /// `threads` feature the split's halves run one after the other, as its tests do.
    pub split_flops: f64,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings {
            max_iterations: 200,
            rtol: 1e-13,
            atol: 1e-300,
            threads: 1,
            split_flops: SPLIT_FLOPS,
            time_grid_flops_ratio: TIME_GRID_FLOPS_RATIO,
            single_precision_flops: SINGLE_PRECISION_FLOPS,
            kept_factor: false,
            time_major_only: false,
            first_damping: 0.0,
            time_grid_from_steps: usize::MAX,
        }
    }
}

/// Whether this build can assemble on several threads (the `threads` feature).
pub const THREADS_AVAILABLE: bool = cfg!(feature = "threads");

/// Minimise `obj` from its current coordinates. `on_iter` sees every iteration and may
/// cancel by returning false (then `None`). `first`, an assembly at exactly the current
/// unknowns (the re-timing's last), stands in for the first iteration's.
pub fn minimize(
    obj: &mut Objective,
    pattern: &HessianPattern,
    s: &NewtonSettings,
    stats: &mut NewtonStats,
    on_iter: &mut dyn FnMut(&IterInfo) -> bool,
    first: Option<Assembled>,
) -> Option<LevelOutcome> {
    let n = obj.fm.n_free;
    let mut x = obj.unknowns();
    if n == 0 {
        let e = obj.energy(&x).unwrap_or(f64::INFINITY);
        return Some(LevelOutcome { iterations: 0, energy: e, gradient_norm: 0.0, stop: StopReason::NoUnknowns });
    }
    let nnz = pattern.row_idx.len();
    let pf = obj.fm.per_frame;
    let (cp, ri) = (&pattern.col_ptr, &pattern.row_idx);
    // The time grid forced (ratio 0) needs no space-time analysis; else the analysis's
    // flops decide, against the work of the time grid's block factors.
    let forced = s.time_grid_flops_ratio == 0.0;
    // `single`: factor in single precision (a preconditioner) while that works on this level.
    let (mut inner, mut single) = match forced.then(|| TimeGrid::new(n, pf, cp, ri)).flatten() {
        Some(tg) => (Inner::TimeGrid(Box::new(tg)), false),
        None => {
            let LevelAnalysis { symbolic, chosen, kept } = analysis(pattern, pf, s.time_major_only)?;
            stats.ordering = Some(chosen);
            let flops = ordering::cholesky_flops(&symbolic);
            let block_work = |entries: usize| (n / pf) as f64 * entries as f64;
            let time_grid = timegrid::block_factor_entries(pf, cp, ri)
                .is_some_and(|e| flops >= s.time_grid_flops_ratio * block_work(e))
                .then(|| TimeGrid::new(n, pf, cp, ri))
                .flatten();
            match time_grid {
                // The space-time analysis is not needed further: it is dropped here.
                Some(tg) => (Inner::TimeGrid(Box::new(tg)), false),
                None => {
                    let split = (s.threads != 1 && flops >= s.split_flops)
                        .then(|| Split::new(pattern, pf, chosen == "dissection"))
                        .flatten()
                        .filter(|(_, half)| *half <= SPLIT_SHARE * flops)
                        .map(|(split, _)| split);
                    stats.split = split.is_some();
                    let mut factor = Factor::new(pattern, symbolic, split)?;
                    if let Some(kept) = kept.filter(|_| s.kept_factor) {
                        factor.adopt(kept);
                    }
                    (Inner::Direct(factor), flops >= s.single_precision_flops)
                }
            }
        }
    };
    stats.time_grid = matches!(inner, Inner::TimeGrid(_));
    let mut g = vec![0.0; n];
    let mut values = vec![0.0; nnz];
    // H + μI for a double-precision factorisation (filled on first use).
    let mut shifted = Vec::new();
    let mut p = vec![0.0; n];
    let mut x_new = vec![0.0; n];
    let mut x_try = vec![0.0; n];
    let mut mu_reg = 0.0f64;
    // Where μ goes from 0 until a step is accepted (then from MU_MIN).
    let mut jump = Some(s.first_damping);
    // The smallest damping a shrinking μ keeps before it goes to 0: MU_MIN, until H itself
    // is found indefinite after a step was accepted, then CRAWL_MU_MIN.
    let mut mu_floor = MU_MIN;
    let mut ncg = NewtonCg::new(n);
    let mut last = (f64::INFINITY, f64::INFINITY);
    // The decrement of the last step tried (for [`SUPERLINEAR`]).
    let mut last_decrement = f64::INFINITY;
    let mut first = first.filter(|a| a.x == x && a.gradient.len() == n && a.values.len() == nnz);
    for it in 0..s.max_iterations {
        let e = match first.take() {
            Some(a) => {
                (g, values) = (a.gradient, a.values);
                a.energy
            }
            None => obj.hessian(pattern, &x, &mut g, &mut values)?,
        };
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
            stats.factorizations += 1;
            let definite = match &mut inner {
                Inner::Direct(factor) => {
                    p.copy_from_slice(&g);
                    factor.solve(&values, &mut p)
                }
                Inner::TimeGrid(tg) => {
                    time_grid_step(tg, pattern, &values, 0.0, &g, &mut p, &mut ncg, (f64::INFINITY, f64::INFINITY))
                        .is_ok()
                }
            };
            let stop = if definite { StopReason::Converged } else { StopReason::Stationary };
            return Some(LevelOutcome { iterations: it, energy: e, gradient_norm: gn, stop });
        }
        let scale = (0..n).map(|c| values[pattern.col_ptr[c] as usize].abs()).sum::<f64>() / n as f64;
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let mut accepted = false;
        // With the model trusted (μ = 0), first try conjugate gradients preconditioned by
        // the last factorisation; a failure costs at most half a factorisation's work.
        let mut try_cg =
            mu_reg == 0.0 && matches!(&inner, Inner::Direct(f) if f.valid != Precision::None && f.undamped);
        // Where a stop test may read this step's decrement (it is within a factor 2 of
        // gᵀM⁻¹g for an `exact` CG step), solve to 1 % of rtol·U.
        let tight = (2.0 * shortcut_below(s.rtol, e), 1e-2 * (s.rtol * e.abs()).max(s.atol));
        for _attempt in 0..40 {
            let by_cg = std::mem::take(&mut try_cg);
            let exact;
            if let Inner::TimeGrid(tg) = &mut inner {
                stats.factorizations += 1;
                match time_grid_step(tg, pattern, &values, mu_reg * scale, &g, &mut p, &mut ncg, tight) {
                    Ok((k, step_exact)) => {
                        stats.cg_iterations += k;
                        exact = step_exact;
                    }
                    Err(k) => {
                        stats.cg_iterations += k;
                        (mu_reg, mu_floor) = raise_in(mu_reg, jump, mu_floor);
                        continue;
                    }
                }
            } else if let (true, Inner::Direct(factor)) = (by_cg, &mut inner) {
                match newton_cg(factor, pattern, &values, 0.0, &g, &mut p, &mut ncg, tight, CG_MAX_ITERATIONS) {
                    Ok((k, cg_exact)) => {
                        stats.cg_iterations += k;
                        exact = cg_exact;
                    }
                    Err(k) => {
                        stats.cg_iterations += k;
                        continue;
                    }
                }
            } else {
                stats.factorizations += 1;
                let Inner::Direct(factor) = &mut inner else { unreachable!("the time grid is handled above") };
                let shift = mu_reg * scale;
                if single {
                    if !factor.factor_single(&values, shift) {
                        (mu_reg, mu_floor) = raise_in(mu_reg, jump, mu_floor);
                        continue;
                    }
                    factor.undamped = mu_reg == 0.0;
                    match newton_cg(factor, pattern, &values, shift, &g, &mut p, &mut ncg, tight, SINGLE_MAX_ITERATIONS)
                    {
                        Ok((k, cg_exact)) => {
                            stats.cg_iterations += k;
                            exact = cg_exact;
                        }
                        Err(k) => {
                            // Single precision does not serve this level's Hessians.
                            stats.cg_iterations += k;
                            single = false;
                            continue;
                        }
                    }
                } else {
                    shifted.clear();
                    shifted.extend_from_slice(&values);
                    if mu_reg > 0.0 {
                        for c in 0..n {
                            shifted[pattern.col_ptr[c] as usize] += shift;
                        }
                    }
                    for i in 0..n {
                        p[i] = -g[i];
                    }
                    exact = true;
                    if !factor.solve(&shifted, &mut p) {
                        (mu_reg, mu_floor) = raise_in(mu_reg, jump, mu_floor);
                        continue;
                    }
                    factor.undamped = mu_reg == 0.0;
                }
            }
            let slope = dot(&g, &p);
            if !slope.is_finite() || slope >= 0.0 {
                if !by_cg {
                    (mu_reg, mu_floor) = raise_in(mu_reg, jump, mu_floor);
                }
                continue;
            }
            let decrement = -slope;
            // A damped decrement underestimates the true one; trust it only for tiny μ.
            // The stop tests read factored steps and CG steps solved to `tight` only.
            if exact && mu_reg == 0.0 && (decrement <= s.rtol * e.abs() || decrement <= s.atol) {
                return Some(LevelOutcome {
                    iterations: it,
                    energy: e,
                    gradient_norm: gn,
                    stop: StopReason::Converged,
                });
            }
            let previous = std::mem::replace(&mut last_decrement, decrement);
            match backtrack(obj, &x, e, &p, slope, 1.0, &mut x_new) {
                Some((alpha, mut e_new)) => {
                    // A damped full step that did what its model said: try it longer.
                    if alpha == 1.0 && mu_reg > 0.0 && e - e_new >= EXTRA_AGREE * decrement {
                        let mut a = 1.0;
                        for _ in 0..EXTRA_MAX {
                            let b = 2.0 * a;
                            for i in 0..n {
                                x_try[i] = x[i] + b * p[i];
                            }
                            match obj.energy(&x_try) {
                                Some(en) if en < e_new => {
                                    e_new = en;
                                    a = b;
                                    std::mem::swap(&mut x_try, &mut x_new);
                                }
                                _ => break,
                            }
                        }
                    }
                    std::mem::swap(&mut x, &mut x_new);
                    // An undamped full step from a decrement below 0.1·√rtol·U lands, with
                    // Newton's quadratic convergence, at a decrement of order rtol·U or
                    // less: stop without factoring once more to confirm it, where the
                    // decrements show that convergence ([`SUPERLINEAR`]).
                    if exact
                        && alpha == 1.0
                        && mu_reg == 0.0
                        && decrement <= shortcut_below(s.rtol, e)
                        && decrement <= SUPERLINEAR * previous
                    {
                        let gn = obj.gradient(&x, &mut g).map(|_| norm(&g)).unwrap_or(f64::NAN);
                        return Some(LevelOutcome {
                            iterations: it + 1,
                            energy: e_new,
                            gradient_norm: gn,
                            stop: StopReason::Converged,
                        });
                    }
                    if jump.take().is_some() {
                        stats.first_damping = mu_reg;
                    }
                    // A full step trusts the model more, a shortened one less.
                    mu_reg = if alpha == 1.0 { mu_reg / 10.0 } else { mu_reg * 10.0 };
                    if mu_reg < mu_floor {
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
                    // A conjugate-gradient step that fails is retried exactly first.
                    if !by_cg {
                        (mu_reg, mu_floor) = raise_in(mu_reg, jump, mu_floor);
                    }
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
