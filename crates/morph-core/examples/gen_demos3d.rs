//! Generate the 3D demo problems and their fine key surfaces (the paper's §4.3–4.4):
//!
//! ```sh
//! cargo run --release --example gen_demos3d -- web/demos/3d
//! ```
//!
//! - `vase.json`, `vase-0.obj`, `vase-1.obj`: a disk morphing into a vase (Fig. 6). The
//!   coarse mesh is an O-grid disk, a 3×3 centre block and 4 rings of 12 sectors (57
//!   quads), flat in z = 0 with normals +z; the vase key has the same connectivity on a
//!   surface of revolution (the centre block is the bottom, the rings climb the wall,
//!   narrow into the neck and flare at the rim), the disk radius mapped to the profile's
//!   arc length, so the disk's +z side becomes the vase's inside. The fine vase has ridges
//!   on its belly.
//! - `heads.json`, `heads-0.obj`, `heads-1.obj`: two procedural heads (Fig. 5) on the
//!   54-quad cube-sphere, nodes projected radially onto each head. Each head is an
//!   implicit surface (smooth unions of ellipsoids and capsules: cranium, jaw, chin,
//!   cheekbones, brow, nose, lips, ears, neck; eye sockets carved out) meshed as a
//!   radial height field over a 40×40-per-face cube-sphere (19 200 triangles). The
//!   second head is also turned by 70° about the vertical axis.
//!
//! The example then builds the elevation maps at k = 16 and prints timings, misses and
//! the Hausdorff distance between each rebuilt key and its fine surface.

use morph_core::shell::default_directors;
use morph_core::surface::shapes::{cube_sphere, quads_to_surface};
use morph_core::surface::{hausdorff, write_obj, SurfaceModel, SurfaceOptions, TriSurface};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

type V3 = [f64; 3];
/// A demo: quads, key positions, fine key surfaces, thickness.
type Demo = (Vec<[usize; 4]>, Vec<Vec<f64>>, Vec<TriSurface>, f64);

fn num(v: f64, decimals: usize) -> String {
    let t = format!("{v:.decimals$}");
    let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t };
    if t == "-0" {
        "0".into()
    } else {
        t
    }
}

fn problem_json(quads: &[[usize; 4]], keys: &[Vec<f64>], thickness: f64, steps: usize) -> String {
    let mut s = String::from("{\"format\":\"actual-morph/problem\",\"version\":1,\"dim\":3,\"quads\":[");
    for (i, q) in quads.iter().enumerate() {
        let _ = write!(s, "{}[{},{},{},{}]", if i > 0 { "," } else { "" }, q[0], q[1], q[2], q[3]);
    }
    s.push_str("],\"keys\":[");
    for (k, x) in keys.iter().enumerate() {
        s.push_str(if k > 0 { ",[" } else { "[" });
        for (i, p) in x.chunks_exact(3).enumerate() {
            let _ = write!(s, "{}[{},{},{}]", if i > 0 { "," } else { "" }, num(p[0], 6), num(p[1], 6), num(p[2], 6));
        }
        s.push(']');
    }
    let _ = writeln!(
        s,
        "],\"thickness\":{},\"material\":{{\"young\":1.0,\"poisson\":0.3}},\"steps\":{steps},\"pins\":[]}}",
        num(thickness, 6)
    );
    s
}

// ---- vase ---------------------------------------------------------------------------------

/// The vase profile (r, z) as a dense polyline from the bottom centre to the rim, with its
/// cumulative arc length.
struct Profile {
    pts: Vec<[f64; 2]>,
    arc: Vec<f64>,
}

