//! Hostile JavaScript values at the wasm boundary (`wasm-pack test --node`): every one
//! that used to trap (`WebAssembly.RuntimeError`) now throws an Error with a `code`, and
//! the instance keeps working: each test ends with a good solve.
#![cfg(target_arch = "wasm32")]

use js_sys::{Float64Array, Object, Reflect, Uint32Array, Uint8Array};
use morph_wasm::{
    baseline, baseline_problem_text, build_detail, default_directors, solve, solve_from, solve_problem_text,
    svg_outline, validate,
};
use morph_wasm::{build_surface_detail, parse_surface};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

const BAR: &str = include_str!("../../../cases/bar-arch.json");
const CORPUS_PLY: &[u8] = include_bytes!("../../morph-core/tests/corpus/ply-empty-elements-hang.ply");
const CORPUS_GLTF: &[u8] = include_bytes!("../../morph-core/tests/corpus/gltf-bomb-8prims.gltf");

fn js(s: &str) -> JsValue {
    JsValue::from_str(s)
}

fn code(e: &JsValue) -> String {
    Reflect::get(e, &js("code")).ok().and_then(|c| c.as_string()).unwrap_or_else(|| format!("no code: {e:?}"))
}

/// The bar's quads and keys as typed arrays.
fn bar() -> (Uint32Array, Float64Array) {
    let v: serde_json::Value = serde_json::from_str(BAR).unwrap();
    let quads: Vec<u32> = v["quads"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|q| q.as_array().unwrap().clone())
        .map(|i| i.as_u64().unwrap() as u32)
        .collect();
    let keys: Vec<f64> = v["keys"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|k| k.as_array().unwrap().clone())
        .flat_map(|p| p.as_array().unwrap().clone())
        .map(|c| c.as_f64().unwrap())
        .collect();
    (Uint32Array::from(&quads[..]), Float64Array::from(&keys[..]))
}

