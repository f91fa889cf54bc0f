//! Multigrid in time: a preconditioner for the block-tridiagonal space-time Hessian that
//! never factors the whole space-time matrix (for conjugate gradients, [`super::cg`]).
//!
//! The Hessian over the free coordinates (unknown s·pf + r = local coordinate r of slot s)
//! is block tridiagonal in time,
//!
//! H = tridiag(Cₛ₋₁, Dₛ, Cₛᵀ),  Dₛ = H[s, s] (pf × pf, the mesh's sparsity),
//! Cₛ = H[s+1, s] (the coupling of slot s+1 to s, zero across a key frame),
//!
//! and its frozen-stiffness part Dᵀ blockdiag(Kᵢ) D is a time Laplacian with matrix weights
//! (U = Σᵢ uᵢᵀ K(Xⁱ⁻¹) uᵢ, uᵢ = Xⁱ − Xⁱ⁻¹). The space-time factor fills like a 3D problem;
//! here only the spatial blocks are factored (faer sparse Cholesky, one symbolic analysis
//! shared by every block of every level: 2D-mesh sparse, near-linear), and time is handled
//! by semi-coarsening:
//!
//! - Levels: each chain of m ≥ 2 coupled slots keeps its odd slots (coarse j ↔ fine 2j+1,
//!   ⌊m/2⌋ of them); a chain of one slot stays as it is. The coarsest level has chains of one
//!   slot only, so its operator is block diagonal and solved exactly.
//! - Prolongation P: linear interpolation in time, x₂ⱼ₊₁ = x̄ⱼ, x₂ⱼ = ½(x̄ⱼ₋₁ + x̄ⱼ), with
//!   zero beyond a chain's ends (the key frames, fixed).
//! - Coarse operators: Galerkin Pᵀ H P, again block tridiagonal with the same spatial pattern:
//!   D̄ⱼ = D₂ⱼ₊₁ + ¼(D₂ⱼ + D₂ⱼ₊₂) + ½(C₂ⱼ + C₂ⱼᵀ + C₂ⱼ₊₁ + C₂ⱼ₊₁ᵀ) and
//!   C̄ⱼ = ½C₂ⱼ₊₁ + ¼D₂ⱼ₊₂ + ½C₂ⱼ₊₂ (terms beyond the chain's end dropped).
//! - Smoother: block Gauss–Seidel over the slots of each chain, `sweeps` forward sweeps
//!   before the coarse correction and as many backward sweeps after it, each block solved
//!   exactly: the V-cycle is then a symmetric operator, positive definite when H is
//!   (a preconditioner for CG).
//!
//! A block that is not positive definite (H indefinite far from the optimum) makes
//! [`TimeGrid::setup`] fail; CG reports negative curvature ([`super::cg::CgFailure`]): the caller adds
//! a Levenberg shift μI and retries, as with the direct factor.

use super::ordering::{factorize, SpaceTime};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Conj, MatMut, Par, Side};

/// The spatial block pattern shared by every slot: the lower triangle of Dₛ (column r:
/// rows x ≥ r, the diagonal first) and the full pattern of Cₛ (column r: rows x adjacent to
/// r, sorted), with the index maps between them.
struct BlockPattern {
    pf: usize,
    lower_ptr: Vec<u32>,
    lower_rows: Vec<u32>,
    adj_ptr: Vec<u32>,
    adj_rows: Vec<u32>,
    /// For each full entry (x, r): the lower entry holding (max, min).
    adj_to_lower: Vec<u32>,
    /// For each full entry (x, r): the full entry (r, x).
    adj_transpose: Vec<u32>,
    /// For each lower entry (x, r): the full entry (x, r).
    lower_to_adj: Vec<u32>,
}