impl Profile {
    fn new() -> Profile {
        // Control points (r, z): flat bottom, rounded foot, belly, neck, flared rim.
        let c: [[f64; 2]; 12] = [
            [0.0, 0.0],
            [0.22, 0.0],
            [0.40, 0.01],
            [0.53, 0.07],
            [0.65, 0.22],
            [0.71, 0.42],
            [0.66, 0.66],
            [0.48, 0.92],
            [0.30, 1.12],
            [0.26, 1.28],
            [0.32, 1.43],
            [0.46, 1.53],
        ];
        let mut pts = Vec::new();
        let per = 200;
        for i in 0..c.len() - 1 {
            let p0 = if i == 0 { [-c[1][0], c[1][1]] } else { c[i - 1] };
            let (p1, p2) = (c[i], c[i + 1]);
            let p3 =
                if i + 2 < c.len() { c[i + 2] } else { [2.0 * c[i + 1][0] - c[i][0], 2.0 * c[i + 1][1] - c[i][1]] };
            for j in 0..per {
                let t = j as f64 / per as f64;
                let (t2, t3) = (t * t, t * t * t);
                let f = |k: usize| {
                    0.5 * (2.0 * p1[k]
                        + (-p0[k] + p2[k]) * t
                        + (2.0 * p0[k] - 5.0 * p1[k] + 4.0 * p2[k] - p3[k]) * t2
                        + (-p0[k] + 3.0 * p1[k] - 3.0 * p2[k] + p3[k]) * t3)
                };
                pts.push([f(0).max(0.0), f(1)]);
            }
        }
        pts.push(c[c.len() - 1]);
        let mut arc = vec![0.0];
        for i in 1..pts.len() {
            let d = ((pts[i][0] - pts[i - 1][0]).powi(2) + (pts[i][1] - pts[i - 1][1]).powi(2)).sqrt();
            arc.push(arc[i - 1] + d);
        }
        Profile { pts, arc }
    }

    fn length(&self) -> f64 {
        *self.arc.last().unwrap()
    }

    /// (r, z) at arc length σ.
    fn at(&self, sigma: f64) -> [f64; 2] {
        let s = sigma.clamp(0.0, self.length());
        let i = self.arc.partition_point(|&a| a < s).clamp(1, self.pts.len() - 1);
        let (a0, a1) = (self.arc[i - 1], self.arc[i]);
        let w = if a1 > a0 { (s - a0) / (a1 - a0) } else { 0.0 };
        let (p, q) = (self.pts[i - 1], self.pts[i]);
        [p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1])]
    }
}

/// The O-grid disk: a 3×3 centre block (its inner 4 nodes at radius `r_mid`, its
/// boundary of 12 at `r_block`) and rings of 12 quads; nodes as (ρ, θ), quads CCW seen
/// from +z. Ring node s is at θ = (2s + 1)·15°, in line with the block's boundary.
fn o_grid(r_mid: f64, r_block: f64, rings: &[f64]) -> (Vec<[usize; 4]>, Vec<[f64; 2]>) {
    let sectors = 12;
    // Block node (i, j), i, j ∈ 0..4: id 4j + i; doubled offsets (a, b) = (2i − 3, 2j − 3)
    // ∈ {−3, −1, 1, 3}, ring level l = max(|a|, |b|) ∈ {1, 3}.
    let mut polar = vec![[0.0, 0.0]; 16];
    let mut boundary = vec![0usize; sectors];
    for j in 0..4 {
        for i in 0..4 {
            let (a, b) = (2 * i as i64 - 3, 2 * j as i64 - 3);
            let l = a.abs().max(b.abs());
            // Position along the square ring (perimeter 8l), counter-clockwise from (l, 0).
            let p = if a == l && b > -l {
                b
            } else if b == l {
                2 * l - a
            } else if a == -l {
                4 * l - b
            } else {
                6 * l + a
            }
            .rem_euclid(8 * l);
            let theta = p as f64 * 2.0 * PI / (8 * l) as f64;
            polar[4 * j + i] = [if l == 1 { r_mid } else { r_block }, theta];
            if l == 3 {
                boundary[(p as usize - 1) / 2] = 4 * j + i;
            }
        }
    }
    let mut quads = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            let id = |i: usize, j: usize| 4 * j + i;
            quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let mut prev = boundary;
    for &r in rings {
        let base = polar.len();
        for s in 0..sectors {
            polar.push([r, (2 * s + 1) as f64 * PI / sectors as f64]);
        }
        let cur: Vec<usize> = (0..sectors).map(|s| base + s).collect();
        for s in 0..sectors {
            let t = (s + 1) % sectors;
            quads.push([prev[s], cur[s], cur[t], prev[t]]);
        }
        prev = cur;
    }
    (quads, polar)
}

