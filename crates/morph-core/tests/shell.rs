//! The shell element (Eq. 10–11): rigid motions cost nothing to first order, uniform
//! stretches cost what 3D elasticity says, exact gradient and Hessian against finite
//! differences (element and assembled), the 3D problem file, and a 3D solve.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::element::ElementKind;
use morph_core::energy::{energy_gradient, path_energy, FreeMap, Functional, HessianPattern, StepEnergy};
use morph_core::path::{fixed_coordinates, linear_path};
use morph_core::shell::element::{min_gauss_det, step_energy, step_energy_derivatives, step_energy_gradient, volume};
use morph_core::solve::{solve, SolveOptions};
use morph_core::{Material, Mesh, MorphError, Problem};
use proptest::prelude::*;

/// A flat square shell [0, l]² in z = 0, half-thickness h (directors +z), CCW from +z.
fn plate(l: f64, h: f64) -> [f64; 24] {
    let mut x = [0.0; 24];
    for (a, [px, py]) in [[0.0, 0.0], [l, 0.0], [l, l], [0.0, l]].into_iter().enumerate() {
        x[6 * a..6 * a + 6].copy_from_slice(&[px, py, 0.0, 0.0, 0.0, h]);
    }
    x
}

/// A random non-degenerate curved shell element: a jittered square on a bumpy surface
/// with tilted directors.
fn random_element(j: &[f64]) -> [f64; 24] {
    let mut x = [0.0; 24];
    for (a, [px, py]) in [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].into_iter().enumerate() {
        let r = |k: usize| j[(6 * a + k) % j.len()];
        x[6 * a..6 * a + 6].copy_from_slice(&[
            px + 0.2 * r(0),
            py + 0.2 * r(1),
            0.3 * r(2),
            0.03 * r(3),
            0.03 * r(4),
            0.1 + 0.03 * r(5),
        ]);
    }
    x
}

fn rotate(x: &[f64; 24], axis: [f64; 3], theta: f64) -> [f64; 24] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let k = axis.map(|v| v / n);
    let (c, s) = (theta.cos(), theta.sin());
    let rot = |v: &[f64]| {
        let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
        let cr = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
        [0, 1, 2].map(|i| v[i] * c + cr[i] * s + k[i] * kv * (1.0 - c))
    };
    let mut out = [0.0; 24];
    for a in 0..4 {
        out[6 * a..6 * a + 3].copy_from_slice(&rot(&x[6 * a..6 * a + 3]));
        out[6 * a + 3..6 * a + 6].copy_from_slice(&rot(&x[6 * a + 3..6 * a + 6]));
    }
    out
}

#[test]
fn a_translation_costs_nothing_and_a_rotation_only_to_fourth_order() {
    let (lam, mu) = Material::new(1.0, 0.3).unwrap().lame_3d();
    let x = random_element(&[0.3, -0.7, 0.1, 0.9, -0.2, 0.5, -0.4]);
    let mut moved = x;
    for a in 0..4 {
        moved[6 * a] += 0.7;
        moved[6 * a + 1] -= 1.3;
        moved[6 * a + 2] += 0.4;
    }
    assert!(step_energy(&x, &moved, lam, mu).unwrap().abs() < 1e-24);
    // A rigid rotation by θ has strain sym(R − I) = O(θ²): the energy is O(θ⁴).
    let e1 = step_energy(&x, &rotate(&x, [0.3, -1.0, 0.5], 1e-2), lam, mu).unwrap();
    let e2 = step_energy(&x, &rotate(&x, [0.3, -1.0, 0.5], 2e-2), lam, mu).unwrap();
    assert!(e1 > 0.0 && (e2 / e1 - 16.0).abs() < 0.05, "e1 {e1}, e2 {e2}");
    // A stretch of the same size costs O(θ²) — far more.
    let mut stretched = x;
    for a in 0..4 {
        stretched[6 * a] *= 1.01;
    }
    assert!(step_energy(&x, &stretched, lam, mu).unwrap() > 1e3 * e1);
    // First order: at u = 0 the gradient vanishes, so no direction (rotations included)
    // costs energy to first order.
    let mut gr = [0.0; 48];
    step_energy_gradient(&x, &x, lam, mu, &mut gr).unwrap();
    assert!(gr.iter().all(|v| v.abs() < 1e-14), "the gradient at u = 0 is zero");
}

