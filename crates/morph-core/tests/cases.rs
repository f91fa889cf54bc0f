//! The optimum of every reference case matches the independent solver's energies.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::solve::newton::NewtonSettings;
use morph_core::solve::{solve, SolveOptions};
use morph_core::Problem;

mod common;
use common::cases_dir;
use serde_json::Value;

fn load(name: &str) -> Problem {
    common::load_case(name)
}

fn reference(name: &str) -> Vec<(usize, f64)> {
    let text = std::fs::read_to_string(cases_dir().join("reference.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let mut out: Vec<(usize, f64)> = v["cases"][name]["energy_by_steps"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, e)| (k.parse().unwrap(), e.as_f64().unwrap()))
        .collect();
    out.sort_by_key(|p| p.0);
    out
}

fn check(name: &str) {
    check_with(name, &SolveOptions::default());
}

fn check_with(name: &str, opts: &SolveOptions) -> morph_core::solve::Solution {
    let p = load(name);
    let sol = solve(&p, opts, &mut |_| true).unwrap();
    let refs = reference(name);
    for (lvl, (steps, e_ref)) in sol.report.levels.iter().zip(&refs) {
        assert_eq!(lvl.steps, *steps);
        let rel = (lvl.energy - e_ref).abs() / e_ref;
        eprintln!(
            "{name} steps {steps}: {} vs {e_ref} (rel {rel:.2e}, {} it, {:.1} ms)",
            lvl.energy, lvl.iterations, lvl.time_ms
        );
        assert!(rel < 1e-8, "{name} at {steps} steps: {} vs reference {e_ref}", lvl.energy);
    }
    assert!(sol.report.converged);
    let rel = (sol.energy - refs.last().unwrap().1).abs() / refs.last().unwrap().1;
    assert!(rel < 1e-8);
    sol
}

#[test]
fn bar_arch() {
    check("bar-arch");
}

#[test]
fn bar_rot90() {
    check("bar-rot90");
}

#[test]
fn gymnast_ab() {
    check("gymnast-ab");
}

#[test]
fn gymnast_abc() {
    check("gymnast-abc");
}

/// Newton solves some steps by conjugate gradients preconditioned with an earlier
/// factorisation (fewer factorisations than iterations) and still meets the reference at
/// every level (`check` above runs the same solve).
#[test]
fn newton_reuses_factorisations() {
    let sol = solve(&load("gymnast-ab"), &SolveOptions::default(), &mut |_| true).unwrap();
    let levels = &sol.report.levels;
    let cg: usize = levels.iter().map(|l| l.cg_iterations).sum();
    let factorizations: usize = levels.iter().map(|l| l.factorizations).sum();
    let iterations: usize = levels.iter().map(|l| l.iterations).sum();
    assert!(cg > 0, "no conjugate-gradient step");
    assert!(factorizations < iterations, "{factorizations} factorisations for {iterations} iterations");
    assert!(sol.report.converged);
}

/// A conjugate-gradient step near the optimum that runs out of iterations while it is
/// still converging goes on instead of factoring again (`newton::grace`): bar-arch's
/// 64-step level factors once (twice when CG stopped at its limit a few iterations short
/// of its tolerance), to the reference energies (`check` runs the same solve).
#[test]
fn a_converging_cg_step_is_not_refactored() {
    let sol = solve(&load("bar-arch"), &SolveOptions::default(), &mut |_| true).unwrap();
    let last = sol.report.levels.last().unwrap();
    assert_eq!((last.steps, last.factorizations), (64, 1), "{last:?}");
}

/// Every reference case solved twice, with `setting(0.0)` (an inner solver forced on every
/// level) and `setting(∞)` (never used): both meet the reference energies at every level
/// (`check_with`), and their work counts differ (the forced solver did run).
fn forced_and_off_meet_reference(what: &str, setting: impl Fn(f64) -> NewtonSettings) {
    for name in ["bar-arch", "bar-rot90", "gymnast-ab", "gymnast-abc"] {
        let forced = check_with(name, &SolveOptions { newton: setting(0.0), ..Default::default() });
        let off = check_with(name, &SolveOptions { newton: setting(f64::INFINITY), ..Default::default() });
        let work = |s: &morph_core::solve::Solution| {
            s.report.levels.iter().map(|l| (l.iterations, l.factorizations, l.cg_iterations)).collect::<Vec<_>>()
        };
        eprintln!("{name}: {what} {:?}, without {:?}", work(&forced), work(&off));
        assert_ne!(work(&forced), work(&off), "{name}: {what} was not used");
    }
}

/// Every level of every reference case solved by PCG with multigrid in time (forced: on
/// these small meshes the direct factor is chosen) meets the reference energies.
#[test]
fn time_grid_meets_reference() {
    forced_and_off_meet_reference("the time grid", |r| NewtonSettings {
        time_grid_flops_ratio: r,
        ..Default::default()
    });
}

/// Every level of every reference case with every factorisation in single precision
/// (forced: these meshes are below the threshold) meets the reference energies: single
/// precision only preconditions CG on the double-precision Hessian, and the stop tests are
/// the same.
#[test]
fn single_precision_factors_meet_reference() {
    forced_and_off_meet_reference("single precision", |f| NewtonSettings {
        single_precision_flops: f,
        ..Default::default()
    });
}

/// Every level of every reference case with each direct factor split at its middle frame
/// (`solve::split`; forced: these meshes are below its threshold, and without the
/// `threads` feature the halves run one after the other) meets the reference energies.
/// gymnast-abc's three keys break the chain: it is never split, and solves as before.
#[test]
fn split_factors_meet_reference() {
    let split = NewtonSettings { threads: 2, split_flops: 0.0, ..Default::default() };
    for name in ["bar-arch", "bar-rot90", "gymnast-ab", "gymnast-abc"] {
        check_with(name, &SolveOptions { newton: split, ..Default::default() });
    }
}