impl BlockPattern {
    /// Read slot 0's same-frame block off the space-time lower CSC pattern.
    fn new(pf: usize, col_ptr: &[u32], row_idx: &[u32]) -> BlockPattern {
        let mut lower_ptr = vec![0u32];
        let mut lower_rows = Vec::new();
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); pf];
        for r in 0..pf {
            for &x in &row_idx[col_ptr[r] as usize..col_ptr[r + 1] as usize] {
                if (x as usize) < pf {
                    lower_rows.push(x);
                    adj[r].push(x);
                    if x as usize != r {
                        adj[x as usize].push(r as u32);
                    }
                }
            }
            lower_ptr.push(lower_rows.len() as u32);
        }
        let mut adj_ptr = vec![0u32];
        let mut adj_rows = Vec::new();
        for v in adj.iter_mut() {
            v.sort_unstable();
            v.dedup();
            adj_rows.extend_from_slice(v);
            adj_ptr.push(adj_rows.len() as u32);
        }
        let find = |ptr: &[u32], rows: &[u32], col: usize, row: u32| -> u32 {
            let (a, b) = (ptr[col] as usize, ptr[col + 1] as usize);
            a as u32 + rows[a..b].binary_search(&row).expect("symmetric block pattern") as u32
        };
        let mut adj_to_lower = Vec::with_capacity(adj_rows.len());
        let mut adj_transpose = Vec::with_capacity(adj_rows.len());
        for r in 0..pf {
            for &x in &adj_rows[adj_ptr[r] as usize..adj_ptr[r + 1] as usize] {
                let (hi, lo) = if x as usize >= r { (x, r) } else { (r as u32, x as usize) };
                adj_to_lower.push(find(&lower_ptr, &lower_rows, lo, hi));
                adj_transpose.push(find(&adj_ptr, &adj_rows, x as usize, r as u32));
            }
        }
        let mut lower_to_adj = Vec::with_capacity(lower_rows.len());
        for r in 0..pf {
            for &x in &lower_rows[lower_ptr[r] as usize..lower_ptr[r + 1] as usize] {
                lower_to_adj.push(find(&adj_ptr, &adj_rows, r, x));
            }
        }
        BlockPattern { pf, lower_ptr, lower_rows, adj_ptr, adj_rows, adj_to_lower, adj_transpose, lower_to_adj }
    }

    fn n_lower(&self) -> usize {
        self.lower_rows.len()
    }

    fn n_adj(&self) -> usize {
        self.adj_rows.len()
    }
}

/// y −= C x (`c` in the full block pattern).
fn sub_block(bp: &BlockPattern, c: &[f64], x: &[f64], y: &mut [f64]) {
    for (r, &xr) in x.iter().enumerate().take(bp.pf) {
        let (a, b) = (bp.adj_ptr[r] as usize, bp.adj_ptr[r + 1] as usize);
        for (&i, &v) in bp.adj_rows[a..b].iter().zip(&c[a..b]) {
            y[i as usize] -= v * xr;
        }
    }
}

/// y −= Cᵀ x.
fn sub_block_t(bp: &BlockPattern, c: &[f64], x: &[f64], y: &mut [f64]) {
    for (r, yr) in y.iter_mut().enumerate().take(bp.pf) {
        let mut acc = 0.0;
        for k in bp.adj_ptr[r] as usize..bp.adj_ptr[r + 1] as usize {
            acc += c[k] * x[bp.adj_rows[k] as usize];
        }
        *yr -= acc;
    }
}

/// One level of the time hierarchy: its chains, blocks, the blocks' Cholesky factors and
/// the V-cycle's vectors.
struct Level {
    /// (first slot, slot count) of each chain.
    chains: Vec<(usize, usize)>,
    n_slots: usize,
    /// Dₛ's lower triangles, slot after slot.
    d: Vec<f64>,
    /// Cₛ (slot s+1 on s) where s+1 is in s's chain, slot after slot.
    c: Vec<f64>,
    /// The Cholesky factor values of each Dₛ.
    l: Vec<f64>,
    b: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
}

impl Level {
    fn new(chains: Vec<(usize, usize)>, bp: &BlockPattern, len_l: usize) -> Level {
        let n_slots = chains.iter().map(|c| c.1).sum();
        let n = n_slots * bp.pf;
        Level {
            chains,
            n_slots,
            d: vec![0.0; n_slots * bp.n_lower()],
            c: vec![0.0; n_slots * bp.n_adj()],
            l: vec![0.0; n_slots * len_l],
            b: vec![0.0; n],
            x: vec![0.0; n],
            r: vec![0.0; n],
        }
    }

