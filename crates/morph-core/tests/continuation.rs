//! A drag's start extrapolated from its last two optima (`solve::continuation`): the
//! formula, when it applies, and what it saves a steady drag of the gymnast.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::load_case;
use morph_core::path::Path;
use morph_core::solve::continuation::{predict, remember};
use morph_core::solve::{solve, Solution, SolveOptions};
use morph_core::Problem;

fn path(values: &[f64]) -> Path {
    Path { n_nodes: 1, n_frames: values.len() / 2, coords: values.to_vec() }
}

#[test]
fn the_start_is_the_secant_step_along_the_last_change() {
    // Keys: one key of one node moving by (1, 0) per move; optima of two frames.
    let keys = |x: f64| vec![vec![0.0, 0.0], vec![x, 0.0]];
    let (p0, p1) = (path(&[0.0, 0.0, 1.0, 0.5]), path(&[0.0, 0.0, 2.0, 0.75]));
    remember(&keys(1.0), &path(&[0.0, 0.0, 0.5, 0.0]), &p0);
    // One optimum remembered: nothing to extrapolate from yet.
    assert!(predict(&keys(2.0), &p0).is_none());
    remember(&keys(2.0), &p0, &p1);
    // A steady move: α = 1; half as far: α = ½; twice as far: α = 2 (the most).
    assert_eq!(predict(&keys(3.0), &p1).unwrap().coords, vec![0.0, 0.0, 3.0, 1.0]);
    assert_eq!(predict(&keys(2.5), &p1).unwrap().coords, vec![0.0, 0.0, 2.5, 0.875]);
    assert_eq!(predict(&keys(10.0), &p1).unwrap().coords, vec![0.0, 0.0, 4.0, 1.25]);
    // Moving back, or from another start than the last optimum: no extrapolation.
    assert!(predict(&keys(1.5), &p1).is_none());
    assert!(predict(&keys(3.0), &p0).is_none());
    // A solve from another start breaks the chain.
    remember(&keys(3.0), &p0, &path(&[0.0, 0.0, 3.0, 1.0]));
    assert!(predict(&keys(4.0), &path(&[0.0, 0.0, 3.0, 1.0])).is_none());
}

/// `n` moves of `examples/drag.rs` (node 40 by 0.5 % of the key's width in x and y each)
/// of the gymnast at 16 steps, from its cold solve: each move's problem, start and solution.
fn drag(n: usize) -> Vec<(Problem, Path, Solution)> {
    let mut p = load_case("gymnast-ab");
    let cold = solve(&p, &SolveOptions { steps: Some(16), ..Default::default() }, &mut |_| true).unwrap();
    let xs: Vec<f64> = p.keys[1].iter().step_by(2).copied().collect();
    let width = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - xs.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut start = cold.path;
    let mut out = Vec::new();
    for _ in 0..n {
        p.keys[1][80] += 0.005 * width;
        p.keys[1][81] += 0.005 * width;
        let s = warm(&p, &start);
        out.push((p.clone(), std::mem::replace(&mut start, s.path.clone()), s));
    }
    out
}

fn warm(p: &Problem, start: &Path) -> Solution {
    let opts = SolveOptions { steps: Some(16), start: Some(start.clone()), ..Default::default() };
    solve(p, &opts, &mut |_| true).unwrap()
}

#[test]
fn a_steady_drag_starts_from_its_extrapolation_and_needs_fewer_iterations() {
    let moves = drag(6);
    // The same moves from the same starts, each in a fresh thread: nothing remembered.
    let plain: Vec<Solution> = moves
        .iter()
        .map(|(p, start, _)| {
            let (p, start) = (p.clone(), start.clone());
            std::thread::spawn(move || warm(&p, &start)).join().unwrap()
        })
        .collect();
    let its = |s: &Solution| s.report.levels[0].iterations;
    let with: Vec<usize> = moves.iter().map(|m| its(&m.2)).collect();
    let without: Vec<usize> = plain.iter().map(its).collect();
    eprintln!("Newton iterations per move: extrapolated {with:?}, plain {without:?}");
    // The first two moves have no two optima to extrapolate from: the same work.
    assert_eq!(with[..2], without[..2]);
    assert!(with[2..].iter().sum::<usize>() < without[2..].iter().sum::<usize>(), "{with:?} vs {without:?}");
    for ((_, _, s), q) in moves.iter().zip(&plain) {
        assert!(s.report.converged && q.report.converged);
        assert!((s.energy - q.energy).abs() < 1e-10 * q.energy, "{} vs {}", s.energy, q.energy);
    }
}