/// A good solve after the errors: the instance still works.
fn still_works() {
    let (q, k) = bar();
    let r = solve(&q, &k, 2.0, &js(r#"{"steps":8}"#), None).unwrap();
    assert!(r.energy().is_finite() && r.energy() > 0.0);
    assert_eq!(r.n_frames(), 9);
}

/// An object that pretends to be a huge array (`{length: 1e9}`).
fn fake_array() -> JsValue {
    let o = Object::new();
    Reflect::set(&o, &js("length"), &JsValue::from_f64(1e9)).unwrap();
    o.into()
}

#[wasm_bindgen_test]
fn wrong_js_types_throw_bad_argument() {
    let (q, k) = bar();
    // solve(q, k, 2, 5): a number for the options string.
    let e = solve(&q, &k, 2.0, &JsValue::from_f64(5.0), None).err().unwrap();
    assert_eq!(code(&e), "bad-argument");
    assert_eq!(
        Reflect::get(&e, &js("message")).unwrap().as_string().unwrap(),
        "argument `options`: expected a string, got number"
    );
    // solveProblem(123).
    let e = solve_problem_text(&JsValue::from_f64(123.0), &JsValue::UNDEFINED, None, None).err().unwrap();
    assert_eq!(code(&e), "bad-argument");
    // solve({length: 1e9}, …): no copy of a billion values.
    let e = solve(&fake_array(), &k, 2.0, &js(""), None).err().unwrap();
    assert_eq!(code(&e), "bad-argument");
    // A plain Array or a Float64Array for the quads, a Uint32Array for the keys.
    let arr = js_sys::Array::of2(&JsValue::from(0), &JsValue::from(1));
    assert_eq!(code(&solve(&arr, &k, 2.0, &js(""), None).err().unwrap()), "bad-argument");
    assert_eq!(code(&validate(&k, &k, 2.0, &js("")).err().unwrap()), "bad-argument");
    assert_eq!(code(&validate(&q, &q, 2.0, &js("")).err().unwrap()), "bad-argument");
    assert_eq!(code(&baseline(&q, &k, 2.0, &js(""), &JsValue::NULL).err().unwrap()), "bad-argument");
    assert_eq!(code(&baseline_problem_text(&js(BAR), &js(""), &JsValue::from_f64(1.0)).err().unwrap()), "bad-argument");
    // A progress callback that is not a function; one that throws (not a cancel).
    let e = solve(&q, &k, 2.0, &js(""), Some(js("not a function"))).err().unwrap();
    assert_eq!(code(&e), "bad-argument");
    let thrower = js_sys::Function::new_no_args("throw new Error('boom')");
    let e = solve(&q, &k, 2.0, &js(""), Some(thrower.into())).err().unwrap();
    assert_eq!(code(&e), "bad-argument");
    assert!(Reflect::get(&e, &js("message")).unwrap().as_string().unwrap().contains("boom"));
    // A warm start that is not a Float64Array.
    assert_eq!(code(&solve_from(&q, &k, 2.0, &js(""), &fake_array(), None).err().unwrap()), "bad-argument");
    // Eight rounds of the trap alternating with a good solve (this crashed Node).
    for _ in 0..8 {
        assert_eq!(code(&solve(&q, &k, 2.0, &JsValue::from_f64(5.0), None).err().unwrap()), "bad-argument");
        still_works();
    }
}

#[wasm_bindgen_test]
fn bad_counts_are_named_errors() {
    let (q, k) = bar();
    for (n, want) in [
        (-1.0, "bad-argument"),
        (2.5, "bad-argument"),
        (f64::NAN, "bad-argument"),
        (1e10, "bad-argument"),
        (1.0, "too-few-keys"),
        (0.0, "too-few-keys"),
    ] {
        assert_eq!(code(&validate(&q, &k, n, &js("")).err().unwrap()), want, "nKeys = {n}");
    }
    // 49 values with nKeys = 2: the length is the culprit, not the key count.
    let k49 = Float64Array::from(&k.to_vec()[..49]);
    let e = validate(&q, &k49, 2.0, &js("")).err().unwrap();
    assert_eq!(code(&e), "length-mismatch");
    // A quad count that is not a multiple of 4.
    let q5 = Uint32Array::from(&q.to_vec()[..5]);
    assert_eq!(code(&validate(&q5, &k, 2.0, &js("")).err().unwrap()), "length-mismatch");
    // A too-large steps option is refused before any work.
    assert_eq!(code(&validate(&q, &k, 2.0, &js(r#"{"steps":100000}"#)).err().unwrap()), "too-large");
    still_works();
}

#[wasm_bindgen_test]
fn detail_counts_past_2_pow_32_and_negative_indices() {
    let (q, k) = bar();
    let key0 = Float64Array::from(&k.to_vec()[..48]);
    let o = svg_outline(&js("M-0.1,-0.6 H7.1 V0.6 H-0.1 Z"), 1e-3, 0.0).unwrap();
    // Ring counts summing past 2³² (wrapped to a small number before).
    let per_key = Uint32Array::from(&[u32::MAX, 2][..]);
    let e = build_detail(&q, &k, 2.0, &o.points(), &o.ring_sizes(), &per_key, &js("")).err().unwrap();
    assert_eq!(code(&e), "too-large");
    let sizes = Uint32Array::from(&[u32::MAX, u32::MAX][..]);
    let per_key = Uint32Array::from(&[1u32, 1][..]);
    let e = build_detail(&q, &k, 2.0, &o.points(), &sizes, &per_key, &js("")).err().unwrap();
    assert_eq!(code(&e), "too-large");
    let d =
        build_detail(&q, &key0, 1.0, &o.points(), &o.ring_sizes(), &Uint32Array::from(&[1u32][..]), &js("")).unwrap();
    // Detail.blend(-1, t) and friends: out-of-range indices, NaN, fractions.
    for seg in [-1.0, 1.0, 0.5, f64::NAN, 4294967295.0] {
        assert_eq!(code(&d.blend(seg, 0.5).err().unwrap()), "bad-argument", "segment {seg}");
    }
    assert_eq!(code(&d.blend(0.0, f64::NAN).err().unwrap()), "bad-option");
    assert_eq!(code(&d.elevations(-1.0).err().unwrap()), "bad-argument");
    assert_eq!(code(&d.missed(1.0).err().unwrap()), "bad-argument");
    assert_eq!(code(&d.locate(-1.0, &Float64Array::new_with_length(0)).err().unwrap()), "bad-argument");
    assert_eq!(code(&d.outline_at(&key0, -1.0, 0.0).err().unwrap()), "bad-argument");
    assert_eq!(code(&d.outline_at(&fake_array(), 0.0, 0.0).err().unwrap()), "bad-argument");
    assert_eq!(code(&d.outline(&key0, &JsValue::from_f64(1.0)).err().unwrap()), "bad-argument");
    assert_eq!(code(&svg_outline(&JsValue::NULL, 1e-3, 0.0).err().unwrap()), "bad-argument");
    assert_eq!(code(&svg_outline(&js("M0 0 L1 0 L1 1 Z"), 1e-3, -3.0).err().unwrap()), "bad-argument");
    // The model still answers.
    assert!(d.blend(0.0, 0.5).is_ok());
    still_works();
}

#[wasm_bindgen_test]
fn surface_detail_bad_indices_and_counts() {
    // A 1-quad shell in z = 0 and a matching surface.
    let quads = Uint32Array::from(&[0u32, 1, 2, 3][..]);
    let x: Vec<f64> = vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];
    let keys: Vec<f64> = x.iter().chain(&x).copied().collect();
    let sp: Vec<f64> = x.iter().enumerate().map(|(i, v)| if i % 3 == 2 { 0.1 } else { *v }).collect();
    let spos: Vec<f64> = sp.iter().chain(&sp).copied().collect();
    let tris = Uint32Array::from(&[0u32, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 3][..]);
    let counts = |a: u32, b: u32| Uint32Array::from(&[a, b][..]);
    let empty = Float64Array::new_with_length(0);
    let build = |q: &Uint32Array, vc: &Uint32Array, tc: &Uint32Array| {
        build_surface_detail(
            q,
            &Float64Array::from(&keys[..]),
            &empty,
            2.0,
            &Float64Array::from(&spos[..]),
            vc,
            &tris,
            tc,
            4.0,
        )
    };
    // Quad index 99999: the docs promise index-out-of-range.
    let e = build(&Uint32Array::from(&[0u32, 1, 2, 99999][..]), &counts(4, 4), &counts(2, 2)).err().unwrap();
    assert_eq!(code(&e), "index-out-of-range");
    assert_eq!(Reflect::get(&e, &js("node")).unwrap().as_f64(), Some(99999.0));
    // Vertex counts summing past 2³².
    assert_eq!(code(&build(&quads, &counts(u32::MAX, 5), &counts(2, 2)).err().unwrap()), "too-large");
    assert_eq!(code(&build(&quads, &counts(4, 4), &counts(u32::MAX, 2)).err().unwrap()), "too-large");
    // Directors of the wrong length name keyDirectors against keyPositions.
    let e = build_surface_detail(
        &quads,
        &Float64Array::from(&keys[..]),
        &Float64Array::from(&[1.0; 5][..]),
        2.0,
        &Float64Array::from(&spos[..]),
        &counts(4, 4),
        &tris,
        &counts(2, 2),
        4.0,
    )
    .err()
    .unwrap();
    assert_eq!(code(&e), "length-mismatch");
    assert!(Reflect::get(&e, &js("message")).unwrap().as_string().unwrap().contains("expected 24"));
    let d = build(&quads, &counts(4, 4), &counts(2, 2)).unwrap();
    // SurfaceDetail.surfaceAt(…, -1, t).
    for seg in [-1.0, 1.0, f64::INFINITY] {
        assert_eq!(code(&d.surface_at(&Float64Array::from(&x[..]), &empty, seg, 0.5).err().unwrap()), "bad-argument");
    }
    assert_eq!(code(&d.surface_at(&JsValue::from_f64(3.0), &empty, 0.0, 0.5).err().unwrap()), "bad-argument");
    assert_eq!(code(&d.key_missed(-1.0).err().unwrap()), "bad-argument");
    assert!(d.surface_at(&Float64Array::from(&x[..]), &empty, 0.0, 0.5).is_ok());
    // defaultDirectors: NaN thickness, a corner beyond the nodes.
    let p = Float64Array::from(&x[..]);
    assert_eq!(code(&default_directors(&quads, &p, f64::NAN).err().unwrap()), "bad-argument");
    assert_eq!(
        code(&default_directors(&Uint32Array::from(&[0u32, 1, 2, 7][..]), &p, 0.1).err().unwrap()),
        "index-out-of-range"
    );
    still_works();
}

#[wasm_bindgen_test]
fn surface_bombs_are_refused_before_allocating() {
    let e = parse_surface(&Uint8Array::from(CORPUS_GLTF), &js("gltf")).err().unwrap();
    assert_eq!(code(&e), "unsupported-surface");
    // 13 elements of 50 M items without properties: no data, skipped at no cost.
    assert_eq!(parse_surface(&Uint8Array::from(CORPUS_PLY), &js("ply")).unwrap().n_triangles(), 1);
    assert_eq!(code(&parse_surface(&JsValue::from_f64(1.0), &js("obj")).err().unwrap()), "bad-argument");
    assert_eq!(
        code(&parse_surface(&Uint8Array::new_with_length(0), &JsValue::UNDEFINED).err().unwrap()),
        "bad-argument"
    );
    // A count of 1e15 is reported as 1e15, not wrapped to 32 bits.
    let json = r#"{"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"accessors":[{"componentType":5126,"count":1000000000000000,"type":"VEC3"}]}"#;
    let e = parse_surface(&Uint8Array::from(json.as_bytes()), &js("gltf")).err().unwrap();
    assert_eq!(code(&e), "too-large");
    assert!(Reflect::get(&e, &js("message")).unwrap().as_string().unwrap().contains("1000000000000000"));
    still_works();
}

#[wasm_bindgen_test]
fn thousands_of_errors_leave_the_instance_working() {
    let (q, k) = bar();
    for i in 0..3000 {
        let e = match i % 4 {
            0 => solve(&q, &k, 2.0, &JsValue::from_f64(5.0), None).err(),
            1 => solve_problem_text(&JsValue::from_f64(123.0), &js(""), None, None).err(),
            2 => solve(&fake_array(), &k, 2.0, &js(""), None).err(),
            _ => validate(&q, &k, -1.0, &js("")).err(),
        };
        assert_eq!(code(&e.unwrap()), "bad-argument");
    }
    still_works();
    let r = solve_problem_text(&js(BAR), &js(r#"{"steps":4}"#), None, None).unwrap();
    assert!(r.energy().is_finite());
}

/// A small deterministic generator (xorshift64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// A hostile JS value: wrong types, fake arrays, typed arrays of every kind with random
/// lengths and contents (huge, NaN, negative), callbacks that cancel or throw.
fn hostile(r: &mut Rng) -> JsValue {
    let len = r.below(40) as u32;
    let num = |r: &mut Rng| match r.below(6) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1.0,
        3 => 4294967295.0,
        4 => 1e300,
        _ => r.below(30) as f64,
    };
    match r.below(14) {
        0 => JsValue::UNDEFINED,
        1 => JsValue::NULL,
        2 => JsValue::TRUE,
        3 => JsValue::from_f64(num(r)),
        4 => js(["", "{", "{\"steps\":2}", "{\"steps\":1e9}", "{\"dim\":3}", "{\"pins\":[99999]}", "obj", "linear"]
            [r.below(8) as usize]),
        5 => fake_array(),
        6 => js_sys::Array::of2(&JsValue::from(1), &js("x")).into(),
        7 => Uint32Array::from(
            &(0..len).map(|_| if r.below(4) == 0 { u32::MAX } else { r.below(30) as u32 }).collect::<Vec<_>>()[..],
        )
        .into(),
        8 => Float64Array::from(&(0..len).map(|_| num(r)).collect::<Vec<_>>()[..]).into(),
        9 => Uint8Array::from(&(0..len).map(|_| r.next() as u8).collect::<Vec<_>>()[..]).into(),
        10 => js_sys::Int32Array::new_with_length(len).into(),
        11 => js_sys::Function::new_no_args("return false;").into(),
        12 => js_sys::Function::new_no_args("throw 1;").into(),
        _ => Object::new().into(),
    }
}

/// Random hostile arguments (each replacing a good one with probability ½) for every
/// export: each call returns a value or throws an Error with a `code`; a trap would end
/// the test run. Then the instance still solves.
#[wasm_bindgen_test]
fn random_hostile_arguments_never_trap() {
    let (q, k) = bar();
    let key0 = Float64Array::from(&k.to_vec()[..48]);
    let o = svg_outline(&js("M-0.1,-0.6 H7.1 V0.6 H-0.1 Z"), 1e-3, 0.0).unwrap();
    let d =
        build_detail(&q, &key0, 1.0, &o.points(), &o.ring_sizes(), &Uint32Array::from(&[1u32][..]), &js("")).unwrap();
    let mut r = Rng(0x2545_f491_4f6c_dd1d);
    let mut codes = std::collections::BTreeMap::new();
    for _ in 0..400 {
        let pick = |good: &JsValue, r: &mut Rng| if r.below(2) == 0 { hostile(r) } else { good.clone() };
        let n = [2.0, -1.0, f64::NAN, 1.5, 70.0][r.below(5) as usize];
        let idx = [0.0, -1.0, 1.0, f64::NAN, 1e10][r.below(5) as usize];
        let opts = js(r#"{"steps":2}"#);
        let res: Result<(), JsValue> = match r.below(9) {
            0 => {
                solve(&pick(&q, &mut r), &pick(&k, &mut r), n, &pick(&opts, &mut r), Some(hostile(&mut r))).map(|_| ())
            }
            1 => validate(&pick(&q, &mut r), &pick(&k, &mut r), n, &pick(&opts, &mut r)),
            2 => baseline(&pick(&q, &mut r), &pick(&k, &mut r), n, &pick(&opts, &mut r), &pick(&js("linear"), &mut r))
                .map(|_| ()),
            3 => solve_problem_text(
                &pick(&js(BAR), &mut r),
                &pick(&opts, &mut r),
                Some(hostile(&mut r)),
                Some(hostile(&mut r)),
            )
            .map(|_| ()),
            4 => parse_surface(&hostile(&mut r), &pick(&js("ply"), &mut r)).map(|_| ()),
            5 => default_directors(&pick(&q, &mut r), &hostile(&mut r), idx).map(|_| ()),
            6 => d.blend(idx, [0.5, f64::NAN, -1.0][r.below(3) as usize]).map(|_| ()),
            7 => d.outline_at(&pick(&key0, &mut r), idx, 0.5).map(|_| ()),
            _ => build_detail(
                &pick(&q, &mut r),
                &pick(&key0, &mut r),
                n,
                &hostile(&mut r),
                &hostile(&mut r),
                &hostile(&mut r),
                &pick(&js(""), &mut r),
            )
            .map(|_| ()),
        };
        if let Err(e) = res {
            let c = code(&e);
            assert!(!c.starts_with("no code"), "{c}");
            *codes.entry(c).or_insert(0) += 1;
        }
    }
    // The values reach past the type checks into the named errors of the core.
    assert!(codes.len() >= 5, "{codes:?}");
    still_works();
}
