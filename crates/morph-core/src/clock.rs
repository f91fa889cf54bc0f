//! A millisecond clock for the reports' timings: `std::time::Instant` natively; on wasm32,
//! where std has no clock and this crate no JavaScript, the clock the embedding installs
//! with [`set_clock`] (morph-wasm installs `performance.now()`), else a clock stopped at 0.

use std::sync::OnceLock;

static CLOCK: OnceLock<fn() -> f64> = OnceLock::new();

/// Use `now` (milliseconds from any fixed origin) for every later [`now_ms`]; the first
/// clock installed stays.
pub fn set_clock(now: fn() -> f64) {
    let _ = CLOCK.set(now);
}

/// Milliseconds from an arbitrary origin.
pub fn now_ms() -> f64 {
    if let Some(now) = CLOCK.get() {
        return now();
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::time::Instant;
        static START: OnceLock<Instant> = OnceLock::new();
        START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
    }
    #[cfg(target_arch = "wasm32")]
    {
        0.0
    }
}
