//! The work limit ([`morph_core::solve::budget`]): the estimate of Newton's factor against
//! the exact symbolic analysis at the final step count, and which problems it accepts.
//! Run with `--nocapture` to see the measured table.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use morph_core::energy::{FreeMap, HessianPattern};
use morph_core::path::fixed_coordinates;
use morph_core::solve::budget::{factor_entries, time_grid_bytes, MAX_FACTOR_BYTES};
use morph_core::solve::timegrid::block_factor_entries;
use morph_core::solve::{solve, time_grid_estimate, work_estimate, work_plan, SolveOptions};
use morph_core::{Material, MorphError, Problem};
use std::path::PathBuf;

/// An nx × ny grid of unit quads and a second key sheared by 0.3 per row.
fn grid(nx: usize, ny: usize, steps: usize) -> Problem {
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let quads =
        (0..ny).flat_map(|j| (0..nx).map(move |i| [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)])).collect();
    let k0: Vec<f64> = (0..=ny).flat_map(|j| (0..=nx).flat_map(move |i| [i as f64, j as f64])).collect();
    let k1: Vec<f64> =
        (0..=ny).flat_map(|j| (0..=nx).flat_map(move |i| [i as f64 + 0.3 * j as f64, j as f64])).collect();
    Problem::new(quads, vec![k0, k1], Material::default(), steps, vec![]).unwrap()
}

/// The exact factor entries at `steps` (two keys, different).
fn exact(p: &Problem, steps: usize) -> f64 {
    let frames = steps + 1;
    let is_key: Vec<bool> = (0..frames).map(|f| f % steps == 0).collect();
    let fm = FreeMap::new(p.mesh.n_nodes, 2, frames, &is_key, &fixed_coordinates(&p.mesh, &p.pins));
    factor_entries(&HessianPattern::new(&p.mesh, frames, &fm)).unwrap() as f64
}

/// Exact factor entries on grids (2 keys), measured with this file's `exact`:
///
/// | quads | steps 4 | 8 | 16 | 32 | 64 |
/// |---|---|---|---|---|---|
/// | 24 | 8.97e3 | 4.34e4 | 1.28e5 | 2.98e5 | 6.33e5 |
/// | 200 | 1.13e5 | 7.02e5 | 2.64e6 | 9.06e6 | 2.25e7 |
/// | 1 000 | 7.82e5 | 6.35e6 | 2.37e7 | 9.40e7 | 2.35e8 |
/// | 2 000 | | | | 2.21e8 | 6.95e8 |
///
/// The estimate is an upper bound (banded) when that is under the limit, else the exact
/// count up to the probe size; beyond, a coarser level's count times the square of the
/// free-frame ratio, which must not fall short.
#[test]
fn the_estimate_bounds_the_exact_factor_and_the_extrapolation_errs_large() {
    for (nx, ny, steps) in [(8, 3, 64), (20, 10, 64), (40, 25, 32)] {
        let p = grid(nx, ny, steps);
        let (_, est, _) = work_estimate(&p, steps).unwrap();
        let ex = exact(&p, steps);
        println!("{} quads, {steps} steps: estimate {est:.4e}, exact {ex:.4e}", nx * ny);
        assert!(est >= ex, "{est:e} vs {ex:e}");
    }
    // Above the banded shortcut: exact.
    let p = grid(40, 25, 64);
    assert_eq!(work_estimate(&p, 64).unwrap().1, exact(&p, 64));
    for (nx, ny, coarse, fine) in [(20, 10, 16, 64), (40, 25, 8, 32), (8, 3, 4, 64)] {
        let p = grid(nx, ny, fine);
        let ratio = (fine - 1) as f64 / (coarse - 1) as f64;
        let extrapolated = exact(&p, coarse) * ratio * ratio;
        let ex = exact(&p, fine);
        assert!(extrapolated >= ex, "{} quads {coarse}→{fine}: {extrapolated:e} < {ex:e}", nx * ny);
    }
}

