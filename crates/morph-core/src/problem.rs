//! The problem file (`actual-morph/problem`, version 1): parse and validate.
//!
//! ```json
//! {"format": "actual-morph/problem", "version": 1,
//!  "quads": [[a, b, c, d], …],
//!  "keys": [[[x, y], …], [[x, y], …], …],
//!  "material": {"young": 1, "poisson": 0.3},
//!  "steps": 64,
//!  "pins": [node, …],
//!  "energy": "paper"}
//! ```
//!
//! `material` (default E = 1, ν = 0.3), `steps` (default 64), `pins` (default none) and
//! `energy` (the step energy, `"paper"` (Eq. 8, the default) or `"symmetric"`, see
//! [`crate::energy::StepEnergy`]) are optional; no other fields are allowed (a misspelt `"pin"` must not silently drop
//! the pins). Key k sits at frame k·steps; there are (keys − 1)·steps + 1 frames.
//!
//! An optional `"detail"` section (2D only) carries each key's SVG outline and image
//! reference for the page (`{"keys": [{"svg": "…", "image": "…"}, …], "resolution": 32,
//! "placement": "drawn"}`). The solver does not use it; its shape is checked (`MalformedJson`)
//! and it must have one entry per key (`KeyCountMismatch`), after step 1 and before step 2.
//!
//! # Checks, in order
//!
//! 1. **Text**: at most [`MAX_TEXT_BYTES`] → else `TooLarge`; valid JSON → else
//!    `MalformedJson` (serde's message with line and column); `format` and `version` are
//!    `"actual-morph/problem"` and the integer 1 → else `WrongFormat`; the fields have the
//!    right JSON types → else `MalformedJson`. Numbers beyond the f64 range (`1e400`) are
//!    rejected by the JSON parser as "number out of range" (`MalformedJson`), they never
//!    become ∞.
//! 2. **Structure**: ≥ 2 keys (`TooFewKeys`), ≥ 1 quad (`EmptyMesh`), every key as many
//!    nodes as key 0 (`NodeCountMismatch`), material (`BadMaterial`, see
//!    [`Material::new`]), `steps` ≥ 1 (`ZeroSteps`), and the size limits below
//!    (`TooLarge`).
//! 3. **Indices**: quad corners < n_nodes (`IndexOutOfRange`), four distinct corners
//!    (`RepeatedNode`), every node in some quad (`UnusedNode`), pins < n_nodes (`BadPin`;
//!    duplicate pins are removed silently, pins are kept sorted).
//! 4. **Geometry**, key by key ([`validate_config`]): coordinates finite
//!    (`NonFiniteCoordinate`) and |coordinate| ≤ [`MAX_COORD`] (`TooLarge`); then quad by
//!    quad: opposite edges (0‑1 vs 2‑3, 1‑2 vs 3‑0) properly crossing →
//!    `SelfIntersectingQuad` (whatever the sign of the area); shoelace area
//!    A < −tol → `ClockwiseQuad`; A ≤ tol, or det J ≤ tol/4 at one of the 2×2 Gauss points
//!    (±1/√3, ±1/√3) → `DegenerateQuad`, where tol = [`AREA_TOL`]·d² and d is the diagonal
//!    of the quad's own bounding box (so a stray node far away is blamed on its own quads).
//!    Shell quads: mid-surface area ≤ tol → `DegenerateQuad`, brick det J ≤ AREA_TOL·d³ →
//!    `InvertedShell`. Node, quad and key numbers in messages are 0-based. (det J of a parallelogram is A/4, so both thresholds are
//!    the same relative size.) Non-convex quads whose det J is positive at the Gauss
//!    points are accepted.
//!
//! # Limits
//!
//! | constant | value | what |
//! |---|---|---|
//! | [`MAX_TEXT_BYTES`] | 64 MiB | length of the problem text |
//! | [`MAX_NODES`] | 20 000 | nodes per key |
//! | [`MAX_QUADS`] | 20 000 | quads |
//! | [`MAX_KEYS`] | 64 | key shapes |
//! | [`MAX_STEPS`] | 1024 | steps per key segment |
//! | [`MAX_FRAMES_TIMES_NODES`] | 4 000 000 | ((keys − 1)·steps + 1) × nodes |
//! | [`MAX_PINS`] | 20 000 | entries of `pins` (duplicates included) |
//! | [`MAX_COORD`] | 1e30 | absolute value of a coordinate |
//!
//! Arrays are cut off while parsing as soon as they pass their limit, so an oversized file
//! is rejected before it is held in memory.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserializer, IgnoredAny, SeqAccess, Visitor};
use serde::ser::{SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};

use crate::element::ElementKind;
use crate::energy::StepEnergy;
use crate::error::MorphError;
use crate::material::Material;
use crate::mesh::Mesh;

