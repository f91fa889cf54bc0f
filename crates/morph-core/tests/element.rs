//! Element kernels: textbook stiffness, energy identity, exact derivatives vs finite
//! differences and vs the chain through G on random non-degenerate quads.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::element::*;
use morph_core::Material;
use proptest::prelude::*;

fn unit_square() -> [f64; 8] {
    [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0]
}

/// The classic plane-stress unit-square stiffness (e.g. Andreassen et al., top88 `KE`).
fn textbook_unit_square(e: f64, nu: f64) -> [f64; 64] {
    let k = [
        0.5 - nu / 6.0,
        0.125 + nu / 8.0,
        -0.25 - nu / 12.0,
        -0.125 + 3.0 * nu / 8.0,
        -0.25 + nu / 12.0,
        -0.125 - nu / 8.0,
        nu / 6.0,
        0.125 - 3.0 * nu / 8.0,
    ];
    let idx = [
        [0, 1, 2, 3, 4, 5, 6, 7],
        [1, 0, 7, 6, 5, 4, 3, 2],
        [2, 7, 0, 5, 6, 3, 4, 1],
        [3, 6, 5, 0, 7, 2, 1, 4],
        [4, 5, 6, 7, 0, 1, 2, 3],
        [5, 4, 3, 2, 1, 0, 7, 6],
        [6, 3, 4, 1, 2, 7, 0, 5],
        [7, 2, 1, 4, 3, 6, 5, 0],
    ];
    let c = e / (1.0 - nu * nu);
    let mut out = [0.0; 64];
    for r in 0..8 {
        for s in 0..8 {
            out[r * 8 + s] = c * k[idx[r][s]];
        }
    }
    out
}

#[test]
fn unit_square_matches_textbook() {
    for &(e, nu) in &[(1.0, 0.3), (2.5, 0.0), (1.0, -0.5), (7.0, 0.45)] {
        let m = Material::new(e, nu).unwrap();
        let k = stiffness(&unit_square(), &m.plane_stress_d()).unwrap();
        let t = textbook_unit_square(e, nu);
        for i in 0..64 {
            assert!((k[i] - t[i]).abs() < 1e-14 * e, "entry {i}: {} vs {}", k[i], t[i]);
        }
    }
}

#[test]
fn shape_functions_partition_unity_and_nodal() {
    for (a, &[xa, ya]) in NODES.iter().enumerate() {
        let n = shape_functions(xa, ya);
        for (b, &nb) in n.iter().enumerate() {
            assert_eq!(nb, if a == b { 1.0 } else { 0.0 });
        }
    }
    let n = shape_functions(0.3, -0.7);
    assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
}

#[test]
fn inverted_or_clockwise_element_has_no_energy() {
    let cw = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0];
    let m = Material::default();
    let (lam, mu) = m.plane_stress_lame();
    assert!(stiffness(&cw, &m.plane_stress_d()).is_none());
    assert!(step_energy(&cw, &unit_square(), lam, mu).is_none());
    let point = [0.0; 8];
    assert!(step_energy(&point, &unit_square(), lam, mu).is_none());
}

