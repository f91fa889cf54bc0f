//! Detailed shapes on coarse meshes (§2.2, §3.1, §3.4): elevation maps and the
//! point-to-point correspondence. Nothing here knows about solvers: it needs a mesh, its
//! key configurations (and, to rebuild frames, any configuration such as a solved path's
//! frame) and one outline per key.
//!
//! # Outlines
//!
//! A key shape's true boundary is an [`Outline`]: one or more closed polylines, from SVG
//! path data ([`parse_svg_path`], [`Outline::from_svg`]; every command, curves flattened
//! by [`Flatten`]) or given as points. Malformed path data is
//! [`MorphError::MalformedSvgPath`] with the byte position; an outline with no ring is
//! `EmptyOutline`; a ring with non-finite points, fewer than 3 distinct points or zero
//! area is `DegenerateOutline`.
//!
//! # The 2D elevation map
//!
//! The mesh boundary is the same on every key: [`Boundary`] lists its edges (the bilinear
//! element's edge is a straight segment in 2D) chained into loops. Each edge is sampled at
//! ξⱼ = −1 + 2j/n, j = 0..=n, with n = [`DetailOptions::resolution`] equal on every key
//! (both ends included, so the two edges at a node each have a sample there, with their
//! own normals). From each sample point p a ray is cast along the edge's outward unit
//! normal ν (right of a → b) and backwards, and the elevation is the signed distance s of
//! the crossing with the outline, p + sν on the outline, positive outside the mesh.
//!
//! Robustness rules:
//!
//! - **Reach.** The search is bounded by the element's *depth* h = (area of the edge's
//!   quad) / (edge length): s ∈ [−`reach_in`·h, `reach_out`·h], defaults 0.5 h inwards
//!   (a ray cannot cross the midline of a one-element-thick limb and pick up the far
//!   side) and 1.0 h outwards.
//! - **Which crossing.** First the sample point is classified as inside or outside the
//!   shape (even–odd count of the outline's crossings along the outward normal ray to
//!   infinity, each segment counted once, vertices on the ray's line by the half-plane
//!   rule). From a point *inside* the shape the elevation is the nearest crossing outwards
//!   (where the normal line leaves the shape); from a point *outside*, the nearest crossing
//!   inwards (where it enters), so s has the sign of the side the outline is on. Where the
//!   outline crosses the normal line several times (wiggles finer than the mesh, another
//!   limb passing close by, as an arm hanging beside a dented torso) this takes the first
//!   boundary of the region the sample point is in, not merely the nearest curve. Overhangs
//!   that fold back over the same normal are cut off at that first layer; refine the mesh
//!   there.
//! - **Misses.** A sample with no crossing within reach is flagged
//!   ([`ElevationMap::missed`]) and its value interpolated linearly, in arc length along
//!   the boundary loop, between the nearest hits on either side. More than
//!   `max_miss_fraction` (default 25 %) of all samples missing, or a whole boundary loop
//!   missing (e.g. a hole of the mesh the shape does not have), is
//!   [`MorphError::OutlineNotCovered`].
//! - **Coverage.** Every outline vertex must lie in some edge's strip (its projection on
//!   the edge's line inside the edge, s within the reach) or outside the mesh within the
//!   outward reach of a boundary node (the wedge at a convex corner); otherwise
//!   `OutlineNotCovered` names how many vertices are uncovered and gives one: the outline
//!   has detail the mesh cannot carry (an outline not enclosed by the mesh, bigger than
//!   it, or deep inside it).
//! - **Smoothing** (optional, default off): `smoothing` passes of the [¼, ½, ¼] filter
//!   along each loop, applied after filling misses. With smoothing the keys are no longer
//!   reproduced exactly.
//!
//! # Rebuilding a frame
//!
//! A frame's outline is [`rebuild`]: for every loop, every edge of the frame's own
//! configuration and every ξⱼ, the edge point plus the elevation along *that frame's*
//! edge normal. Frame f of a path through K keys with `steps` frames per segment lies in
//! segment k = ⌊f / steps⌋ at t = (f mod steps)/steps ([`frame_blend`]), and its
//! elevations are (1 − t)·map_k + t·map_(k+1) ([`DetailModel::blend`]). At a key the
//! rebuilt points are exactly the ray hits, so they lie on the input outline; the input
//! outline lies within the sampling error of the rebuilt polyline (chords between samples
//! one edge length / n apart, and the chord bridging a convex corner).
//!
//! Corners: at a mesh node the rebuilt ring runs from the end sample of one edge to the
//! start sample of the next, each moved along its own edge's normal. Outside a convex
//! corner (both elevations > 0) that chord cuts the corner by at most e·(1 − cos(φ/2))
//! for a turn φ; where the elevations have the other sign for the turn (the outline inside
//! a convex corner, or outside a concave one) the two end rays cross and the ring makes a
//! small local loop. Put mesh nodes on or near the outline at sharp features, as the
//! paper's characteristic points are; the tests do.
//!
//! # Correspondence
//!
//! A point of a key shape is an [`Anchor`]: inside the mesh, (element, ξ, η) by
//! [`invert_bilinear`] (Newton with a fallback); outside it, (boundary edge, ξ, elevation
//! fraction) in the strip between an edge and the outline, or the corner wedge between two
//! edges' end samples. [`DetailModel::place`] maps an anchor to any configuration with any
//! elevations, so a point follows the mesh inside and rides on the blended elevation
//! outside. At its own key an anchor maps back to the point (to round-off). Points inside
//! the mesh are always `Inside`, even where the outline runs inside the mesh (negative
//! elevation); points outside both the mesh and the rebuilt strip are not located.