/// The `format` value of a problem file.
pub const FORMAT: &str = "actual-morph/problem";
/// The only supported `version`.
pub const VERSION: u64 = 1;
/// Largest accepted problem text, in bytes (64 MiB).
pub const MAX_TEXT_BYTES: usize = 64 * 1024 * 1024;
/// Most nodes per key shape.
pub const MAX_NODES: usize = 20_000;
/// Most quads.
pub const MAX_QUADS: usize = 20_000;
/// Most key shapes.
pub const MAX_KEYS: usize = 64;
/// Most steps per key segment.
pub const MAX_STEPS: usize = 1024;
/// Most frames × nodes of the whole path ((keys − 1)·steps + 1 frames).
pub const MAX_FRAMES_TIMES_NODES: usize = 4_000_000;
/// Most entries in `pins`, duplicates included.
pub const MAX_PINS: usize = MAX_NODES;
/// Largest accepted |coordinate|: far beyond any drawing, small enough that the element
/// kernel's fourth powers of lengths stay finite.
pub const MAX_COORD: f64 = 1e30;
/// Relative area tolerance: a quad needs area > `AREA_TOL`·d² (d: the key's bounding-box
/// diagonal) and det J > `AREA_TOL`·d²/4 at its Gauss points.
pub const AREA_TOL: f64 = 1e-12;
/// Default shell thickness relative to key 0's bounding-box diagonal, when a 3D problem
/// gives neither directors nor a thickness.
pub const DEFAULT_THICKNESS: f64 = 0.02;
/// Steps per key segment when the file does not say.
pub const DEFAULT_STEPS: usize = 64;

/// A validated morphing problem: one mesh, two or more key shapes, material, steps per key
/// segment, pinned nodes. Key k sits at frame k·steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub mesh: Mesh,
    /// Flat coordinates of each key shape (length 2·n_nodes each).
    pub keys: Vec<Vec<f64>>,
    pub material: Material,
    /// Steps (frame intervals) per key segment, ≥ 1.
    pub steps: usize,
    /// Nodes that move on the straight line between their key positions at constant speed.
    pub pins: Vec<usize>,
    /// The step energy the path minimises (the paper's Eq. 8 unless the file says).
    pub energy: StepEnergy,
}

impl Problem {
    /// Parse and validate a problem file (see the [module docs](self) for the checks).
    pub fn from_json(text: &str) -> Result<Problem, MorphError> {
        if text.len() > MAX_TEXT_BYTES {
            return Err(MorphError::TooLarge(format!(
                "the problem text has {} bytes, the limit is {MAX_TEXT_BYTES}",
                text.len()
            )));
        }
        check_header(text, FORMAT)?;
        let raw: RawProblem = serde_json::from_str(text).map_err(json_error)?;
        let RawProblem { quads, keys, material, steps, pins, dim, directors, thickness, energy, detail, .. } = raw;
        if let Some(d) = detail {
            if dim.unwrap_or(2) != 2 {
                return Err(MorphError::MalformedJson("`detail` (SVG outlines) belongs to 2D problems".into()));
            }
            if d.resolution.is_some_and(|r| !(1..=256).contains(&r)) {
                return Err(MorphError::MalformedJson("detail.resolution must be from 1 to 256".into()));
            }
            if d.keys.len() != keys.len() {
                return Err(MorphError::KeyCountMismatch {
                    what: "detail outlines".into(),
                    expected: keys.len(),
                    found: d.keys.len(),
                });
            }
        }
        let material = Material { young: material.young, poisson: material.poisson };
        let flat = |sets: &[Nodes], dim: usize, what: &str| -> Result<Vec<Vec<f64>>, MorphError> {
            sets.iter().enumerate().map(|(k, n)| n.flat(dim, &format!("{what} {k}"))).collect()
        };
        let problem = match dim.unwrap_or(2) {
            2 => {
                if directors.is_some() || thickness.is_some() {
                    return Err(MorphError::MalformedJson(
                        "`directors` and `thickness` belong to 3D problems (\"dim\": 3)".into(),
                    ));
                }
                Problem::new(quads, flat(&keys, 2, "key")?, material, steps, pins)
            }
            3 => {
                let positions = flat(&keys, 3, "key")?;
                let directors = match directors {
                    Some(d) => flat(&d, 3, "the directors of key")?,
                    None => vec![],
                };
                Problem::new_shell(quads, positions, directors, thickness, material, steps, pins)
            }
            d => Err(MorphError::MalformedJson(format!("dim must be 2 or 3, got {d}"))),
        };
        problem.map(|p| Problem { energy: energy.unwrap_or_default(), ..p })
    }

