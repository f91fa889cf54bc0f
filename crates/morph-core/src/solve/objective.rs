//! The path energy as a function of the free coordinates only.

use crate::energy::{energy_gradient, path_energy, FreeMap, Functional, HessianPattern};
use crate::mesh::Mesh;

/// U restricted to the unknowns: fixed coordinates (keys, pins, gauge nodes) are held in
/// `coords`, unknowns are scattered into it before each evaluation.
pub struct Objective<'a> {
    pub mesh: &'a Mesh,
    pub functional: Functional,
    pub n_frames: usize,
    pub fm: &'a FreeMap,
    pub coords: Vec<f64>,
    /// U at or below which the unknowns are optimal to within round-off, a stop test for
    /// every method: U ≥ 0 always, so U itself bounds the gap to the optimum. Set from
    /// the problem's energy scale (see [`crate::solve::MorphScale`]) for rigid motions,
    /// whose U = 0 optimum leaves Newton's decrement test nothing relative to test.
    pub zero_energy: f64,
    /// ‖∇U‖ at or below which the unknowns are stationary (no first-order decrease is
    /// left at the problem's scale), a stop test for every method: a uniform growth's
    /// linear blend is such a point, where the Hessian is indefinite and damped Newton
    /// steps vanish.
    pub zero_gradient: f64,
    /// Threads for the Hessian assembly ([`HessianPattern::assemble_on`]; 1 by default).
    pub threads: usize,
    full_grad: Vec<f64>,
}

impl<'a> Objective<'a> {
    /// `coords` is the full path; its fixed coordinates stay as given.
    pub fn new(mesh: &'a Mesh, functional: Functional, n_frames: usize, fm: &'a FreeMap, coords: Vec<f64>) -> Self {
        let n = coords.len();
        Objective {
            mesh,
            functional,
            n_frames,
            fm,
            coords,
            zero_energy: 0.0,
            zero_gradient: 0.0,
            threads: 1,
            full_grad: vec![0.0; n],
        }
    }

    /// The unknowns of the current `coords`.
    pub fn unknowns(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.fm.n_free];
        self.fm.gather(&self.coords, &mut x);
        x
    }

    /// U at unknowns `x` (`None` if undefined: a reference element inverted).
    pub fn energy(&mut self, x: &[f64]) -> Option<f64> {
        self.fm.scatter(x, &mut self.coords);
        path_energy(self.mesh, self.functional, &self.coords, self.n_frames).filter(|e| e.is_finite())
    }

    /// U and ∇U over the unknowns.
    pub fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Option<f64> {
        self.fm.scatter(x, &mut self.coords);
        let e = energy_gradient(self.mesh, self.functional, &self.coords, self.n_frames, &mut self.full_grad)?;
        self.fm.gather(&self.full_grad, g);
        Some(e).filter(|e| e.is_finite() && g.iter().all(|v| v.is_finite()))
    }

    /// U, ∇U and the Hessian values in `pattern`'s layout.
    pub fn hessian(&mut self, pattern: &HessianPattern, x: &[f64], g: &mut [f64], values: &mut [f64]) -> Option<f64> {
        self.fm.scatter(x, &mut self.coords);
        let e = pattern.assemble_on(self.mesh, self.functional, &self.coords, self.fm, g, values, self.threads)?;
        Some(e).filter(|e| e.is_finite() && g.iter().all(|v| v.is_finite()))
    }
}

/// A Hessian assembly kept for the next solver at the same point: U, ∇U and the values in
/// the pattern's layout at unknowns `x` (the re-timing's last, Newton's first).
pub struct Assembled {
    pub x: Vec<f64>,
    pub energy: f64,
    pub gradient: Vec<f64>,
    pub values: Vec<f64>,
}

/// Euclidean norm.
pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// Dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// y = (H + shift·I) x for the lower-triangle CSC matrix (`col_ptr`, `row_idx`, `values`)
/// whose every column holds its diagonal entry first (as the Hessian patterns and the
/// multigrid-in-time blocks do): the off-diagonal loop then needs no test per entry.
pub fn sym_matvec(col_ptr: &[u32], row_idx: &[u32], values: &[f64], shift: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi = shift * xi;
    }
    for c in 0..x.len() {
        let (a, b) = (col_ptr[c] as usize, col_ptr[c + 1] as usize);
        if a == b {
            continue;
        }
        debug_assert_eq!(row_idx[a] as usize, c, "column {c} does not start with its diagonal");
        let xc = x[c];
        let mut acc = values[a] * xc;
        for (&i, &v) in row_idx[a + 1..b].iter().zip(&values[a + 1..b]) {
            let i = i as usize;
            y[i] += v * xc;
            acc += v * x[i];
        }
        y[c] += acc;
    }
}

/// Backtracking Armijo line search along `p` from `x` (energy `e`, slope `slope` = gᵀp < 0).
/// Steps where U is undefined (an element inverted) are shortened too. Returns the
/// accepted step length and energy, writing the new point to `x_new`; on failure `obj`
/// is left at `x`.
pub fn backtrack(
    obj: &mut Objective,
    x: &[f64],
    e: f64,
    p: &[f64],
    slope: f64,
    alpha0: f64,
    x_new: &mut [f64],
) -> Option<(f64, f64)> {
    let mut alpha = alpha0;
    for _ in 0..60 {
        for i in 0..x.len() {
            x_new[i] = x[i] + alpha * p[i];
        }
        if let Some(en) = obj.energy(x_new) {
            if en <= e + 1e-4 * alpha * slope {
                return Some((alpha, en));
            }
        }
        alpha *= 0.5;
    }
    obj.fm.scatter(x, &mut obj.coords);
    None
}