pub mod boundary;
pub mod correspond;
pub mod elevation;
mod grid;
pub mod outline;
pub mod svg;

pub use boundary::{Boundary, EdgeGeometry};
pub use correspond::{invert_bilinear, Anchor};
pub use elevation::{elevation_at, rebuild, sample_xi, ElevationMap};
pub use outline::{Outline, MAX_OUTLINE_POINTS};
pub use svg::{parse_svg_path, Flatten};

use crate::error::MorphError;
use crate::mesh::Mesh;
use crate::path::Path;
use crate::problem::{validate_config, validate_mesh, Problem};
use correspond::Locator;

/// Most intervals per boundary edge.
pub const MAX_RESOLUTION: usize = 4096;
/// Most smoothing passes.
pub const MAX_SMOOTHING: usize = 1000;

/// How elevation maps are sampled (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetailOptions {
    /// Intervals per boundary edge, equal on every key (1..=[`MAX_RESOLUTION`]); default 16.
    pub resolution: usize,
    /// Inward reach as a fraction of the element depth (≥ 0); default 0.5.
    pub reach_in: f64,
    /// Outward reach as a fraction of the element depth (> 0); default 1.0.
    pub reach_out: f64,
    /// Largest fraction of samples that may miss (0..=1); default 0.25.
    pub max_miss_fraction: f64,
    /// Passes of [¼, ½, ¼] smoothing along the loops (≤ [`MAX_SMOOTHING`]); default 0.
    pub smoothing: usize,
}

impl Default for DetailOptions {
    fn default() -> Self {
        DetailOptions { resolution: 16, reach_in: 0.5, reach_out: 1.0, max_miss_fraction: 0.25, smoothing: 0 }
    }
}

impl DetailOptions {
    /// `BadOption` for values outside the documented ranges.
    pub fn check(&self) -> Result<(), MorphError> {
        let bad = |m: String| Err(MorphError::BadOption(m));
        if self.resolution == 0 || self.resolution > MAX_RESOLUTION {
            return bad(format!("resolution must be 1..={MAX_RESOLUTION}, got {}", self.resolution));
        }
        if !(self.reach_in.is_finite() && self.reach_in >= 0.0) {
            return bad(format!("reach_in must be ≥ 0, got {}", self.reach_in));
        }
        if !(self.reach_out.is_finite() && self.reach_out > 0.0) {
            return bad(format!("reach_out must be > 0, got {}", self.reach_out));
        }
        if !(0.0..=1.0).contains(&self.max_miss_fraction) {
            return bad(format!("max_miss_fraction must be in [0, 1], got {}", self.max_miss_fraction));
        }
        if self.smoothing > MAX_SMOOTHING {
            return bad(format!("smoothing must be ≤ {MAX_SMOOTHING}, got {}", self.smoothing));
        }
        Ok(())
    }
}

