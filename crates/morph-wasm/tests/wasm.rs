//! The wasm-bindgen API run as JavaScript would: typed arrays in, a real solve, typed
//! arrays out (`wasm-pack test --node`, or `--headless --chrome`).
#![cfg(target_arch = "wasm32")]

use js_sys::{Float64Array, Reflect, Uint32Array};
use morph_wasm::{baseline, solve, solve_from, validate};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

/// A JS string argument.
fn js(s: &str) -> JsValue {
    JsValue::from_str(s)
}

const BAR: &str = include_str!("../../../cases/bar-arch.json");
const REFERENCE: &str = include_str!("../../../cases/reference.json");

fn arrays(text: &str) -> (Uint32Array, Float64Array, f64) {
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let quads: Vec<u32> = v["quads"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|q| q.as_array().unwrap().iter().map(|i| i.as_u64().unwrap() as u32))
        .collect();
    let keys = v["keys"].as_array().unwrap();
    let flat: Vec<f64> = keys
        .iter()
        .flat_map(|k| {
            k.as_array().unwrap().iter().flat_map(|p| p.as_array().unwrap().iter().map(|c| c.as_f64().unwrap()))
        })
        .collect();
    (Uint32Array::from(&quads[..]), Float64Array::from(&flat[..]), keys.len() as f64)
}

