//! The wasm-bindgen boundary, the only module that knows JavaScript. Bulk data crosses as
//! one typed array per buffer: quads as a `Uint32Array` (4 per quad), keys as one
//! `Float64Array` (key-major, then node, then x/y); results come back the same way.
//! Errors are thrown as JS `Error`s carrying `code` (see [`MorphError::code`]) and, where
//! known, `quad`, `node` and `key`.
//!
//! Every argument is checked here before it is copied or used (the private `args` module): JS types
//! (a typed array of the right kind, a string, a function, an integral number), lengths
//! against the problem limits before the copy into wasm memory, sums of counts without
//! overflow, indices ≥ 0 and in range. A bad argument throws `bad-argument` (with the
//! parameter's name), `too-large` or `length-mismatch`; nothing traps, so the instance
//! keeps working after any error.

use crate::element::ElementKind;
use crate::energy::StepEnergy;
use crate::error::MorphError;
use crate::metrics::{self, Metrics};
use crate::output::path_json;
use crate::path::Path;
use crate::problem::Problem;
use crate::solve::{baseline as baseline_path, solve as solve_path, Progress, Solution, SolveOptions};
use crate::solve::{Init, Method};
use crate::Material;
use js_sys::{Float64Array, Function, Uint32Array, Uint8Array};
use serde::Deserialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// The crate version, to check the module loaded.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Options as JSON: `{"young", "poisson", "steps", "method", "init", "pins", "dim",
/// "energy"}`, all optional (`energy`: `"paper"` or `"symmetric"`, overriding a file's).
/// With `"dim": 3` the keys are shells: six values per node (x, y, z, dx, dy, dz).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Options {
    dim: Option<u8>,
    young: Option<f64>,
    poisson: Option<f64>,
    steps: Option<usize>,
    method: Option<String>,
    init: Option<String>,
    pins: Option<Vec<usize>>,
    energy: Option<StepEnergy>,
}

pub(crate) fn js_error(e: &MorphError) -> JsValue {
    let err = js_sys::Error::new(&e.to_string());
    let set = |k: &str, v: JsValue| {
        let _ = js_sys::Reflect::set(&err, &JsValue::from_str(k), &v);
    };
    set("code", JsValue::from_str(e.code()));
    if let Some(q) = e.quad() {
        set("quad", JsValue::from(q as u32));
    }
    if let Some(n) = e.node() {
        set("node", JsValue::from(n as u32));
    }
    if let Some(k) = e.key() {
        set("key", JsValue::from(k as u32));
    }
    err.into()
}

/// Argument checks at the boundary: each takes the raw JS value and its parameter name.
pub(crate) mod args {
    use crate::error::MorphError;
    use js_sys::{Float64Array, Function, JsString, Uint32Array};
    use wasm_bindgen::{JsCast, JsValue};

    pub(crate) fn bad(name: &str, message: impl Into<String>) -> MorphError {
        MorphError::BadArgument { name: name.into(), message: message.into() }
    }

    /// `typeof v`, or the constructor's name for typed arrays and arrays.
    fn kind(v: &JsValue) -> String {
        if v.is_null() {
            return "null".into();
        }
        if js_sys::Array::is_array(v) {
            return "an Array".into();
        }
        v.js_typeof().as_string().unwrap_or_default()
    }

    fn check_len(name: &str, len: usize, max: usize) -> Result<(), MorphError> {
        if len > max {
            return Err(MorphError::TooLarge(format!("`{name}` has {len} values, the limit is {max}")));
        }
        Ok(())
    }

    /// A `Uint32Array` of at most `max` values, copied.
    pub(crate) fn u32s(v: &JsValue, name: &str, max: usize) -> Result<Vec<u32>, MorphError> {
        let a =
            v.dyn_ref::<Uint32Array>().ok_or_else(|| bad(name, format!("expected a Uint32Array, got {}", kind(v))))?;
        check_len(name, a.length() as usize, max)?;
        Ok(a.to_vec())
    }

