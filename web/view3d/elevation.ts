// The elevation maps of every key's fine surface over the shell patches (the core's
// `buildSurfaceDetail`), with a note for the panel, or why they could not be built.
import { keyFlat, nNodes, type Problem3 } from './problem3';
import * as S from './surface';

/** Built maps (or none, with the reason in `note`; `banner` when the user should see it). */
export interface ElevationMaps {
  model: S.SurfaceDetail | null;
  tris: Uint32Array | null;
  note: string;
  banner?: string;
  /** Time to build, ms. */
  ms?: number;
}

/**
 * The elevation maps of the loaded surfaces over the problem's keys: the file's directors,
 * or none (the core then takes the default directors, the nodal normals, which is the
 * direction the solver's default directors have too).
 */
export function elevationMaps(problem: Problem3, surfaces: (S.Mesh3 | null)[], names: string[]): ElevationMaps {
  const none = (note: string): ElevationMaps => ({ model: null, tris: null, note });
  const nk = problem.keys.length;
  if (surfaces.length !== nk || surfaces.some((x) => !x))
    return none('No fine surface for every key: the coarse shell patches are shown shaded.');
  const n = nNodes(problem) * 3;
  const kp = new Float64Array(nk * n);
  for (let k = 0; k < nk; k++) kp.set(keyFlat(problem, k), k * n);
  const kd = problem.directors ? Float64Array.from(problem.directors.flat(2)) : new Float64Array(0);
  const t0 = performance.now();
  try {
    const model = S.buildDetail(Uint32Array.from(problem.quads.flat()), kp, kd, nk, surfaces as S.Mesh3[], DETAIL_RESOLUTION);
    const ms = performance.now() - t0;
    const missed = Array.from({ length: nk }, (_, k) => model.keyMissed(k).reduce((a, b) => a + b, 0));
    const note =
      `Fine surfaces: ${names.join(', ')}; elevation maps at resolution ${model.resolution} (built in ${ms.toFixed(0)} ms)` +
      (missed.some((m) => m > 0) ? `; grid vertices that missed the fine surface, per key: ${missed.join(', ')}.` : '.');
    return { model, tris: model.triangles(), note, ms };
  } catch (e) {
    // The path is good; only the fine surfaces do not fit this mesh (e.g. a picked mesh
    // that covers part of them): say why and show the coarse patches.
    const msg = `The fine surfaces could not be mapped onto this mesh: ${S.errorText(e)}. Showing the coarse shell patches.`;
    return { ...none(msg), banner: msg };
  }
}
/** Samples per patch side of the rebuilt surface. */
export const DETAIL_RESOLUTION = 16;
