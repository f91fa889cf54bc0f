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
