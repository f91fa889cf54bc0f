//! The problem file: the reference cases parse, every named error comes from a minimal bad
//! input, `to_json` round-trips; the path file round-trips; the JSON Schemas agree with
//! the files.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::path::PathBuf;

use morph_core::error::MorphError;
use morph_core::material::Material;
use morph_core::mesh::Mesh;
use morph_core::output::{parse_path_json, path_json};
use morph_core::path::Path;
use morph_core::problem::{self, validate_config, Problem};
use morph_core::solve::Solution;
use morph_core::solve::{Init, LevelReport, Method, SolveReport, StopReason};
use serde_json::{json, Value};

use common::cases_dir;

fn schema_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../schema")
}

/// (file name, text) of every `*.json` in the cases folder.
fn case_files() -> Vec<(String, String)> {
    let dir = cases_dir();
    let mut out: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    out.sort();
    assert!(out.len() >= 4, "expected the reference cases in {}", dir.display());
    out
}

/// The problem files among the cases (reference.json holds energies, not a problem).
fn problem_cases() -> Vec<(String, String)> {
    case_files().into_iter().filter(|(n, _)| n != "reference.json").collect()
}

/// A valid minimal problem: one unit square, moved and turned by 90°.
fn square() -> Value {
    json!({
        "format": "actual-morph/problem", "version": 1,
        "quads": [[0, 1, 2, 3]],
        "keys": [[[0, 0], [1, 0], [1, 1], [0, 1]],
                 [[2, 0], [2, 1], [1, 1], [1, 0]]]
    })
}

/// Two squares side by side (6 nodes), two keys.
fn two_squares() -> Value {
    json!({
        "format": "actual-morph/problem", "version": 1,
        "quads": [[0, 1, 4, 3], [1, 2, 5, 4]],
        "keys": [[[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]],
                 [[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]]]
    })
}

fn parse(v: &Value) -> Result<Problem, MorphError> {
    Problem::from_json(&v.to_string())
}

/// Replace key `k` of `v` with `pts`.
fn with_key(mut v: Value, k: usize, pts: Value) -> Value {
    v["keys"][k] = pts;
    v
}

/// Flat coordinates of the square problem's keys.
fn square_keys() -> Vec<Vec<f64>> {
    vec![vec![0., 0., 1., 0., 1., 1., 0., 1.], vec![2., 0., 2., 1., 1., 1., 1., 0.]]
}

/// The numbers inside the JSON array that follows the first `tag` in `text`, each parsed
/// from its text by `str::parse` (an independent, exact reading).
fn numbers_in_array_after(text: &str, tag: &str) -> Vec<f64> {
    let start = text.find(tag).unwrap() + tag.len();
    let b = text.as_bytes();
    let mut i = start + text[start..].find('[').unwrap();
    let mut depth = 0;
    let mut out = Vec::new();
    loop {
        match b[i] {
            b'[' => depth += 1,
            b']' => {
                depth -= 1;
                if depth == 0 {
                    return out;
                }
            }
            c if c == b'-' || c.is_ascii_digit() => {
                let j = i + text[i..].find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c))).unwrap();
                out.push(text[i..j].parse().unwrap());
                i = j;
                continue;
            }
            _ => {}
        }
        i += 1;
    }
}

// ---------------------------------------------------------------------------------------
// The reference cases.

#[test]
fn every_case_file_parses() {
    for (name, text) in problem_cases() {
        let p = Problem::from_json(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let raw: Value = serde_json::from_str(&text).unwrap();
        let n_keys = raw["keys"].as_array().unwrap().len();
        let n_quads = raw["quads"].as_array().unwrap().len();
        assert_eq!(p.keys.len(), n_keys, "{name}");
        assert_eq!(p.mesh.quads.len(), n_quads, "{name}");
        assert_eq!(p.mesh.n_nodes, raw["keys"][0].as_array().unwrap().len(), "{name}");
        assert!(p.keys.iter().all(|k| k.len() == 2 * p.mesh.n_nodes), "{name}");
        assert_eq!(p.steps, 64, "{name}");
        assert_eq!(p.n_frames(), (n_keys - 1) * 64 + 1, "{name}");
        assert_eq!(p.material, Material { young: 1.0, poisson: 0.3 }, "{name}");
        // Coordinates exactly as written (correctly rounded, as `str::parse` reads them;
        // serde_json's default parser can be one ulp off).
        let written = numbers_in_array_after(&text, "\"keys\"");
        let got: Vec<f64> = p.keys.iter().flatten().copied().collect();
        assert_eq!(written.len(), got.len(), "{name}");
        for (i, (w, g)) in written.iter().zip(&got).enumerate() {
            assert_eq!(w.to_bits(), g.to_bits(), "{name}: coordinate {i} written {w:e}, read {g:e}");
        }
    }
}

#[test]
fn case_sizes_match_the_readme() {
    let want =
        [("bar-arch.json", 14, 2), ("bar-rot90.json", 14, 2), ("gymnast-ab.json", 35, 2), ("gymnast-abc.json", 35, 3)];
    let cases = problem_cases();
    for (name, quads, keys) in want {
        let (_, text) = cases.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name} missing"));
        let p = Problem::from_json(text).unwrap();
        assert_eq!((p.mesh.quads.len(), p.keys.len()), (quads, keys), "{name}");
    }
}

#[test]
fn reference_json_is_not_a_problem() {
    let (_, text) = case_files().into_iter().find(|(n, _)| n == "reference.json").unwrap();
    assert!(matches!(Problem::from_json(&text), Err(MorphError::WrongFormat(_))));
}

