//! The path energy (Eq. 1–8) over all frames, with its exact gradient and sparse Hessian.
//!
//! U(X⁰, …, X^F) = Σᵢ₌₁..F Σₑ uₑⁱᵀ Kₑ(Xⁱ⁻¹) uₑⁱ,  uⁱ = Xⁱ − Xⁱ⁻¹  (no ½).
//!
//! That is [`StepEnergy::Paper`]. Beyond the paper, [`StepEnergy::Symmetric`] measures each
//! step from both ends, ½[uᵀKₑ(Xⁱ⁻¹)u + uᵀKₑ(Xⁱ)u]: Eq. 8's linear strain leaves a step
//! u = θJ(X − c) (a rotation plus a growth by √(1+θ²)) free for any θ when measured from
//! Xⁱ⁻¹ alone, which makes twisting morphs end with a snap; from both ends only
//! translations are free.
//!
//! Step i couples frames i−1 and i only, so the Hessian is block tridiagonal in time, and
//! each block is as sparse as the mesh. [`HessianPattern`] lays out its lower triangle over
//! the free coordinates once per (mesh, frame count, free set); assembly is then a scatter.

use crate::element::{area_of, step_energy_derivatives_of, step_energy_gradient_of, step_energy_of, ElementKind};
use crate::mesh::Mesh;
use crate::parallel::both;
use serde::{Deserialize, Serialize};

/// Largest element coordinate count (the shell's 24) for stack buffers.
const MAX_EDOFS: usize = 24;

/// Which step energy the path functional sums over elements and steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StepEnergy {
    /// Eq. 8: uᵀKₑ(Xⁱ⁻¹)u, the stiffness on the previous frame (the default).
    #[default]
    Paper,
    /// ½[uᵀKₑ(Xⁱ⁻¹)u + uᵀKₑ(Xⁱ)u], measured from both ends of the step (snap-free).
    Symmetric,
}

impl StepEnergy {
    /// The name used in files, options and reports.
    pub fn name(self) -> &'static str {
        match self {
            StepEnergy::Paper => "paper",
            StepEnergy::Symmetric => "symmetric",
        }
    }
}

impl std::str::FromStr for StepEnergy {
    type Err = crate::MorphError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "paper" => Ok(StepEnergy::Paper),
            "symmetric" => Ok(StepEnergy::Symmetric),
            _ => Err(crate::MorphError::BadOption(format!("unknown energy '{s}' (paper, symmetric)"))),
        }
    }
}

/// The constants of the path functional: the element's Lamé pair (plane stress for the
/// quad, 3D for the shell) and the step energy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Functional {
    pub lam: f64,
    pub mu: f64,
    pub step: StepEnergy,
}

impl Functional {
    /// The functional of `material` on elements of `kind` with step energy `step`.
    pub fn new(material: &crate::Material, kind: ElementKind, step: StepEnergy) -> Functional {
        let (lam, mu) = material.lame(kind);
        Functional { lam, mu, step }
    }

    /// The paper's functional (Eq. 8) with Lamé pair (λ, μ).
    pub fn paper(lam: f64, mu: f64) -> Functional {
        Functional { lam, mu, step: StepEnergy::Paper }
    }

    /// The same functional on a material `factor` times as stiff (U scales with it).
    pub fn scaled(self, factor: f64) -> Functional {
        Functional { lam: self.lam * factor, mu: self.mu * factor, ..self }
    }
}

/// One element's step energy under `f` (`xp`, `xc`: its coordinates in frames i−1, i).
#[inline]
pub fn element_energy(kind: ElementKind, f: Functional, xp: &[f64], xc: &[f64]) -> Option<f64> {
    let forward = step_energy_of(kind, xp, xc, f.lam, f.mu)?;
    match f.step {
        StepEnergy::Paper => Some(forward),
        StepEnergy::Symmetric => Some(0.5 * (forward + step_energy_of(kind, xc, xp, f.lam, f.mu)?)),
    }
}