/// Triangles of a centre vertex (0) with `nr` rings of `ns` vertices around it, ring i
/// (1-based) at vertices 1 + (i − 1)·ns …: a fan in the middle, then two triangles per
/// cell, counter-clockwise seen along +z for a disk.
fn ring_triangles(nr: usize, ns: usize) -> Vec<[u32; 3]> {
    let id = |i: usize, s: usize| (1 + (i - 1) * ns + s % ns) as u32;
    let mut t = Vec::new();
    for s in 0..ns {
        t.push([0, id(1, s), id(1, s + 1)]);
    }
    for i in 1..nr {
        for s in 0..ns {
            t.push([id(i, s), id(i + 1, s), id(i + 1, s + 1)]);
            t.push([id(i, s), id(i + 1, s + 1), id(i, s + 1)]);
        }
    }
    t
}

/// A fine disk of radius R: `nr` rings × `ns` sectors, centre fan.
fn fine_disk(radius: f64, nr: usize, ns: usize) -> TriSurface {
    let mut p = vec![0.0, 0.0, 0.0];
    for i in 1..=nr {
        let r = radius * i as f64 / nr as f64;
        for s in 0..ns {
            let a = 2.0 * PI * s as f64 / ns as f64;
            p.extend_from_slice(&[r * a.cos(), r * a.sin(), 0.0]);
        }
    }
    TriSurface::new(p, ring_triangles(nr, ns)).unwrap()
}

/// The fine vase: the profile revolved, ridges on the belly, a bead below the rim.
fn fine_vase(profile: &Profile, nr: usize, ns: usize) -> TriSurface {
    let len = profile.length();
    let mut p = vec![0.0, 0.0, 0.0];
    for i in 1..=nr {
        let sigma = len * i as f64 / nr as f64;
        let [r, z] = profile.at(sigma);
        // Ridges on the belly (σ between 0.55 and 1.35 of the length scale), a bead near the rim.
        let u = ((sigma - 0.55) / 0.8).clamp(0.0, 1.0);
        let belly = (PI * u).sin().powi(2);
        let bead = (-((sigma - (len - 0.32)) / 0.035).powi(2)).exp();
        for s in 0..ns {
            let a = 2.0 * PI * s as f64 / ns as f64;
            let ridge = 0.018 * belly * (12.0 * a).cos().powi(2);
            let rr = r + ridge + 0.02 * bead;
            p.extend_from_slice(&[rr * a.cos(), rr * a.sin(), z]);
        }
    }
    TriSurface::new(p, ring_triangles(nr, ns)).unwrap()
}

fn vase() -> Demo {
    let profile = Profile::new();
    let len = profile.length();
    // Node arc lengths: the bottom block edge at the foot, six rings up to the rim, placed
    // at the profile's features (foot, belly, shoulder, neck, rim flare).
    let rings: Vec<f64> = [0.96, 1.45, 1.93, len].to_vec();
    if std::env::var("GEN_DEBUG").is_ok() {
        let neck = (0..profile.pts.len())
            .filter(|&i| profile.pts[i][1] > 1.0)
            .min_by(|&a, &b| profile.pts[a][0].total_cmp(&profile.pts[b][0]));
        let belly = (0..profile.pts.len()).max_by(|&a, &b| profile.pts[a][0].total_cmp(&profile.pts[b][0]));
        eprintln!(
            "vase profile length {len:.3}, belly at σ = {:.3}, neck at σ = {:.3}",
            profile.arc[belly.unwrap()],
            profile.arc[neck.unwrap()]
        );
    }
    let (quads, polar) = o_grid(0.18, 0.42, &rings);
    let disk: Vec<f64> = polar.iter().flat_map(|&[r, a]| [r * a.cos(), r * a.sin(), 0.0]).collect();
    let vase: Vec<f64> = polar
        .iter()
        .flat_map(|&[sigma, a]| {
            let [r, z] = profile.at(sigma);
            [r * a.cos(), r * a.sin(), z]
        })
        .collect();
    let surfaces = vec![fine_disk(len, 40, 96), fine_vase(&profile, 72, 96)];
    (quads, vec![disk, vase], surfaces, 0.06)
}

