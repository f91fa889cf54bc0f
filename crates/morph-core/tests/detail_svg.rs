//! SVG path data → outlines: every command, flattening accuracy, named errors with positions.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::detail::outline::{point_segment_distance, ring_area};
use morph_core::detail::{parse_svg_path, Flatten, Outline};
use morph_core::MorphError;

const TOL: Flatten = Flatten::Tolerance(1e-3);

fn close(a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
    (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol
}

/// Distance from p to an open polyline.
fn polyline_distance(pts: &[[f64; 2]], p: [f64; 2]) -> f64 {
    pts.windows(2).map(|w| point_segment_distance(p, w[0], w[1])).fold(f64::INFINITY, f64::min)
}

fn err_pos(d: &str) -> (usize, String) {
    match parse_svg_path(d, TOL) {
        Err(MorphError::MalformedSvgPath { pos, message }) => (pos, message),
        other => panic!("{d:?}: expected malformed-svg-path, got {other:?}"),
    }
}

#[test]
fn lines_moves_and_closes() {
    let r = parse_svg_path("M0 0 L1 0 H2 V1 h-1 v1 l-1 0 Z", TOL).unwrap();
    assert_eq!(r, vec![vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]]);
    // Implicit line-tos after M/m, relative after m; a second subpath; the closing point
    // of an explicitly closed ring is not repeated.
    let r = parse_svg_path("m1,1 2,0 0,2 z M 5 5 6 5 6 6 5 5", TOL).unwrap();
    assert_eq!(r.len(), 2);
    assert_eq!(r[0], vec![[1.0, 1.0], [3.0, 1.0], [3.0, 3.0]]);
    assert_eq!(r[1], vec![[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]]);
    // A drawing command after Z starts a new ring at the old start; a lone move-to is dropped.
    let r = parse_svg_path("M0 0 L1 0 L1 1 Z L-1 0 L-1 -1 z M 9 9", TOL).unwrap();
    assert_eq!(r, vec![vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], vec![[0.0, 0.0], [-1.0, 0.0], [-1.0, -1.0]]]);
    // Relative coordinates after z start from the subpath's start.
    let r = parse_svg_path("M1 1 l1 0 l0 1 z m1 1 l1 0 l0 1 z", TOL).unwrap();
    assert_eq!(r[1][0], [2.0, 2.0]);
}

