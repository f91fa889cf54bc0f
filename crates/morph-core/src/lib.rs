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
//! Modules follow the paper: [`material`] (E, ν → D), [`quad`] (the reference square:
//! Eq. 9's shape functions and the Gauss points), [`element`] (the plane quad's Kₑ and
//! its derivatives), [`energy`] (Eq. 8 with exact gradient and sparse Hessian), [`path`]
//! (frames, their interpolation in time, the gauge), [`baseline`] (linear blend, ARAP),
//! [`solve`] (Newton, L-BFGS, gradient descent, and the §3.3 ladder that drives them),
//! [`metrics`], [`problem`] (the JSON problem file), [`output`] (the JSON path file) and
//! [`detail`] (§2.2, §3.4: elevation maps over the mesh boundary and point-to-point
//! correspondence).
//!
//! 3D (§4.3–4.4): [`shell`] is the paper's 8-node surface element (Eq. 10–11), selected
//! by [`element::ElementKind`] on the mesh, with which every module above works
//! unchanged; [`surface`] reads fine triangle surfaces (OBJ, PLY, glTF) and keeps their
//! elevation maps over the shell patches.
//!
//! The crate has no JavaScript dependencies: the wasm-bindgen layer is the separate
//! `morph-wasm` crate, which also gives [`clock`] `performance.now()` on wasm32.
//!
//! Coordinates are stored flat: node `a` of a plane configuration is `x[2a], x[2a+1]`, of
//! a shell configuration `x[6a..6a+3]` (position) and `x[6a+3..6a+6]` (director); a path
//! holds all frames back to back.

pub mod baseline;
pub mod clock;
pub mod detail;
pub mod element;
pub mod energy;
pub mod error;
pub mod material;
pub mod mesh;
pub mod metrics;
pub mod output;
pub mod parallel;
pub mod path;
pub mod problem;
pub mod quad;
pub mod shell;
pub mod solve;
pub mod surface;

pub use error::MorphError;
pub use material::Material;
pub use mesh::Mesh;
pub use path::Path;
pub use problem::Problem;
