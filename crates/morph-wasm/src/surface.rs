//! 3D surfaces ([`morph_core::surface`]): fine surfaces read from OBJ, PLY or glTF
//! bytes, and 3D elevation maps over a shell mesh's patches, rebuilt per frame. Typed
//! arrays in and out; errors are JS `Error`s with `code` (and `key`, `quad`, `node`,
//! `line`, `byte` where known), as in [`crate::error`].

use crate::args::{self, check_corners};
use crate::error::js_error;
use js_sys::{Float64Array, Uint32Array, Uint8Array};
use morph_core::shell::default_directors;
use morph_core::surface::{self, SurfaceFormat, SurfaceModel, SurfaceOptions, TriSurface};
use morph_core::MorphError;
use wasm_bindgen::prelude::*;

fn surface_error(e: &MorphError) -> JsValue {
    let err = js_error(e);
    if let MorphError::MalformedSurface { line, byte, .. } = e {
        if let Some(l) = line {
            let _ = js_sys::Reflect::set(&err, &JsValue::from_str("line"), &JsValue::from(*l as u32));
        }
        if let Some(b) = byte {
            let _ = js_sys::Reflect::set(&err, &JsValue::from_str("byte"), &JsValue::from(*b as u32));
        }
    }
    err
}

/// A triangle surface: `positions()` (x, y, z per vertex) and `triangles()` (three
/// vertex indices per triangle).
#[wasm_bindgen(js_name = TriSurface)]
pub struct JsTriSurface {
    inner: TriSurface,
}

#[wasm_bindgen(js_class = TriSurface)]
impl JsTriSurface {
    pub fn positions(&self) -> Float64Array {
        Float64Array::from(&self.inner.positions[..])
    }
    pub fn triangles(&self) -> Uint32Array {
        let flat: Vec<u32> = self.inner.triangles.iter().flatten().copied().collect();
        Uint32Array::from(&flat[..])
    }
    #[wasm_bindgen(getter, js_name = nVertices)]
    pub fn n_vertices(&self) -> u32 {
        self.inner.n_vertices() as u32
    }
    #[wasm_bindgen(getter, js_name = nTriangles)]
    pub fn n_triangles(&self) -> u32 {
        self.inner.triangles.len() as u32
    }
}

/// Read a surface from file bytes; `format` is `"obj"`, `"ply"`, `"gltf"` (JSON with
/// embedded base64 buffers) or `"glb"`. Throws `malformed-surface` (with `line` or
/// `byte`), `unsupported-surface`, `empty-surface`, `too-large`.
#[wasm_bindgen(js_name = parseSurface)]
pub fn parse_surface(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array")] bytes: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] format: &JsValue,
) -> Result<JsTriSurface, JsValue> {
    let run = || -> Result<TriSurface, MorphError> {
        let f = SurfaceFormat::from_name(&args::text(format, "format", 64, false)?)?;
        surface::parse_surface(&args::bytes(bytes, "bytes", surface::MAX_SURFACE_BYTES)?, f)
    };
    run().map(|inner| JsTriSurface { inner }).map_err(|e| surface_error(&e))
}

/// A shell mesh, its keys and one elevation map per key (see [`SurfaceModel`]).
#[wasm_bindgen]
pub struct SurfaceDetail {
    model: SurfaceModel,
}

fn split(flat: &[f64], n_keys: usize, what: &str) -> Result<Vec<Vec<f64>>, MorphError> {
    if n_keys == 0 {
        return Err(MorphError::TooFewKeys(0));
    }
    if !flat.len().is_multiple_of(3 * n_keys) {
        let expected = flat.len() / (3 * n_keys) * 3 * n_keys;
        return Err(MorphError::LengthMismatch { what: what.into(), expected, found: flat.len() });
    }
    let per = flat.len() / n_keys;
    Ok((0..n_keys).map(|k| flat[k * per..(k + 1) * per].to_vec()).collect())
}