/// [`element_energy`] with its gradient in (xp, xc) (`grad`: 2·ne values, xp's first).
/// The backward term uᵀKₑ(Xⁱ)u is the forward kernel with the frames swapped, so its
/// gradient is the kernel's with the two halves swapped.
#[inline]
pub fn element_gradient(kind: ElementKind, f: Functional, xp: &[f64], xc: &[f64], grad: &mut [f64]) -> Option<f64> {
    let forward = step_energy_gradient_of(kind, xp, xc, f.lam, f.mu, grad)?;
    if f.step == StepEnergy::Paper {
        return Some(forward);
    }
    let ne = xp.len();
    let mut back = [0.0; 2 * MAX_EDOFS];
    let backward = step_energy_gradient_of(kind, xc, xp, f.lam, f.mu, &mut back[..2 * ne])?;
    for k in 0..ne {
        grad[k] = 0.5 * (grad[k] + back[ne + k]);
        grad[ne + k] = 0.5 * (grad[ne + k] + back[k]);
    }
    Some(0.5 * (forward + backward))
}

/// [`element_gradient`] with the Hessian (`hess`: (2·ne)² row-major); `scratch` holds
/// another (2·ne)² for the backward term of the symmetric energy.
#[inline]
pub fn element_derivatives(
    kind: ElementKind,
    f: Functional,
    xp: &[f64],
    xc: &[f64],
    grad: &mut [f64],
    hess: &mut [f64],
    scratch: &mut [f64],
) -> Option<f64> {
    let forward = step_energy_derivatives_of(kind, xp, xc, f.lam, f.mu, grad, hess)?;
    if f.step == StepEnergy::Paper {
        return Some(forward);
    }
    let ne = xp.len();
    let n = 2 * ne;
    let mut back = [0.0; 2 * MAX_EDOFS];
    let backward = step_energy_derivatives_of(kind, xc, xp, f.lam, f.mu, &mut back[..n], scratch)?;
    // Index a of (xp, xc) is index σ(a) of the swapped (xc, xp).
    let swap = |a: usize| if a < ne { a + ne } else { a - ne };
    for a in 0..n {
        grad[a] = 0.5 * (grad[a] + back[swap(a)]);
        for b in 0..n {
            hess[a * n + b] = 0.5 * (hess[a * n + b] + scratch[swap(a) * n + swap(b)]);
        }
    }
    Some(0.5 * (forward + backward))
}

/// Per-step energies Uⁱ, i = 1..n_frames−1 (`None` if a reference frame has an element
/// with det J ≤ 0 at a Gauss point, where the stiffness is undefined).
pub fn step_energies(mesh: &Mesh, f: Functional, coords: &[f64], n_frames: usize) -> Option<Vec<f64>> {
    let v = step_energies_or_inf(mesh, f, coords, n_frames);
    v.iter().all(|e| e.is_finite()).then_some(v)
}

/// Uₑⁱ of quad `q` at step i (frames `xp`, `xc`), `None` where undefined.
#[inline]
fn element_step_energy(mesh: &Mesh, f: Functional, xp: &[f64], xc: &[f64], q: usize) -> Option<f64> {
    let ne = mesh.kind.element_dofs();
    let (mut ep, mut ec) = ([0.0; MAX_EDOFS], [0.0; MAX_EDOFS]);
    mesh.gather(xp, q, &mut ep[..ne]);
    mesh.gather(xc, q, &mut ec[..ne]);
    element_energy(mesh.kind, f, &ep[..ne], &ec[..ne])
}

/// Per-step energies with ∞ for a step whose reference frame has an undefined stiffness.
pub fn step_energies_or_inf(mesh: &Mesh, f: Functional, coords: &[f64], n_frames: usize) -> Vec<f64> {
    let m = mesh.node_dofs() * mesh.n_nodes;
    (1..n_frames)
        .map(|i| {
            let (xp, xc) = (&coords[(i - 1) * m..i * m], &coords[i * m..(i + 1) * m]);
            (0..mesh.quads.len())
                .map(|q| element_step_energy(mesh, f, xp, xc, q))
                .sum::<Option<f64>>()
                .unwrap_or(f64::INFINITY)
        })
        .collect()
}

/// Element energy density per step: Uₑⁱ / size of e in Xⁱ⁻¹ (area, or mid-surface area
/// for shells), `n_quads` values per step.
pub fn element_energy_density(mesh: &Mesh, f: Functional, coords: &[f64], n_frames: usize) -> Vec<f64> {
    let m = mesh.node_dofs() * mesh.n_nodes;
    let ne = mesh.kind.element_dofs();
    let mut ep = [0.0; MAX_EDOFS];
    let mut out = Vec::with_capacity(n_frames.saturating_sub(1) * mesh.quads.len());
    for i in 1..n_frames {
        let (xp, xc) = (&coords[(i - 1) * m..i * m], &coords[i * m..(i + 1) * m]);
        for q in 0..mesh.quads.len() {
            mesh.gather(xp, q, &mut ep[..ne]);
            let a = area_of(mesh.kind, &ep[..ne]);
            out.push(match element_step_energy(mesh, f, xp, xc, q) {
                Some(e) if a > 0.0 => e / a,
                _ => f64::INFINITY,
            });
        }
    }
    out
}

