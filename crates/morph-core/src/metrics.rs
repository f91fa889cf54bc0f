//! Per-frame metrics of a path, so a viewer can show where it distorts.

use crate::element::{area_of, min_gauss_det_of};
use crate::energy::{element_energy_density, step_energies_or_inf, Functional, StepEnergy};
use crate::mesh::Mesh;
use crate::path::Path;
use crate::Problem;
use serde::Serialize;

/// Largest ÷ median step of a segment above which a `paper` path is said to snap.
pub const SNAP_RATIO: f64 = 3.0;
/// Path length ÷ key-to-key distance of a segment above which a `paper` path is said to
/// zig-zag (a rigid half turn gives π/2).
pub const ZIGZAG_RATIO: f64 = 3.0;
/// Smallest element area ÷ its key-0 area below which a frame is flagged as near-collapse.
pub const COLLAPSE_RATIO: f64 = 0.1;

/// Metrics of every frame of a path (`n_quads` values per frame, frame-major).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    pub n_quads: usize,
    /// Uⁱ for each step i = 1..n_frames−1.
    pub step_energy: Vec<f64>,
    /// Area (a shell's mid-surface area) of each element in each frame relative to the
    /// blend of its areas in the segment's two keys, (1 − t)·aₖ + t·aₖ₊₁, minus 1: 0 at
    /// every key and for a body that only moves, so a target key that is larger or smaller
    /// does not dominate it.
    pub area_change: Vec<f64>,
    /// 1 where an element has det J ≤ 0 at a Gauss point in that frame (inverted or
    /// collapsed), else 0.
    pub inverted: Vec<u8>,
    /// Uₑⁱ / area of e in Xⁱ⁻¹ for each step and element (∞ where undefined).
    pub energy_density: Vec<f64>,
    /// Largest |area_change| over all frames and elements (against the keys' blend).
    pub worst_area_change: f64,
    /// Number of (frame, element) pairs that are inverted.
    pub inverted_count: usize,
    /// Per frame: the smallest element area ÷ that element's area in key 0.
    pub min_area_ratio: Vec<f64>,
    /// The smallest of `min_area_ratio`, and the (frame, element) where it occurs.
    pub smallest_area_ratio: (f64, usize, usize),
    /// Per step: the largest nodal displacement (positions only).
    pub step_size: Vec<f64>,
    /// Per key segment: [`smoothness`].
    pub smoothness: Vec<f64>,
    /// Per key segment: [`detour`].
    pub detour: Vec<f64>,
}

/// Element sizes (area; a shell's mid-surface area) of every frame, `n_quads` per frame.
pub fn element_areas(mesh: &Mesh, path: &Path) -> Vec<f64> {
    let mut e = vec![0.0; mesh.kind.element_dofs()];
    let mut out = Vec::with_capacity(path.n_frames * mesh.quads.len());
    for f in 0..path.n_frames {
        for q in 0..mesh.quads.len() {
            mesh.gather(path.frame(f), q, &mut e);
            out.push(area_of(mesh.kind, &e));
        }
    }
    out
}

/// Per frame and element of a path through `n_keys` keys (`areas` from
/// [`element_areas`]): the blend (1 − t)·aₖ + t·aₖ₊₁ of the element's areas in its
/// segment's two keys, the area it would have if it changed evenly.
pub fn blended_key_areas(areas: &[f64], n_quads: usize, n_keys: usize) -> Vec<f64> {
    let n_frames = areas.len() / n_quads.max(1);
    let steps = (n_frames - 1) / (n_keys - 1).max(1);
    let key = |k: usize, q: usize| areas[k * steps * n_quads + q];
    let mut out = Vec::with_capacity(areas.len());
    for f in 0..n_frames {
        let k = (f / steps.max(1)).min(n_keys.saturating_sub(2));
        let t = (f - k * steps) as f64 / steps.max(1) as f64;
        for q in 0..n_quads {
            out.push(if k + 1 < n_keys { (1.0 - t) * key(k, q) + t * key(k + 1, q) } else { key(k, q) });
        }
    }
    out
}

/// The smallest element area ÷ that element's key-0 area over all frames (`areas` from
/// [`element_areas`], `nq` per frame), and the (frame, element) where it occurs (a
/// collapsed element's area is ≤ 0).
pub fn smallest_area_ratio(areas: &[f64], nq: usize) -> (f64, usize, usize) {
    let mut least = (f64::INFINITY, 0, 0);
    for (i, &a) in areas.iter().enumerate() {
        let r = a / areas[i % nq];
        if r < least.0 {
            least = (r, i / nq, i % nq);
        }
    }
    least
}