    /// A `Float64Array` of at most `max` values, copied.
    pub(crate) fn f64s(v: &JsValue, name: &str, max: usize) -> Result<Vec<f64>, MorphError> {
        let a = v
            .dyn_ref::<Float64Array>()
            .ok_or_else(|| bad(name, format!("expected a Float64Array, got {}", kind(v))))?;
        check_len(name, a.length() as usize, max)?;
        Ok(a.to_vec())
    }

    /// A `Uint8Array` of at most `max` bytes, copied.
    pub(crate) fn bytes(v: &JsValue, name: &str, max: usize) -> Result<Vec<u8>, MorphError> {
        let a = v
            .dyn_ref::<js_sys::Uint8Array>()
            .ok_or_else(|| bad(name, format!("expected a Uint8Array, got {}", kind(v))))?;
        if a.length() as usize > max {
            return Err(MorphError::TooLarge(format!("`{name}` has {} bytes, the limit is {max}", a.length())));
        }
        Ok(a.to_vec())
    }

    /// A string of at most `max` bytes (UTF-8); `undefined`/`null` is `""` when `optional`.
    pub(crate) fn text(v: &JsValue, name: &str, max: usize, optional: bool) -> Result<String, MorphError> {
        if optional && (v.is_undefined() || v.is_null()) {
            return Ok(String::new());
        }
        let s = v.dyn_ref::<JsString>().ok_or_else(|| bad(name, format!("expected a string, got {}", kind(v))))?;
        // UTF-16 units: a UTF-8 byte count is at least this.
        if s.length() as usize > max {
            return Err(MorphError::TooLarge(format!("`{name}` has {} characters, the limit is {max}", s.length())));
        }
        let s = v.as_string().unwrap_or_default();
        if s.len() > max {
            return Err(MorphError::TooLarge(format!("`{name}` has {} bytes, the limit is {max}", s.len())));
        }
        Ok(s)
    }

    /// An optional callback: `undefined`/`null` or a function.
    pub(crate) fn callback(v: Option<&JsValue>, name: &str) -> Result<Option<Function>, MorphError> {
        match v {
            None => Ok(None),
            Some(v) if v.is_undefined() || v.is_null() => Ok(None),
            Some(v) => match v.dyn_ref::<Function>() {
                Some(f) => Ok(Some(f.clone())),
                None => Err(bad(name, format!("expected a function, got {}", kind(v)))),
            },
        }
    }

    /// A whole number in `min..=max` (a JS number: NaN, ±∞, fractions and negatives are
    /// refused, not wrapped as `>>> 0` would).
    pub(crate) fn whole(v: f64, name: &str, min: usize, max: usize) -> Result<usize, MorphError> {
        if !(v.is_finite() && v.fract() == 0.0 && v >= min as f64 && v <= max as f64) {
            return Err(bad(name, format!("expected a whole number in {min}..={max}, got {v}")));
        }
        Ok(v as usize)
    }

    /// A 0-based index below `n` (`what` names the items for the message).
    pub(crate) fn index(v: f64, name: &str, n: usize, what: &str) -> Result<usize, MorphError> {
        if !(v.is_finite() && v.fract() == 0.0 && v >= 0.0 && v < n as f64) {
            return Err(bad(name, format!("{what} {v} is out of range (0-based; there are {n})")));
        }
        Ok(v as usize)
    }

    /// Quads as four node indices each (a multiple of 4 values).
    pub(crate) fn quads(q: &[u32], name: &str) -> Result<Vec<[usize; 4]>, MorphError> {
        if !q.len().is_multiple_of(4) {
            return Err(MorphError::LengthMismatch { what: name.into(), expected: q.len() / 4 * 4, found: q.len() });
        }
        Ok(q.chunks_exact(4).map(|c| [c[0] as usize, c[1] as usize, c[2] as usize, c[3] as usize]).collect())
    }