// ---- heads --------------------------------------------------------------------------------

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn len3(a: V3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Approximate signed distance to an ellipsoid (centre c, radii r).
fn ellipsoid(p: V3, c: V3, r: V3) -> f64 {
    let q = sub(p, c);
    let k0 = len3([q[0] / r[0], q[1] / r[1], q[2] / r[2]]);
    let k1 = len3([q[0] / (r[0] * r[0]), q[1] / (r[1] * r[1]), q[2] / (r[2] * r[2])]);
    if k1 == 0.0 {
        return -r[0].min(r[1]).min(r[2]);
    }
    k0 * (k0 - 1.0) / k1
}

/// Distance to a capsule from a to b with radii ra, rb (a rounded cone, approximately).
fn capsule(p: V3, a: V3, b: V3, ra: f64, rb: f64) -> f64 {
    let ab = sub(b, a);
    let ap = sub(p, a);
    let h = ((ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]))
        .clamp(0.0, 1.0);
    len3([ap[0] - h * ab[0], ap[1] - h * ab[1], ap[2] - h * ab[2]]) - (ra + h * (rb - ra))
}

/// Polynomial smooth minimum (union) with blend radius k.
fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
    b + (a - b) * h - k * h * (1.0 - h)
}
/// Smooth subtraction of b from a.
fn ssub(a: f64, b: f64, k: f64) -> f64 {
    -smin(-a, b, k)
}

/// One primitive of a head: an ellipsoid, a sphere or a rounded cone (capsule), mirrored in
/// x = 0 or not, smoothly added (or carved with `carve`) with blend radius `k`.
#[derive(Clone, Copy)]
enum Prim {
    Ell(V3, V3),
    Cap(V3, V3, f64, f64),
    /// A layer of thickness t over an ellipsoid, growing smoothly from nothing at the
    /// plane n·p = offset to t at 0.25 beyond it (on the side n points to).
    Layer(V3, V3, f64, V3, f64),
}

#[derive(Clone, Copy)]
struct Part {
    prim: Prim,
    mirror: bool,
    k: f64,
    carve: bool,
}

/// A procedural head: parts blended in order, the neck cut off smoothly at `bottom`.
/// x: left–right, y: up, z: forward (the face looks along +z).
struct Head {
    parts: Vec<Part>,
    bottom: f64,
}

/// The proportions of one head (lengths in units of ≈ 10 cm).
struct Look {
    cranium: (V3, V3),
    face: (V3, V3),
    jaw: (V3, V3),
    cheek: (V3, V3),
    /// Brow ridge: height, how far it stands out, half width, radius.
    brow: (f64, f64, f64, f64),
    /// Nose: bridge height, tip height, how far the tip stands out, bridge and tip radii.
    nose: (f64, f64, f64, f64, f64),
    /// Lips: mouth height, how far they stand out, half width, radius.
    lips: (f64, f64, f64, f64),
    /// Chin: height, how far it stands out, radius.
    chin: (f64, f64, f64),
    /// Eyes: x, y, socket radius.
    eye: (f64, f64, f64),
    /// Ears: height, z, half height, half depth, thickness.
    ear: (f64, f64, f64, f64, f64),
    /// Neck: radius, z of its axis.
    neck: (f64, f64),
    /// A bun of hair at the back: centre, radius.
    bun: Option<(V3, f64)>,
    /// Hair: thickness over the cranium, hairline height at the forehead and at the nape.
    hair: (f64, f64, f64),
}