#[test]
fn uniform_stretches_cost_the_3d_formula() {
    let m = Material::new(2.5, 0.3).unwrap();
    let (lam, mu) = m.lame_3d();
    let (l, h, eps) = (2.0, 0.05, 1e-3);
    let x = plate(l, h);
    let v = l * l * 2.0 * h;
    assert!((volume(&x) - v).abs() < 1e-12);
    let mut cases: Vec<([f64; 24], f64)> = Vec::new();
    // Uniaxial strain along x: (λ + 2μ) ε² V.
    let mut sx = x;
    for a in 0..4 {
        sx[6 * a] *= 1.0 + eps;
    }
    cases.push((sx, (lam + 2.0 * mu) * eps * eps * v));
    // Equal biaxial in the plane: tr = 2ε, ε:ε = 2ε² → (4λ + 4μ) ε² V.
    let mut sb = sx;
    for a in 0..4 {
        sb[6 * a + 1] *= 1.0 + eps;
    }
    cases.push((sb, (4.0 * lam + 4.0 * mu) * eps * eps * v));
    // Through the thickness (the directors grow): (λ + 2μ) ε² V.
    let mut sz = x;
    for a in 0..4 {
        sz[6 * a + 5] *= 1.0 + eps;
    }
    cases.push((sz, (lam + 2.0 * mu) * eps * eps * v));
    // In-plane shear γ: ε_xy = γ/2, ε:ε = γ²/2 → μ γ² V.
    let mut ss = x;
    for a in 0..4 {
        ss[6 * a] += eps * ss[6 * a + 1];
    }
    cases.push((ss, mu * eps * eps * v));
    for (i, (y, want)) in cases.iter().enumerate() {
        let got = step_energy(&x, y, lam, mu).unwrap();
        assert!((got / want - 1.0).abs() < 1e-9, "case {i}: {got} vs {want}");
    }
}

#[test]
fn an_inverted_reference_has_no_stiffness() {
    let (lam, mu) = Material::default().lame_3d();
    let mut x = plate(1.0, 0.1);
    for a in 0..4 {
        x[6 * a + 5] = -0.1;
    }
    assert!(min_gauss_det(&x) < 0.0);
    assert!(step_energy(&x, &plate(1.0, 0.1), lam, mu).is_none());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn element_gradient_and_hessian_match_finite_differences(
        j in prop::collection::vec(-1.0f64..1.0, 24),
        k in prop::collection::vec(-1.0f64..1.0, 24),
        nu in -0.5f64..0.45,
    ) {
        let (lam, mu) = Material::new(1.3, nu).unwrap().lame_3d();
        let xp = random_element(&j);
        prop_assume!(min_gauss_det(&xp) > 1e-3);
        let xc: Vec<f64> = xp.iter().zip(&k).map(|(a, b)| a + 0.1 * b).collect();
        let mut g = [0.0; 48];
        let mut hs = vec![0.0; 48 * 48];
        let e = step_energy_derivatives(&xp, &xc, lam, mu, &mut g, &mut hs).unwrap();
        let mut g2 = [0.0; 48];
        let e2 = step_energy_gradient(&xp, &xc, lam, mu, &mut g2).unwrap();
        prop_assert!((e - e2).abs() <= 1e-12 * e.abs().max(1e-12));
        prop_assert!((e - step_energy(&xp, &xc, lam, mu).unwrap()).abs() <= 1e-12 * e.abs().max(1e-12));
        let v: Vec<f64> = xp.iter().chain(&xc).copied().collect();
        let split = |v: &[f64]| (v[..24].to_vec(), v[24..].to_vec());
        let hstep = 1e-6;
        let gscale = g.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-8);
        let hscale = hs.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-8);
        for i in 0..48 {
            let (mut a, mut b) = (v.clone(), v.clone());
            a[i] += hstep;
            b[i] -= hstep;
            let ((ap, ac), (bp, bc)) = (split(&a), split(&b));
            let fd = (step_energy(&ap, &ac, lam, mu).unwrap() - step_energy(&bp, &bc, lam, mu).unwrap()) / (2.0 * hstep);
            prop_assert!((fd - g[i]).abs() < 1e-6 * gscale, "grad {i}: fd {fd} vs {}", g[i]);
            prop_assert!((g2[i] - g[i]).abs() < 1e-12 * gscale);
            let (mut ga, mut gb) = ([0.0; 48], [0.0; 48]);
            step_energy_gradient(&ap, &ac, lam, mu, &mut ga).unwrap();
            step_energy_gradient(&bp, &bc, lam, mu, &mut gb).unwrap();
            for c in 0..48 {
                let fdh = (ga[c] - gb[c]) / (2.0 * hstep);
                prop_assert!((fdh - hs[i * 48 + c]).abs() < 1e-5 * hscale, "hess {i},{c}: fd {fdh} vs {}", hs[i * 48 + c]);
                prop_assert!((hs[i * 48 + c] - hs[c * 48 + i]).abs() < 1e-12 * hscale);
            }
        }
    }
}