    /// The sum of `counts` as u64 (no wrap on wasm32), then as usize if at most `max`.
    pub(crate) fn sum(counts: &[u32], name: &str, max: usize) -> Result<usize, MorphError> {
        let s: u64 = counts.iter().map(|&c| c as u64).sum();
        if s > max as u64 {
            return Err(MorphError::TooLarge(format!("the entries of `{name}` add up to {s}, the limit is {max}")));
        }
        Ok(s as usize)
    }
}

/// Most values of a `quads` argument.
const MAX_QUAD_VALUES: usize = 4 * crate::problem::MAX_QUADS;
/// Most values of a `keys` argument (six per shell node).
const MAX_KEY_VALUES: usize = 6 * crate::problem::MAX_NODES * crate::problem::MAX_KEYS;
/// Most values of a warm start (six per shell node and frame).
const MAX_START_VALUES: usize = 6 * crate::problem::MAX_FRAMES_TIMES_NODES;
/// Most bytes of an options string.
const MAX_OPTIONS_BYTES: usize = 1 << 20;

fn options(options: &JsValue) -> Result<Options, MorphError> {
    let text = args::text(options, "options", MAX_OPTIONS_BYTES, true)?;
    if text.trim().is_empty() {
        return Ok(Options::default());
    }
    serde_json::from_str(&text).map_err(|e| MorphError::BadOption(e.to_string()))
}

fn parse(quads: &JsValue, keys: &JsValue, n_keys: f64, options: &JsValue) -> Result<(Problem, Options), MorphError> {
    let opts = self::options(options)?;
    let quads = args::quads(&args::u32s(quads, "quads", MAX_QUAD_VALUES)?, "quads")?;
    let flat = args::f64s(keys, "keys", MAX_KEY_VALUES)?;
    let n_keys = args::whole(n_keys, "nKeys", 0, crate::problem::MAX_KEYS)?;
    if n_keys < 2 {
        return Err(MorphError::TooFewKeys(n_keys));
    }
    if !flat.len().is_multiple_of(n_keys) {
        return Err(MorphError::LengthMismatch {
            what: format!("keys ({n_keys} key shapes of equal length)"),
            expected: flat.len() / n_keys * n_keys,
            found: flat.len(),
        });
    }
    let per = flat.len() / n_keys;
    let keys: Vec<Vec<f64>> = flat.chunks(per.max(1)).map(|c| c.to_vec()).collect();
    let d = Material::default();
    let material = Material { young: opts.young.unwrap_or(d.young), poisson: opts.poisson.unwrap_or(d.poisson) };
    let kind = match opts.dim.unwrap_or(2) {
        2 => ElementKind::Plane,
        3 => ElementKind::Shell,
        d => return Err(MorphError::BadOption(format!("dim must be 2 or 3, got {d}"))),
    };
    let steps = opts.steps.unwrap_or(64);
    let mut problem = Problem::with_kind(kind, quads, keys, material, steps, opts.pins.clone().unwrap_or_default())?;
    problem.energy = opts.energy.unwrap_or_default();
    Ok((problem, opts))
}

/// Check a problem without solving (throws the named error).
#[wasm_bindgen]
pub fn validate(
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] quads: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] keys: &JsValue,
    n_keys: f64,
    #[wasm_bindgen(unchecked_param_type = "string")] options: &JsValue,
) -> Result<(), JsValue> {
    parse(quads, keys, n_keys, options).map(|_| ()).map_err(|e| js_error(&e))
}

/// Minimise the path energy. `progress(level, nLevels, steps, frames, iteration, energy)`
/// is called every iteration; returning `false` cancels (the call then throws with code
/// `cancelled`).
#[wasm_bindgen]
pub fn solve(
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] quads: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] keys: &JsValue,
    n_keys: f64,
    #[wasm_bindgen(unchecked_param_type = "string")] options: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Function | null")] progress: Option<JsValue>,
) -> Result<MorphResult, JsValue> {
    run_solve(quads, keys, n_keys, options, None, progress.as_ref()).map_err(|e| js_error(&e))
}

