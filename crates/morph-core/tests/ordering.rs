//! The space-time orderings of the Hessian: recognised on every reference case, never
//! costlier than AMD there at 64 steps (within 1.7× of it at few steps, where AMD is no
//! longer analysed), and a valid permutation (faer checks it on analysis).
#![cfg(not(target_arch = "wasm32"))]

use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::Side;
use morph_core::energy::{FreeMap, HessianPattern};
use morph_core::path::{fixed_coordinates, frame_count};
use morph_core::solve::ordering::{analyse, cholesky_flops, ladder_keeps_time_major};

mod common;

/// Case `name`'s Hessian pattern at `steps` per segment, and its free coordinates per frame.
fn pattern_of(name: &str, steps: usize) -> (HessianPattern, usize) {
    let p = common::load_case(name);
    let frames = frame_count(p.keys.len(), steps);
    let is_key: Vec<bool> = (0..frames).map(|f| f % steps == 0).collect();
    let fm = FreeMap::new(p.mesh.n_nodes, p.mesh.node_dofs(), frames, &is_key, &fixed_coordinates(&p.mesh, &p.pins));
    (HessianPattern::new(&p.mesh, frames, &fm), fm.per_frame)
}

/// (flops AMD, flops chosen, chosen name, candidate count) at `steps` per segment.
fn compare(name: &str, steps: usize) -> (f64, f64, &'static str, usize) {
    let (pat, per_frame) = pattern_of(name, steps);
    let sym = SymbolicSparseColMatRef::new_checked(pat.n, pat.n, &pat.col_ptr, None, &pat.row_idx);
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    let amd = factorize_symbolic_cholesky(sym, Side::Lower, SymmetricOrdering::Amd, params).unwrap();
    let a = analyse(sym, per_frame, false).unwrap();
    assert!(matches!(a.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)));
    assert_eq!(a.symbolic.perm().unwrap().len(), pat.n);
    (cholesky_flops(&amd), cholesky_flops(&a.symbolic), a.chosen, a.candidates.len())
}

#[test]
fn space_time_orderings_beat_amd_on_the_reference_cases() {
    for (name, steps) in [("bar-arch", 64), ("gymnast-ab", 64), ("gymnast-abc", 64), ("bar-rot90", 64)] {
        let (amd, chosen, which, n) = compare(name, steps);
        eprintln!("{name} at {steps} steps: AMD {amd:.3e}, {which} {chosen:.3e}");
        assert_eq!(n, 2, "{name}: the space-time structure was not recognised (or AMD analysed too)");
        assert!(chosen <= amd, "{name}: {which} needs {chosen:.3e} flops, AMD {amd:.3e}");
    }
    // Few steps: AMD (no longer analysed) can need fewer flops, by at most 1.7× measured.
    for (name, steps) in [("gymnast-abc", 16), ("bar-rot90", 8), ("bar-arch", 4)] {
        let (amd, chosen, which, _) = compare(name, steps);
        eprintln!("{name} at {steps} steps: AMD {amd:.3e}, {which} {chosen:.3e}");
        assert!(chosen <= 1.7 * amd, "{name} at {steps} steps: {which} {chosen:.3e} flops, AMD {amd:.3e}");
    }
    // The 35-quad gymnast is wide enough for cuts in space to pay (measured 1.37× fewer
    // flops than AMD at 64 steps).
    let (amd, chosen, which, _) = compare("gymnast-ab", 64);
    assert_eq!(which, "dissection");
    assert!(chosen < 0.8 * amd);
}

/// What the ladder relies on when it keeps the time grid for the levels above one that
/// chose it (without analysing them): the chosen ordering's flops per free frame do not
/// fall as the ladder doubles the steps, on the reference and scale cases.
#[test]
fn flops_per_free_frame_grow_up_the_ladder() {
    for name in ["bar-arch", "gymnast-ab", "gymnast-abc", "bar-rot90", "scale/swirl64"] {
        let per_frame: Vec<f64> = [2, 4, 8, 16, 32, 64]
            .iter()
            .map(|&steps| {
                let p = common::load_case(name);
                let free_frames = (frame_count(p.keys.len(), steps) - p.keys.len()) as f64;
                compare(name, steps).1 / free_frames
            })
            .collect();
        eprintln!("{name}: flops per free frame {per_frame:.3?}");
        for w in per_frame.windows(2) {
            assert!(w[1] >= w[0], "{name}: {per_frame:.3?}");
        }
    }
}

/// What the ladder relies on when the levels above one that chose the time-major ordering
/// (at 4 steps or more) take it without analysing the dissection: the dissection's flops
/// relative to time-major's do not fall as the steps double from 4, on the reference,
/// scale and 3D cases, so time-major keeps winning once it has; and analysing time-major
/// alone gives the same analysis.
#[test]
fn time_major_keeps_winning_up_the_ladder() {
    for name in
        ["bar-arch", "gymnast-ab", "bar-rot90", "scale/swirl64", "../web/demos/3d/vase", "../web/demos/3d/heads"]
    {
        let mut ratios = Vec::new();
        let mut won = false;
        for steps in [4, 8, 16, 32, 64] {
            let (pat, per_frame) = pattern_of(name, steps);
            let sym = SymbolicSparseColMatRef::new_checked(pat.n, pat.n, &pat.col_ptr, None, &pat.row_idx);
            let a = analyse(sym, per_frame, false).unwrap();
            let flops = |which: &str| a.candidates.iter().find(|c| c.0 == which).unwrap().1;
            ratios.push(flops("dissection") / flops("time-major"));
            if won {
                assert_eq!(a.chosen, "time-major", "{name} at {steps} steps: {ratios:.3?}");
                let only = analyse(sym, per_frame, true).unwrap();
                assert_eq!((only.chosen, cholesky_flops(&only.symbolic)), ("time-major", flops("time-major")));
            }
            won |= ladder_keeps_time_major(a.chosen, steps);
        }
        eprintln!("{name}: dissection ÷ time-major flops at 4–64 steps {ratios:.3?}");
        for w in ratios.windows(2) {
            assert!(w[1] >= w[0], "{name}: {ratios:.3?}");
        }
    }
}
