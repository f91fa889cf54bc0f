//! The fill-reducing orderings of the space-time Hessian compared: for AMD and each
//! space-time candidate of `solve::ordering`, the flops of one numeric factorisation
//! (Σ column counts², supernodal as the solver runs it) and its measured time (median of
//! 3, on a diagonally dominant matrix with the Hessian's pattern), at a given step count:
//! `cargo run --release --example orderings -- PROBLEM.json… [--steps N]`.

use faer::dyn_stack::{MemBuffer, StackReq};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Par, Side};
use morph_core::energy::{FreeMap, HessianPattern};
use morph_core::path::{fixed_coordinates, frame_count};
use morph_core::solve::ordering::{analyse, cholesky_flops, factorize, SpaceTime};
use morph_core::Problem;
use std::time::Instant;

/// Median ms of three numeric factorisations of `values` on `pattern` under `symbolic`.
fn factor_ms(symbolic: &SymbolicCholesky<u32>, pattern: SymbolicSparseColMatRef<'_, u32>, values: &[f64]) -> f64 {
    let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
    let mut mem = MemBuffer::new(StackReq::or(req, StackReq::empty()));
    let mut l = vec![0.0; symbolic.len_val()];
    let mut times: Vec<f64> = (0..3)
        .map(|_| {
            let t = Instant::now();
            assert!(factorize(symbolic, pattern, values, &mut l, &mut mem), "not positive definite");
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    times[1]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps = args.iter().position(|a| a == "--steps").map_or(64, |i| args[i + 1].parse().unwrap());
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    println!("| problem | unknowns | nnz(A) | ordering | nnz(L) | flops | factorisation ms | analysis ms |");
    println!("|---|---|---|---|---|---|---|---|");
    for file in args.iter().filter(|a| a.ends_with(".json")) {
        let name = std::path::Path::new(file).file_stem().unwrap().to_string_lossy().to_string();
        let p = Problem::from_json(&std::fs::read_to_string(file).unwrap()).unwrap();
        let mesh = &p.mesh;
        let frames = frame_count(p.keys.len(), steps);
        let is_key: Vec<bool> = (0..frames).map(|f| f % steps == 0).collect();
        let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), frames, &is_key, &fixed_coordinates(mesh, &p.pins));
        let pat = HessianPattern::new(mesh, frames, &fm);
        let n = pat.n;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pat.col_ptr, None, &pat.row_idx);
        // Diagonal first in each lower column: make it dominate the column's entries.
        let mut values = vec![-1e-3; pat.row_idx.len()];
        for c in 0..n {
            values[pat.col_ptr[c] as usize] = 1.0 + 1e-3 * (pat.col_ptr[c + 1] - pat.col_ptr[c]) as f64 * 2.0;
        }
        let st = SpaceTime::from_pattern(n, fm.per_frame, &pat.col_ptr, &pat.row_idx).unwrap();
        let mut rows: Vec<(&str, Option<Vec<u32>>)> = vec![("amd", None)];
        rows.push(("time-major", Some(st.time_major())));
        rows.push(("dissection", Some(st.nested_dissection(1.0))));
        for (label, fwd) in rows {
            let t = Instant::now();
            let symbolic = match &fwd {
                None => factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, params).unwrap(),
                Some(fwd) => {
                    let mut inv = vec![0u32; n];
                    for (k, &i) in fwd.iter().enumerate() {
                        inv[i as usize] = k as u32;
                    }
                    let perm = PermRef::new_checked(fwd, &inv, n);
                    factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Custom(perm), params).unwrap()
                }
            };
            let ams = t.elapsed().as_secs_f64() * 1e3;
            let fms = factor_ms(&symbolic, sym, &values);
            println!(
                "| {name} | {n} | {} | {label} | {} | {:.3e} | {fms:.1} | {ams:.1} |",
                pat.row_idx.len(),
                symbolic.len_val(),
                cholesky_flops(&symbolic)
            );
        }
        let t = Instant::now();
        let a = analyse(sym, fm.per_frame, false).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!("| {name} | {n} | | chosen: {} | | | | {ms:.1} (all) |", a.chosen);
    }
}