    /// Build and validate a 3D shell problem: per key, positions (x, y, z per node) and
    /// directors (the same layout), or no directors at all and the default ones: unit
    /// nodal normals ([`crate::shell::default_directors`]) × `thickness`/2, the thickness
    /// defaulting to [`DEFAULT_THICKNESS`] × key 0's bounding-box diagonal. Keys are
    /// stored with six coordinates per node (position, director).
    pub fn new_shell(
        quads: Vec<[usize; 4]>,
        positions: Vec<Vec<f64>>,
        directors: Vec<Vec<f64>>,
        thickness: Option<f64>,
        material: Material,
        steps: usize,
        pins: Vec<usize>,
    ) -> Result<Problem, MorphError> {
        if positions.len() < 2 {
            return Err(MorphError::TooFewKeys(positions.len()));
        }
        if !directors.is_empty() && thickness.is_some() {
            return Err(MorphError::MalformedJson("give `directors` or `thickness`, not both".into()));
        }
        if !directors.is_empty() && directors.len() != positions.len() {
            return Err(MorphError::KeyCountMismatch {
                what: "director sets".into(),
                expected: positions.len(),
                found: directors.len(),
            });
        }
        let n_nodes = positions[0].len() / 3;
        for (k, p) in positions.iter().enumerate() {
            if p.len() != 3 * n_nodes {
                return Err(MorphError::NodeCountMismatch { key: k, expected: n_nodes, found: p.len() / 3 });
            }
            if let Some(d) = directors.get(k) {
                if d.len() != 3 * n_nodes {
                    return Err(MorphError::LengthMismatch {
                        what: format!("directors of key {k}"),
                        expected: n_nodes,
                        found: d.len() / 3,
                    });
                }
            }
        }
        let directors = if directors.is_empty() {
            validate_mesh(&Mesh::shell(quads.clone(), n_nodes))?;
            let t = match thickness {
                Some(t) if t.is_finite() && t > 0.0 => t,
                Some(t) => return Err(MorphError::BadOption(format!("thickness must be > 0, got {t}"))),
                None => DEFAULT_THICKNESS * bbox_diagonal(&positions[0], 3, 3),
            };
            positions.iter().map(|p| crate::shell::default_directors(&quads, p, 0.5 * t)).collect()
        } else {
            directors
        };
        let keys = positions
            .iter()
            .zip(&directors)
            .map(|(p, d)| p.chunks_exact(3).zip(d.chunks_exact(3)).flat_map(|(a, b)| [a, b].concat()).collect())
            .collect();
        Problem::with_kind(ElementKind::Shell, quads, keys, material, steps, pins)
    }

    /// Build and validate a 2D problem from typed data (the wasm / typed-array path).
    /// `keys` are flat (`x[2a], x[2a+1]`); `pins` are sorted and deduplicated. The checks
    /// are those of [`Problem::from_json`] after the text checks.
    pub fn new(
        quads: Vec<[usize; 4]>,
        keys: Vec<Vec<f64>>,
        material: Material,
        steps: usize,
        pins: Vec<usize>,
    ) -> Result<Problem, MorphError> {
        Problem::with_kind(ElementKind::Plane, quads, keys, material, steps, pins)
    }

    /// [`Problem::new`] for either element: `keys` hold `kind.node_dofs()` values per node.
    pub fn with_kind(
        kind: ElementKind,
        quads: Vec<[usize; 4]>,
        keys: Vec<Vec<f64>>,
        material: Material,
        steps: usize,
        mut pins: Vec<usize>,
    ) -> Result<Problem, MorphError> {
        let nd = kind.node_dofs();
        // Structure.
        if keys.len() < 2 {
            return Err(MorphError::TooFewKeys(keys.len()));
        }
        if keys.len() > MAX_KEYS {
            return Err(too_large(keys.len(), MAX_KEYS, "key shapes"));
        }
        if quads.is_empty() {
            return Err(MorphError::EmptyMesh);
        }
        if quads.len() > MAX_QUADS {
            return Err(too_large(quads.len(), MAX_QUADS, "quads"));
        }
        for (k, key) in keys.iter().enumerate() {
            if key.len() % nd != 0 {
                return Err(MorphError::MalformedJson(format!(
                    "key {k} has {} coordinates, not a multiple of {nd}",
                    key.len()
                )));
            }
        }
        let n_nodes = keys[0].len() / nd;
        if n_nodes > MAX_NODES {
            return Err(too_large(n_nodes, MAX_NODES, "nodes"));
        }
        for (k, key) in keys.iter().enumerate().skip(1) {
            if key.len() != nd * n_nodes {
                return Err(MorphError::NodeCountMismatch { key: k, expected: n_nodes, found: key.len() / nd });
            }
        }
        let material = Material::new(material.young, material.poisson)?;
        check_steps(keys.len(), n_nodes, steps)?;
        if pins.len() > MAX_PINS {
            return Err(too_large(pins.len(), MAX_PINS, "pins"));
        }
        // Indices.
        let mesh = Mesh { quads, n_nodes, kind };
        validate_mesh(&mesh)?;
        if let Some(&node) = pins.iter().find(|&&p| p >= n_nodes) {
            return Err(MorphError::BadPin { node });
        }
        pins.sort_unstable();
        pins.dedup();
        // Geometry, key by key.
        for (k, x) in keys.iter().enumerate() {
            validate_config(&mesh, x, k)?;
        }
        Ok(Problem { mesh, keys, material, steps, pins, energy: StepEnergy::Paper })
    }