#[wasm_bindgen_test]
fn solves_the_bar_to_the_reference_energy() {
    let (q, k, n) = arrays(BAR);
    let r: serde_json::Value = serde_json::from_str(REFERENCE).unwrap();
    let want = r["cases"]["bar-arch"]["energy_by_steps"]["64"].as_f64().unwrap();
    let mut levels_seen = 0u32;
    let progress = js_sys::Function::new_with_args(
        "level",
        "globalThis.__levels = Math.max(globalThis.__levels || 0, level + 1); return true;",
    );
    let res = solve(&q, &k, n, &js(r#"{"steps":64}"#), Some(progress.into())).unwrap();
    assert!((res.energy() - want).abs() / want < 1e-8, "{} vs {}", res.energy(), want);
    assert_eq!(res.n_frames(), 65);
    assert_eq!(res.frames().length(), 65 * 24 * 2);
    assert_eq!(res.step_energy().length(), 64);
    assert_eq!(res.inverted().to_vec().iter().map(|&v| v as u32).sum::<u32>(), 0);
    levels_seen += Reflect::get(&js_sys::global(), &JsValue::from_str("__levels")).unwrap().as_f64().unwrap() as u32;
    assert_eq!(levels_seen, 6);
    let path: serde_json::Value = serde_json::from_str(&res.path_json()).unwrap();
    assert_eq!(path["format"], "actual-morph/path");
    assert_eq!(path["frames"].as_array().unwrap().len(), 65);
    let lin = baseline(&q, &k, n, &js(r#"{"steps":64}"#), &js("linear")).unwrap();
    assert!(lin.energy() > 10.0 * res.energy());
}

#[wasm_bindgen_test]
fn bad_input_throws_a_named_error() {
    let (_, k, n) = arrays(BAR);
    // Quad 0 reversed: clockwise.
    let v: serde_json::Value = serde_json::from_str(BAR).unwrap();
    let mut quads: Vec<u32> = v["quads"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|q| q.as_array().unwrap().iter().map(|i| i.as_u64().unwrap() as u32))
        .collect();
    quads[..4].reverse();
    let err = validate(&Uint32Array::from(&quads[..]), &k, n, &js("")).unwrap_err();
    assert_eq!(Reflect::get(&err, &JsValue::from_str("code")).unwrap().as_string().unwrap(), "clockwise-quad");
    assert_eq!(Reflect::get(&err, &JsValue::from_str("quad")).unwrap().as_f64().unwrap(), 0.0);
    let err = solve(&Uint32Array::from(&quads[..]), &k, n, &js(r#"{"poisson":0.7}"#), None).err().unwrap();
    assert_eq!(Reflect::get(&err, &JsValue::from_str("code")).unwrap().as_string().unwrap(), "bad-material");
    let cancel = js_sys::Function::new_no_args("return false;");
    let (q, k, n) = arrays(BAR);
    let err = solve(&q, &k, n, &js(""), Some(cancel.into())).err().unwrap();
    assert_eq!(Reflect::get(&err, &JsValue::from_str("code")).unwrap().as_string().unwrap(), "cancelled");
}

#[wasm_bindgen_test]
fn the_step_energy_option_and_the_swirl_metrics() {
    use morph_wasm::solve_problem_text;
    let swirl = include_str!("../../../cases/scale/swirl16.json");
    let paper = solve_problem_text(&js(swirl), &js(r#"{"steps":16}"#), None, None).unwrap();
    let sym = solve_problem_text(&js(swirl), &js(r#"{"steps":16,"energy":"symmetric"}"#), None, None).unwrap();
    let report = |r: &morph_wasm::MorphResult| -> serde_json::Value { serde_json::from_str(&r.report()).unwrap() };
    assert_eq!(report(&paper)["energy"], "paper");
    assert_eq!(report(&sym)["energy"], "symmetric");
    assert!(paper.smoothness().to_vec()[0] > 8.0 && sym.smoothness().to_vec()[0] < 1.2);
    assert!(report(&paper)["notes"].to_string().contains("symmetric"));
    assert_eq!(sym.min_area_ratio().length(), sym.n_frames());
    // A bad energy is a named option error, and the instance keeps working.
    let e = solve_problem_text(&js(swirl), &js(r#"{"energy":"elastic"}"#), None, None).err().unwrap();
    assert_eq!(Reflect::get(&e, &JsValue::from_str("code")).unwrap().as_string().unwrap(), "bad-option");
    assert!(solve_problem_text(&js(swirl), &js(r#"{"steps":4}"#), None, None).is_ok());
}

#[wasm_bindgen_test]
fn a_rigid_translation_converges_with_every_frame() {
    use morph_wasm::solve_problem_text;
    let text = r#"{"format": "actual-morph/problem", "version": 1, "quads": [[0, 1, 3, 2]],
        "keys": [[[0, 0], [1, 0], [0, 1], [1, 1]], [[3, 1], [4, 1], [3, 2], [4, 2]]], "steps": 8}"#;
    for energy in ["paper", "symmetric"] {
        let options = format!(r#"{{"energy":"{energy}"}}"#);
        let r = solve_problem_text(&js(text), &js(&options), None, None).unwrap();
        let report: serde_json::Value = serde_json::from_str(&r.report()).unwrap();
        assert_eq!(report["converged"], true, "{energy}: {report}");
        assert_eq!(r.n_frames(), 9, "{energy}");
        assert!(r.energy() < 1e-24, "{energy}: U = {}", r.energy());
    }
}

#[wasm_bindgen_test]
fn warm_start_from_a_previous_result() {
    let (q, k, n) = arrays(BAR);
    let cold = solve(&q, &k, n, &js(r#"{"steps":16}"#), None).unwrap();
    let warm = solve_from(&q, &k, n, &js(r#"{"steps":16}"#), &cold.frames(), None).unwrap();
    assert!((warm.energy() - cold.energy()).abs() <= 1e-12 * cold.energy());
    let report: serde_json::Value = serde_json::from_str(&warm.report()).unwrap();
    assert_eq!(report["init"], "given");
    assert_eq!(report["levels"].as_array().unwrap().len(), 1);
    let err = solve_from(&q, &k, n, &js(r#"{"steps":8}"#), &cold.frames(), None).err().unwrap();
    assert_eq!(Reflect::get(&err, &JsValue::from_str("code")).unwrap().as_string().unwrap(), "bad-option");
}

/// The detail API: an SVG outline per key, elevation maps, a rebuilt frame outline,
/// located and placed points, and the named errors.
#[wasm_bindgen_test]
fn detail_outlines_from_svg_rebuild_and_correspond() {
    use morph_wasm::{build_detail, svg_outline};
    let (q, k, _) = arrays(BAR);
    let key0: Vec<f64> = k.to_vec()[..48].to_vec();
    // Key 0 is the rectangle [0, 7] × [−0.5, 0.5]; its outline, 0.1 outside, as SVG.
    let o = svg_outline(&js("M-0.1,-0.6 H7.1 V0.6 H-0.1 Z"), 1e-3, 0.0).unwrap();
    assert_eq!(o.n_rings(), 1);
    assert_eq!(o.ring_sizes().to_vec(), vec![4]);
    let d = build_detail(
        &q,
        &Float64Array::from(&key0[..]),
        1.0,
        &o.points(),
        &o.ring_sizes(),
        &Uint32Array::from(&[1u32][..]),
        &js(r#"{"resolution":8}"#),
    )
    .unwrap();
    assert_eq!(d.resolution(), 8);
    let e = d.elevations(0.0).unwrap().to_vec();
    assert_eq!(e.len(), d.n_edges() as usize * 9);
    assert!(e.iter().all(|v| (v - 0.1).abs() < 1e-12));
    let ring = d.outline_at(&Float64Array::from(&key0[..]), 0.0, 0.0).unwrap();
    assert_eq!(ring.points().length(), d.n_edges() * 9 * 2);
    let anchors = d.locate(0.0, &Float64Array::from(&[3.5, 0.0, 3.5, 0.55, 50.0, 50.0][..])).unwrap();
    assert_eq!(anchors.kinds().to_vec(), vec![1, 2, 0]);
    let placed = d.place(&anchors, &Float64Array::from(&key0[..]), &d.elevations(0.0).unwrap()).unwrap().to_vec();
    assert!((placed[0] - 3.5).abs() < 1e-9 && placed[1].abs() < 1e-9);
    assert!((placed[2] - 3.5).abs() < 1e-9 && (placed[3] - 0.55).abs() < 1e-9);
    let code = |e: &JsValue| Reflect::get(e, &JsValue::from_str("code")).unwrap().as_string().unwrap();
    let err = svg_outline(&js("M 0 0 L 1 #"), 1e-3, 0.0).err().unwrap();
    assert_eq!(code(&err), "malformed-svg-path");
    assert_eq!(Reflect::get(&err, &JsValue::from_str("position")).unwrap().as_f64(), Some(10.0));
    // Two keys, one outline.
    let err = build_detail(&q, &k, 2.0, &o.points(), &o.ring_sizes(), &Uint32Array::from(&[1u32][..]), &js(""))
        .err()
        .unwrap();
    assert_eq!(code(&err), "key-count-mismatch");
    // An outline the mesh does not enclose.
    let far = svg_outline(&js("M20,20 h1 v1 h-1 z"), 1e-3, 0.0).unwrap();
    let err = build_detail(
        &q,
        &Float64Array::from(&key0[..]),
        1.0,
        &far.points(),
        &far.ring_sizes(),
        &Uint32Array::from(&[1u32][..]),
        &js(""),
    )
    .err()
    .unwrap();
    assert_eq!(code(&err), "outline-not-covered");
    assert_eq!(Reflect::get(&err, &JsValue::from_str("key")).unwrap().as_f64(), Some(0.0));
}

/// A 2×2 shell strip bent into an arc: a small 3D problem file.
fn arc_problem() -> String {
    let mut k0 = Vec::new();
    let mut k1 = Vec::new();
    for r in 0..3 {
        for c in 0..3 {
            let (x, y) = (c as f64, r as f64);
            k0.push(format!("[{x},{y},0]"));
            let a = 0.6 * (x - 1.0);
            k1.push(format!("[{},{y},{}]", 1.0 + a.sin() / 0.6, (a.cos() - 1.0) / 0.6));
        }
    }
    let id = |r: usize, c: usize| r * 3 + c;
    let quads: Vec<String> = (0..2)
        .flat_map(|r| {
            (0..2).map(move |c| format!("[{},{},{},{}]", id(r, c), id(r, c + 1), id(r + 1, c + 1), id(r + 1, c)))
        })
        .collect();
    format!(
        r#"{{"format":"actual-morph/problem","version":1,"dim":3,"quads":[{}],"keys":[[{}],[{}]],"thickness":0.1,"steps":8}}"#,
        quads.join(","),
        k0.join(","),
        k1.join(",")
    )
}

#[wasm_bindgen_test]
fn solves_a_3d_shell_problem_file() {
    use morph_wasm::{baseline_problem_text, default_directors, solve_problem_text};
    let text = arc_problem();
    let level_done = js_sys::Function::new_with_args(
        "steps, n, f, d, e",
        "(globalThis.__lv = globalThis.__lv || []).push([steps, n, f.length, d.length, e]); return true;",
    );
    let res = solve_problem_text(&js(&text), &js(""), None, Some(level_done.into())).unwrap();
    // Each ladder level's optimum came out as it was found: 2, 4 and 8 steps.
    let lv = js_sys::Array::from(&Reflect::get(&js_sys::global(), &JsValue::from_str("__lv")).unwrap());
    let seen: Vec<Vec<f64>> =
        lv.iter().map(|v| js_sys::Array::from(&v).iter().map(|x| x.as_f64().unwrap()).collect()).collect();
    assert_eq!(seen.len(), 3);
    for (row, steps) in seen.iter().zip([2.0, 4.0, 8.0]) {
        assert_eq!(&row[..4], &[steps, steps + 1.0, (steps + 1.0) * 27.0, (steps + 1.0) * 27.0]);
    }
    assert!((seen[2][4] - res.energy()).abs() <= 1e-12 * res.energy());
    assert_eq!(res.dim(), 3);
    assert_eq!(res.n_frames(), 9);
    assert_eq!(res.frames().length(), 9 * 9 * 3);
    assert_eq!(res.directors().length(), 9 * 9 * 3);
    assert_eq!(res.inverted().to_vec().iter().map(|&v| v as u32).sum::<u32>(), 0);
    let lin = baseline_problem_text(&js(&text), &js(""), &js("linear")).unwrap();
    assert!(res.energy() > 0.0 && res.energy() < lin.energy());
    // Key 0's directors are the default ones: normals × thickness / 2.
    let d = res.directors().to_vec();
    assert!(d[..27].chunks(3).all(|v| v[0].abs() < 1e-12 && v[1].abs() < 1e-12 && (v[2] - 0.05).abs() < 1e-12));
    let pos: Vec<f64> = res.frames().to_vec()[..27].to_vec();
    let quads: Vec<u32> = vec![0, 1, 4, 3, 1, 2, 5, 4, 3, 4, 7, 6, 4, 5, 8, 7];
    let dd = default_directors(&Uint32Array::from(&quads[..]), &Float64Array::from(&pos[..]), 0.05).unwrap().to_vec();
    assert!(dd.iter().zip(&d[..27]).all(|(a, b)| (a - b).abs() < 1e-12));
    let path: serde_json::Value = serde_json::from_str(&res.path_json()).unwrap();
    assert_eq!(path["dim"], 3);
    assert_eq!(path["directors"].as_array().unwrap().len(), 9);
    // A 2D-only option is a named error.
    let err = solve_problem_text(&js(&text), &js(r#"{"init":"arap"}"#), None, None).err().unwrap();
    assert_eq!(Reflect::get(&err, &JsValue::from_str("code")).unwrap().as_string().unwrap(), "bad-option");
}

/// The report's times come from `performance.now()` (fractions of a millisecond), not
/// `Date.now()` (whole milliseconds) nor the core's stopped wasm32 default (0).
#[wasm_bindgen_test]
fn the_report_times_with_performance_now() {
    let (q, k, n) = arrays(BAR);
    let res = solve(&q, &k, n, &js(r#"{"steps":64}"#), None).unwrap();
    let report: serde_json::Value = serde_json::from_str(&res.report()).unwrap();
    let total = report["total_ms"].as_f64().unwrap();
    let levels: Vec<f64> =
        report["levels"].as_array().unwrap().iter().map(|l| l["time_ms"].as_f64().unwrap()).collect();
    assert_eq!(levels.len(), 6);
    assert!(total > 0.0 && levels.iter().sum::<f64>() <= total, "{total} ms, levels {levels:?}");
    assert!(
        levels.iter().chain([&total]).any(|t| t.fract() != 0.0),
        "every time is a whole number of milliseconds: {total} ms, levels {levels:?}"
    );
}