#[test]
fn number_grammar() {
    let r = parse_svg_path("M1.5.5L-1-2l1e1,2E-1 .5-.5z", TOL).unwrap();
    let want = [[1.5, 0.5], [-1.0, -2.0], [9.0, -1.8], [9.5, -2.3]];
    assert_eq!(r[0].len(), 4);
    for (a, b) in r[0].iter().zip(want) {
        assert!(close(*a, b, 1e-12), "{:?}", r[0]);
    }
    let r = parse_svg_path("M+1,+2\n\tL\r3 4,5 6Z", TOL).unwrap();
    assert_eq!(r[0], vec![[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]);
}

#[test]
fn cubic_beziers_are_within_the_tolerance_and_fixed_counts_are_exact() {
    let (p0, c1, c2, p3) = ([0.0, 0.0], [1.0, 2.0], [3.0, -2.0], [4.0, 0.0]);
    let bez = |t: f64| {
        let s = 1.0 - t;
        [0, 1].map(|k| s * s * s * p0[k] + 3.0 * s * s * t * c1[k] + 3.0 * s * t * t * c2[k] + t * t * t * p3[k])
    };
    for tol in [1e-1, 1e-2, 1e-4] {
        let r = parse_svg_path("M0 0 C1 2 3 -2 4 0 L4 -3 Z", Flatten::Tolerance(tol)).unwrap();
        let ring = &r[0];
        assert_eq!(ring[0], p0);
        assert!(ring.contains(&p3));
        let pts: Vec<[f64; 2]> = ring[..ring.len() - 1].to_vec(); // the curve's polyline
        let worst = (0..=2000).map(|i| polyline_distance(&pts, bez(i as f64 / 2000.0))).fold(0.0, f64::max);
        assert!(worst <= tol, "tol {tol}: {worst}, {} points", pts.len());
        // Not absurdly many points: Wang's bound is within a small factor of optimal.
        assert!(pts.len() < 20 + (20.0 / tol.sqrt()) as usize, "{} points", pts.len());
    }
    let r = parse_svg_path("M0 0 C1 2 3 -2 4 0", Flatten::Segments(8)).unwrap();
    assert_eq!(r[0].len(), 9);
    assert!(close(r[0][4], bez(0.5), 1e-15));
    // S reflects the previous cubic's second control point: the join is smooth.
    let r = parse_svg_path("M0 0 C0 1 1 1 1 0 S2 -1 2 0", Flatten::Segments(2)).unwrap();
    // Second curve: (1,0), c1 = (1,-1), c2 = (2,-1), (2,0); at t = ½: (1.5, -0.75).
    assert!(close(r[0][3], [1.5, -0.75], 1e-15), "{:?}", r[0]);
    // S without a previous cubic uses the current point as the first control.
    let r = parse_svg_path("M0 0 S1 1 2 0", Flatten::Segments(2)).unwrap();
    assert!(close(r[0][1], [0.625, 0.375], 1e-15), "{:?}", r[0]);
    // Relative s/c.
    let a = parse_svg_path("M1 1 c0 1 1 1 1 0 s1 -1 1 0", Flatten::Segments(4)).unwrap();
    let b = parse_svg_path("M1 1 C1 2 2 2 2 1 S3 0 3 1", Flatten::Segments(4)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn quadratic_beziers_and_t_reflection() {
    // Q then T: the T control is the reflection (3, -1).
    let r = parse_svg_path("M0 0 Q1 1 2 0 T4 0", Flatten::Segments(2)).unwrap();
    assert_eq!(r[0].len(), 5);
    assert!(close(r[0][1], [1.0, 0.5], 1e-15));
    assert!(close(r[0][3], [3.0, -0.5], 1e-15));
    let a = parse_svg_path("M0 0 q1 1 2 0 t2 0", Flatten::Segments(3)).unwrap();
    let b = parse_svg_path("M0 0 Q1 1 2 0 T4 0", Flatten::Segments(3)).unwrap();
    assert_eq!(a, b);
    // Tolerance: a parabola y = x(2 − x)/2 sampled against the polyline.
    let r = parse_svg_path("M0 0 Q1 1 2 0 Z", Flatten::Tolerance(1e-3)).unwrap();
    let worst = (0..=500)
        .map(|i| 2.0 * i as f64 / 500.0)
        .map(|x| polyline_distance(&r[0], [x, x * (2.0 - x) / 2.0]))
        .fold(0.0, f64::max);
    assert!(worst <= 1e-3, "{worst}");
}

#[test]
fn arcs_full_circle_radius_scaling_and_packed_flags() {
    let r = parse_svg_path("M-1 0 A1 1 0 0 1 1 0 A 1 1 0 0 1 -1 0 Z", Flatten::Tolerance(1e-4)).unwrap();
    assert_eq!(r.len(), 1);
    let ring = &r[0];
    for p in ring {
        assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-12, "{p:?}");
    }
    let area = ring_area(ring).abs();
    assert!((area - std::f64::consts::PI).abs() < 1e-3, "{area}");
    // Chord tolerance: the sagitta of every chord is ≤ 1e-4.
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
        assert!(1.0 - mid[0].hypot(mid[1]) <= 1e-4 + 1e-15);
    }
    // Radii too small are scaled up: a semicircle of radius 1 about (1, 0).
    let r = parse_svg_path("M0 0 A0.1 0.1 0 0 1 2 0 Z", Flatten::Tolerance(1e-4)).unwrap();
    for p in &r[0] {
        assert!(((p[0] - 1.0).hypot(p[1]) - 1.0).abs() < 1e-12, "{p:?}");
    }
    // Rotated ellipse (30°, radii 2 and 1): every point is on one ellipse about some centre.
    let r = parse_svg_path("M0 0 A2 1 30 1 0 1 1 Z", Flatten::Tolerance(1e-4)).unwrap();
    assert!(r[0].len() > 20);
    let (s, c) = 30f64.to_radians().sin_cos();
    let local = |p: [f64; 2]| [c * p[0] + s * p[1], -s * p[0] + c * p[1]];
    // The centre from SVG 1.1 F.6.5, written out here independently.
    let (x1, y1) = {
        let l = local([-0.5, -0.5]);
        (l[0], l[1])
    };
    let (rx, ry) = (2.0f64, 1.0f64);
    let k =
        ((rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1) / (rx * rx * y1 * y1 + ry * ry * x1 * x1)).sqrt();
    let (cx1, cy1) = (k * rx * y1 / ry, -k * ry * x1 / rx); // large ≠ sweep: +k
    let centre = [c * cx1 - s * cy1 + 0.5, s * cx1 + c * cy1 + 0.5];
    for p in &r[0] {
        let l = local([p[0] - centre[0], p[1] - centre[1]]);
        assert!(((l[0] / rx).hypot(l[1] / ry) - 1.0).abs() < 1e-12, "{p:?}");
    }
    // Packed flags and relative arc = the spaced absolute one.
    let a = parse_svg_path("M0 0a1 1 0 00 1 1z", Flatten::Segments(6)).unwrap();
    let b = parse_svg_path("M0 0 A 1 1 0 0 0 1 1 Z", Flatten::Segments(6)).unwrap();
    assert_eq!(a, b);
    // Large-arc flag: the long way round has more turning and more area.
    let small = parse_svg_path("M0 0 A1 1 0 0 1 1 1 Z", Flatten::Tolerance(1e-4)).unwrap();
    let large = parse_svg_path("M0 0 A1 1 0 1 1 1 1 Z", Flatten::Tolerance(1e-4)).unwrap();
    let (sa, la) = (ring_area(&small[0]).abs(), ring_area(&large[0]).abs());
    assert!((sa - (std::f64::consts::FRAC_PI_4 - 0.5)).abs() < 1e-3, "{sa}");
    assert!((la - (3.0 * std::f64::consts::FRAC_PI_4 + 0.5)).abs() < 1e-3, "{la}");
    // A zero radius is a straight line.
    let r = parse_svg_path("M0 0 A0 1 0 0 1 2 0 L1 1 Z", TOL).unwrap();
    assert_eq!(r[0], vec![[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]]);
}

#[test]
fn malformed_path_data_gives_the_position() {
    let cases: &[(&str, usize, &str)] = &[
        ("L 1 1", 0, "move-to"),
        ("  10 10", 2, "move-to"),
        ("M 0 0 L 1", 9, "end of the data"),
        ("M 0 0 X 1 1", 6, "unknown command 'X'"),
        ("M 0 0 L 1 #", 10, "found '#'"),
        ("M 0 0 A 1 1 0 2 0 1 1", 14, "arc flag"),
        ("M1e 2", 2, "exponent"),
        ("M 0 0 L 1 1 Z 3 3", 14, "after Z"),
        ("M 0 0 L 1,,1", 10, "found ','"),
        ("M 0 0 L . 1", 8, "found '.'"),
        ("M 0 0 L 1e999 1", 8, "out of range"),
    ];
    for &(d, pos, msg) in cases {
        let (p, m) = err_pos(d);
        assert_eq!(p, pos, "{d:?}: {m}");
        assert!(m.contains(msg), "{d:?}: {m}");
    }
    let e = parse_svg_path("M 0 0 X", TOL).unwrap_err();
    assert_eq!(e.code(), "malformed-svg-path");
    assert!(e.to_string().contains("position 6"), "{e}");
}

#[test]
fn empty_and_degenerate_outlines_and_bad_flattening() {
    assert_eq!(Outline::from_svg("", TOL).unwrap_err(), MorphError::EmptyOutline { key: None });
    assert_eq!(Outline::from_svg("M 1 1", TOL).unwrap_err().code(), "empty-outline");
    let e = Outline::from_svg("M0 0 L1 1 Z", TOL).unwrap_err();
    assert!(matches!(e, MorphError::DegenerateOutline { ring: 0, .. }), "{e:?}");
    let e = Outline::from_svg("M0 0 L1 0 L1 1 Z M0 0 L1 1 L2 2 Z", TOL).unwrap_err();
    assert!(
        matches!(e, MorphError::DegenerateOutline { ring: 1, ref reason, .. } if reason.contains("zero area")),
        "{e:?}"
    );
    assert_eq!(e.code(), "degenerate-outline");
    let e = Outline::new(vec![vec![[0.0, 0.0], [1.0, f64::NAN], [1.0, 1.0]]]).unwrap_err();
    assert_eq!(e.code(), "degenerate-outline");
    assert_eq!(parse_svg_path("M0 0 L1 1", Flatten::Tolerance(0.0)).unwrap_err().code(), "bad-option");
    assert_eq!(parse_svg_path("M0 0 L1 1", Flatten::Segments(0)).unwrap_err().code(), "bad-option");
    // Duplicates are dropped by validation.
    let o = Outline::new(vec![vec![[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 0.0]]]).unwrap();
    assert_eq!(o.rings[0].len(), 3);
}

/// Random path data (commands, numbers huge, tiny and malformed, arcs, flags): parsing
/// ends fast with an outline or a named error, never a panic (`MORPH_FUZZ_SCALE`
/// multiplies the 500 cases).
#[test]
fn random_path_data_never_panics_and_ends_fast() {
    const TOKENS: [&str; 24] = [
        "M", "m", "L", "l", "H", "h", "V", "v", "C", "c", "S", "s", "Q", "q", "T", "t", "A", "a", "Z", " ", ",", "-",
        ".", "e",
    ];
    const NUMBERS: [&str; 10] = ["0", "1", "-2.5", "1e308", "1e-308", "3.", ".5.5", "1e999", "NaN", "4096"];
    let scale = std::env::var("MORPH_FUZZ_SCALE").ok().and_then(|v| v.parse::<u64>().ok()).unwrap_or(1);
    let mut seed = 0x853c_49e6_748f_ea9bu64;
    let mut next = move |n: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n) as usize
    };
    for _ in 0..500 * scale {
        let mut d = String::from("M0 0");
        for _ in 0..next(40) {
            d.push(' ');
            d.push_str(if next(2) == 0 { TOKENS[next(24)] } else { NUMBERS[next(10)] });
        }
        let flatten = if next(2) == 0 { TOL } else { Flatten::Segments(1 + next(4096)) };
        let t0 = std::time::Instant::now();
        match Outline::from_svg(&d, flatten) {
            Ok(o) => assert!(o.rings.iter().flatten().all(|p| p[0].is_finite() && p[1].is_finite()), "{d}"),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{d}: {:?}", t0.elapsed());
    }
}
