//! The re-timing of a level's start (`solve::retime`): the time curve, U's derivatives in
//! the frames' times against finite differences, what it does to a twist's start and to a
//! smooth one, and the iterations it saves a twist's ladder.
#![cfg(not(target_arch = "wasm32"))]

mod common;
use common::load_case;
use morph_core::energy::{path_energy, FreeMap, Functional, HessianPattern, StepEnergy};
use morph_core::path::{fixed_coordinates, insert_midpoints, Path};
use morph_core::solve::objective::Objective;
use morph_core::solve::retime::{retime, retime_keeping, time_derivatives, TimeCurve, TimeWork, UNEVEN};
use morph_core::solve::{solve, SolveOptions};
use morph_core::Problem;

#[test]
fn the_time_curve_passes_through_its_frames_with_consistent_derivatives() {
    let (m, steps) = (5, 6);
    // Scattered values: sin of an irrational multiple of the index.
    let knots: Vec<f64> = (0..(steps + 1) * m).map(|i| 0.5 * (2.399_963 * i as f64).sin()).collect();
    let c = TimeCurve::new(&knots, m, steps);
    let mut out = vec![0.0; m];
    for i in 0..=steps {
        c.eval(i as f64, 0, &mut out);
        for k in 0..m {
            assert!((out[k] - knots[i * m + k]).abs() < 1e-15, "C({i}) is not frame {i}");
        }
    }
    // C′ and C″ against central differences, inside steps (C″ jumps at the knots).
    let h = 1e-6;
    let (mut lo, mut hi, mut d) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    for j in 0..20 {
        // Times spread over the curve, none on a knot.
        let s = 0.05 + (steps as f64 - 0.1) * (0.618_034 * j as f64).fract();
        let s = if (s - s.round()).abs() < 2e-6 { s + 1e-3 } else { s };
        for order in [1, 2] {
            c.eval(s - h, order - 1, &mut lo);
            c.eval(s + h, order - 1, &mut hi);
            c.eval(s, order, &mut d);
            for k in 0..m {
                let fd = (hi[k] - lo[k]) / (2.0 * h);
                assert!((fd - d[k]).abs() < 1e-6 * (1.0 + d[k].abs()), "order {order} at s = {s}: {fd} vs {}", d[k]);
            }
        }
    }
}

#[test]
fn unevenness_is_the_largest_ratio_of_consecutive_steps() {
    // One coordinate moving by 1, 1, 3, 1 (ratio 3 either way round), and a still segment.
    let knots = [0.0, 1.0, 2.0, 5.0, 6.0];
    assert!((TimeCurve::new(&knots, 1, 4).unevenness() - 3.0).abs() < 1e-15);
    assert_eq!(TimeCurve::new(&[2.0; 4], 1, 3).unevenness(), 1.0);
}

/// A level of `p` at `steps` per segment: its free map and the start `path` as an objective.
fn level(p: &Problem, path: &Path, steps: usize) -> (FreeMap, Functional, Vec<usize>) {
    let mesh = &p.mesh;
    let is_key: Vec<bool> = (0..path.n_frames).map(|f| f % steps == 0).collect();
    let fixed = fixed_coordinates(mesh, &p.pins);
    let fm = FreeMap::new(mesh.n_nodes, mesh.node_dofs(), path.n_frames, &is_key, &fixed);
    (fm, Functional::new(&p.material, mesh.kind, StepEnergy::Paper), fixed)
}

/// The optimum of `name` at `steps` with cubic midpoints inserted: the next level's start.
fn doubled_start(name: &str, steps: usize) -> (Problem, Path) {
    let p = load_case(name);
    let opts = SolveOptions { steps: Some(steps), ..Default::default() };
    let s = solve(&p, &opts, &mut |_| true).unwrap();
    let start = insert_midpoints(&s.path, p.keys.len());
    (p, start)
}

