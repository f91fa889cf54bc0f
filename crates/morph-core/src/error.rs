//! Named errors: every bad input is reported by one of these, never by a panic or NaN.

use std::fmt;

/// Why a problem was rejected or a solve could not run.
#[derive(Clone, Debug, PartialEq)]
pub enum MorphError {
    /// The input is not valid JSON, or not the expected shape.
    MalformedJson(String),
    /// `format`/`version` are not `actual-morph/problem` version 1.
    WrongFormat(String),
    /// Fewer than two key shapes.
    TooFewKeys(usize),
    /// Key `key` has `found` nodes where key 0 has `expected`.
    NodeCountMismatch { key: usize, expected: usize, found: usize },
    /// The mesh has no quads.
    EmptyMesh,
    /// More quads, nodes or frames than the documented limits.
    TooLarge(String),
    /// Quad `quad` refers to node `node`, which does not exist.
    IndexOutOfRange { quad: usize, node: usize, n_nodes: usize },
    /// Quad `quad` uses node `node` twice.
    RepeatedNode { quad: usize, node: usize },
    /// A node that no quad uses (it would have no stiffness).
    UnusedNode { node: usize },
    /// A coordinate is NaN or infinite.
    NonFiniteCoordinate { key: usize, node: usize },
    /// Quad `quad` of key `key` is ordered clockwise.
    ClockwiseQuad { key: usize, quad: usize },
    /// Quad `quad` of key `key` has (near) zero area or a non-positive Jacobian at a Gauss point.
    DegenerateQuad { key: usize, quad: usize },
    /// Quad `quad` of key `key` has crossing edges (a bow tie).
    SelfIntersectingQuad { key: usize, quad: usize },
    /// Shell quad `quad` of key `key` has det J ≤ 0 (or near 0) at a Gauss point: its
    /// directors point against its normal (x₂ − x₀) × (x₃ − x₁), are (near) zero, or the
    /// quad is folded.
    InvertedShell { key: usize, quad: usize },
    /// E ≤ 0 or ν outside (−1, ½).
    BadMaterial(String),
    /// Zero steps per key segment.
    ZeroSteps,
    /// A pinned node index that does not exist.
    BadPin { node: usize },
    /// A bad option (unknown method, init, …).
    BadOption(String),
    /// No start path without a collapsed or inverted element could be made.
    NoValidStart(String),
    /// The solve was cancelled by the caller (its progress callback returned false), and
    /// only then: every internal failure has its own error below.
    Cancelled,
    /// The path energy or its gradient became NaN or infinite during the solve (e.g. an
    /// overflow with a huge Young's modulus): `message` says where.
    UndefinedEnergy(String),
    /// The sparse Cholesky factorisation could not be set up (out of memory, or an index
    /// overflow of the symbolic analysis).
    FactorizationFailed(String),
    /// The estimated solve memory (the direct factor's and multigrid in time's) is beyond
    /// the limit: `message` gives the estimates and the limit.
    WorkTooLarge(String),
    /// A JavaScript argument of the wrong type or value at the wasm boundary: `name` is
    /// the parameter.
    BadArgument { name: String, message: String },
    /// SVG path data that does not parse: `pos` is the byte offset (the character offset
    /// for ASCII data) where parsing failed.
    MalformedSvgPath { pos: usize, message: String },
    /// An outline with no ring (of key `key`, where known).
    EmptyOutline { key: Option<usize> },
    /// Ring `ring` of an outline (of key `key`, where known) is unusable: non-finite
    /// points, fewer than three distinct points, or (near) zero area.
    DegenerateOutline { key: Option<usize>, ring: usize, reason: String },
    /// The mesh of key `key` does not cover its outline sensibly: outline points beyond
    /// every boundary strip, too many elevation rays that miss, or a boundary loop with
    /// no outline within reach (see [`crate::detail`]).
    OutlineNotCovered { key: usize, reason: String },
    /// `found` items where the key count (or another count: `what`) needs `expected`.
    KeyCountMismatch { what: String, expected: usize, found: usize },
    /// An array of the wrong length (`what`) at an API boundary.
    LengthMismatch { what: String, expected: usize, found: usize },
    /// A triangle surface file (`format`: obj, ply, gltf, glb; empty for a surface given as
    /// arrays) that does not parse: at `line` (text formats, 1-based) or byte offset `byte`
    /// (0-based), where known.
    MalformedSurface { format: String, line: Option<usize>, byte: Option<usize>, message: String },
    /// A valid surface file using a feature this reader does not support.
    UnsupportedSurface { format: String, message: String },
    /// A surface with no triangle (of key `key`, where known).
    EmptySurface { key: Option<usize> },
    /// The shell patches of key `key` do not cover its fine surface sensibly: too many
    /// elevation rays miss, or fine vertices lie beyond every patch's reach (see
    /// [`crate::surface`]).
    SurfaceNotCovered { key: usize, reason: String },
}