/// A 2×2 shell patch on a saddle, CCW from +z, directors from the default rule.
fn saddle(rows: usize, cols: usize, twist: f64) -> (Mesh, Vec<f64>) {
    let id = |r: usize, c: usize| r * (cols + 1) + c;
    let quads: Vec<[usize; 4]> = (0..rows)
        .flat_map(|r| (0..cols).map(move |c| [id(r, c), id(r, c + 1), id(r + 1, c + 1), id(r + 1, c)]))
        .collect();
    let mut pos = Vec::new();
    for r in 0..=rows {
        for c in 0..=cols {
            let (x, y) = (c as f64, r as f64);
            pos.extend_from_slice(&[x, y, twist * (x - 1.0) * (y - 1.0)]);
        }
    }
    let d = morph_core::shell::default_directors(&quads, &pos, 0.08);
    let x = pos.chunks(3).zip(d.chunks(3)).flat_map(|(p, q)| [p, q].concat()).collect();
    let n = (rows + 1) * (cols + 1);
    (Mesh::shell(quads, n), x)
}

#[test]
fn assembled_shell_gradient_and_hessian_match_finite_differences() {
    for step in [StepEnergy::Paper, StepEnergy::Symmetric] {
        shell_derivatives_match(step);
    }
}

fn shell_derivatives_match(step: StepEnergy) {
    let (mesh, x0) = saddle(2, 2, 0.2);
    let (_, x1) = saddle(2, 2, -0.3);
    let (lam, mu) = Material::new(1.0, 0.3).unwrap().lame_3d();
    let fun = Functional { lam, mu, step };
    let mut path = linear_path(&[x0, x1], 3, 6);
    let m = 6 * mesh.n_nodes;
    for (i, v) in path.coords[m..3 * m].iter_mut().enumerate() {
        *v += 0.01 * ((i as f64 * 1.7).sin());
    }
    let nf = 4;
    let fm = FreeMap::new(mesh.n_nodes, 6, nf, &[true, false, false, true], &fixed_coordinates(&mesh, &[]));
    assert_eq!(fm.per_frame, 6 * mesh.n_nodes - 3, "the gauge fixes one node's position, not its director");
    let pat = HessianPattern::new(&mesh, nf, &fm);
    let mut g = vec![0.0; fm.n_free];
    let mut vals = vec![0.0; pat.row_idx.len()];
    let e = pat.assemble(&mesh, fun, &path.coords, &fm, &mut g, &mut vals).unwrap();
    assert!((e - path_energy(&mesh, fun, &path.coords, nf).unwrap()).abs() < 1e-12 * e);
    let mut full = vec![0.0; path.coords.len()];
    energy_gradient(&mesh, fun, &path.coords, nf, &mut full).unwrap();
    let mut gx = vec![0.0; fm.n_free];
    fm.gather(&full, &mut gx);
    // Dense Hessian from the lower CSC.
    let n = fm.n_free;
    let mut hd = vec![0.0; n * n];
    for c in 0..n {
        let range = pat.col_ptr[c] as usize..pat.col_ptr[c + 1] as usize;
        for (&r, &v) in pat.row_idx[range.clone()].iter().zip(&vals[range]) {
            hd[r as usize * n + c] = v;
            hd[c * n + r as usize] = v;
        }
    }
    let mut x = vec![0.0; n];
    fm.gather(&path.coords, &mut x);
    let h = 1e-6;
    let gscale = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let hscale = hd.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for i in (0..n).step_by(7) {
        let mut c = path.coords.clone();
        let (mut xa, mut xb) = (x.clone(), x.clone());
        xa[i] += h;
        xb[i] -= h;
        fm.scatter(&xa, &mut c);
        let ea = path_energy(&mesh, fun, &c, nf).unwrap();
        let mut ga = vec![0.0; c.len()];
        energy_gradient(&mesh, fun, &c, nf, &mut ga).unwrap();
        fm.scatter(&xb, &mut c);
        let eb = path_energy(&mesh, fun, &c, nf).unwrap();
        let mut gb = vec![0.0; c.len()];
        energy_gradient(&mesh, fun, &c, nf, &mut gb).unwrap();
        assert!(((ea - eb) / (2.0 * h) - g[i]).abs() < 1e-6 * gscale);
        assert!((gx[i] - g[i]).abs() < 1e-12 * gscale);
        let (mut fa, mut fb) = (vec![0.0; n], vec![0.0; n]);
        fm.gather(&ga, &mut fa);
        fm.gather(&gb, &mut fb);
        for j in 0..n {
            assert!(((fa[j] - fb[j]) / (2.0 * h) - hd[i * n + j]).abs() < 1e-5 * hscale, "{step:?}: H[{i}][{j}]");
        }
    }
}

