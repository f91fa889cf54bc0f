//! A drag's next start, extrapolated from its last two optima (secant continuation).
//!
//! In the editor's live drag every move is a warm-started solve from the path on screen,
//! the optimum of the move before. Moves follow the pointer, so consecutive key changes
//! are alike, and so are the optima's changes: with Kⱼ the keys and Pⱼ the optimum of
//! move j, the next move starts at
//!
//! Pₖ + α·(Pₖ − Pₖ₋₁),  α = ⟨Kₖ₊₁ − Kₖ, Kₖ − Kₖ₋₁⟩ / ‖Kₖ − Kₖ₋₁‖² clamped to [0, 2],
//!
//! the projection of this move's key change on the last one's (α = 1 for a steady drag, 0
//! when it turns square or back). Its error is of second order in the move, where the
//! previous optimum's is of first: on the gymnast's drag (`examples/drag.rs`) Newton then
//! needs 2 iterations per move instead of 3–6.
//!
//! The two optima are remembered per thread (like the kept factor of
//! [`super::newton`]) after each warm-started solve, and used only when the next
//! warm start is exactly the last optimum (the caller continues from the path it was
//! given) and the extrapolated start has a lower energy than the plain one. Cold solves
//! neither read nor write it.

use crate::path::Path;
use std::cell::RefCell;

/// The last warm-started solve's keys and optimum, and the one before it if it started
/// from that one's optimum.
struct Memory {
    keys: Vec<Vec<f64>>,
    path: Path,
    before: Option<(Vec<Vec<f64>>, Path)>,
}

thread_local! {
    static LAST: RefCell<Option<Memory>> = const { RefCell::new(None) };
}

/// The largest step along the last change, in units of it.
const MAX_ALPHA: f64 = 2.0;

/// The extrapolated start for a warm solve of `keys` from `start`, if `start` is the last
/// remembered optimum and the one before it is remembered too (same sizes).
pub fn predict(keys: &[Vec<f64>], start: &Path) -> Option<Path> {
    LAST.with(|c| {
        let last = c.borrow();
        let m = last.as_ref()?;
        let (keys0, path0) = m.before.as_ref()?;
        let same = |a: &Path, b: &Path| a.n_frames == b.n_frames && a.n_nodes == b.n_nodes;
        if !same(&m.path, start) || m.path.coords != start.coords || !same(path0, start) {
            return None;
        }
        if keys.len() != m.keys.len() || keys0.len() != m.keys.len() {
            return None;
        }
        let (mut along, mut old) = (0.0, 0.0);
        for ((k, k1), k0) in keys.iter().zip(&m.keys).zip(keys0) {
            if k.len() != k1.len() || k0.len() != k1.len() {
                return None;
            }
            for ((a, b), c) in k.iter().zip(k1).zip(k0) {
                along += (a - b) * (b - c);
                old += (b - c) * (b - c);
            }
        }
        let alpha = (along / old).clamp(0.0, MAX_ALPHA);
        if !(old > 0.0 && alpha > 0.0) {
            return None;
        }
        let mut out = start.clone();
        for (x, p0) in out.coords.iter_mut().zip(&path0.coords) {
            *x += alpha * (*x - p0);
        }
        Some(out)
    })
}

/// Remember a warm-started solve of `keys` from `start` that reached `optimum`.
pub fn remember(keys: &[Vec<f64>], start: &Path, optimum: &Path) {
    LAST.with(|c| {
        let mut last = c.borrow_mut();
        let before = last.take().filter(|m| m.path.coords == start.coords).map(|m| (m.keys, m.path));
        *last = Some(Memory { keys: keys.to_vec(), path: optimum.clone(), before });
    });
}
