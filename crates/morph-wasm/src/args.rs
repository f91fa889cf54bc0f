//! Argument checks at the boundary: each takes the raw JS value and its parameter name,
//! checks its JS type and length against the problem limits before copying it into wasm
//! memory, and refuses what does not fit with a named [`MorphError`].

use js_sys::{Float64Array, Function, JsString, Uint32Array};
use morph_core::MorphError;
use wasm_bindgen::{JsCast, JsValue};

pub fn bad(name: &str, message: impl Into<String>) -> MorphError {
    MorphError::BadArgument { name: name.into(), message: message.into() }
}

/// `typeof v`, or the constructor's name for typed arrays and arrays.
fn kind(v: &JsValue) -> String {
    if v.is_null() {
        return "null".into();
    }
    if js_sys::Array::is_array(v) {
        return "an Array".into();
    }
    v.js_typeof().as_string().unwrap_or_default()
}

fn check_len(name: &str, len: usize, max: usize) -> Result<(), MorphError> {
    if len > max {
        return Err(MorphError::TooLarge(format!("`{name}` has {len} values, the limit is {max}")));
    }
    Ok(())
}

/// A `Uint32Array` of at most `max` values, copied.
pub fn u32s(v: &JsValue, name: &str, max: usize) -> Result<Vec<u32>, MorphError> {
    let a = v.dyn_ref::<Uint32Array>().ok_or_else(|| bad(name, format!("expected a Uint32Array, got {}", kind(v))))?;
    check_len(name, a.length() as usize, max)?;
    Ok(a.to_vec())
}

/// A `Float64Array` of at most `max` values, copied.
pub fn f64s(v: &JsValue, name: &str, max: usize) -> Result<Vec<f64>, MorphError> {
    let a =
        v.dyn_ref::<Float64Array>().ok_or_else(|| bad(name, format!("expected a Float64Array, got {}", kind(v))))?;
    check_len(name, a.length() as usize, max)?;
    Ok(a.to_vec())
}

/// A `Uint8Array` of at most `max` bytes, copied.
pub fn bytes(v: &JsValue, name: &str, max: usize) -> Result<Vec<u8>, MorphError> {
    let a = v
        .dyn_ref::<js_sys::Uint8Array>()
        .ok_or_else(|| bad(name, format!("expected a Uint8Array, got {}", kind(v))))?;
    if a.length() as usize > max {
        return Err(MorphError::TooLarge(format!("`{name}` has {} bytes, the limit is {max}", a.length())));
    }
    Ok(a.to_vec())
}

/// A string of at most `max` bytes (UTF-8); `undefined`/`null` is `""` when `optional`.
pub fn text(v: &JsValue, name: &str, max: usize, optional: bool) -> Result<String, MorphError> {
    if optional && (v.is_undefined() || v.is_null()) {
        return Ok(String::new());
    }
    let s = v.dyn_ref::<JsString>().ok_or_else(|| bad(name, format!("expected a string, got {}", kind(v))))?;
    // UTF-16 units: a UTF-8 byte count is at least this.
    if s.length() as usize > max {
        return Err(MorphError::TooLarge(format!("`{name}` has {} characters, the limit is {max}", s.length())));
    }
    let s = v.as_string().unwrap_or_default();
    if s.len() > max {
        return Err(MorphError::TooLarge(format!("`{name}` has {} bytes, the limit is {max}", s.len())));
    }
    Ok(s)
}

/// An optional callback: `undefined`/`null` or a function.
pub fn callback(v: Option<&JsValue>, name: &str) -> Result<Option<Function>, MorphError> {
    match v {
        None => Ok(None),
        Some(v) if v.is_undefined() || v.is_null() => Ok(None),
        Some(v) => match v.dyn_ref::<Function>() {
            Some(f) => Ok(Some(f.clone())),
            None => Err(bad(name, format!("expected a function, got {}", kind(v)))),
        },
    }
}

/// A whole number in `min..=max` (a JS number: NaN, ±∞, fractions and negatives are
/// refused, not wrapped as `>>> 0` would).
pub fn whole(v: f64, name: &str, min: usize, max: usize) -> Result<usize, MorphError> {
    if !(v.is_finite() && v.fract() == 0.0 && v >= min as f64 && v <= max as f64) {
        return Err(bad(name, format!("expected a whole number in {min}..={max}, got {v}")));
    }
    Ok(v as usize)
}

/// A 0-based index below `n` (`what` names the items for the message).
pub fn index(v: f64, name: &str, n: usize, what: &str) -> Result<usize, MorphError> {
    if !(v.is_finite() && v.fract() == 0.0 && v >= 0.0 && v < n as f64) {
        return Err(bad(name, format!("{what} {v} is out of range (0-based; there are {n})")));
    }
    Ok(v as usize)
}

/// Quads as four node indices each (a multiple of 4 values).
pub fn quads(q: &[u32], name: &str) -> Result<Vec<[usize; 4]>, MorphError> {
    if !q.len().is_multiple_of(4) {
        return Err(MorphError::LengthMismatch { what: name.into(), expected: q.len() / 4 * 4, found: q.len() });
    }
    Ok(q.chunks_exact(4).map(|c| [c[0] as usize, c[1] as usize, c[2] as usize, c[3] as usize]).collect())
}

/// The sum of `counts` as u64 (no wrap on wasm32), then as usize if at most `max`.
pub fn sum(counts: &[u32], name: &str, max: usize) -> Result<usize, MorphError> {
    let s: u64 = counts.iter().map(|&c| c as u64).sum();
    if s > max as u64 {
        return Err(MorphError::TooLarge(format!("the entries of `{name}` add up to {s}, the limit is {max}")));
    }
    Ok(s as usize)
}

/// Most values of a `quads` argument.
pub const MAX_QUAD_VALUES: usize = 4 * morph_core::problem::MAX_QUADS;
/// Most values of a `keys` argument (six per shell node).
pub const MAX_KEY_VALUES: usize = 6 * morph_core::problem::MAX_NODES * morph_core::problem::MAX_KEYS;
/// Most values of a warm start (six per shell node and frame).
pub const MAX_START_VALUES: usize = 6 * morph_core::problem::MAX_FRAMES_TIMES_NODES;
/// Most bytes of an options string.
pub const MAX_OPTIONS_BYTES: usize = 1 << 20;

/// `IndexOutOfRange` for the first quad corner (0-based) that is not below `n_nodes`.
pub fn check_corners(quads: &[[usize; 4]], n_nodes: usize) -> Result<(), MorphError> {
    for (q, quad) in quads.iter().enumerate() {
        if let Some(&node) = quad.iter().find(|&&a| a >= n_nodes) {
            return Err(MorphError::IndexOutOfRange { quad: q, node, n_nodes });
        }
    }
    Ok(())
}