/// [`solve`] from a given start path (a warm start, e.g. the last solve while dragging a
/// node): `start` holds all frames at the final step count, frame-major like
/// `MorphResult.frames()` (for shells six values per node: position, director); one
/// Newton level instead of the ladder.
#[wasm_bindgen(js_name = solveFrom)]
pub fn solve_from(
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] quads: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] keys: &JsValue,
    n_keys: f64,
    #[wasm_bindgen(unchecked_param_type = "string")] options: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] start: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Function | null")] progress: Option<JsValue>,
) -> Result<MorphResult, JsValue> {
    run_solve(quads, keys, n_keys, options, Some(start), progress.as_ref()).map_err(|e| js_error(&e))
}

fn run_solve(
    quads: &JsValue,
    keys: &JsValue,
    n_keys: f64,
    options: &JsValue,
    start: Option<&JsValue>,
    progress: Option<&JsValue>,
) -> Result<MorphResult, MorphError> {
    let (problem, opts) = parse(quads, keys, n_keys, options)?;
    let start = start.map(|s| args::f64s(s, "start", MAX_START_VALUES)).transpose()?;
    let progress = args::callback(progress, "progress")?;
    solve_problem(&problem, &opts, start, progress, None)
}

/// Solve a problem file's text (`actual-morph/problem`, 2D or 3D; see
/// [`crate::problem`]) with options as in [`solve`] (`steps`, `method`, `init` override
/// the file's; material and pins come from the file). `levelDone(steps, nFrames, frames,
/// directors, energy)`, if given, receives each ladder level's optimum as it is found
/// (positions as in `MorphResult.frames()`, directors empty in 2D), so a page can show
/// the coarse path while the finer levels run; returning `false` cancels.
#[wasm_bindgen(js_name = solveProblem)]
pub fn solve_problem_text(
    #[wasm_bindgen(unchecked_param_type = "string")] text: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] options: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Function | null")] progress: Option<JsValue>,
    #[wasm_bindgen(unchecked_param_type = "Function | null")] level_done: Option<JsValue>,
) -> Result<MorphResult, JsValue> {
    let run = || -> Result<MorphResult, MorphError> {
        let (mut problem, opts) = parse_text(text, options)?;
        let progress = args::callback(progress.as_ref(), "progress")?;
        let level_done = args::callback(level_done.as_ref(), "levelDone")?;
        if let Some(s) = opts.steps {
            problem.steps = s;
        }
        solve_problem(&problem, &opts, None, progress, level_done)
    };
    run().map_err(|e| js_error(&e))
}

/// A baseline (`which` = `"linear"`, or `"arap"` in 2D) of a problem file's text.
#[wasm_bindgen(js_name = baselineProblem)]
pub fn baseline_problem_text(
    #[wasm_bindgen(unchecked_param_type = "string")] text: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] options: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] which: &JsValue,
) -> Result<MorphResult, JsValue> {
    let run = || -> Result<MorphResult, MorphError> {
        let (problem, opts) = parse_text(text, options)?;
        let which = args::text(which, "which", 64, false)?;
        let sol = baseline_path(&problem, which.parse::<Init>()?, opts.steps)?;
        Ok(MorphResult::new(&problem, sol))
    };
    run().map_err(|e| js_error(&e))
}

/// Default shell directors: unit nodal normals × `half_thickness` (x, y, z per node in
/// and out; see [`crate::shell::default_directors`]).
/// Throws `bad-argument` for a half thickness that is not finite and > 0, `length-mismatch`
/// for positions not a multiple of 3, and `index-out-of-range` for a quad corner (0-based)
/// beyond the nodes.
#[wasm_bindgen(js_name = defaultDirectors)]
pub fn default_directors(
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] quads: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] positions: &JsValue,
    half_thickness: f64,
) -> Result<Float64Array, JsValue> {
    let run = || -> Result<Float64Array, MorphError> {
        let quads = args::quads(&args::u32s(quads, "quads", MAX_QUAD_VALUES)?, "quads")?;
        let p = args::f64s(positions, "positions", 3 * crate::problem::MAX_NODES)?;
        if !(half_thickness.is_finite() && half_thickness > 0.0) {
            return Err(args::bad("halfThickness", format!("must be finite and > 0, got {half_thickness}")));
        }
        if !p.len().is_multiple_of(3) {
            return Err(MorphError::LengthMismatch {
                what: "positions".into(),
                expected: p.len() / 3 * 3,
                found: p.len(),
            });
        }
        check_corners(&quads, p.len() / 3)?;
        Ok(Float64Array::from(&crate::shell::default_directors(&quads, &p, half_thickness)[..]))
    };
    run().map_err(|e| js_error(&e))
}

