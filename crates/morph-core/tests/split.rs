//! The split factorisation over two threads (`solve::split`): its solves equal faer's
//! factor of the whole Hessian pattern, in double and single precision and with a shift,
//! it finds an indefinite matrix wherever the defect lies, it declines patterns that are
//! not one chain, and Newton with it reaches the same minimum as without.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::load_case;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::LltRef;
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Conj, MatMut, Par};
use morph_core::energy::{FreeMap, Functional, HessianPattern, StepEnergy};
use morph_core::path::{fixed_coordinates, frame_count, linear_path};
use morph_core::solve::newton::{minimize, NewtonSettings, NewtonStats};
use morph_core::solve::objective::Objective;
use morph_core::solve::ordering::{analyse, factorize};
use morph_core::solve::split::Split;
use morph_core::solve::StopReason;
use morph_core::Problem;

/// `name`'s Hessian pattern at `steps` per segment and its free coordinates per frame.
fn pattern_of(p: &Problem, steps: usize) -> (HessianPattern, usize) {
    let frames = frame_count(p.keys.len(), steps);
    let is_key: Vec<bool> = (0..frames).map(|f| f % steps == 0).collect();
    let fm = FreeMap::new(p.mesh.n_nodes, p.mesh.node_dofs(), frames, &is_key, &fixed_coordinates(&p.mesh, &p.pins));
    (HessianPattern::new(&p.mesh, frames, &fm), fm.per_frame)
}

/// Values on `pat`: off-diagonal entries scattered in ±0.2 and diagonals that dominate
/// their rows (positive definite, far from the identity).
fn spd_values(pat: &HessianPattern) -> Vec<f64> {
    let n = pat.n;
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut values: Vec<f64> = (0..pat.row_idx.len()).map(|_| 0.4 * next()).collect();
    let mut row_sum = vec![0.0; n];
    for c in 0..n {
        for k in pat.col_ptr[c] as usize + 1..pat.col_ptr[c + 1] as usize {
            row_sum[c] += values[k].abs();
            row_sum[pat.row_idx[k] as usize] += values[k].abs();
        }
    }
    for c in 0..n {
        values[pat.col_ptr[c] as usize] = 0.05 + row_sum[c] * (1.0 + 0.5 * next().abs());
    }
    values
}

/// faer's solve of the whole matrix (its own analysis of the pattern).
fn faer_solve(pat: &HessianPattern, per_frame: usize, values: &[f64], rhs: &[f64]) -> Vec<f64> {
    let n = pat.n;
    let sym = SymbolicSparseColMatRef::new_checked(n, n, &pat.col_ptr, None, &pat.row_idx);
    let a = analyse(sym, per_frame, false).unwrap();
    let mut mem = MemBuffer::new(StackReq::or(
        a.symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        a.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
    ));
    let mut l = vec![0.0; a.symbolic.len_val()];
    assert!(factorize(&a.symbolic, sym, values, &mut l, &mut mem));
    let mut x = rhs.to_vec();
    LltRef::new(&a.symbolic, &l).solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(&mut x, n, 1),
        Par::Seq,
        MemStack::new(&mut mem),
    );
    x
}

/// Largest |x − y| over the largest |y|.
fn rel_err(x: &[f64], y: &[f64]) -> f64 {
    let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    x.iter().zip(y).fold(0.0f64, |m, (u, v)| m.max((u - v).abs())) / scale
}

fn vase() -> Problem {
    let text = std::fs::read_to_string(common::cases_dir().join("../web/demos/3d/vase.json")).unwrap();
    Problem::from_json(&text).unwrap()
}

#[test]
fn split_solves_equal_the_whole_factors() {
    let mut pinned = load_case("scale/swirl16");
    pinned.pins = vec![0, 3];
    let problems = [
        ("bar-arch at 8 steps (time-major halves)", load_case("bar-arch"), 8, false),
        ("gymnast-ab at 16 steps (dissected halves)", load_case("gymnast-ab"), 16, true),
        ("swirl16 pinned at 7 steps (an odd chain)", pinned, 7, true),
        ("the vase at 8 steps (shell elements)", vase(), 8, false),
    ];
    for (what, p, steps, dissection) in problems {
        let (pat, pf) = pattern_of(&p, steps);
        let values = spd_values(&pat);
        let rhs: Vec<f64> = (0..pat.n).map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0).collect();
        let (mut split, half_flops) = Split::new(&pat, pf, dissection).expect(what);
        assert!(half_flops > 0.0);
        let want = faer_solve(&pat, pf, &values, &rhs);
        assert!(split.factor(&values, 0.0, false), "{what}");
        let mut x = rhs.clone();
        split.apply(&mut x, false);
        assert!(rel_err(&x, &want) <= 1e-12, "{what}: double {:.2e}", rel_err(&x, &want));
        // Solved again from the same factor: the kept forward values do not leak.
        let mut again = rhs.clone();
        split.apply(&mut again, false);
        assert_eq!(again, x, "{what}");
        assert!(split.factor(&values, 0.0, true), "{what}");
        let mut x = rhs.clone();
        split.apply(&mut x, true);
        assert!(rel_err(&x, &want) <= 1e-4, "{what}: single {:.2e}", rel_err(&x, &want));
        // A shift adds to every diagonal, the separator frame's included.
        let shift = 0.7;
        let mut shifted = values.clone();
        for c in 0..pat.n {
            shifted[pat.col_ptr[c] as usize] += shift;
        }
        let want = faer_solve(&pat, pf, &shifted, &rhs);
        for single in [false, true] {
            assert!(split.factor(&values, shift, single), "{what}");
            let mut x = rhs.clone();
            split.apply(&mut x, single);
            let tol = if single { 1e-4 } else { 1e-12 };
            assert!(rel_err(&x, &want) <= tol, "{what}: shifted, single {single}: {:.2e}", rel_err(&x, &want));
        }
    }
}