/// Total energy U (`None` where undefined, see [`step_energies`]).
pub fn path_energy(mesh: &Mesh, f: Functional, coords: &[f64], n_frames: usize) -> Option<f64> {
    step_energies(mesh, f, coords, n_frames).map(|v| v.iter().sum())
}

/// Marker for a fixed coordinate in a free-index map.
pub const FIXED: u32 = u32::MAX;

/// Which coordinates of a path are unknowns: `free[(f·n + a)·nd + k]` is the unknown's
/// index or [`FIXED`]. Every non-key frame must have the same free set (keys are fully
/// fixed; pins and gauge nodes are fixed in every frame), which makes the Hessian's
/// column pattern the same in every frame.
#[derive(Clone, Debug)]
pub struct FreeMap {
    pub free: Vec<u32>,
    pub n_free: usize,
    /// Free coordinates per non-key frame (local index within a frame).
    pub per_frame: usize,
    /// Local free index of each coordinate within a frame, or [`FIXED`].
    pub local: Vec<u32>,
    /// For each frame, its slot among non-key frames, or `None` for a key frame.
    pub slot: Vec<Option<usize>>,
}

impl FreeMap {
    /// Free map for `n_frames` frames of `n_nodes` nodes with `nd` coordinates each, where
    /// `is_key[f]` frames are fixed and the coordinates `fixed` (indices within a frame,
    /// node a's k-th at nd·a + k) are fixed in every frame.
    pub fn new(n_nodes: usize, nd: usize, n_frames: usize, is_key: &[bool], fixed: &[usize]) -> FreeMap {
        let m = nd * n_nodes;
        let mut local = vec![0u32; m];
        for &c in fixed {
            local[c] = FIXED;
        }
        let mut per_frame = 0u32;
        for l in local.iter_mut() {
            if *l != FIXED {
                *l = per_frame;
                per_frame += 1;
            }
        }
        let per_frame = per_frame as usize;
        let mut free = vec![FIXED; m * n_frames];
        let mut slot = vec![None; n_frames];
        let mut s = 0;
        for f in 0..n_frames {
            if is_key[f] {
                continue;
            }
            slot[f] = Some(s);
            for c in 0..m {
                if local[c] != FIXED {
                    free[f * m + c] = (s * per_frame) as u32 + local[c];
                }
            }
            s += 1;
        }
        FreeMap { free, n_free: s * per_frame, per_frame, local, slot }
    }

    /// Gather the free coordinates of `coords`.
    pub fn gather(&self, coords: &[f64], out: &mut [f64]) {
        for (c, &i) in self.free.iter().enumerate() {
            if i != FIXED {
                out[i as usize] = coords[c];
            }
        }
    }

    /// Scatter unknowns into `coords` (fixed coordinates untouched).
    pub fn scatter(&self, x: &[f64], coords: &mut [f64]) {
        for (c, &i) in self.free.iter().enumerate() {
            if i != FIXED {
                coords[c] = x[i as usize];
            }
        }
    }
}

/// Energy and its gradient over all coordinates (`grad` has the length of `coords`).
pub fn energy_gradient(mesh: &Mesh, f: Functional, coords: &[f64], n_frames: usize, grad: &mut [f64]) -> Option<f64> {
    let nd = mesh.node_dofs();
    let ne = mesh.kind.element_dofs();
    let m = nd * mesh.n_nodes;
    grad.iter_mut().for_each(|g| *g = 0.0);
    let mut total = 0.0;
    let mut ge = [0.0; 2 * MAX_EDOFS];
    let (mut ep, mut ec) = ([0.0; MAX_EDOFS], [0.0; MAX_EDOFS]);
    for i in 1..n_frames {
        let (xp, xc) = (&coords[(i - 1) * m..i * m], &coords[i * m..(i + 1) * m]);
        for (q, quad) in mesh.quads.iter().enumerate() {
            mesh.gather(xp, q, &mut ep[..ne]);
            mesh.gather(xc, q, &mut ec[..ne]);
            total += element_gradient(mesh.kind, f, &ep[..ne], &ec[..ne], &mut ge[..2 * ne])?;
            for (a, &node) in quad.iter().enumerate() {
                for k in 0..nd {
                    grad[(i - 1) * m + nd * node + k] += ge[nd * a + k];
                    grad[i * m + nd * node + k] += ge[ne + nd * a + k];
                }
            }
        }
    }
    Some(total)
}

