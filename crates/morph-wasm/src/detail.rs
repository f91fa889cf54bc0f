//! Detailed 2D shapes (§2.2, §3.4; [`morph_core::detail`]): SVG outlines, elevation maps
//! over the mesh boundary, and point-to-point correspondence through the morph.

use crate::args::{self, MAX_KEY_VALUES, MAX_OPTIONS_BYTES, MAX_QUAD_VALUES};
use crate::error::js_error;
use js_sys::{Float64Array, Uint32Array, Uint8Array};
use morph_core::detail::{Anchor, DetailModel, DetailOptions, Flatten, Outline};
use morph_core::MorphError;
use serde::Deserialize;
use wasm_bindgen::prelude::*;

/// Polylines as typed arrays: all points back to back (`x, y`), and the point count of
/// each ring.
#[wasm_bindgen]
pub struct Polylines {
    points: Vec<f64>,
    sizes: Vec<u32>,
}

impl Polylines {
    fn from_rings(rings: &[Vec<[f64; 2]>]) -> Self {
        Polylines {
            points: rings.iter().flatten().flat_map(|p| [p[0], p[1]]).collect(),
            sizes: rings.iter().map(|r| r.len() as u32).collect(),
        }
    }
}

#[wasm_bindgen]
impl Polylines {
    /// `x, y` of every point, ring after ring.
    pub fn points(&self) -> Float64Array {
        Float64Array::from(&self.points[..])
    }
    /// Points per ring.
    #[wasm_bindgen(js_name = ringSizes)]
    pub fn ring_sizes(&self) -> Uint32Array {
        Uint32Array::from(&self.sizes[..])
    }
    #[wasm_bindgen(getter, js_name = nRings)]
    pub fn n_rings(&self) -> u32 {
        self.sizes.len() as u32
    }
}

/// Parse SVG path data into a validated outline (closed rings). `segments` > 0 flattens
/// every curve into that many segments, else curves are flattened to the chord
/// `tolerance`. Throws `malformed-svg-path` (with `position`), `empty-outline`,
/// `degenerate-outline`, `bad-option`.
#[wasm_bindgen(js_name = svgOutline)]
pub fn svg_outline(
    #[wasm_bindgen(unchecked_param_type = "string")] d: &JsValue,
    tolerance: f64,
    segments: f64,
) -> Result<Polylines, JsValue> {
    let parsed = || -> Result<Outline, MorphError> {
        let d = args::text(d, "d", morph_core::problem::MAX_TEXT_BYTES, false)?;
        let segments = args::whole(segments, "segments", 0, morph_core::detail::svg::MAX_SEGMENTS_PER_CURVE)?;
        let flatten = if segments > 0 { Flatten::Segments(segments) } else { Flatten::Tolerance(tolerance) };
        Outline::from_svg(&d, flatten)
    };
    match parsed() {
        Ok(o) => Ok(Polylines::from_rings(&o.rings)),
        Err(e) => {
            let err = js_error(&e);
            if let MorphError::MalformedSvgPath { pos, .. } = e {
                let _ = js_sys::Reflect::set(&err, &JsValue::from_str("position"), &JsValue::from(pos as u32));
            }
            Err(err)
        }
    }
}

/// Detail options as JSON: `{"resolution", "reach_in", "reach_out", "max_miss_fraction",
/// "smoothing"}`, all optional (see [`DetailOptions`]).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct DetailOptionsJson {
    resolution: Option<usize>,
    reach_in: Option<f64>,
    reach_out: Option<f64>,
    max_miss_fraction: Option<f64>,
    smoothing: Option<usize>,
}

/// A mesh, its keys and one elevation map per key (see [`DetailModel`]).
#[wasm_bindgen]
pub struct Detail {
    model: DetailModel,
}

