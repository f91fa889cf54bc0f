//! Fill-reducing orderings of the space-time Hessian built from its structure.
//!
//! The unknowns are laid out frame after frame (non-key "slots" of `per_frame` coordinates,
//! every slot with the same within-frame graph), and consecutive slots couple where the
//! pattern says so: the graph is the mesh graph × a chain in time. Nested dissection of
//! that product cuts either in space (a BFS level set of the mesh graph, in every frame of
//! the box) or in time (one frame), whichever separator is smaller; boxes too small to cut
//! are ordered frame after frame, which on a chain of frames causes no fill beyond the
//! band. Which ordering is cheapest depends on the mesh's shape against the frame count,
//! so the factorisation analyses several and keeps the one with the fewest flops
//! ([`cholesky_flops`]).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Par, Side};
use std::collections::HashMap;

/// Boxes with at most this many unknowns are not dissected further.
const LEAF_UNKNOWNS: usize = 16;

/// The space-time structure of a Hessian pattern: the within-frame graph over groups of
/// coordinates with identical neighbourhoods (a node's coordinates), and the time chain.
pub struct SpaceTime {
    per_frame: usize,
    /// Coordinates (local indices within a frame) of each group.
    dofs: Vec<Vec<u32>>,
    /// Neighbouring groups within a frame.
    adj: Vec<Vec<u32>>,
    /// Runs of consecutive coupled slots: (first slot, slot count).
    chains: Vec<(usize, usize)>,
}

impl SpaceTime {
    /// Read the structure off a lower-triangle CSC pattern whose unknown `s·per_frame + r`
    /// is local coordinate r of slot s. `None` if the pattern is not of that form.
    pub fn from_pattern(n: usize, per_frame: usize, col_ptr: &[u32], row_idx: &[u32]) -> Option<SpaceTime> {
        if per_frame == 0 || !n.is_multiple_of(per_frame) {
            return None;
        }
        let n_slots = n / per_frame;
        // Closed within-frame neighbourhoods from slot 0's same-frame block.
        let mut nbr: Vec<Vec<u32>> = (0..per_frame as u32).map(|r| vec![r]).collect();
        for c in 0..per_frame {
            for &r in &row_idx[col_ptr[c] as usize..col_ptr[c + 1] as usize] {
                let r = r as usize;
                if r < per_frame && r != c {
                    nbr[c].push(r as u32);
                    nbr[r].push(c as u32);
                }
            }
        }
        for v in nbr.iter_mut() {
            v.sort_unstable();
            v.dedup();
        }
        let mut group_of = vec![0u32; per_frame];
        let mut groups: HashMap<&[u32], u32> = HashMap::new();
        let mut dofs: Vec<Vec<u32>> = Vec::new();
        for (r, v) in nbr.iter().enumerate() {
            let g = *groups.entry(v.as_slice()).or_insert_with(|| {
                dofs.push(Vec::new());
                (dofs.len() - 1) as u32
            });
            dofs[g as usize].push(r as u32);
            group_of[r] = g;
        }
        let adj: Vec<Vec<u32>> = dofs
            .iter()
            .enumerate()
            .map(|(g, d)| {
                let mut a: Vec<u32> =
                    nbr[d[0] as usize].iter().map(|&r| group_of[r as usize]).filter(|&h| h as usize != g).collect();
                a.sort_unstable();
                a.dedup();
                a
            })
            .collect();
        // Slot s couples to s + 1 if its first column has a row in the next slot.
        let mut chains = Vec::new();
        let mut start = 0;
        for s in 0..n_slots {
            let c = s * per_frame;
            let next = (s + 1) * per_frame;
            let coupled = s + 1 < n_slots
                && row_idx[col_ptr[c] as usize..col_ptr[c + 1] as usize].iter().any(|&r| r as usize >= next);
            if !coupled {
                chains.push((start, s + 1 - start));
                start = s + 1;
            }
        }
        Some(SpaceTime { per_frame, dofs, adj, chains })
    }

    /// Runs of consecutive coupled slots: (first slot, slot count), in slot order.
    pub fn chains(&self) -> &[(usize, usize)] {
        &self.chains
    }

