//! The assembled path energy (the paper's and the symmetric step energy): gradient and
//! sparse Hessian vs finite differences on random meshes, translation invariance, rigid
//! motions, scaling with E, the free "linearised rotation" step.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::energy::{energy_gradient, path_energy, FreeMap, Functional, HessianPattern, StepEnergy};
use morph_core::path::{fixed_coordinates, linear_path};
use morph_core::{Material, Mesh};
use proptest::prelude::*;

/// A jittered rows × cols grid of unit quads (CCW), nodes row-major.
fn grid(rows: usize, cols: usize, jitter: &[f64]) -> (Mesh, Vec<f64>) {
    let mut x = Vec::new();
    for r in 0..=rows {
        for c in 0..=cols {
            let i = x.len();
            x.push(c as f64 + 0.2 * jitter[i % jitter.len()]);
            x.push(r as f64 + 0.2 * jitter[(i + 1) % jitter.len()]);
        }
    }
    let id = |r: usize, c: usize| r * (cols + 1) + c;
    let quads = (0..rows)
        .flat_map(|r| (0..cols).map(move |c| [id(r, c), id(r, c + 1), id(r + 1, c + 1), id(r + 1, c)]))
        .collect();
    (Mesh::plane(quads, (rows + 1) * (cols + 1)), x)
}