/// The report's note when an element of a path through `n_keys` keys (`areas` from
/// [`element_areas`], `nq` per frame) falls below [`COLLAPSE_RATIO`] of the area it would
/// have if it changed evenly between its keys (not of key A's: a key that is itself small
/// is not a collapse); frames and quads are numbered from 0, as the app's scrubber shows
/// frames.
pub fn collapse_note(areas: &[f64], nq: usize, n_keys: usize) -> Option<String> {
    let n_frames = areas.len() / nq.max(1);
    let blend = blended_key_areas(areas, nq, n_keys);
    let (i, ratio) = areas.iter().zip(&blend).map(|(a, b)| a / b).enumerate().min_by(|x, y| x.1.total_cmp(&y.1))?;
    (ratio < COLLAPSE_RATIO).then(|| {
        format!(
            "near collapse: in frame {} (of 0–{}) quad {} (0-based) keeps only {:.1} % of the area it has between \
             its keys",
            i / nq,
            n_frames - 1,
            i % nq,
            100.0 * ratio.max(0.0)
        )
    })
}

/// Per step i = 1..n_frames−1: the largest nodal displacement |Xₐⁱ − Xₐⁱ⁻¹| (positions only).
pub fn step_sizes(mesh: &Mesh, path: &Path) -> Vec<f64> {
    let (nd, dim) = (mesh.node_dofs(), mesh.kind.dim());
    (1..path.n_frames)
        .map(|i| {
            let (a, b) = (path.frame(i - 1), path.frame(i));
            (0..mesh.n_nodes)
                .map(|n| (0..dim).map(|d| (b[nd * n + d] - a[nd * n + d]).powi(2)).sum::<f64>().sqrt())
                .fold(0.0f64, f64::max)
        })
        .collect()
}

/// Per key segment of a path through `n_keys` keys: the largest of its steps' sizes
/// ([`step_sizes`]) ÷ their median. 1 when the motion is spread evenly over the steps;
/// a paper-energy twist that ends with a snap gives 10–40. A segment at rest gives 1.
pub fn smoothness(mesh: &Mesh, path: &Path, n_keys: usize) -> Vec<f64> {
    let sizes = step_sizes(mesh, path);
    let steps = sizes.len() / (n_keys - 1).max(1);
    sizes
        .chunks(steps.max(1))
        .map(|seg| {
            let mut v = seg.to_vec();
            v.sort_by(f64::total_cmp);
            let median = if v.len() % 2 == 1 { v[v.len() / 2] } else { 0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2]) };
            let largest = v[v.len() - 1];
            if largest <= 0.0 {
                1.0
            } else {
                largest / median
            }
        })
        .collect()
}

/// Per key segment of a path through `n_keys` keys: the nodes' path length Σₐ Σᵢ |Xₐⁱ − Xₐⁱ⁻¹|
/// ÷ their key-to-key distance Σₐ |Xₐᵉⁿᵈ − Xₐˢᵗᵃʳᵗ| (positions only). 1 for straight
/// motion, π/2 for a rigid half turn; a paper-energy growth that zig-zags gives 10 or
/// more. A segment that does not move gives 1.
pub fn detour(mesh: &Mesh, path: &Path, n_keys: usize) -> Vec<f64> {
    let (nd, dim) = (mesh.node_dofs(), mesh.kind.dim());
    let steps = (path.n_frames - 1) / (n_keys - 1).max(1);
    let dist =
        |a: &[f64], b: &[f64], n: usize| (0..dim).map(|d| (b[nd * n + d] - a[nd * n + d]).powi(2)).sum::<f64>().sqrt();
    (0..n_keys - 1)
        .map(|k| {
            let (f0, f1) = (k * steps, (k + 1) * steps);
            let mut length = 0.0;
            for i in f0 + 1..=f1 {
                length += (0..mesh.n_nodes).map(|n| dist(path.frame(i - 1), path.frame(i), n)).sum::<f64>();
            }
            let chord: f64 = (0..mesh.n_nodes).map(|n| dist(path.frame(f0), path.frame(f1), n)).sum();
            if length <= chord || length == 0.0 {
                1.0
            } else if chord == 0.0 {
                f64::MAX
            } else {
                length / chord
            }
        })
        .collect()
}

