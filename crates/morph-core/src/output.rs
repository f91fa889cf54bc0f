//! The path file (`actual-morph/path`, version 1): a solved or baseline path.
//!
//! ```json
//! {"format": "actual-morph/path", "version": 1,
//!  "frames": [[[x, y], …], …],          // 3D: "dim": 3, [[[x, y, z], …], …] and
//!                                          //     "directors": [[[dx, dy, dz], …], …]
//!  "energy": U, "step_energy": [U¹, …],
//!  "report": {…}, "metrics": {…}}
//! ```
//!
//! `frames` holds every frame (key k at frame k·steps), `energy` is U = Σᵢ Uⁱ in the
//! paper's Eq. 8 convention (no ½), `step_energy` the n_frames − 1 per-step energies,
//! `report` the [`SolveReport`](crate::solve::SolveReport) as serde writes it, and the
//! optional `metrics` object is copied in as given. Floats are written in their shortest
//! round-tripping form. serde_json writes a non-finite float as `null`; a valid solution
//! has none, and [`parse_path_json`] rejects `null` numbers.

use serde::de::{Deserializer, IgnoredAny};
use serde::ser::{SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};

use crate::error::MorphError;
use crate::path::Path;
use crate::problem::{
    capped_seq, check_header, json_error, Nodes, NodesSer, MAX_FRAMES_TIMES_NODES, MAX_KEYS, MAX_STEPS,
};
use crate::solve::Solution;

/// The `format` value of a path file.
pub const PATH_FORMAT: &str = "actual-morph/path";
/// The only supported `version`.
pub const PATH_VERSION: u64 = 1;
/// Most frames a path file may hold: (MAX_KEYS − 1)·MAX_STEPS + 1.
pub const MAX_PATH_FRAMES: usize = (MAX_KEYS - 1) * MAX_STEPS + 1;

/// The path file of `solution` (compact JSON). `metrics`, when given, is inserted as-is
/// under `"metrics"`; otherwise the field is left out.
pub fn path_json(solution: &Solution, metrics: Option<&serde_json::Value>) -> String {
    #[derive(Serialize)]
    struct Out<'a> {
        format: &'static str,
        version: u64,
        #[serde(skip_serializing_if = "Option::is_none")]
        dim: Option<usize>,
        frames: FramesSer<'a>,
        #[serde(skip_serializing_if = "Option::is_none")]
        directors: Option<FramesSer<'a>>,
        energy: f64,
        step_energy: &'a [f64],
        report: &'a crate::solve::SolveReport,
        #[serde(skip_serializing_if = "Option::is_none")]
        metrics: Option<&'a serde_json::Value>,
    }
    let shell = solution.path.node_dofs() == 6;
    let out = Out {
        format: PATH_FORMAT,
        version: PATH_VERSION,
        dim: shell.then_some(3),
        frames: FramesSer(&solution.path, 0),
        directors: shell.then_some(FramesSer(&solution.path, 3)),
        energy: solution.energy,
        step_energy: &solution.step_energy,
        report: &solution.report,
        metrics,
    };
    serde_json::to_string(&out).expect("serialising numbers, strings and a JSON value cannot fail")
}

