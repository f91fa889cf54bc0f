//! Fine triangle surfaces and 3D elevation maps over shell patches (§2.2, §3.1, §3.4,
//! §4.3–4.4): the 2D [`crate::detail`] idea carried to surfaces. A coarse quad shell mesh
//! (the same on every key) carries, per key, a mid-surface position x and a director d per
//! node; each key also has a fine [`TriSurface`] (a scan, a modelled mesh). The elevation
//! map stores, over a grid of sample points on every patch, the signed distance from the
//! patch to the fine surface; a frame is rebuilt from its (x, d) plus blended elevations.
//!
//! # Surfaces
//!
//! [`TriSurface`] is a triangle soup with shared vertices: `positions` (x, y, z per
//! vertex) and `triangles`. Readers ([`parse_surface`]): OBJ ([`parse_obj`]: `v`, `f`
//! with `i`, `i/t`, `i//n`, `i/t/n`, negative indices, polygons fan-triangulated), PLY
//! ([`parse_ply`]: ascii and binary, `vertex` x y z and the `face` index list) and glTF 2.0
//! ([`parse_gltf`] with embedded base64 buffers, [`parse_glb`]: `POSITION` and `indices`
//! of every triangle primitive of the first mesh, node transforms not applied). Errors:
//! `MalformedSurface` (with the line, or the byte offset in binary data),
//! `UnsupportedSurface` (a feature these readers do not have: external buffers, Draco,
//! quantised positions, other primitive modes, …) and `EmptySurface` (no triangle).
//! A [`Bvh`] answers line crossings and closest-point queries.
//!
//! # The 3D elevation map
//!
//! Every quad q is sampled on a (k+1)×(k+1) grid, ξᵢ = −1 + 2i/k, ηⱼ = −1 + 2j/k (k =
//! [`SurfaceOptions::resolution`], the same on every key). At a sample the patch point is
//! p = Σ Nₐ(ξ, η) xₐ and the normal is n = normalise(Σ Nₐ(ξ, η) dₐ), the interpolated
//! directors: on an edge shared by two quads both p and n depend only on the edge's two
//! nodes, so the samples there coincide. They are merged into one grid vertex
//! ([`PatchGrid`]; corners are the mesh nodes), each vertex carries one elevation, and
//! the rebuilt surface is one watertight-where-the-mesh-is triangle mesh with a topology
//! that is the same for every frame (two triangles per grid cell, counter-clockwise like
//! the quads).
//!
//! The elevation of a vertex is the signed s of a crossing of the line p + s·n with the
//! fine surface, positive on the director side:
//!
//! - **Reach.** Only crossings with |s| ≤ `reach`·h count, h the size of the vertex's
//!   owner patch (the mean of its four edge lengths in that key), default `reach` = 1.
//! - **Which crossing.** The nearest, smallest |s| (on a tie the positive one). Where the
//!   line crosses the surface more than once within reach (a fold, a thin part such as an
//!   ear with both sides in reach, an overhang) only that nearest layer is kept; such
//!   vertices are counted in [`SurfaceElevation::multiple`]. Refine the coarse mesh or
//!   lower `reach` where it matters.
//! - **Misses.** A vertex with no crossing within reach (or a zero interpolated director)
//!   is flagged in [`SurfaceElevation::missed`] and filled from its grid neighbours, front
//!   by front: each round, every missed vertex with filled or hit neighbours takes their
//!   mean. More than `max_miss_fraction` (default 25 %) of the vertices missing, or none
//!   hitting at all, is [`MorphError::SurfaceNotCovered`].
//! - **Coverage.** Every fine vertex must lie within reach of the coarse patch surface
//!   (distance to the nearest patch, with that patch's reach). If more than
//!   `max_uncovered_fraction` (default 2 %) do not, the key is `SurfaceNotCovered`: the
//!   fine surface has parts (a limb, a far-away copy, a different scale) the mesh does not
//!   carry.
//!
//! - **Open surfaces.** Elevations move points along the normal only, so at an open
//!   rim (the disk's, the vase's) the rebuilt surface ends where the coarse boundary
//!   edges end: a fine rim that runs outside the coarse boundary polygon (a circle around
//!   a 12-gon of chords) is cut to it, and rays from the coarse rim may just miss the fine
//!   rim (they are filled). Put coarse rim nodes on the fine rim, as the demos do.
//! - **Orientation.** The fine surface's triangle winding is not used; the sign of s
//!   comes from the directors alone.
//!
//! # Rebuilding and blending
//!
//! [`SurfaceModel::surface`] rebuilds any configuration (positions, directors) with any
//! elevations: vertex v at p + s·n from its owner patch. At a key with its own map every
//! vertex that hit lies on the fine surface; the fine surface lies within the sampling
//! error of the rebuilt mesh (cells one patch size / k across). Blending between keys k
//! and k + 1 is linear in t, (1 − t)·map_k + t·map_(k+1) ([`SurfaceModel::blend`]), as the
//! 2D [`crate::detail::DetailModel::blend`].