/// `IndexOutOfRange` for the first quad corner (0-based) that is not below `n_nodes`.
pub(crate) fn check_corners(quads: &[[usize; 4]], n_nodes: usize) -> Result<(), MorphError> {
    for (q, quad) in quads.iter().enumerate() {
        if let Some(&node) = quad.iter().find(|&&a| a >= n_nodes) {
            return Err(MorphError::IndexOutOfRange { quad: q, node, n_nodes });
        }
    }
    Ok(())
}

/// Three of every six shell coordinates from `off` (0 positions, 3 directors).
fn shell_part(coords: &[f64], off: usize) -> Vec<f64> {
    coords.chunks_exact(6).flat_map(|c| [c[off], c[off + 1], c[off + 2]]).collect()
}

fn parse_text(text: &JsValue, options: &JsValue) -> Result<(Problem, Options), MorphError> {
    let opts = self::options(options)?;
    let text = args::text(text, "text", crate::problem::MAX_TEXT_BYTES, false)?;
    let mut problem = Problem::from_json(&text)?;
    problem.energy = opts.energy.unwrap_or(problem.energy);
    Ok((problem, opts))
}

fn solve_problem(
    problem: &Problem,
    opts: &Options,
    start: Option<Vec<f64>>,
    progress: Option<Function>,
    level_done: Option<Function>,
) -> Result<MorphResult, MorphError> {
    let mut so = SolveOptions::default();
    if let Some(m) = &opts.method {
        so.method = m.parse::<Method>()?;
    }
    if let Some(i) = &opts.init {
        so.init = i.parse::<Init>()?;
    }
    if let Some(coords) = start {
        let m = problem.mesh.node_dofs() * problem.mesh.n_nodes;
        if coords.is_empty() || coords.len() % m != 0 {
            return Err(MorphError::BadOption(format!("start has {} values, not a multiple of {m}", coords.len())));
        }
        so.start = Some(Path { n_nodes: problem.mesh.n_nodes, n_frames: coords.len() / m, coords });
    }
    // A callback that throws is reported as such (not as a cancel): its message is kept.
    let mut thrown: Option<(&str, String)> = None;
    let mut call = |f: &Function, args: &js_sys::Array, name: &'static str| match f.apply(&JsValue::NULL, args) {
        Ok(v) => v.as_bool() != Some(false),
        Err(e) => {
            let msg = e.dyn_ref::<js_sys::Error>().map(|e| String::from(e.message())).or_else(|| e.as_string());
            thrown = Some((name, msg.unwrap_or_else(|| "a non-Error value".into())));
            false
        }
    };
    let mut cb = |p: &Progress| match (&progress, p.level_path) {
        (_, Some(path)) => match &level_done {
            None => true,
            Some(f) => {
                let (frames, directors) = match path.node_dofs() {
                    6 => (shell_part(&path.coords, 0), shell_part(&path.coords, 3)),
                    _ => (path.coords.clone(), Vec::new()),
                };
                let args = js_sys::Array::of4(
                    &JsValue::from(p.steps as u32),
                    &JsValue::from(path.n_frames as u32),
                    &Float64Array::from(&frames[..]),
                    &Float64Array::from(&directors[..]),
                );
                args.push(&JsValue::from_f64(p.energy));
                call(f, &args, "levelDone")
            }
        },
        (None, None) => true,
        (Some(f), None) => {
            let args = js_sys::Array::of5(
                &JsValue::from(p.level as u32),
                &JsValue::from(p.n_levels as u32),
                &JsValue::from(p.steps as u32),
                &JsValue::from(p.frames as u32),
                &JsValue::from(p.iteration as u32),
            );
            args.push(&JsValue::from_f64(p.energy));
            call(f, &args, "progress")
        }
    };
    let sol = solve_path(problem, &so, &mut cb);
    match (sol, thrown) {
        (Err(MorphError::Cancelled), Some((name, msg))) => Err(args::bad(name, format!("the callback threw: {msg}"))),
        (sol, _) => Ok(MorphResult::new(problem, sol?)),
    }
}