/// The report's notes on a `paper` path: segments whose [`smoothness`] exceeds
/// [`SNAP_RATIO`] (a snap) or whose [`detour`] exceeds [`ZIGZAG_RATIO`] (a zig-zag),
/// naming the remedy; segments are numbered from 1, keys from 1.
pub fn paper_notes(smoothness: &[f64], detour: &[f64]) -> Vec<String> {
    let list = |v: &[f64], limit: f64| -> String {
        v.iter()
            .enumerate()
            .filter(|(_, &r)| r > limit)
            .map(|(k, r)| format!("segment {} (keys {}→{}): {r:.1}×", k + 1, k + 1, k + 2))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut notes = Vec::new();
    let snaps = list(smoothness, SNAP_RATIO);
    if !snaps.is_empty() {
        notes.push(format!(
            "the path snaps: its largest step is far above the median step in {snaps} (even motion is 1×). \
             The paper's energy leaves a rotation-plus-growth step free, so twists end with a jump; \
             the symmetric step energy (energy: symmetric) removes it"
        ));
    }
    let zigzags = list(detour, ZIGZAG_RATIO);
    if !zigzags.is_empty() {
        notes.push(format!(
            "the path zig-zags: its nodes travel far more than the distance between the keys in {zigzags} \
             (straight motion is 1×). The paper's energy leaves a rotation-plus-growth step free, so a \
             growth can be made of free back-and-forth turns; the symmetric step energy (energy: symmetric) \
             removes it"
        ));
    }
    notes
}

/// Compute [`Metrics`] for `path`, a path of `problem` (at any step count), with the
/// step energy `step` (the one it was solved with).
pub fn compute(problem: &Problem, step: StepEnergy, path: &Path) -> Metrics {
    let mesh = &problem.mesh;
    let f = Functional::new(&problem.material, mesh.kind, step);
    let nq = mesh.quads.len();
    let mut e = vec![0.0; mesh.kind.element_dofs()];
    let areas = element_areas(mesh, path);
    let blend = blended_key_areas(&areas, nq, problem.keys.len());
    let area_change: Vec<f64> = areas.iter().zip(&blend).map(|(a, b)| a / b - 1.0).collect();
    let mut inverted = Vec::with_capacity(nq * path.n_frames);
    let mut min_area_ratio = Vec::with_capacity(path.n_frames);
    for fr in 0..path.n_frames {
        let row = &areas[fr * nq..(fr + 1) * nq];
        min_area_ratio.push(row.iter().zip(&areas[..nq]).map(|(a, a0)| a / a0).fold(f64::INFINITY, f64::min));
        for q in 0..nq {
            mesh.gather(path.frame(fr), q, &mut e);
            let det = min_gauss_det_of(mesh.kind, &e);
            inverted.push(u8::from(det.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)));
        }
    }
    let smallest_area_ratio = smallest_area_ratio(&areas, nq);
    let energy_density = element_energy_density(mesh, f, &path.coords, path.n_frames);
    let step_energy = step_energies_or_inf(mesh, f, &path.coords, path.n_frames);
    let worst_area_change = area_change.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let inverted_count = inverted.iter().map(|&v| v as usize).sum();
    Metrics {
        n_quads: nq,
        step_energy,
        area_change,
        inverted,
        energy_density,
        worst_area_change,
        inverted_count,
        min_area_ratio,
        smallest_area_ratio,
        step_size: step_sizes(mesh, path),
        smoothness: smoothness(mesh, path, problem.keys.len()),
        detour: detour(mesh, path, problem.keys.len()),
    }
}

impl Metrics {
    /// The path file's `metrics` object: per-frame arrays of per-quad values, inverted
    /// elements as index lists.
    pub fn to_json(&self) -> serde_json::Value {
        let nq = self.n_quads.max(1);
        let rows = |v: &[f64]| v.chunks(nq).map(|c| c.to_vec()).collect::<Vec<_>>();
        let inverted: Vec<Vec<usize>> = self
            .inverted
            .chunks(nq)
            .map(|c| c.iter().enumerate().filter(|(_, &v)| v != 0).map(|(i, _)| i).collect())
            .collect();
        serde_json::json!({
            "step_energy": self.step_energy,
            "area_change": rows(&self.area_change),
            "inverted": inverted,
            "energy_density": rows(&self.energy_density),
            "worst_area_change": self.worst_area_change,
            "inverted_count": self.inverted_count,
            "min_area_ratio": self.min_area_ratio,
            "smallest_area_ratio": {
                "ratio": self.smallest_area_ratio.0,
                "frame": self.smallest_area_ratio.1,
                "quad": self.smallest_area_ratio.2,
            },
            "step_size": self.step_size,
            "smoothness": self.smoothness,
            "detour": self.detour,
        })
    }
}