    /// Frame after frame, each frame in a Cuthill–McKee order of the mesh graph (BFS from a
    /// pseudo-peripheral vertex): eliminating a frame then reaches into the next frame
    /// only a band at a time, so each column holds about one frame plus a band.
    pub fn time_major(&self) -> Vec<u32> {
        let frame = self.frame_order();
        let n_slots: usize = self.chains.iter().map(|c| c.1).sum();
        let mut out = Vec::with_capacity(n_slots * self.per_frame);
        self.emit(&frame, 0, n_slots, &mut out);
        out
    }

    /// The groups of one frame in a Cuthill–McKee order (each component's BFS from a
    /// pseudo-peripheral vertex).
    fn frame_order(&self) -> Vec<u32> {
        let mut work = Work::new(self.dofs.len());
        let all: Vec<u32> = (0..self.dofs.len() as u32).collect();
        let mut frame = Vec::with_capacity(self.dofs.len());
        let mut order = Vec::new();
        for comp in work.components(&self.adj, &all) {
            let m = work.mark(&comp);
            let root = work.peripheral(&self.adj, comp[0], m, &mut order);
            work.bfs(&self.adj, root, m, &mut order);
            frame.extend_from_slice(&order);
        }
        frame
    }

    /// The orders of the split factorisation ([`super::split`]): the chain's middle slot
    /// m and, for the slots before it and those after it, that half's own order (by
    /// [`SpaceTime::nested_dissection`]'s cuts with `dissection`, else frame after frame,
    /// the later half from its last frame back to m + 1 so that its band, too, ends at m)
    /// followed by slot m's coordinates in their natural order. `None` unless the pattern
    /// is one chain of at least three slots.
    pub fn split_orders(&self, dissection: bool) -> Option<(usize, [Vec<u32>; 2])> {
        let &[(0, len)] = self.chains.as_slice() else { return None };
        if len < 3 {
            return None;
        }
        let m = len / 2;
        let frame = self.frame_order();
        let mut work = Work::new(self.dofs.len());
        let all: Vec<u32> = (0..self.dofs.len() as u32).collect();
        let mut half = |t0: usize, t1: usize, backwards: bool| {
            let mut out = Vec::with_capacity((t1 - t0 + 1) * self.per_frame);
            if dissection {
                self.dissect(&mut work, all.clone(), t0, t1, 1.0, &mut out);
            } else if backwards {
                for t in (t0..t1).rev() {
                    self.emit(&frame, t, t + 1, &mut out);
                }
            } else {
                self.emit(&frame, t0, t1, &mut out);
            }
            out.extend((m * self.per_frame..(m + 1) * self.per_frame).map(|i| i as u32));
            out
        };
        let early = half(0, m, false);
        let late = half(m + 1, len, true);
        Some((m, [early, late]))
    }

    /// Nested dissection of mesh × time; a time separator (one frame of the box) counts
    /// `time_weight` times its size when compared with a space separator.
    pub fn nested_dissection(&self, time_weight: f64) -> Vec<u32> {
        let mut work = Work::new(self.dofs.len());
        let mut out = Vec::new();
        let all: Vec<u32> = (0..self.dofs.len() as u32).collect();
        for &(t0, len) in &self.chains {
            self.dissect(&mut work, all.clone(), t0, t0 + len, time_weight, &mut out);
        }
        out
    }

    fn weight(&self, verts: &[u32]) -> usize {
        verts.iter().map(|&v| self.dofs[v as usize].len()).sum()
    }

    /// Append the unknowns of groups `verts` in slots `t0..t1`, frame after frame.
    fn emit(&self, verts: &[u32], t0: usize, t1: usize, out: &mut Vec<u32>) {
        for t in t0..t1 {
            for &v in verts {
                out.extend(self.dofs[v as usize].iter().map(|&r| (t * self.per_frame) as u32 + r));
            }
        }
    }