    /// The problem as a compact problem file; [`Problem::from_json`] reads it back to an
    /// equal problem (floats are written in their shortest round-tripping form).
    pub fn to_json(&self) -> String {
        #[derive(Serialize)]
        struct Out<'a> {
            format: &'static str,
            version: u64,
            #[serde(skip_serializing_if = "Option::is_none")]
            dim: Option<usize>,
            quads: &'a [[usize; 4]],
            keys: Vec<NodesSer<'a>>,
            #[serde(skip_serializing_if = "Option::is_none")]
            directors: Option<Vec<NodesSer<'a>>>,
            material: RawMaterial,
            steps: usize,
            pins: &'a [usize],
            #[serde(skip_serializing_if = "is_paper")]
            energy: StepEnergy,
        }
        fn is_paper(e: &StepEnergy) -> bool {
            *e == StepEnergy::Paper
        }
        let shell = self.mesh.kind == ElementKind::Shell;
        fn part(k: &[f64], off: usize, shell: bool) -> NodesSer<'_> {
            match shell {
                true => NodesSer { data: k, stride: 6, off, n: 3 },
                false => NodesSer::plane(k),
            }
        }
        let out = Out {
            format: FORMAT,
            version: VERSION,
            dim: shell.then_some(3),
            quads: &self.mesh.quads,
            keys: self.keys.iter().map(|k| part(k, 0, shell)).collect(),
            directors: shell.then(|| self.keys.iter().map(|k| part(k, 3, shell)).collect()),
            material: RawMaterial { young: self.material.young, poisson: self.material.poisson },
            steps: self.steps,
            pins: &self.pins,
            energy: self.energy,
        };
        serde_json::to_string(&out).expect("serialising plain numbers cannot fail")
    }

    /// Frames in the whole path: (keys − 1)·steps + 1.
    pub fn n_frames(&self) -> usize {
        self.keys.len().saturating_sub(1) * self.steps + 1
    }

    /// Nodes per configuration.
    pub fn n_nodes(&self) -> usize {
        self.mesh.n_nodes
    }

    /// The frame at which key `k` sits: k·steps.
    pub fn key_frame(&self, k: usize) -> usize {
        k * self.steps
    }
}

/// The step-count checks, also for a solve that overrides the problem's steps:
/// `ZeroSteps` for 0, `TooLarge` beyond [`MAX_STEPS`] or when
/// ((n_keys − 1)·steps + 1) × n_nodes exceeds [`MAX_FRAMES_TIMES_NODES`].
pub fn check_steps(n_keys: usize, n_nodes: usize, steps: usize) -> Result<(), MorphError> {
    if steps == 0 {
        return Err(MorphError::ZeroSteps);
    }
    if steps > MAX_STEPS {
        return Err(too_large(steps, MAX_STEPS, "steps per key segment"));
    }
    let n_frames = n_keys.saturating_sub(1).saturating_mul(steps).saturating_add(1);
    let total = n_frames.saturating_mul(n_nodes);
    if total > MAX_FRAMES_TIMES_NODES {
        return Err(MorphError::TooLarge(format!(
            "{n_frames} frames × {n_nodes} nodes = {total} exceeds the limit {MAX_FRAMES_TIMES_NODES}"
        )));
    }
    Ok(())
}

/// Index checks of a mesh: at least one quad (`EmptyMesh`), at most [`MAX_QUADS`] quads
/// and [`MAX_NODES`] nodes (`TooLarge`), corners in range (`IndexOutOfRange`), distinct
/// within a quad (`RepeatedNode`), every node used (`UnusedNode`).
pub fn validate_mesh(mesh: &Mesh) -> Result<(), MorphError> {
    if mesh.quads.is_empty() {
        return Err(MorphError::EmptyMesh);
    }
    if mesh.quads.len() > MAX_QUADS {
        return Err(too_large(mesh.quads.len(), MAX_QUADS, "quads"));
    }
    if mesh.n_nodes > MAX_NODES {
        return Err(too_large(mesh.n_nodes, MAX_NODES, "nodes"));
    }
    let n = mesh.n_nodes;
    let mut used = vec![false; n];
    for (q, quad) in mesh.quads.iter().enumerate() {
        if let Some(&node) = quad.iter().find(|&&a| a >= n) {
            return Err(MorphError::IndexOutOfRange { quad: q, node, n_nodes: n });
        }
        for i in 0..4 {
            if quad[i + 1..].contains(&quad[i]) {
                return Err(MorphError::RepeatedNode { quad: q, node: quad[i] });
            }
            used[quad[i]] = true;
        }
    }
    if let Some(node) = used.iter().position(|&u| !u) {
        return Err(MorphError::UnusedNode { node });
    }
    Ok(())
}

