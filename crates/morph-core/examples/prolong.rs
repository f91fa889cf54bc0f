//! Newton iterations/factorisations at each ladder level from three starts built from the
//! ladder's own optima: the cubic midpoints I(P_N), the first-order Richardson
//! extrapolation I(P_N) + ½(I(P_N) − I²(P_N/2)) the ladder uses, and the second-order one
//! 1.75·I(P_N) − 0.875·I²(P_N/2) + 0.125·I³(P_N/4).
//! `cargo run --release --example prolong -- PROBLEM.json`
use morph_core::path::{insert_midpoints, linear_path, Path};
use morph_core::solve::{solve, SolveOptions};
use morph_core::Problem;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&args[1]).expect("a problem file");
    let problem = Problem::from_json(&text).expect("a valid problem");
    let nk = problem.keys.len();
    // The optima at 1 (the keys), 2, 4, … steps per segment.
    let mut levels: Vec<Path> = vec![linear_path(&problem.keys, 1, problem.mesh.node_dofs())];
    let sol = solve(&problem, &SolveOptions::default(), &mut |p| {
        if let Some(lp) = p.level_path {
            levels.push(lp.clone());
        }
        true
    })
    .unwrap();
    let base: Vec<String> =
        sol.report.levels.iter().map(|l| format!("{}/{}/{}", l.steps, l.iterations, l.factorizations)).collect();
    println!("ladder (steps/iterations/factorisations): {}", base.join(" "));
    let up = |p: &Path, times: usize| (0..times).fold(p.clone(), |q, _| insert_midpoints(&q, nk));
    let mut combos: Vec<(String, Vec<f64>)> = vec![
        ("cubic".into(), vec![1.0]),
        ("first-order".into(), vec![1.5, -0.5]),
        ("second-order".into(), vec![1.75, -0.875, 0.125]),
    ];
    // Further first-order weights w (I(P_N) + w·(I(P_N) − I²(P_N/2))) from the command line.
    for w in args[2..].iter().map(|a| a.parse::<f64>().expect("a weight")) {
        combos.push((format!("w = {w}"), vec![1.0 + w, -w]));
    }
    // RMS change between successive levels' optima (on the finer level's frames).
    let rms = |a: &Path, b: &Path| {
        (a.coords.iter().zip(&b.coords).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.coords.len() as f64).sqrt()
    };
    let changes: Vec<String> =
        (2..levels.len()).map(|k| format!("{:.3e}", rms(&levels[k], &up(&levels[k - 1], 1)))).collect();
    println!("RMS change P_2N − I(P_N) at 4, 8, …: {}", changes.join(" "));
    for (name, w) in &combos {
        let mut out = Vec::new();
        for k in 2..levels.len() {
            if k < w.len() {
                continue;
            }
            let steps = 2 * ((levels[k - 1].n_frames - 1) / (nk - 1));
            let mut start = up(&levels[k - 1], 1);
            start.coords.iter_mut().for_each(|c| *c *= w[0]);
            for (j, &wj) in w.iter().enumerate().skip(1) {
                let q = up(&levels[k - 1 - j], j + 1);
                for (c, v) in start.coords.iter_mut().zip(&q.coords) {
                    *c += wj * v;
                }
            }
            let opts = SolveOptions { steps: Some(steps), start: Some(start), ..Default::default() };
            match solve(&problem, &opts, &mut |_| true) {
                Ok(s) => {
                    let l = &s.report.levels[0];
                    out.push(format!("{}/{}/{}", l.steps, l.iterations, l.factorizations));
                }
                Err(e) => out.push(format!("{steps}/error: {e}")),
            }
        }
        println!("{name}: {}", out.join(" "));
    }
}