    /// Order the box `verts` × slots `t0..t1` into `out`.
    fn dissect(&self, work: &mut Work, verts: Vec<u32>, t0: usize, t1: usize, time_weight: f64, out: &mut Vec<u32>) {
        let len = t1 - t0;
        let w = self.weight(&verts);
        if w * len <= LEAF_UNKNOWNS {
            self.emit(&verts, t0, t1, out);
            return;
        }
        let mut comps = work.components(&self.adj, &verts);
        if comps.len() > 1 {
            for c in comps {
                self.dissect(work, c, t0, t1, time_weight, out);
            }
            return;
        }
        let verts = comps.pop().unwrap();
        let space = work.level_separator(&self.adj, &verts, |v| self.dofs[v as usize].len());
        let space_cost = space.as_ref().map_or(f64::INFINITY, |(_, s, _)| (self.weight(s) * len) as f64);
        let time_cost = if len >= 2 { time_weight * w as f64 } else { f64::INFINITY };
        if space_cost.is_finite() && space_cost <= time_cost {
            let (a, s, b) = space.unwrap();
            self.dissect(work, a, t0, t1, time_weight, out);
            self.dissect(work, b, t0, t1, time_weight, out);
            self.emit(&s, t0, t1, out);
        } else if time_cost.is_finite() {
            let mid = t0 + len / 2;
            self.dissect(work, verts.clone(), t0, mid, time_weight, out);
            if mid + 1 < t1 {
                self.dissect(work, verts.clone(), mid + 1, t1, time_weight, out);
            }
            self.emit(&verts, mid, mid + 1, out);
        } else {
            self.emit(&verts, t0, t1, out);
        }
    }
}

/// Scratch for graph searches over a vertex subset: stamps mark membership and visits.
struct Work {
    member: Vec<u32>,
    seen: Vec<u32>,
    level: Vec<u32>,
    stamp: u32,
}

impl Work {
    fn new(n: usize) -> Work {
        Work { member: vec![0; n], seen: vec![0; n], level: vec![0; n], stamp: 0 }
    }

    fn mark(&mut self, verts: &[u32]) -> u32 {
        self.stamp += 1;
        for &v in verts {
            self.member[v as usize] = self.stamp;
        }
        self.stamp
    }

    /// Connected components of the subgraph induced by `verts`.
    fn components(&mut self, adj: &[Vec<u32>], verts: &[u32]) -> Vec<Vec<u32>> {
        let m = self.mark(verts);
        let mut out = Vec::new();
        for &v in verts {
            if self.seen[v as usize] == m {
                continue;
            }
            self.seen[v as usize] = m;
            let mut comp = vec![v];
            let mut i = 0;
            while i < comp.len() {
                let u = comp[i] as usize;
                i += 1;
                for &x in &adj[u] {
                    if self.member[x as usize] == m && self.seen[x as usize] != m {
                        self.seen[x as usize] = m;
                        comp.push(x);
                    }
                }
            }
            out.push(comp);
        }
        out
    }

    /// BFS from `root` within the marked set (stamp `m`): visit order and level count.
    fn bfs(&mut self, adj: &[Vec<u32>], root: u32, m: u32, order: &mut Vec<u32>) -> u32 {
        self.stamp += 1;
        let s = self.stamp;
        order.clear();
        order.push(root);
        self.seen[root as usize] = s;
        self.level[root as usize] = 0;
        let mut i = 0;
        while i < order.len() {
            let u = order[i] as usize;
            i += 1;
            for &x in &adj[u] {
                if self.member[x as usize] == m && self.seen[x as usize] != s {
                    self.seen[x as usize] = s;
                    self.level[x as usize] = self.level[u] + 1;
                    order.push(x);
                }
            }
        }
        self.level[*order.last().unwrap() as usize] + 1
    }

    /// A pseudo-peripheral vertex of the marked set (stamp `m`) containing `start`: the
    /// farthest vertex of repeated BFS sweeps, while the depth grows.
    fn peripheral(&mut self, adj: &[Vec<u32>], start: u32, m: u32, order: &mut Vec<u32>) -> u32 {
        let mut root = start;
        let mut depth = 0;
        for _ in 0..3 {
            let d = self.bfs(adj, root, m, order);
            if d <= depth {
                break;
            }
            depth = d;
            root = *order.last().unwrap();
        }
        root
    }