/// Geometry checks of one configuration `x` (flat, 2·n_nodes) of `mesh`; `key` is the
/// key (or frame) number put into the errors. Checks, in order: length
/// (`NodeCountMismatch`), finite coordinates (`NonFiniteCoordinate`), |coordinate| ≤
/// [`MAX_COORD`] (`TooLarge`), then each quad: corners in range (`IndexOutOfRange`, so that
/// this never panics on an unchecked mesh), `SelfIntersectingQuad`, `ClockwiseQuad`,
/// `DegenerateQuad` as described in the [module docs](self).
pub fn validate_config(mesh: &Mesh, x: &[f64], key: usize) -> Result<(), MorphError> {
    if mesh.kind == ElementKind::Shell {
        return validate_shell_config(mesh, x, key);
    }
    let n = mesh.n_nodes;
    if x.len() != 2 * n {
        if x.len() % 2 == 1 {
            return Err(MorphError::MalformedJson(format!(
                "configuration {key} has an odd number of coordinates ({})",
                x.len()
            )));
        }
        return Err(MorphError::NodeCountMismatch { key, expected: n, found: x.len() / 2 });
    }
    for (a, p) in x.chunks_exact(2).enumerate() {
        if !p[0].is_finite() || !p[1].is_finite() {
            return Err(MorphError::NonFiniteCoordinate { key, node: a });
        }
        if p[0].abs() > MAX_COORD || p[1].abs() > MAX_COORD {
            return Err(MorphError::TooLarge(format!("node {a} of key {key} has a coordinate beyond ±{MAX_COORD:e}")));
        }
    }
    for (q, quad) in mesh.quads.iter().enumerate() {
        if let Some(&node) = quad.iter().find(|&&a| a >= n) {
            return Err(MorphError::IndexOutOfRange { quad: q, node, n_nodes: n });
        }
        // Relative to the quad's own size: a stray node far away makes its own quads
        // degenerate, not the others.
        let tol = AREA_TOL * quad_diagonal(x, 2, 2, quad).powi(2);
        let p = quad.map(|a| [x[2 * a], x[2 * a + 1]]);
        match classify_quad(&p, tol) {
            QuadShape::Valid => {}
            QuadShape::SelfIntersecting => return Err(MorphError::SelfIntersectingQuad { key, quad: q }),
            QuadShape::Clockwise => return Err(MorphError::ClockwiseQuad { key, quad: q }),
            QuadShape::Degenerate => return Err(MorphError::DegenerateQuad { key, quad: q }),
        }
    }
    Ok(())
}

/// [`validate_config`] for a shell configuration (x, y, z, dx, dy, dz per node): length,
/// finite and bounded coordinates, then quad by quad (d: the bounding-box diagonal of the
/// quad's four positions): mid-surface area > [`AREA_TOL`]·d², else `DegenerateQuad` (a quad
/// collapsed to a point or a segment, whatever its directors); the brick (top and bottom
/// x ± d) must have det J > [`AREA_TOL`]·d³ at its 2×2×2 Gauss points, else `InvertedShell`.
fn validate_shell_config(mesh: &Mesh, x: &[f64], key: usize) -> Result<(), MorphError> {
    let n = mesh.n_nodes;
    if x.len() != 6 * n {
        return Err(MorphError::NodeCountMismatch { key, expected: n, found: x.len() / 6 });
    }
    for (a, p) in x.chunks_exact(6).enumerate() {
        if p.iter().any(|c| !c.is_finite()) {
            return Err(MorphError::NonFiniteCoordinate { key, node: a });
        }
        if p.iter().any(|c| c.abs() > MAX_COORD) {
            return Err(MorphError::TooLarge(format!("node {a} of key {key} has a coordinate beyond ±{MAX_COORD:e}")));
        }
    }
    let mut e = [0.0; 24];
    for (q, quad) in mesh.quads.iter().enumerate() {
        if let Some(&node) = quad.iter().find(|&&a| a >= n) {
            return Err(MorphError::IndexOutOfRange { quad: q, node, n_nodes: n });
        }
        mesh.gather(x, q, &mut e);
        let d = quad_diagonal(x, 6, 3, quad);
        let area = crate::shell::element::mid_surface_area(&e);
        if area.partial_cmp(&(AREA_TOL * d * d)) != Some(std::cmp::Ordering::Greater) {
            return Err(MorphError::DegenerateQuad { key, quad: q });
        }
        let det = crate::shell::element::min_gauss_det(&e);
        if det.partial_cmp(&(AREA_TOL * d.powi(3))) != Some(std::cmp::Ordering::Greater) {
            return Err(MorphError::InvertedShell { key, quad: q });
        }
    }
    Ok(())
}