    /// The chains of the next coarser level (each m ≥ 2 keeps ⌊m/2⌋ slots).
    fn coarse_chains(&self) -> Vec<(usize, usize)> {
        let mut start = 0;
        self.chains
            .iter()
            .map(|&(_, m)| {
                let mc = if m >= 2 { m / 2 } else { m };
                start += mc;
                (start - mc, mc)
            })
            .collect()
    }

    fn is_coarsest(&self) -> bool {
        self.chains.iter().all(|c| c.1 <= 1)
    }
}

/// Entries of the spatial blocks' factors and the time hierarchy's shape, for reports.
#[derive(Clone, Debug)]
pub struct TimeGridInfo {
    pub levels: usize,
    /// Stored f64s over all levels (blocks, factors, vectors).
    pub stored_values: usize,
    /// Entries of one spatial block's Cholesky factor.
    pub block_factor_entries: usize,
}

/// Entries of the Cholesky factor of one frame's spatial block of the lower-triangle
/// space-time pattern (as [`TimeGrid`] factors it): a V-cycle's cost is about the slots
/// times this. `None` if the block's analysis fails.
pub fn block_factor_entries(per_frame: usize, col_ptr: &[u32], row_idx: &[u32]) -> Option<usize> {
    let bp = BlockPattern::new(per_frame, col_ptr, row_idx);
    let sym = SymbolicSparseColMatRef::new_checked(per_frame, per_frame, &bp.lower_ptr, None, &bp.lower_rows);
    factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, CholeskySymbolicParams::default())
        .ok()
        .map(|s| s.len_val())
}

/// The multigrid-in-time preconditioner of a space-time Hessian pattern.
pub struct TimeGrid {
    bp: BlockPattern,
    symbolic: SymbolicCholesky<u32>,
    levels: Vec<Level>,
    mem: MemBuffer,
    /// Forward (and backward) block Gauss–Seidel sweeps per level.
    pub sweeps: usize,
    /// Coarse-level cycles per visit: 1 a V-cycle, 2 a W-cycle.
    pub cycle: usize,
}

