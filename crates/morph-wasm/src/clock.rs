//! `performance.now()` (through web-sys) as the core's millisecond clock: sub-millisecond
//! level and solve times in the reports, where `Date.now()` has 1 ms steps. Works in a
//! window, a worker and Node, which all have a global `performance`.

use wasm_bindgen::{JsCast, JsValue};

thread_local! {
    /// The global `performance` object, if there is one.
    static PERFORMANCE: Option<web_sys::Performance> = js_sys::Reflect::get(&js_sys::global(), &JsValue::from_str("performance"))
        .ok()
        .filter(JsValue::is_object)
        .map(JsCast::unchecked_into);
}

/// Milliseconds from `performance.now()`'s origin (`Date.now()` where there is no
/// `performance`).
pub fn now_ms() -> f64 {
    PERFORMANCE.with(|p| p.as_ref().map_or_else(js_sys::Date::now, web_sys::Performance::now))
}

/// Make [`now_ms`] the core's clock ([`morph_core::clock::set_clock`]); every entry point
/// that times a solve calls this first.
pub fn install() {
    morph_core::clock::set_clock(now_ms);
}
