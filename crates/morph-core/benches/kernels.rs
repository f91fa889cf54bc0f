//! Micro-benchmarks of the small dense kernels (`cargo bench --bench kernels`): the shell
//! element's step energy, gradient and exact Hessian (Eq. 10–11, `shell/density.rs`), the
//! plane quad's (Eq. 8–9, `element/`), the ARAP
//! path (2×2 polar decompositions, interpolated maps, the per-frame solves) and the BVH's
//! ray crossings and closest points. Each figure is printed beside the bar-arch Newton
//! solve measured in the same run, since absolute times drift here.
//! `cargo bench --bench kernels -- --quick` runs fewer repetitions; `--only WORD` runs
//! only the rows whose name contains WORD (and not the reference), e.g. under
//! `valgrind --tool=callgrind` to count instructions where wall times drift.

use morph_core::baseline::arap::arap_path;
use morph_core::shell::element;
use morph_core::solve::{solve, SolveOptions};
use morph_core::surface::{parse_surface, Bvh, Crossing, SurfaceFormat};
use morph_core::Problem;
use std::hint::black_box;
use std::time::Instant;

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn problem(rel: &str) -> Problem {
    Problem::from_json(&std::fs::read_to_string(root().join(rel)).unwrap()).unwrap()
}

/// Median over `reps` of the time of `f` (ms).
fn median_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let reps = if quick { 3 } else { 15 };
    let args: Vec<String> = std::env::args().collect();
    let only = args.iter().position(|a| a == "--only").and_then(|i| args.get(i + 1)).cloned();
    let run = |name: &str| only.as_ref().is_none_or(|w| name.contains(w.as_str()));
    println!("| kernel (median of {reps}) | time |");
    println!("|---|---|");

    if only.is_none() {
        let bar = problem("cases/bar-arch.json");
        let bar_ms = median_ms(reps.min(7), || {
            black_box(solve(&bar, &SolveOptions::default(), &mut |_| true).unwrap());
        });
        println!("| reference: bar-arch Newton ladder to 64 steps | {bar_ms:.2} ms |");
    }

    // Shell elements of the vase demo: key 0 as the previous frame, a tenth of the way to
    // key 1 as the current one.
    let vase = problem("web/demos/3d/vase.json");
    let mesh = &vase.mesh;
    let (k0, k1) = (&vase.keys[0], &vase.keys[1]);
    let cur: Vec<f64> = k0.iter().zip(k1).map(|(a, b)| 0.9 * a + 0.1 * b).collect();
    let nq = mesh.quads.len();
    let mut prev = vec![0.0; nq * element::DOFS];
    let mut next = vec![0.0; nq * element::DOFS];
    for q in 0..nq {
        mesh.gather(k0, q, &mut prev[q * element::DOFS..(q + 1) * element::DOFS]);
        mesh.gather(&cur, q, &mut next[q * element::DOFS..(q + 1) * element::DOFS]);
    }
    let (lam, mu) = (1.0, 0.5);
    // Called through opaque function pointers, so each kernel is compiled once as the
    // library has it, not inlined into (and optimised with) this loop.
    type Energy = fn(&[f64], &[f64], f64, f64) -> Option<f64>;
    type Gradient = fn(&[f64], &[f64], f64, f64, &mut [f64]) -> Option<f64>;
    type Derivatives = fn(&[f64], &[f64], f64, f64, &mut [f64], &mut [f64]) -> Option<f64>;
    let energy: Energy = black_box(element::step_energy);
    let gradient: Gradient = black_box(element::step_energy_gradient);
    let derivatives: Derivatives = black_box(element::step_energy_derivatives);
    let elements = |f: &mut dyn FnMut(&[f64], &[f64])| {
        for q in 0..nq {
            let r = q * element::DOFS..(q + 1) * element::DOFS;
            f(&prev[r.clone()], &next[r]);
        }
    };
    let passes = if quick { 2 } else { 10 };
    let per_element = |ms: f64| ms * 1e6 / (passes * nq) as f64;
    if run("shell-energy") {
        let ms = median_ms(reps, || {
            for _ in 0..passes {
                elements(&mut |p, c| {
                    black_box(energy(black_box(p), black_box(c), lam, mu).unwrap());
                });
            }
        });
        println!("| shell step energy ({nq} vase elements) | {:.0} ns |", per_element(ms));
    }
    let mut grad = vec![0.0; 2 * element::DOFS];
    if run("shell-gradient") {
        let ms = median_ms(reps, || {
            for _ in 0..passes {
                elements(&mut |p, c| {
                    black_box(gradient(black_box(p), black_box(c), lam, mu, &mut grad).unwrap());
                });
            }
        });
        println!("| shell step energy + gradient (48) | {:.0} ns |", per_element(ms));
    }
    let mut hess = vec![0.0; 4 * element::DOFS * element::DOFS];
    if run("shell-hessian") {
        let ms = median_ms(reps, || {
            for _ in 0..passes {
                elements(&mut |p, c| {
                    black_box(derivatives(black_box(p), black_box(c), lam, mu, &mut grad, &mut hess).unwrap());
                });
            }
        });
        println!("| shell step energy + gradient + Hessian (48×48) | {:.0} ns |", per_element(ms));
    }

    // Plane quads of the gymnast: key 0 as the previous frame, a tenth of the way to key 1
    // as the current one.
    let gym = problem("cases/gymnast-ab.json");
    let gq = gym.mesh.quads.len();
    let gcur: Vec<f64> = gym.keys[0].iter().zip(&gym.keys[1]).map(|(a, b)| 0.9 * a + 0.1 * b).collect();
    let mut gprev = vec![[0.0; 8]; gq];
    let mut gnext = vec![[0.0; 8]; gq];
    for q in 0..gq {
        gym.mesh.gather(&gym.keys[0], q, &mut gprev[q]);
        gym.mesh.gather(&gcur, q, &mut gnext[q]);
    }
    type Plane = fn(&[f64; 8], &[f64; 8], f64, f64, &mut [f64; 16], &mut [f64; 256]) -> Option<f64>;
    let plane: Plane = black_box(morph_core::element::step_energy_derivatives);
    let (mut pg, mut ph) = ([0.0; 16], [0.0; 256]);
    if run("plane-hessian") {
        let plane_passes = passes * 20;
        let ms = median_ms(reps, || {
            for _ in 0..plane_passes {
                for q in 0..gq {
                    black_box(plane(black_box(&gprev[q]), black_box(&gnext[q]), lam, mu, &mut pg, &mut ph).unwrap());
                }
            }
        });
        println!(
            "| plane step energy + gradient + Hessian (16×16, {gq} gymnast quads) | {:.0} ns |",
            ms * 1e6 / (plane_passes * gq) as f64
        );
    }

    for (name, steps) in [("gymnast-ab", 64), ("bar-arch", 64)] {
        let p = problem(&format!("cases/{name}.json"));
        if !run("arap") {
            continue;
        }
        let ms = median_ms(reps, || {
            black_box(arap_path(&p.mesh, &p.keys, steps, &p.pins));
        });
        println!("| ARAP path, {name} ({} quads) at {steps} steps | {ms:.3} ms |", p.mesh.quads.len());
    }

    let surface =
        parse_surface(&std::fs::read(root().join("web/demos/3d/heads-0.obj")).unwrap(), SurfaceFormat::Obj).unwrap();
    let n_tris = surface.triangles.len();
    let bvh = Bvh::new(&surface.positions, &surface.triangles);
    if run("bvh-build") {
        let ms = median_ms(reps, || {
            black_box(Bvh::new(&surface.positions, &surface.triangles));
        });
        println!("| BVH build ({n_tris} triangles of heads-0) | {ms:.3} ms |");
    }
    // Query points on a lattice over the bounding box, rays along a fixed oblique direction.
    let b = surface.bbox();
    let points: Vec<[f64; 3]> = (0..4096)
        .map(|i| {
            let f = |k: usize, m: usize| b[k] + (b[k + 3] - b[k]) * (((i / m) % 16) as f64 + 0.5) / 16.0;
            [f(0, 1), f(1, 16), f(2, 256)]
        })
        .collect();
    let d = [0.3, 0.5, 0.81];
    let mut out: Vec<Crossing> = Vec::new();
    if run("bvh-crossings") {
        let ms = median_ms(reps, || {
            for &o in &points {
                bvh.crossings(black_box(o), d, -1e3, 1e3, &mut out);
                black_box(out.len());
            }
        });
        println!("| BVH line crossings | {:.0} ns |", ms * 1e6 / points.len() as f64);
    }
    if run("bvh-closest") {
        let ms = median_ms(reps, || {
            for &p in &points {
                black_box(bvh.closest(black_box(p)));
            }
        });
        println!("| BVH closest point | {:.0} ns |", ms * 1e6 / points.len() as f64);
    }
}