impl TimeGrid {
    /// The hierarchy for the lower-triangle pattern (`n` unknowns, `per_frame` per slot);
    /// `None` if the pattern is not block tridiagonal in time or the block analysis fails.
    pub fn new(n: usize, per_frame: usize, col_ptr: &[u32], row_idx: &[u32]) -> Option<TimeGrid> {
        let st = SpaceTime::from_pattern(n, per_frame, col_ptr, row_idx)?;
        let bp = BlockPattern::new(per_frame, col_ptr, row_idx);
        let sym = SymbolicSparseColMatRef::new_checked(per_frame, per_frame, &bp.lower_ptr, None, &bp.lower_rows);
        let symbolic =
            factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, CholeskySymbolicParams::default())
                .ok()?;
        let len_l = symbolic.len_val();
        let mut levels = vec![Level::new(st.chains().to_vec(), &bp, len_l)];
        while !levels.last().unwrap().is_coarsest() {
            let chains = levels.last().unwrap().coarse_chains();
            levels.push(Level::new(chains, &bp, len_l));
        }
        let req = StackReq::or(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        );
        let mem = MemBuffer::try_new(req).ok()?;
        Some(TimeGrid { bp, symbolic, levels, mem, sweeps: 1, cycle: 1 })
    }

    /// Sizes for reports.
    pub fn info(&self) -> TimeGridInfo {
        let stored_values =
            self.levels.iter().map(|l| l.d.len() + l.c.len() + l.l.len() + l.b.len() + l.x.len() + l.r.len()).sum();
        TimeGridInfo { levels: self.levels.len(), stored_values, block_factor_entries: self.symbolic.len_val() }
    }

    /// Build every level from the Hessian's lower-triangle `values` (the pattern given to
    /// [`TimeGrid::new`]) plus `shift`·I, and factor every spatial block; false if a block
    /// is not numerically positive definite.
    pub fn setup(&mut self, col_ptr: &[u32], values: &[f64], shift: f64) -> bool {
        let (pf, nl, na) = (self.bp.pf, self.bp.n_lower(), self.bp.n_adj());
        let fine = &mut self.levels[0];
        for &(start, m) in &fine.chains {
            for s in start..start + m {
                for r in 0..pf {
                    let at = col_ptr[s * pf + r] as usize;
                    let (a, b) = (self.bp.lower_ptr[r] as usize, self.bp.lower_ptr[r + 1] as usize);
                    fine.d[s * nl + a..s * nl + b].copy_from_slice(&values[at..at + b - a]);
                    fine.d[s * nl + a] += shift;
                    if s + 1 < start + m {
                        let (ca, cb) = (self.bp.adj_ptr[r] as usize, self.bp.adj_ptr[r + 1] as usize);
                        let at = at + b - a;
                        fine.c[s * na + ca..s * na + cb].copy_from_slice(&values[at..at + cb - ca]);
                    }
                }
            }
        }
        for k in 1..self.levels.len() {
            let (lo, hi) = self.levels.split_at_mut(k);
            galerkin(&self.bp, &lo[k - 1], &mut hi[0]);
        }
        let len_l = self.symbolic.len_val();
        let sym = SymbolicSparseColMatRef::new_checked(pf, pf, &self.bp.lower_ptr, None, &self.bp.lower_rows);
        for level in &mut self.levels {
            for s in 0..level.n_slots {
                let (d, l) = (&level.d[s * nl..(s + 1) * nl], &mut level.l[s * len_l..(s + 1) * len_l]);
                if !factorize(&self.symbolic, sym, d, l, &mut self.mem) {
                    return false;
                }
            }
        }
        true
    }

    /// z = M⁻¹ r: one symmetric V-cycle from zero (after a successful [`TimeGrid::setup`]).
    pub fn apply(&mut self, r: &[f64], z: &mut [f64]) {
        self.levels[0].b.copy_from_slice(r);
        self.vcycle(0, true);
        z.copy_from_slice(&self.levels[0].x);
    }

    /// One cycle on level k's system from x = 0 (`zero`) or from its current x.
    fn vcycle(&mut self, k: usize, zero: bool) {
        let pf = self.bp.pf;
        let len_l = self.symbolic.len_val();
        if self.levels[k].is_coarsest() {
            let level = &mut self.levels[k];
            level.x.copy_from_slice(&level.b);
            for s in 0..level.n_slots {
                let llt = LltRef::new(&self.symbolic, &level.l[s * len_l..(s + 1) * len_l]);
                llt.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(&mut level.x[s * pf..(s + 1) * pf], pf, 1),
                    Par::Seq,
                    MemStack::new(&mut self.mem),
                );
            }
            return;
        }
        if zero {
            self.levels[k].x.iter_mut().for_each(|v| *v = 0.0);
        }
        for i in 0..self.sweeps {
            let later_zero = zero && i == 0;
            gauss_seidel(&self.bp, &self.symbolic, &mut self.mem, &mut self.levels[k], true, later_zero);
        }
        {
            let (lo, hi) = self.levels.split_at_mut(k + 1);
            let (fine, coarse) = (&mut lo[k], &mut hi[0]);
            if zero && self.sweeps == 1 {
                residual_after_sweep(&self.bp, fine);
            } else {
                residual(&self.bp, fine);
            }
            restrict(pf, fine, coarse);
        }
        self.vcycle(k + 1, true);
        for _ in 1..self.cycle {
            self.vcycle(k + 1, false);
        }
        {
            let (lo, hi) = self.levels.split_at_mut(k + 1);
            prolong_add(pf, &hi[0], &mut lo[k]);
        }
        for _ in 0..self.sweeps {
            gauss_seidel(&self.bp, &self.symbolic, &mut self.mem, &mut self.levels[k], false, false);
        }
    }
}

