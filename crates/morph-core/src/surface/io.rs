//! Readers for OBJ, PLY and glTF 2.0 triangle surfaces, and a small OBJ writer.

use super::TriSurface;
use crate::error::MorphError;
use serde_json::Value;

/// A surface file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceFormat {
    Obj,
    Ply,
    /// glTF 2.0 JSON with embedded base64 `data:` buffers.
    Gltf,
    /// Binary glTF 2.0.
    Glb,
}

impl SurfaceFormat {
    /// `"obj"`, `"ply"`, `"gltf"` or `"glb"` (case-insensitive, a leading dot allowed);
    /// anything else is `UnsupportedSurface`.
    pub fn from_name(name: &str) -> Result<SurfaceFormat, MorphError> {
        match name.trim().trim_start_matches('.').to_ascii_lowercase().as_str() {
            "obj" => Ok(SurfaceFormat::Obj),
            "ply" => Ok(SurfaceFormat::Ply),
            "gltf" => Ok(SurfaceFormat::Gltf),
            "glb" => Ok(SurfaceFormat::Glb),
            other => Err(MorphError::UnsupportedSurface {
                format: other.into(),
                message: "unknown format (expected obj, ply, gltf or glb)".into(),
            }),
        }
    }

    fn name(self) -> &'static str {
        match self {
            SurfaceFormat::Obj => "OBJ",
            SurfaceFormat::Ply => "PLY",
            SurfaceFormat::Gltf => "glTF",
            SurfaceFormat::Glb => "GLB",
        }
    }
}

/// Parse `bytes` as `format` into a validated surface.
pub fn parse_surface(bytes: &[u8], format: SurfaceFormat) -> Result<TriSurface, MorphError> {
    match format {
        SurfaceFormat::Obj => parse_obj(&String::from_utf8_lossy(bytes)),
        SurfaceFormat::Ply => parse_ply(bytes),
        SurfaceFormat::Gltf => parse_gltf(bytes),
        SurfaceFormat::Glb => parse_glb(bytes),
    }
}

fn malformed(f: SurfaceFormat, line: Option<usize>, byte: Option<usize>, m: impl Into<String>) -> MorphError {
    MorphError::MalformedSurface { format: f.name().into(), line, byte, message: m.into() }
}

fn unsupported(f: SurfaceFormat, m: impl Into<String>) -> MorphError {
    MorphError::UnsupportedSurface { format: f.name().into(), message: m.into() }
}

/// Fan-triangulate a polygon (a, b, c, d, …) → (a, b, c), (a, c, d), …
fn fan(poly: &[u32], out: &mut Vec<[u32; 3]>) {
    for i in 1..poly.len().saturating_sub(1) {
        out.push([poly[0], poly[i], poly[i + 1]]);
    }
}

// ---- OBJ --------------------------------------------------------------------------------

/// Wavefront OBJ: `v x y z [w]` (extra values such as vertex colours are ignored) and
/// `f` polygons with `i`, `i/t`, `i//n` or `i/t/n` references, 1-based or negative
/// (relative to the vertices read so far), fan-triangulated. Every other statement
/// (`vt`, `vn`, `g`, `o`, `s`, `usemtl`, `mtllib`, `l`, `p`, …) is ignored.
/// Errors: `MalformedSurface` with the line, `EmptySurface`.
pub fn parse_obj(text: &str) -> Result<TriSurface, MorphError> {
    let f = SurfaceFormat::Obj;
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut poly = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line_no = ln + 1;
        let line = line.split('#').next().unwrap_or("");
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for (k, slot) in c.iter_mut().enumerate() {
                    let tok = it.next().ok_or_else(|| {
                        malformed(f, Some(line_no), None, format!("vertex has {k} coordinates, needs 3"))
                    })?;
                    *slot =
                        tok.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                            malformed(f, Some(line_no), None, format!("bad vertex coordinate {tok:?}"))
                        })?;
                }
                positions.extend_from_slice(&c);
            }
            Some("f") => {
                poly.clear();
                let n_v = (positions.len() / 3) as i64;
                for tok in it {
                    let first = tok.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| malformed(f, Some(line_no), None, format!("bad face vertex {tok:?}")))?;
                    let idx = if i > 0 { i - 1 } else { n_v + i };
                    if i == 0 || idx < 0 || idx >= n_v {
                        return Err(malformed(
                            f,
                            Some(line_no),
                            None,
                            format!("face vertex {i} is out of range ({n_v} vertices so far)"),
                        ));
                    }
                    poly.push(idx as u32);
                }
                if poly.len() < 3 {
                    return Err(malformed(f, Some(line_no), None, format!("face has {} vertices", poly.len())));
                }
                fan(&poly, &mut triangles);
            }
            _ => {}
        }
    }
    TriSurface::new(positions, triangles)
}