/// Build the elevation maps. `quads`, `keys`, `n_keys` as for [`solve`](crate::morph::solve); the outlines of
/// all keys back to back: `outline_points` (`x, y`), `ring_sizes` (points per ring, all
/// rings of key 0 first) and `rings_per_key` (`n_keys` entries). Throws the named errors
/// of [`DetailModel::new`] (`key-count-mismatch`, `outline-not-covered` with `key`, …).
#[wasm_bindgen(js_name = buildDetail)]
#[allow(clippy::too_many_arguments)]
pub fn build_detail(
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] quads: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] keys: &JsValue,
    n_keys: f64,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] outline_points: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] ring_sizes: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] rings_per_key: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] options: &JsValue,
) -> Result<Detail, JsValue> {
    let run = || -> Result<Detail, MorphError> {
        let text = args::text(options, "options", MAX_OPTIONS_BYTES, true)?;
        let o: DetailOptionsJson = if text.trim().is_empty() {
            DetailOptionsJson::default()
        } else {
            serde_json::from_str(&text).map_err(|e| MorphError::BadOption(e.to_string()))?
        };
        let d = DetailOptions::default();
        let opts = DetailOptions {
            resolution: o.resolution.unwrap_or(d.resolution),
            reach_in: o.reach_in.unwrap_or(d.reach_in),
            reach_out: o.reach_out.unwrap_or(d.reach_out),
            max_miss_fraction: o.max_miss_fraction.unwrap_or(d.max_miss_fraction),
            smoothing: o.smoothing.unwrap_or(d.smoothing),
        };
        let quads = args::quads(&args::u32s(quads, "quads", MAX_QUAD_VALUES)?, "quads")?;
        let flat = args::f64s(keys, "keys", MAX_KEY_VALUES)?;
        let n_keys = args::whole(n_keys, "nKeys", 0, morph_core::problem::MAX_KEYS)?;
        if n_keys == 0 {
            return Err(MorphError::TooFewKeys(0));
        }
        if !flat.len().is_multiple_of(2 * n_keys) {
            let expected = flat.len() / (2 * n_keys) * 2 * n_keys;
            return Err(MorphError::LengthMismatch { what: "keys".into(), expected, found: flat.len() });
        }
        let n_nodes = flat.len() / (2 * n_keys);
        let keys: Vec<Vec<f64>> = flat.chunks(2 * n_nodes.max(1)).map(|c| c.to_vec()).collect();
        let per_key = args::u32s(rings_per_key, "ringsPerKey", morph_core::problem::MAX_KEYS)?;
        if per_key.len() != n_keys {
            return Err(MorphError::KeyCountMismatch {
                what: "outlines (rings_per_key entries)".into(),
                expected: n_keys,
                found: per_key.len(),
            });
        }
        let max_pts = morph_core::detail::MAX_OUTLINE_POINTS;
        let n_rings = args::sum(&per_key, "ringsPerKey", max_pts)?;
        let sizes = args::u32s(ring_sizes, "ringSizes", max_pts)?;
        if sizes.len() != n_rings {
            return Err(MorphError::LengthMismatch {
                what: "ring_sizes".into(),
                expected: n_rings,
                found: sizes.len(),
            });
        }
        let n_pts = args::sum(&sizes, "ringSizes", max_pts)?;
        let sizes: Vec<usize> = sizes.into_iter().map(|s| s as usize).collect();
        let pts = args::f64s(outline_points, "outlinePoints", 2 * max_pts)?;
        if pts.len() != 2 * n_pts {
            return Err(MorphError::LengthMismatch {
                what: "outline_points".into(),
                expected: 2 * n_pts,
                found: pts.len(),
            });
        }
        let (mut ring, mut at) = (0usize, 0usize);
        let mut outlines = Vec::with_capacity(n_keys);
        for (k, &r) in per_key.iter().enumerate() {
            let sz = &sizes[ring..ring + r as usize];
            let m: usize = sz.iter().sum();
            let o = Outline::from_flat(&pts[2 * at..2 * (at + m)], sz).map_err(|e| match e {
                MorphError::EmptyOutline { .. } => MorphError::EmptyOutline { key: Some(k) },
                MorphError::DegenerateOutline { ring, reason, .. } => {
                    MorphError::DegenerateOutline { key: Some(k), ring, reason }
                }
                e => e,
            })?;
            outlines.push(o);
            ring += r as usize;
            at += m;
        }
        let mesh = morph_core::Mesh::plane(quads, n_nodes);
        Ok(Detail { model: DetailModel::new(&mesh, &keys, &outlines, &opts)? })
    };
    run().map_err(|e| js_error(&e))
}