/// Lower-triangle CSC layout of the Hessian over the free coordinates, and the scatter
/// tables from element-step Hessians into it.
#[derive(Clone, Debug)]
pub struct HessianPattern {
    pub n: usize,
    pub col_ptr: Vec<u32>,
    pub row_idx: Vec<u32>,
    /// Element coordinates (`kind.element_dofs()`), the side of the per-quad tables.
    ne: usize,
    /// Whether each slot's next frame is free too (then its columns hold the coupling).
    has_next: Vec<bool>,
    /// The same-frame block of a quad into a slot whose next frame is free.
    same_full: ScatterTable,
    /// The same-frame block into a slot whose next frame is a key (no coupling part).
    same_last: ScatterTable,
    /// The coupling block (column in frame i−1, row in frame i).
    cross: ScatterTable,
}

/// Per quad, the free entries of one ne×ne block of its element-step Hessian: (index in
/// the 2ne×2ne element Hessian relative to the block's corner, offset of the value from
/// the first value of the slot's columns).
#[derive(Clone, Debug, Default)]
struct ScatterTable {
    entries: Vec<(u32, u32)>,
    start: Vec<u32>,
}

impl ScatterTable {
    fn quad(&self, q: usize) -> &[(u32, u32)] {
        &self.entries[self.start[q] as usize..self.start[q + 1] as usize]
    }

    /// Add quad `q`'s block of `he` (its corner at `corner`) into `values`, the slot's
    /// columns starting at `base`.
    #[inline]
    fn add(&self, q: usize, he: &[f64], corner: usize, base: usize, values: &mut [f64]) {
        let (he, values) = (&he[corner..], &mut values[base..]);
        for &(h, rel) in self.quad(q) {
            values[rel as usize] += he[h as usize];
        }
    }
}

/// Element steps (steps × quads) from which [`HessianPattern::assemble_on`] splits an
/// assembly over two threads: a spawned thread costs tens of microseconds, an element
/// step's Hessian about one (2D) to five (shell) microseconds. From 500 (the vase from
/// 16 steps on) the vase solved in 1.10–1.18 s against 1.21–1.37 s on one thread, the
/// heads in 0.81–0.92 s against 0.93–0.96 s; bar-arch (896 at 64 steps) was unchanged.
pub const THREADED_ELEMENT_STEPS: usize = 500;

/// Where [`HessianPattern::assemble_steps`] adds: `grad` and `values` start at free index
/// `grad_base` and value `value_base` of the whole.
struct StepOut<'a> {
    grad: &'a mut [f64],
    grad_base: usize,
    values: &'a mut [f64],
    value_base: usize,
}

