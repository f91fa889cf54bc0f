// The wasm core on the page's main thread, for the detail computations (building the
// elevation maps, a frame's outline, locating and placing image-grid points). They are
// cheap next to a solve (build 10–100 ms once per key set, a frame's outline < 1 ms), so
// running them here keeps scrubbing free of worker round trips. Loaded on first use.
import type * as core from '../pkg/morph_core.js';
import { SolverError, coreError, type Code } from '../session/errors';

export { loadCore, type Core } from '../session/wasm';
export type { Anchors, Detail, Polylines } from '../pkg/morph_core.js';

/** A named error of the core or of the SVG import (`code`, and where known `key`, `position`): the one error type. */
export class DetailError extends SolverError {
  constructor(message: string, code: Code, key?: number, position?: number) {
    super(message, code, { ...(key !== undefined ? { key } : {}), ...(position !== undefined ? { position } : {}) });
  }
}

/** Whatever the core threw, normalised (the core throws Errors with `code`). */
export function detailError(e: unknown): SolverError {
  return coreError(e);
}

/** Rings as arrays of points (world units, y up). */
export type Rings = Float64Array[];

/** Polylines → one Float64Array (x, y, …) per ring; frees the wasm object. */
export function rings(p: core.Polylines): Rings {
  try {
    const pts = p.points();
    const sizes = p.ringSizes();
    const out: Rings = [];
    let at = 0;
    for (const s of sizes) {
      out.push(pts.subarray(2 * at, 2 * (at + s)));
      at += s;
    }
    return out;
  } finally {
    p.free();
  }
}
