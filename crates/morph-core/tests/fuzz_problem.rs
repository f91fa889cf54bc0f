//! Corrupt a valid problem (the bar of bar-arch.json) at random and check that parsing never
//! panics, and that whatever it accepts satisfies the validation invariants, checked here
//! independently of the crate's own geometry code.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::sync::OnceLock;

use morph_core::error::MorphError;
use morph_core::material::Material;
use morph_core::problem::{self, Problem};
use proptest::prelude::*;
use proptest::sample::Index;
use serde_json::json;

fn bar_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| {
        let path = common::cases_dir().join("bar-arch.json");
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    })
}

fn bar() -> &'static Problem {
    static BAR: OnceLock<Problem> = OnceLock::new();
    BAR.get_or_init(|| Problem::from_json(bar_text()).expect("bar-arch.json is valid"))
}

/// det J of the bilinear map at (ξ, η), by central differences of the map itself (exact up
/// to rounding, the map being linear in each variable).
fn det_j(p: &[[f64; 2]; 4], xi: f64, eta: f64) -> f64 {
    let map = |s: f64, t: f64| {
        let n = [(1.0 - s) * (1.0 - t), (1.0 + s) * (1.0 - t), (1.0 + s) * (1.0 + t), (1.0 - s) * (1.0 + t)];
        let mut x = [0.0; 2];
        for a in 0..4 {
            x[0] += 0.25 * n[a] * p[a][0];
            x[1] += 0.25 * n[a] * p[a][1];
        }
        x
    };
    let h = 0.5;
    let (xp, xm, yp, ym) = (map(xi + h, eta), map(xi - h, eta), map(xi, eta + h), map(xi, eta - h));
    let dxi = [(xp[0] - xm[0]) / (2.0 * h), (xp[1] - xm[1]) / (2.0 * h)];
    let deta = [(yp[0] - ym[0]) / (2.0 * h), (yp[1] - ym[1]) / (2.0 * h)];
    dxi[0] * deta[1] - dxi[1] * deta[0]
}

/// What an accepted problem must satisfy.
fn check_invariants(p: &Problem) {
    let n = p.mesh.n_nodes;
    assert!((2..=problem::MAX_KEYS).contains(&p.keys.len()));
    assert!(!p.mesh.quads.is_empty() && p.mesh.quads.len() <= problem::MAX_QUADS);
    assert!(n <= problem::MAX_NODES);
    assert!((1..=problem::MAX_STEPS).contains(&p.steps));
    assert_eq!(p.n_frames(), (p.keys.len() - 1) * p.steps + 1);
    assert!(p.n_frames() * n <= problem::MAX_FRAMES_TIMES_NODES);
    assert!(p.material.young > 0.0 && p.material.young.is_finite());
    assert!(p.material.poisson > -1.0 && p.material.poisson < 0.5);
    assert!(p.pins.windows(2).all(|w| w[0] < w[1]), "pins sorted, unique");
    assert!(p.pins.iter().all(|&a| a < n));
    let mut used = vec![false; n];
    for q in &p.mesh.quads {
        for i in 0..4 {
            assert!(q[i] < n, "index in range");
            assert!(!q[i + 1..].contains(&q[i]), "distinct corners");
            used[q[i]] = true;
        }
    }
    assert!(used.iter().all(|&u| u), "every node used");
    let g = 1.0 / 3f64.sqrt();
    for (k, x) in p.keys.iter().enumerate() {
        assert_eq!(x.len(), 2 * n);
        assert!(x.iter().all(|v| v.is_finite()));
        for (e, q) in p.mesh.quads.iter().enumerate() {
            let pts = q.map(|a| [x[2 * a], x[2 * a + 1]]);
            let area2: f64 = (0..4).map(|i| pts[i][0] * pts[(i + 1) % 4][1] - pts[(i + 1) % 4][0] * pts[i][1]).sum();
            assert!(area2 > 0.0, "key {k} quad {e}: counter-clockwise");
            for (s, t) in [(-g, -g), (g, -g), (g, g), (-g, g)] {
                assert!(det_j(&pts, s, t) > 0.0, "key {k} quad {e}: det J > 0 at ({s}, {t})");
            }
        }
    }
}

/// Parse must not panic; on success the result must be valid and round-trip.
fn check_parse(text: &str) -> Result<Problem, MorphError> {
    let r = Problem::from_json(text);
    if let Ok(p) = &r {
        check_invariants(p);
        assert_eq!(&Problem::from_json(&p.to_json()).expect("to_json output parses"), p);
    }
    r
}