/// Diagonal of the bounding box of one quad's corners (the first `dim` of each node's
/// `stride` values).
fn quad_diagonal(x: &[f64], stride: usize, dim: usize, quad: &[usize; 4]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &a in quad {
        for k in 0..dim {
            lo[k] = lo[k].min(x[stride * a + k]);
            hi[k] = hi[k].max(x[stride * a + k]);
        }
    }
    (0..dim).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt()
}

/// Diagonal of the bounding box of the first `dim` of every `stride` values of `x`.
fn bbox_diagonal(x: &[f64], stride: usize, dim: usize) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in x.chunks_exact(stride) {
        for k in 0..dim {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (0..dim).map(|k| (hi[k] - lo[k]).powi(2)).filter(|v| v.is_finite()).sum::<f64>().sqrt()
}

/// The verdict on one quad's corners (see [`classify_quad`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadShape {
    Valid,
    SelfIntersecting,
    Clockwise,
    Degenerate,
}

/// Classify a quad's corners `p` (counter-clockwise expected) with absolute area
/// tolerance `tol_area`: crossing opposite edges → `SelfIntersecting`; shoelace area
/// < −tol → `Clockwise`; area ≤ tol or det J ≤ tol/4 at a 2×2 Gauss point → `Degenerate`.
/// NaN anywhere gives `Degenerate`.
// `!(x > t)` on purpose: NaN must fail the test.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn classify_quad(p: &[[f64; 2]; 4], tol_area: f64) -> QuadShape {
    // Work relative to the centroid: less cancellation for far-off quads.
    let c = [(p[0][0] + p[1][0] + p[2][0] + p[3][0]) / 4.0, (p[0][1] + p[1][1] + p[2][1] + p[3][1]) / 4.0];
    let p = p.map(|v| [v[0] - c[0], v[1] - c[1]]);
    if segments_cross(p[0], p[1], p[2], p[3]) || segments_cross(p[1], p[2], p[3], p[0]) {
        return QuadShape::SelfIntersecting;
    }
    let area = quad_signed_area(&p);
    if area < -tol_area {
        return QuadShape::Clockwise;
    }
    if !(area > tol_area) {
        return QuadShape::Degenerate;
    }
    let tol_det = tol_area / 4.0;
    if quad_gauss_det_j(&p).iter().any(|&d| !(d > tol_det)) {
        return QuadShape::Degenerate;
    }
    QuadShape::Valid
}

/// Shoelace signed area of the quad (positive when counter-clockwise).
pub fn quad_signed_area(p: &[[f64; 2]; 4]) -> f64 {
    let mut s = 0.0;
    for i in 0..4 {
        let (a, b) = (p[i], p[(i + 1) % 4]);
        s += a[0] * b[1] - b[0] * a[1];
    }
    0.5 * s
}

/// det J of the bilinear map at the 2×2 Gauss points (ξ, η) = (−g,−g), (g,−g), (g,g),
/// (−g,g), g = 1/√3, with corners at (−1,−1), (1,−1), (1,1), (−1,1).
pub fn quad_gauss_det_j(p: &[[f64; 2]; 4]) -> [f64; 4] {
    const XI: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];
    const ETA: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];
    let g = 1.0 / 3f64.sqrt();
    let mut out = [0.0; 4];
    for (k, o) in out.iter_mut().enumerate() {
        let (xi, eta) = (XI[k] * g, ETA[k] * g);
        // J = Σ X_a ⊗ ∂N_a/∂(ξ, η), N_a = ¼(1 + ξ_a ξ)(1 + η_a η).
        let mut j = [[0.0; 2]; 2];
        for a in 0..4 {
            let dxi = 0.25 * XI[a] * (1.0 + ETA[a] * eta);
            let deta = 0.25 * ETA[a] * (1.0 + XI[a] * xi);
            for r in 0..2 {
                j[r][0] += p[a][r] * dxi;
                j[r][1] += p[a][r] * deta;
            }
        }
        *o = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    }
    out
}

/// Do segments ab and cd cross at a point interior to both (strictly opposite sides)?
fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    }
    fn opposite(s: f64, t: f64) -> bool {
        (s > 0.0 && t < 0.0) || (s < 0.0 && t > 0.0)
    }
    opposite(orient(a, b, c), orient(a, b, d)) && opposite(orient(c, d, a), orient(c, d, b))
}

fn too_large(found: usize, limit: usize, what: &str) -> MorphError {
    MorphError::TooLarge(format!("{found} {what}, the limit is {limit}"))
}