    /// A vertex separator of the connected set `verts`: a BFS level set from a
    /// pseudo-peripheral vertex, the lightest one that leaves both sides at least a third
    /// of the weight. `None` if the set is too shallow to cut.
    #[allow(clippy::type_complexity)]
    fn level_separator(
        &mut self,
        adj: &[Vec<u32>],
        verts: &[u32],
        weight: impl Fn(u32) -> usize,
    ) -> Option<(Vec<u32>, Vec<u32>, Vec<u32>)> {
        let m = self.mark(verts);
        let mut order = Vec::with_capacity(verts.len());
        let root = self.peripheral(adj, verts[0], m, &mut order);
        let depth = self.bfs(adj, root, m, &mut order) as usize;
        if depth < 3 {
            return None;
        }
        let mut lw = vec![0usize; depth];
        for &v in &order {
            lw[self.level[v as usize] as usize] += weight(v);
        }
        let total: usize = lw.iter().sum();
        let mut below = 0;
        let mut best: Option<usize> = None;
        let mut median = None;
        for l in 0..depth - 1 {
            let rest = total - lw[l];
            if l >= 1 {
                if 3 * below >= rest && 3 * (rest - below) >= rest && best.is_none_or(|b| lw[l] < lw[b]) {
                    best = Some(l);
                }
                if median.is_none() && 2 * (below + lw[l]) >= total {
                    median = Some(l);
                }
            }
            below += lw[l];
        }
        let cut = best.or(median).unwrap_or(depth - 2) as u32;
        let (mut a, mut s, mut b) = (Vec::new(), Vec::new(), Vec::new());
        for &v in &order {
            let l = self.level[v as usize];
            match l.cmp(&cut) {
                std::cmp::Ordering::Less => a.push(v),
                std::cmp::Ordering::Equal => s.push(v),
                std::cmp::Ordering::Greater => b.push(v),
            }
        }
        Some((a, s, b))
    }
}

/// faer's numeric LLᵀ, on one thread, of the lower-triangle `values` (on `pattern`) into
/// `l` under `symbolic`'s analysis; false if not positive definite.
pub fn factorize<T: faer::traits::ComplexField>(
    symbolic: &SymbolicCholesky<u32>,
    pattern: SymbolicSparseColMatRef<'_, u32>,
    values: &[T],
    l: &mut [T],
    mem: &mut MemBuffer,
) -> bool {
    let mat = SparseColMatRef::new(pattern, values);
    let stack = MemStack::new(mem);
    symbolic.factorize_numeric_llt(l, mat, Side::Lower, Default::default(), Par::Seq, stack, Default::default()).is_ok()
}

/// Multiply-adds of the numeric factorisation a symbolic analysis implies: Σ over the
/// columns of L of (non-zeros in the column)².
pub fn cholesky_flops(symbolic: &SymbolicCholesky<u32>) -> f64 {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(s) => {
            let (begin, end, rows) = (s.supernode_begin(), s.supernode_end(), s.col_ptr_for_row_idx());
            (0..s.n_supernodes())
                .map(|k| {
                    let width = (end[k] - begin[k]) as f64;
                    let below = (rows[k + 1] - rows[k]) as f64;
                    // Columns j = 0..width hold width − j + below entries.
                    (0..width as usize).map(|j| (width - j as f64 + below).powi(2)).sum::<f64>()
                })
                .sum()
        }
        SymbolicCholeskyRaw::Simplicial(s) => s.col_ptr().windows(2).map(|w| ((w[1] - w[0]) as f64).powi(2)).sum(),
    }
}

/// The mean width of the supernodes a factorisation's multiply-adds fall in, weighted by
/// those multiply-adds ([`cholesky_flops`]): the size of its dense kernels. 1 for a
/// simplicial analysis.
pub fn flop_weighted_supernode_width(symbolic: &SymbolicCholesky<u32>) -> f64 {
    match symbolic.raw() {
        SymbolicCholeskyRaw::Supernodal(s) => {
            let (begin, end, rows) = (s.supernode_begin(), s.supernode_end(), s.col_ptr_for_row_idx());
            let (mut weighted, mut total) = (0.0, 0.0);
            for k in 0..s.n_supernodes() {
                let width = (end[k] - begin[k]) as f64;
                let below = (rows[k + 1] - rows[k]) as f64;
                let flops = (0..width as usize).map(|j| (width - j as f64 + below).powi(2)).sum::<f64>();
                weighted += flops * width;
                total += flops;
            }
            if total > 0.0 {
                weighted / total
            } else {
                1.0
            }
        }
        SymbolicCholeskyRaw::Simplicial(_) => 1.0,
    }
}