const INTERESTING: &[u8] = b"0123456789-+.eE,:[]{}\" \nantrufl\\";

#[derive(Clone, Debug)]
enum ByteEdit {
    Replace(Index, u8),
    Insert(Index, u8),
    Delete(Index),
    /// Copy a short run of the text elsewhere (duplicates brackets, numbers, fields).
    Splice(Index, Index, usize),
}

fn byte_edit() -> impl Strategy<Value = ByteEdit> {
    let byte = prop_oneof![3 => proptest::sample::select(INTERESTING), 1 => any::<u8>()];
    prop_oneof![
        (any::<Index>(), byte.clone()).prop_map(|(i, b)| ByteEdit::Replace(i, b)),
        (any::<Index>(), byte).prop_map(|(i, b)| ByteEdit::Insert(i, b)),
        any::<Index>().prop_map(ByteEdit::Delete),
        (any::<Index>(), any::<Index>(), 1usize..24).prop_map(|(a, b, l)| ByteEdit::Splice(a, b, l)),
    ]
}

fn apply_bytes(text: &str, edits: &[ByteEdit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        if b.is_empty() {
            break;
        }
        match e {
            ByteEdit::Replace(i, c) => {
                let i = i.index(b.len());
                b[i] = *c;
            }
            ByteEdit::Insert(i, c) => {
                let i = i.index(b.len() + 1);
                b.insert(i, *c);
            }
            ByteEdit::Delete(i) => {
                let i = i.index(b.len());
                b.remove(i);
            }
            ByteEdit::Splice(from, to, len) => {
                let from = from.index(b.len());
                let run: Vec<u8> = b[from..(from + len).min(b.len())].to_vec();
                let to = to.index(b.len() + 1);
                b.splice(to..to, run);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

#[derive(Clone, Debug)]
enum Edit {
    Corner(Index, Index, usize),
    Coord(Index, Index, bool, f64),
    /// Move a node onto another node's position (in one key).
    Collapse(Index, Index, Index),
    RotateCorners(Index, usize),
    ReverseCorners(Index),
    SwapCorners(Index, Index, Index),
    SwapQuads(Index, Index),
    DropQuad(Index),
    DropKey(Index),
    DropNode(Index),
    Steps(usize),
    Pin(usize),
    Material(f64, f64),
}

fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => proptest::sample::select(vec![
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, 1e300, -1e300, 1e30, 1e31,
            f64::MAX, f64::MIN_POSITIVE, 5e-324, 1e-12,
        ]),
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        3 => (any::<Index>(), any::<Index>(), prop_oneof![0usize..30, Just(usize::MAX)]).prop_map(|(q, c, v)| Edit::Corner(q, c, v)),
        4 => (any::<Index>(), any::<Index>(), any::<bool>(), coordinate()).prop_map(|(k, a, y, v)| Edit::Coord(k, a, y, v)),
        1 => (any::<Index>(), any::<Index>(), any::<Index>()).prop_map(|(k, a, b)| Edit::Collapse(k, a, b)),
        2 => (any::<Index>(), 0usize..4).prop_map(|(q, r)| Edit::RotateCorners(q, r)),
        1 => any::<Index>().prop_map(Edit::ReverseCorners),
        1 => (any::<Index>(), any::<Index>(), any::<Index>()).prop_map(|(q, i, j)| Edit::SwapCorners(q, i, j)),
        2 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Edit::SwapQuads(a, b)),
        1 => any::<Index>().prop_map(Edit::DropQuad),
        1 => any::<Index>().prop_map(Edit::DropKey),
        1 => any::<Index>().prop_map(Edit::DropNode),
        1 => prop_oneof![0usize..4, 1020usize..1030, Just(usize::MAX)].prop_map(Edit::Steps),
        2 => prop_oneof![0usize..30, Just(usize::MAX)].prop_map(Edit::Pin),
        1 => (prop_oneof![-1.0..5.0f64, Just(f64::NAN), Just(f64::INFINITY)], prop_oneof![-1.5..1.0f64, Just(0.5), Just(-1.0), Just(f64::NAN)])
            .prop_map(|(e, nu)| Edit::Material(e, nu)),
    ]
}

/// Raw problem data, before validation.
#[derive(Clone, Debug)]
struct Raw {
    quads: Vec<[usize; 4]>,
    keys: Vec<Vec<f64>>,
    material: Material,
    steps: usize,
    pins: Vec<usize>,
}

fn apply(edits: &[Edit]) -> Raw {
    let p = bar();
    let mut r =
        Raw { quads: p.mesh.quads.clone(), keys: p.keys.clone(), material: p.material, steps: p.steps, pins: vec![] };
    for e in edits {
        let nq = r.quads.len();
        let nk = r.keys.len();
        let nn = r.keys.first().map_or(0, |k| k.len() / 2);
        match e {
            Edit::Corner(q, c, v) if nq > 0 => r.quads[q.index(nq)][c.index(4)] = *v,
            Edit::Coord(k, a, y, v) if nk > 0 => {
                let key = &mut r.keys[k.index(nk)];
                if key.len() >= 2 {
                    let a = a.index(key.len() / 2);
                    key[2 * a + *y as usize] = *v;
                }
            }
            Edit::Collapse(k, a, b) if nk > 0 && r.keys[k.index(nk)].len() >= 2 => {
                let k = k.index(nk);
                let m = r.keys[k].len() / 2;
                let (a, b) = (a.index(m), b.index(m));
                r.keys[k][2 * a] = r.keys[k][2 * b];
                r.keys[k][2 * a + 1] = r.keys[k][2 * b + 1];
            }
            Edit::RotateCorners(q, s) if nq > 0 => r.quads[q.index(nq)].rotate_left(*s),
            Edit::ReverseCorners(q) if nq > 0 => r.quads[q.index(nq)].reverse(),
            Edit::SwapCorners(q, i, j) if nq > 0 => r.quads[q.index(nq)].swap(i.index(4), j.index(4)),
            Edit::SwapQuads(a, b) if nq > 0 => r.quads.swap(a.index(nq), b.index(nq)),
            Edit::DropQuad(q) if nq > 0 => {
                r.quads.remove(q.index(nq));
            }
            Edit::DropKey(k) if nk > 0 => {
                r.keys.remove(k.index(nk));
            }
            Edit::DropNode(a) if nk > 0 && nn > 0 => {
                // From every key or just the last one (a count mismatch).
                let a = a.index(nn);
                let only = a % 3 == 0;
                for (k, key) in r.keys.iter_mut().enumerate() {
                    if (!only || k == nk - 1) && key.len() >= 2 * a + 2 {
                        key.drain(2 * a..2 * a + 2);
                    }
                }
            }
            Edit::Steps(s) => r.steps = *s,
            Edit::Pin(a) => r.pins.push(*a),
            Edit::Material(e, nu) => r.material = Material { young: *e, poisson: *nu },
            _ => {}
        }
    }
    r
}

/// The same raw data as a problem file, when JSON can hold it (no NaN / ∞).
fn raw_json(r: &Raw) -> Option<String> {
    let all = r.keys.iter().flatten().chain([&r.material.young, &r.material.poisson]);
    if !all.into_iter().all(|v| v.is_finite()) {
        return None;
    }
    let keys: Vec<Vec<[f64; 2]>> = r.keys.iter().map(|k| k.chunks(2).map(|c| [c[0], c[1]]).collect()).collect();
    Some(
        json!({
            "format": "actual-morph/problem", "version": 1,
            "quads": r.quads, "keys": keys,
            "material": {"young": r.material.young, "poisson": r.material.poisson},
            "steps": r.steps, "pins": r.pins,
        })
        .to_string(),
    )
}

/// Cases per property: the base count times `MORPH_FUZZ_SCALE` (default 1; the README's
/// longer run sets it to 100).
fn cases(base: u32) -> u32 {
    let k = std::env::var("MORPH_FUZZ_SCALE").ok().and_then(|v| v.parse::<u32>().ok()).unwrap_or(1);
    base.saturating_mul(k.max(1))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(1000), max_shrink_iters: 2000, ..ProptestConfig::default() })]

    /// Random byte edits of the JSON text.
    #[test]
    fn byte_edits_never_panic(edits in proptest::collection::vec(byte_edit(), 1..6)) {
        let text = apply_bytes(bar_text(), &edits);
        let _ = check_parse(&text);
    }

    /// Random index, coordinate, ordering, count and option edits, through both
    /// `Problem::new` (NaN and ∞ included) and the JSON reader, which must agree.
    #[test]
    fn structured_edits_never_panic(edits in proptest::collection::vec(edit(), 1..5)) {
        let r = apply(&edits);
        let typed = Problem::new(r.quads.clone(), r.keys.clone(), r.material, r.steps, r.pins.clone());
        if let Ok(p) = &typed {
            check_invariants(p);
        }
        if let Some(text) = raw_json(&r) {
            prop_assert_eq!(check_parse(&text), typed);
        } else {
            prop_assert!(typed.is_err(), "non-finite data accepted");
        }
    }

    /// Reordering the quads or rotating their corners never changes validity.
    #[test]
    fn quad_reorderings_stay_valid(
        order in Just((0..bar().mesh.quads.len()).collect::<Vec<_>>()).prop_shuffle(),
        rotations in proptest::collection::vec(0usize..4, 14),
    ) {
        let p = bar();
        let quads: Vec<[usize; 4]> = order.iter().zip(&rotations).map(|(&q, &r)| {
            let mut c = p.mesh.quads[q];
            c.rotate_left(r);
            c
        }).collect();
        let q = Problem::new(quads, p.keys.clone(), p.material, p.steps, p.pins.clone()).unwrap();
        check_invariants(&q);
    }

    /// Short strings of JSON-ish characters.
    #[test]
    fn junk_never_panics(text in "[\\[\\]{}\",:0-9a-z .eE+-]{0,48}") {
        let _ = check_parse(&text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(40), max_shrink_iters: 100, ..ProptestConfig::default() })]

    /// Whatever the edits let through solves (at 4 steps) without a false success: a
    /// converged report has every number finite and no collapsed or inverted frame, and a
    /// failure is a named error, never `cancelled` (nobody cancels here).
    #[test]
    fn accepted_edits_solve_without_false_success(edits in proptest::collection::vec(edit(), 1..4)) {
        use morph_core::solve::{solve, SolveOptions};
        let r = apply(&edits);
        if let Ok(p) = Problem::new(r.quads, r.keys, r.material, r.steps, r.pins) {
            let opts = SolveOptions { steps: Some(4), ..SolveOptions::default() };
            match solve(&p, &opts, &mut |_| true) {
                Ok(sol) if sol.report.converged => {
                    prop_assert!(sol.energy.is_finite() && sol.step_energy.iter().all(|e| e.is_finite()));
                    prop_assert!(sol.report.levels.iter().all(|l| l.energy.is_finite() && l.gradient_norm.is_finite()));
                    let m = morph_core::metrics::compute(&p, sol.report.energy, &sol.path);
                    prop_assert_eq!(m.inverted_count, 0);
                    prop_assert!(m.area_change.iter().all(|v| v.is_finite()));
                }
                Ok(_) => {}
                Err(e) => prop_assert_ne!(e.code(), "cancelled", "{}", e),
            }
        }
    }
}