#[test]
fn to_json_round_trips_the_cases() {
    for (name, text) in problem_cases() {
        let p = Problem::from_json(&text).unwrap();
        let again = Problem::from_json(&p.to_json()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(p, again, "{name}");
        assert_eq!(p.to_json(), again.to_json(), "{name}");
    }
}

#[test]
fn to_json_round_trips_awkward_floats_exactly() {
    // Doubles whose shortest form serde_json's default (non-float_roundtrip) parser reads
    // one ulp off; the problem parser re-reads them exactly.
    let mut keys = square_keys();
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut draw = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for trial in 0..200 {
        for (key, base) in keys.iter_mut().zip(square_keys()) {
            for (c, (v, b)) in key.iter_mut().zip(base).enumerate() {
                let jitter = (draw() - 0.5) * 0.2;
                *v = b + jitter * (1 + c) as f64 / 8.0;
            }
        }
        let material = Material::new(0.5 + draw() * 3.0, draw() * 0.49).unwrap();
        let p = Problem::new(vec![[0, 1, 2, 3]], keys.clone(), material, 1 + trial, vec![2, 0, 2]).unwrap();
        let q = Problem::from_json(&p.to_json()).unwrap();
        for (a, b) in p.keys.iter().flatten().zip(q.keys.iter().flatten()) {
            assert_eq!(a.to_bits(), b.to_bits(), "coordinate {a:e} came back as {b:e}");
        }
        assert_eq!(p.material.young.to_bits(), q.material.young.to_bits());
        assert_eq!(p.material.poisson.to_bits(), q.material.poisson.to_bits());
        assert_eq!(p, q);
    }
    let mut keys = square_keys();
    keys[0][2] = 1.8621940125297778;
    keys[1][5] = 1.947700395895162;
    let material = Material::new(1.8621940125297778, 0.30000000000000004).unwrap();
    let p = Problem::new(vec![[0, 1, 2, 3]], keys, material, 3, vec![]).unwrap();
    let q = Problem::from_json(&p.to_json()).unwrap();
    assert_eq!(q.keys[0][2], 1.8621940125297778);
    assert_eq!(q.keys[1][5], 1.947700395895162);
    assert_eq!(q.material, material);
}

#[test]
fn defaults_and_explicit_fields() {
    let p = parse(&square()).unwrap();
    assert_eq!(p.material, Material::default());
    assert_eq!(p.steps, problem::DEFAULT_STEPS);
    assert!(p.pins.is_empty());
    assert_eq!(p.n_frames(), 65);
    assert_eq!(p.key_frame(1), 64);

    let mut v = square();
    v["material"] = json!({"young": 210e9, "poisson": -0.25});
    v["steps"] = json!(8);
    v["pins"] = json!([3, 0, 3, 3]);
    let p = parse(&v).unwrap();
    assert_eq!(p.material, Material { young: 210e9, poisson: -0.25 });
    assert_eq!(p.steps, 8);
    assert_eq!(p.pins, vec![0, 3], "pins are deduplicated and sorted");
    assert_eq!(p.n_frames(), 9);
}

#[test]
fn the_step_energy_field() {
    use morph_core::energy::StepEnergy;
    assert_eq!(parse(&square()).unwrap().energy, StepEnergy::Paper);
    let mut v = square();
    v["energy"] = json!("symmetric");
    let p = parse(&v).unwrap();
    assert_eq!(p.energy, StepEnergy::Symmetric);
    assert_eq!(Problem::from_json(&p.to_json()).unwrap(), p, "the field round-trips");
    v["energy"] = json!("paper");
    assert!(!parse(&v).unwrap().to_json().contains("energy"), "the default is left out");
    v["energy"] = json!("green-lagrange");
    match parse(&v) {
        Err(MorphError::MalformedJson(m)) => assert!(m.contains("paper") && m.contains("symmetric"), "{m}"),
        r => panic!("{r:?}"),
    }
}

#[test]
fn three_keys_frames() {
    let mut v = square();
    v["keys"].as_array_mut().unwrap().push(json!([[0, 0], [2, 0], [2, 2], [0, 2]]));
    v["steps"] = json!(5);
    let p = parse(&v).unwrap();
    assert_eq!(p.n_frames(), 11);
    assert_eq!(p.key_frame(2), 10);
}

#[test]
fn whitespace_and_field_order_do_not_matter() {
    let text = r#"
    {
      "steps": 3,
      "keys": [ [ [0, 0], [1, 0], [1, 1], [0, 1] ] , [[0,0],[1,0],[1,1],[0,1]] ],
      "pins": [ ],
      "quads": [ [0, 1, 2, 3] ],
      "version": 1,
      "material": { "poisson": 0.1, "young": 2 },
      "format": "actual-morph/problem"
    }
    "#;
    let p = Problem::from_json(text).unwrap();
    assert_eq!(p.material, Material { young: 2.0, poisson: 0.1 });
    assert_eq!(p.steps, 3);
}

#[test]
fn non_convex_quad_with_positive_gauss_det_j_is_accepted() {
    // An arrowhead: corner 2 pushed inside the triangle 0-1-3 (a reflex corner), still with
    // det J > 0 at the four Gauss points (det J < 0 only near corner 2).
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.4, 0.4], [0.0, 1.0]];
    let det = problem::quad_gauss_det_j(&pts);
    assert!(det.iter().all(|&d| d > 0.0), "{det:?}");
    assert!(problem::quad_signed_area(&pts) > 0.0);
    let v = with_key(square(), 1, json!(pts));
    parse(&v).unwrap();
}

// ---------------------------------------------------------------------------------------
// One test per named error.

#[test]
fn malformed_json_syntax() {
    let e = Problem::from_json("{\"format\": \"actual-morph/problem\", \"version\": 1,\n \"quads\": [[0,1,2,3]],,}")
        .unwrap_err();
    match e {
        MorphError::MalformedJson(m) => assert!(m.contains("line 2 column"), "{m}"),
        e => panic!("{e:?}"),
    }
    for bad in [
        "",
        "   ",
        "{",
        "[1,2]",
        "[\"actual-morph/problem\", 1]",
        "[]",
        "\"hello\"",
        "null",
        "{} trailing",
        "{\"format\": \"actual-morph/problem\", \"version\": 1}}",
    ] {
        assert!(matches!(Problem::from_json(bad), Err(MorphError::MalformedJson(_))), "{bad:?}");
    }
}