/// U's derivatives in the frames' times (`time_derivatives`) against central differences of
/// U along the time curve, at `steps` from the doubled optimum of `name` at `steps / 2`.
fn derivatives_match_finite_differences(name: &str, steps: usize) {
    let (p, start) = doubled_start(name, steps / 2);
    let (fm, f, _) = level(&p, &start, steps);
    let mesh = &p.mesh;
    let m = mesh.node_dofs() * mesh.n_nodes;
    let n_frames = start.n_frames;
    let curves = [TimeCurve::new(&start.coords, m, steps)];
    let moving: Vec<bool> = (0..n_frames).map(|f| f % steps != 0).collect();
    // Times off the knots (where C″ jumps), in order.
    let s: Vec<f64> = (0..n_frames).map(|f| if moving[f] { f as f64 + 0.3 - 0.02 * f as f64 } else { 0.0 }).collect();
    let at = |s: &[f64]| {
        let mut coords = start.coords.clone();
        for fr in (0..n_frames).filter(|&fr| moving[fr]) {
            curves[0].eval(s[fr], 0, &mut coords[fr * m..(fr + 1) * m]);
        }
        coords
    };
    let energy = |s: &[f64]| path_energy(mesh, f, &at(s), n_frames).unwrap();
    let pattern = HessianPattern::new(mesh, n_frames, &fm);
    let derivatives = |t: &[f64]| {
        let mut obj = Objective::new(mesh, f, n_frames, &fm, at(t));
        let mut work = TimeWork::new(&obj, &pattern, &p.pins);
        time_derivatives(&mut obj, &pattern, &curves, (steps, t, &moving), &mut work).unwrap()
    };
    let d = derivatives(&s);
    assert!((d.energy - energy(&s)).abs() <= 1e-13 * d.energy);
    let h = 1e-5;
    let bump = |j: usize, by: f64| {
        let mut t = s.clone();
        t[j] += by;
        t
    };
    let scale = d.gradient.iter().fold(0.0f64, |a, g| a.max(g.abs()));
    let hscale = d.diagonal.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for j in (0..n_frames).filter(|&j| moving[j]) {
        let fd = (energy(&bump(j, h)) - energy(&bump(j, -h))) / (2.0 * h);
        assert!((fd - d.gradient[j]).abs() < 1e-6 * scale, "{name}: ∂U/∂s{j}: {fd} vs {}", d.gradient[j]);
        let (gp, gm) = (derivatives(&bump(j, h)).gradient, derivatives(&bump(j, -h)).gradient);
        let fd_diag = (gp[j] - gm[j]) / (2.0 * h);
        assert!((fd_diag - d.diagonal[j]).abs() < 1e-5 * hscale, "{name}: ∂²U/∂s{j}²: {fd_diag} vs {}", d.diagonal[j]);
        if j + 1 < n_frames && moving[j + 1] {
            let fd_up = (gp[j + 1] - gm[j + 1]) / (2.0 * h);
            assert!(
                (fd_up - d.upper[j]).abs() < 1e-5 * hscale,
                "{name}: ∂²U/∂s{j}∂s{}: {fd_up} vs {}",
                j + 1,
                d.upper[j]
            );
        }
    }
}

#[test]
fn time_derivatives_match_finite_differences_of_the_energy() {
    // A 2D twist, and a 3D shell (directors in the path; the gauge moves positions only).
    derivatives_match_finite_differences("scale/swirl16", 8);
    derivatives_match_finite_differences("../web/demos/3d/vase", 4);
}

