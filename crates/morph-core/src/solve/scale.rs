//! The size of a problem: the units a solve works in ([`Units`]) and the scale of its
//! morph for unit-free stop tests ([`MorphScale`]).

use crate::element::ElementKind;
use crate::path::Path;
use crate::problem::Problem;

/// The units a solve works in: lengths of `length` (a power of two near key 0's
/// bounding-box diagonal) and stiffness of `young` (a power of two near E). U scales as
/// E·length² in the plane and E·length³ for shells; `energy` and `gradient` are the
/// factors from internal to problem units (exact powers of two, or ∞/0 past the f64 range).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    pub length: f64,
    pub young: f64,
    pub energy: f64,
    pub gradient: f64,
}

impl Units {
    /// The units of `problem`.
    pub fn of(problem: &Problem) -> Units {
        let (nd, dim) = (problem.mesh.node_dofs(), problem.mesh.kind.dim());
        let key = &problem.keys[0];
        let mut diag2 = 0.0;
        for d in 0..dim {
            let vals = key.iter().skip(d).step_by(nd);
            let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
            diag2 += (hi - lo) * (hi - lo);
        }
        let pow2 = |v: f64| if v.is_finite() && v > 0.0 { 2f64.powi(v.log2().round() as i32) } else { 1.0 };
        // The diagonal squared may overflow or underflow; halve the exponent of its root.
        let length = if diag2.is_finite() && diag2 > 0.0 {
            pow2(diag2.sqrt())
        } else {
            pow2(key.iter().fold(0.0f64, |m, v| m.max(v.abs())))
        };
        let young = pow2(problem.material.young);
        let p = dim as i32;
        Units { length, young, energy: young * length.powi(p), gradient: young * length.powi(p - 1) }
    }

    /// True when the problem already is in these units.
    pub fn is_identity(&self) -> bool {
        self.length == 1.0 && self.young == 1.0
    }

    /// `problem` in these units: coordinates ÷ length, E ÷ young.
    pub fn problem(&self, problem: &Problem) -> Problem {
        let mut p = problem.clone();
        p.keys.iter_mut().flatten().for_each(|c| *c /= self.length);
        p.material.young /= self.young;
        p
    }

    /// A path from problem units to these.
    pub fn to_internal(&self, path: &mut Path) {
        path.coords.iter_mut().for_each(|c| *c /= self.length);
    }

    /// A path from these units back to the problem's.
    pub fn to_problem(&self, path: &mut Path) {
        path.coords.iter_mut().for_each(|c| *c *= self.length);
    }
}

/// How big `problem`'s morph is, for stop tests that must not depend on its units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorphScale {
    /// D: the root-mean-square nodal distance between consecutive keys (the largest over
    /// segments).
    pub displacement: f64,
    /// S = E·t·D²: the energy E·V·(D/L)² of a strain D/L over a body of volume V = t·L²
    /// (L² its area, t its thickness: 1 in the plane, the mean 2|d| of a shell's key-0
    /// directors).
    pub energy: f64,
}

impl MorphScale {
    /// The scale of `problem`.
    pub fn of(problem: &Problem) -> MorphScale {
        let mesh = &problem.mesh;
        let (nd, dim, n) = (mesh.node_dofs(), mesh.kind.dim(), mesh.n_nodes);
        let norm = |v: &[f64]| v.iter().map(|c| c * c).sum::<f64>().sqrt();
        let thickness = match mesh.kind {
            ElementKind::Plane => 1.0,
            ElementKind::Shell => {
                let k = &problem.keys[0];
                2.0 * (0..n).map(|a| norm(&k[nd * a + 3..nd * a + 6])).sum::<f64>() / n as f64
            }
        };
        let d2 = problem
            .keys
            .windows(2)
            .map(|w| {
                let moved = |a: usize| (0..dim).map(|d| (w[1][nd * a + d] - w[0][nd * a + d]).powi(2)).sum::<f64>();
                (0..n).map(moved).sum::<f64>() / n as f64
            })
            .fold(0.0f64, f64::max);
        MorphScale { displacement: d2.sqrt(), energy: problem.material.young * thickness * d2 }
    }

    /// U at or below which a path is a rigid motion up to round-off: 1e-24·S.
    pub fn zero_energy(&self) -> f64 {
        1e-24 * self.energy
    }

    /// ‖∇U‖ at or below which a path is stationary: moving every coordinate by D changes
    /// U by at most 1e-13·S to first order, ‖∇U‖ ≤ 1e-13·S/D.
    pub fn zero_gradient(&self) -> f64 {
        if self.displacement > 0.0 {
            1e-13 * self.energy / self.displacement
        } else {
            0.0
        }
    }
}