/// A baseline path, `which` = `"linear"` or `"arap"`, with the same outputs as [`solve`].
#[wasm_bindgen]
pub fn baseline(
    #[wasm_bindgen(unchecked_param_type = "Uint32Array")] quads: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "Float64Array")] keys: &JsValue,
    n_keys: f64,
    #[wasm_bindgen(unchecked_param_type = "string")] options: &JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] which: &JsValue,
) -> Result<MorphResult, JsValue> {
    let run = || -> Result<MorphResult, MorphError> {
        let (problem, _) = parse(quads, keys, n_keys, options)?;
        let which = args::text(which, "which", 64, false)?;
        let sol = baseline_path(&problem, which.parse::<Init>()?, None)?;
        Ok(MorphResult::new(&problem, sol))
    };
    run().map_err(|e| js_error(&e))
}

/// A solved or baseline path with its metrics; read it through typed-array getters.
#[wasm_bindgen]
pub struct MorphResult {
    solution: Solution,
    metrics: Metrics,
}

impl MorphResult {
    fn new(problem: &Problem, solution: Solution) -> Self {
        let metrics = metrics::compute(problem, solution.report.energy, &solution.path);
        MorphResult { solution, metrics }
    }

    fn shell_part(&self, off: usize) -> Vec<f64> {
        shell_part(&self.solution.path.coords, off)
    }
}

