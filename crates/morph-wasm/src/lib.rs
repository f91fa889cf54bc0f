//! # morph-wasm
//!
//! The wasm-bindgen layer of [`morph_core`], the only crate that knows JavaScript. Bulk
//! data crosses as one typed array per buffer: quads as a `Uint32Array` (4 per quad), keys
//! as one `Float64Array` (key-major, then node, then x/y); results come back the same way.
//! Errors are thrown as JS `Error`s carrying `code` (see [`morph_core::MorphError::code`])
//! and, where known, `quad`, `node` and `key` ([`error`]).
//!
//! Every argument is checked before it is copied or used ([`args`]): JS types (a typed
//! array of the right kind, a string, a function, an integral number), lengths against the
//! problem limits before the copy into wasm memory, sums of counts without overflow,
//! indices ≥ 0 and in range. A bad argument throws `bad-argument` (with the parameter's
//! name), `too-large` or `length-mismatch`; nothing traps, so the instance keeps working
//! after any error.
//!
//! One module per domain: [`morph`] (validate, solve, baselines, the result), [`detail`]
//! (2D outlines and elevation maps), [`surface`] (3D surfaces); [`clock`] gives the core's
//! timings `performance.now()`. Built with `wasm-pack build crates/morph-wasm --target web
//! --out-name morph_core` into `web/pkg/`.

pub mod args;
pub mod clock;
pub mod detail;
pub mod error;
pub mod morph;
pub mod surface;

pub use detail::*;
pub use morph::*;
pub use surface::*;

use wasm_bindgen::prelude::*;

/// The crate version, to check the module loaded.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}