fn part(prim: Prim, mirror: bool, k: f64) -> Part {
    Part { prim, mirror, k, carve: false }
}

impl Head {
    fn sdf(&self, p: V3) -> f64 {
        let mut d = f64::INFINITY;
        for pt in &self.parts {
            let q = if pt.mirror { [p[0].abs(), p[1], p[2]] } else { p };
            let e = match pt.prim {
                Prim::Ell(c, r) => ellipsoid(q, c, r),
                Prim::Cap(a, b, ra, rb) => capsule(q, a, b, ra, rb),
                Prim::Layer(c, r, t, n, off) => {
                    let u = ((n[0] * q[0] + n[1] * q[1] + n[2] * q[2] - off) / 0.25).clamp(0.0, 1.0);
                    let w = t * u * u * (3.0 - 2.0 * u);
                    ellipsoid(q, c, [r[0] + w, r[1] + w, r[2] + w])
                }
            };
            d = if d.is_infinite() {
                e
            } else if pt.carve {
                ssub(d, e, pt.k)
            } else {
                smin(d, e, pt.k)
            };
        }
        -smin(-d, p[1] - self.bottom, 0.15)
    }

    /// The first surface point along the ray from far out towards `o` in direction −u:
    /// the distance from o.
    fn outer(&self, o: V3, u: V3, far: f64) -> f64 {
        let at = |t: f64| self.sdf([o[0] + t * u[0], o[1] + t * u[1], o[2] + t * u[2]]);
        let mut t = far;
        let step = 0.004;
        while t > 0.0 && at(t) > 0.0 {
            t -= step;
        }
        let (mut lo, mut hi) = (t.max(0.0), t + step);
        for _ in 0..40 {
            let m = 0.5 * (lo + hi);
            if at(m) > 0.0 {
                hi = m;
            } else {
                lo = m;
            }
        }
        0.5 * (lo + hi)
    }

    fn radial(&self, centre: V3, u: V3) -> f64 {
        self.outer(centre, u, 2.2)
    }