fn saddle_problem_json(directors: bool) -> String {
    let (mesh, x0) = saddle(2, 3, 0.0);
    let (_, x1) = saddle(2, 3, 0.5);
    let pts = |x: &[f64], off: usize| {
        x.chunks(6).map(|p| format!("[{},{},{}]", p[off], p[off + 1], p[off + 2])).collect::<Vec<_>>().join(",")
    };
    let quads = mesh.quads.iter().map(|q| format!("[{},{},{},{}]", q[0], q[1], q[2], q[3])).collect::<Vec<_>>();
    let dirs = match directors {
        true => format!(r#","directors":[[{}],[{}]]"#, pts(&x0, 3), pts(&x1, 3)),
        false => r#","thickness":0.16"#.to_string(),
    };
    format!(
        r#"{{"format":"actual-morph/problem","version":1,"dim":3,"quads":[{}],"keys":[[{}],[{}]]{dirs},"steps":8}}"#,
        quads.join(","),
        pts(&x0, 0),
        pts(&x1, 0)
    )
}

#[test]
fn the_3d_problem_file_reads_writes_and_names_its_errors() {
    let p = Problem::from_json(&saddle_problem_json(true)).unwrap();
    assert_eq!(p.mesh.kind, ElementKind::Shell);
    assert_eq!(p.keys[0].len(), 6 * p.mesh.n_nodes);
    assert_eq!(Problem::from_json(&p.to_json()).unwrap(), p);
    // The default directors (thickness 0.16) are the ones given explicitly above.
    let q = Problem::from_json(&saddle_problem_json(false)).unwrap();
    let diff = q.keys.iter().flatten().zip(p.keys.iter().flatten()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff < 1e-12);
    // Flipped directors.
    let flipped = saddle_problem_json(true).replace("[0,0,0.08]", "[0,0,-0.08]");
    assert!(matches!(Problem::from_json(&flipped), Err(MorphError::InvertedShell { key: 0, quad: 0 })));
    // 2D points in a 3D file, 3D fields in a 2D file, a bad dim.
    let two = saddle_problem_json(false).replacen("[0,0,0]", "[0,0]", 1);
    assert!(matches!(Problem::from_json(&two), Err(MorphError::MalformedJson(m)) if m.contains("3D problem")));
    let bad = saddle_problem_json(false).replace(r#""dim":3,"#, "");
    assert!(matches!(Problem::from_json(&bad), Err(MorphError::MalformedJson(_))));
    let dim4 = saddle_problem_json(false).replace(r#""dim":3"#, r#""dim":4"#);
    assert!(matches!(Problem::from_json(&dim4), Err(MorphError::MalformedJson(m)) if m.contains("dim")));
    let both = saddle_problem_json(true).replace(r#","steps":8"#, r#","thickness":0.1,"steps":8"#);
    assert!(Problem::from_json(&both).is_err());
}

#[test]
fn a_3d_path_solves_with_newton_below_the_linear_blend() {
    let p = Problem::from_json(&saddle_problem_json(false)).unwrap();
    let (lam, mu) = p.material.lame_3d();
    let mut levels = Vec::new();
    let sol = solve(&p, &SolveOptions::default(), &mut |pr| {
        if let Some(path) = pr.level_path {
            levels.push((pr.steps, path.clone()));
        }
        true
    })
    .unwrap();
    assert!(sol.report.converged, "{:?}", sol.report);
    // Each level's optimum is reported as it is found; the last is the solution.
    assert_eq!(levels.iter().map(|l| l.0).collect::<Vec<_>>(), [2, 4, 8]);
    assert_eq!(levels.iter().map(|l| l.1.n_frames).collect::<Vec<_>>(), [3, 5, 9]);
    assert_eq!(levels[2].1, sol.path);
    let lin = linear_path(&p.keys, p.steps, 6);
    let u_lin = path_energy(&p.mesh, Functional::paper(lam, mu), &lin.coords, lin.n_frames).unwrap();
    assert!(sol.energy < u_lin && sol.energy > 0.0, "U {} vs linear {u_lin}", sol.energy);
    assert_eq!(sol.path.n_frames, 9);
    // The keys are kept and the reported energy is the path's.
    assert_eq!(sol.path.frame(0), &p.keys[0][..]);
    assert_eq!(sol.path.frame(8), &p.keys[1][..]);
    let u = path_energy(&p.mesh, Functional::paper(lam, mu), &sol.path.coords, sol.path.n_frames).unwrap();
    assert!((u - sol.energy).abs() < 1e-12 * u);
    // A 3D path file round-trips.
    let text = morph_core::output::path_json(&sol, None);
    let (back, e, _) = morph_core::output::parse_path_json(&text).unwrap();
    assert_eq!(back, sol.path);
    assert_eq!(e, sol.energy);
}

#[test]
fn the_disk_to_vase_demo_solves_to_65_frames_without_inverted_elements() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web/demos/3d/vase.json");
    let p = Problem::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(p.mesh.kind, ElementKind::Shell);
    let sol = solve(&p, &SolveOptions::default(), &mut |_| true).unwrap();
    assert!(sol.report.converged, "{:?}", sol.report);
    assert_eq!(sol.path.n_frames, 65);
    let m = morph_core::metrics::compute(&p, morph_core::energy::StepEnergy::Paper, &sol.path);
    assert_eq!(m.inverted_count, 0);
    assert!(sol.energy.is_finite() && sol.energy > 0.0);
    let (lam, mu) = p.material.lame_3d();
    let lin = linear_path(&p.keys, 64, 6);
    let u_lin = path_energy(&p.mesh, Functional::paper(lam, mu), &lin.coords, lin.n_frames).unwrap();
    assert!(sol.energy < u_lin, "U {} vs the linear blend's {u_lin}", sol.energy);
    // The last frame is the vase.
    assert_eq!(sol.path.frame(64), &p.keys[1][..]);
}