/// Galerkin coarse blocks Pᵀ H P of `coarse` from `fine` (see the module comment).
fn galerkin(bp: &BlockPattern, fine: &Level, coarse: &mut Level) {
    let (nl, na) = (bp.n_lower(), bp.n_adj());
    coarse.d.iter_mut().for_each(|v| *v = 0.0);
    coarse.c.iter_mut().for_each(|v| *v = 0.0);
    for (&(fs, m), &(cs, mc)) in fine.chains.iter().zip(coarse.chains.clone().iter()) {
        if m < 2 {
            for j in 0..mc {
                coarse.d[(cs + j) * nl..(cs + j + 1) * nl].copy_from_slice(&fine.d[(fs + j) * nl..(fs + j + 1) * nl]);
            }
            continue;
        }
        let fd = |s: usize| &fine.d[(fs + s) * nl..(fs + s + 1) * nl];
        let fc = |s: usize| &fine.c[(fs + s) * na..(fs + s + 1) * na];
        for j in 0..mc {
            let d = &mut coarse.d[(cs + j) * nl..(cs + j + 1) * nl];
            let (centre, left) = (fd(2 * j + 1), fd(2 * j));
            let right = (2 * j + 2 < m).then(|| fd(2 * j + 2));
            let (c_left, c_right) = (fc(2 * j), right.map(|_| fc(2 * j + 1)));
            for k in 0..nl {
                let a = bp.lower_to_adj[k] as usize;
                let t = bp.adj_transpose[a] as usize;
                let mut v = centre[k] + 0.25 * left[k] + 0.5 * (c_left[a] + c_left[t]);
                if let (Some(rd), Some(rc)) = (right, c_right) {
                    v += 0.25 * rd[k] + 0.5 * (rc[a] + rc[t]);
                }
                d[k] = v;
            }
            if j + 1 < mc {
                let c = &mut coarse.c[(cs + j) * na..(cs + j + 1) * na];
                let (c1, mid, c2) = (fc(2 * j + 1), fd(2 * j + 2), fc(2 * j + 2));
                for a in 0..na {
                    c[a] = 0.5 * c1[a] + 0.25 * mid[bp.adj_to_lower[a] as usize] + 0.5 * c2[a];
                }
            }
        }
    }
}

/// One block Gauss–Seidel sweep over each chain of `level` on Hx = b, forward or backward:
/// xₛ = Dₛ⁻¹ (bₛ − Cₛ₋₁ xₛ₋₁ − Cₛᵀ xₛ₊₁); `later_zero`: the slots not yet visited hold 0
/// (a forward sweep from x = 0), so their term is skipped.
fn gauss_seidel(
    bp: &BlockPattern,
    symbolic: &SymbolicCholesky<u32>,
    mem: &mut MemBuffer,
    level: &mut Level,
    forward: bool,
    later_zero: bool,
) {
    let (pf, na, len_l) = (bp.pf, bp.n_adj(), symbolic.len_val());
    for ci in 0..level.chains.len() {
        let (start, m) = level.chains[ci];
        for i in 0..m {
            let s = if forward { start + i } else { start + m - 1 - i };
            let (before, rest) = level.x.split_at_mut(s * pf);
            let (xs, after) = rest.split_at_mut(pf);
            xs.copy_from_slice(&level.b[s * pf..(s + 1) * pf]);
            if s > start {
                sub_block(bp, &level.c[(s - 1) * na..s * na], &before[(s - 1) * pf..], xs);
            }
            if s + 1 < start + m && !later_zero {
                sub_block_t(bp, &level.c[s * na..(s + 1) * na], &after[..pf], xs);
            }
            let llt = LltRef::new(symbolic, &level.l[s * len_l..(s + 1) * len_l]);
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(xs, pf, 1),
                Par::Seq,
                MemStack::new(mem),
            );
        }
    }
}

/// level.r = b − H x on `level`.
fn residual(bp: &BlockPattern, level: &mut Level) {
    let (pf, nl, na) = (bp.pf, bp.n_lower(), bp.n_adj());
    level.r.copy_from_slice(&level.b);
    for &(start, m) in &level.chains {
        for s in start..start + m {
            let rs = &mut level.r[s * pf..(s + 1) * pf];
            let xs = &level.x[s * pf..(s + 1) * pf];
            sub_sym(bp, &level.d[s * nl..(s + 1) * nl], xs, rs);
            if s > start {
                sub_block(bp, &level.c[(s - 1) * na..s * na], &level.x[(s - 1) * pf..s * pf], rs);
            }
            if s + 1 < start + m {
                sub_block_t(bp, &level.c[s * na..(s + 1) * na], &level.x[(s + 1) * pf..(s + 2) * pf], rs);
            }
        }
    }
}