mod bvh;
mod grid;
mod io;
pub mod shapes;

pub use bvh::{closest_on_triangle, Bvh, Crossing};
pub use grid::{sample_coord, PatchGrid};
pub use io::{base64_encode, parse_glb, parse_gltf, parse_obj, parse_ply, parse_surface, write_obj, SurfaceFormat};

use crate::error::MorphError;

/// Most intervals per patch edge.
pub const MAX_SURFACE_RESOLUTION: usize = 256;
/// Most vertices or triangles of a fine surface.
pub const MAX_SURFACE_SIZE: usize = 20_000_000;
/// Largest surface file accepted by the readers, in bytes (256 MiB).
pub const MAX_SURFACE_BYTES: usize = 256 * 1024 * 1024;

/// A triangle surface: x, y, z per vertex and vertex indices per triangle.
#[derive(Clone, Debug, PartialEq)]
pub struct TriSurface {
    pub positions: Vec<f64>,
    pub triangles: Vec<[u32; 3]>,
}

impl TriSurface {
    /// Validate: `LengthMismatch` (positions not a multiple of 3), `MalformedSurface`
    /// (non-finite coordinate or index out of range), `EmptySurface`, `TooLarge`.
    pub fn new(positions: Vec<f64>, triangles: Vec<[u32; 3]>) -> Result<TriSurface, MorphError> {
        if !positions.len().is_multiple_of(3) {
            return Err(MorphError::LengthMismatch {
                what: "surface positions".into(),
                expected: positions.len() / 3 * 3,
                found: positions.len(),
            });
        }
        if triangles.is_empty() {
            return Err(MorphError::EmptySurface { key: None });
        }
        let n = positions.len() / 3;
        if n > MAX_SURFACE_SIZE || triangles.len() > MAX_SURFACE_SIZE {
            return Err(MorphError::TooLarge(format!(
                "surface with {n} vertices and {} triangles (at most {MAX_SURFACE_SIZE} each)",
                triangles.len()
            )));
        }
        let bad =
            |m: String| MorphError::MalformedSurface { format: String::new(), line: None, byte: None, message: m };
        if let Some(i) = positions.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!("vertex {} (0-based) has a non-finite coordinate", i / 3)));
        }
        if let Some((t, i)) =
            triangles.iter().enumerate().find_map(|(t, tri)| tri.iter().find(|&&i| i as usize >= n).map(|&i| (t, i)))
        {
            return Err(bad(format!("triangle {t} refers to vertex {i}, but there are only {n} (0-based)")));
        }
        Ok(TriSurface { positions, triangles })
    }

    pub fn n_vertices(&self) -> usize {
        self.positions.len() / 3
    }

    #[inline]
    pub fn vertex(&self, i: usize) -> [f64; 3] {
        [self.positions[3 * i], self.positions[3 * i + 1], self.positions[3 * i + 2]]
    }

    /// `[min x, min y, min z, max x, max y, max z]`.
    pub fn bbox(&self) -> [f64; 6] {
        let mut b =
            [f64::INFINITY, f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for p in self.positions.chunks_exact(3) {
            for k in 0..3 {
                b[k] = b[k].min(p[k]);
                b[k + 3] = b[k + 3].max(p[k]);
            }
        }
        b
    }

    /// The length of the bounding-box diagonal.
    pub fn diagonal(&self) -> f64 {
        let b = self.bbox();
        ((b[3] - b[0]).powi(2) + (b[4] - b[1]).powi(2) + (b[5] - b[2]).powi(2)).sqrt()
    }

    pub fn bvh(&self) -> Bvh {
        Bvh::new(&self.positions, &self.triangles)
    }
}

/// The largest distance from a vertex or triangle centroid of `a` to the surface `b`
/// (a one-sided, sampled Hausdorff distance).
pub fn one_sided_distance(a: &TriSurface, b: &Bvh) -> f64 {
    let mut worst: f64 = 0.0;
    let mut probe = |p: [f64; 3]| {
        if let Some((d, _, _)) = b.closest(p) {
            worst = worst.max(d);
        }
    };
    for i in 0..a.n_vertices() {
        probe(a.vertex(i));
    }
    for t in &a.triangles {
        let (p, q, r) = (a.vertex(t[0] as usize), a.vertex(t[1] as usize), a.vertex(t[2] as usize));
        probe(std::array::from_fn(|k| (p[k] + q[k] + r[k]) / 3.0));
    }
    worst
}

