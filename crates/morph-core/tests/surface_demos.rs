//! The 3D demo data in web/demos/3d (written by `examples/gen_demos3d.rs`): the problems
//! validate, and each key's elevation map rebuilds its fine surface.

use morph_core::shell::default_directors;
use morph_core::surface::{hausdorff, parse_surface, SurfaceFormat, SurfaceModel, SurfaceOptions};
use morph_core::Problem;

fn demo(name: &str) -> (Vec<[usize; 4]>, Vec<Vec<f64>>, f64) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../web/demos/3d/");
    let text = std::fs::read_to_string(format!("{dir}{name}.json")).unwrap();
    Problem::from_json(&text).unwrap_or_else(|e| panic!("{name}.json: {e}"));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["dim"], 3);
    let quads = v["quads"]
        .as_array()
        .unwrap()
        .iter()
        .map(|q| {
            let q: Vec<usize> = q.as_array().unwrap().iter().map(|i| i.as_u64().unwrap() as usize).collect();
            [q[0], q[1], q[2], q[3]]
        })
        .collect();
    let keys = v["keys"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| {
            k.as_array()
                .unwrap()
                .iter()
                .flat_map(|p| p.as_array().unwrap().iter().map(|c| c.as_f64().unwrap()))
                .collect()
        })
        .collect();
    (quads, keys, v["thickness"].as_f64().unwrap())
}

/// Largest symmetric Hausdorff distance per key, relative to the fine surface's diagonal.
fn check(name: &str, bounds: &[f64]) {
    let (quads, keys, t) = demo(name);
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../web/demos/3d/");
    let surfaces: Vec<_> = (0..keys.len())
        .map(|k| parse_surface(&std::fs::read(format!("{dir}{name}-{k}.obj")).unwrap(), SurfaceFormat::Obj).unwrap())
        .collect();
    let dirs: Vec<Vec<f64>> = keys.iter().map(|x| default_directors(&quads, x, 0.5 * t)).collect();
    let m = SurfaceModel::new(&quads, &keys, &dirs, &surfaces, &SurfaceOptions::default()).unwrap();
    for (k, f) in surfaces.iter().enumerate() {
        // A few rays at an open surface's rim may miss (the OBJ's 4 decimals put the fine
        // disk's rim vertices a hair inside the coarse rim nodes); they are filled.
        let missed = m.elevation_map(k).n_missed();
        assert!(missed * 1000 <= m.n_vertices(), "{name} key {k}: {missed} missed");
        let h = hausdorff(&m.key_surface(k), f) / f.diagonal();
        assert!(h < bounds[k], "{name} key {k}: Hausdorff {h} of the diagonal");
    }
}

#[test]
fn vase_demo() {
    // The disk's rim is a 12-gon of chords (the elevation moves points along the normal, so
    // an open surface's boundary cannot be pushed outwards): R(1 − cos 15°) ≈ 1.2 % of the
    // diagonal. The vase itself is reproduced to well under 1 %.
    check("vase", &[0.015, 0.01]);
}

#[test]
fn heads_demo() {
    // Concave eye sockets and the ears' backs are hidden from the normal rays; 1.5 %.
    check("heads", &[0.015, 0.015]);
}
