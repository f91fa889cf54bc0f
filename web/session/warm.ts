// Warm starts: a start path for a new solve made from the path on screen, when that path
// fits (same mesh, same number of keys). Pure functions over arrays; the core sets the
// start's key frames and pinned nodes to the new problem's and blends a moved key's change
// into its segments (morph-core `solve::ladder::given_start`).
import type { Problem } from '../solver/problem';

/** The path a warm start is made from: its frames, the problem it solves and its quads. */
export interface WarmSource {
  frames: Float64Array;
  nFrames: number;
  nNodes: number;
  problem: Problem;
}

/** True when both problems have the same quads (same node indices in the same order). */
export function sameQuads(a: readonly (readonly number[])[], b: readonly (readonly number[])[]): boolean {
  return a.length === b.length && a.every((q, i) => q.length === b[i]!.length && q.every((n, j) => b[i]![j] === n));
}

/**
 * A 2D warm start for `problem` at `steps` per segment from `s`, if `s` has the same mesh
 * (quads and node count), the same number of keys and a step count that is a multiple of
 * `steps` (every stride-th frame is taken); else undefined. The keys' changes since that
 * path (a drag) are left to the core, which blends them linearly in time into each
 * segment's frames.
 */
export function warmStart(s: WarmSource, problem: Problem, steps: number): Float64Array | undefined {
  const nk = problem.keys.length;
  const nNodes = problem.keys[0]?.length ?? 0;
  const shownSteps = (s.nFrames - 1) / (nk - 1);
  if (s.problem.keys.length !== nk || s.nNodes !== nNodes || !Number.isInteger(shownSteps) || steps < 1 || shownSteps % steps !== 0)
    return undefined;
  if (!sameQuads(s.problem.quads, problem.quads)) return undefined;
  const m = 2 * nNodes;
  const stride = shownSteps / steps;
  const start = new Float64Array(((nk - 1) * steps + 1) * m);
  for (let f = 0; f <= (nk - 1) * steps; f++) start.set(s.frames.subarray(f * stride * m, (f * stride + 1) * m), f * m);
  return start;
}

/**
 * A shell warm start (six values per node and frame: position, director) at `steps` per
 * segment from a shell path of the same problem (`frames`, `directors`: nFrames × nNodes ×
 * 3) whose step count is a multiple of `steps`; else undefined.
 */
export function shellWarmStart(
  path: { frames: Float64Array; directors: Float64Array; nFrames: number; nNodes: number },
  nKeys: number,
  steps: number,
): Float64Array | undefined {
  const from = (path.nFrames - 1) / (nKeys - 1);
  const n = path.nNodes;
  if (!Number.isInteger(from) || steps < 1 || from % steps !== 0 || path.directors.length !== path.frames.length) return undefined;
  const stride = from / steps;
  const nf = (nKeys - 1) * steps + 1;
  const start = new Float64Array(nf * n * 6);
  for (let f = 0; f < nf; f++)
    for (let i = 0; i < n; i++) {
      const src = (f * stride * n + i) * 3;
      const dst = (f * n + i) * 6;
      start.set(path.frames.subarray(src, src + 3), dst);
      start.set(path.directors.subarray(src, src + 3), dst + 3);
    }
  return start;
}
