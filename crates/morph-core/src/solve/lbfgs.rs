//! Limited-memory BFGS (the paper's quasi-Newton method), two-loop recursion, backtracking
//! Armijo line search; a pair with sᵀy ≤ 0 is skipped. Converged when
//! ‖∇U‖ ≤ `gtol`·‖∇U₀‖ or U ≤ the objective's `zero_energy`, or (L-BFGS only) when an
//! iteration lowers U by less than `ftol`·U: near the optimum the gradient test can sit
//! below round-off.

use super::objective::{backtrack, dot, norm, Objective};
use super::{IterInfo, LevelOutcome, StopReason};
use std::collections::VecDeque;

/// Settings for [`minimize`] (also used by gradient descent).
#[derive(Clone, Copy, Debug)]
pub struct FirstOrderSettings {
    pub max_iterations: usize,
    /// Relative gradient-norm tolerance.
    pub gtol: f64,
    /// Relative energy-decrease tolerance (L-BFGS only).
    pub ftol: f64,
    /// History length (L-BFGS only).
    pub memory: usize,
}

impl Default for FirstOrderSettings {
    fn default() -> Self {
        FirstOrderSettings { max_iterations: 100_000, gtol: 1e-9, ftol: 1e-15, memory: 10 }
    }
}

/// Minimise `obj` by L-BFGS. `on_iter` may cancel by returning false (then `None`).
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
    let mut hist: VecDeque<(Vec<f64>, Vec<f64>, f64)> = VecDeque::new();
    let mut p = vec![0.0; n];
    let mut x_new = vec![0.0; n];
    let mut g_new = vec![0.0; n];
    let mut alpha_buf = vec![0.0; s.memory];
    for it in 0..s.max_iterations {
        let gn = norm(&g);
        if !on_iter(&IterInfo { iteration: it, energy: e, gradient_norm: gn }) {
            return None;
        }
        if gn <= s.gtol * g0 || gn <= obj.zero_gradient || e <= obj.zero_energy {
            obj.energy(&x);
            return Some(LevelOutcome { iterations: it, energy: e, gradient_norm: gn, stop: StopReason::Converged });
        }
        // Two-loop recursion: p = −H g.
        p.copy_from_slice(&g);
        for (k, (sv, yv, rho)) in hist.iter().enumerate().rev() {
            let a = rho * dot(sv, &p);
            alpha_buf[k] = a;
            for i in 0..n {
                p[i] -= a * yv[i];
            }
        }
        let gamma = match hist.back() {
            Some((sv, yv, _)) => dot(sv, yv) / dot(yv, yv),
            None => 1.0 / gn,
        };
        p.iter_mut().for_each(|v| *v *= gamma);
        for (k, (sv, yv, rho)) in hist.iter().enumerate() {
            let b = rho * dot(yv, &p);
            for i in 0..n {
                p[i] += (alpha_buf[k] - b) * sv[i];
            }
        }
        p.iter_mut().for_each(|v| *v = -*v);
        let mut slope = dot(&g, &p);
        if slope >= 0.0 || !slope.is_finite() {
            hist.clear();
            for i in 0..n {
                p[i] = -g[i] / gn;
            }
            slope = dot(&g, &p);
        }
        let Some((_, _)) = backtrack(obj, &x, e, &p, slope, 1.0, &mut x_new) else {
            return Some(LevelOutcome {
                iterations: it,
                energy: e,
                gradient_norm: gn,
                stop: StopReason::LineSearchFailed,
            });
        };
        let e_new = obj.gradient(&x_new, &mut g_new)?;
        let sv: Vec<f64> = (0..n).map(|i| x_new[i] - x[i]).collect();
        let yv: Vec<f64> = (0..n).map(|i| g_new[i] - g[i]).collect();
        let sy = dot(&sv, &yv);
        if sy > 1e-300 {
            if hist.len() == s.memory {
                hist.pop_front();
            }
            hist.push_back((sv, yv, 1.0 / sy));
        }
        std::mem::swap(&mut x, &mut x_new);
        std::mem::swap(&mut g, &mut g_new);
        let decrease = e - e_new;
        e = e_new;
        if decrease <= s.ftol * e.abs() {
            return Some(LevelOutcome {
                iterations: it + 1,
                energy: e,
                gradient_norm: norm(&g),
                stop: StopReason::Converged,
            });
        }
    }
    obj.energy(&x);
    Some(LevelOutcome {
        iterations: s.max_iterations,
        energy: e,
        gradient_norm: norm(&g),
        stop: StopReason::MaxIterations,
    })
}
