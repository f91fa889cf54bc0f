//! Prolongation between ladder levels (§3.3's frame doubling) by Richardson
//! extrapolation of the levels' optima.
//!
//! The optimum at N steps per key segment approximates the continuous least-energy path
//! with an error of first order in 1/N: each step's stiffness is taken on the frame the
//! step starts from, a one-sided rule like the forward Euler method. So, with I the
//! doubling of [`insert_midpoints`] (cubic midpoints in time) and P_N the optimum at N
//! steps, P_2N ≈ I(P_N) + ½·(I(P_N) − I²(P_N/2)): half the change the last doubling made
//! is still to come. At 8–64 steps this start needs 3–5 Newton iterations on the
//! reference cases where the cubic midpoints need 4–8, and 13 instead of 24 at 64 steps
//! on `swirl64`; on the 3D vase, whose cubic start is already close, one more at 8 and at
//! 64 steps (docs/benchmarks.md). A change measured from the last two doublings does not
//! predict where it helps (tried: the ratio of successive changes is 0.6–0.95 on the
//! swirls, where it helps most, and 0.3–0.8 on the vase), so the weight is fixed.

use crate::path::{insert_midpoints, Path};

/// The weight of the last change: 1/(2¹ − 1) of the halved step, first-order Richardson.
const WEIGHT: f64 = 0.5;

/// The extrapolated start is used unless its energy exceeds this many times the cubic
/// midpoints' (a guard against a wild extrapolation; on the reference, scale and 3D cases
/// the ratio is 0.75–1.06 except at 8 steps on the vase, 1.37).
pub const ENERGY_GUARD: f64 = 2.0;

/// The ladder's memory for extrapolation: the optimum one level below the current one.
pub struct Prolongation {
    coarse: Option<Path>,
}

impl Prolongation {
    /// Before the first level; `coarse` is the optimum below it if there is one (the keys
    /// themselves, as the 1-step path, below 2 steps).
    pub fn new(coarse: Option<Path>) -> Prolongation {
        Prolongation { coarse }
    }

    /// The extrapolated start at 2N steps from `fine`, the optimum at N steps through
    /// `n_keys` keys; `None` without a coarser optimum of the right size. Remembers `fine`
    /// as the coarser optimum of the next doubling.
    pub fn extrapolate(&mut self, fine: &Path, n_keys: usize) -> Option<Path> {
        let coarse = self.coarse.replace(fine.clone())?;
        let segments = n_keys - 1;
        let n = (fine.n_frames - 1) / segments;
        let sizes = n >= 2
            && n.is_multiple_of(2)
            && fine.n_frames == segments * n + 1
            && coarse.n_frames == segments * (n / 2) + 1
            && coarse.frame_len() == fine.frame_len();
        if !sizes {
            return None;
        }
        let mut out = insert_midpoints(fine, n_keys);
        let twice = insert_midpoints(&insert_midpoints(&coarse, n_keys), n_keys);
        for (x, y) in out.coords.iter_mut().zip(&twice.coords) {
            *x += WEIGHT * (*x - y);
        }
        Some(out)
    }
}
