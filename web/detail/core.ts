// The wasm core on the page's main thread, for the detail computations (building the
// elevation maps, a frame's outline, locating and placing image-grid points). They are
// cheap next to a solve (build 10–100 ms once per key set, a frame's outline < 1 ms), so
// running them here keeps scrubbing free of worker round trips. Loaded on first use.
import init, * as core from '../pkg/morph_core.js';
import wasmUrl from '../pkg/morph_core_bg.wasm?url';

export type Core = typeof core;
export type { Anchors, Detail, Polylines } from '../pkg/morph_core.js';

let loading: Promise<Core> | null = null;

/** The wasm module, initialised once. */
export function loadCore(): Promise<Core> {
  loading ??= init({ module_or_path: wasmUrl }).then(() => core);
  return loading;
}

/** A named error of the core (`code`, and where known `key`, `position`). */
export class DetailError extends Error {
  constructor(
    message: string,
    readonly code: string,
    readonly key?: number,
    readonly position?: number,
  ) {
    super(message);
  }
}

/** Wrap whatever the core threw as a DetailError (the core throws Errors with `code`). */
export function detailError(e: unknown): DetailError {
  if (e instanceof DetailError) return e;
  const o = (typeof e === 'object' && e !== null ? e : {}) as Record<string, unknown>;
  const message = e instanceof Error ? e.message : String(e);
  return new DetailError(
    message,
    typeof o.code === 'string' ? o.code : 'internal',
    typeof o.key === 'number' ? o.key : undefined,
    typeof o.position === 'number' ? o.position : undefined,
  );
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