// ---------------------------------------------------------------------------------------
// Raw serde shapes and helpers shared with `output`.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProblem {
    #[allow(dead_code)]
    format: IgnoredAny,
    #[allow(dead_code)]
    version: IgnoredAny,
    #[serde(deserialize_with = "de_quads")]
    quads: Vec<[usize; 4]>,
    #[serde(deserialize_with = "de_keys")]
    keys: Vec<Nodes>,
    #[serde(default, deserialize_with = "de_material")]
    material: RawMaterial,
    #[serde(default = "default_steps")]
    steps: usize,
    #[serde(default, deserialize_with = "de_pins")]
    pins: Vec<usize>,
    #[serde(default)]
    dim: Option<u64>,
    #[serde(default, deserialize_with = "de_opt_keys")]
    directors: Option<Vec<Nodes>>,
    #[serde(default)]
    thickness: Option<f64>,
    #[serde(default)]
    energy: Option<StepEnergy>,
    #[serde(default)]
    detail: Option<RawDetail>,
}

/// The page's `detail` section: checked for shape, otherwise unused by the solver.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDetail {
    #[serde(deserialize_with = "de_detail_keys")]
    keys: Vec<RawDetailKey>,
    #[serde(default)]
    resolution: Option<u32>,
    #[serde(default)]
    #[allow(dead_code)]
    placement: Option<RawPlacement>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct RawDetailKey {
    svg: String,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    image: Option<String>,
    #[serde(default, rename = "imageName")]
    image_name: Option<String>,
    #[serde(default)]
    exact: Option<bool>,
}

#[derive(Deserialize)]
#[serde(rename_all = "lowercase")]
#[allow(dead_code)]
enum RawPlacement {
    Drawn,
    Fit,
}

fn de_detail_keys<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<RawDetailKey>, D::Error> {
    capped_seq(d, MAX_KEYS, "detail outlines")
}

#[derive(Serialize)]
struct RawMaterial {
    young: f64,
    poisson: f64,
}

impl Default for RawMaterial {
    fn default() -> Self {
        let m = Material::default();
        RawMaterial { young: m.young, poisson: m.poisson }
    }
}

/// `{"young": E, "poisson": ν}`, both required, nothing else, and only as an object
/// (serde's derived structs would also take `[E, ν]`).
fn de_material<'de, D: Deserializer<'de>>(d: D) -> Result<RawMaterial, D::Error> {
    let map = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
    let get = |name: &str| -> Result<f64, D::Error> {
        match map.get(name) {
            Some(v) => v
                .as_f64()
                .ok_or_else(|| de::Error::custom(format_args!("material.{name} must be a number, got {}", short(v)))),
            None => Err(de::Error::custom(format_args!("material.{name} is missing"))),
        }
    };
    if let Some(k) = map.keys().find(|k| *k != "young" && *k != "poisson") {
        return Err(de::Error::custom(format_args!("unknown material field `{k}` (young, poisson)")));
    }
    Ok(RawMaterial { young: get("young")?, poisson: get("poisson")? })
}

fn default_steps() -> usize {
    DEFAULT_STEPS
}

fn de_quads<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[usize; 4]>, D::Error> {
    capped_seq(d, MAX_QUADS, "quads")
}

fn de_keys<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Nodes>, D::Error> {
    capped_seq(d, MAX_KEYS, "key shapes")
}

fn de_opt_keys<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<Nodes>>, D::Error> {
    capped_seq(d, MAX_KEYS, "director sets").map(Some)
}

fn de_pins<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<usize>, D::Error> {
    capped_seq(d, MAX_PINS, "pins")
}

/// One point `[x, y]` or `[x, y, z]` (`n` = 2 or 3 coordinates; z = 0 when 2).
#[derive(Clone, Copy)]
pub(crate) struct Pt {
    pub(crate) v: [f64; 3],
    pub(crate) n: usize,
}

impl<'de> Deserialize<'de> for Pt {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Pt;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a point [x, y] or [x, y, z]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Pt, A::Error> {
                let mut v = [0.0; 3];
                let mut n = 0;
                while let Some(c) = seq.next_element::<f64>()? {
                    if n == 3 {
                        return Err(de::Error::custom("a point has more than 3 coordinates"));
                    }
                    v[n] = c;
                    n += 1;
                }
                if n < 2 {
                    return Err(de::Error::custom(format_args!("a point needs 2 or 3 coordinates, got {n}")));
                }
                Ok(Pt { v, n })
            }
        }
        d.deserialize_seq(V)
    }
}

/// One configuration as `[[x, y], …]` or `[[x, y, z], …]`, at most [`MAX_NODES`] nodes.
pub(crate) struct Nodes(pub(crate) Vec<Pt>);

impl<'de> Deserialize<'de> for Nodes {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        capped_seq(d, MAX_NODES, "nodes").map(Nodes)
    }
}