#[test]
fn the_bar_satisfies_the_invariants() {
    check_invariants(bar());
}

/// The corruptions reach the accepting path and most of the named errors (so the
/// properties above are not vacuous).
#[test]
fn corruptions_cover_the_errors() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    use std::collections::BTreeMap;
    let mut runner = TestRunner::deterministic();
    let mut seen: BTreeMap<&'static str, usize> = BTreeMap::new();
    let structured = proptest::collection::vec(edit(), 1..5);
    for _ in 0..2000 {
        let r = apply(&structured.new_tree(&mut runner).unwrap().current());
        let code = match Problem::new(r.quads, r.keys, r.material, r.steps, r.pins) {
            Ok(_) => "ok",
            Err(e) => e.code(),
        };
        *seen.entry(code).or_default() += 1;
    }
    let bytes = proptest::collection::vec(byte_edit(), 1..6);
    let mut seen_bytes: BTreeMap<&'static str, usize> = BTreeMap::new();
    for _ in 0..2000 {
        let text = apply_bytes(bar_text(), &bytes.new_tree(&mut runner).unwrap().current());
        let code = match Problem::from_json(&text) {
            Ok(_) => "ok",
            Err(e) => e.code(),
        };
        *seen_bytes.entry(code).or_default() += 1;
    }
    eprintln!("structured edits: {seen:?}\nbyte edits: {seen_bytes:?}");
    for code in [
        "ok",
        "too-few-keys",
        "node-count-mismatch",
        "too-large",
        "index-out-of-range",
        "repeated-node",
        "unused-node",
        "non-finite-coordinate",
        "clockwise-quad",
        "degenerate-quad",
        "self-intersecting-quad",
        "bad-material",
        "zero-steps",
        "bad-pin",
    ] {
        assert!(seen.contains_key(code), "structured edits never gave {code}: {seen:?}");
    }
    for code in ["ok", "malformed-json", "wrong-format"] {
        assert!(seen_bytes.contains_key(code), "byte edits never gave {code}: {seen_bytes:?}");
    }
}