/// The symmetric Hausdorff distance between `a` and `b`, sampled at vertices and triangle
/// centroids of each.
pub fn hausdorff(a: &TriSurface, b: &TriSurface) -> f64 {
    one_sided_distance(a, &b.bvh()).max(one_sided_distance(b, &a.bvh()))
}

/// How elevation maps are sampled (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceOptions {
    /// Intervals per patch edge k (1..=[`MAX_SURFACE_RESOLUTION`]); default 16.
    pub resolution: usize,
    /// Search bound as a fraction of the patch size (> 0); default 1.
    pub reach: f64,
    /// Largest fraction of grid vertices that may miss (0..=1); default 0.25.
    pub max_miss_fraction: f64,
    /// Largest fraction of fine vertices that may lie beyond reach (0..=1); default 0.02.
    pub max_uncovered_fraction: f64,
}

impl Default for SurfaceOptions {
    fn default() -> Self {
        SurfaceOptions { resolution: 16, reach: 1.0, max_miss_fraction: 0.25, max_uncovered_fraction: 0.02 }
    }
}

impl SurfaceOptions {
    /// `BadOption` for values outside the documented ranges.
    pub fn check(&self) -> Result<(), MorphError> {
        let bad = |m: String| Err(MorphError::BadOption(m));
        if self.resolution == 0 || self.resolution > MAX_SURFACE_RESOLUTION {
            return bad(format!("resolution must be 1..={MAX_SURFACE_RESOLUTION}, got {}", self.resolution));
        }
        if !(self.reach.is_finite() && self.reach > 0.0) {
            return bad(format!("reach must be > 0, got {}", self.reach));
        }
        if !(0.0..=1.0).contains(&self.max_miss_fraction) {
            return bad(format!("max_miss_fraction must be in [0, 1], got {}", self.max_miss_fraction));
        }
        if !(0.0..=1.0).contains(&self.max_uncovered_fraction) {
            return bad(format!("max_uncovered_fraction must be in [0, 1], got {}", self.max_uncovered_fraction));
        }
        Ok(())
    }
}

/// One key's elevation map: a signed distance per grid vertex ([`PatchGrid`] numbering).
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceElevation {
    pub values: Vec<f64>,
    /// Vertices whose line found no crossing within reach (values filled from neighbours).
    pub missed: Vec<bool>,
    /// Vertices whose line crossed the fine surface more than once within reach (the
    /// nearest crossing was kept).
    pub multiple: usize,
    /// Fine vertices beyond the reach of every patch.
    pub uncovered: usize,
}

impl SurfaceElevation {
    pub fn n_missed(&self) -> usize {
        self.missed.iter().filter(|&&m| m).count()
    }
}

/// The coarse shell mesh with its keys (positions and directors), one fine surface and
/// one elevation map per key. Build once; rebuilding frames is then a pass over the grid.
#[derive(Clone, Debug)]
pub struct SurfaceModel {
    grid: PatchGrid,
    quads: Vec<[usize; 4]>,
    keys: Vec<(Vec<f64>, Vec<f64>)>,
    options: SurfaceOptions,
    maps: Vec<SurfaceElevation>,
}

fn check_config(n_nodes: usize, v: &[f64], what: &str, key: Option<usize>) -> Result<(), MorphError> {
    if v.len() != 3 * n_nodes {
        return Err(MorphError::LengthMismatch { what: what.into(), expected: 3 * n_nodes, found: v.len() });
    }
    if let Some(i) = v.iter().position(|c| !c.is_finite()) {
        return Err(match key {
            Some(key) => MorphError::NonFiniteCoordinate { key, node: i / 3 },
            None => MorphError::BadOption(format!("{what}: node {} has a non-finite coordinate", i / 3)),
        });
    }
    Ok(())
}

