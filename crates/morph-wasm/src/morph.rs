//! Morphs: check a problem, solve it (from the ladder, ARAP or a warm start) or build a
//! baseline, from typed arrays or a problem file's text; the result is read back through
//! [`MorphResult`]'s typed-array getters.

use crate::args::{self, check_corners, MAX_KEY_VALUES, MAX_OPTIONS_BYTES, MAX_QUAD_VALUES, MAX_START_VALUES};
use crate::clock;
use crate::error::js_error;
use js_sys::{Float64Array, Function, Uint8Array};
use morph_core::element::ElementKind;
use morph_core::energy::StepEnergy;
use morph_core::metrics::{self, Metrics};
use morph_core::output::path_json;
use morph_core::path::Path;
use morph_core::problem::Problem;
use morph_core::solve::{baseline as baseline_path, solve as solve_path, Progress, Solution, SolveOptions};
use morph_core::solve::{Init, Method};
use morph_core::{Material, MorphError};
use serde::Deserialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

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
    let n_keys = args::whole(n_keys, "nKeys", 0, morph_core::problem::MAX_KEYS)?;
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
/// [`morph_core::problem`]) with options as in [`solve`] (`steps`, `method`, `init` override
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
        clock::install();
        let sol = baseline_path(&problem, which.parse::<Init>()?, opts.steps)?;
        Ok(MorphResult::new(&problem, sol))
    };
    run().map_err(|e| js_error(&e))
}

/// Default shell directors: unit nodal normals × `half_thickness` (x, y, z per node in
/// and out; see [`morph_core::shell::default_directors`]).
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
        let p = args::f64s(positions, "positions", 3 * morph_core::problem::MAX_NODES)?;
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
        Ok(Float64Array::from(&morph_core::shell::default_directors(&quads, &p, half_thickness)[..]))
    };
    run().map_err(|e| js_error(&e))
}

/// Three of every six shell coordinates from `off` (0 positions, 3 directors).
fn shell_part(coords: &[f64], off: usize) -> Vec<f64> {
    coords.chunks_exact(6).flat_map(|c| [c[off], c[off + 1], c[off + 2]]).collect()
}

fn parse_text(text: &JsValue, options: &JsValue) -> Result<(Problem, Options), MorphError> {
    let opts = self::options(options)?;
    let text = args::text(text, "text", morph_core::problem::MAX_TEXT_BYTES, false)?;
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
    clock::install();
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
        clock::install();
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