/// Write `s` as OBJ (`v` with `decimals` decimals, then `f`).
pub fn write_obj(s: &TriSurface, decimals: usize) -> String {
    use std::fmt::Write;
    let mut out = String::with_capacity(s.positions.len() * (decimals + 4) + s.triangles.len() * 20);
    let num = |out: &mut String, v: f64| {
        let t = format!("{v:.decimals$}");
        let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.') } else { &t };
        out.push_str(if t == "-0" { "0" } else { t });
    };
    for p in s.positions.chunks_exact(3) {
        out.push('v');
        for &c in p {
            out.push(' ');
            num(&mut out, c);
        }
        out.push('\n');
    }
    for t in &s.triangles {
        let _ = writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    out
}

// ---- PLY --------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn read(self, b: &[u8], le: bool) -> f64 {
        macro_rules! rd {
            ($t:ty, $n:expr) => {{
                let a: [u8; $n] = b[..$n].try_into().unwrap_or([0; $n]);
                (if le { <$t>::from_le_bytes(a) } else { <$t>::from_be_bytes(a) }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => rd!(i16, 2),
            Scalar::U16 => rd!(u16, 2),
            Scalar::I32 => rd!(i32, 4),
            Scalar::U32 => rd!(u32, 4),
            Scalar::F32 => rd!(f32, 4),
            Scalar::F64 => rd!(f64, 8),
        }
    }
}

#[derive(Clone, Debug)]
struct Property {
    name: String,
    /// `Some(count type)` for a list.
    list: Option<Scalar>,
    ty: Scalar,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

/// Most items of one PLY element (guards the allocation against a bogus header).
const MAX_PLY_ITEMS: usize = 50_000_000;

/// Stanford PLY, `ascii`, `binary_little_endian` or `binary_big_endian` 1.0: the `vertex`
/// element's `x`, `y`, `z` (any numeric type) and the `face` element's `vertex_indices`
/// (or `vertex_index`) list, fan-triangulated; other elements and properties are read
/// past. Errors: `MalformedSurface` with the line (header, ASCII body) or byte offset
/// (binary body), `UnsupportedSurface`, `EmptySurface`.
pub fn parse_ply(bytes: &[u8]) -> Result<TriSurface, MorphError> {
    let f = SurfaceFormat::Ply;
    // Header: lines up to "end_header".
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut format: Option<&str> = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut ended = false;
    while pos < bytes.len() {
        let end = bytes[pos..].iter().position(|&c| c == b'\n').map(|i| pos + i).unwrap_or(bytes.len());
        let line = std::str::from_utf8(&bytes[pos..end])
            .map_err(|e| {
                let bad = pos + e.valid_up_to();
                malformed(f, Some(line_no + 1), Some(bad), format!("the header is not UTF-8 text (at byte {bad})"))
            })?
            .trim_end_matches('\r');
        pos = (end + 1).min(bytes.len());
        line_no += 1;
        let toks: Vec<&str> = line.split_whitespace().collect();
        if line_no == 1 {
            if toks != ["ply"] {
                return Err(malformed(f, Some(1), None, "the file does not start with \"ply\""));
            }
            continue;
        }
        let bad = |m: String| malformed(f, Some(line_no), None, m);
        match toks.first().copied() {
            Some("format") => {
                format = Some(match toks.get(1).copied() {
                    Some("ascii") => "ascii",
                    Some("binary_little_endian") => "le",
                    Some("binary_big_endian") => "be",
                    other => return Err(bad(format!("unknown format {other:?}"))),
                });
            }
            Some("element") => {
                let (Some(name), Some(count)) = (toks.get(1), toks.get(2).and_then(|c| c.parse::<u64>().ok())) else {
                    return Err(bad("element needs a name and a whole-number count".into()));
                };
                if count > MAX_PLY_ITEMS as u64 {
                    return Err(MorphError::TooLarge(format!(
                        "PLY element {name} (line {line_no}) has {count} items, the limit is {MAX_PLY_ITEMS}"
                    )));
                }
                elements.push(Element { name: name.to_string(), count: count as usize, props: Vec::new() });
            }
            Some("property") => {
                let el = elements.last_mut().ok_or_else(|| bad("property before any element".into()))?;
                let prop = if toks.get(1) == Some(&"list") {
                    let (Some(c), Some(t), Some(n)) = (
                        toks.get(2).and_then(|s| Scalar::parse(s)),
                        toks.get(3).and_then(|s| Scalar::parse(s)),
                        toks.get(4),
                    ) else {
                        return Err(bad(format!("bad list property {line:?}")));
                    };
                    Property { name: n.to_string(), list: Some(c), ty: t }
                } else {
                    let (Some(t), Some(n)) = (toks.get(1).and_then(|s| Scalar::parse(s)), toks.get(2)) else {
                        return Err(bad(format!("bad property {line:?}")));
                    };
                    Property { name: n.to_string(), list: None, ty: t }
                };
                el.props.push(prop);
            }
            Some("end_header") => {
                ended = true;
                break;
            }
            Some("comment") | Some("obj_info") | None => {}
            Some(other) => return Err(bad(format!("unknown header keyword {other:?}"))),
        }
    }
    if !ended {
        return Err(malformed(f, Some(line_no), None, "no end_header"));
    }
    let format = format.ok_or_else(|| malformed(f, Some(line_no), None, "no format line"))?;
    let vi = elements.iter().position(|e| e.name == "vertex");
    let fi = elements.iter().position(|e| e.name == "face");
    let Some(vi) = vi else { return Err(MorphError::EmptySurface { key: None }) };
    let coord = |n: &str| elements[vi].props.iter().position(|p| p.name == n && p.list.is_none());
    let (Some(px), Some(py), Some(pz)) = (coord("x"), coord("y"), coord("z")) else {
        return Err(unsupported(f, "the vertex element has no scalar x, y, z properties"));
    };
    let fprop = match fi {
        Some(fi) => Some(
            elements[fi]
                .props
                .iter()
                .position(|p| (p.name == "vertex_indices" || p.name == "vertex_index") && p.list.is_some())
                .ok_or_else(|| unsupported(f, "the face element has no vertex_indices list"))?,
        ),
        None => None,
    };
    let n_vertices = elements[vi].count;
    let mut positions = Vec::with_capacity(3 * n_vertices.min(1 << 20));
    let mut triangles = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    let mut values: Vec<f64> = Vec::new();

    // One reader for both bodies: next scalar of type `ty`.
    // The ASCII body is tokenised lazily, line by line: no token list as large as the file.
    enum Body<'a> {
        Ascii { lines: std::str::Lines<'a>, toks: std::str::SplitWhitespace<'a>, line: usize },
        Binary { bytes: &'a [u8], at: usize, le: bool },
    }
    impl Body<'_> {
        fn next(&mut self, ty: Scalar, f: SurfaceFormat) -> Result<f64, MorphError> {
            match self {
                Body::Ascii { lines, toks, line } => {
                    let tok = loop {
                        if let Some(t) = toks.next() {
                            break t;
                        }
                        match lines.next() {
                            Some(l) => {
                                *line += 1;
                                *toks = l.split_whitespace();
                            }
                            None => return Err(malformed(f, Some(*line), None, "unexpected end of data")),
                        }
                    };
                    let line = *line;
                    let v: f64 =
                        tok.parse().map_err(|_| malformed(f, Some(line), None, format!("bad number {tok:?}")))?;
                    if !v.is_finite() || (!matches!(ty, Scalar::F32 | Scalar::F64) && v.fract() != 0.0) {
                        return Err(malformed(f, Some(line), None, format!("bad value {tok:?}")));
                    }
                    Ok(v)
                }
                Body::Binary { bytes, at, le } => {
                    let n = ty.size();
                    if *at + n > bytes.len() {
                        return Err(malformed(f, None, Some(*at), "unexpected end of data"));
                    }
                    let v = ty.read(&bytes[*at..], *le);
                    *at += n;
                    Ok(v)
                }
            }
        }
        fn where_(&self) -> (Option<usize>, Option<usize>) {
            match self {
                Body::Ascii { line, .. } => (Some(*line), None),
                Body::Binary { at, .. } => (None, Some(*at)),
            }
        }
    }
    let mut body = if format == "ascii" {
        let text = std::str::from_utf8(&bytes[pos..]).map_err(|e| {
            let bad = pos + e.valid_up_to();
            let line = line_no + 1 + bytes[pos..bad].iter().filter(|&&c| c == b'\n').count();
            malformed(f, Some(line), Some(bad), format!("the ASCII body is not UTF-8 text (at byte {bad})"))
        })?;
        Body::Ascii { lines: text.lines(), toks: "".split_whitespace(), line: line_no }
    } else {
        Body::Binary { bytes, at: pos, le: format == "le" }
    };
    for (ei, el) in elements.iter().enumerate() {
        if el.props.is_empty() {
            // No properties: its items hold no data (and must not cost a loop).
            continue;
        }
        for _ in 0..el.count {
            for (pi, p) in el.props.iter().enumerate() {
                match p.list {
                    None => {
                        let v = body.next(p.ty, f)?;
                        if ei == vi && (pi == px || pi == py || pi == pz) {
                            values.push(v);
                        }
                    }
                    Some(ct) => {
                        let n = body.next(ct, f)?;
                        if !(0.0..=1e6).contains(&n) {
                            let (l, b) = body.where_();
                            return Err(malformed(f, l, b, format!("bad list length {n}")));
                        }
                        let take = Some(ei) == fi && Some(pi) == fprop;
                        poly.clear();
                        for _ in 0..n as usize {
                            let v = body.next(p.ty, f)?;
                            if take {
                                if !(v >= 0.0 && v < n_vertices as f64 && v.fract() == 0.0) {
                                    let (l, b) = body.where_();
                                    return Err(malformed(
                                        f,
                                        l,
                                        b,
                                        format!("face vertex {v} is out of range ({n_vertices} vertices)"),
                                    ));
                                }
                                poly.push(v as u32);
                            }
                        }
                        if take {
                            if poly.len() < 3 {
                                let (l, b) = body.where_();
                                return Err(malformed(f, l, b, format!("face has {} vertices", poly.len())));
                            }
                            fan(&poly, &mut triangles);
                        }
                    }
                }
            }
            if ei == vi {
                // values holds x, y, z in property order; reorder to x, y, z.
                let mut order = [(px, 0usize), (py, 1), (pz, 2)];
                order.sort();
                let mut c = [0.0; 3];
                for (slot, &(_, k)) in order.iter().enumerate() {
                    c[k] = values[slot];
                }
                if c.iter().any(|v| !v.is_finite()) {
                    let (l, b) = body.where_();
                    return Err(malformed(f, l, b, "non-finite vertex coordinate"));
                }
                positions.extend_from_slice(&c);
                values.clear();
            }
        }
    }
    TriSurface::new(positions, triangles)
}

// ---- glTF 2.0 ---------------------------------------------------------------------------

/// Binary glTF: the 12-byte header, a JSON chunk and an optional BIN chunk; then as
/// [`parse_gltf`], with buffer 0 (without a `uri`) the BIN chunk.
pub fn parse_glb(bytes: &[u8]) -> Result<TriSurface, MorphError> {
    let f = SurfaceFormat::Glb;
    let u32_at = |at: usize| -> Result<u32, MorphError> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| malformed(f, None, Some(at), "unexpected end of file"))
    };
    if bytes.get(0..4) != Some(b"glTF") {
        return Err(malformed(f, None, Some(0), "no glTF magic"));
    }
    let version = u32_at(4)?;
    if version != 2 {
        return Err(unsupported(f, format!("glTF version {version} (only 2 is supported)")));
    }
    let total = (u32_at(8)? as usize).min(bytes.len());
    let mut at = 12;
    let mut json: Option<&[u8]> = None;
    let mut bin: Option<&[u8]> = None;
    while at + 8 <= total {
        let len = u32_at(at)? as usize;
        let ty = u32_at(at + 4)?;
        let data =
            bytes.get(at + 8..at + 8 + len).ok_or_else(|| malformed(f, None, Some(at), "chunk runs past the end"))?;
        match ty {
            0x4E4F_534A if json.is_none() => json = Some(data),
            0x004E_4942 if bin.is_none() => bin = Some(data),
            _ => {}
        }
        at += 8 + len.div_ceil(4) * 4;
    }
    let json = json.ok_or_else(|| malformed(f, None, Some(12), "no JSON chunk"))?;
    gltf_from_json(json, bin, f)
}