/// level.r = b − H x after one forward sweep from x = 0: the sweep made
/// bₛ − Cₛ₋₁xₛ₋₁ − Dₛxₛ vanish while xₛ₊₁ was still 0, so rₛ = −Cₛᵀxₛ₊₁.
fn residual_after_sweep(bp: &BlockPattern, level: &mut Level) {
    let (pf, na) = (bp.pf, bp.n_adj());
    level.r.iter_mut().for_each(|v| *v = 0.0);
    for &(start, m) in &level.chains {
        for s in start..start + m - 1 {
            let rs = &mut level.r[s * pf..(s + 1) * pf];
            sub_block_t(bp, &level.c[s * na..(s + 1) * na], &level.x[(s + 1) * pf..(s + 2) * pf], rs);
        }
    }
}

/// y −= D x for a symmetric block given by its lower triangle.
fn sub_sym(bp: &BlockPattern, d: &[f64], x: &[f64], y: &mut [f64]) {
    for r in 0..bp.pf {
        let (a, b) = (bp.lower_ptr[r] as usize, bp.lower_ptr[r + 1] as usize);
        let xr = x[r];
        let mut acc = 0.0;
        for (&i, &v) in bp.lower_rows[a..b].iter().zip(&d[a..b]) {
            let i = i as usize;
            y[i] -= v * xr;
            if i != r {
                acc += v * x[i];
            }
        }
        y[r] -= acc;
    }
}

/// coarse.b = Pᵀ fine.r.
fn restrict(pf: usize, fine: &Level, coarse: &mut Level) {
    for (&(fs, m), &(cs, mc)) in fine.chains.iter().zip(coarse.chains.iter()) {
        for j in 0..mc {
            let out = &mut coarse.b[(cs + j) * pf..(cs + j + 1) * pf];
            if m < 2 {
                out.copy_from_slice(&fine.r[(fs + j) * pf..(fs + j + 1) * pf]);
                continue;
            }
            let f = |s: usize| &fine.r[(fs + s) * pf..(fs + s + 1) * pf];
            let (l, c) = (f(2 * j), f(2 * j + 1));
            for i in 0..pf {
                out[i] = c[i] + 0.5 * l[i];
            }
            if 2 * j + 2 < m {
                let rr = f(2 * j + 2);
                for i in 0..pf {
                    out[i] += 0.5 * rr[i];
                }
            }
        }
    }
}