impl MorphError {
    /// A stable machine-readable name (used by the wasm boundary and the app).
    pub fn code(&self) -> &'static str {
        use MorphError::*;
        match self {
            MalformedJson(_) => "malformed-json",
            WrongFormat(_) => "wrong-format",
            TooFewKeys(_) => "too-few-keys",
            NodeCountMismatch { .. } => "node-count-mismatch",
            EmptyMesh => "empty-mesh",
            TooLarge(_) => "too-large",
            IndexOutOfRange { .. } => "index-out-of-range",
            RepeatedNode { .. } => "repeated-node",
            UnusedNode { .. } => "unused-node",
            NonFiniteCoordinate { .. } => "non-finite-coordinate",
            ClockwiseQuad { .. } => "clockwise-quad",
            DegenerateQuad { .. } => "degenerate-quad",
            SelfIntersectingQuad { .. } => "self-intersecting-quad",
            InvertedShell { .. } => "inverted-shell",
            BadMaterial(_) => "bad-material",
            ZeroSteps => "zero-steps",
            BadPin { .. } => "bad-pin",
            BadOption(_) => "bad-option",
            NoValidStart(_) => "no-valid-start",
            Cancelled => "cancelled",
            UndefinedEnergy(_) => "undefined-energy",
            FactorizationFailed(_) => "factorization-failed",
            WorkTooLarge(_) => "work-too-large",
            BadArgument { .. } => "bad-argument",
            MalformedSvgPath { .. } => "malformed-svg-path",
            EmptyOutline { .. } => "empty-outline",
            DegenerateOutline { .. } => "degenerate-outline",
            OutlineNotCovered { .. } => "outline-not-covered",
            KeyCountMismatch { .. } => "key-count-mismatch",
            LengthMismatch { .. } => "length-mismatch",
            MalformedSurface { .. } => "malformed-surface",
            UnsupportedSurface { .. } => "unsupported-surface",
            EmptySurface { .. } => "empty-surface",
            SurfaceNotCovered { .. } => "surface-not-covered",
        }
    }

    /// The quad the error points at, if any (the app highlights it).
    pub fn quad(&self) -> Option<usize> {
        use MorphError::*;
        match self {
            IndexOutOfRange { quad, .. }
            | RepeatedNode { quad, .. }
            | ClockwiseQuad { quad, .. }
            | DegenerateQuad { quad, .. }
            | SelfIntersectingQuad { quad, .. }
            | InvertedShell { quad, .. } => Some(*quad),
            _ => None,
        }
    }

    /// The node the error points at, if any.
    pub fn node(&self) -> Option<usize> {
        use MorphError::*;
        match self {
            IndexOutOfRange { node, .. }
            | RepeatedNode { node, .. }
            | UnusedNode { node }
            | NonFiniteCoordinate { node, .. }
            | BadPin { node } => Some(*node),
            _ => None,
        }
    }

    /// The key shape the error points at, if any.
    pub fn key(&self) -> Option<usize> {
        use MorphError::*;
        match self {
            NodeCountMismatch { key, .. }
            | NonFiniteCoordinate { key, .. }
            | ClockwiseQuad { key, .. }
            | DegenerateQuad { key, .. }
            | SelfIntersectingQuad { key, .. }
            | InvertedShell { key, .. }
            | OutlineNotCovered { key, .. }
            | SurfaceNotCovered { key, .. } => Some(*key),
            EmptyOutline { key } | DegenerateOutline { key, .. } | EmptySurface { key } => *key,
            _ => None,
        }
    }
}

