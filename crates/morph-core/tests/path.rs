//! The ladder and the solvers on whole problems: methods agree, keys split, pins hold,
//! a 180° rotation does not collapse, odd step counts, honest non-convergence.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::load_case;
use morph_core::energy::StepEnergy;
use morph_core::metrics;
use morph_core::solve::{baseline, ladder, solve, SolveOptions};
use morph_core::solve::{Init, Method, StopReason};
use morph_core::{MorphError, Problem};

fn solve_with(p: &Problem, method: Method, init: Init, steps: usize) -> morph_core::solve::Solution {
    let opts = SolveOptions { method, init, steps: Some(steps), ..Default::default() };
    solve(p, &opts, &mut |_| true).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn ladder_levels() {
    assert_eq!(ladder(64), vec![2, 4, 8, 16, 32, 64]);
    assert_eq!(ladder(65), vec![2, 4, 8, 16, 32, 64, 65]);
    assert_eq!(ladder(5), vec![2, 4, 5]);
    assert_eq!(ladder(2), vec![2]);
    assert_eq!(ladder(1), vec![1]);
}

#[test]
fn newton_lbfgs_and_gradient_agree() {
    let p = load_case("bar-rot90");
    let n = solve_with(&p, Method::Newton, Init::Linear, 4);
    let l = solve_with(&p, Method::Lbfgs, Init::Linear, 4);
    let mut go = SolveOptions { method: Method::Gradient, steps: Some(4), ..Default::default() };
    go.first_order.max_iterations = 5000;
    let g = solve(&p, &go, &mut |_| true).unwrap();
    assert!(n.report.converged && l.report.converged);
    assert!(rel(l.energy, n.energy) < 1e-9, "lbfgs {} vs newton {}", l.energy, n.energy);
    if g.report.converged {
        assert!(rel(g.energy, n.energy) < 1e-7, "gradient {} vs newton {}", g.energy, n.energy);
    } else {
        // It may stop on its iteration limit, but never above where it started.
        assert!(g.energy >= n.energy * (1.0 - 1e-12));
    }
    // The first-order methods need far more iterations: that is the point.
    let its = |s: &morph_core::solve::Solution| s.report.levels.iter().map(|l| l.iterations).sum::<usize>();
    assert!(its(&l) > its(&n));
}

#[test]
fn three_keys_split_into_two_segments() {
    let p = load_case("gymnast-abc");
    // The default stop test bounds the energy gap (1e-13·U), which leaves frames along
    // soft directions about 1e-7 apart between two converged solves: solve to round-off
    // so that the frames themselves can be compared.
    let mut opts = SolveOptions { steps: Some(8), ..Default::default() };
    opts.newton.rtol = 1e-20;
    let whole = solve(&p, &opts, &mut |_| true).unwrap();
    assert!(whole.report.converged);
    let mut seg_energy = 0.0;
    for k in 0..2 {
        let mut q = p.clone();
        q.keys = vec![p.keys[k].clone(), p.keys[k + 1].clone()];
        let s = solve(&q, &opts, &mut |_| true).unwrap();
        assert!(s.report.converged);
        seg_energy += s.energy;
        // Same frames too (up to the gauge, which both fix the same way).
        for f in 0..=8 {
            let a = whole.path.frame(8 * k + f);
            let b = s.path.frame(f);
            let d = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
            assert!(d < 1e-10, "segment {k} frame {f}: {d}");
        }
    }
    assert!(rel(whole.energy, seg_energy) < 1e-10, "{} vs {}", whole.energy, seg_energy);
    assert_eq!(whole.path.frame(8), &p.keys[1][..]);
    assert_eq!(whole.path.frame(16), &p.keys[2][..]);
}

/// The bar rotated rigidly by 180° about its centre.
fn bar_rot180() -> Problem {
    let mut p = load_case("bar-rot90");
    let src = p.keys[0].clone();
    let n = src.len() / 2;
    let (cx, cy) =
        (src.iter().step_by(2).sum::<f64>() / n as f64, src.iter().skip(1).step_by(2).sum::<f64>() / n as f64);
    p.keys[1] = src.chunks(2).flat_map(|q| [2.0 * cx - q[0], 2.0 * cy - q[1]]).collect();
    p
}

#[test]
fn rotation_by_180_degrees_stays_rigid_with_arap() {
    let p = bar_rot180();
    let s = solve_with(&p, Method::Newton, Init::Arap, 64);
    assert!(s.report.converged);
    let m = metrics::compute(&p, StepEnergy::Paper, &s.path);
    assert_eq!(m.inverted_count, 0);
    assert!(m.worst_area_change < 0.05, "worst area change {}", m.worst_area_change);
    // The near-rigid optimum, about 1.9e-3 (the collapsed ladder gives ~1.23).
    assert!(s.energy < 5e-3, "U = {}", s.energy);
    // The linear start collapses at the middle frame; `linear` falls back to ARAP and says so.
    let l = solve_with(&p, Method::Newton, Init::Linear, 64);
    assert_eq!(l.report.init, Init::Arap);
    assert!(!l.report.notes.is_empty());
    assert!(rel(l.energy, s.energy) < 1e-9);
}

#[test]
fn pinned_nodes_move_linearly() {
    let mut p = load_case("bar-arch");
    p.pins = vec![0, 23];
    let s = solve_with(&p, Method::Newton, Init::Linear, 16);
    assert!(s.report.converged);
    for f in 0..s.path.n_frames {
        let t = f as f64 / 16.0;
        for &a in &p.pins {
            for d in 0..2 {
                let want = (1.0 - t) * p.keys[0][2 * a + d] + t * p.keys[1][2 * a + d];
                assert!((s.path.frame(f)[2 * a + d] - want).abs() < 1e-12);
            }
        }
    }
    let free = solve_with(&load_case("bar-arch"), Method::Newton, Init::Linear, 16);
    assert!(s.energy >= free.energy * (1.0 - 1e-12), "a constraint cannot lower the optimum");
}

#[test]
fn gauge_centroids_follow_the_linear_blend() {
    let p = load_case("gymnast-ab");
    let s = solve_with(&p, Method::Newton, Init::Linear, 8);
    let c = |x: &[f64]| {
        let n = x.len() / 2;
        [x.iter().step_by(2).sum::<f64>() / n as f64, x.iter().skip(1).step_by(2).sum::<f64>() / n as f64]
    };
    let (c0, c1) = (c(&p.keys[0]), c(&p.keys[1]));
    for f in 0..=8 {
        let t = f as f64 / 8.0;
        let cf = c(s.path.frame(f));
        for d in 0..2 {
            assert!((cf[d] - ((1.0 - t) * c0[d] + t * c1[d])).abs() < 1e-12);
        }
    }
}

#[test]
fn odd_step_counts_resample_the_last_level() {
    let p = load_case("bar-rot90");
    let s = solve_with(&p, Method::Newton, Init::Linear, 5);
    assert_eq!(s.path.n_frames, 6);
    assert_eq!(s.report.levels.iter().map(|l| l.steps).collect::<Vec<_>>(), vec![2, 4, 5]);
    assert!(s.report.converged);
    let one = solve_with(&p, Method::Newton, Init::Linear, 1);
    assert_eq!(one.path.n_frames, 2);
    assert_eq!(one.report.levels[0].stop, StopReason::NoUnknowns);
}

#[test]
fn non_convergence_is_reported_with_a_finite_best_path() {
    let p = load_case("bar-arch");
    let mut opts = SolveOptions { steps: Some(8), ..Default::default() };
    opts.newton.max_iterations = 1;
    let s = solve(&p, &opts, &mut |_| true).unwrap();
    assert!(!s.report.converged);
    assert!(s.report.levels.iter().any(|l| l.stop == StopReason::MaxIterations));
    assert!(s.energy.is_finite() && s.path.coords.iter().all(|v| v.is_finite()));
    let lin = baseline(&p, Init::Linear, Some(8)).unwrap();
    assert!(s.energy < lin.energy);
}

#[test]
fn cancel_from_progress() {
    let p = load_case("gymnast-ab");
    let mut calls = 0;
    let r = solve(&p, &SolveOptions::default(), &mut |_| {
        calls += 1;
        calls < 3
    });
    assert_eq!(r.unwrap_err(), MorphError::Cancelled);
}

#[test]
fn baselines_and_optimum_are_ordered() {
    let p = load_case("bar-arch");
    let opt = solve_with(&p, Method::Newton, Init::Linear, 16);
    let lin = baseline(&p, Init::Linear, Some(16)).unwrap();
    let arap = baseline(&p, Init::Arap, Some(16)).unwrap();
    assert!(opt.energy <= arap.energy && arap.energy < lin.energy);
    assert!(rel(arap.energy, opt.energy) < 0.1, "ARAP within a few per cent: {} vs {}", arap.energy, opt.energy);
    // The optimum keeps the bar's width; the linear blend squeezes it.
    let ml = metrics::compute(&p, StepEnergy::Paper, &lin.path);
    let mo = metrics::compute(&p, StepEnergy::Paper, &opt.path);
    assert!(mo.worst_area_change < ml.worst_area_change);
}

/// The bar rotated rigidly by `deg` degrees about its centre.
fn bar_rotated(deg: f64) -> Problem {
    let mut p = load_case("bar-rot90");
    let src = p.keys[0].clone();
    let n = (src.len() / 2) as f64;
    let cx = src.iter().step_by(2).sum::<f64>() / n;
    let cy = src.iter().skip(1).step_by(2).sum::<f64>() / n;
    let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
    p.keys[1] = src
        .chunks(2)
        .flat_map(|q| [cx + c * (q[0] - cx) - s * (q[1] - cy), cy + s * (q[0] - cx) + c * (q[1] - cy)])
        .collect();
    p
}

#[test]
fn near_half_turns_find_the_near_rigid_path_by_default() {
    for deg in [170.0, 178.0, 179.9] {
        let p = bar_rotated(deg);
        let s = solve(&p, &SolveOptions::default(), &mut |_| true).unwrap();
        assert!(s.report.converged, "{deg}°: {:?}", s.report);
        let m = metrics::compute(&p, StepEnergy::Paper, &s.path);
        assert_eq!(m.inverted_count, 0, "{deg}°");
        assert!(s.energy < 5e-3, "{deg}°: U = {} ({:?})", s.energy, s.report.notes);
        let arap = solve_with(&p, Method::Newton, Init::Arap, 64);
        assert!(s.energy <= arap.energy * (1.0 + 1e-9), "{deg}°: {} vs ARAP-started {}", s.energy, arap.energy);
    }
}

#[test]
fn warm_start_from_the_optimum_is_already_converged() {
    let p = load_case("gymnast-ab");
    let cold = solve_with(&p, Method::Newton, Init::Linear, 16);
    let opts = SolveOptions { steps: Some(16), start: Some(cold.path.clone()), ..Default::default() };
    let warm = solve(&p, &opts, &mut |_| true).unwrap();
    assert_eq!(warm.report.init, Init::Given);
    assert_eq!(warm.report.levels.len(), 1);
    assert!(warm.report.levels[0].iterations <= 1, "{:?}", warm.report.levels);
    assert!(rel(warm.energy, cold.energy) < 1e-12);
    // A perturbed start (a dragged node) converges back to the same optimum.
    let mut start = cold.path.clone();
    for f in 1..16 {
        start.frame_mut(f)[10] += 0.05;
    }
    let opts = SolveOptions { steps: Some(16), start: Some(start), ..Default::default() };
    let again = solve(&p, &opts, &mut |_| true).unwrap();
    assert!(again.report.converged);
    assert!(rel(again.energy, cold.energy) < 1e-10);
    // A start with the wrong frame count is a named error.
    let opts = SolveOptions { steps: Some(8), start: Some(cold.path), ..Default::default() };
    assert!(matches!(solve(&p, &opts, &mut |_| true), Err(MorphError::BadOption(_))));
}

/// A key moved since the start was solved (an editor drag): the start blends the move into
/// the segment's frames, and Newton needs as few iterations as for a small perturbation
/// (with the key frame alone reset, the jump there took 7 on this drag).
#[test]
fn warm_start_blends_a_moved_key_into_its_segment() {
    let p = load_case("gymnast-ab");
    let cold = solve_with(&p, Method::Newton, Init::Linear, 16);
    let mut dragged = p.clone();
    let width = {
        let xs: Vec<f64> = p.keys[1].iter().step_by(2).copied().collect();
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - xs.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    dragged.keys[1][20] += 0.02 * width;
    dragged.keys[1][21] += 0.02 * width;
    let opts = SolveOptions { steps: Some(16), start: Some(cold.path.clone()), ..Default::default() };
    let warm = solve(&dragged, &opts, &mut |_| true).unwrap();
    let fresh = solve_with(&dragged, Method::Newton, Init::Linear, 16);
    assert!(warm.report.converged);
    assert!(rel(warm.energy, fresh.energy) < 1e-10, "{} vs {}", warm.energy, fresh.energy);
    assert!(warm.report.levels[0].iterations <= 3, "{:?}", warm.report.levels);
}

/// A warm-started re-solve (an editor drag) starts from the factor the solve before it
/// left for the same pattern, as its CG preconditioner: the second move of a drag needs
/// fewer factorisations than the same move solved in a fresh thread (nothing kept), and
/// reaches the same optimum. A cold solve does not: it is the same whatever ran before it.
#[test]
fn a_drag_starts_from_the_last_factor_and_a_cold_solve_does_not() {
    let p = load_case("gymnast-ab");
    let cold = solve_with(&p, Method::Newton, Init::Linear, 16);
    let xs: Vec<f64> = p.keys[1].iter().step_by(2).copied().collect();
    let width = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - xs.iter().cloned().fold(f64::INFINITY, f64::min);
    // Two moves of `examples/drag.rs`: node 40 (the farthest from the centroid) by 0.5 %
    // of the key's width in x and y each.
    let moved = |p: &Problem| {
        let mut q = p.clone();
        q.keys[1][80] += 0.005 * width;
        q.keys[1][81] += 0.005 * width;
        q
    };
    let warm = |p: &Problem, start: &morph_core::Path| {
        let opts = SolveOptions { steps: Some(16), start: Some(start.clone()), ..Default::default() };
        solve(p, &opts, &mut |_| true).unwrap()
    };
    let (first, second) = (moved(&p), moved(&moved(&p)));
    let move1 = warm(&first, &cold.path);
    let move2 = warm(&second, &move1.path);
    let nothing_kept = {
        let (second, start) = (second.clone(), move1.path.clone());
        std::thread::spawn(move || warm(&second, &start)).join().unwrap()
    };
    assert!(move2.report.converged && nothing_kept.report.converged);
    let (kept, fresh) = (&move2.report.levels[0], &nothing_kept.report.levels[0]);
    assert!(kept.factorizations < fresh.factorizations, "{kept:?} vs {fresh:?}");
    let cold_drag = solve_with(&second, Method::Newton, Init::Linear, 16);
    assert!(rel(move2.energy, cold_drag.energy) < 1e-10, "{} vs {}", move2.energy, cold_drag.energy);
    assert!(rel(nothing_kept.energy, cold_drag.energy) < 1e-10);
    let again = solve_with(&p, Method::Newton, Init::Linear, 16);
    assert_eq!(again.energy, cold.energy);
    let work = |s: &morph_core::solve::Solution| {
        s.report.levels.iter().map(|l| (l.factorizations, l.cg_iterations)).collect::<Vec<_>>()
    };
    assert_eq!(work(&again), work(&cold));
}

#[test]
fn equal_keys_rest_and_repeated_keys_split() {
    let p = load_case("gymnast-abc");
    let mut rest = p.clone();
    rest.keys = vec![p.keys[0].clone(), p.keys[0].clone()];
    let s = solve_with(&rest, Method::Newton, Init::Linear, 64);
    assert!(s.report.converged && s.energy == 0.0);
    assert!((0..s.path.n_frames).all(|f| s.path.frame(f) == &p.keys[0][..]));
    // A → B → B costs what A → B does, and converges.
    let mut abb = p.clone();
    abb.keys = vec![p.keys[0].clone(), p.keys[1].clone(), p.keys[1].clone()];
    let mut ab = p.clone();
    ab.keys = vec![p.keys[0].clone(), p.keys[1].clone()];
    let (s3, s2) =
        (solve_with(&abb, Method::Newton, Init::Linear, 16), solve_with(&ab, Method::Newton, Init::Linear, 16));
    assert!(s3.report.converged);
    assert!(rel(s3.energy, s2.energy) < 1e-12, "{} vs {}", s3.energy, s2.energy);
}

/// `p` with key 1 replaced by key 0 moved rigidly: rotated by `deg` about the origin and
/// shifted by `t` (positions only; a shell's directors are rotated too).
fn rigid_copy(p: &Problem, deg: f64, t: [f64; 3]) -> Problem {
    let (nd, dim) = (p.mesh.node_dofs(), p.mesh.kind.dim());
    let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
    let mut q = p.clone();
    q.keys.truncate(2);
    q.keys[1] = p.keys[0].clone();
    for node in q.keys[1].chunks_mut(nd) {
        for (off, shift) in [(0, true), (3, false)] {
            if off + dim > nd {
                continue;
            }
            let (x, y) = (node[off], node[off + 1]);
            node[off] = c * x - s * y;
            node[off + 1] = s * x + c * y;
            if shift {
                for d in 0..dim {
                    node[off + d] += t[d];
                }
            }
        }
    }
    q
}

#[test]
fn rigid_motions_converge_in_a_few_iterations_with_every_frame() {
    let bar = load_case("bar-arch");
    let vase =
        Problem::from_json(&std::fs::read_to_string(common::cases_dir().join("../web/demos/3d/vase.json")).unwrap())
            .unwrap();
    let cases = [
        ("bar translated", rigid_copy(&bar, 0.0, [3.0, 1.0, 0.0]), 16),
        ("bar translated far", rigid_copy(&bar, 0.0, [4e4, -2e4, 0.0]), 16),
        ("bar identical keys", rigid_copy(&bar, 0.0, [0.0; 3]), 16),
        ("vase translated", rigid_copy(&vase, 0.0, [0.5, -1.0, 2.0]), 16),
    ];
    for (name, p, steps) in cases {
        for step in [StepEnergy::Paper, StepEnergy::Symmetric] {
            let opts = SolveOptions { steps: Some(steps), energy: Some(step), ..Default::default() };
            let s = solve(&p, &opts, &mut |_| true).unwrap();
            let scale = morph_core::solve::MorphScale::of(&p).energy.max(p.material.young);
            assert!(s.report.converged, "{name} {step:?}: {:?}", s.report);
            assert_eq!(s.path.n_frames, steps + 1, "{name} {step:?}");
            assert_eq!(s.report.init, Init::Linear, "{name} {step:?}: no fallback needed: {:?}", s.report.notes);
            assert!(s.energy.abs() < 1e-12 * scale, "{name} {step:?}: U = {} (scale {scale})", s.energy);
            for l in &s.report.levels {
                assert!(l.iterations <= 3, "{name} {step:?}: {} iterations at {} steps", l.iterations, l.steps);
            }
        }
    }
}

#[test]
fn a_single_translated_quad_converges() {
    // ../shared/cases/hostile/translation-no-converge.json: 200 Newton iterations per level
    // and "did not converge" before the zero-energy test.
    let p = Problem::from_json(
        r#"{"format": "actual-morph/problem", "version": 1, "quads": [[0, 1, 3, 2]],
            "keys": [[[0, 0], [1, 0], [0, 1], [1, 1]], [[3, 1], [4, 1], [3, 2], [4, 2]]], "steps": 8}"#,
    )
    .unwrap();
    let s = solve(&p, &SolveOptions::default(), &mut |_| true).unwrap();
    assert!(s.report.converged && s.path.n_frames == 9, "{:?}", s.report);
    assert!(s.energy < 1e-24, "U = {}", s.energy);
}

/// The solve works in units of the problem's size and stiffness (exact powers of two), so
/// a tiny, huge or very stiff copy of a case takes the same iterations and its U scales
/// exactly: U ∝ E·length² in the plane.
#[test]
fn units_do_not_change_the_solve() {
    let bar = load_case("bar-arch");
    let base = solve(&bar, &SolveOptions { steps: Some(16), ..Default::default() }, &mut |_| true).unwrap();
    for (length, young) in [(1e-100, 1.0), (2f64.powi(-300), 1.0), (1e25, 1.0), (1.0, 1e300), (1e-50, 1e-200)] {
        let mut p = bar.clone();
        p.keys.iter_mut().flatten().for_each(|c| *c *= length);
        p.material.young = young;
        let s = solve(&p, &SolveOptions { steps: Some(16), ..Default::default() }, &mut |_| true).unwrap();
        let what = format!("length {length:e}, E {young:e}");
        assert!(s.report.converged, "{what}: {:?}", s.report);
        let expect = base.energy * young * length * length;
        assert!(rel(s.energy, expect) < 1e-9, "{what}: U = {:e}, expected {expect:e}", s.energy);
        assert!(s.report.levels.iter().all(|l| l.gradient_norm.is_finite() && l.energy.is_finite()), "{what}");
        let its: Vec<usize> = s.report.levels.iter().map(|l| l.iterations).collect();
        let base_its: Vec<usize> = base.report.levels.iter().map(|l| l.iterations).collect();
        assert_eq!(its, base_its, "{what}");
        let worst =
            s.path.coords.iter().zip(&base.path.coords).map(|(a, b)| (a / length - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{what}: path differs by {worst}");
    }
}

#[test]
fn near_collapse_is_reported_and_area_change_is_against_the_keys_blend() {
    // The linear blend of a half turn passes through a point: flagged.
    let p = bar_rot180();
    let lin = baseline(&p, Init::Linear, Some(16)).unwrap();
    assert!(lin.report.smallest_area_ratio < 0.1, "{}", lin.report.smallest_area_ratio);
    assert!(lin.report.notes.iter().any(|n| n.starts_with("near collapse: in frame 8 ")), "{:?}", lin.report.notes);
    let opt = solve_with(&p, Method::Newton, Init::Arap, 16);
    assert!(opt.report.smallest_area_ratio > 0.9 && !opt.report.notes.iter().any(|n| n.contains("collapse")));
    // A uniform growth by 2: every frame's areas follow the blend of the keys' areas, so
    // the linear blend's area change is small (it would be 300 % against key A).
    let mut g = load_case("bar-arch");
    g.keys[1] = g.keys[0].iter().map(|c| 2.0 * c).collect();
    let m = metrics::compute(&g, StepEnergy::Paper, &baseline(&g, Init::Linear, Some(8)).unwrap().path);
    assert!(m.worst_area_change < 0.15, "{}", m.worst_area_change);
    assert!((m.area_change[8 * m.n_quads] - 0.0).abs() < 1e-12, "zero at the target key");
    assert!((m.min_area_ratio[8] - 4.0).abs() < 1e-9, "against key A: 4× the area at the end");
}