#[test]
fn a_twists_start_is_re_timed_and_a_smooth_one_is_left_alone() {
    // swirl64 at 64 steps, from its 32-step optimum's cubic midpoints: the snap halved.
    let (p, start) = doubled_start("scale/swirl64", 32);
    let steps = 64;
    let (fm, f, _) = level(&p, &start, steps);
    let m = p.mesh.node_dofs() * p.mesh.n_nodes;
    assert!(TimeCurve::new(&start.coords, m, steps).unevenness() >= UNEVEN);
    let mut obj = Objective::new(&p.mesh, f, start.n_frames, &fm, start.coords.clone());
    let pattern = HessianPattern::new(&p.mesh, start.n_frames, &fm);
    let stats = retime(&mut obj, &pattern, steps, &p.pins).expect("the twist's start is re-timed");
    eprintln!("swirl64 at 64 steps: {stats:?}");
    assert!(stats.iterations > 0);
    assert!(stats.energy_after < 0.9 * stats.energy_before, "{stats:?}");
    let e = path_energy(&p.mesh, f, &obj.coords, start.n_frames).unwrap();
    assert!((e - stats.energy_after).abs() <= 1e-14 * e);
    // Keys stay bit for bit.
    let n_frames = start.n_frames;
    assert_eq!(obj.coords[..m], start.coords[..m]);
    assert_eq!(obj.coords[(n_frames - 1) * m..], start.coords[(n_frames - 1) * m..]);

    // The bar is smooth in time: nothing to re-time, no assembly, the start unchanged.
    let (p, start) = doubled_start("bar-arch", 16);
    let (fm, f, _) = level(&p, &start, 32);
    let mut obj = Objective::new(&p.mesh, f, start.n_frames, &fm, start.coords.clone());
    let pattern = HessianPattern::new(&p.mesh, start.n_frames, &fm);
    assert_eq!(retime(&mut obj, &pattern, 32, &p.pins), None);
    assert_eq!(obj.coords, start.coords);
}

#[test]
fn pins_stay_exactly_where_they_are() {
    // A twist with a pinned corner: the re-timed frames keep the pin bit for bit.
    let (mut p, _) = doubled_start("scale/swirl16", 8);
    p.pins = vec![0];
    let opts = SolveOptions { steps: Some(8), ..Default::default() };
    let s = solve(&p, &opts, &mut |_| true).unwrap();
    let start = insert_midpoints(&s.path, p.keys.len());
    let steps = 16;
    let (fm, f, _) = level(&p, &start, steps);
    let mut obj = Objective::new(&p.mesh, f, start.n_frames, &fm, start.coords.clone());
    let pattern = HessianPattern::new(&p.mesh, start.n_frames, &fm);
    let stats = retime(&mut obj, &pattern, steps, &p.pins).expect("the twist's start is re-timed");
    assert!(stats.iterations > 0, "{stats:?}");
    let m = p.mesh.node_dofs() * p.mesh.n_nodes;
    let nd = p.mesh.node_dofs();
    for fr in 0..start.n_frames {
        assert_eq!(obj.coords[fr * m..fr * m + nd], start.coords[fr * m..fr * m + nd], "frame {fr}");
    }
}

/// The assembly the re-timing keeps for Newton's first iteration is at the path it ended
/// on, value for value what a fresh assembly there gives: handing Newton one from before
/// the last accepted step would start the level from the wrong model.
#[test]
fn the_kept_assembly_is_at_the_final_path() {
    let (p, start) = doubled_start("scale/swirl16", 8);
    let steps = 16;
    let (fm, f, _) = level(&p, &start, steps);
    let mut obj = Objective::new(&p.mesh, f, start.n_frames, &fm, start.coords.clone());
    let pattern = HessianPattern::new(&p.mesh, start.n_frames, &fm);
    let mut kept = None;
    let stats = retime_keeping(&mut obj, &pattern, steps, &p.pins, &mut kept).expect("re-timed");
    assert!(stats.iterations > 1, "{stats:?}");
    let kept = kept.expect("the last assembly was at the final path");
    assert_eq!(kept.x, obj.unknowns());
    let (mut g, mut values) = (vec![0.0; fm.n_free], vec![0.0; pattern.row_idx.len()]);
    let e = obj.hessian(&pattern, &kept.x, &mut g, &mut values).unwrap();
    assert_eq!((kept.energy, &kept.gradient, &kept.values), (e, &g, &values));
}
