//! Two pieces of work at once: the only parallelism the core has (the Hessian assembly's
//! halves, the split factorisation's halves), on two threads in a build with the
//! `threads` feature and one after the other without it (the wasm core).

/// (a(), b()): b on a thread of its own in a build with the `threads` feature.
#[cfg(feature = "threads")]
pub fn both<A: Send, B: Send>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    std::thread::scope(|scope| {
        let b = scope.spawn(b);
        let a = a();
        (a, b.join().expect("a worker thread panicked"))
    })
}

/// (a(), b()), one after the other: a build without threads (the wasm core).
#[cfg(not(feature = "threads"))]
pub fn both<A, B>(a: impl FnOnce() -> A, b: impl FnOnce() -> B) -> (A, B) {
    (a(), b())
}