/// A random convex-ish quad: a jittered, rotated, scaled square (never degenerate).
fn quad_strategy() -> impl Strategy<Value = [f64; 8]> {
    (prop::array::uniform8(-0.25f64..0.25), 0.0f64..std::f64::consts::TAU, 0.3f64..3.0, -5.0f64..5.0, -5.0f64..5.0)
        .prop_map(|(jit, th, s, tx, ty)| {
            let base = [-1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0, 1.0];
            let (c, sn) = (th.cos(), th.sin());
            let mut x = [0.0; 8];
            for a in 0..4 {
                let px = base[2 * a] + jit[2 * a];
                let py = base[2 * a + 1] + jit[2 * a + 1];
                x[2 * a] = s * (c * px - sn * py) + tx;
                x[2 * a + 1] = s * (sn * px + c * py) + ty;
            }
            x
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn energy_equals_u_k_u(x in quad_strategy(), u in prop::array::uniform8(-0.5f64..0.5),
                           nu in -0.9f64..0.49) {
        let m = Material::new(1.7, nu).unwrap();
        let (lam, mu) = m.plane_stress_lame();
        let k = stiffness(&x, &m.plane_stress_d()).unwrap();
        let mut xc = x;
        for i in 0..8 { xc[i] += u[i]; }
        let mut uku = 0.0;
        for r in 0..8 { for c in 0..8 { uku += u[r] * k[r * 8 + c] * u[c]; } }
        let e = step_energy(&x, &xc, lam, mu).unwrap();
        prop_assert!((e - uku).abs() <= 1e-12 * (1.0 + uku.abs()), "{e} vs {uku}");
    }

    #[test]
    fn stiffness_symmetric_psd_with_rigid_null_space(x in quad_strategy()) {
        let m = Material::default();
        let k = stiffness(&x, &m.plane_stress_d()).unwrap();
        for r in 0..8 { for c in 0..8 {
            prop_assert!((k[r * 8 + c] - k[c * 8 + r]).abs() < 1e-12);
        } }
        // Translations and the infinitesimal rotation about the centroid are null.
        let cx = (x[0] + x[2] + x[4] + x[6]) / 4.0;
        let cy = (x[1] + x[3] + x[5] + x[7]) / 4.0;
        let modes = [
            [1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
            [-(x[1] - cy), x[0] - cx, -(x[3] - cy), x[2] - cx,
             -(x[5] - cy), x[4] - cx, -(x[7] - cy), x[6] - cx],
        ];
        for v in &modes {
            for r in 0..8 {
                let kv: f64 = (0..8).map(|c| k[r * 8 + c] * v[c]).sum();
                prop_assert!(kv.abs() < 1e-11, "K v = {kv}");
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences(xp in quad_strategy(), u in prop::array::uniform8(-0.4f64..0.4),
                                            nu in -0.9f64..0.49) {
        let m = Material::new(1.0, nu).unwrap();
        let (lam, mu) = m.plane_stress_lame();
        let mut xc = xp;
        for i in 0..8 { xc[i] += u[i]; }
        let mut g = [0.0; 16];
        let mut h = [0.0; 256];
        let e0 = step_energy_derivatives(&xp, &xc, lam, mu, &mut g, &mut h).unwrap();
        prop_assert!((e0 - step_energy(&xp, &xc, lam, mu).unwrap()).abs() < 1e-12 * (1.0 + e0));
        let mut g_only = [0.0; 16];
        let e1 = step_energy_gradient(&xp, &xc, lam, mu, &mut g_only).unwrap();
        prop_assert!((e1 - e0).abs() < 1e-12 * (1.0 + e0));
        for i in 0..16 {
            prop_assert!((g_only[i] - g[i]).abs() < 1e-11 * (1.0 + g[i].abs()));
        }
        let v: Vec<f64> = xp.iter().chain(xc.iter()).copied().collect();
        let split = |w: &[f64]| {
            let mut a = [0.0; 8];
            let mut b = [0.0; 8];
            a.copy_from_slice(&w[..8]);
            b.copy_from_slice(&w[8..]);
            (a, b)
        };
        let step = 1e-6;
        for i in 0..16 {
            let mut wp = v.clone();
            let mut wm = v.clone();
            wp[i] += step;
            wm[i] -= step;
            let (ap, bp) = split(&wp);
            let (am, bm) = split(&wm);
            let fd = (step_energy(&ap, &bp, lam, mu).unwrap() - step_energy(&am, &bm, lam, mu).unwrap()) / (2.0 * step);
            prop_assert!((fd - g[i]).abs() < 1e-6 * (1.0 + g[i].abs()), "grad {i}: {fd} vs {}", g[i]);
            let mut gp = [0.0; 16];
            let mut gm = [0.0; 16];
            let mut hs = [0.0; 256];
            step_energy_derivatives(&ap, &bp, lam, mu, &mut gp, &mut hs).unwrap();
            step_energy_derivatives(&am, &bm, lam, mu, &mut gm, &mut hs).unwrap();
            for j in 0..16 {
                let fdh = (gp[j] - gm[j]) / (2.0 * step);
                prop_assert!((fdh - h[i * 16 + j]).abs() < 1e-5 * (1.0 + h[i * 16 + j].abs()),
                    "hess {i},{j}: {fdh} vs {}", h[i * 16 + j]);
                prop_assert!((h[i * 16 + j] - h[j * 16 + i]).abs() < 1e-10 * (1.0 + h[i * 16 + j].abs()));
            }
        }
    }
}

/// Step energy, gradient and Hessian chained through G = ∂N/∂(ξ, η) at every Gauss point
/// (the textbook route the moment form of `step_energy_derivatives` replaces).
fn chained_through_g(xp: &[f64; 8], xc: &[f64; 8], lam: f64, mu: f64) -> (f64, [f64; 16], [f64; 256]) {
    let u: [f64; 8] = std::array::from_fn(|i| xc[i] - xp[i]);
    let (mut e, mut gux, mut hux) = (0.0, [0.0; 16], [0.0; 256]);
    for &[xi, eta] in &GAUSS_POINTS {
        let g = shape_derivatives(xi, eta);
        let (j, a) = (gradient_in_reference(xp, &g), gradient_in_reference(&u, &g));
        let det = j[0] * j[3] - j[1] * j[2];
        let (mut gphi, mut hphi) = ([0.0; 8], [0.0; 64]);
        e += density::phi_grad_hess(&a, &j, lam, mu, 1.0 / det, &mut gphi, &mut hphi);
        // φ index 4p + 2k + l → nodal index 8p + 2a + k (p = 0: u, 1: X).
        for r in 0..16 {
            let (p, a_, k) = (r / 8, (r % 8) / 2, r % 2);
            for l in 0..2 {
                gux[r] += gphi[4 * p + 2 * k + l] * g[a_][l];
            }
            for c in 0..16 {
                let (q, b_, m) = (c / 8, (c % 8) / 2, c % 2);
                for l in 0..2 {
                    for n in 0..2 {
                        hux[r * 16 + c] += g[a_][l] * hphi[(4 * p + 2 * k + l) * 8 + 4 * q + 2 * m + n] * g[b_][n];
                    }
                }
            }
        }
    }
    let (mut grad, mut hess) = ([0.0; 16], [0.0; 256]);
    for i in 0..8 {
        grad[i] = gux[8 + i] - gux[i];
        grad[8 + i] = gux[i];
        for c in 0..8 {
            let (uu, ux, xu, xx) =
                (hux[i * 16 + c], hux[i * 16 + 8 + c], hux[(8 + i) * 16 + c], hux[(8 + i) * 16 + 8 + c]);
            hess[i * 16 + c] = uu - ux - xu + xx;
            hess[i * 16 + 8 + c] = xu - uu;
            hess[(8 + i) * 16 + c] = ux - uu;
            hess[(8 + i) * 16 + 8 + c] = uu;
        }
    }
    (e, grad, hess)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The moment form of the element derivatives equals the chain through G at each
    /// Gauss point to round-off.
    #[test]
    fn moment_form_matches_chain_through_g(xp in quad_strategy(), u in prop::array::uniform8(-0.4f64..0.4),
                                           nu in -0.9f64..0.49) {
        let (lam, mu) = Material::new(1.0, nu).unwrap().plane_stress_lame();
        let xc: [f64; 8] = std::array::from_fn(|i| xp[i] + u[i]);
        let (e1, g1, h1) = chained_through_g(&xp, &xc, lam, mu);
        let (mut g2, mut h2) = ([0.0; 16], [0.0; 256]);
        let e2 = step_energy_derivatives(&xp, &xc, lam, mu, &mut g2, &mut h2).unwrap();
        let hs = h1.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let gs = g1.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        prop_assert!((e1 - e2).abs() <= 1e-13 * e1.abs().max(1e-300), "energy {e1} vs {e2}");
        for i in 0..16 { prop_assert!((g1[i] - g2[i]).abs() <= 1e-12 * gs, "grad {i}: {} vs {}", g1[i], g2[i]); }
        for i in 0..256 { prop_assert!((h1[i] - h2[i]).abs() <= 1e-12 * hs, "hess {i}: {} vs {}", h1[i], h2[i]); }
        let mut g3 = [0.0; 16];
        step_energy_gradient(&xp, &xc, lam, mu, &mut g3).unwrap();
        for i in 0..16 { prop_assert!((g1[i] - g3[i]).abs() <= 1e-12 * gs, "gradient-only {i}: {} vs {}", g1[i], g3[i]); }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// The structured Hessian equals sympy's expanded one.
    #[test]
    fn structured_density_matches_generated(a in prop::array::uniform4(-1.0f64..1.0), j in prop::array::uniform4(-2.0f64..2.0),
                                            nu in -0.9f64..0.49) {
        let det = j[0] * j[3] - j[1] * j[2];
        prop_assume!(det.abs() > 0.05);
        let (lam, mu) = Material::new(1.3, nu).unwrap().plane_stress_lame();
        let (mut g1, mut h1, mut g2, mut h2) = ([0.0; 8], [0.0; 64], [0.0; 8], [0.0; 64]);
        let v1 = density::phi_grad_hess(&a, &j, lam, mu, 1.0 / det, &mut g1, &mut h1);
        let v2 = kernel::phi_grad_hess(&a, &j, lam, mu, 1.0 / det, &mut g2, &mut h2);
        let scale = 1.0 + v2.abs() + h2.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        prop_assert!((v1 - v2).abs() < 1e-12 * scale);
        for i in 0..8 { prop_assert!((g1[i] - g2[i]).abs() < 1e-12 * scale, "grad {}", i); }
        for i in 0..64 { prop_assert!((h1[i] - h2[i]).abs() < 1e-12 * scale, "hess {}: {} vs {}", i, h1[i], h2[i]); }
    }
}
