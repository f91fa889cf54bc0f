//! Flops per numeric factorisation of the space-time Hessian under each candidate
//! ordering (AMD and the space-time ones of `solve::ordering`), at a given step count:
//! `cargo run --release --example orderings -- PROBLEM.json… [--steps N]`.

use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::Side;
use morph_core::energy::{FreeMap, HessianPattern};
use morph_core::path::{fixed_coordinates, frame_count};
use morph_core::solve::ordering::{analyse, cholesky_flops};
use morph_core::Problem;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps = args.iter().position(|a| a == "--steps").map_or(64, |i| args[i + 1].parse().unwrap());
    // As the solver's analysis: supernodal forced (its flop count includes relaxed zeros).
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    println!("| problem | unknowns | nnz(L) AMD | flops AMD | flops space-time candidates | nnz(L) chosen | AMD ÷ chosen flops | analysis ms |");
    println!("|---|---|---|---|---|---|---|---|");
    for file in args.iter().filter(|a| a.ends_with(".json")) {
        let p = Problem::from_json(&std::fs::read_to_string(file).unwrap()).unwrap();
        let mesh = &p.mesh;
        let frames = frame_count(p.keys.len(), steps);
        let is_key: Vec<bool> = (0..frames).map(|f| f % steps == 0).collect();
        let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), frames, &is_key, &fixed_coordinates(mesh, &p.pins));
        let pat = HessianPattern::new(mesh, frames, &fm);
        let sym = SymbolicSparseColMatRef::new_checked(pat.n, pat.n, &pat.col_ptr, None, &pat.row_idx);
        let t = std::time::Instant::now();
        let a = analyse(sym, fm.per_frame).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let amd = factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, params).unwrap();
        let c: Vec<String> = a.candidates.iter().map(|(n, f)| format!("{n} {:.3e}", f)).collect();
        println!(
            "| {} | {} | {} | {:.3e} | {} | {} | {:.2} | {ms:.1} |",
            std::path::Path::new(file).file_stem().unwrap().to_string_lossy(),
            pat.n,
            amd.len_val(),
            cholesky_flops(&amd),
            c.join(", "),
            a.symbolic.len_val(),
            cholesky_flops(&amd) / cholesky_flops(&a.symbolic),
        );
    }
}
