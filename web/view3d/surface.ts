// The core's fine-surface API (crates/morph-wasm/src/surface.rs) on the page's own wasm instance:
// building the elevation maps over the shell patches and rebuilding the detailed surface
// of a frame. Surface files are parsed in the solver worker (`SolverClient.parseSurface`),
// so that a hostile file cannot freeze the page. The math is the core's; this file only
// loads the module and converts arrays.
import type * as core from '../pkg/morph_core.js';
import { loadCore as load, type Core } from '../session/wasm';

export { errorText } from '../session/errors';

export type SurfaceFormat = 'obj' | 'ply' | 'gltf' | 'glb';

/** The core's elevation maps over a shell mesh (`triangles()`, `surfaceAt(…)`, `keyMissed(k)`, `resolution`). */
export type SurfaceDetail = core.SurfaceDetail;

/** A fine surface as plain arrays (positions x, y, z per vertex; three indices per triangle). */
export interface Mesh3 {
  positions: Float64Array;
  triangles: Uint32Array;
}

let wasm: Core | null = null;

/** Load the page's wasm instance (once, shared with the detail morphs). */
export async function loadCore(): Promise<Core> {
  wasm = await load();
  return wasm;
}

export function formatOf(name: string): SurfaceFormat | null {
  const m = /\.(obj|ply|gltf|glb)$/i.exec(name);
  return m ? (m[1]!.toLowerCase() as SurfaceFormat) : null;
}

/**
 * The elevation maps of every key's fine surface over the shell patches. `keyPositions`
 * and `keyDirectors` are nKeys × nNodes × 3.
 */
export function buildDetail(
  quads: Uint32Array,
  keyPositions: Float64Array,
  keyDirectors: Float64Array,
  nKeys: number,
  surfaces: Mesh3[],
  resolution: number,
): SurfaceDetail {
  let nv = 0;
  let nt = 0;
  for (const s of surfaces) {
    nv += s.positions.length;
    nt += s.triangles.length;
  }
  const pos = new Float64Array(nv);
  const tri = new Uint32Array(nt);
  const vc = new Uint32Array(surfaces.length);
  const tc = new Uint32Array(surfaces.length);
  let o = 0;
  let p = 0;
  surfaces.forEach((s, i) => {
    pos.set(s.positions, o);
    tri.set(s.triangles, p);
    o += s.positions.length;
    p += s.triangles.length;
    vc[i] = s.positions.length / 3;
    tc[i] = s.triangles.length / 3;
  });
  if (!wasm) throw new Error('the wasm core is not loaded (loadCore first)');
  return wasm.buildSurfaceDetail(quads, keyPositions, keyDirectors, nKeys, pos, vc, tri, tc, resolution);
}

/** Segment and t of frame f with `steps` per key segment (last frame: last segment, t = 1). */
export function segmentOf(f: number, steps: number, nFrames: number): { segment: number; t: number } {
  if (f >= nFrames - 1) return { segment: Math.max(0, Math.round((nFrames - 1) / steps) - 1), t: 1 };
  return { segment: Math.floor(f / steps), t: (f % steps) / steps };
}