/// A 4-frame path on a 2×3 grid: key 0 the grid, key 1 a rotated and sheared copy,
/// interior frames the linear blend plus noise.
fn random_path(jitter: &[f64], noise: &[f64], angle: f64) -> (Mesh, Vec<f64>, usize) {
    let (mesh, x0) = grid(2, 3, jitter);
    let (c, s) = (angle.cos(), angle.sin());
    let x1: Vec<f64> = x0
        .chunks(2)
        .flat_map(|p| {
            let (px, py) = (p[0] * 1.1 + 0.2 * p[1], p[1] * 0.9);
            [c * px - s * py + 0.3, s * px + c * py - 0.1]
        })
        .collect();
    let mut path = linear_path(&[x0, x1], 3, 2);
    let m = 2 * mesh.n_nodes;
    for (i, v) in path.coords[m..3 * m].iter_mut().enumerate() {
        *v += 0.05 * noise[i % noise.len()];
    }
    (mesh, path.coords, 4)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn assembled_gradient_and_hessian_match_finite_differences(
        jitter in prop::collection::vec(-1.0f64..1.0, 7..13),
        noise in prop::collection::vec(-1.0f64..1.0, 11..17),
        angle in -1.2f64..1.2,
        symmetric in any::<bool>(),
    ) {
        let (mesh, coords, nf) = random_path(&jitter, &noise, angle);
        let (lam, mu) = Material::new(1.0, 0.25).unwrap().plane_stress_lame();
        let step = if symmetric { StepEnergy::Symmetric } else { StepEnergy::Paper };
        let fun = Functional { lam, mu, step };
        let mask = [true, false, false, true];
        let fm = FreeMap::new(mesh.n_nodes, 2, nf, &mask, &fixed_coordinates(&mesh, &[]));
        let pat = HessianPattern::new(&mesh, nf, &fm);
        let mut g = vec![0.0; fm.n_free];
        let mut vals = vec![0.0; pat.row_idx.len()];
        let e = pat.assemble(&mesh, fun, &coords, &fm, &mut g, &mut vals).unwrap();
        prop_assert!((e - path_energy(&mesh, fun, &coords, nf).unwrap()).abs() < 1e-12 * (1.0 + e));
        // Gradient vs the gradient-only routine and vs central differences.
        let mut full = vec![0.0; coords.len()];
        energy_gradient(&mesh, fun, &coords, nf, &mut full).unwrap();
        let mut x = vec![0.0; fm.n_free];
        fm.gather(&coords, &mut x);
        let h = 1e-6;
        let eval = |x: &[f64]| {
            let mut c = coords.clone();
            fm.scatter(x, &mut c);
            path_energy(&mesh, fun, &c, nf).unwrap()
        };
        let grad_at = |x: &[f64]| {
            let mut c = coords.clone();
            fm.scatter(x, &mut c);
            let mut gg = vec![0.0; fm.n_free];
            let mut vv = vec![0.0; pat.row_idx.len()];
            pat.assemble(&mesh, fun, &c, &fm, &mut gg, &mut vv).unwrap();
            gg
        };
        // Dense Hessian from the lower-triangle CSC.
        let n = fm.n_free;
        let mut dense = vec![0.0; n * n];
        for col in 0..n {
            let range = pat.col_ptr[col] as usize..pat.col_ptr[col + 1] as usize;
            for (&row, &v) in pat.row_idx[range.clone()].iter().zip(&vals[range]) {
                let row = row as usize;
                prop_assert!(row >= col);
                dense[row * n + col] = v;
                dense[col * n + row] = v;
            }
        }
        for i in 0..n {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[i] += h;
            xm[i] -= h;
            let fd = (eval(&xp) - eval(&xm)) / (2.0 * h);
            prop_assert!((fd - g[i]).abs() < 1e-6 * (1.0 + g[i].abs()), "grad {}: {} vs {}", i, fd, g[i]);
            let (gp, gm) = (grad_at(&xp), grad_at(&xm));
            for j in 0..n {
                let fdh = (gp[j] - gm[j]) / (2.0 * h);
                prop_assert!((fdh - dense[j * n + i]).abs() < 1e-5 * (1.0 + fdh.abs()), "hess {},{}: {} vs {}", j, i, fdh, dense[j * n + i]);
            }
        }
        for (c, &i) in fm.free.iter().enumerate() {
            if i != u32::MAX {
                prop_assert!((full[c] - g[i as usize]).abs() < 1e-12 * (1.0 + g[i as usize].abs()));
            }
        }
    }

    #[test]
    fn translating_a_frame_changes_no_energy(
        jitter in prop::collection::vec(-1.0f64..1.0, 7..13),
        noise in prop::collection::vec(-1.0f64..1.0, 11..17),
        t in prop::array::uniform2(-3.0f64..3.0),
        frame in 1usize..3,
    ) {
        let (mesh, mut coords, nf) = random_path(&jitter, &noise, 0.5);
        let (lam, mu) = Material::default().plane_stress_lame();
        let e0 = path_energy(&mesh, Functional::paper(lam, mu), &coords, nf).unwrap();
        let m = 2 * mesh.n_nodes;
        for a in 0..mesh.n_nodes {
            coords[frame * m + 2 * a] += t[0];
            coords[frame * m + 2 * a + 1] += t[1];
        }
        let e1 = path_energy(&mesh, Functional::paper(lam, mu), &coords, nf).unwrap();
        prop_assert!((e0 - e1).abs() < 1e-10 * (1.0 + e0), "{} vs {}", e0, e1);
    }

    #[test]
    fn rigid_translation_costs_nothing_and_e_only_scales(
        jitter in prop::collection::vec(-1.0f64..1.0, 7..13),
        d in prop::array::uniform2(-3.0f64..3.0),
        young in 0.01f64..100.0,
    ) {
        let (mesh, x0) = grid(2, 3, &jitter);
        let x1: Vec<f64> = x0.chunks(2).flat_map(|p| [p[0] + d[0], p[1] + d[1]]).collect();
        let path = linear_path(&[x0.clone(), x1], 5, 2);
        let (lam, mu) = Material::default().plane_stress_lame();
        for step in [StepEnergy::Paper, StepEnergy::Symmetric] {
            let e = path_energy(&mesh, Functional { lam, mu, step }, &path.coords, path.n_frames).unwrap();
            prop_assert!(e.abs() < 1e-20 * (1.0 + d[0] * d[0] + d[1] * d[1]) + 1e-24, "{:?}: U = {}", step, e);
        }
        // A deforming path: U is linear in E.
        let (_, y0) = grid(2, 3, &jitter);
        let y1: Vec<f64> = y0.iter().enumerate().map(|(i, v)| if i % 2 == 0 { 1.5 * v } else { *v }).collect();
        let p2 = linear_path(&[y0, y1], 4, 2);
        let (l1, m1) = Material::new(1.0, 0.3).unwrap().plane_stress_lame();
        let (l2, m2) = Material::new(young, 0.3).unwrap().plane_stress_lame();
        let u1 = path_energy(&mesh, Functional::paper(l1, m1), &p2.coords, p2.n_frames).unwrap();
        let u2 = path_energy(&mesh, Functional::paper(l2, m2), &p2.coords, p2.n_frames).unwrap();
        prop_assert!((u2 - young * u1).abs() < 1e-12 * u2.abs());
    }
}