#[wasm_bindgen]
impl MorphResult {
    #[wasm_bindgen(getter, js_name = nNodes)]
    pub fn n_nodes(&self) -> u32 {
        self.solution.path.n_nodes as u32
    }
    #[wasm_bindgen(getter, js_name = nFrames)]
    pub fn n_frames(&self) -> u32 {
        self.solution.path.n_frames as u32
    }
    #[wasm_bindgen(getter, js_name = nQuads)]
    pub fn n_quads(&self) -> u32 {
        self.metrics.n_quads as u32
    }
    /// U (Eq. 8, no ½).
    #[wasm_bindgen(getter)]
    pub fn energy(&self) -> f64 {
        self.solution.energy
    }
    /// 2 for a plane path, 3 for a shell path.
    #[wasm_bindgen(getter)]
    pub fn dim(&self) -> u32 {
        if self.solution.path.node_dofs() == 6 {
            3
        } else {
            2
        }
    }
    /// All frames' positions, frame-major: `nFrames × nNodes × dim`.
    pub fn frames(&self) -> Float64Array {
        let p = &self.solution.path;
        match self.dim() {
            3 => Float64Array::from(&self.shell_part(0)[..]),
            _ => Float64Array::from(&p.coords[..]),
        }
    }
    /// A shell path's directors, `nFrames × nNodes × 3` (empty in 2D).
    pub fn directors(&self) -> Float64Array {
        match self.dim() {
            3 => Float64Array::from(&self.shell_part(3)[..]),
            _ => Float64Array::new_with_length(0),
        }
    }
    /// Uⁱ per step (`nFrames − 1`).
    #[wasm_bindgen(js_name = stepEnergy)]
    pub fn step_energy(&self) -> Float64Array {
        Float64Array::from(&self.solution.step_energy[..])
    }
    /// Element area relative to key 0, minus 1 (`nFrames × nQuads`).
    #[wasm_bindgen(js_name = areaChange)]
    pub fn area_change(&self) -> Float64Array {
        Float64Array::from(&self.metrics.area_change[..])
    }
    /// 1 where an element is inverted or collapsed (`nFrames × nQuads`).
    pub fn inverted(&self) -> Uint8Array {
        Uint8Array::from(&self.metrics.inverted[..])
    }
    /// Strain-energy density per step and element (`(nFrames − 1) × nQuads`).
    #[wasm_bindgen(js_name = energyDensity)]
    pub fn energy_density(&self) -> Float64Array {
        Float64Array::from(&self.metrics.energy_density[..])
    }
    /// Largest |area change| over the path.
    #[wasm_bindgen(getter, js_name = worstAreaChange)]
    pub fn worst_area_change(&self) -> f64 {
        self.metrics.worst_area_change
    }
    /// Per frame, the smallest element area ÷ its key-0 area (near-collapse below 0.1).
    #[wasm_bindgen(js_name = minAreaRatio)]
    pub fn min_area_ratio(&self) -> Float64Array {
        Float64Array::from(&self.metrics.min_area_ratio[..])
    }
    /// Per key segment, the largest ÷ median step (1 = even; a snap above 3).
    pub fn smoothness(&self) -> Float64Array {
        Float64Array::from(&self.metrics.smoothness[..])
    }
    /// The solve report (levels, iterations, times, notes) as JSON.
    pub fn report(&self) -> String {
        serde_json::to_string(&self.solution.report).unwrap_or_default()
    }
    /// The whole path file (`actual-morph/path`) with metrics.
    #[wasm_bindgen(js_name = pathJson)]
    pub fn path_json(&self) -> String {
        path_json(&self.solution, Some(&self.metrics.to_json()))
    }
}

// ---- Detail: outlines, elevation maps, correspondence (crate::detail) ----------------

use crate::detail::{Anchor, DetailModel, DetailOptions, Flatten, Outline};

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
        let d = args::text(d, "d", crate::problem::MAX_TEXT_BYTES, false)?;
        let segments = args::whole(segments, "segments", 0, crate::detail::svg::MAX_SEGMENTS_PER_CURVE)?;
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

/// Build the elevation maps. `quads`, `keys`, `n_keys` as for [`solve`]; the outlines of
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
        let n_keys = args::whole(n_keys, "nKeys", 0, crate::problem::MAX_KEYS)?;
        if n_keys == 0 {
            return Err(MorphError::TooFewKeys(0));
        }
        if !flat.len().is_multiple_of(2 * n_keys) {
            let expected = flat.len() / (2 * n_keys) * 2 * n_keys;
            return Err(MorphError::LengthMismatch { what: "keys".into(), expected, found: flat.len() });
        }
        let n_nodes = flat.len() / (2 * n_keys);
        let keys: Vec<Vec<f64>> = flat.chunks(2 * n_nodes.max(1)).map(|c| c.to_vec()).collect();
        let per_key = args::u32s(rings_per_key, "ringsPerKey", crate::problem::MAX_KEYS)?;
        if per_key.len() != n_keys {
            return Err(MorphError::KeyCountMismatch {
                what: "outlines (rings_per_key entries)".into(),
                expected: n_keys,
                found: per_key.len(),
            });
        }
        let max_pts = crate::detail::MAX_OUTLINE_POINTS;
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
        let mesh = crate::Mesh::plane(quads, n_nodes);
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
            let points = args::f64s(points, "points", 2 * crate::detail::MAX_OUTLINE_POINTS)?;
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
        args::f64s(v, "coords", 2 * crate::problem::MAX_NODES)
    }

    /// An elevations argument, copied after the length check.
    fn values(&self, v: &JsValue) -> Result<Vec<f64>, MorphError> {
        let n = self.model.boundary().len() * (self.model.options().resolution + 1);
        args::f64s(v, "elevations", n)
    }
}