#[test]
fn an_indefinite_matrix_is_found_in_either_half_and_at_the_cut() {
    let p = load_case("gymnast-ab");
    let steps = 16;
    let (pat, pf) = pattern_of(&p, steps);
    let values = spd_values(&pat);
    let (mut split, _) = Split::new(&pat, pf, true).unwrap();
    // Free frames 1..=15 are slots 0..=14; the cut is slot 7.
    let cut = 7 * pf;
    for (what, c) in [("early half", 3), ("the cut", cut + pf / 2), ("late half", pat.n - 5)] {
        let mut bad = values.clone();
        bad[pat.col_ptr[c] as usize] = -1.0;
        for single in [false, true] {
            assert!(!split.factor(&bad, 0.0, single), "{what}: taken for positive definite");
        }
        // Damped enough, it factors.
        assert!(split.factor(&bad, 10.0, false), "{what}");
    }
    // The cut frame's diagonal scaled by α: the whole is positive definite above some α*,
    // each augmented half already from a smaller α (a half's Schur complement on the cut
    // loses only its own side), so just below α* only the split's dense factor of the
    // combined Schur complement can find it indefinite.
    let sym = SymbolicSparseColMatRef::new_checked(pat.n, pat.n, &pat.col_ptr, None, &pat.row_idx);
    let a = analyse(sym, pf, false).unwrap();
    let mut mem = MemBuffer::new(a.symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
    let mut l = vec![0.0; a.symbolic.len_val()];
    let scaled = |alpha: f64| {
        let mut v = values.clone();
        for c in cut..cut + pf {
            v[pat.col_ptr[c] as usize] *= alpha;
        }
        v
    };
    let mut whole_is_definite = |v: &[f64]| factorize(&a.symbolic, sym, v, &mut l, &mut mem);
    let (mut lo, mut hi) = (0.0, 1.0);
    assert!(whole_is_definite(&scaled(hi)) && !whole_is_definite(&scaled(lo)));
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if whole_is_definite(&scaled(mid)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    for single in [false, true] {
        assert!(split.factor(&scaled(hi * 1.01), 0.0, single), "α* · 1.01, single {single}");
    }
    assert!(!split.factor(&scaled(hi * 0.99), 0.0, false), "α* · 0.99 taken for positive definite");
}

#[test]
fn a_pattern_that_is_not_one_chain_is_declined() {
    // Three keys: the middle key frame breaks the chain in two.
    let (pat, pf) = pattern_of(&load_case("gymnast-abc"), 16);
    assert!(Split::new(&pat, pf, true).is_none());
    // Two steps: one free frame, nothing to split.
    let (pat, pf) = pattern_of(&load_case("bar-arch"), 2);
    assert!(Split::new(&pat, pf, false).is_none());
}

#[test]
fn newton_with_the_split_reaches_the_same_minimum() {
    let p = load_case("scale/swirl16");
    let steps = 16;
    let frames = frame_count(p.keys.len(), steps);
    let is_key: Vec<bool> = (0..frames).map(|f| f % steps == 0).collect();
    let fm = FreeMap::new(p.mesh.n_nodes, p.mesh.node_dofs(), frames, &is_key, &fixed_coordinates(&p.mesh, &p.pins));
    let pattern = HessianPattern::new(&p.mesh, frames, &fm);
    let f = Functional::new(&p.material, p.mesh.kind, StepEnergy::Paper);
    let start = linear_path(&p.keys, steps, p.mesh.node_dofs()).coords;
    let run = |settings: &NewtonSettings| {
        let mut obj = Objective::new(&p.mesh, f, frames, &fm, start.clone());
        let mut stats = NewtonStats::default();
        let out = minimize(&mut obj, &pattern, settings, &mut stats, &mut |_| true, None).unwrap();
        (out, stats, obj.coords)
    };
    let whole = run(&NewtonSettings::default());
    let split = run(&NewtonSettings { threads: 2, split_flops: 0.0, ..Default::default() });
    assert!(!whole.1.split && split.1.split, "the split was not used (or used unasked)");
    // The two factors differ in rounding only, which can tip a damping or line-search
    // decision on the way (23 against 24 iterations measured): the same minimum.
    assert!(whole.0.iterations.abs_diff(split.0.iterations) <= 2, "{:?} {:?}", whole.0, split.0);
    assert_eq!((whole.0.stop, split.0.stop), (StopReason::Converged, StopReason::Converged));
    assert!((whole.0.energy - split.0.energy).abs() <= 1e-12 * whole.0.energy, "{:?} {:?}", whole.0, split.0);
    let moved = whole.2.iter().zip(&split.2).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(moved <= 1e-6, "coordinates differ by {moved:.2e}");
}