/// Located points: per point a kind (0 not located, 1 inside an element, 2 in an edge's
/// strip, 3 in a corner wedge), an index (element or boundary edge) and two parameters
/// ((ξ, η), (ξ, fraction) or (θ, fraction)).
#[wasm_bindgen]
pub struct Anchors {
    anchors: Vec<Option<Anchor>>,
}

#[wasm_bindgen]
impl Anchors {
    #[wasm_bindgen(getter)]
    pub fn length(&self) -> u32 {
        self.anchors.len() as u32
    }
    /// 0 not located, 1 inside, 2 strip, 3 corner.
    pub fn kinds(&self) -> Uint8Array {
        let k: Vec<u8> = self
            .anchors
            .iter()
            .map(|a| match a {
                None => 0,
                Some(Anchor::Inside { .. }) => 1,
                Some(Anchor::Strip { .. }) => 2,
                Some(Anchor::Corner { .. }) => 3,
            })
            .collect();
        Uint8Array::from(&k[..])
    }
    /// Element (kind 1) or boundary edge (kinds 2, 3); 0 when not located.
    pub fn index(&self) -> Uint32Array {
        let k: Vec<u32> = self
            .anchors
            .iter()
            .map(|a| match *a {
                None => 0,
                Some(Anchor::Inside { element, .. }) => element as u32,
                Some(Anchor::Strip { edge, .. } | Anchor::Corner { edge, .. }) => edge as u32,
            })
            .collect();
        Uint32Array::from(&k[..])
    }
    /// Two parameters per point.
    pub fn params(&self) -> Float64Array {
        let p: Vec<f64> = self
            .anchors
            .iter()
            .flat_map(|a| match *a {
                None => [0.0, 0.0],
                Some(Anchor::Inside { xi, eta, .. }) => [xi, eta],
                Some(Anchor::Strip { xi, fraction, .. }) => [xi, fraction],
                Some(Anchor::Corner { theta, fraction, .. }) => [theta, fraction],
            })
            .collect();
        Float64Array::from(&p[..])
    }
}

