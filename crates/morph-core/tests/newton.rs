//! Newton (`solve::newton`) on levels whose start lies in a flat, slightly non-convex
//! valley, the 3D demos with their keys reversed: its damping on the heads, whose 64-step
//! optimum snaps while its 32-step one does not (slow, about 30 s natively, so not in the
//! default run: `cargo test --release --test newton -- --ignored`), and its stop test on
//! the vase's 64-step level, where Newton converges linearly (as slow, as ignored); and
//! the extrapolation of damped steps on the vase's 2-step level, where H is indefinite.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::solve::{solve, SolveOptions, StopReason};
use morph_core::Problem;

/// The 3D demo `name`.
fn demo(name: &str) -> Problem {
    let path = format!("{}/../../web/demos/3d/{name}.json", env!("CARGO_MANIFEST_DIR"));
    Problem::from_json(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The 3D demo `name` with its keys in reverse order.
fn reversed(name: &str) -> Problem {
    let mut p = demo(name);
    p.keys.reverse();
    p
}

/// The vase at 2 steps starts on a saddle's slope: H + μI is positive definite only for μ
/// above about 1e-3 of the mean diagonal, and each damped step at μ = 1e-2 lowered U by
/// 1e-4 relative. Without extending such steps (`EXTRA_AGREE`) the level took 51
/// iterations; with them 27, to the same minimum.
#[test]
fn a_damped_crawl_is_extrapolated() {
    let s = solve(&demo("vase"), &SolveOptions { steps: Some(2), ..Default::default() }, &mut |_| true).unwrap();
    let level = &s.report.levels[0];
    assert_eq!((level.steps, level.stop), (2, StopReason::Converged), "{level:?}");
    assert!(level.iterations <= 35, "{level:?}");
    // The minimum both found (U to 13 digits).
    assert!((level.energy - 1.240419530185).abs() < 1e-11, "{level:?}");
}

#[test]
#[ignore = "about 30 s; run with --ignored"]
fn the_reversed_heads_converge() {
    let s = solve(&reversed("heads"), &SolveOptions::default(), &mut |_| true).unwrap();
    let last = s.report.levels.last().unwrap();
    // With μ's floor at MU_MIN throughout, the 64-step level stopped at the 200-iteration
    // limit (StopReason::MaxIterations); CRAWL_MU_MIN lets it converge in 106.
    assert_eq!(last.stop, StopReason::Converged, "{last:?}");
    assert!(last.iterations < 150, "{last:?}");
    assert!(s.report.converged);
}

/// The stop after a full step trusts quadratic convergence; on the reversed vase's 64-step
/// level Newton crawls (each decrement a third of the last), and without the superlinear
/// check (`SUPERLINEAR`) the level stopped there "converged" at |∇U| = 3.6e-5 (6e-10
/// forward), its energy 3e-8 relative above the minimum the check goes on to.
#[test]
#[ignore = "about 40 s; run with --ignored"]
fn a_linear_crawl_does_not_stop_early() {
    let s = solve(&reversed("vase"), &SolveOptions::default(), &mut |_| true).unwrap();
    let last = s.report.levels.last().unwrap();
    assert_eq!((last.steps, last.stop), (64, StopReason::Converged), "{last:?}");
    assert!(last.gradient_norm < 1e-7, "{last:?}");
}
