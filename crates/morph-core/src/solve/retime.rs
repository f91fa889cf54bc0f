//! Re-timing a level's start: its frames slide along the start's own path in time.
//!
//! A prolongation (the cubic midpoints, or their extrapolation in [`super::prolong`])
//! puts the new frames at fixed times between the old ones. That is right where the
//! motion is smooth in time and far off where it is not: with the paper's energy a
//! twisting segment's optimum ends with a snap whose last few steps keep their size when
//! the steps double (sizes ≈ a/N + b/k at k steps before the segment's end), so the
//! midpoints halve steps that the new optimum keeps, and Newton spends most of the level
//! moving frames back along the path (`swirl64` at 64 steps: 13 iterations from the
//! extrapolated start, 7 from the re-timed one).
//!
//! The re-timing minimises U over the frames' times only. Frame j of a segment becomes
//! C(sⱼ), with C the cubic Hermite curve in time through the start's frames of that
//! segment ([`TimeCurve`]) and one unknown time per free frame, sⱼ = j (the start itself)
//! at first. With tⱼ = C′(sⱼ) and gⱼ, Hⱼₖ the gradient and Hessian blocks of U,
//!
//! ∂U/∂sⱼ = gⱼ·tⱼ,  ∂²U/∂sⱼ∂sₖ = tⱼᵀHⱼₖtₖ + δⱼₖ gⱼ·C″(sⱼ),
//!
//! which is tridiagonal (H couples consecutive frames only): three products with the
//! assembled H, the frames coloured by index mod 3, give it ([`time_derivatives`]).
//! Damped Newton on s with a backtracking line search that keeps the times in order then
//! costs one assembly per iteration. The tangents are taken less each component's gauge
//! node's (a translation: a null direction of U), so that they vanish on the gauge's fixed
//! coordinates and the Hessian over the free ones serves.
//!
//! Only segments whose start is uneven in time are re-timed ([`UNEVEN`]): on smooth paths
//! the extrapolated start already has the optimum's timing to high order, and moving its
//! frames along the path lowered U yet cost Newton iterations (bar-arch at 32 steps: 5
//! instead of 3).

use super::objective::{dot, sym_matvec, Assembled, Objective};
use crate::energy::{path_energy, FreeMap, HessianPattern, FIXED};
use crate::mesh::Mesh;
use crate::path::gauge_nodes;

/// Segments whose start has a step at least this many times as long as its neighbour are
/// re-timed ([`TimeCurve::unevenness`]). On the reference, scale and 3D cases, smooth
/// paths had at most 1.46 (bar-rot90 at 4 steps, falling towards 1 as the steps double);
/// the twisting swirls 2.0–2.1 at 4 steps and 3.1–5.5 from 8 steps up.
pub const UNEVEN: f64 = 2.0;

/// Newton iterations on the times at most.
const MAX_ITERATIONS: usize = 12;

/// The re-timing stops once its Newton decrement is below this fraction of U: it only has
/// to bring the start near the optimum's timing, the level's Newton does the rest
/// (`swirl64`: 1e-2 to 1e-5 all gave 7 iterations at 64 steps; 1e-3 took 6 re-timing
/// iterations there, 1e-4 took 8).
const RTOL: f64 = 1e-3;

/// Consecutive times stay at least this far apart (in steps of the start path).
const MIN_GAP: f64 = 1e-2;

/// What a re-timing did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RetimeStats {
    /// Newton iterations on the times (each one Hessian assembly).
    pub iterations: usize,
    /// U before and after.
    pub energy_before: f64,
    pub energy_after: f64,
}

/// The cubic Hermite curve in time through one key segment's frames: Catmull–Rom tangents
/// (Pᵢ₊₁ − Pᵢ₋₁)/2 inside, the one-sided quadratic's at the two keys, so that C(i) = Pᵢ
/// and C is C¹ in time.
pub struct TimeCurve<'a> {
    knots: &'a [f64],
    tangents: Vec<f64>,
    m: usize,
    steps: usize,
}

