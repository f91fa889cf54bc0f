//! Work limits: the size of Newton's sparse Cholesky factor, estimated before a solve
//! starts, so that a problem too large for the machine is refused with its estimate
//! (`WorkTooLarge`) instead of running for minutes and then failing to allocate.
//!
//! The estimate ([`crate::solve::work_estimate`]): when even twice the banded bound
//! (unknowns × 2 × unknowns per frame, the fill of a frame-by-frame ordering; AMD can
//! exceed it a little on thin meshes: 6.33e5 vs 6.17e5 on the 24-quad bar at 64 steps)
//! is under the limit, nothing more is done. Otherwise faer's symbolic analysis under AMD
//! (cheaper to run than Newton's space-time orders; those needed 1.1–4.1× fewer flops at
//! 64 steps, so the estimate errs large there, and up to 1.7× more at ≤ 16 steps, where
//! problems are far below the limit: `tests/ordering.rs`)
//! counts the factor's entries exactly at the final step count when that level has at
//! most [`PROBE_UNKNOWNS`] unknowns, else at the largest ladder level that has, scaled by
//! the square of the free-frame ratio: measured on grids, the entries per free frame grow
//! with the frame count (as frames^0.3–0.8) until they level off, so this errs large
//! (`tests/budget.rs` has the table).
//!
//! Where the factor would not fit, the levels from the first one whose factor would not
//! fit solve by multigrid in time, which stores a spatial factor per frame instead
//! ([`time_grid_bytes`], [`crate::solve::work_plan`]); only a problem too large for that
//! too is refused. 2 000 quads at 64 steps (a 100 × 20 bar, refused before): 24.8 s,
//! 400 MB peak, converged (`docs/benchmarks.md`).

use crate::energy::HessianPattern;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::Side;

/// Most unknowns of a level analysed exactly (its pattern takes ≈ 30 MB, the analysis
/// about 3 s: 2 000 quads at 64 steps, 263 000 unknowns, took 2.8 s).
pub const PROBE_UNKNOWNS: usize = 300_000;

/// Bytes per factor entry (an f64; the supernodal factor keeps its row indices per
/// supernode, not per entry).
pub const BYTES_PER_ENTRY: f64 = 8.0;

/// Largest estimated factor accepted, in bytes (3.2 GB). Measured (issue 7, and
/// `tests/budget.rs`): 2 000 quads at 64 steps have 6.95e8 factor entries (5.6 GB; the solve
/// ran 313 s and peaked at 5.7 GB), refused; 1 000 quads at 64 steps have 2.35e8 (1.9 GB),
/// accepted.
pub const MAX_FACTOR_BYTES: f64 = 3.2e9;

/// Entries of the Cholesky factor of a matrix with `pattern` (lower triangle), with the
/// ordering and supernodal setting of Newton's factorisation; `None` if the symbolic
/// analysis fails.
pub fn factor_entries(pattern: &HessianPattern) -> Option<usize> {
    let n = pattern.n;
    let sym = SymbolicSparseColMatRef::new_checked(n, n, &pattern.col_ptr, None, &pattern.row_idx);
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, params).ok().map(|s| s.len_val())
}

/// Bytes a level solving by multigrid in time needs, for a Hessian of `n` unknowns over
/// `free_frames` frames with `values` stored entries and `block_entries` entries in one
/// frame's spatial block factor: the values four times over (Newton's, the time grid's
/// blocks, a damped copy, slack) with their row indices, a block factor per free frame
/// and as many again for the coarser time levels, and a dozen work vectors. bar1000 at
/// 64 steps (1.35e5 unknowns, 3.5e6 values, 7.5e4 block factor entries): 215 MB by this,
/// 193 MB measured peak of the whole solve; swirl256: 52 MB against 50 MB.
pub fn time_grid_bytes(n: usize, free_frames: usize, values: f64, block_entries: usize) -> f64 {
    BYTES_PER_ENTRY * (4.0 * values + 2.0 * (free_frames * block_entries) as f64 + 12.0 * n as f64) + 4.0 * values
}
