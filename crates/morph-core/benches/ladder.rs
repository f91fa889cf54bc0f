//! Wall-time benchmark of the solvers (`cargo bench`): the full Newton ladder on the
//! reference cases at 64 steps (65 frames), per level; L-BFGS and gradient descent at
//! fewer steps (they need minutes at 65 frames); a scaling sweep over refined bars (14, 56,
//! 224 quads) and frame counts (17…257) with a fitted exponent of time against quads × frames.
//! (The 896-quad bar is left out: the direct factorisation's fill makes it take minutes.)
//! The 3D shell demos (`web/demos/3d/vase.json`, `heads.json`) are solved the same way, and
//! the larger and twisting meshes of `../shared/cases/scale/` when that folder is there.
//! `cargo bench -- --quick` runs one repetition of everything.

use morph_core::solve::Method;
use morph_core::solve::{solve, Solution, SolveOptions};
use morph_core::Problem;
use std::time::Instant;

fn load(name: &str) -> Problem {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../cases");
    Problem::from_json(&std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap()).unwrap()
}

/// Median wall time (ms) of `reps` solves, and the last solution.
fn time(p: &Problem, opts: &SolveOptions, reps: usize) -> (f64, Solution) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let t = Instant::now();
        let s = solve(p, opts, &mut |_| true).unwrap();
        times.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some(s);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (times[times.len() / 2], last.unwrap())
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let reps = if quick { 1 } else { 7 };
    println!("## Newton ladder to 64 steps per segment (median of {reps})\n");
    println!("| case | quads | frames | total ms | per level: steps/iterations/factorisations/ms | U |");
    println!("|---|---|---|---|---|---|");
    for name in ["bar-arch", "bar-rot90", "gymnast-ab", "gymnast-abc"] {
        let p = load(name);
        let (ms, s) = time(&p, &SolveOptions::default(), reps);
        let levels: Vec<String> = s
            .report
            .levels
            .iter()
            .map(|l| format!("{}/{}/{}/{:.1}", l.steps, l.iterations, l.factorizations, l.time_ms))
            .collect();
        println!(
            "| {name} | {} | {} | {ms:.1} | {} | {:.10e} |",
            p.mesh.quads.len(),
            s.path.n_frames,
            levels.join(" "),
            s.energy
        );
    }
    println!("\n## 3D shells (the paper's Eq. 10–11), Newton ladder to 64 steps\n");
    println!("| demo | quads | frames | unknowns | total ms | per level: steps/iterations/factorisations/ms | U |");
    println!("|---|---|---|---|---|---|---|");
    for name in ["vase", "heads"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../web/demos/3d/{name}.json"));
        let Ok(text) = std::fs::read_to_string(&path) else {
            println!("| {name} | (missing {}) |", path.display());
            continue;
        };
        let p = Problem::from_json(&text).unwrap();
        let (ms, s) = time(&p, &SolveOptions::default(), reps.min(3));
        let levels: Vec<String> = s
            .report
            .levels
            .iter()
            .map(|l| format!("{}/{}/{}/{:.0}", l.steps, l.iterations, l.factorizations, l.time_ms))
            .collect();
        let unknowns = p.mesh.node_dofs() * p.mesh.n_nodes * (s.path.n_frames - 2);
        println!(
            "| {name} | {} | {} | {unknowns} | {ms:.0} | {} | {:.6e} |",
            p.mesh.quads.len(),
            s.path.n_frames,
            levels.join(" "),
            s.energy
        );
    }
    println!("\n## Larger and twisting meshes (`../shared/cases/scale/`), Newton ladder to 64 steps\n");
    println!("| problem | quads | unknowns | total ms | last level: iterations/factorisations/ms | U |");
    println!("|---|---|---|---|---|---|");
    for name in ["swirl16", "swirl64", "bar224", "swirl256"] {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../../shared/cases/scale/{name}.json"));
        let Ok(text) = std::fs::read_to_string(&path) else {
            println!("| {name} | (missing {}) |", path.display());
            continue;
        };
        let p = Problem::from_json(&text).unwrap();
        let opts = SolveOptions { steps: Some(64), ..Default::default() };
        let (ms, s) = time(&p, &opts, if p.mesh.quads.len() > 100 { 1 } else { reps.min(3) });
        let l = s.report.levels.last().unwrap();
        let unknowns = p.mesh.node_dofs() * p.mesh.n_nodes * (s.path.n_frames - 2);
        println!(
            "| {name} | {} | {unknowns} | {ms:.0} | {}/{}/{:.0} | {:.10e} |",
            p.mesh.quads.len(),
            l.iterations,
            l.factorizations,
            l.time_ms,
            s.energy
        );
    }
    println!("\n## The paper's methods (first-order), same ladder, fewer steps\n");
    println!("| case | steps | method | iterations | ms | U | stop (last level) |");
    println!("|---|---|---|---|---|---|---|");
    for name in ["bar-arch", "gymnast-ab"] {
        let p = load(name);
        for steps in [8usize, 16] {
            for method in [Method::Newton, Method::Lbfgs, Method::Gradient] {
                let mut opts = SolveOptions { method, steps: Some(steps), ..Default::default() };
                opts.first_order.max_iterations = 20_000;
                let (ms, s) = time(&p, &opts, 1);
                let its: usize = s.report.levels.iter().map(|l| l.iterations).sum();
                let stop = s.report.levels.last().unwrap().stop;
                println!("| {name} | {steps} | {method:?} | {its} | {ms:.1} | {:.10e} | {stop:?} |", s.energy);
            }
        }
    }
    println!("\n## Scaling: refined bar (bar-arch), Newton ladder\n");
    println!("| quads | frames | unknowns | ms | ms / (quads·frames) |");
    println!("|---|---|---|---|---|");
    let base = load("bar-arch");
    let mut samples = Vec::new();
    let mut meshes = vec![base.clone()];
    for _ in 0..2 {
        let last = meshes.last().unwrap();
        let (mesh, keys) = last.mesh.refine(&last.keys);
        meshes.push(Problem { mesh, keys, ..last.clone() });
    }
    let mut cases: Vec<(usize, usize)> = (0..meshes.len()).map(|i| (i, 64)).collect();
    if !quick {
        cases.extend([(0, 16), (0, 32), (0, 128), (0, 256)]);
    }
    for (i, steps) in cases {
        let p = &meshes[i];
        let opts = SolveOptions { steps: Some(steps), ..Default::default() };
        let (ms, s) = time(p, &opts, if p.mesh.quads.len() > 500 { 1 } else { reps.min(3) });
        let work = (p.mesh.quads.len() * s.path.n_frames) as f64;
        let unknowns = p.mesh.node_dofs() * p.mesh.n_nodes * (s.path.n_frames - 2);
        println!("| {} | {} | {unknowns} | {ms:.1} | {:.2e} |", p.mesh.quads.len(), s.path.n_frames, ms / work);
        samples.push((work.ln(), ms.ln()));
    }
    let n = samples.len() as f64;
    let (mx, my) = (samples.iter().map(|s| s.0).sum::<f64>() / n, samples.iter().map(|s| s.1).sum::<f64>() / n);
    let slope = samples.iter().map(|s| (s.0 - mx) * (s.1 - my)).sum::<f64>()
        / samples.iter().map(|s| (s.0 - mx).powi(2)).sum::<f64>();
    println!("\nfitted: time ∝ (quads × frames)^{slope:.2}");
}