impl SurfaceModel {
    /// Validate and compute the maps. `positions[k]`, `directors[k]`: key k's x and d (x, y,
    /// z per node); `surfaces[k]`: its fine surface. Errors, in order: `BadOption`, the
    /// mesh checks of [`PatchGrid::new`], `TooFewKeys` (no key), `KeyCountMismatch`
    /// (directors or surfaces ≠ keys), per key `LengthMismatch`/`NonFiniteCoordinate`,
    /// then per key `EmptySurface` and `SurfaceNotCovered`.
    pub fn new(
        quads: &[[usize; 4]],
        positions: &[Vec<f64>],
        directors: &[Vec<f64>],
        surfaces: &[TriSurface],
        options: &SurfaceOptions,
    ) -> Result<SurfaceModel, MorphError> {
        options.check()?;
        if positions.is_empty() {
            return Err(MorphError::TooFewKeys(0));
        }
        let n_nodes = positions[0].len() / 3;
        let grid = PatchGrid::new(quads, n_nodes, options.resolution)?;
        for (what, n) in [("directors", directors.len()), ("surfaces", surfaces.len())] {
            if n != positions.len() {
                return Err(MorphError::KeyCountMismatch { what: what.into(), expected: positions.len(), found: n });
            }
        }
        for k in 0..positions.len() {
            check_config(n_nodes, &positions[k], &format!("key {k} positions"), Some(k))?;
            check_config(n_nodes, &directors[k], &format!("key {k} directors"), Some(k))?;
        }
        let mut maps = Vec::with_capacity(positions.len());
        for (k, s) in surfaces.iter().enumerate() {
            if s.triangles.is_empty() {
                return Err(MorphError::EmptySurface { key: Some(k) });
            }
            maps.push(compute(&grid, quads, &positions[k], &directors[k], s, options, k)?);
        }
        Ok(SurfaceModel {
            grid,
            quads: quads.to_vec(),
            keys: positions.iter().cloned().zip(directors.iter().cloned()).collect(),
            options: *options,
            maps,
        })
    }

    pub fn grid(&self) -> &PatchGrid {
        &self.grid
    }

    pub fn quads(&self) -> &[[usize; 4]] {
        &self.quads
    }

    pub fn options(&self) -> &SurfaceOptions {
        &self.options
    }

    pub fn n_keys(&self) -> usize {
        self.keys.len()
    }

    pub fn n_nodes(&self) -> usize {
        self.grid.n_nodes
    }

    /// Vertices of the rebuilt surface (elevation values per map).
    pub fn n_vertices(&self) -> usize {
        self.grid.n_vertices()
    }

    /// The rebuilt surface's triangles (the same for every frame).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.grid.triangles
    }

    /// Key `k`'s (positions, directors).
    pub fn key(&self, k: usize) -> (&[f64], &[f64]) {
        (&self.keys[k].0, &self.keys[k].1)
    }

    pub fn elevation_map(&self, k: usize) -> &SurfaceElevation {
        &self.maps[k]
    }

    /// Elevations blended in key segment `segment` at t ∈ [0, 1]: (1 − t)·map_k +
    /// t·map_(k+1). With a single key, segment 0 is that key. `BadOption` out of range.
    pub fn blend(&self, segment: usize, t: f64) -> Result<Vec<f64>, MorphError> {
        let maps: Vec<&[f64]> = self.maps.iter().map(|m| &m.values[..]).collect();
        crate::detail::blend_keys(&maps, segment, t)
    }

    /// The rebuilt vertex positions (x, y, z per grid vertex) of configuration (x, d)
    /// with elevations `values`.
    pub fn surface(&self, x: &[f64], d: &[f64], values: &[f64]) -> Result<Vec<f64>, MorphError> {
        check_config(self.grid.n_nodes, x, "positions", None)?;
        check_config(self.grid.n_nodes, d, "directors", None)?;
        if values.len() != self.n_vertices() {
            return Err(MorphError::LengthMismatch {
                what: "elevations".into(),
                expected: self.n_vertices(),
                found: values.len(),
            });
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(MorphError::BadOption("elevations must be finite".into()));
        }
        Ok(self.grid.rebuild(x, d, values))
    }

    /// [`SurfaceModel::surface`] with the elevations of [`SurfaceModel::blend`].
    pub fn surface_at(&self, x: &[f64], d: &[f64], segment: usize, t: f64) -> Result<Vec<f64>, MorphError> {
        let v = self.blend(segment, t)?;
        self.surface(x, d, &v)
    }

    /// Key `k` rebuilt from its own configuration and map, as a surface.
    pub fn key_surface(&self, k: usize) -> TriSurface {
        let (x, d) = self.key(k);
        TriSurface { positions: self.grid.rebuild(x, d, &self.maps[k].values), triangles: self.grid.triangles.clone() }
    }
}

/// Patch size per quad: the mean of its four edge lengths in configuration x.
fn patch_sizes(quads: &[[usize; 4]], x: &[f64]) -> Vec<f64> {
    let p = |a: usize| [x[3 * a], x[3 * a + 1], x[3 * a + 2]];
    quads
        .iter()
        .map(|q| {
            (0..4)
                .map(|e| {
                    let (a, b) = (p(q[e]), p(q[(e + 1) % 4]));
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
                })
                .sum::<f64>()
                / 4.0
        })
        .collect()
}