impl HessianPattern {
    /// Build the pattern for `mesh` over `n_frames` frames with free map `fm`.
    pub fn new(mesh: &Mesh, n_frames: usize, fm: &FreeMap) -> HessianPattern {
        let pf = fm.per_frame;
        let nd = mesh.node_dofs();
        let ne = mesh.kind.element_dofs();
        // Local adjacency of free dofs within a frame (sharing a quad), sorted.
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); pf];
        for quad in &mesh.quads {
            for &a in quad {
                for k in 0..nd {
                    let r = fm.local[nd * a + k];
                    if r == FIXED {
                        continue;
                    }
                    for &b in quad {
                        for m in 0..nd {
                            let s = fm.local[nd * b + m];
                            if s != FIXED {
                                adj[r as usize].push(s);
                            }
                        }
                    }
                }
            }
        }
        for v in adj.iter_mut() {
            v.sort_unstable();
            v.dedup();
        }
        // Same-frame lower part of column r: rows s ≥ r; cross part: all neighbours.
        let lower: Vec<Vec<u32>> =
            adj.iter().enumerate().map(|(r, v)| v.iter().copied().filter(|&s| s as usize >= r).collect()).collect();
        let n_slots = fm.slot.iter().filter(|s| s.is_some()).count();
        // Does the slot's next frame exist as a free frame?
        let mut has_next = vec![false; n_slots];
        for f in 0..n_frames {
            if let (Some(s), Some(Some(_))) = (fm.slot[f], fm.slot.get(f + 1)) {
                has_next[s] = true;
            }
        }
        let mut col_ptr = Vec::with_capacity(fm.n_free + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0u32);
        for (s, &next) in has_next.iter().enumerate() {
            for r in 0..pf {
                for &x in &lower[r] {
                    row_idx.push((s * pf) as u32 + x);
                }
                if next {
                    for &x in &adj[r] {
                        row_idx.push(((s + 1) * pf) as u32 + x);
                    }
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        // Each column's first value relative to its slot's first, with and without the
        // coupling part.
        let (mut full_start, mut last_start) = (Vec::with_capacity(pf), Vec::with_capacity(pf));
        let (mut full, mut last) = (0u32, 0u32);
        for r in 0..pf {
            full_start.push(full);
            last_start.push(last);
            full += (lower[r].len() + adj[r].len()) as u32;
            last += lower[r].len() as u32;
        }
        let (mut same_full, mut same_last, mut cross) =
            (ScatterTable::default(), ScatterTable::default(), ScatterTable::default());
        for t in [&mut same_full, &mut same_last, &mut cross] {
            t.start.push(0);
        }
        for quad in &mesh.quads {
            for i in 0..ne {
                let r = fm.local[nd * quad[i / nd] + i % nd];
                if r == FIXED {
                    continue;
                }
                let r = r as usize;
                for j in 0..ne {
                    let s = fm.local[nd * quad[j / nd] + j % nd];
                    if s == FIXED {
                        continue;
                    }
                    let h = (i * 2 * ne + j) as u32;
                    // Same frame: entry (row s, col r) stored when s ≥ r.
                    if s as usize >= r {
                        let off = lower[r].binary_search(&s).unwrap() as u32;
                        same_full.entries.push((h, full_start[r] + off));
                        same_last.entries.push((h, last_start[r] + off));
                    }
                    // Cross: row s in frame i, column r in frame i−1.
                    let off = (lower[r].len() + adj[r].binary_search(&s).unwrap()) as u32;
                    cross.entries.push((h, full_start[r] + off));
                }
            }
            for t in [&mut same_full, &mut same_last, &mut cross] {
                t.start.push(t.entries.len() as u32);
            }
        }
        HessianPattern { n: fm.n_free, col_ptr, row_idx, ne, has_next, same_full, same_last, cross }
    }

    /// Energy, gradient over the free coordinates, and Hessian values (lower CSC, laid out
    /// as `row_idx`). `None` if the energy is undefined at `coords`.
    pub fn assemble(
        &self,
        mesh: &Mesh,
        f: Functional,
        coords: &[f64],
        fm: &FreeMap,
        grad: &mut [f64],
        values: &mut [f64],
    ) -> Option<f64> {
        self.assemble_on(mesh, f, coords, fm, grad, values, 1)
    }

    /// [`HessianPattern::assemble`], split over two threads unless `threads` is 1 (0: every
    /// core) and if there are at least [`THREADED_ELEMENT_STEPS`] element steps: the steps
    /// before and after the middle frame at once (their writes touch disjoint frames, so
    /// disjoint ranges of `grad` and `values`), then the two steps at it. The same values
    /// up to the order of the sums. The halves run one after the other in a build without
    /// the crate's `threads` feature (the wasm core), which never asks for them.
    #[allow(clippy::too_many_arguments)]
    pub fn assemble_on(
        &self,
        mesh: &Mesh,
        f: Functional,
        coords: &[f64],
        fm: &FreeMap,
        grad: &mut [f64],
        values: &mut [f64],
        threads: usize,
    ) -> Option<f64> {
        grad.iter_mut().for_each(|g| *g = 0.0);
        values.iter_mut().for_each(|v| *v = 0.0);
        let n_frames = coords.len() / (mesh.node_dofs() * mesh.n_nodes);
        if threads == 1 || n_frames < 4 || (n_frames - 1) * mesh.quads.len() < THREADED_ELEMENT_STEPS {
            let out = StepOut { grad, grad_base: 0, values, value_base: 0 };
            return self.assemble_steps(mesh, f, coords, fm, 1..n_frames, out);
        }
        let k = n_frames / 2;
        // Steps 1..k write frames 0..k−1, steps k+2.. frames k+1..; steps k and k+1 last.
        let ((ga, va), (gb, vb)) = (self.bases_from(fm, k), self.bases_from(fm, k + 1));
        let (grad_a, grad_rest) = grad.split_at_mut(ga);
        let (values_a, values_rest) = values.split_at_mut(va);
        let late = || {
            let out = StepOut {
                grad: &mut grad_rest[gb - ga..],
                grad_base: gb,
                values: &mut values_rest[vb - va..],
                value_base: vb,
            };
            self.assemble_steps(mesh, f, coords, fm, k + 2..n_frames, out)
        };
        let early = || {
            let out = StepOut { grad: grad_a, grad_base: 0, values: values_a, value_base: 0 };
            self.assemble_steps(mesh, f, coords, fm, 1..k, out)
        };
        let (e_a, e_b) = both(early, late);
        let middle =
            self.assemble_steps(mesh, f, coords, fm, k..k + 2, StepOut { grad, grad_base: 0, values, value_base: 0 })?;
        Some(e_a? + e_b? + middle)
    }

    /// Frames from `from` on: the first free index and the first value of their slots.
    fn bases_from(&self, fm: &FreeMap, from: usize) -> (usize, usize) {
        match fm.slot[from..].iter().flatten().next() {
            Some(&s) => (s * fm.per_frame, self.col_ptr[s * fm.per_frame] as usize),
            None => (fm.n_free, self.row_idx.len()),
        }
    }

    /// Add steps `steps` (step i from frame i−1 to i) into `out` (not zeroed); their energy.
    fn assemble_steps(
        &self,
        mesh: &Mesh,
        f: Functional,
        coords: &[f64],
        fm: &FreeMap,
        steps: std::ops::Range<usize>,
        out: StepOut<'_>,
    ) -> Option<f64> {
        let StepOut { grad, grad_base, values, value_base } = out;
        let nd = mesh.node_dofs();
        let ne = self.ne;
        let m = nd * mesh.n_nodes;
        let pf = fm.per_frame;
        let mut total = 0.0;
        let mut ge = [0.0; 2 * MAX_EDOFS];
        let mut he = vec![0.0; 4 * ne * ne];
        let mut scratch = vec![0.0; if f.step == StepEnergy::Paper { 0 } else { 4 * ne * ne }];
        let (mut ep, mut ec) = ([0.0; MAX_EDOFS], [0.0; MAX_EDOFS]);
        let base = |s: usize| self.col_ptr[s * pf] as usize - value_base;
        for i in steps {
            let (sp, sc) = (fm.slot[i - 1], fm.slot[i]);
            let (xp, xc) = (&coords[(i - 1) * m..i * m], &coords[i * m..(i + 1) * m]);
            if sp.is_none() && sc.is_none() {
                // Both frames fixed: only the energy matters.
                for q in 0..mesh.quads.len() {
                    total += element_step_energy(mesh, f, xp, xc, q)?;
                }
                continue;
            }
            for (q, quad) in mesh.quads.iter().enumerate() {
                mesh.gather(xp, q, &mut ep[..ne]);
                mesh.gather(xc, q, &mut ec[..ne]);
                total +=
                    element_derivatives(mesh.kind, f, &ep[..ne], &ec[..ne], &mut ge[..2 * ne], &mut he, &mut scratch)?;
                for (a, &node) in quad.iter().enumerate() {
                    for k in 0..nd {
                        let ip = fm.free[(i - 1) * m + nd * node + k];
                        if ip != FIXED {
                            grad[ip as usize - grad_base] += ge[nd * a + k];
                        }
                        let ic = fm.free[i * m + nd * node + k];
                        if ic != FIXED {
                            grad[ic as usize - grad_base] += ge[ne + nd * a + k];
                        }
                    }
                }
                // Same-frame blocks of frames i−1 and i, then the coupling (column in
                // frame i−1, row in frame i).
                let same = |s: usize| if self.has_next[s] { &self.same_full } else { &self.same_last };
                if let Some(s) = sp {
                    same(s).add(q, &he, 0, base(s), values);
                }
                if let Some(s) = sc {
                    same(s).add(q, &he, ne * 2 * ne + ne, base(s), values);
                }
                if let (Some(s), Some(_)) = (sp, sc) {
                    self.cross.add(q, &he, ne, base(s), values);
                }
            }
        }
        Some(total)
    }
}
