//! An editor drag re-solved natively: the problem at 16 steps is solved, then one node of
//! its last key moves by FRACTION (default 0.005: 0.5 %) of the key's width in x and y per
//! move (20 moves) and each move is re-solved from the previous path (the app's warm
//! start). Prints the solver's time per move (median, min, max) with its iterations and
//! factorisations.
//! `cargo run --release --example drag -- PROBLEM.json [NODE [FRACTION]]`
use morph_core::solve::{solve, SolveOptions};
use morph_core::Problem;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&args[1]).expect("a problem file");
    let mut problem = Problem::from_json(&text).expect("a valid problem");
    let nd = problem.mesh.node_dofs();
    let last = problem.keys.len() - 1;
    let key = problem.keys[last].clone();
    let n = key.len() / nd;
    let width = {
        let xs = key.iter().step_by(nd);
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
        hi - lo
    };
    // The node farthest from the key's centroid, unless given.
    let node = args.get(2).map(|a| a.parse::<usize>().expect("a node index")).unwrap_or_else(|| {
        let c: Vec<f64> = (0..nd).map(|k| key.iter().skip(k).step_by(nd).sum::<f64>() / n as f64).collect();
        let d2 = |a: usize| (0..nd).map(|k| (key[nd * a + k] - c[k]).powi(2)).sum::<f64>();
        (0..n).max_by(|&a, &b| d2(a).total_cmp(&d2(b))).unwrap()
    });
    let frac: f64 = args.get(3).map(|a| a.parse().expect("a fraction of the width")).unwrap_or(0.005);
    let steps = 16;
    let opts = SolveOptions { steps: Some(steps), ..Default::default() };
    let mut sol = solve(&problem, &opts, &mut |_| true).expect("the first solve");
    let mut times = Vec::new();
    for m in 0..20 {
        problem.keys[last][nd * node] += frac * width;
        problem.keys[last][nd * node + 1] += frac * width;
        let opts = SolveOptions { steps: Some(steps), start: Some(sol.path.clone()), ..Default::default() };
        sol = solve(&problem, &opts, &mut |_| true).expect("a re-solve");
        let l = &sol.report.levels[0];
        println!(
            "move {m:2}: {:7.2} ms ({:.2} in Newton), {} iterations, {} factorisations, {} CG iterations",
            sol.report.total_ms, l.time_ms, l.iterations, l.factorizations, l.cg_iterations
        );
        times.push(sol.report.total_ms);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "node {node}, {steps} steps: median {:.2} ms, min {:.2}, max {:.2} over {} moves",
        times[times.len() / 2],
        times[0],
        times[times.len() - 1],
        times.len()
    );
}