/// Build the elevation maps.
///
/// - `quads`: four node indices per quad (counter-clockwise seen from the director side).
/// - `key_positions`, `key_directors`: `n_keys × n_nodes × 3`, key after key. An empty
///   `key_directors` means the default directors (unit nodal normals of the quads; only
///   their direction matters here).
/// - The fine surfaces of all keys back to back: `surface_positions` (x, y, z),
///   `surface_vertex_counts` (vertices per key), `surface_triangles` (three indices per
///   triangle, counted from the key's first vertex), `surface_triangle_counts`
///   (triangles per key).
/// - `resolution`: intervals per patch edge k (1..=256); the rebuilt surface has
///   (k + 1)² samples per quad, shared edges and corners merged.
///
/// Throws the named errors of [`SurfaceModel::new`] (`surface-not-covered` with `key`,
/// `key-count-mismatch`, `length-mismatch`, `index-out-of-range`, …).
#[wasm_bindgen(js_name = buildSurfaceDetail)]
#[allow(clippy::too_many_arguments)]
pub fn build_surface_detail(
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] quads: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] key_positions: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] key_directors: &JsValue,
    n_keys: f64,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] surface_positions: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] surface_vertex_counts: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] surface_triangles: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] surface_triangle_counts: &JsValue,
    resolution: f64,
) -> Result<SurfaceDetail, JsValue> {
    let run = || -> Result<SurfaceDetail, MorphError> {
        use morph_core::problem::{MAX_KEYS, MAX_NODES, MAX_QUADS};
        let quads = args::quads(&args::u32s(quads, "quads", 4 * MAX_QUADS)?, "quads")?;
        let n_keys = args::whole(n_keys, "nKeys", 0, MAX_KEYS)?;
        let resolution = args::whole(resolution, "resolution", 0, surface::MAX_SURFACE_RESOLUTION)?;
        let kp = args::f64s(key_positions, "keyPositions", 3 * MAX_NODES * MAX_KEYS)?;
        if kp.is_empty() {
            return Err(args::bad("keyPositions", "is empty (it needs nKeys × nNodes × 3 values)"));
        }
        let positions = split(&kp, n_keys, "keyPositions")?;
        check_corners(&quads, positions[0].len() / 3)?;
        let dflat = args::f64s(key_directors, "keyDirectors", 3 * MAX_NODES * MAX_KEYS)?;
        let directors = if dflat.is_empty() {
            positions.iter().map(|x| default_directors(&quads, x, 1.0)).collect()
        } else {
            if dflat.len() != kp.len() {
                return Err(MorphError::LengthMismatch {
                    what: "keyDirectors (empty, or as long as keyPositions)".into(),
                    expected: kp.len(),
                    found: dflat.len(),
                });
            }
            split(&dflat, n_keys, "keyDirectors")?
        };
        let vcounts = args::u32s(surface_vertex_counts, "surfaceVertexCounts", MAX_KEYS)?;
        let tcounts = args::u32s(surface_triangle_counts, "surfaceTriangleCounts", MAX_KEYS)?;
        for (what, n) in [("surfaceVertexCounts", vcounts.len()), ("surfaceTriangleCounts", tcounts.len())] {
            if n != n_keys {
                return Err(MorphError::KeyCountMismatch { what: what.into(), expected: n_keys, found: n });
            }
        }
        let nv = args::sum(&vcounts, "surfaceVertexCounts", surface::MAX_SURFACE_SIZE)?;
        let nt = args::sum(&tcounts, "surfaceTriangleCounts", surface::MAX_SURFACE_SIZE)?;
        let sp = args::f64s(surface_positions, "surfacePositions", 3 * surface::MAX_SURFACE_SIZE)?;
        let st = args::u32s(surface_triangles, "surfaceTriangles", 3 * surface::MAX_SURFACE_SIZE)?;
        if sp.len() != 3 * nv {
            return Err(MorphError::LengthMismatch {
                what: "surfacePositions".into(),
                expected: 3 * nv,
                found: sp.len(),
            });
        }
        if st.len() != 3 * nt {
            return Err(MorphError::LengthMismatch {
                what: "surfaceTriangles".into(),
                expected: 3 * nt,
                found: st.len(),
            });
        }
        let (mut v0, mut t0) = (0usize, 0usize);
        let mut surfaces = Vec::with_capacity(n_keys);
        for k in 0..n_keys {
            let (nv, nt) = (vcounts[k] as usize, tcounts[k] as usize);
            let tris = st[3 * t0..3 * (t0 + nt)].chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
            let s = TriSurface::new(sp[3 * v0..3 * (v0 + nv)].to_vec(), tris).map_err(|e| match e {
                MorphError::EmptySurface { .. } => MorphError::EmptySurface { key: Some(k) },
                MorphError::MalformedSurface { format, line, byte, message } => {
                    MorphError::MalformedSurface { format, line, byte, message: format!("key {k}: {message}") }
                }
                e => e,
            })?;
            surfaces.push(s);
            v0 += nv;
            t0 += nt;
        }
        let opts = SurfaceOptions { resolution, ..SurfaceOptions::default() };
        Ok(SurfaceDetail { model: SurfaceModel::new(&quads, &positions, &directors, &surfaces, &opts)? })
    };
    run().map_err(|e| surface_error(&e))
}

