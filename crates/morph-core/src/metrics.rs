//! Per-frame metrics of a path, so a viewer can show where it distorts.

use crate::element::{area_of, min_gauss_det_of};
use crate::energy::{element_energy_density, step_energies_or_inf};
use crate::mesh::Mesh;
use crate::path::Path;
use crate::Material;
use serde::Serialize;

/// Metrics of every frame of a path (`n_quads` values per frame, frame-major).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    pub n_quads: usize,
    /// Uⁱ for each step i = 1..n_frames−1.
    pub step_energy: Vec<f64>,
    /// Area (a shell's mid-surface area) of each element in each frame relative to key 0,
    /// minus 1 (0 = unchanged).
    pub area_change: Vec<f64>,
    /// 1 where an element has det J ≤ 0 at a Gauss point in that frame (inverted or
    /// collapsed), else 0.
    pub inverted: Vec<u8>,
    /// Uₑⁱ / area of e in Xⁱ⁻¹ for each step and element (∞ where undefined).
    pub energy_density: Vec<f64>,
    /// Largest |area_change| over all frames and elements.
    pub worst_area_change: f64,
    /// Number of (frame, element) pairs that are inverted.
    pub inverted_count: usize,
}

/// Compute [`Metrics`] for `path` on `mesh`.
pub fn compute(mesh: &Mesh, material: &Material, path: &Path) -> Metrics {
    let (lam, mu) = material.lame(mesh.kind);
    let nq = mesh.quads.len();
    let mut e = vec![0.0; mesh.kind.element_dofs()];
    let size = |x: &[f64], q: usize, e: &mut [f64]| {
        mesh.gather(x, q, e);
        area_of(mesh.kind, e)
    };
    let source: Vec<f64> = (0..nq).map(|q| size(path.frame(0), q, &mut e)).collect();
    let mut area_change = Vec::with_capacity(nq * path.n_frames);
    let mut inverted = Vec::with_capacity(nq * path.n_frames);
    for f in 0..path.n_frames {
        let x = path.frame(f);
        for (q, &a0) in source.iter().enumerate() {
            area_change.push(size(x, q, &mut e) / a0 - 1.0);
            let det = min_gauss_det_of(mesh.kind, &e);
            inverted.push(u8::from(det.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)));
        }
    }
    let energy_density = element_energy_density(mesh, lam, mu, &path.coords, path.n_frames);
    let step_energy = step_energies_or_inf(mesh, lam, mu, &path.coords, path.n_frames);
    let worst_area_change = area_change.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let inverted_count = inverted.iter().map(|&v| v as usize).sum();
    Metrics { n_quads: nq, step_energy, area_change, inverted, energy_density, worst_area_change, inverted_count }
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
        })
    }
}