#[test]
fn malformed_json_shape() {
    let mut cases = Vec::new();
    let mut v = square();
    v["quads"] = json!([[0, 1, 2]]);
    cases.push(("three corners", v));
    let mut v = square();
    v["quads"] = json!([[0, 1, 2, -3]]);
    cases.push(("negative index", v));
    let mut v = square();
    v["quads"] = json!([[0, 1, 2, 3.5]]);
    cases.push(("fractional index", v));
    let mut v = square();
    v["keys"][0][1] = json!([1, 0, 0]);
    cases.push(("3D point", v));
    let mut v = square();
    v["keys"][0][1] = json!(["1", 0]);
    cases.push(("string coordinate", v));
    let mut v = square();
    v["steps"] = json!(-1);
    cases.push(("negative steps", v));
    let mut v = square();
    v["steps"] = json!(null);
    cases.push(("null steps", v));
    let mut v = square();
    v["material"] = json!({"young": 1});
    cases.push(("material without poisson", v));
    let mut v = square();
    v["material"] = json!({"young": 1, "poisson": 0.3, "density": 2});
    cases.push(("unknown material field", v));
    let mut v = square();
    v["material"] = json!([1, 0.3]);
    cases.push(("material as an array", v));
    let mut v = square();
    v["material"] = json!({"young": "1", "poisson": 0.3});
    cases.push(("material as a string", v));
    let mut v = square();
    v["pin"] = json!([0]);
    cases.push(("unknown field (typo of pins)", v));
    let mut v = square();
    v.as_object_mut().unwrap().remove("quads");
    cases.push(("missing quads", v));
    let mut v = square();
    v.as_object_mut().unwrap().remove("keys");
    cases.push(("missing keys", v));
    for (what, v) in cases {
        assert!(matches!(parse(&v), Err(MorphError::MalformedJson(_))), "{what}: {:?}", parse(&v));
    }
    // A duplicate field.
    let text = square().to_string().replacen("\"quads\"", "\"steps\": 2, \"steps\": 3, \"quads\"", 1);
    assert!(matches!(Problem::from_json(&text), Err(MorphError::MalformedJson(_))));
    // An odd number of flat coordinates on the typed path.
    let mut keys = square_keys();
    keys[1].push(0.0);
    assert!(matches!(
        Problem::new(vec![[0, 1, 2, 3]], keys, Material::default(), 4, vec![]),
        Err(MorphError::MalformedJson(_))
    ));
}

#[test]
fn huge_numbers_are_not_infinity() {
    // 1e400 is beyond f64: serde_json refuses it ("number out of range") instead of ∞.
    let text = square().to_string().replacen("[1,0]", "[1e400,0]", 1);
    assert_ne!(text, square().to_string());
    match Problem::from_json(&text) {
        Err(MorphError::MalformedJson(m)) => assert!(m.contains("out of range"), "{m}"),
        other => panic!("{other:?}"),
    }
    let text = square().to_string().replacen("[1,0]", "[-1e400,0]", 1);
    assert!(matches!(Problem::from_json(&text), Err(MorphError::MalformedJson(_))));
    // Large but finite beyond MAX_COORD: TooLarge.
    let text = square().to_string().replacen("[1,0]", "[1e300,0]", 1);
    assert!(matches!(Problem::from_json(&text), Err(MorphError::TooLarge(_))));
    // Underflow to 0 is harmless.
    let text = square().to_string().replacen("[1,0]", "[1,1e-400]", 1);
    assert_eq!(Problem::from_json(&text).unwrap().keys[0][3], 0.0);
}

#[test]
fn wrong_format() {
    for (f, ver) in [
        (json!("actual-morph/path"), json!(1)),
        (json!("Actual-Morph/Problem"), json!(1)),
        (json!(7), json!(1)),
        (json!("actual-morph/problem"), json!(2)),
        (json!("actual-morph/problem"), json!("1")),
        (json!("actual-morph/problem"), json!(1.5)),
    ] {
        let mut v = square();
        v["format"] = f.clone();
        v["version"] = ver.clone();
        assert!(matches!(parse(&v), Err(MorphError::WrongFormat(_))), "{f} {ver}: {:?}", parse(&v));
    }
    let mut v = square();
    v.as_object_mut().unwrap().remove("format");
    assert!(matches!(parse(&v), Err(MorphError::WrongFormat(_))));
    let mut v = square();
    v.as_object_mut().unwrap().remove("version");
    assert!(matches!(parse(&v), Err(MorphError::WrongFormat(_))));
    // Wrong format wins over a broken body.
    assert!(matches!(
        Problem::from_json("{\"format\": \"x\", \"version\": 1, \"quads\": 5}"),
        Err(MorphError::WrongFormat(_))
    ));
}

#[test]
fn too_few_keys() {
    let mut v = square();
    v["keys"].as_array_mut().unwrap().pop();
    assert_eq!(parse(&v), Err(MorphError::TooFewKeys(1)));
    v["keys"] = json!([]);
    assert_eq!(parse(&v), Err(MorphError::TooFewKeys(0)));
}

#[test]
fn node_count_mismatch() {
    let v = with_key(square(), 1, json!([[2, 0], [2, 1], [1, 1]]));
    assert_eq!(parse(&v), Err(MorphError::NodeCountMismatch { key: 1, expected: 4, found: 3 }));
    let e =
        Problem::new(vec![[0, 1, 2, 3]], vec![square_keys()[0].clone(), vec![0.0; 10]], Material::default(), 4, vec![])
            .unwrap_err();
    assert_eq!(e, MorphError::NodeCountMismatch { key: 1, expected: 4, found: 5 });
}

#[test]
fn empty_mesh() {
    let mut v = square();
    v["quads"] = json!([]);
    assert_eq!(parse(&v), Err(MorphError::EmptyMesh));
    v["keys"] = json!([[], []]);
    assert_eq!(parse(&v), Err(MorphError::EmptyMesh));
}