/// One key's map: rays, misses, coverage.
fn compute(
    grid: &PatchGrid,
    quads: &[[usize; 4]],
    x: &[f64],
    d: &[f64],
    surface: &TriSurface,
    opts: &SurfaceOptions,
    key: usize,
) -> Result<SurfaceElevation, MorphError> {
    let n = grid.n_vertices();
    let sizes = patch_sizes(quads, x);
    let bvh = surface.bvh();
    let mut values = vec![0.0; n];
    let mut missed = vec![false; n];
    let mut multiple = 0;
    let mut hits = Vec::new();
    for v in 0..n {
        let (p, nrm) = grid.frame(x, d, v);
        let r = opts.reach * sizes[grid.owner[v] as usize];
        if nrm == [0.0; 3] || r <= 0.0 {
            missed[v] = true;
            continue;
        }
        bvh.crossings(p, nrm, -r, r, &mut hits);
        let best = hits.iter().map(|c| c.s).min_by(|a, b| a.abs().total_cmp(&b.abs()).then(b.total_cmp(a)));
        match best {
            Some(s) => {
                values[v] = s;
                // Distinct crossings (a line through a shared fine edge is reported twice).
                let tol = 1e-9 * r;
                if hits.iter().any(|c| (c.s - s).abs() > tol) {
                    multiple += 1;
                }
            }
            None => missed[v] = true,
        }
    }
    let n_missed = missed.iter().filter(|&&m| m).count();
    if n_missed == n {
        return Err(MorphError::SurfaceNotCovered {
            key,
            reason: format!("no elevation ray of the {n} grid vertices meets the surface within reach"),
        });
    }
    if n_missed as f64 > opts.max_miss_fraction * n as f64 {
        return Err(MorphError::SurfaceNotCovered {
            key,
            reason: format!(
                "{n_missed} of {n} elevation rays miss the surface (more than {:.0} %)",
                100.0 * opts.max_miss_fraction
            ),
        });
    }
    fill_misses(grid, &mut values, &missed);

    // Coverage: fine vertices within reach of the (unelevated) patch surface.
    let patches = Bvh::new(&grid.rebuild(x, d, &vec![0.0; n]), &grid.triangles);
    let per_quad = 2 * grid.resolution * grid.resolution;
    let max_size = sizes.iter().cloned().fold(0.0, f64::max);
    let mut uncovered = 0;
    let mut example = None;
    for i in 0..surface.n_vertices() {
        let p = surface.vertex(i);
        let ok = match patches.closest_within(p, opts.reach * max_size * (1.0 + 1e-9)) {
            Some((dist, _, t)) => dist <= opts.reach * sizes[t as usize / per_quad] * (1.0 + 1e-9),
            None => false,
        };
        if !ok {
            uncovered += 1;
            example.get_or_insert((i, p));
        }
    }
    if uncovered as f64 > opts.max_uncovered_fraction * surface.n_vertices() as f64 {
        let (i, p) = example.unwrap_or((0, [0.0; 3]));
        return Err(MorphError::SurfaceNotCovered {
            key,
            reason: format!(
                "{uncovered} of {} surface vertices lie beyond the reach of every patch, e.g. vertex {i} at ({:.4}, {:.4}, {:.4})",
                surface.n_vertices(),
                p[0],
                p[1],
                p[2]
            ),
        });
    }
    Ok(SurfaceElevation { values, missed, multiple, uncovered })
}

/// Fill missed vertices front by front with the mean of their known neighbours.
fn fill_misses(grid: &PatchGrid, values: &mut [f64], missed: &[bool]) {
    let mut known: Vec<bool> = missed.iter().map(|m| !m).collect();
    let mut todo: Vec<usize> = (0..values.len()).filter(|&v| missed[v]).collect();
    while !todo.is_empty() {
        let mut next = Vec::new();
        let mut fixed = Vec::new();
        for &v in &todo {
            let (mut sum, mut cnt) = (0.0, 0usize);
            for &u in grid.neighbours(v) {
                if known[u as usize] {
                    sum += values[u as usize];
                    cnt += 1;
                }
            }
            if cnt > 0 {
                fixed.push((v, sum / cnt as f64));
            } else {
                next.push(v);
            }
        }
        if fixed.is_empty() {
            // A grid component with no hit at all (a separate piece of the mesh): leave 0.
            break;
        }
        for (v, s) in fixed {
            values[v] = s;
            known[v] = true;
        }
        todo = next;
    }
}