/// Which key segment and blend weight frame `frame` of a path through `n_keys` keys with
/// `n_frames` frames belongs to: (k, t) with the frame at (1 − t)·key k + t·key k+1, key k
/// at frame k·steps, steps = (n_frames − 1)/(n_keys − 1). The last frame is (K − 2, 1).
/// `TooFewKeys` below 2 keys, `KeyCountMismatch` when `n_frames` is not (n_keys − 1)·steps
/// + 1 for some steps ≥ 1, `BadOption` for a frame out of range.
pub fn frame_blend(n_keys: usize, n_frames: usize, frame: usize) -> Result<(usize, f64), MorphError> {
    if n_keys < 2 {
        return Err(MorphError::TooFewKeys(n_keys));
    }
    let segs = n_keys - 1;
    if n_frames < n_keys || !(n_frames - 1).is_multiple_of(segs) {
        let steps = ((n_frames.saturating_sub(1)) / segs).max(1);
        return Err(MorphError::KeyCountMismatch {
            what: format!("frames in a path through {n_keys} keys (need (keys − 1)·steps + 1)"),
            expected: segs * steps + 1,
            found: n_frames,
        });
    }
    if frame >= n_frames {
        return Err(MorphError::BadOption(format!("frame {frame} is out of range (the path has {n_frames})")));
    }
    let steps = (n_frames - 1) / segs;
    let k = (frame / steps).min(segs - 1);
    Ok((k, (frame - k * steps) as f64 / steps as f64))
}

/// A mesh with its keys, one elevation map per key, and what is needed to locate points
/// on each key. Build it once per set of outlines; rebuilding frames and mapping points
/// is then cheap.
pub struct DetailModel {
    mesh: Mesh,
    boundary: Boundary,
    keys: Vec<Vec<f64>>,
    options: DetailOptions,
    maps: Vec<ElevationMap>,
    locators: Vec<Locator>,
}

impl DetailModel {
    /// Validate and compute the elevation maps. Errors, in order: `BadOption` (options),
    /// the mesh checks of [`validate_mesh`], `TooFewKeys` (no key), `KeyCountMismatch`
    /// (outlines ≠ keys), each key's [`validate_config`] errors (`NodeCountMismatch`,
    /// `ClockwiseQuad`, …), then per key `EmptyOutline`/`DegenerateOutline` (outlines built
    /// without [`Outline::new`]) and `OutlineNotCovered`, with the key set.
    pub fn new(
        mesh: &Mesh,
        keys: &[Vec<f64>],
        outlines: &[Outline],
        options: &DetailOptions,
    ) -> Result<DetailModel, MorphError> {
        options.check()?;
        validate_mesh(mesh)?;
        if keys.is_empty() {
            return Err(MorphError::TooFewKeys(0));
        }
        if outlines.len() != keys.len() {
            return Err(MorphError::KeyCountMismatch {
                what: "outlines".into(),
                expected: keys.len(),
                found: outlines.len(),
            });
        }
        for (k, x) in keys.iter().enumerate() {
            validate_config(mesh, x, k)?;
        }
        let boundary = Boundary::new(mesh, &keys[0]);
        let mut maps = Vec::with_capacity(keys.len());
        let mut locators = Vec::with_capacity(keys.len());
        for (k, (x, outline)) in keys.iter().zip(outlines).enumerate() {
            // Re-validate (an Outline's field is public) and put the key into the errors.
            let outline = Outline::new(outline.rings.clone()).map_err(|e| with_key(e, k))?;
            let map = elevation::compute(mesh, &boundary, x, &outline, options, k)?;
            let reach = elevation::strip_reach(mesh, &boundary, x, options);
            locators.push(Locator::new(mesh, &boundary, x, &reach));
            maps.push(map);
        }
        Ok(DetailModel { mesh: mesh.clone(), boundary, keys: keys.to_vec(), options: *options, maps, locators })
    }