impl Nodes {
    /// The coordinates flat, `dim` per point; `MalformedJson` naming `what` if a point
    /// has another count.
    pub(crate) fn flat(&self, dim: usize, what: &str) -> Result<Vec<f64>, MorphError> {
        let mut out = Vec::with_capacity(dim * self.0.len());
        for (a, p) in self.0.iter().enumerate() {
            if p.n != dim {
                return Err(MorphError::MalformedJson(format!(
                    "node {a} of {what} has {} coordinates; this is a {dim}D problem (\"dim\": {dim})",
                    p.n
                )));
            }
            out.extend_from_slice(&p.v[..dim]);
        }
        Ok(out)
    }
}

/// Serialise nodes as `[[x, y], …]` or `[[x, y, z], …]`: coordinates `off..off + n` of
/// every `stride` values of a flat configuration.
pub(crate) struct NodesSer<'a> {
    pub(crate) data: &'a [f64],
    pub(crate) stride: usize,
    pub(crate) off: usize,
    pub(crate) n: usize,
}

impl<'a> NodesSer<'a> {
    /// A 2D configuration (`x, y` per node).
    pub(crate) fn plane(data: &'a [f64]) -> Self {
        NodesSer { data, stride: 2, off: 0, n: 2 }
    }
}

impl Serialize for NodesSer<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.data.len() / self.stride))?;
        for p in self.data.chunks_exact(self.stride) {
            seq.serialize_element(&p[self.off..self.off + self.n])?;
        }
        seq.end()
    }
}

/// Marks a serde error raised by [`capped_seq`], so that it maps to `TooLarge`.
const TOO_LARGE_TAG: &str = "\u{1}too-large\u{1}";

/// Deserialise a JSON array into a Vec, failing as soon as it has more than `cap` items.
pub(crate) fn capped_seq<'de, D, T>(d: D, cap: usize, what: &'static str) -> Result<Vec<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct Capped<T> {
        cap: usize,
        what: &'static str,
        item: PhantomData<T>,
    }
    impl<'de, T: Deserialize<'de>> Visitor<'de> for Capped<T> {
        type Value = Vec<T>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(f, "an array of at most {} {}", self.cap, self.what)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
            let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(self.cap).min(4096));
            while let Some(item) = seq.next_element()? {
                if out.len() == self.cap {
                    return Err(de::Error::custom(format_args!("{TOO_LARGE_TAG}more than {} {}", self.cap, self.what)));
                }
                out.push(item);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(Capped { cap, what, item: PhantomData })
}

/// A serde_json error as a named error: `TooLarge` for a capped array, else
/// `MalformedJson` with serde's message (which ends in "at line L column C").
pub(crate) fn json_error(e: serde_json::Error) -> MorphError {
    let msg = e.to_string();
    match msg.strip_prefix(TOO_LARGE_TAG) {
        Some(rest) => MorphError::TooLarge(rest.to_string()),
        None => MorphError::MalformedJson(msg),
    }
}

/// Check that `text` is JSON (else `MalformedJson`) and an object whose `format` is
/// `format` and `version` the integer 1 (else `WrongFormat`).
pub(crate) fn check_header(text: &str, format: &str) -> Result<(), MorphError> {
    #[derive(Deserialize)]
    struct Header {
        format: Option<serde_json::Value>,
        version: Option<serde_json::Value>,
    }
    // serde's derived structs also read arrays (fields by position): allow objects only,
    // and name what the top level is instead.
    if !text.trim_start().starts_with('{') {
        let what = match serde_json::from_str::<IgnoredAny>(text) {
            Err(e) => return Err(json_error(e)),
            Ok(_) => match text.trim_start().as_bytes().first() {
                Some(b'[') => "an array",
                Some(b'"') => "a string",
                Some(b't' | b'f') => "a boolean",
                Some(b'n') => "null",
                _ => "a number",
            },
        };
        return Err(MorphError::MalformedJson(format!("expected a JSON object at the top level, got {what}")));
    }
    let h: Header = serde_json::from_str(text).map_err(json_error)?;
    match &h.format {
        Some(serde_json::Value::String(s)) if s == format => {}
        Some(other) => {
            return Err(MorphError::WrongFormat(format!("format is {}, expected \"{format}\"", short(other))))
        }
        None => return Err(MorphError::WrongFormat(format!("no \"format\" field (expected \"{format}\")"))),
    }
    match &h.version {
        Some(v) if v.as_u64() == Some(VERSION) => Ok(()),
        Some(other) => {
            Err(MorphError::WrongFormat(format!("version {} is not supported (expected {VERSION})", short(other))))
        }
        None => Err(MorphError::WrongFormat(format!("no \"version\" field (expected {VERSION})"))),
    }
}

/// A JSON value for an error message, cut to 60 characters.
fn short(v: &serde_json::Value) -> String {
    let s = v.to_string();
    match s.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s,
    }
}
