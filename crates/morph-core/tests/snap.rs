//! The end-of-segment snap of the paper's energy on a twist, and the symmetric step energy
//! that removes it (issue 11), on `cases/scale/swirl16.json` and `swirl64.json` (a square,
//! centre twisted 90°). Reference values: an independent exact-Newton solver.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::load_case;
use morph_core::energy::StepEnergy;
use morph_core::metrics;
use morph_core::solve::{solve, Solution, SolveOptions};

fn solve_swirl(name: &str, steps: usize, energy: StepEnergy) -> Solution {
    let p = load_case(&format!("scale/{name}"));
    let opts = SolveOptions { steps: Some(steps), energy: Some(energy), ..Default::default() };
    let s = solve(&p, &opts, &mut |_| true).unwrap();
    assert!(s.report.converged, "{name} {steps} {energy:?}: {:?}", s.report);
    s
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn swirl_snaps_under_the_paper_energy_and_not_under_the_symmetric_one() {
    let p = load_case("scale/swirl16");
    let mut paper_ratios = Vec::new();
    for steps in [16, 32, 64, 128] {
        let paper = solve_swirl("swirl16", steps, StepEnergy::Paper);
        let sym = solve_swirl("swirl16", steps, StepEnergy::Symmetric);
        let (rp, rs) = (paper.report.smoothness[0], sym.report.smoothness[0]);
        // The metric in the path file is the report's.
        assert_eq!(metrics::compute(&p, StepEnergy::Symmetric, &sym.path).smoothness, sym.report.smoothness);
        assert!(rp > 8.0, "paper at {steps} steps: largest ÷ median step {rp}");
        assert!(rs < 1.2, "symmetric at {steps} steps: largest ÷ median step {rs}");
        // The last step of the paper path carries a large, step-count independent share.
        let sizes = metrics::step_sizes(&p.mesh, &paper.path);
        assert!(*sizes.last().unwrap() > 0.5, "paper's last step at {steps} steps: {}", sizes.last().unwrap());
        // The report says so under `paper`, and names the remedy; not under `symmetric`.
        assert!(paper.report.notes.iter().any(|n| n.contains("snaps") && n.contains("symmetric")));
        assert!(!sym.report.notes.iter().any(|n| n.contains("snaps")));
        paper_ratios.push(rp);
    }
    // The snap does not shrink with more frames: the ratio grows with the step count.
    assert!(paper_ratios.windows(2).all(|w| w[1] > 1.5 * w[0]), "{paper_ratios:?}");
}

#[test]
fn swirl_energies_match_the_reference_solver() {
    // 64·U at 64 steps on swirl16, from the reference solver: paper 4.396, symmetric 4.456.
    let paper = solve_swirl("swirl16", 64, StepEnergy::Paper);
    let sym = solve_swirl("swirl16", 64, StepEnergy::Symmetric);
    assert!(rel(64.0 * paper.energy, 4.396) < 5e-4, "paper 64·U = {}", 64.0 * paper.energy);
    assert!(rel(64.0 * sym.energy, 4.456) < 5e-4, "symmetric 64·U = {}", 64.0 * sym.energy);
    // swirl64 at 64 steps, to the reference solver's digits.
    let paper = solve_swirl("swirl64", 64, StepEnergy::Paper);
    assert!(rel(paper.energy, 0.0723769336734) < 1e-8, "swirl64 paper U = {:.13}", paper.energy);
    // The snap's levels start re-timed (solve::retime), and the last one then needs few
    // Newton iterations (13 from the extrapolated start alone).
    let last = paper.report.levels.last().unwrap();
    assert!(last.retime_iterations > 0 && last.iterations <= 8, "swirl64 at 64 steps: {last:?}");
    let sym = solve_swirl("swirl64", 64, StepEnergy::Symmetric);
    assert!(rel(sym.energy, 0.0740485941883) < 1e-8, "swirl64 symmetric U = {:.13}", sym.energy);
    assert!(sym.report.smoothness[0] < 1.1, "swirl64 symmetric: {}", sym.report.smoothness[0]);
}

#[test]
fn demos_do_not_snap() {
    for name in ["bar-arch", "bar-rot90", "gymnast-ab"] {
        let p = load_case(name);
        let s = solve(&p, &SolveOptions { steps: Some(32), ..Default::default() }, &mut |_| true).unwrap();
        assert!(s.report.smoothness.iter().all(|&r| r < 1.5), "{name}: {:?}", s.report.smoothness);
        assert!(!s.report.notes.iter().any(|n| n.contains("snaps")), "{name}: {:?}", s.report.notes);
    }
}

/// The twist solved with `setting(0.0)` (an inner solver forced on every level) reaches the
/// optimum of `setting(∞)` (that solver never used) under both energies, with other work
/// counts (the forced solver did run).
fn forced_solves_the_twist(what: &str, setting: impl Fn(f64) -> morph_core::solve::newton::NewtonSettings) {
    let p = load_case("scale/swirl16");
    for energy in [StepEnergy::Paper, StepEnergy::Symmetric] {
        let with = |value: f64| {
            let opts =
                SolveOptions { steps: Some(64), energy: Some(energy), newton: setting(value), ..Default::default() };
            solve(&p, &opts, &mut |_| true).unwrap()
        };
        let (forced, off) = (with(0.0), with(f64::INFINITY));
        assert!(forced.report.converged, "{energy:?}: {:?}", forced.report);
        assert!(rel(forced.energy, off.energy) < 1e-10, "{energy:?}: {} vs {}", forced.energy, off.energy);
        let work =
            |s: &Solution| s.report.levels.iter().map(|l| (l.factorizations, l.cg_iterations)).collect::<Vec<_>>();
        eprintln!("{energy:?}: {what} {:?}, without {:?}", work(&forced), work(&off));
        assert_ne!(work(&forced), work(&off), "{energy:?}: {what} was not used");
    }
}

/// The twist solved with multigrid-in-time PCG on every level (forced: the direct factor is
/// chosen for a mesh this small) reaches the direct solve's optimum under both energies.
#[test]
fn time_grid_solves_the_twist() {
    use morph_core::solve::newton::NewtonSettings;
    forced_solves_the_twist("the time grid", |r| NewtonSettings { time_grid_flops_ratio: r, ..Default::default() });
}

/// The twist (an indefinite Hessian on most iterations) with every factorisation in single
/// precision (forced) reaches the double-precision optimum under both energies.
#[test]
fn single_precision_solves_the_twist() {
    use morph_core::solve::newton::NewtonSettings;
    forced_solves_the_twist("single precision", |f| NewtonSettings { single_precision_flops: f, ..Default::default() });
}

/// A level whose start needs damping (a twist's) reaches it in fewer failed factorisations
/// when its first raise of μ goes to the predecessor's damping (what the ladder passes on
/// in `NewtonSettings::first_damping`), to the same optimum.
#[test]
fn a_twists_level_jumps_to_the_damping_its_predecessor_needed() {
    let p = load_case("scale/swirl16");
    let coarse = solve(&p, &SolveOptions { steps: Some(16), ..Default::default() }, &mut |_| true).unwrap();
    let start = morph_core::path::insert_midpoints(&coarse.path, p.keys.len());
    let run = |first_damping: f64| {
        let (p, start) = (p.clone(), start.clone());
        // A fresh thread each: nothing kept from another solve (the warm start's factor).
        std::thread::spawn(move || {
            let mut opts = SolveOptions { steps: Some(32), start: Some(start), ..Default::default() };
            opts.newton.first_damping = first_damping;
            solve(&p, &opts, &mut |_| true).unwrap()
        })
        .join()
        .unwrap()
    };
    let (from_min, jumped) = (run(0.0), run(1e-4));
    let (a, b) = (&from_min.report.levels[0], &jumped.report.levels[0]);
    eprintln!("from MU_MIN {a:?}\njumped {b:?}");
    assert!(from_min.report.converged && jumped.report.converged);
    assert!(b.factorizations < a.factorizations, "{} vs {}", b.factorizations, a.factorizations);
    assert!(rel(jumped.energy, from_min.energy) < 1e-9, "{} vs {}", jumped.energy, from_min.energy);
}