/// fine.x += P coarse.x.
fn prolong_add(pf: usize, coarse: &Level, fine: &mut Level) {
    for (&(fs, m), &(cs, mc)) in fine.chains.iter().zip(coarse.chains.iter()) {
        for j in 0..mc {
            let e = &coarse.x[(cs + j) * pf..(cs + j + 1) * pf];
            let mut add = |s: usize, w: f64| {
                for (xi, ei) in fine.x[(fs + s) * pf..(fs + s + 1) * pf].iter_mut().zip(e) {
                    *xi += w * ei;
                }
            };
            if m < 2 {
                add(j, 1.0);
                continue;
            }
            add(2 * j + 1, 1.0);
            add(2 * j, 0.5);
            if 2 * j + 2 < m {
                add(2 * j + 2, 0.5);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::cg::{pcg, CgWork};
    use super::super::objective::{dot, sym_matvec};
    use super::*;

    /// A block-tridiagonal SPD matrix over a path graph of `pf` coordinates per slot, chains
    /// of the given lengths, as a lower CSC in the Hessian's layout (time Laplacian ⊗ a
    /// spatial Laplacian + a small mass).
    fn model(pf: usize, chains: &[usize]) -> (usize, Vec<u32>, Vec<u32>, Vec<f64>) {
        let n_slots: usize = chains.iter().sum();
        let mut next = vec![false; n_slots];
        let mut s0 = 0;
        for &m in chains {
            next[s0..s0 + m - 1].iter_mut().for_each(|v| *v = true);
            s0 += m;
        }
        let (mut col_ptr, mut rows, mut vals) = (vec![0u32], Vec::new(), Vec::new());
        for (s, &nx) in next.iter().enumerate() {
            for r in 0..pf {
                let spatial = |x: usize| if x == r { 2.0 + 0.01 * (1 + r) as f64 } else { -1.0 };
                for x in r..(r + 2).min(pf) {
                    rows.push((s * pf + x) as u32);
                    vals.push(2.0 * spatial(x) * (1.0 + 0.1 * s as f64));
                }
                if nx {
                    for x in r.saturating_sub(1)..(r + 2).min(pf) {
                        rows.push(((s + 1) * pf + x) as u32);
                        vals.push(-spatial(x) * (1.0 + 0.1 * s as f64));
                    }
                }
                col_ptr.push(rows.len() as u32);
            }
        }
        (n_slots * pf, col_ptr, rows, vals)
    }

    #[test]
    fn galerkin_coarse_operator_is_pt_h_p() {
        // The two-level hierarchy's coarse blocks against Pᵀ H P formed densely.
        let (pf, chains) = (3, [5usize, 1, 4]);
        let (n, cp, ri, v) = model(pf, &chains);
        let mut tg = TimeGrid::new(n, pf, &cp, &ri).unwrap();
        assert!(tg.setup(&cp, &v, 0.0));
        let dense = |x: &[f64]| {
            let mut y = vec![0.0; n];
            sym_matvec(&cp, &ri, &v, 0.0, x, &mut y);
            y
        };
        let (fine, coarse) = (&tg.levels[0], &tg.levels[1]);
        let nc = coarse.n_slots * pf;
        let prolong = |e: &[f64]| {
            let mut c = Level::new(coarse.chains.clone(), &tg.bp, 0);
            c.x.copy_from_slice(e);
            let mut f = Level::new(fine.chains.clone(), &tg.bp, 0);
            prolong_add(pf, &c, &mut f);
            f.x
        };
        let mut coarse_level = Level::new(coarse.chains.clone(), &tg.bp, 0);
        coarse_level.d.copy_from_slice(&coarse.d);
        coarse_level.c.copy_from_slice(&coarse.c);
        for j in 0..nc {
            let mut e = vec![0.0; nc];
            e[j] = 1.0;
            let hp = dense(&prolong(&e));
            // (Pᵀ H P) e_j against the coarse operator's column j.
            let mut f = Level::new(fine.chains.clone(), &tg.bp, 0);
            f.r.copy_from_slice(&hp);
            let mut c = Level::new(coarse.chains.clone(), &tg.bp, 0);
            restrict(pf, &f, &mut c);
            coarse_level.x.copy_from_slice(&e);
            coarse_level.b.iter_mut().for_each(|b| *b = 0.0);
            residual(&tg.bp, &mut coarse_level);
            for i in 0..nc {
                assert!((c.b[i] + coarse_level.r[i]).abs() < 1e-12, "entry ({i}, {j})");
            }
        }
    }

    #[test]
    fn pcg_solves_model_in_few_iterations() {
        for steps in [8usize, 64, 256] {
            let pf = 12;
            let (n, cp, ri, v) = model(pf, &[steps - 1, steps / 2 - 1]);
            let mut tg = TimeGrid::new(n, pf, &cp, &ri).unwrap();
            assert!(tg.setup(&cp, &v, 0.0));
            let b: Vec<f64> = (0..n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
            let mut x = vec![0.0; n];
            let done = |_: f64, _: f64, rel: f64| rel <= 1e-10;
            let mut m = |r: &[f64], z: &mut [f64]| tg.apply(r, z);
            let its = pcg(&cp, &ri, &v, 0.0, &mut m, &b, &mut x, &done, 200, &mut CgWork::new(n)).unwrap().iterations;
            let mut y = vec![0.0; n];
            sym_matvec(&cp, &ri, &v, 0.0, &x, &mut y);
            let err: f64 = y.iter().zip(&b).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            assert!(err <= 1e-10 * dot(&b, &b).sqrt());
            assert!(its <= 20, "{steps} steps: {its} iterations");
        }
    }
}