impl<'a> TimeCurve<'a> {
    /// The curve through `knots`: `steps + 1` ≥ 3 frames of `m` coordinates each.
    pub fn new(knots: &'a [f64], m: usize, steps: usize) -> TimeCurve<'a> {
        assert!(steps >= 2 && knots.len() == (steps + 1) * m, "a time curve needs 3 or more frames");
        let p = |i: usize, c: usize| knots[i * m + c];
        let mut tangents = vec![0.0; knots.len()];
        for c in 0..m {
            tangents[c] = 0.5 * (-3.0 * p(0, c) + 4.0 * p(1, c) - p(2, c));
            for i in 1..steps {
                tangents[i * m + c] = 0.5 * (p(i + 1, c) - p(i - 1, c));
            }
            tangents[steps * m + c] = 0.5 * (3.0 * p(steps, c) - 4.0 * p(steps - 1, c) + p(steps - 2, c));
        }
        TimeCurve { knots, tangents, m, steps }
    }

    /// The `order`-th derivative (0, 1 or 2) of C at time `s` ∈ [0, steps], into `out`.
    pub fn eval(&self, s: f64, order: usize, out: &mut [f64]) {
        let i = (s.max(0.0).floor() as usize).min(self.steps - 1);
        let t = s - i as f64;
        let (t2, t3) = (t * t, t * t * t);
        let h = match order {
            0 => [2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t, -2.0 * t3 + 3.0 * t2, t3 - t2],
            1 => [6.0 * t2 - 6.0 * t, 3.0 * t2 - 4.0 * t + 1.0, -6.0 * t2 + 6.0 * t, 3.0 * t2 - 2.0 * t],
            _ => [12.0 * t - 6.0, 6.0 * t - 4.0, -12.0 * t + 6.0, 6.0 * t - 2.0],
        };
        let m = self.m;
        let (a, b) = (&self.knots[i * m..(i + 1) * m], &self.knots[(i + 1) * m..(i + 2) * m]);
        let (ta, tb) = (&self.tangents[i * m..(i + 1) * m], &self.tangents[(i + 1) * m..(i + 2) * m]);
        for c in 0..m {
            out[c] = h[0] * a[c] + h[1] * ta[c] + h[2] * b[c] + h[3] * tb[c];
        }
    }

    /// [`unevenness`] of the curve's frames.
    pub fn unevenness(&self) -> f64 {
        unevenness(self.knots, self.m, self.steps)
    }
}

/// The largest ratio of two consecutive step lengths (Euclidean, over all coordinates),
/// either way round, of `steps + 1` frames of `m` coordinates; 1 for frames that do not
/// move.
pub fn unevenness(frames: &[f64], m: usize, steps: usize) -> f64 {
    let len = |i: usize| {
        let (a, b) = (&frames[i * m..(i + 1) * m], &frames[(i + 1) * m..(i + 2) * m]);
        a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
    };
    (1..steps)
        .map(|i| {
            let (a, b) = (len(i - 1), len(i));
            (a / b).max(b / a)
        })
        .fold(1.0, f64::max)
}

/// U's derivatives in the frames' times at the path `obj.coords` = C(s).
pub struct TimeDerivatives {
    pub energy: f64,
    /// ∂U/∂sⱼ per frame (0 on frames that are not re-timed).
    pub gradient: Vec<f64>,
    /// ∂²U/∂sⱼ² per frame.
    pub diagonal: Vec<f64>,
    /// ∂²U/∂sⱼ∂sⱼ₊₁ per frame (0 where either is not re-timed).
    pub upper: Vec<f64>,
}

/// The buffers of [`time_derivatives`] for one level.
pub struct TimeWork {
    gauge: Gauge,
    g: Vec<f64>,
    values: Vec<f64>,
    colour: [Vec<f64>; 3],
    product: [Vec<f64>; 3],
    curvature: Vec<f64>,
    frame: Vec<f64>,
}

impl TimeWork {
    /// Buffers for `obj`'s level with Hessian `pattern`; `pins` are the problem's pins.
    pub fn new(obj: &Objective, pattern: &HessianPattern, pins: &[usize]) -> TimeWork {
        let (mesh, n) = (obj.mesh, obj.fm.n_free);
        TimeWork {
            gauge: Gauge::new(mesh, pins),
            g: vec![0.0; n],
            values: vec![0.0; pattern.row_idx.len()],
            colour: std::array::from_fn(|_| vec![0.0; n]),
            product: std::array::from_fn(|_| vec![0.0; n]),
            curvature: vec![0.0; n],
            frame: vec![0.0; mesh.node_dofs() * mesh.n_nodes],
        }
    }
}

/// The derivatives of U in the times `s` of the frames marked `moving`, frame f on the
/// curve `curves[f / steps]`, with `obj.coords` holding those frames at C(s) (see the
/// module's formulas); `None` where U is undefined.
pub fn time_derivatives(
    obj: &mut Objective,
    pattern: &HessianPattern,
    curves: &[TimeCurve],
    (steps, s, moving): (usize, &[f64], &[bool]),
    w: &mut TimeWork,
) -> Option<TimeDerivatives> {
    let fm = obj.fm;
    let n_frames = obj.n_frames;
    let x = obj.unknowns();
    let energy = obj.hessian(pattern, &x, &mut w.g, &mut w.values)?;
    // Projected tangents, frames coloured by index mod 3, and their products with H.
    for c in w.colour.iter_mut() {
        c.fill(0.0);
    }
    for f in (0..n_frames).filter(|&f| moving[f]) {
        curves[f / steps].eval(s[f], 1, &mut w.frame);
        w.gauge.project(&mut w.frame);
        free_part(fm, f, &w.frame, &mut w.colour[f % 3]);
    }
    for (c, out) in w.colour.iter().zip(w.product.iter_mut()) {
        sym_matvec(&pattern.col_ptr, &pattern.row_idx, &w.values, 0.0, c, out);
    }
    let mut out = TimeDerivatives {
        energy,
        gradient: vec![0.0; n_frames],
        diagonal: vec![0.0; n_frames],
        upper: vec![0.0; n_frames],
    };
    let pf = fm.per_frame;
    for f in (0..n_frames).filter(|&f| moving[f]) {
        let slot = fm.slot[f].expect("re-timed frames are free");
        let range = slot * pf..(slot + 1) * pf;
        curves[f / steps].eval(s[f], 2, &mut w.frame);
        w.gauge.project(&mut w.frame);
        free_part(fm, f, &w.frame, &mut w.curvature);
        let (t, g) = (&w.colour[f % 3][range.clone()], &w.g[range.clone()]);
        out.gradient[f] = dot(g, t);
        out.diagonal[f] = dot(t, &w.product[f % 3][range.clone()]) + dot(g, &w.curvature[range.clone()]);
        if f + 1 < n_frames && moving[f + 1] {
            out.upper[f] = dot(t, &w.product[(f + 1) % 3][range]);
        }
    }
    Some(out)
}

/// Frame `f`'s free coordinates of the frame vector `v`, into `out` (at their unknowns).
fn free_part(fm: &FreeMap, f: usize, v: &[f64], out: &mut [f64]) {
    let base = fm.slot[f].expect("a free frame") * fm.per_frame;
    for (c, &l) in fm.local.iter().enumerate() {
        if l != FIXED {
            out[base + l as usize] = v[c];
        }
    }
}

/// Re-time the uneven segments ([`UNEVEN`]) of `obj`'s path (`steps` per key segment, its
/// current coordinates) to lower U, in place; `pins` are the problem's pinned nodes, which
/// stay exactly where they are. Keys stay; frames keep their order in time. `None` if
/// nothing was re-timed (no segment uneven, or U undefined at the start).
pub fn retime(obj: &mut Objective, pattern: &HessianPattern, steps: usize, pins: &[usize]) -> Option<RetimeStats> {
    retime_keeping(obj, pattern, steps, pins, &mut None)
}

/// [`retime`], leaving in `keep` its last Hessian assembly if that was at the path it
/// ends on (the level's Newton then starts from it instead of assembling it again).
pub fn retime_keeping(
    obj: &mut Objective,
    pattern: &HessianPattern,
    steps: usize,
    pins: &[usize],
    keep: &mut Option<Assembled>,
) -> Option<RetimeStats> {
    let mesh = obj.mesh;
    let (m, n_frames) = (mesh.node_dofs() * mesh.n_nodes, obj.n_frames);
    if steps < 2 {
        return None;
    }
    let segments = (n_frames - 1) / steps;
    let segment = |k: usize| k * steps * m..((k + 1) * steps + 1) * m;
    let uneven: Vec<bool> = (0..segments).map(|k| unevenness(&obj.coords[segment(k)], m, steps) >= UNEVEN).collect();
    let moving: Vec<bool> = (0..n_frames).map(|f| obj.fm.slot[f].is_some() && uneven[f / steps]).collect();
    if !moving.contains(&true) {
        return None;
    }
    let e0 = path_energy(mesh, obj.functional, &obj.coords, n_frames).filter(|e| e.is_finite())?;
    let mut stats = RetimeStats { iterations: 0, energy_before: e0, energy_after: e0 };
    let start = obj.coords.clone();
    let curves: Vec<TimeCurve> = (0..segments).map(|k| TimeCurve::new(&start[segment(k)], m, steps)).collect();
    let nd = mesh.node_dofs();
    let pinned: Vec<usize> = pins.iter().flat_map(|&a| nd * a..nd * (a + 1)).collect();
    // Times within each segment (the keys at 0).
    let mut s: Vec<f64> = (0..n_frames).map(|f| (f % steps) as f64).collect();
    let mut e = e0;
    let mut trial = obj.coords.clone();
    let mut work = TimeWork::new(obj, pattern, pins);
    // U and the unknowns of the last assembly in `work`.
    let mut assembled = None;
    for _ in 0..MAX_ITERATIONS {
        let Some(d) = time_derivatives(obj, pattern, &curves, (steps, &s, &moving), &mut work) else { break };
        assembled = Some((d.energy, obj.unknowns()));
        stats.iterations += 1;
        let Some((delta, decrement)) = damped_step(&d, &moving) else { break };
        if decrement <= RTOL * e {
            break;
        }
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let s_new: Vec<f64> = s.iter().zip(&delta).map(|(a, b)| a + alpha * b).collect();
            if ordered(&s_new, steps) {
                for f in (0..n_frames).filter(|&f| moving[f]) {
                    let frame = &mut trial[f * m..(f + 1) * m];
                    curves[f / steps].eval(s_new[f], 0, frame);
                    // The curve holds a pin only to round-off.
                    for &c in &pinned {
                        frame[c] = start[f * m + c];
                    }
                }
                let en = path_energy(mesh, obj.functional, &trial, n_frames);
                if en.is_some_and(|en| en <= e - 1e-4 * alpha * decrement) {
                    s = s_new;
                    obj.coords.copy_from_slice(&trial);
                    e = en.unwrap_or(e);
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        trial.copy_from_slice(&obj.coords);
        if !accepted {
            break;
        }
    }
    stats.energy_after = e;
    // The last assembly is at the final path unless a step was taken after it (the
    // iteration limit).
    *keep = assembled.filter(|(_, x)| *x == obj.unknowns()).map(|(energy, x)| Assembled {
        x,
        energy,
        gradient: std::mem::take(&mut work.g),
        values: std::mem::take(&mut work.values),
    });
    Some(stats)
}

/// Every segment's times increase by at least [`MIN_GAP`] from its first key to its last.
fn ordered(s: &[f64], steps: usize) -> bool {
    let segments = (s.len() - 1) / steps;
    (0..segments).all(|k| {
        let seg = &s[k * steps..(k + 1) * steps];
        seg.windows(2).all(|w| w[1] - w[0] >= MIN_GAP) && seg.last().is_some_and(|&l| steps as f64 - l >= MIN_GAP)
    })
}

/// The Newton step δ in the times of the `moving` frames and its decrement −∇U·δ > 0:
/// the tridiagonal Hessian plus μ·(mean |diagonal|), μ = 0 first, then from 1e-6 up ×10
/// until its LDLᵀ is positive definite and δ a descent direction; `None` if none is.
fn damped_step(d: &TimeDerivatives, moving: &[bool]) -> Option<(Vec<f64>, f64)> {
    let idx: Vec<usize> = (0..moving.len()).filter(|&f| moving[f]).collect();
    let scale = idx.iter().map(|&f| d.diagonal[f].abs()).sum::<f64>() / idx.len().max(1) as f64;
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let mut mu = 0.0;
    for _ in 0..20 {
        if let Some(delta) = solve_tridiagonal(d, &idx, mu * scale) {
            let decrement = -dot(&d.gradient, &delta);
            if decrement > 0.0 {
                return Some((delta, decrement));
            }
        }
        mu = if mu == 0.0 { 1e-6 } else { mu * 10.0 };
    }
    None
}

/// Solve (T + shift·I)δ = −∇U for the tridiagonal T of `d` on the frames `idx` (two
/// consecutive frames coupled by `d.upper`), by LDLᵀ; `None` unless every pivot is positive.
pub fn solve_tridiagonal(d: &TimeDerivatives, idx: &[usize], shift: f64) -> Option<Vec<f64>> {
    let k = idx.len();
    let (mut pivot, mut l, mut y) = (vec![0.0; k], vec![0.0; k], vec![0.0; k]);
    for a in 0..k {
        let f = idx[a];
        let off = if a > 0 && idx[a - 1] + 1 == f { d.upper[f - 1] } else { 0.0 };
        l[a] = if off != 0.0 { off / pivot[a - 1] } else { 0.0 };
        pivot[a] = d.diagonal[f] + shift - l[a] * off;
        if pivot[a].is_nan() || pivot[a] <= 0.0 {
            return None;
        }
        y[a] = -d.gradient[f] - if a > 0 { l[a] * y[a - 1] } else { 0.0 };
    }
    let mut delta = vec![0.0; d.gradient.len()];
    let mut next = 0.0;
    for a in (0..k).rev() {
        next = y[a] / pivot[a] - if a + 1 < k { l[a + 1] * next } else { 0.0 };
        delta[idx[a]] = next;
    }
    Some(delta)
}

/// Each unpinned component's gauge node, for taking translations off a frame vector.
struct Gauge {
    /// The gauge nodes, one per unpinned component.
    nodes: Vec<usize>,
    /// For every node, the index in `nodes` of its component's (`None` if pinned).
    of_node: Vec<Option<usize>>,
    nd: usize,
    dim: usize,
}

impl Gauge {
    fn new(mesh: &Mesh, pins: &[usize]) -> Gauge {
        let (label, count) = mesh.components();
        let nodes = gauge_nodes(mesh, pins);
        let mut index = vec![None; count];
        for (i, &a) in nodes.iter().enumerate() {
            index[label[a]] = Some(i);
        }
        let of_node = label.iter().map(|&c| index[c]).collect();
        Gauge { nodes, of_node, nd: mesh.node_dofs(), dim: mesh.kind.dim() }
    }

    /// Subtract from each node's position its gauge node's (a translation per component):
    /// the gauge nodes' positions become 0, U and its derivatives along `v` do not change.
    fn project(&self, v: &mut [f64]) {
        let (nd, dim) = (self.nd, self.dim);
        let shift: Vec<[f64; 3]> =
            self.nodes.iter().map(|&a| std::array::from_fn(|k| if k < dim { v[nd * a + k] } else { 0.0 })).collect();
        for (a, i) in self.of_node.iter().enumerate() {
            if let Some(i) = *i {
                for k in 0..dim {
                    v[nd * a + k] -= shift[i][k];
                }
            }
        }
    }
}
