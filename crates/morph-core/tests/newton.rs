//! Newton's damping (`solve::newton`) on a level whose start lies in a flat, slightly
//! non-convex valley: the heads demo with its keys reversed, whose 64-step optimum snaps
//! while its 32-step one does not. Slow (about 30 s natively), so not in the default run:
//! `cargo test --release --test newton -- --ignored`.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::solve::{solve, SolveOptions, StopReason};
use morph_core::Problem;

#[test]
#[ignore = "about 30 s; run with --ignored"]
fn the_reversed_heads_converge() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../web/demos/3d/heads.json");
    let mut p = Problem::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    p.keys.reverse();
    let s = solve(&p, &SolveOptions::default(), &mut |_| true).unwrap();
    let last = s.report.levels.last().unwrap();
    // With μ's floor at MU_MIN throughout, the 64-step level stopped at the 200-iteration
    // limit (StopReason::MaxIterations); CRAWL_MU_MIN lets it converge in 106.
    assert_eq!(last.stop, StopReason::Converged, "{last:?}");
    assert!(last.iterations < 150, "{last:?}");
    assert!(s.report.converged);
}