/// Whether the ladder's levels above one that chose the time-major ordering at `steps`
/// per segment take it without analysing the dissection: from 4 steps up. The
/// dissection's flops relative to time-major's grew with every doubling from 4 steps on
/// every reference, scale and 3D case (`tests/ordering.rs`; e.g. the vase 0.35, 0.87, 1.35,
/// 1.71, 1.95 at 4–64 steps), so once time-major wins it keeps winning; below 4 steps
/// the ratio moved both ways.
pub fn ladder_keeps_time_major(chosen: &str, steps: usize) -> bool {
    chosen == "time-major" && steps >= 4
}

/// A symbolic analysis with the ordering it was given, and every candidate's flops.
pub struct Analysis {
    pub symbolic: SymbolicCholesky<u32>,
    /// The chosen ordering's name.
    pub chosen: &'static str,
    /// (ordering, multiply-adds per numeric factorisation) of each candidate analysed.
    pub candidates: Vec<(&'static str, f64)>,
}

/// Analyse the lower-triangle `pattern` (unknown `s·per_frame + r` is coordinate r of slot
/// s) under the space-time orderings and keep the one with the fewest flops; AMD only where
/// the pattern is not of that form. (On the reference, scale and 3D cases at 64 steps AMD
/// needed 1.1–4.1× the flops of the better space-time ordering. At ≤ 16 steps it sometimes
/// needed fewer, by up to 1.7×, but those factorisations are cheap and its analysis is
/// not: analysing it too cost bar-arch 8 % and bar-rot90 12 % of their instructions; see
/// docs/benchmarks.md.)
/// Supernodal is forced: on these Hessians it measured 1.3–3× faster than the simplicial
/// kernel faer's heuristic picks for small meshes.
/// With `time_major_only`, the dissection is not analysed (see [`ladder_keeps_time_major`]).
pub fn analyse(pattern: SymbolicSparseColMatRef<'_, u32>, per_frame: usize, time_major_only: bool) -> Option<Analysis> {
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let n = pattern.nrows();
    let mut best: Option<(f64, &'static str, SymbolicCholesky<u32>)> = None;
    let mut candidates = Vec::new();
    if let Some(st) = SpaceTime::from_pattern(n, per_frame, pattern.col_ptr(), pattern.row_idx()) {
        let dissection = (!time_major_only).then(|| ("dissection", st.nested_dissection(1.0)));
        for (name, fwd) in std::iter::once(("time-major", st.time_major())).chain(dissection) {
            // An order that is not a permutation (a bug) is skipped, not a panic in faer.
            let mut inv = vec![u32::MAX; n];
            for (k, &i) in fwd.iter().enumerate() {
                if let Some(slot) = inv.get_mut(i as usize).filter(|v| **v == u32::MAX) {
                    *slot = k as u32;
                }
            }
            if fwd.len() != n || inv.contains(&u32::MAX) {
                debug_assert!(false, "{name} is not a permutation");
                continue;
            }
            let perm = PermRef::new_checked(&fwd, &inv, n);
            let Ok(sym) = factorize_symbolic_cholesky(pattern, Side::Lower, SymmetricOrdering::Custom(perm), params)
            else {
                continue;
            };
            let flops = cholesky_flops(&sym);
            candidates.push((name, flops));
            if best.as_ref().is_none_or(|b| flops < b.0) {
                best = Some((flops, name, sym));
            }
        }
    }
    if best.is_none() {
        let amd = factorize_symbolic_cholesky(pattern, Side::Lower, SymmetricOrdering::Amd, params).ok()?;
        let flops = cholesky_flops(&amd);
        candidates.push(("amd", flops));
        if best.as_ref().is_none_or(|b| flops < b.0) {
            best = Some((flops, "amd", amd));
        }
    }
    let best = best?;
    Some(Analysis { symbolic: best.2, chosen: best.1, candidates })
}