#[test]
fn too_large_text() {
    let mut text = square().to_string();
    text.push_str(&" ".repeat(problem::MAX_TEXT_BYTES + 1 - text.len()));
    assert_eq!(text.len(), problem::MAX_TEXT_BYTES + 1);
    assert!(matches!(Problem::from_json(&text), Err(MorphError::TooLarge(_))));
    text.pop();
    Problem::from_json(&text).expect("exactly the limit is fine");
}

/// A strip of `n` unit squares along x: 2(n+1) nodes, node 2i at (i, 0), 2i+1 at (i, 1).
fn strip(n: usize) -> (Vec<[usize; 4]>, Vec<f64>) {
    let quads = (0..n).map(|i| [2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1]).collect();
    let x = (0..=n).flat_map(|i| [i as f64, 0.0, i as f64, 1.0]).collect();
    (quads, x)
}

#[test]
fn too_large_counts() {
    use problem::*;
    let m = Material::default();
    let sq = square_keys();
    // Keys.
    let keys = vec![sq[0].clone(); MAX_KEYS + 1];
    assert!(matches!(Problem::new(vec![[0, 1, 2, 3]], keys.clone(), m, 1, vec![]), Err(MorphError::TooLarge(_))));
    let mut v = square();
    v["keys"] = json!(vec![v["keys"][0].clone(); MAX_KEYS + 1]);
    v["steps"] = json!(1);
    assert!(matches!(parse(&v), Err(MorphError::TooLarge(_))));
    v["keys"] = json!(vec![v["keys"][0].clone(); MAX_KEYS]);
    parse(&v).expect("64 keys are fine");
    // Quads (also cut off while parsing).
    let mut v = square();
    v["quads"] = json!(vec![[0, 1, 2, 3]; MAX_QUADS + 1]);
    assert!(matches!(parse(&v), Err(MorphError::TooLarge(_))));
    assert!(matches!(
        Problem::new(vec![[0, 1, 2, 3]; MAX_QUADS + 1], sq.clone(), m, 1, vec![]),
        Err(MorphError::TooLarge(_))
    ));
    // Nodes.
    let (quads, x) = strip(MAX_NODES / 2);
    assert_eq!(x.len() / 2, MAX_NODES + 2);
    assert!(matches!(Problem::new(quads, vec![x.clone(), x], m, 1, vec![]), Err(MorphError::TooLarge(_))));
    let mut v = square();
    v["keys"][0] = json!(vec![[0.0, 0.0]; MAX_NODES + 1]);
    assert!(matches!(parse(&v), Err(MorphError::TooLarge(_))));
    // Steps.
    assert!(matches!(
        Problem::new(vec![[0, 1, 2, 3]], sq.clone(), m, MAX_STEPS + 1, vec![]),
        Err(MorphError::TooLarge(_))
    ));
    let mut v = square();
    v["steps"] = json!(MAX_STEPS + 1);
    assert!(matches!(parse(&v), Err(MorphError::TooLarge(_))));
    v["steps"] = json!(MAX_STEPS);
    parse(&v).expect("1024 steps are fine");
    // Frames × nodes: 1025 frames × 3904 nodes > 4e6 ≥ 1025 × 3902.
    let (quads, x) = strip(1951);
    assert_eq!(x.len() / 2, 3904);
    assert!(matches!(Problem::new(quads, vec![x.clone(), x], m, 1024, vec![]), Err(MorphError::TooLarge(_))));
    let (quads, x) = strip(1950);
    assert!(1025 * (x.len() / 2) <= MAX_FRAMES_TIMES_NODES);
    Problem::new(quads, vec![x.clone(), x], m, 1024, vec![]).expect("just under the frames × nodes limit");
    // Pins entries.
    assert!(matches!(
        Problem::new(vec![[0, 1, 2, 3]], sq.clone(), m, 1, vec![0; MAX_PINS + 1]),
        Err(MorphError::TooLarge(_))
    ));
    let mut v = square();
    v["pins"] = json!(vec![0; MAX_PINS + 1]);
    assert!(matches!(parse(&v), Err(MorphError::TooLarge(_))));
}

#[test]
fn check_steps_for_solve_overrides() {
    use problem::check_steps;
    assert_eq!(check_steps(2, 24, 0), Err(MorphError::ZeroSteps));
    assert!(check_steps(2, 24, 1024).is_ok());
    assert!(matches!(check_steps(2, 24, 1025), Err(MorphError::TooLarge(_))));
    assert!(matches!(check_steps(64, 100, 1024), Err(MorphError::TooLarge(_))));
    assert!(matches!(check_steps(usize::MAX, usize::MAX, 1024), Err(MorphError::TooLarge(_))));
}

#[test]
fn index_out_of_range() {
    let mut v = square();
    v["quads"] = json!([[0, 1, 2, 4]]);
    assert_eq!(parse(&v), Err(MorphError::IndexOutOfRange { quad: 0, node: 4, n_nodes: 4 }));
    let mut v = two_squares();
    v["quads"][1][2] = json!(usize::MAX);
    assert_eq!(parse(&v), Err(MorphError::IndexOutOfRange { quad: 1, node: usize::MAX, n_nodes: 6 }));
}

#[test]
fn repeated_node() {
    let mut v = square();
    v["quads"] = json!([[0, 1, 2, 1]]);
    assert_eq!(parse(&v), Err(MorphError::RepeatedNode { quad: 0, node: 1 }));
}

#[test]
fn unused_node() {
    let mut v = square();
    v["keys"][0].as_array_mut().unwrap().push(json!([5, 5]));
    v["keys"][1].as_array_mut().unwrap().push(json!([5, 5]));
    assert_eq!(parse(&v), Err(MorphError::UnusedNode { node: 4 }));
}

#[test]
fn non_finite_coordinate() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut keys = square_keys();
        keys[1][5] = bad;
        let e = Problem::new(vec![[0, 1, 2, 3]], keys, Material::default(), 4, vec![]).unwrap_err();
        assert_eq!(e, MorphError::NonFiniteCoordinate { key: 1, node: 2 }, "{bad}");
    }
}