    fn new(l: &Look) -> Head {
        let mut parts = vec![
            part(Prim::Ell(l.cranium.0, l.cranium.1), false, 0.1),
            part(Prim::Ell(l.face.0, l.face.1), false, 0.14),
            part(Prim::Ell(l.jaw.0, l.jaw.1), true, 0.14),
            part(Prim::Ell(l.cheek.0, l.cheek.1), true, 0.1),
            part(Prim::Cap([0.0, 0.1, l.neck.1], [0.0, -1.25, l.neck.1], l.neck.0, l.neck.0 * 1.08), false, 0.16),
        ];
        {
            // A layer of hair over the cranium above the plane through the two hairline points.
            let (t, yf, yb) = l.hair;
            let (c, r) = l.cranium;
            let (zf, zb) = (c[2] + r[2], c[2] - r[2]);
            let (dy, dz) = (yf - yb, zf - zb);
            let len = (dy * dy + dz * dz).sqrt();
            let n = [0.0, dz / len, -dy / len];
            let off = n[1] * yf + n[2] * (zf - 0.1);
            parts.push(part(Prim::Layer(c, r, t, n, off), false, 0.01));
        }
        if let Some((c, r)) = l.bun {
            parts.push(part(Prim::Ell(c, [r, 0.9 * r, 0.8 * r]), false, 0.12));
        }
        let base = Head { parts: parts.clone(), bottom: -1.3 };
        // Where the base head's front is at height y (x = x0), and its side at (y, z).
        let front = |x0: f64, y: f64| base.outer([x0, y, 0.0], [0.0, 0.0, 1.0], 2.0);
        let side = |y: f64, z: f64| base.outer([0.0, y, z], [1.0, 0.0, 0.0], 2.0);
        let (by, bo, bw, br) = l.brow;
        let zb = front(0.0, by);
        parts.push(part(
            Prim::Cap([0.0, by, zb + bo - br], [bw, by - 0.03, zb + bo - br - 0.12], br, 0.6 * br),
            true,
            0.08,
        ));
        let (ex, ey, er) = l.eye;
        let ze = front(ex, ey);
        parts.push(Part {
            prim: Prim::Ell([ex, ey, ze + 0.2 * er], [1.25 * er, 0.9 * er, er]),
            mirror: true,
            k: 0.05,
            carve: true,
        });
        parts.push(part(Prim::Ell([ex, ey, ze - 0.8 * er], [0.8 * er, 0.7 * er, 0.8 * er]), true, 0.03));
        // Upper eyelid.
        parts.push(part(
            Prim::Cap(
                [ex - 0.9 * er, ey + 0.35 * er, ze - 0.3 * er],
                [ex + 0.9 * er, ey + 0.45 * er, ze - 0.35 * er],
                0.3 * er,
                0.25 * er,
            ),
            true,
            0.03,
        ));
        let (ny, ty, to, nr0, nr1) = l.nose;
        let (zn, zt) = (front(0.0, ny), front(0.0, ty));
        parts.push(part(Prim::Cap([0.0, ny, zn - nr0], [0.0, ty, zt + to - nr1], nr0, nr1), false, 0.06));
        parts.push(part(
            Prim::Ell([0.75 * nr1 + 0.02, ty - 0.02, zt + 0.45 * to], [0.6 * nr1, 0.5 * nr1, 0.6 * nr1]),
            true,
            0.05,
        ));
        let (my, mo, mw, mr) = l.lips;
        let zm = front(0.0, my);
        parts.push(part(
            Prim::Cap([0.0, my + 0.03, zm + mo - mr], [mw, my + 0.01, zm + mo - mr - 0.1], mr, 0.4 * mr),
            true,
            0.04,
        ));
        parts.push(part(
            Prim::Cap(
                [0.0, my - 0.04, zm + mo - 1.1 * mr],
                [0.85 * mw, my - 0.02, zm + mo - 1.1 * mr - 0.09],
                1.15 * mr,
                0.4 * mr,
            ),
            true,
            0.04,
        ));
        parts.push(Part {
            prim: Prim::Cap([0.0, my - 0.005, zm + mo + 0.01], [mw, my + 0.01, zm + mo - 0.09], 0.012, 0.008),
            mirror: true,
            k: 0.015,
            carve: true,
        });
        let (cy, co, cr) = l.chin;
        let zc = front(0.0, cy);
        parts.push(part(Prim::Ell([0.0, cy, zc + co - cr], [1.3 * cr, cr, cr]), false, 0.08));
        let (ay, az, ah, ad, at) = l.ear;
        let xs = side(ay, az);
        parts.push(part(Prim::Ell([xs + 0.5 * at, ay, az], [at, ah, ad]), true, 0.06));
        parts.push(Part {
            prim: Prim::Ell([xs + 1.3 * at, ay + 0.02, az + 0.01], [0.5 * at, 0.7 * ah, 0.6 * ad]),
            mirror: true,
            k: 0.03,
            carve: true,
        });
        Head { parts, bottom: -1.3 }
    }
}

fn man() -> Head {
    Head::new(&Look {
        cranium: ([0.0, 0.2, -0.1], [0.74, 0.84, 0.92]),
        face: ([0.0, -0.18, 0.2], [0.62, 0.66, 0.6]),
        jaw: ([0.22, -0.62, 0.2], [0.28, 0.24, 0.44]),
        cheek: ([0.36, -0.12, 0.42], [0.2, 0.16, 0.2]),
        brow: (0.2, 0.06, 0.36, 0.07),
        nose: (0.12, -0.26, 0.24, 0.055, 0.085),
        lips: (-0.5, 0.03, 0.22, 0.035),
        chin: (-0.8, 0.06, 0.13),
        eye: (0.26, 0.04, 0.1),
        ear: (-0.04, -0.08, 0.26, 0.15, 0.05),
        neck: (0.45, -0.1),
        bun: None,
        hair: (0.04, 0.62, -0.3),
    })
}

