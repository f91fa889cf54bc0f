//! [`MorphError`]s as JS `Error`s carrying `code` (see [`MorphError::code`]) and, where
//! known, `quad`, `node` and `key`.

use morph_core::MorphError;
use wasm_bindgen::JsValue;

/// A JS `Error` with the error's message, `code` and locations.
pub fn js_error(e: &MorphError) -> JsValue {
    let err = js_sys::Error::new(&e.to_string());
    let set = |k: &str, v: JsValue| {
        let _ = js_sys::Reflect::set(&err, &JsValue::from_str(k), &v);
    };
    set("code", JsValue::from_str(e.code()));
    if let Some(q) = e.quad() {
        set("quad", JsValue::from(q as u32));
    }
    if let Some(n) = e.node() {
        set("node", JsValue::from(n as u32));
    }
    if let Some(k) = e.key() {
        set("key", JsValue::from(k as u32));
    }
    err.into()
}
