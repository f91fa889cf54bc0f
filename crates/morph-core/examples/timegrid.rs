//! Multigrid in time ([`morph_core::solve::timegrid`]) against the direct space-time
//! factorisation, on the Newton system H p = −∇U at the linear blend and (with
//! `--optimum`, solving the ladder first with the normal solver) at the optimum:
//! PCG iterations to a 1e-6 relative residual, setup and per-iteration ms, stored values,
//! against one direct factorisation's time and factor entries (the ordering Newton uses),
//! and the Newton decrements −∇Uᵀp of both. Where H is not positive definite both add
//! the Levenberg shift μ·mean|diag H| that Newton would (μ = 0, 1e-6, ×10).
//! `cargo run --release --example timegrid -- PROBLEM.json… [--steps N] [--optimum] [--sweeps K] [--cycle 1|2]`
//! (`--cycle 2`: W-cycles)

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use morph_core::baseline::arap::arap_path;
use morph_core::energy::{path_energy, FreeMap, Functional, HessianPattern};
use morph_core::path::{fixed_coordinates, frame_count, linear_path};
use morph_core::solve::cg::{pcg, CgWork};
use morph_core::solve::objective::Objective;
use morph_core::solve::ordering::{analyse, cholesky_flops};
use morph_core::solve::timegrid::TimeGrid;
use morph_core::solve::{solve, SolveOptions};
use morph_core::Problem;
use std::time::Instant;