/// glTF 2.0 JSON. Reads every primitive of the first mesh: `POSITION` (float VEC3) and
/// `indices` (unsigned byte/short/int; sequential without), mode 4 (triangles, the
/// default). Buffers must be embedded base64 `data:` URIs (or the GLB BIN chunk). Node
/// transforms are not applied: the mesh is read in its own coordinates. Sparse
/// accessors, other primitive modes, quantised positions and required extensions (Draco,
/// meshopt) are `UnsupportedSurface`; bad JSON, references or ranges `MalformedSurface`.
pub fn parse_gltf(bytes: &[u8]) -> Result<TriSurface, MorphError> {
    gltf_from_json(bytes, None, SurfaceFormat::Gltf)
}

fn gltf_from_json(json: &[u8], bin: Option<&[u8]>, f: SurfaceFormat) -> Result<TriSurface, MorphError> {
    let doc: Value = serde_json::from_slice(json).map_err(|e| malformed(f, Some(e.line()), None, e.to_string()))?;
    let bad = |m: String| malformed(f, None, None, m);
    if let Some(req) = doc.get("extensionsRequired").and_then(Value::as_array) {
        if let Some(e) = req.first() {
            return Err(unsupported(f, format!("required extension {e}")));
        }
    }
    let arr = |v: &Value, k: &str| v.get(k).and_then(Value::as_array).cloned().unwrap_or_default();
    let buffers_json = arr(&doc, "buffers");
    let mut buffers: Vec<Vec<u8>> = Vec::with_capacity(buffers_json.len());
    for (i, b) in buffers_json.iter().enumerate() {
        match b.get("uri").and_then(Value::as_str) {
            None => match (i, bin) {
                (0, Some(bin)) => buffers.push(bin.to_vec()),
                _ => return Err(bad(format!("buffer {i} has no uri and there is no BIN chunk"))),
            },
            Some(uri) if uri.starts_with("data:") => {
                let comma = uri.find(',').ok_or_else(|| bad(format!("buffer {i}: bad data URI")))?;
                if !uri[..comma].ends_with(";base64") {
                    return Err(unsupported(f, format!("buffer {i}: data URI without base64")));
                }
                buffers.push(base64(&uri[comma + 1..]).ok_or_else(|| bad(format!("buffer {i}: bad base64 data")))?);
            }
            Some(uri) => {
                return Err(unsupported(f, format!("buffer {i} refers to the external file {uri:?}; embed it")));
            }
        }
    }
    let views = arr(&doc, "bufferViews");
    let accessors = arr(&doc, "accessors");
    let meshes = arr(&doc, "meshes");
    let mesh = meshes.first().ok_or(MorphError::EmptySurface { key: None })?;
    // Saturating: a value beyond usize (wasm32) fails the range checks, it does not wrap.
    let uint = |v: &Value, k: &str| v.get(k).and_then(Value::as_u64).map(|x| usize::try_from(x).unwrap_or(usize::MAX));
    // Vertices and triangles read so far, over all primitives (bounded before allocating).
    let total = std::cell::Cell::new((0u64, 0u64));

    // Accessor `a` as a list of rows of `comps` values.
    let read = |a: usize, want: &str| -> Result<(Vec<f64>, usize), MorphError> {
        let acc = accessors.get(a).ok_or_else(|| bad(format!("accessor {a} does not exist")))?;
        if acc.get("sparse").is_some() {
            return Err(unsupported(f, format!("accessor {a} is sparse")));
        }
        let ty = acc.get("type").and_then(Value::as_str).unwrap_or("");
        if ty != want {
            return Err(bad(format!("accessor {a} has type {ty:?}, expected {want}")));
        }
        let comps = if want == "VEC3" { 3 } else { 1 };
        let count =
            acc.get("count").and_then(Value::as_u64).ok_or_else(|| bad(format!("accessor {a} has no count")))?;
        let (nv, nt) = total.get();
        let (sum, what) = match want {
            "VEC3" => (nv + count, "vertices"),
            _ => (nt + count / 3, "triangles"),
        };
        if sum > super::MAX_SURFACE_SIZE as u64 {
            return Err(MorphError::TooLarge(format!(
                "glTF accessor {a} has {count} elements: {sum} {what} in all, the limit is {}",
                super::MAX_SURFACE_SIZE
            )));
        }
        total.set(if want == "VEC3" { (sum, nt) } else { (nv, sum) });
        let count = count as usize;
        let ct = uint(acc, "componentType").unwrap_or(0);
        let (scalar, size) = match ct {
            5121 => (Scalar::U8, 1),
            5123 => (Scalar::U16, 2),
            5125 => (Scalar::U32, 4),
            5126 => (Scalar::F32, 4),
            5120 | 5122 => return Err(unsupported(f, format!("accessor {a}: signed integer components"))),
            _ => return Err(bad(format!("accessor {a}: bad componentType {ct}"))),
        };
        if want == "VEC3" && scalar != Scalar::F32 {
            return Err(unsupported(f, format!("accessor {a}: quantised positions (componentType {ct})")));
        }
        if want == "SCALAR" && scalar == Scalar::F32 {
            return Err(bad(format!("accessor {a}: float indices")));
        }
        let Some(vi) = uint(acc, "bufferView") else {
            // glTF allows it (all zeros), but zero data is no surface, and reading it would
            // cost memory the file does not pay for.
            return Err(unsupported(f, format!("accessor {a} has no bufferView (all its values would be 0)")));
        };
        let view = views.get(vi).ok_or_else(|| bad(format!("bufferView {vi} does not exist")))?;
        let bi = uint(view, "buffer").ok_or_else(|| bad(format!("bufferView {vi} has no buffer")))?;
        let buf = buffers.get(bi).ok_or_else(|| bad(format!("buffer {bi} does not exist")))?;
        let v_off = uint(view, "byteOffset").unwrap_or(0);
        let v_len = uint(view, "byteLength").unwrap_or(0);
        if v_off.checked_add(v_len).is_none_or(|e| e > buf.len()) {
            return Err(bad(format!("bufferView {vi} runs past its buffer")));
        }
        let view_bytes = &buf[v_off..v_off + v_len];
        let stride = uint(view, "byteStride").unwrap_or(comps * size).max(comps * size);
        let a_off = uint(acc, "byteOffset").unwrap_or(0);
        let end = (count.max(1) - 1)
            .checked_mul(stride)
            .and_then(|e| e.checked_add(a_off))
            .and_then(|e| e.checked_add(comps * size));
        if count > 0 && end.is_none_or(|e| e > view_bytes.len()) {
            return Err(bad(format!("accessor {a} runs past its bufferView")));
        }
        let mut out = Vec::with_capacity(count * comps);
        for i in 0..count {
            for c in 0..comps {
                out.push(scalar.read(&view_bytes[a_off + i * stride + c * size..], true));
            }
        }
        Ok((out, comps))
    };

    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for (pi, prim) in arr(mesh, "primitives").iter().enumerate() {
        let mode = uint(prim, "mode").unwrap_or(4);
        if mode != 4 {
            return Err(unsupported(f, format!("primitive {pi} has mode {mode} (only 4, triangles)")));
        }
        let pa = prim
            .get("attributes")
            .and_then(|a| uint(a, "POSITION"))
            .ok_or_else(|| bad(format!("primitive {pi} has no POSITION")))?;
        let (pos, _) = read(pa, "VEC3")?;
        let base = positions.len() / 3;
        let n = pos.len() / 3;
        if pos.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!("primitive {pi}: non-finite position")));
        }
        positions.extend_from_slice(&pos);
        let idx: Vec<usize> = match uint(prim, "indices") {
            Some(ia) => read(ia, "SCALAR")?.0.into_iter().map(|v| v as usize).collect(),
            None => (0..n).collect(),
        };
        if !idx.len().is_multiple_of(3) {
            return Err(bad(format!("primitive {pi}: {} indices, not a multiple of 3", idx.len())));
        }
        if let Some(&i) = idx.iter().find(|&&i| i >= n) {
            return Err(bad(format!("primitive {pi}: index {i} is out of range ({n} vertices)")));
        }
        triangles
            .extend(idx.chunks_exact(3).map(|t| [(base + t[0]) as u32, (base + t[1]) as u32, (base + t[2]) as u32]));
    }
    TriSurface::new(positions, triangles)
}

/// Standard base64 (padding optional, whitespace ignored).
fn base64(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' | b' ' | b'\n' | b'\r' | b'\t' => continue,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// Standard base64 with padding (for writing test and demo glTF files).
pub fn base64_encode(data: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