#[test]
fn clockwise_quad() {
    let mut v = two_squares();
    v["quads"][1] = json!([1, 4, 5, 2]);
    assert_eq!(parse(&v), Err(MorphError::ClockwiseQuad { key: 0, quad: 1 }));
    // Mirrored second key.
    let v = with_key(square(), 1, json!([[0, 0], [-1, 0], [-1, 1], [0, 1]]));
    assert_eq!(parse(&v), Err(MorphError::ClockwiseQuad { key: 1, quad: 0 }));
}

#[test]
fn degenerate_quad() {
    // Collapsed to a segment.
    let v = with_key(square(), 1, json!([[0, 0], [1, 0], [2, 0], [3, 0]]));
    assert_eq!(parse(&v), Err(MorphError::DegenerateQuad { key: 1, quad: 0 }));
    // All four corners at one point.
    let v = with_key(square(), 1, json!([[1, 1], [1, 1], [1, 1], [1, 1]]));
    assert_eq!(parse(&v), Err(MorphError::DegenerateQuad { key: 1, quad: 0 }));
    // Positive area, but so non-convex that det J < 0 at the Gauss point nearest corner 2.
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.15, 0.15], [0.0, 1.0]];
    assert!(problem::quad_signed_area(&pts) > 0.0);
    assert!(problem::quad_gauss_det_j(&pts).iter().any(|&d| d <= 0.0));
    let v = with_key(square(), 1, json!(pts));
    assert_eq!(parse(&v), Err(MorphError::DegenerateQuad { key: 1, quad: 0 }));
    // A sliver: 1e6 long, 1e-7 wide. The tolerance is relative to each quad's own size, so
    // the blame falls on the sliver (quad 1, holding the far nodes), not on its small,
    // well-shaped neighbour (quad 0).
    let mut v = two_squares();
    v["keys"][0] = json!([[0, 0], [1e-7, 0], [1e6, 0], [0, 1e-7], [1e-7, 1e-7], [1e6, 1e-7]]);
    assert_eq!(parse(&v), Err(MorphError::DegenerateQuad { key: 0, quad: 1 }));
}

#[test]
fn a_stray_node_far_away_is_blamed_on_its_own_quad() {
    // Three unit squares in a row; node 7 (0-based, top of the last column) is moved 1e15
    // away. Before, every quad was measured against the whole key's bounding box, and quad
    // 0, which does not contain node 7, was blamed.
    let quads = json!([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6]]);
    let grid: Vec<[f64; 2]> = (0..8).map(|i| [(i % 4) as f64, (i / 4) as f64]).collect();
    let mut stray = grid.clone();
    stray[7] = [3.0, 1e15];
    let v = json!({"format": "actual-morph/problem", "version": 1, "quads": quads, "keys": [grid, stray]});
    let e = parse(&v).unwrap_err();
    assert_eq!(e.quad(), Some(2), "{e}");
    assert_eq!(e.key(), Some(1));
}

#[test]
fn collapsed_quad_with_positive_gauss_det_j_is_accepted() {
    // Corners 2 and 3 at the same place: a triangle. det J vanishes only on the collapsed
    // edge, not at the Gauss points, so the criteria accept it (as FEM does).
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]];
    assert!(problem::quad_gauss_det_j(&pts).iter().all(|&d| d > 0.0));
    parse(&with_key(square(), 0, json!(pts))).unwrap();
}

#[test]
fn small_but_well_shaped_quads_are_fine() {
    // The tolerance is relative to the key's size: a 1e-9 square is fine on its own.
    let v = with_key(square(), 0, json!([[0, 0], [1e-9, 0], [1e-9, 1e-9], [0, 1e-9]]));
    parse(&v).unwrap();
}

