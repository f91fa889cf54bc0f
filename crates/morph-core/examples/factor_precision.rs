//! One space-time factorisation and one solve in double and in single precision (faer,
//! the level's chosen ordering, median of 3 and 5, on a diagonally dominant matrix with the
//! Hessian's pattern) at a given step count, beside each other as measured in the same run:
//! `cargo run --release --example factor_precision -- PROBLEM.json… [--steps N]`.
//! The measurement behind [`morph_core::solve::newton::SINGLE_PRECISION_FLOPS`].

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky};
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Conj, MatMut, Par};
use morph_core::energy::{FreeMap, HessianPattern};
use morph_core::path::{fixed_coordinates, frame_count};
use morph_core::solve::ordering::{analyse, cholesky_flops, factorize, flop_weighted_supernode_width};
use morph_core::Problem;
use std::time::Instant;

/// Median factorisation and solve times of `values` in precision `T`, printed after `label`.
fn run<T: faer::traits::ComplexField + Copy + From<f32>>(
    symbolic: &SymbolicCholesky<u32>,
    sym: SymbolicSparseColMatRef<'_, u32>,
    values: &[T],
    n: usize,
    label: &str,
) {
    let req = StackReq::or(
        symbolic.factorize_numeric_llt_scratch::<T>(Par::Seq, Default::default()),
        symbolic.solve_in_place_scratch::<T>(1, Par::Seq),
    );
    let mut mem = MemBuffer::new(req);
    let mut l = vec![T::from(0.0f32); symbolic.len_val()];
    let mut fms = vec![];
    for _ in 0..3 {
        let t = Instant::now();
        assert!(factorize(symbolic, sym, values, &mut l, &mut mem), "not positive definite");
        fms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let mut rhs = vec![T::from(1.0f32); n];
    let mut sms = vec![];
    for _ in 0..5 {
        let t = Instant::now();
        LltRef::new(symbolic, &l).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut mem),
        );
        sms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    fms.sort_by(f64::total_cmp);
    sms.sort_by(f64::total_cmp);
    println!("  {label}: factor {:.1} ms, solve {:.2} ms", fms[1], sms[2]);
}

/// Off-diagonal magnitude of the test matrix (relative to a unit diagonal); its diagonal
/// dominates. Not small: a factor of tiny entries runs into subnormal single-precision numbers.
const OFF: f64 = 0.2;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let steps = args.iter().position(|a| a == "--steps").map_or(64, |i| args[i + 1].parse().unwrap());
    for file in args.iter().filter(|a| a.ends_with(".json")) {
        let p = Problem::from_json(&std::fs::read_to_string(file).unwrap()).unwrap();
        let mesh = &p.mesh;
        let frames = frame_count(p.keys.len(), steps);
        let is_key: Vec<bool> = (0..frames).map(|f| f % steps == 0).collect();
        let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), frames, &is_key, &fixed_coordinates(mesh, &p.pins));
        let pat = HessianPattern::new(mesh, frames, &fm);
        let n = pat.n;
        let sym = SymbolicSparseColMatRef::new_checked(n, n, &pat.col_ptr, None, &pat.row_idx);
        // Diagonally dominant: each row's off-diagonal entries sum to less than its diagonal.
        let mut degree = vec![0usize; n];
        for c in 0..n {
            for &r in &pat.row_idx[pat.col_ptr[c] as usize + 1..pat.col_ptr[c + 1] as usize] {
                degree[c] += 1;
                degree[r as usize] += 1;
            }
        }
        let mut values = vec![-OFF; pat.row_idx.len()];
        for c in 0..n {
            values[pat.col_ptr[c] as usize] = 1.0 + OFF * degree[c] as f64;
        }
        let a = analyse(sym, fm.per_frame, false).unwrap();
        println!(
            "{file} at {steps} steps: {n} unknowns, {} ordering, nnz(L) {}, {:.3e} flops, supernode width {:.0}",
            a.chosen,
            a.symbolic.len_val(),
            cholesky_flops(&a.symbolic),
            flop_weighted_supernode_width(&a.symbolic)
        );
        run::<f64>(&a.symbolic, sym, &values, n, "f64");
        let v32: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        run::<f32>(&a.symbolic, sym, &v32, n, "f32");
    }
}