#[wasm_bindgen]
impl SurfaceDetail {
    /// The rebuilt surface's triangles, three vertex indices each; the same for every
    /// frame (two per grid cell, counter-clockwise like the quads).
    pub fn triangles(&self) -> Uint32Array {
        let flat: Vec<u32> = self.model.triangles().iter().flatten().copied().collect();
        Uint32Array::from(&flat[..])
    }

    /// The rebuilt vertex positions (x, y, z per vertex, `nVertices` of them) of a
    /// configuration (`positions`, `directors`: n_nodes × 3; an empty `directors` means
    /// the default directors) with the elevations blended in key segment `segment` at
    /// `t` ∈ [0, 1] (frame f of a path with `steps` frames per segment: segment
    /// ⌊f/steps⌋, t = (f mod steps)/steps; the last frame is segment K − 2 at t = 1).
    #[wasm_bindgen(js_name = surfaceAt)]
    pub fn surface_at(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] positions: &JsValue,
        #[wasm_bindgen(unchecked_param_type = "Float64Array")] directors: &JsValue,
        segment: f64,
        t: f64,
    ) -> Result<Float64Array, JsValue> {
        let run = || -> Result<Vec<f64>, MorphError> {
            let n = 3 * self.model.n_nodes();
            let x = args::f64s(positions, "positions", n)?;
            let mut d = args::f64s(directors, "directors", n)?;
            if d.is_empty() && x.len() == n {
                d = default_directors(self.model.quads(), &x, 1.0);
            }
            let segments = self.model.n_keys().saturating_sub(1).max(1);
            let segment = args::index(segment, "segment", segments, "key segment")?;
            self.model.surface_at(&x, &d, segment, t)
        };
        run().map(|v| Float64Array::from(&v[..])).map_err(|e| surface_error(&e))
    }

    /// 1 for every vertex of key `k`'s map whose ray missed (value filled from neighbours).
    #[wasm_bindgen(js_name = keyMissed)]
    pub fn key_missed(&self, k: f64) -> Result<Uint8Array, JsValue> {
        let m = self.map(k)?;
        let v: Vec<u8> = m.missed.iter().map(|&b| b as u8).collect();
        Ok(Uint8Array::from(&v[..]))
    }

    /// Key `k`'s elevations, one per vertex.
    #[wasm_bindgen(js_name = keyElevations)]
    pub fn key_elevations(&self, k: f64) -> Result<Float64Array, JsValue> {
        Ok(Float64Array::from(&self.map(k)?.values[..]))
    }

    #[wasm_bindgen(getter)]
    pub fn resolution(&self) -> u32 {
        self.model.options().resolution as u32
    }
    #[wasm_bindgen(getter, js_name = nVertices)]
    pub fn n_vertices(&self) -> u32 {
        self.model.n_vertices() as u32
    }
    #[wasm_bindgen(getter, js_name = nTriangles)]
    pub fn n_triangles(&self) -> u32 {
        self.model.triangles().len() as u32
    }
    #[wasm_bindgen(getter, js_name = nKeys)]
    pub fn n_keys(&self) -> u32 {
        self.model.n_keys() as u32
    }
}

impl SurfaceDetail {
    fn map(&self, k: f64) -> Result<&surface::SurfaceElevation, JsValue> {
        let k = args::index(k, "k", self.model.n_keys(), "key").map_err(|e| surface_error(&e))?;
        Ok(self.model.elevation_map(k))
    }
}