impl fmt::Display for MorphError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use MorphError::*;
        match self {
            MalformedJson(m) => write!(f, "malformed JSON: {m}"),
            WrongFormat(m) => write!(f, "not an actual-morph problem: {m}"),
            TooFewKeys(n) => write!(f, "need at least 2 key shapes, got {n}"),
            NodeCountMismatch { key, expected, found } => {
                write!(f, "key {key} has {found} nodes, key 0 has {expected}")
            }
            EmptyMesh => write!(f, "the mesh has no quads"),
            TooLarge(m) => write!(f, "input too large: {m}"),
            IndexOutOfRange { quad, node, n_nodes } => {
                write!(f, "quad {quad} refers to node {node}, but there are only {n_nodes} nodes")
            }
            RepeatedNode { quad, node } => write!(f, "quad {quad} uses node {node} twice"),
            UnusedNode { node } => write!(f, "node {node} belongs to no quad"),
            NonFiniteCoordinate { key, node } => {
                write!(f, "node {node} of key {key} has a NaN or infinite coordinate")
            }
            ClockwiseQuad { key, quad } => {
                write!(f, "quad {quad} of key {key} is clockwise (quads must be counter-clockwise)")
            }
            DegenerateQuad { key, quad } => {
                write!(f, "quad {quad} of key {key} is degenerate (zero area or folded)")
            }
            SelfIntersectingQuad { key, quad } => {
                write!(f, "quad {quad} of key {key} intersects itself")
            }
            InvertedShell { key, quad } => write!(
                f,
                "shell quad {quad} of key {key} is inverted or flat: its directors must point along its normal \
                 (x2 - x0) x (x3 - x1) and be non-zero, and it must not be folded"
            ),
            BadMaterial(m) => write!(f, "bad material: {m}"),
            ZeroSteps => write!(f, "steps must be at least 1"),
            BadPin { node } => write!(f, "pinned node {node} does not exist"),
            BadOption(m) => write!(f, "bad option: {m}"),
            NoValidStart(m) => write!(f, "no valid start path: {m}"),
            Cancelled => write!(f, "cancelled"),
            UndefinedEnergy(m) => write!(f, "the path energy is undefined (NaN or infinite): {m}"),
            FactorizationFailed(m) => write!(f, "the sparse factorisation failed: {m}"),
            WorkTooLarge(m) => write!(f, "the solve would be too large: {m}"),
            BadArgument { name, message } => write!(f, "argument `{name}`: {message}"),
            MalformedSvgPath { pos, message } => write!(f, "malformed SVG path data at position {pos}: {message}"),
            EmptyOutline { key: Some(k) } => write!(f, "the outline of key {k} is empty"),
            EmptyOutline { key: None } => write!(f, "the outline is empty"),
            DegenerateOutline { key: Some(k), ring, reason } => {
                write!(f, "ring {ring} of the outline of key {k} is degenerate: {reason}")
            }
            DegenerateOutline { key: None, ring, reason } => write!(f, "outline ring {ring} is degenerate: {reason}"),
            OutlineNotCovered { key, reason } => {
                write!(f, "the mesh of key {key} does not cover its outline: {reason}")
            }
            KeyCountMismatch { what, expected, found } => write!(f, "{found} {what}, expected {expected}"),
            LengthMismatch { what, expected, found } => write!(f, "{what} has length {found}, expected {expected}"),
            MalformedSurface { format, line, byte, message } => {
                // An empty `format`: a surface given as arrays, not a file.
                let sp = if format.is_empty() { "" } else { " " };
                match (line, byte) {
                    (Some(l), _) => write!(f, "malformed {format}{sp}surface at line {l}: {message}"),
                    (None, Some(b)) => write!(f, "malformed {format}{sp}surface at byte {b}: {message}"),
                    (None, None) => write!(f, "malformed {format}{sp}surface: {message}"),
                }
            }
            UnsupportedSurface { format, message } => write!(f, "unsupported {format} surface: {message}"),
            EmptySurface { key: Some(k) } => write!(f, "the surface of key {k} has no triangle"),
            EmptySurface { key: None } => write!(f, "the surface has no triangle"),
            SurfaceNotCovered { key, reason } => {
                write!(f, "the shell patches of key {key} do not cover its surface: {reason}")
            }
        }
    }
}

impl std::error::Error for MorphError {}
