//! Prolongation between ladder levels (§3.3's frame doubling) by Richardson extrapolation.
//!
//! The optimum at N steps per key segment approximates the continuous least-energy path
//! with an error of first order in 1/N: each step's stiffness is taken on the frame the
//! step starts from, a one-sided rule like the forward Euler method. So, with I the
//! doubling of [`insert_midpoints`] (cubic midpoints in time) and P_N the optimum at N
//! steps, P_2N ≈ I(P_N) + ½·(I(P_N) − I(I(P_N/2))): the change from N/2 to N steps,
//! halved, is the change still to come. Measured on the reference cases at 8–64 steps,
//! this start needs 3–5 Newton iterations where the cubic midpoints alone need 4–8, and
//! 13 instead of 24 at 64 steps on `swirl64` (see docs/benchmarks.md), although its
//! energy is sometimes a little above theirs.

use crate::path::{insert_midpoints, Path};

/// The extrapolated start is used unless its energy exceeds this many times the cubic
/// midpoints' (a guard against a wild extrapolation; on the reference and scale cases it
/// is within 1.02 of it or below).
pub const ENERGY_GUARD: f64 = 2.0;

/// The weight of the first-order Richardson step: 1/(2¹ − 1) of the halved change.
const RICHARDSON: f64 = 0.5;

/// The extrapolated start at 2N steps from the optima `fine` (N steps per segment) and
/// `coarse` (N/2 steps; at N = 2 the keys themselves, the 1-step path), through `n_keys`
/// keys. `None` if the two do not have those frame counts.
pub fn extrapolate(fine: &Path, coarse: &Path, n_keys: usize) -> Option<Path> {
    let segments = n_keys - 1;
    let n = (fine.n_frames - 1) / segments;
    let ok = n >= 2
        && n.is_multiple_of(2)
        && fine.n_frames == segments * n + 1
        && coarse.n_frames == segments * (n / 2) + 1
        && coarse.frame_len() == fine.frame_len();
    if !ok {
        return None;
    }
    let mut out = insert_midpoints(fine, n_keys);
    let twice = insert_midpoints(&insert_midpoints(coarse, n_keys), n_keys);
    for (x, y) in out.coords.iter_mut().zip(&twice.coords) {
        *x += RICHARDSON * (*x - y);
    }
    Some(out)
}
