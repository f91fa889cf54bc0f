//! Print every Newton iteration of a solve: `cargo run --release --example trace -- PROBLEM.json [STEPS]`.
use morph_core::solve::{solve, SolveOptions};
use morph_core::Problem;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&args[1]).expect("a problem file");
    let problem = Problem::from_json(&text).expect("a valid problem");
    let opts = SolveOptions { steps: args.get(2).map(|s| s.parse().expect("steps")), ..Default::default() };
    let sol = solve(&problem, &opts, &mut |p| {
        eprintln!(
            "{:>4} steps, iteration {:>3}: U = {:.17e}, |grad| = {:.3e}",
            p.steps, p.iteration, p.energy, p.gradient_norm
        );
        true
    })
    .expect("a solve");
    for l in &sol.report.levels {
        println!("{l:?}");
    }
}
