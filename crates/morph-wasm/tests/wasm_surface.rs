//! The wasm-bindgen surface API as JavaScript would call it (`wasm-pack test --node`).
#![cfg(target_arch = "wasm32")]

use js_sys::{Float64Array, Reflect, Uint32Array, Uint8Array};
use morph_wasm::{build_surface_detail, parse_surface};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

/// A 2×2 grid of unit quads in z = 0 and, as OBJ, a square 0.2 above it.
fn plane() -> (Vec<u32>, Vec<f64>) {
    let id = |i: u32, j: u32| j * 3 + i;
    let mut quads = Vec::new();
    for j in 0..2 {
        for i in 0..2 {
            quads.extend([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let x = (0..3).flat_map(|j| (0..3).flat_map(move |i| [i as f64, j as f64, 0.0])).collect();
    (quads, x)
}

const OBJ: &str = "v 0 0 0.2\nv 2 0 0.2\nv 2 2 0.2\nv 0 2 0.2\nf 1 2 3 4\n";

#[wasm_bindgen_test]
fn parse_build_and_rebuild() {
    let s = parse_surface(&Uint8Array::from(OBJ.as_bytes()), &JsValue::from_str("obj")).unwrap();
    assert_eq!(s.n_vertices(), 4);
    assert_eq!(s.triangles().to_vec(), vec![0, 1, 2, 0, 2, 3]);
    let (quads, x) = plane();
    let keys: Vec<f64> = x.iter().chain(x.iter()).copied().collect();
    let pos: Vec<f64> = s.positions().to_vec().iter().chain(s.positions().to_vec().iter()).copied().collect();
    let tris: Vec<u32> = s.triangles().to_vec().iter().chain(s.triangles().to_vec().iter()).copied().collect();
    let d = build_surface_detail(
        &Uint32Array::from(&quads[..]),
        &Float64Array::from(&keys[..]),
        &Float64Array::new_with_length(0),
        2.0,
        &Float64Array::from(&pos[..]),
        &Uint32Array::from(&[4u32, 4][..]),
        &Uint32Array::from(&tris[..]),
        &Uint32Array::from(&[2u32, 2][..]),
        4.0,
    )
    .unwrap();
    assert_eq!(d.resolution(), 4);
    assert_eq!(d.n_vertices(), 81);
    assert_eq!(d.triangles().length(), 3 * 2 * 16 * 4);
    let v = d.surface_at(&Float64Array::from(&x[..]), &Float64Array::new_with_length(0), 0.0, 0.5).unwrap().to_vec();
    assert_eq!(v.len(), 3 * 81);
    assert!(v.chunks(3).all(|p| (p[2] - 0.2).abs() < 1e-12));
    assert!(d.key_missed(1.0).unwrap().to_vec().iter().all(|&m| m == 0));
    assert!(d.key_missed(2.0).is_err());
}

#[wasm_bindgen_test]
fn errors_carry_codes_and_lines() {
    let e = parse_surface(&Uint8Array::from(&b"v 0 0 0\nv 1 q 0\n"[..]), &JsValue::from_str("obj")).err().unwrap();
    let code = Reflect::get(&e, &JsValue::from_str("code")).unwrap();
    assert_eq!(code.as_string().unwrap(), "malformed-surface");
    assert_eq!(Reflect::get(&e, &JsValue::from_str("line")).unwrap().as_f64(), Some(2.0));
    let e = parse_surface(&Uint8Array::from(&b""[..]), &JsValue::from_str("stl")).err().unwrap();
    assert_eq!(Reflect::get(&e, &JsValue::from_str("code")).unwrap().as_string().unwrap(), "unsupported-surface");
}