/// Read a path file back: the path, U and the per-step energies. `report` and `metrics`
/// are checked to be present / well-formed JSON but not interpreted.
///
/// Errors: `MalformedJson` (bad JSON or shape, no frames, `step_energy` not of length
/// n_frames − 1), `WrongFormat` (not `actual-morph/path` version 1), `NodeCountMismatch`
/// (frame `key` has a different node count from frame 0), `TooLarge` (more than
/// [`MAX_PATH_FRAMES`] frames, [`crate::problem::MAX_NODES`] nodes per frame or
/// [`MAX_FRAMES_TIMES_NODES`] in all).
pub fn parse_path_json(text: &str) -> Result<(Path, f64, Vec<f64>), MorphError> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Raw {
        #[allow(dead_code)]
        format: IgnoredAny,
        #[allow(dead_code)]
        version: IgnoredAny,
        #[serde(default)]
        dim: Option<u64>,
        #[serde(deserialize_with = "de_frames")]
        frames: Vec<Nodes>,
        #[serde(default, deserialize_with = "de_opt_frames")]
        directors: Option<Vec<Nodes>>,
        energy: f64,
        step_energy: Vec<f64>,
        #[allow(dead_code)]
        report: IgnoredAny,
        #[allow(dead_code)]
        #[serde(default)]
        metrics: Option<IgnoredAny>,
    }
    fn de_frames<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Nodes>, D::Error> {
        capped_seq(d, MAX_PATH_FRAMES, "frames")
    }
    fn de_opt_frames<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<Nodes>>, D::Error> {
        capped_seq(d, MAX_PATH_FRAMES, "frames").map(Some)
    }

    check_header(text, PATH_FORMAT)?;
    let raw: Raw = serde_json::from_str(text).map_err(json_error)?;
    let n_frames = raw.frames.len();
    if n_frames == 0 {
        return Err(MorphError::MalformedJson("the path has no frames".into()));
    }
    let n_nodes = raw.frames[0].0.len();
    if let Some(f) = raw.frames.iter().position(|fr| fr.0.len() != n_nodes) {
        return Err(MorphError::NodeCountMismatch { key: f, expected: n_nodes, found: raw.frames[f].0.len() });
    }
    if n_frames.saturating_mul(n_nodes) > MAX_FRAMES_TIMES_NODES {
        return Err(MorphError::TooLarge(format!(
            "{n_frames} frames × {n_nodes} nodes exceeds the limit {MAX_FRAMES_TIMES_NODES}"
        )));
    }
    if raw.step_energy.len() != n_frames - 1 {
        return Err(MorphError::MalformedJson(format!(
            "step_energy has {} entries, expected n_frames − 1 = {}",
            raw.step_energy.len(),
            n_frames - 1
        )));
    }
    let coords: Vec<f64> = match (raw.dim.unwrap_or(2), &raw.directors) {
        (2, None) => raw.frames.iter().enumerate().map(|(f, fr)| fr.flat(2, &format!("frame {f}"))).try_fold(
            Vec::new(),
            |mut acc, v| {
                acc.extend(v?);
                Ok::<_, MorphError>(acc)
            },
        )?,
        (3, Some(dirs)) => {
            if dirs.len() != n_frames || dirs.iter().any(|d| d.0.len() != n_nodes) {
                return Err(MorphError::MalformedJson("directors must have the frames' shape".into()));
            }
            let mut out = Vec::with_capacity(6 * n_nodes * n_frames);
            for (f, (fr, d)) in raw.frames.iter().zip(dirs).enumerate() {
                let (p, d) = (fr.flat(3, &format!("frame {f}"))?, d.flat(3, &format!("the directors of frame {f}"))?);
                out.extend(p.chunks_exact(3).zip(d.chunks_exact(3)).flat_map(|(a, b)| [a, b].concat()));
            }
            out
        }
        (d, _) => {
            return Err(MorphError::MalformedJson(format!(
                "dim {d} with{} directors: a path is 2D without directors or 3D with them",
                if raw.directors.is_some() { "" } else { "out" }
            )))
        }
    };
    let (energy, step_energy) = (raw.energy, raw.step_energy);
    Ok((Path { n_nodes, n_frames, coords }, energy, step_energy))
}

/// Serialise a path's frames as `[[[x, y], …], …]` (3D: `[[[x, y, z], …], …]` of the
/// positions, or with offset 3 of the directors) without copying; never panics on an
/// inconsistent `Path` (missing coordinates give shorter frames).
struct FramesSer<'a>(&'a Path, usize);

impl Serialize for FramesSer<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let p = self.0;
        let nd = if p.node_dofs() == 6 { 6 } else { 2 };
        let m = nd * p.n_nodes;
        let mut seq = s.serialize_seq(Some(p.n_frames))?;
        for f in 0..p.n_frames {
            let start = (f * m).min(p.coords.len());
            let end = (start + m).min(p.coords.len());
            let data = &p.coords[start..end];
            match nd {
                6 => seq.serialize_element(&NodesSer { data, stride: 6, off: self.1, n: 3 })?,
                _ => seq.serialize_element(&NodesSer::plane(data))?,
            }
        }
        seq.end()
    }
}
