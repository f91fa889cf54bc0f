//! Conjugate gradients (`solve::cg`): a solve that runs out of iterations resumes where it
//! stopped, and the rate extrapolation Newton uses to decide whether it should.

use morph_core::solve::cg::{pcg, resume, CgFailure, CgWork};
use morph_core::solve::newton::iterations_to;

/// A 1D Laplacian plus a varying diagonal, n × n, lower triangle with each column's
/// diagonal first: symmetric positive definite and slow for CG without a preconditioner.
fn laplacian(n: usize) -> (Vec<u32>, Vec<u32>, Vec<f64>) {
    let (mut cp, mut ri, mut v) = (vec![0u32], Vec::new(), Vec::new());
    for c in 0..n {
        ri.push(c as u32);
        v.push(2.0 + 0.01 * (c as f64).sin().abs());
        if c + 1 < n {
            ri.push(c as u32 + 1);
            v.push(-1.0);
        }
        cp.push(ri.len() as u32);
    }
    (cp, ri, v)
}

#[test]
fn a_resumed_solve_is_the_longer_solve() {
    let n = 60;
    let (cp, ri, v) = laplacian(n);
    let b: Vec<f64> = (0..n).map(|i| ((i * 7 + 3) % 11) as f64 - 5.0).collect();
    let done = |rz0: f64, rz: f64, _: f64| rz <= 1e-20 * rz0;
    let mut jacobi = |r: &[f64], z: &mut [f64]| {
        for c in 0..r.len() {
            z[c] = r[c] / v[cp[c] as usize];
        }
    };
    let (mut x_long, mut w_long) = (vec![0.0; n], CgWork::new(n));
    let long = pcg(&cp, &ri, &v, 0.0, &mut jacobi, &b, &mut x_long, &done, 200, &mut w_long).unwrap();
    assert!(long.iterations > 20, "{} iterations: the test needs a slow solve", long.iterations);

    let (mut x, mut w) = (vec![0.0; n], CgWork::new(n));
    let short = pcg(&cp, &ri, &v, 0.0, &mut jacobi, &b, &mut x, &done, 10, &mut w);
    assert_eq!(short.unwrap_err(), (CgFailure::MaxIterations, 10));
    let (rz0, rz, k) = w.progress();
    assert_eq!((rz0, k), (long.rz0, 10));
    assert!(rz < rz0 && rz > 1e-20 * rz0);
    // Too few more: out of iterations again, where the longer solve was at that count.
    assert_eq!(resume(&cp, &ri, &v, 0.0, &mut jacobi, &b, &mut x, &done, 5, &mut w).unwrap_err().1, 15);
    let rest = resume(&cp, &ri, &v, 0.0, &mut jacobi, &b, &mut x, &done, 200, &mut w).unwrap();
    assert_eq!(rest.iterations, long.iterations);
    assert_eq!(x, x_long, "the resumed solve took other steps");
    assert_eq!(rest.rz, long.rz);
}

#[test]
fn iterations_to_extrapolates_the_mean_rate() {
    // rz falls ×0.1 per iteration: 1 → 1e-6 in 6; to 1e-8 takes 2 more.
    assert!((iterations_to(1.0, 1e-6, 6, 1e-8) - 2.0).abs() < 1e-9);
    // Already there: none.
    assert_eq!(iterations_to(1.0, 1e-6, 6, 1e-3), 0.0);
    // Not falling: never.
    assert_eq!(iterations_to(1.0, 1.0, 6, 0.5), f64::INFINITY);
    assert_eq!(iterations_to(1.0, 2.0, 6, 0.5), f64::INFINITY);
}