#[test]
fn self_intersecting_quad() {
    // Bow tie: corners 2 and 3 swapped (zero signed area).
    let v = with_key(square(), 1, json!([[0, 0], [1, 0], [0, 1], [1, 1]]));
    assert_eq!(parse(&v), Err(MorphError::SelfIntersectingQuad { key: 1, quad: 0 }));
    // Bow tie via the other pair of edges.
    let v = with_key(square(), 0, json!([[0, 0], [1, 1], [1, 0], [0, 1]]));
    assert_eq!(parse(&v), Err(MorphError::SelfIntersectingQuad { key: 0, quad: 0 }));
    // Lopsided bow tie with positive area: still self-intersecting, not accepted.
    let pts = [[0.0, 0.0], [3.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
    let v = with_key(square(), 1, json!(pts));
    assert_eq!(parse(&v), Err(MorphError::SelfIntersectingQuad { key: 1, quad: 0 }));
}

#[test]
fn bad_material() {
    for (e, nu) in [(0.0, 0.3), (-1.0, 0.3), (1.0, 0.5), (1.0, -1.0), (1.0, 0.7)] {
        let mut v = square();
        v["material"] = json!({"young": e, "poisson": nu});
        assert!(matches!(parse(&v), Err(MorphError::BadMaterial(_))), "E={e} ν={nu}");
    }
    for m in [Material { young: f64::NAN, poisson: 0.3 }, Material { young: 1.0, poisson: f64::INFINITY }] {
        assert!(matches!(
            Problem::new(vec![[0, 1, 2, 3]], square_keys(), m, 4, vec![]),
            Err(MorphError::BadMaterial(_))
        ));
    }
    let mut v = square();
    v["material"] = json!({"young": 1e-300, "poisson": -0.999});
    parse(&v).expect("the open domain is accepted");
    // Beyond 1e100 the energy's products overflow: E = 1e300 gave a null gradient norm with
    // exit 0, E = 1e308 "no valid start path". Now the material is named.
    for e in [1e101, 1e300, 1e308] {
        v["material"] = json!({"young": e, "poisson": 0.3});
        let err = parse(&v).unwrap_err();
        assert!(matches!(&err, MorphError::BadMaterial(m) if m.contains("Young's modulus")), "{err}");
    }
}

#[test]
fn a_top_level_array_is_named() {
    for (text, what) in [("[1, 2]", "an array"), ("\"x\"", "a string"), ("3", "a number"), ("null", "null")] {
        let e = Problem::from_json(text).unwrap_err();
        assert_eq!(e, MorphError::MalformedJson(format!("expected a JSON object at the top level, got {what}")));
    }
    // Not JSON at all: serde's message with the position.
    let e = Problem::from_json("[1, }").unwrap_err();
    assert!(matches!(&e, MorphError::MalformedJson(m) if m.contains("line 1 column")), "{e}");
}

#[test]
fn zero_steps() {
    let mut v = square();
    v["steps"] = json!(0);
    assert_eq!(parse(&v), Err(MorphError::ZeroSteps));
}

#[test]
fn bad_pin() {
    let mut v = square();
    v["pins"] = json!([0, 4]);
    assert_eq!(parse(&v), Err(MorphError::BadPin { node: 4 }));
}

// ---------------------------------------------------------------------------------------
// Order of the checks, the error accessors, validate_config on frames.

#[test]
fn structure_before_indices_before_geometry() {
    // Bad index and clockwise quad and too few keys: TooFewKeys.
    let mut v = square();
    v["quads"] = json!([[0, 3, 2, 7]]);
    v["keys"].as_array_mut().unwrap().pop();
    assert_eq!(parse(&v), Err(MorphError::TooFewKeys(1)));
    // Bad index and zero steps: ZeroSteps.
    let mut v = square();
    v["quads"] = json!([[0, 3, 2, 7]]);
    v["steps"] = json!(0);
    assert_eq!(parse(&v), Err(MorphError::ZeroSteps));
    // Bad pin and clockwise quad: BadPin.
    let mut v = square();
    v["quads"] = json!([[0, 3, 2, 1]]);
    v["pins"] = json!([9]);
    assert_eq!(parse(&v), Err(MorphError::BadPin { node: 9 }));
    // Clockwise in key 0 and NaN in key 1: key 0 first.
    let e = Problem::new(
        vec![[0, 3, 2, 1]],
        vec![square_keys()[0].clone(), vec![f64::NAN; 8]],
        Material::default(),
        4,
        vec![],
    )
    .unwrap_err();
    assert_eq!(e, MorphError::ClockwiseQuad { key: 0, quad: 0 });
    // Geometry errors point at the first bad quad of the first bad key (quad 0 is a bow
    // tie, quad 1 clockwise).
    let mut v = two_squares();
    v["keys"][1] = json!([[0, 0], [1, 0], [2, 0], [0, 1], [1, -1], [2, -1]]);
    assert_eq!(parse(&v), Err(MorphError::SelfIntersectingQuad { key: 1, quad: 0 }));
}

#[test]
fn error_accessors() {
    let mut v = two_squares();
    v["quads"][1] = json!([1, 4, 5, 2]);
    let e = parse(&v).unwrap_err();
    assert_eq!((e.code(), e.quad(), e.key(), e.node()), ("clockwise-quad", Some(1), Some(0), None));
    let mut keys = square_keys();
    keys[0][3] = f64::NAN;
    let e = Problem::new(vec![[0, 1, 2, 3]], keys, Material::default(), 4, vec![]).unwrap_err();
    assert_eq!((e.code(), e.node(), e.key()), ("non-finite-coordinate", Some(1), Some(0)));
}

#[test]
fn validate_config_checks_frames() {
    let p = parse(&two_squares()).unwrap();
    let x = p.keys[0].clone();
    validate_config(&p.mesh, &x, 7).unwrap();
    let mut y = x.clone();
    y[9] = -1.0; // node 4 below the base line: quad 0 becomes a bow tie
    assert_eq!(validate_config(&p.mesh, &y, 7), Err(MorphError::SelfIntersectingQuad { key: 7, quad: 0 }));
    let mut y = x.clone();
    y[0] = f64::NAN;
    assert_eq!(validate_config(&p.mesh, &y, 3), Err(MorphError::NonFiniteCoordinate { key: 3, node: 0 }));
    assert!(matches!(validate_config(&p.mesh, &x[..10], 2), Err(MorphError::NodeCountMismatch { key: 2, .. })));
    // An unchecked mesh never makes it panic.
    let bad = Mesh::plane(vec![[0, 1, 2, 99]], 6);
    assert!(matches!(validate_config(&bad, &x, 0), Err(MorphError::IndexOutOfRange { node: 99, .. })));
}

#[test]
fn rotating_corners_keeps_a_quad_valid_reversing_makes_it_clockwise() {
    let (_, text) = problem_cases().into_iter().find(|(n, _)| n == "bar-arch.json").unwrap();
    let p = Problem::from_json(&text).unwrap();
    for q in 0..p.mesh.quads.len() {
        for r in 1..4 {
            let mut quads = p.mesh.quads.clone();
            quads[q].rotate_left(r);
            Problem::new(quads, p.keys.clone(), p.material, p.steps, vec![]).unwrap();
        }
        let mut quads = p.mesh.quads.clone();
        quads[q].reverse();
        let e = Problem::new(quads, p.keys.clone(), p.material, p.steps, vec![]).unwrap_err();
        assert_eq!(e, MorphError::ClockwiseQuad { key: 0, quad: q });
        let mut quads = p.mesh.quads.clone();
        quads[q].swap(2, 3);
        let e = Problem::new(quads, p.keys.clone(), p.material, p.steps, vec![]).unwrap_err();
        assert_eq!(e, MorphError::SelfIntersectingQuad { key: 0, quad: q });
    }
}

// ---------------------------------------------------------------------------------------
// The path file.

fn sample_solution(n_frames: usize) -> Solution {
    let p = parse(&two_squares()).unwrap();
    let n = p.mesh.n_nodes;
    let mut coords = Vec::new();
    for f in 0..n_frames {
        let t = f as f64 / (n_frames - 1) as f64;
        for a in 0..n {
            coords.push(p.keys[0][2 * a] + t / 3.0 + 1e-17 * a as f64);
            coords.push(p.keys[0][2 * a + 1] * (1.0 + t * 0.1f64.sqrt()));
        }
    }
    let step_energy: Vec<f64> = (1..n_frames).map(|i| 1.0 / (i as f64 * 7.0) + 0.1).collect();
    Solution {
        path: Path { n_nodes: n, n_frames, coords },
        energy: step_energy.iter().sum(),
        step_energy,
        report: SolveReport {
            method: Method::Newton,
            init: Init::Linear,
            energy: morph_core::energy::StepEnergy::Symmetric,
            smoothness: vec![1.25],
            detour: vec![1.5],
            smallest_area_ratio: 0.75,
            levels: vec![LevelReport {
                steps: n_frames - 1,
                frames: n_frames,
                iterations: 12,
                factorizations: 13,
                cg_iterations: 4,
                retime_iterations: 3,
                energy: 0.123,
                gradient_norm: 1e-11,
                time_ms: 1.5,
                stop: StopReason::MaxIterations,
            }],
            converged: false,
            total_ms: 1.75,
            notes: vec!["a \"quoted\" note".into()],
        },
    }
}

#[test]
fn path_json_round_trips_exactly() {
    let s = sample_solution(9);
    let text = path_json(&s, None);
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "actual-morph/path");
    assert_eq!(v["version"], 1);
    assert!(v.get("metrics").is_none());
    assert_eq!(v["frames"].as_array().unwrap().len(), 9);
    assert_eq!(v["frames"][0].as_array().unwrap().len(), 6);
    assert_eq!(v["report"]["method"], "newton");
    assert_eq!(v["report"]["init"], "linear");
    assert_eq!(v["report"]["levels"][0]["stop"], "max-iterations");
    let (path, energy, step_energy) = parse_path_json(&text).unwrap();
    assert_eq!(path, s.path);
    assert_eq!(energy.to_bits(), s.energy.to_bits());
    assert_eq!(step_energy, s.step_energy);
    for (a, b) in path.coords.iter().zip(&s.path.coords) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

#[test]
fn path_json_inserts_metrics_as_is() {
    let s = sample_solution(3);
    let metrics = json!({"step_energy": [1.0, 2.0], "area_change": [[0.0, 0.0], [0.1, 0.2], [0.0, 0.0]],
                         "inverted": [[], [1], []], "energy_density": [[1.0, null], [2.0, 3.0]]});
    let text = path_json(&s, Some(&metrics));
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["metrics"], metrics);
    parse_path_json(&text).unwrap();
}

#[test]
fn parse_path_json_errors() {
    let s = sample_solution(3);
    let good: Value = serde_json::from_str(&path_json(&s, None)).unwrap();
    let bad = |f: &dyn Fn(&mut Value)| {
        let mut v = good.clone();
        f(&mut v);
        parse_path_json(&v.to_string()).unwrap_err()
    };
    assert!(matches!(parse_path_json("{"), Err(MorphError::MalformedJson(_))));
    assert!(matches!(bad(&|v| v["format"] = json!("actual-morph/problem")), MorphError::WrongFormat(_)));
    assert!(matches!(bad(&|v| v["version"] = json!(3)), MorphError::WrongFormat(_)));
    assert!(matches!(bad(&|v| v["frames"] = json!([])), MorphError::MalformedJson(_)));
    assert!(matches!(bad(&|v| v["energy"] = json!(null)), MorphError::MalformedJson(_)));
    assert!(matches!(bad(&|v| v["step_energy"] = json!([1.0])), MorphError::MalformedJson(_)));
    assert!(matches!(
        bad(&|v| {
            v.as_object_mut().unwrap().remove("report");
        }),
        MorphError::MalformedJson(_)
    ));
    assert_eq!(
        bad(&|v| {
            v["frames"][2].as_array_mut().unwrap().pop();
        }),
        MorphError::NodeCountMismatch { key: 2, expected: 6, found: 5 }
    );
}

// ---------------------------------------------------------------------------------------
// The schemas.

fn schema(name: &str) -> Value {
    let path = schema_dir().join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{name} is not valid JSON: {e}"))
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array().unwrap().iter().map(|s| s.as_str().unwrap().to_string()).collect()
}

#[test]
fn schemas_are_json_and_draft_2020_12() {
    for name in ["problem.schema.json", "path.schema.json"] {
        let s = schema(name);
        assert_eq!(s["$schema"], "https://json-schema.org/draft/2020-12/schema", "{name}");
        assert_eq!(s["type"], "object", "{name}");
        assert!(s["description"].as_str().unwrap().contains("no ½"), "{name}: energy convention");
        // Every required field is described.
        for r in strings(&s["required"]) {
            assert!(s["properties"].get(&r).is_some(), "{name}: required {r} has no property");
        }
    }
}

#[test]
fn case_files_have_the_schema_fields() {
    let s = schema("problem.schema.json");
    let required = strings(&s["required"]);
    assert_eq!(required, ["format", "version", "quads", "keys"]);
    let allowed: Vec<&String> = s["properties"].as_object().unwrap().keys().collect();
    let cases = problem_cases();
    for (name, text) in &cases {
        let v: Value = serde_json::from_str(text).unwrap();
        let obj = v.as_object().unwrap();
        for r in &required {
            assert!(obj.contains_key(r), "{name} lacks {r}");
        }
        for k in obj.keys() {
            assert!(allowed.contains(&k), "{name} has {k}, which the schema does not allow");
        }
        assert_eq!(obj["format"], s["properties"]["format"]["const"], "{name}");
        assert_eq!(obj["version"], s["properties"]["version"]["const"], "{name}");
    }
    // The writer's output too.
    let v: Value = serde_json::from_str(&Problem::from_json(&cases[0].1).unwrap().to_json()).unwrap();
    for k in v.as_object().unwrap().keys() {
        assert!(allowed.contains(&k), "to_json writes {k}");
    }
}

#[test]
fn schema_limits_match_the_constants() {
    let s = schema("problem.schema.json");
    let p = &s["properties"];
    assert_eq!(p["quads"]["maxItems"], problem::MAX_QUADS);
    assert_eq!(p["keys"]["maxItems"], problem::MAX_KEYS);
    assert_eq!(p["steps"]["maximum"], problem::MAX_STEPS);
    assert_eq!(p["steps"]["default"], problem::DEFAULT_STEPS);
    assert_eq!(p["pins"]["maxItems"], problem::MAX_PINS);
    assert_eq!(s["$defs"]["configuration"]["maxItems"], problem::MAX_NODES);
    assert_eq!(s["$defs"]["nodeIndex"]["maximum"], problem::MAX_NODES - 1);
    let max_coord = s["$defs"]["coordinate"]["maximum"].as_f64().unwrap();
    assert!((max_coord / problem::MAX_COORD - 1.0).abs() < 1e-15);
    assert_eq!(p["material"]["properties"]["poisson"]["exclusiveMaximum"].as_f64(), Some(0.5));
    assert_eq!(p["material"]["properties"]["poisson"]["exclusiveMinimum"].as_f64(), Some(-1.0));
    assert_eq!(p["material"]["properties"]["young"]["minimum"].as_f64(), Some(morph_core::material::MIN_YOUNG));
    assert_eq!(p["material"]["properties"]["young"]["maximum"].as_f64(), Some(morph_core::material::MAX_YOUNG));
}

#[test]
fn path_output_has_the_schema_fields() {
    let s = schema("path.schema.json");
    let metrics = json!({"inverted": [[], [], []]});
    let v: Value = serde_json::from_str(&path_json(&sample_solution(3), Some(&metrics))).unwrap();
    let obj = v.as_object().unwrap();
    for r in strings(&s["required"]) {
        assert!(obj.contains_key(&r), "path file lacks {r}");
    }
    for k in obj.keys() {
        assert!(s["properties"].get(k).is_some(), "path file has {k}, which the schema does not allow");
    }
    assert!(!strings(&s["required"]).contains(&"metrics".to_string()), "metrics is optional");
    for (def, value) in [("solveReport", &v["report"]), ("levelReport", &v["report"]["levels"][0])] {
        let d = &s["$defs"][def];
        let keys: Vec<&String> = value.as_object().unwrap().keys().collect();
        let mut required = strings(&d["required"]);
        // Written always, optional in the schema: path files from before it lack it.
        if def == "levelReport" {
            for later in ["cg_iterations", "retime_iterations"] {
                assert!(d["properties"].get(later).is_some() && !required.contains(&later.into()), "{later}");
                required.push(later.into());
            }
        }
        required.sort();
        let mut keys: Vec<String> = keys.into_iter().cloned().collect();
        keys.sort();
        assert_eq!(keys, required, "{def}: serde writes exactly the required fields (and the later ones)");
    }
    let stops = strings(&s["$defs"]["levelReport"]["properties"]["stop"]["enum"]);
    for stop in [StopReason::Converged, StopReason::MaxIterations, StopReason::LineSearchFailed, StopReason::NoUnknowns]
    {
        let w = serde_json::to_value(stop).unwrap();
        assert!(stops.contains(&w.as_str().unwrap().to_string()), "{w}");
    }
    let methods = strings(&s["$defs"]["solveReport"]["properties"]["method"]["enum"]);
    for m in [Method::Newton, Method::Lbfgs, Method::Gradient] {
        assert!(methods.contains(&serde_json::to_value(m).unwrap().as_str().unwrap().to_string()));
    }
    let inits = strings(&s["$defs"]["solveReport"]["properties"]["init"]["enum"]);
    for i in [Init::Linear, Init::Arap] {
        assert!(inits.contains(&serde_json::to_value(i).unwrap().as_str().unwrap().to_string()));
    }
    let m = s["$defs"]["metrics"]["properties"].as_object().unwrap();
    for k in ["step_energy", "area_change", "inverted", "energy_density"] {
        assert!(m.contains_key(k), "metrics.{k}");
    }
}

#[test]
fn detail_section_is_checked_and_ignored_by_the_solver() {
    let key = json!({"svg": "M0 0L1 0L1 1Z", "name": "a.svg", "image": "data:image/png;base64,AA==", "imageName": "a.png", "exact": true});
    let mut v = square();
    v["detail"] = json!({"keys": [key, {"svg": "<svg/>"}], "resolution": 16, "placement": "fit"});
    let with = parse(&v).expect("a problem with a detail section parses");
    assert_eq!(with, parse(&square()).unwrap(), "the section does not change the problem");
    // One entry per key.
    v["detail"] = json!({"keys": [{"svg": "M0 0Z"}]});
    let e = parse(&v).unwrap_err();
    assert_eq!(e.code(), "key-count-mismatch", "{e}");
    assert!(e.to_string().contains("1 detail outlines, expected 2"), "{e}");
    // The shape: unknown fields, a missing svg, a bad placement or resolution.
    for bad in [
        json!({"keys": [{"svg": "M0 0Z"}, {"svg": "M0 0Z"}], "colour": 1}),
        json!({"keys": [{"svg": "M0 0Z"}, {"image": "x.png"}]}),
        json!({"keys": [{"svg": "M0 0Z"}, {"svg": "M0 0Z", "img": "x.png"}]}),
        json!({"keys": [{"svg": "M0 0Z"}, {"svg": "M0 0Z"}], "placement": "stretch"}),
        json!({"keys": [{"svg": "M0 0Z"}, {"svg": "M0 0Z"}], "resolution": 0}),
        json!({"keys": [{"svg": "M0 0Z"}, {"svg": 3}]}),
    ] {
        v["detail"] = bad.clone();
        let e = parse(&v).unwrap_err();
        assert_eq!(e.code(), "malformed-json", "{bad}: {e}");
    }
}