#[wasm_bindgen]
impl Detail {
    /// Intervals per boundary edge (each edge has `resolution + 1` samples).
    #[wasm_bindgen(getter)]
    pub fn resolution(&self) -> u32 {
        self.model.options().resolution as u32
    }
    #[wasm_bindgen(getter, js_name = nEdges)]
    pub fn n_edges(&self) -> u32 {
        self.model.boundary().len() as u32
    }
    /// Boundary edges as node pairs (a, b), outward normal on the right of a → b.
    #[wasm_bindgen(js_name = boundaryEdges)]
    pub fn boundary_edges(&self) -> Uint32Array {
        let v: Vec<u32> = self.model.boundary().edges.iter().flat_map(|&(a, b)| [a as u32, b as u32]).collect();
        Uint32Array::from(&v[..])
    }
    /// Edge indices of every boundary loop, loop after loop (sizes in [`Detail::loop_sizes`]).
    #[wasm_bindgen(js_name = loopEdges)]
    pub fn loop_edges(&self) -> Uint32Array {
        let v: Vec<u32> = self.model.boundary().loops.iter().flatten().map(|&e| e as u32).collect();
        Uint32Array::from(&v[..])
    }
    /// Edges per boundary loop.
    #[wasm_bindgen(js_name = loopSizes)]
    pub fn loop_sizes(&self) -> Uint32Array {
        let v: Vec<u32> = self.model.boundary().loops.iter().map(|l| l.len() as u32).collect();
        Uint32Array::from(&v[..])
    }
    /// Key `key`'s elevation map: `nEdges × (resolution + 1)`, edge-major.
    pub fn elevations(&self, key: f64) -> Result<Float64Array, JsValue> {
        let key = self.check_key(key)?;
        Ok(Float64Array::from(&self.model.elevation_map(key).values[..]))
    }
    /// 1 where key `key`'s ray missed and the value was interpolated.
    pub fn missed(&self, key: f64) -> Result<Uint8Array, JsValue> {
        let key = self.check_key(key)?;
        let v: Vec<u8> = self.model.elevation_map(key).missed.iter().map(|&m| m as u8).collect();
        Ok(Uint8Array::from(&v[..]))
    }
    /// Elevations blended between keys `segment` and `segment + 1` at t ∈ [0, 1].
    pub fn blend(&self, segment: f64, t: f64) -> Result<Float64Array, JsValue> {
        let run = || self.model.blend(self.segment(segment)?, t);
        run().map(|v| Float64Array::from(&v[..])).map_err(|e| js_error(&e))
    }
    /// The outline of a configuration (`x, y` per node) with the given elevations.
    pub fn outline(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] coords: &JsValue,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] elevations: &JsValue,
    ) -> Result<Polylines, JsValue> {
        let run = || -> Result<Polylines, MorphError> {
            let (x, v) = (self.coords(coords)?, self.values(elevations)?);
            Ok(Polylines::from_rings(&self.model.outline(&x, &v)?))
        };
        run().map_err(|e| js_error(&e))
    }
    /// The outline of a frame in key segment `segment` at t: [`Detail::blend`] + [`Detail::outline`].
    #[wasm_bindgen(js_name = outlineAt)]
    pub fn outline_at(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] coords: &JsValue,
        segment: f64,
        t: f64,
    ) -> Result<Polylines, JsValue> {
        let run = || -> Result<Polylines, MorphError> {
            let v = self.model.blend(self.segment(segment)?, t)?;
            Ok(Polylines::from_rings(&self.model.outline(&self.coords(coords)?, &v)?))
        };
        run().map_err(|e| js_error(&e))
    }
    /// Locate points (`x, y` pairs) of key `key`'s shape.
    pub fn locate(
        &self,
        key: f64,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] points: &JsValue,
    ) -> Result<Anchors, JsValue> {
        let run = || -> Result<Anchors, MorphError> {
            let key = args::index(key, "key", self.model.n_keys(), "key")?;
            let points = args::f64s(points, "points", 2 * morph_core::detail::MAX_OUTLINE_POINTS)?;
            Ok(Anchors { anchors: self.model.locate_all(key, &points)? })
        };
        run().map_err(|e| js_error(&e))
    }
    /// Positions (`x, y` per anchor; 0, 0 for points not located) in a configuration with
    /// the given elevations.
    pub fn place(
        &self,
        anchors: &Anchors,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] coords: &JsValue,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] elevations: &JsValue,
    ) -> Result<Float64Array, JsValue> {
        let run = || -> Result<Float64Array, MorphError> {
            let (x, v) = (self.coords(coords)?, self.values(elevations)?);
            let p = self.model.place_all(&anchors.anchors, &x, &v)?;
            let flat: Vec<f64> = p.iter().flat_map(|q| q.unwrap_or([0.0, 0.0])).collect();
            Ok(Float64Array::from(&flat[..]))
        };
        run().map_err(|e| js_error(&e))
    }
}

impl Detail {
    fn check_key(&self, key: f64) -> Result<usize, JsValue> {
        args::index(key, "key", self.model.n_keys(), "key").map_err(|e| js_error(&e))
    }

    /// A key segment index (0-based, below keys − 1; segment 0 for a single key).
    fn segment(&self, segment: f64) -> Result<usize, MorphError> {
        args::index(segment, "segment", self.model.n_keys().saturating_sub(1).max(1), "key segment")
    }

    /// A configuration argument (x, y per node), copied after the length check.
    fn coords(&self, v: &JsValue) -> Result<Vec<f64>, MorphError> {
        args::f64s(v, "coords", 2 * morph_core::problem::MAX_NODES)
    }

    /// An elevations argument, copied after the length check.
    fn values(&self, v: &JsValue) -> Result<Vec<f64>, MorphError> {
        let n = self.model.boundary().len() * (self.model.options().resolution + 1);
        args::f64s(v, "elevations", n)
    }
}
