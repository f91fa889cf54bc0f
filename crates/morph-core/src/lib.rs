//! # morph-core
//!
//! Least-strain-energy shape morphing after Hu, Li and Zhang, *Actual Morphing: A
//! Physics-Based Approach to Blending*. A quad mesh shared by two or more key shapes is
//! moved through intermediate frames Xⁱ so that the accumulated strain energy
//!
//! U = Σᵢ Σₑ uₑⁱᵀ Kₑ(Xⁱ⁻¹) uₑⁱ,  uⁱ = Xⁱ − Xⁱ⁻¹   (the paper's Eq. 8, no ½)
//!
//! is least; Kₑ is the bilinear quad's plane-stress stiffness on the *previous*
//! configuration (updated reference), so rigid rotations are nearly free.
//!
//! Modules follow the paper: [`material`] (E, ν → D), [`element`] (Eq. 9, Gauss
//! quadrature, Kₑ and its derivatives), [`energy`] (Eq. 8 with exact gradient and sparse
//! Hessian), [`solve`] (Newton, L-BFGS, gradient descent), [`path`] (the §3.3 ladder, keys,
//! pins, gauge), [`baseline`] (linear blend, ARAP), [`metrics`], [`problem`] (the JSON
//! problem file), [`output`] (the JSON path file) and [`detail`] (§2.2, §3.4: elevation
//! maps over the mesh boundary and point-to-point correspondence).
//!
//! Coordinates are stored flat: node `a` of a configuration is `x[2a], x[2a+1]`; a path
//! holds all frames back to back.

pub mod baseline;
pub mod detail;
pub mod element;
pub mod energy;
pub mod error;
pub mod material;
pub mod mesh;
pub mod metrics;
pub mod output;
pub mod path;
pub mod problem;
pub mod shell;
pub mod solve;
pub mod surface;
pub mod wasm;
pub mod wasm_surface;

pub use error::MorphError;
pub use material::Material;
pub use mesh::Mesh;
pub use path::Path;
pub use problem::Problem;