    /// [`DetailModel::new`] on a problem's mesh and keys.
    pub fn for_problem(problem: &Problem, outlines: &[Outline], options: &DetailOptions) -> Result<Self, MorphError> {
        DetailModel::new(&problem.mesh, &problem.keys, outlines, options)
    }

    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    pub fn boundary(&self) -> &Boundary {
        &self.boundary
    }

    pub fn options(&self) -> &DetailOptions {
        &self.options
    }

    pub fn n_keys(&self) -> usize {
        self.keys.len()
    }

    /// Key `k`'s configuration.
    pub fn key(&self, k: usize) -> &[f64] {
        &self.keys[k]
    }

    /// Key `k`'s elevation map.
    pub fn elevation_map(&self, k: usize) -> &ElevationMap {
        &self.maps[k]
    }

    /// Elevation values per configuration: boundary edges × (resolution + 1).
    pub fn n_values(&self) -> usize {
        self.boundary.len() * (self.options.resolution + 1)
    }

    fn check_key(&self, k: usize) -> Result<(), MorphError> {
        if k >= self.keys.len() {
            return Err(MorphError::BadOption(format!("key {k} is out of range (there are {})", self.keys.len())));
        }
        Ok(())
    }

    /// Elevations blended in key segment `segment` (keys `segment`, `segment + 1`) at
    /// t ∈ [0, 1]: (1 − t)·map_k + t·map_(k+1). With a single key, segment 0 is that key.
    pub fn blend(&self, segment: usize, t: f64) -> Result<Vec<f64>, MorphError> {
        let maps: Vec<&[f64]> = self.maps.iter().map(|m| &m.values[..]).collect();
        blend_keys(&maps, segment, t)
    }

    /// Elevations of frame `frame` of a path with `n_frames` frames ([`frame_blend`]).
    pub fn frame_elevations(&self, n_frames: usize, frame: usize) -> Result<Vec<f64>, MorphError> {
        let (k, t) = frame_blend(self.keys.len(), n_frames, frame)?;
        self.blend(k, t)
    }

    fn check_config(&self, x: &[f64], what: &str) -> Result<(), MorphError> {
        if x.len() != 2 * self.mesh.n_nodes {
            return Err(MorphError::LengthMismatch {
                what: what.into(),
                expected: 2 * self.mesh.n_nodes,
                found: x.len(),
            });
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(MorphError::BadOption(format!("{what}: node {} has a non-finite coordinate", i / 2)));
        }
        Ok(())
    }

    fn check_values(&self, v: &[f64]) -> Result<(), MorphError> {
        if v.len() != self.n_values() {
            return Err(MorphError::LengthMismatch {
                what: "elevations".into(),
                expected: self.n_values(),
                found: v.len(),
            });
        }
        if v.iter().any(|e| !e.is_finite()) {
            return Err(MorphError::BadOption("elevations must be finite".into()));
        }
        Ok(())
    }

    /// The outline of configuration `x` with elevations `values` ([`rebuild`]): one ring
    /// per boundary loop, (resolution + 1) points per edge.
    pub fn outline(&self, x: &[f64], values: &[f64]) -> Result<Vec<Vec<[f64; 2]>>, MorphError> {
        self.check_config(x, "configuration")?;
        self.check_values(values)?;
        Ok(rebuild(&self.boundary, x, self.options.resolution, values))
    }

    /// The outline of frame `frame` of `path` (whose keys are this model's keys).
    pub fn frame_outline(&self, path: &Path, frame: usize) -> Result<Vec<Vec<[f64; 2]>>, MorphError> {
        if path.n_nodes != self.mesh.n_nodes {
            return Err(MorphError::NodeCountMismatch { key: 0, expected: self.mesh.n_nodes, found: path.n_nodes });
        }
        let values = self.frame_elevations(path.n_frames, frame)?;
        self.outline(path.frame(frame), &values)
    }