#[test]
fn a_problem_too_large_to_factor_solves_by_multigrid_in_time() {
    // 2 000 quads at 64 steps (the 313 s, 5.7 GB with the direct factor): the
    // factor would not fit, so the levels from 64 steps on take the time grid, which does.
    let p = grid(50, 40, 64);
    assert!(work_estimate(&p, 64).unwrap().2 > MAX_FACTOR_BYTES);
    assert_eq!(work_plan(&p, 64).unwrap(), Some(64));
    let grid_bytes = time_grid_estimate(&p, 64).unwrap();
    assert!(grid_bytes < MAX_FACTOR_BYTES / 4.0, "{grid_bytes:e}");
    // 1 000 quads at 64 steps factor directly.
    assert_eq!(work_plan(&grid(40, 25, 64), 64).unwrap(), None);
}

#[test]
fn a_problem_too_large_for_either_is_refused_with_both_estimates() {
    // 19 701 quads (20 000 nodes, the most a problem may have) at 128 steps: about 12 GiB
    // even by multigrid in time.
    let p = grid(199, 99, 128);
    assert!(time_grid_estimate(&p, 128).unwrap() > MAX_FACTOR_BYTES);
    // Before any work: no iteration reports progress (a timed bound would drift with load).
    let mut reports = 0;
    let e = solve(&p, &SolveOptions::default(), &mut |_| {
        reports += 1;
        true
    })
    .err()
    .unwrap();
    assert!(matches!(&e, MorphError::WorkTooLarge(m) if m.contains("GiB") && m.contains("multigrid in time")), "{e}");
    assert_eq!(e.code(), "work-too-large");
    assert_eq!(reports, 0, "the solve started before it was refused");
    println!("{e}");
}

/// The time grid's estimate, from one segment's pattern at 3 steps, against the same
/// formula on the whole pattern at the final step count: equal, with two and three keys
/// (a fixed key between runs of free frames) and a rest segment (equal keys: no unknowns).
#[test]
fn the_time_grid_estimate_counts_the_whole_pattern() {
    let base = grid(6, 4, 16);
    let shifted: Vec<f64> = base.keys[1].iter().map(|v| v + 0.5).collect();
    let three = Problem::new(
        base.mesh.quads.clone(),
        vec![base.keys[0].clone(), base.keys[1].clone(), shifted],
        Material::default(),
        16,
        vec![],
    )
    .unwrap();
    let rest = Problem::new(
        base.mesh.quads.clone(),
        vec![base.keys[0].clone(), base.keys[0].clone(), base.keys[1].clone()],
        Material::default(),
        16,
        vec![],
    )
    .unwrap();
    for (name, p) in [("two keys", &base), ("three keys", &three), ("a rest segment", &rest)] {
        for steps in [4, 16] {
            let frames = (p.keys.len() - 1) * steps + 1;
            let is_key: Vec<bool> = (0..frames)
                .map(|f| f % steps == 0 || p.keys[f / steps] == p.keys[(f / steps + 1).min(p.keys.len() - 1)])
                .collect();
            let fm = FreeMap::new(p.mesh.n_nodes, 2, frames, &is_key, &fixed_coordinates(&p.mesh, &p.pins));
            let pattern = HessianPattern::new(&p.mesh, frames, &fm);
            let blocks = block_factor_entries(fm.per_frame, &pattern.col_ptr, &pattern.row_idx).unwrap();
            let free = fm.n_free / fm.per_frame;
            let whole = time_grid_bytes(fm.n_free, free, pattern.row_idx.len() as f64, blocks);
            assert_eq!(time_grid_estimate(p, steps).unwrap(), whole, "{name} at {steps} steps");
        }
    }
}

#[test]
fn every_case_and_scale_case_is_accepted() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::cases_dir()).unwrap().map(|e| e.unwrap().path()).collect();
    let scale = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/cases/scale");
    if let Ok(d) = std::fs::read_dir(&scale) {
        files.extend(d.map(|e| e.unwrap().path()));
    }
    let demos = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../web/demos");
    for d in [demos.clone(), demos.join("3d")] {
        files.extend(std::fs::read_dir(d).unwrap().map(|e| e.unwrap().path()));
    }
    let mut n = 0;
    for f in files.iter().filter(|f| f.extension().is_some_and(|e| e == "json")) {
        let Ok(p) = Problem::from_json(&std::fs::read_to_string(f).unwrap()) else { continue };
        let (_, _, bytes) = work_estimate(&p, p.steps).unwrap();
        println!("{}: {:.1} MiB", f.display(), bytes / 1048576.0);
        assert!(bytes < MAX_FACTOR_BYTES, "{}: {bytes:e}", f.display());
        n += 1;
    }
    assert!(n >= 8, "{n} problems checked");
}
