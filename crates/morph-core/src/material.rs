//! Isotropic linear-elastic material in plane stress (§3.2).

use crate::error::MorphError;

/// Young's modulus E > 0 and Poisson's ratio ν ∈ (−1, ½).
///
/// The paper states ν ∈ [½, 1]; that is not an isotropic material (the plane-stress D is
/// positive definite only for −1 < ν < 1, and the 3D one for −1 < ν < ½). We accept the
/// physical domain (−1, ½) so that the same material serves the 3D shell later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub young: f64,
    pub poisson: f64,
}

/// Largest accepted Young's modulus: with |coordinates| ≤ 1e30 the energy (∝ E·L²), its
/// gradient and Hessian stay finite.
pub const MAX_YOUNG: f64 = 1e100;
/// Smallest accepted Young's modulus: below, energies underflow into the subnormals and
/// every path would look converged.
pub const MIN_YOUNG: f64 = 1e-300;

impl Default for Material {
    fn default() -> Self {
        Material { young: 1.0, poisson: 0.3 }
    }
}

impl Material {
    /// A validated material: E in [[`MIN_YOUNG`], [`MAX_YOUNG`]], ν in (−1, ½).
    pub fn new(young: f64, poisson: f64) -> Result<Self, MorphError> {
        if !young.is_finite() || young <= 0.0 {
            return Err(MorphError::BadMaterial(format!("Young's modulus must be > 0, got {young}")));
        }
        if !(MIN_YOUNG..=MAX_YOUNG).contains(&young) {
            return Err(MorphError::BadMaterial(format!(
                "Young's modulus {young:e} is outside [{MIN_YOUNG:e}, {MAX_YOUNG:e}]: the path energy and its \
                 derivatives would overflow or underflow (the optimal path does not depend on E; use E = 1)"
            )));
        }
        if !poisson.is_finite() || poisson <= -1.0 || poisson >= 0.5 {
            return Err(MorphError::BadMaterial(format!("Poisson's ratio must lie in (-1, 0.5), got {poisson}")));
        }
        Ok(Material { young, poisson })
    }

    /// The Lamé pair the element `kind` uses: plane stress for the 2D quad, 3D for the shell.
    pub fn lame(&self, kind: crate::element::ElementKind) -> (f64, f64) {
        match kind {
            crate::element::ElementKind::Plane => self.plane_stress_lame(),
            crate::element::ElementKind::Shell => self.lame_3d(),
        }
    }

    /// 3D Lamé pair (λ, μ) with ε:C:ε = λ(tr ε)² + 2μ ε:ε: λ = Eν/((1+ν)(1−2ν)),
    /// μ = E/(2(1+ν)).
    pub fn lame_3d(&self) -> (f64, f64) {
        let (e, nu) = (self.young, self.poisson);
        (e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu)))
    }

    /// Plane-stress Lamé pair (λ*, μ) with εᵀDε = λ*(tr ε)² + 2μ ε:ε:
    /// λ* = Eν/(1−ν²), μ = E/(2(1+ν)).
    pub fn plane_stress_lame(&self) -> (f64, f64) {
        let (e, nu) = (self.young, self.poisson);
        (e * nu / (1.0 - nu * nu), e / (2.0 * (1.0 + nu)))
    }

    /// Plane-stress constitutive matrix D acting on engineering strain [εxx, εyy, γxy]:
    /// D = E/(1−ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1−ν)/2]].
    pub fn plane_stress_d(&self) -> [[f64; 3]; 3] {
        let (e, nu) = (self.young, self.poisson);
        let c = e / (1.0 - nu * nu);
        [[c, c * nu, 0.0], [c * nu, c, 0.0], [0.0, 0.0, c * (1.0 - nu) / 2.0]]
    }
}