/// Eq. 8's linear strain leaves the step u = θJ(X − c) (J the 90° rotation) free from the
/// previous frame for any θ: a rotation by atan θ plus a growth by √(1+θ²). Measured from
/// both ends it costs: the grown frame's stiffness sees the step's strain.
#[test]
fn linearised_rotation_is_free_only_under_the_paper_energy() {
    let (mesh, x0) = grid(2, 3, &[0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.0]);
    let c = [1.5, 1.0];
    for theta in [0.1, 0.5, 1.0] {
        let x1: Vec<f64> =
            x0.chunks(2).flat_map(|p| [p[0] - theta * (p[1] - c[1]), p[1] + theta * (p[0] - c[0])]).collect();
        let path = linear_path(&[x0.clone(), x1], 1, 2);
        let (lam, mu) = Material::default().plane_stress_lame();
        let paper = path_energy(&mesh, Functional::paper(lam, mu), &path.coords, 2).unwrap();
        let sym = path_energy(&mesh, Functional { lam, mu, step: StepEnergy::Symmetric }, &path.coords, 2).unwrap();
        assert!(paper.abs() < 1e-12, "θ = {theta}: paper U = {paper}");
        assert!(sym > 1e-3 * theta * theta, "θ = {theta}: symmetric U = {sym}");
    }
}

/// The assembly split at the middle frame ([`HessianPattern::assemble_on`] with two
/// threads, or its halves one after the other without the `threads` feature) adds the
/// same energy, gradient and Hessian as the one pass, entry for entry up to round-off:
/// with the middle key fixed on either side of the split frame, with pinned nodes and
/// both step energies. A half written into the other's range, or a step left out or
/// counted twice, fails it.
#[test]
fn split_assembly_matches_one_pass() {
    let (mesh, x0) = grid(6, 9, &[0.3, -0.7, 0.5, 0.1, -0.2]);
    let rotated = |a: f64, s: f64| -> Vec<f64> {
        x0.chunks(2)
            .flat_map(|p| [s * (a.cos() * p[0] - a.sin() * p[1]), s * (a.sin() * p[0] + a.cos() * p[1])])
            .collect()
    };
    let (lam, mu) = Material::new(1.0, 0.3).unwrap().plane_stress_lame();
    for (steps, key_frame) in [(40, None), (40, Some(20)), (41, Some(20)), (41, Some(21)), (44, Some(23))] {
        let keys: Vec<Vec<f64>> = match key_frame {
            None => vec![x0.clone(), rotated(1.2, 1.1)],
            Some(_) => vec![x0.clone(), rotated(0.7, 0.9), rotated(1.4, 1.2)],
        };
        let per = if key_frame.is_some() { steps / 2 } else { steps };
        let mut path = linear_path(&keys, per, 2);
        let nf = path.n_frames;
        let m = 2 * mesh.n_nodes;
        for (i, v) in path.coords[m..(nf - 1) * m].iter_mut().enumerate() {
            *v += 0.02 * ((i * 7919) % 13) as f64 / 13.0;
        }
        let mut is_key = vec![false; nf];
        is_key[0] = true;
        is_key[nf - 1] = true;
        if key_frame.is_some() {
            is_key[per] = true;
        }
        let fm = FreeMap::new(mesh.n_nodes, 2, nf, &is_key, &fixed_coordinates(&mesh, &[0, 5]));
        let pat = HessianPattern::new(&mesh, nf, &fm);
        assert!((nf - 1) * mesh.quads.len() >= morph_core::energy::THREADED_ELEMENT_STEPS);
        for step in [StepEnergy::Paper, StepEnergy::Symmetric] {
            let fun = Functional { lam, mu, step };
            let (mut g1, mut v1) = (vec![0.0; fm.n_free], vec![0.0; pat.row_idx.len()]);
            let (mut g2, mut v2) = (vec![1.0; fm.n_free], vec![1.0; pat.row_idx.len()]);
            let e1 = pat.assemble_on(&mesh, fun, &path.coords, &fm, &mut g1, &mut v1, 1).unwrap();
            let e2 = pat.assemble_on(&mesh, fun, &path.coords, &fm, &mut g2, &mut v2, 2).unwrap();
            let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale;
            assert!(close(e1, e2, e1), "{steps} steps, key at {key_frame:?}: U {e1} vs {e2}");
            let gs = g1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let vs = v1.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for (i, (a, b)) in g1.iter().zip(&g2).enumerate() {
                assert!(close(*a, *b, gs), "{steps} steps, key at {key_frame:?}: gradient {i}: {a} vs {b}");
            }
            for (i, (a, b)) in v1.iter().zip(&v2).enumerate() {
                assert!(close(*a, *b, vs), "{steps} steps, key at {key_frame:?}: Hessian value {i}: {a} vs {b}");
            }
        }
    }
}