fn woman() -> Head {
    Head::new(&Look {
        cranium: ([0.0, 0.27, -0.14], [0.68, 0.86, 0.96]),
        face: ([0.0, -0.12, 0.2], [0.54, 0.62, 0.58]),
        jaw: ([0.14, -0.56, 0.22], [0.22, 0.2, 0.42]),
        cheek: ([0.34, -0.04, 0.44], [0.2, 0.16, 0.2]),
        brow: (0.22, 0.02, 0.3, 0.045),
        nose: (0.1, -0.2, 0.16, 0.04, 0.065),
        lips: (-0.44, 0.045, 0.18, 0.045),
        chin: (-0.74, 0.03, 0.1),
        eye: (0.24, 0.06, 0.105),
        ear: (0.0, -0.1, 0.2, 0.12, 0.04),
        neck: (0.36, -0.14),
        bun: Some(([0.0, 0.42, -0.98], 0.3)),
        hair: (0.075, 0.58, -0.6),
    })
}

const HEAD_CENTRE: V3 = [0.0, -0.1, 0.05];

/// Unit direction u moved towards +z: its angle θ from +z becomes θ − β·sin θ, so the fine
/// samples are 1/(1 − β) times denser on the face and sparser at the back.
fn face_warp(u: V3, beta: f64) -> V3 {
    let th = u[2].clamp(-1.0, 1.0).acos();
    let s = (u[0] * u[0] + u[1] * u[1]).sqrt();
    if s < 1e-12 {
        return u;
    }
    let t2 = th - beta * th.sin();
    [u[0] / s * t2.sin(), u[1] / s * t2.sin(), t2.cos()]
}

fn head_surface(h: &Head, m: usize) -> TriSurface {
    let (q, mut dirs) = cube_sphere(m);
    for u in dirs.chunks_exact_mut(3) {
        let w = face_warp([u[0], u[1], u[2]], 0.4);
        u.copy_from_slice(&w);
    }
    let pos: Vec<f64> = dirs
        .chunks_exact(3)
        .flat_map(|u| {
            let u = [u[0], u[1], u[2]];
            let r = h.radial(HEAD_CENTRE, u);
            [HEAD_CENTRE[0] + r * u[0], HEAD_CENTRE[1] + r * u[1], HEAD_CENTRE[2] + r * u[2]]
        })
        .collect();
    quads_to_surface(&q, &pos)
}

fn heads() -> Demo {
    let (quads, dirs) = cube_sphere(3);
    let mut keys: Vec<Vec<f64>> = Vec::new();
    let mut surfaces = Vec::new();
    for h in [man(), woman()] {
        keys.push(
            dirs.chunks_exact(3)
                .flat_map(|u| {
                    let u = [u[0], u[1], u[2]];
                    let r = h.radial(HEAD_CENTRE, u);
                    [HEAD_CENTRE[0] + r * u[0], HEAD_CENTRE[1] + r * u[1], HEAD_CENTRE[2] + r * u[2]]
                })
                .collect(),
        );
        surfaces.push(head_surface(&h, 40));
    }
    // The second head also turns 70° about the vertical (y) axis: the linear blend cuts
    // the chord and shrinks the head half-way, the least-energy path turns it.
    rotate_y(&mut keys[1], HEAD_TURN);
    rotate_y(&mut surfaces[1].positions, HEAD_TURN);
    (quads, keys, surfaces, 0.06)
}

/// How far the second head is turned, in radians.
const HEAD_TURN: f64 = 70.0 * PI / 180.0;

/// Rotate points (x, y, z back to back) by `angle` about the vertical axis through
/// `HEAD_CENTRE`.
fn rotate_y(p: &mut [f64], angle: f64) {
    let (c, s) = (angle.cos(), angle.sin());
    for q in p.chunks_exact_mut(3) {
        let (x, z) = (q[0] - HEAD_CENTRE[0], q[2] - HEAD_CENTRE[2]);
        q[0] = HEAD_CENTRE[0] + c * x + s * z;
        q[2] = HEAD_CENTRE[2] - s * x + c * z;
    }
}

