//! Steepest descent (the paper's gradient method) with a backtracking Armijo line search;
//! each search starts from twice the last accepted step. Converged when
//! ‖∇U‖ ≤ `gtol`·‖∇U₀‖ (or U ≤ the objective's `zero_energy`). Slow on purpose: it
//! shows why the paper needed minutes.

use super::lbfgs::FirstOrderSettings;
use super::objective::{backtrack, norm, Objective};
use super::{IterInfo, LevelOutcome, StopReason};

/// Minimise `obj` by gradient descent. `on_iter` may cancel by returning false.
pub fn minimize(
    obj: &mut Objective,
    s: &FirstOrderSettings,
    on_iter: &mut dyn FnMut(&IterInfo) -> bool,
) -> Option<LevelOutcome> {
    let n = obj.fm.n_free;
    let mut x = obj.unknowns();
    let mut g = vec![0.0; n];
    let mut e = obj.gradient(&x, &mut g)?;
    if n == 0 {
        return Some(LevelOutcome { iterations: 0, energy: e, gradient_norm: 0.0, stop: StopReason::NoUnknowns });
    }
    let g0 = norm(&g).max(f64::MIN_POSITIVE);
    let mut p = vec![0.0; n];
    let mut x_new = vec![0.0; n];
    let mut alpha = 1.0 / g0;
    for it in 0..s.max_iterations {
        let gn = norm(&g);
        if !on_iter(&IterInfo { iteration: it, energy: e, gradient_norm: gn }) {
            return None;
        }
        if gn <= s.gtol * g0 || gn <= obj.zero_gradient || e <= obj.zero_energy {
            obj.energy(&x);
            return Some(LevelOutcome { iterations: it, energy: e, gradient_norm: gn, stop: StopReason::Converged });
        }
        for i in 0..n {
            p[i] = -g[i];
        }
        let Some((a, _)) = backtrack(obj, &x, e, &p, -gn * gn, 2.0 * alpha, &mut x_new) else {
            return Some(LevelOutcome {
                iterations: it,
                energy: e,
                gradient_norm: gn,
                stop: StopReason::LineSearchFailed,
            });
        };
        alpha = a;
        std::mem::swap(&mut x, &mut x_new);
        e = obj.gradient(&x, &mut g)?;
    }
    obj.energy(&x);
    Some(LevelOutcome {
        iterations: s.max_iterations,
        energy: e,
        gradient_norm: norm(&g),
        stop: StopReason::MaxIterations,
    })
}