/// Peak resident memory of this process so far (VmHWM), MB.
fn peak_mb() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<f64>().ok())
        .map_or(f64::NAN, |k| k / 1024.0)
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let opt = |name: &str| args.iter().position(|a| a == name).map(|i| args[i + 1].parse::<usize>().unwrap());
    let steps = opt("--steps").unwrap_or(64);
    let sweeps = opt("--sweeps").unwrap_or(1);
    let cycle = opt("--cycle").unwrap_or(1);
    let optimum = args.iter().any(|a| a == "--optimum");
    println!(
        "| problem | at | unknowns | μ | PCG its | TG setup ms | ms/it | TG solve ms | TG MB | direct factor ms | \
         factor entries | flops | direct MB | decrement rel. diff | peak MB after TG / after direct |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for file in args.iter().filter(|a| a.ends_with(".json")) {
        let name = std::path::Path::new(file).file_stem().unwrap().to_string_lossy().to_string();
        let p = Problem::from_json(&std::fs::read_to_string(file).unwrap()).unwrap();
        let mesh = &p.mesh;
        let f = Functional::new(&p.material, mesh.kind, p.energy);
        let frames = frame_count(p.keys.len(), steps);
        let is_key: Vec<bool> = (0..frames).map(|fr| fr % steps == 0).collect();
        let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), frames, &is_key, &fixed_coordinates(mesh, &p.pins));
        let pat = HessianPattern::new(mesh, frames, &fm);
        let n = pat.n;
        // The linear blend, or ARAP where the blend folds an element (as the solver does).
        let blend = linear_path(&p.keys, steps, mesh.node_dofs());
        let mut states = match path_energy(mesh, f, &blend.coords, frames) {
            Some(_) => vec![("blend", blend.coords)],
            None => vec![("arap", arap_path(mesh, &p.keys, steps, &p.pins).coords)],
        };
        if optimum {
            let t = Instant::now();
            let sol = solve(&p, &SolveOptions { steps: Some(steps), ..Default::default() }, &mut |_| true).unwrap();
            eprintln!("{name}: ladder solved in {:.0} ms (U = {:.6e})", ms(t), sol.energy);
            states.push(("optimum", sol.path.coords));
        }
        let t = Instant::now();
        let mut tg = TimeGrid::new(n, fm.per_frame, &pat.col_ptr, &pat.row_idx).unwrap();
        tg.sweeps = sweeps;
        tg.cycle = cycle;
        let tg_new_ms = ms(t);
        let info = tg.info();
        eprintln!(
            "{name}: {} levels, block factor {} entries, hierarchy built in {tg_new_ms:.1} ms",
            info.levels, info.block_factor_entries
        );
        for (at, coords) in states {
            let mut obj = Objective::new(mesh, f, frames, &fm, coords);
            let x = obj.unknowns();
            let mut g = vec![0.0; n];
            let mut values = vec![0.0; pat.row_idx.len()];
            obj.hessian(&pat, &x, &mut g, &mut values).unwrap();
            let scale = (0..n).map(|c| values[pat.col_ptr[c] as usize].abs()).sum::<f64>() / n as f64;
            let b: Vec<f64> = g.iter().map(|v| -v).collect();
            // Multigrid in time: the smallest μ of Newton's ladder at which setup and PCG succeed.
            let mut w = CgWork::new(n);
            let mut p_tg = vec![0.0; n];
            let mut mu = 0.0f64;
            let (mut setup_ms, mut solve_ms, mut its) = (0.0, 0.0, 0);
            let mut tg_ok = false;
            for _ in 0..20 {
                let t = Instant::now();
                let ok = tg.setup(&pat.col_ptr, &values, mu * scale);
                setup_ms = ms(t);
                if ok {
                    let t = Instant::now();
                    let done = |_: f64, _: f64, rel: f64| rel <= 1e-6;
                    let (cp, ri) = (&pat.col_ptr, &pat.row_idx);
                    let mut m = |r: &[f64], z: &mut [f64]| tg.apply(r, z);
                    let r = pcg(cp, ri, &values, mu * scale, &mut m, &b, &mut p_tg, &done, 500, &mut w);
                    solve_ms = ms(t);
                    if let Ok(k) = r {
                        its = k.iterations;
                        tg_ok = true;
                        break;
                    }
                    eprintln!("{name} {at}: μ = {mu:e}: PCG {r:?}");
                } else {
                    eprintln!("{name} {at}: μ = {mu:e}: a spatial block is not positive definite");
                }
                mu = (mu * 10.0).max(1e-6);
            }
            let peak_tg = peak_mb();
            // The direct factorisation at the same μ (Newton's ordering choice).
            let sym = SymbolicSparseColMatRef::new_checked(n, n, &pat.col_ptr, None, &pat.row_idx);
            let t = Instant::now();
            let analysis = analyse(sym, fm.per_frame, false).unwrap();
            let analyse_ms = ms(t);
            let symbolic = analysis.symbolic;
            let req = StackReq::or(
                symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
                symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
            );
            let mut mem = MemBuffer::new(req);
            let mut l = vec![0.0; symbolic.len_val()];
            let mut shifted = values.clone();
            for c in 0..n {
                shifted[pat.col_ptr[c] as usize] += mu * scale;
            }
            let t = Instant::now();
            let llt = symbolic.factorize_numeric_llt(
                &mut l,
                SparseColMatRef::new(sym, &shifted),
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            );
            let factor_ms = ms(t);
            let mut p_direct = b.clone();
            let direct_ok = match llt {
                Ok(llt) => {
                    llt.solve_in_place_with_conj(
                        Conj::No,
                        MatMut::from_column_major_slice_mut(&mut p_direct, n, 1),
                        Par::Seq,
                        MemStack::new(&mut mem),
                    );
                    true
                }
                Err(_) => false,
            };
            let peak_direct = peak_mb();
            let dec = |p: &[f64]| -g.iter().zip(p).map(|(a, b)| a * b).sum::<f64>();
            let rel = if tg_ok && direct_ok {
                format!("{:.1e}", (dec(&p_tg) - dec(&p_direct)).abs() / dec(&p_direct).abs())
            } else {
                format!("tg {tg_ok} direct {direct_ok}")
            };
            let tg_mb = info.stored_values as f64 * 8.0 / 1e6;
            let direct_mb = (symbolic.len_val() as f64 + req.unaligned_bytes_required() as f64 / 8.0) * 8.0 / 1e6;
            println!(
                "| {name} | {at} | {n} | {mu:e} | {its} | {setup_ms:.1} | {:.2} | {solve_ms:.1} | {tg_mb:.1} | \
                 {factor_ms:.1} (+{analyse_ms:.0} analysis, {}) | {:.3e} | {:.3e} | {direct_mb:.1} | {rel} | \
                 {peak_tg:.0} / {peak_direct:.0} |",
                solve_ms / its.max(1) as f64,
                analysis.chosen,
                symbolic.len_val() as f64,
                cholesky_flops(&symbolic),
            );
        }
    }
}