// ---- main ---------------------------------------------------------------------------------

fn report(name: &str, quads: &[[usize; 4]], keys: &[Vec<f64>], surfaces: &[TriSurface], thickness: f64) {
    let dirs: Vec<Vec<f64>> = keys.iter().map(|x| default_directors(quads, x, 0.5 * thickness)).collect();
    let opts = SurfaceOptions::default();
    let t0 = Instant::now();
    match SurfaceModel::new(quads, keys, &dirs, surfaces, &opts) {
        Ok(m) => {
            let dt = t0.elapsed().as_secs_f64();
            println!(
                "{name}: {} quads, k = {}, {} grid vertices, {} triangles; maps built in {:.3} s",
                quads.len(),
                opts.resolution,
                m.n_vertices(),
                m.triangles().len(),
                dt
            );
            for (k, f) in surfaces.iter().enumerate() {
                let e = m.elevation_map(k);
                let hd = hausdorff(&m.key_surface(k), f);
                let bare = TriSurface::new(
                    m.surface(m.key(k).0, m.key(k).1, &vec![0.0; m.n_vertices()]).unwrap(),
                    m.triangles().to_vec(),
                )
                .unwrap();
                let hb = hausdorff(&bare, f);
                if let Ok(dir) = std::env::var("GEN_REBUILT") {
                    // The rebuilt key and its bare patches, for looking at.
                    let _ = std::fs::write(format!("{dir}/{name}-{k}-rebuilt.obj"), write_obj(&m.key_surface(k), 4));
                    let _ = std::fs::write(format!("{dir}/{name}-{k}-patches.obj"), write_obj(&bare, 4));
                }
                if std::env::var("GEN_DEBUG").is_ok() {
                    let rb = m.key_surface(k);
                    for (what, a, b) in [("rebuilt→fine", &rb, f), ("fine→rebuilt", f, &rb)] {
                        let bvh = b.bvh();
                        let mut w = (0.0, [0.0; 3]);
                        for i in 0..a.n_vertices() {
                            let d = bvh.closest(a.vertex(i)).unwrap().0;
                            if d > w.0 {
                                w = (d, a.vertex(i));
                            }
                        }
                        println!("    {what}: worst {:.4} at {:.3?}", w.0, w.1);
                    }
                    let miss: Vec<usize> = (0..m.n_vertices()).filter(|&v| e.missed[v]).collect();
                    if let Some(&v) = miss.first() {
                        println!(
                            "    first missed vertex {v} at {:.3?} (owner quad {})",
                            &m.key_surface(k).vertex(v),
                            m.grid().owner(v)
                        );
                    }
                }
                println!(
                    "  key {k}: {} fine triangles, {} missed, {} multiple crossings, {} fine vertices uncovered; \
                     Hausdorff rebuilt {:.4} % of the diagonal (patches alone {:.3} %)",
                    f.triangles.len(),
                    e.n_missed(),
                    e.multiple,
                    e.uncovered,
                    100.0 * hd / f.diagonal(),
                    100.0 * hb / f.diagonal()
                );
            }
        }
        Err(e) => println!("{name}: elevation maps FAILED: {e}"),
    }
    let json = problem_json(quads, keys, thickness, 64);
    match morph_core::Problem::from_json(&json) {
        Ok(_) => println!("  {name}.json validates"),
        Err(e) => println!("  {name}.json does NOT validate with this build: {e}"),
    }
}

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "web/demos/3d".into());
    let out = Path::new(&out);
    std::fs::create_dir_all(out).expect("create the output folder");
    for (name, (quads, keys, surfaces, thickness)) in [("vase", vase()), ("heads", heads())] {
        std::fs::write(out.join(format!("{name}.json")), problem_json(&quads, &keys, thickness, 64)).unwrap();
        for (k, s) in surfaces.iter().enumerate() {
            std::fs::write(out.join(format!("{name}-{k}.obj")), write_obj(s, 4)).unwrap();
        }
        report(name, &quads, &keys, &surfaces, thickness);
    }
}