    /// Locate point `p` of key `key`'s shape (see [`Anchor`]); `None` outside both the
    /// mesh and the rebuilt strip.
    pub fn locate(&self, key: usize, p: [f64; 2]) -> Result<Option<Anchor>, MorphError> {
        self.check_key(key)?;
        Ok(correspond::locate(
            &self.mesh,
            &self.boundary,
            &self.locators[key],
            &self.keys[key],
            self.options.resolution,
            &self.maps[key].values,
            p,
        ))
    }

    /// [`DetailModel::locate`] for many points (`x, y` pairs).
    pub fn locate_all(&self, key: usize, points: &[f64]) -> Result<Vec<Option<Anchor>>, MorphError> {
        self.check_key(key)?;
        if !points.len().is_multiple_of(2) {
            return Err(MorphError::LengthMismatch {
                what: "points".into(),
                expected: points.len() + 1,
                found: points.len(),
            });
        }
        points.chunks_exact(2).map(|c| self.locate(key, [c[0], c[1]])).collect()
    }

    /// Where `anchor` lies in configuration `x` with elevations `values` (e.g. a frame and
    /// [`DetailModel::frame_elevations`]).
    pub fn place(&self, anchor: &Anchor, x: &[f64], values: &[f64]) -> Result<[f64; 2], MorphError> {
        self.check_config(x, "configuration")?;
        self.check_values(values)?;
        self.check_anchor(anchor)?;
        Ok(correspond::place(&self.mesh, &self.boundary, x, self.options.resolution, values, anchor))
    }

    /// [`DetailModel::place`] for many anchors; `None` gives `None`.
    pub fn place_all(
        &self,
        anchors: &[Option<Anchor>],
        x: &[f64],
        values: &[f64],
    ) -> Result<Vec<Option<[f64; 2]>>, MorphError> {
        self.check_config(x, "configuration")?;
        self.check_values(values)?;
        anchors
            .iter()
            .map(|a| match a {
                None => Ok(None),
                Some(a) => {
                    self.check_anchor(a)?;
                    Ok(Some(correspond::place(&self.mesh, &self.boundary, x, self.options.resolution, values, a)))
                }
            })
            .collect()
    }

    fn check_anchor(&self, a: &Anchor) -> Result<(), MorphError> {
        let ok = match *a {
            Anchor::Inside { element, xi, eta } => element < self.mesh.quads.len() && xi.is_finite() && eta.is_finite(),
            Anchor::Strip { edge, xi, fraction } => {
                edge < self.boundary.len() && xi.is_finite() && fraction.is_finite()
            }
            Anchor::Corner { edge, theta, fraction } => {
                edge < self.boundary.len() && theta.is_finite() && fraction.is_finite()
            }
        };
        if ok {
            Ok(())
        } else {
            Err(MorphError::BadOption(format!("anchor {a:?} does not belong to this mesh")))
        }
    }
}

/// Put key `k` into an outline error.
fn with_key(e: MorphError, k: usize) -> MorphError {
    match e {
        MorphError::EmptyOutline { .. } => MorphError::EmptyOutline { key: Some(k) },
        MorphError::DegenerateOutline { ring, reason, .. } => {
            MorphError::DegenerateOutline { key: Some(k), ring, reason }
        }
        e => e,
    }
}

/// Elevation maps (one per key) blended in key segment `segment` at t ∈ [0, 1]:
/// (1 − t)·map_k + t·map_(k+1); with a single key, segment 0 is that key. `BadOption` for
/// t or the segment out of range. Shared by the 2D and the 3D ([`crate::surface`]) maps.
pub(crate) fn blend_keys(maps: &[&[f64]], segment: usize, t: f64) -> Result<Vec<f64>, MorphError> {
    if !(0.0..=1.0).contains(&t) {
        return Err(MorphError::BadOption(format!("blend weight t must be in [0, 1], got {t}")));
    }
    if maps.len() == 1 && segment == 0 {
        return Ok(maps[0].to_vec());
    }
    if segment >= maps.len().saturating_sub(1) {
        return Err(MorphError::BadOption(format!("key segment {segment} is out of range ({} keys)", maps.len())));
    }
    let (a, b) = (maps[segment], maps[segment + 1]);
    Ok(a.iter().zip(b).map(|(u, v)| (1.0 - t) * u + t * v).collect())
}
