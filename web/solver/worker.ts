// The solver worker: owns the wasm module (loaded through web/session/wasm.ts). Runs as a
// module worker. One solve request for 2D and 3D: a warm start goes through the core's
// `solveFrom`, a 2D problem without previews through `solve` (its arrays), and the rest
// through `solveProblem` (the file text, with level previews when asked). The
// last few results stay in the worker so that their path file is made on request only.
import type * as Core from '../pkg/morph_core.js';
import { coreError } from '../session/errors';
import { loadCore } from '../session/wasm';
import { flatten, problemText } from './problem';
import type { PathResult, Request, Response, SolveInput, SolveReport } from './protocol';
import { problem3ToJson, toProblemText, type Problem3 } from '../view3d/problem3';

const ctx = self as unknown as DedicatedWorkerGlobalScope;

// Start loading at once, but register onmessage synchronously so no message is lost.
const ready = loadCore();
let core: typeof Core;

/** Minimum time between two progress messages (a level change is always sent). */
const PROGRESS_MS = 50;
/** Results kept for `export` (their wasm memory is freed when they drop out). */
const KEEP_RESULTS = 4;
const kept = new Map<number, Core.MorphResult>();

function post(msg: Response, transfer: Transferable[] = []): void {
  ctx.postMessage(msg, transfer);
}

function errorReply(id: number | null, e: unknown, where?: string): Response {
  const err = coreError(e);
  const msg: Response = { type: 'error', id, message: err.message, code: err.code as Extract<Response, { type: 'error' }>['code'] };
  if (where) msg.where = where;
  for (const k of ['quad', 'node', 'key', 'position'] as const) if (err[k] !== undefined) msg[k] = err[k];
  return msg;
}

function keep(id: number, r: Core.MorphResult): void {
  kept.set(id, r);
  for (const [old, o] of kept) {
    if (kept.size <= KEEP_RESULTS) break;
    kept.delete(old);
    o.free();
  }
}

function collect(id: number, r: Core.MorphResult, kind: PathResult['kind'], workerMs: number): PathResult {
  try {
    return {
      kind,
      nNodes: r.nNodes,
      nFrames: r.nFrames,
      nQuads: r.nQuads,
      frames: r.frames(),
      // A shell (3D) path: positions in `frames`, the directors beside them.
      ...(r.dim === 3 ? { directors: r.directors() } : {}),
      dim: r.dim,
      stepEnergy: r.stepEnergy(),
      areaChange: r.areaChange(),
      inverted: r.inverted(),
      energyDensity: r.energyDensity(),
      energy: r.energy,
      worstAreaChange: r.worstAreaChange,
      minAreaRatio: r.minAreaRatio(),
      report: JSON.parse(r.report()) as SolveReport,
      workerMs,
    };
  } finally {
    keep(id, r);
  }
}

function sendResult(id: number, result: PathResult): void {
  const arrays = [result.frames, result.stepEnergy, result.areaChange, result.inverted, result.energyDensity];
  if (result.directors) arrays.push(result.directors);
  if (result.minAreaRatio) arrays.push(result.minAreaRatio);
  const transfer = arrays.map((a) => a.buffer as ArrayBuffer);
  post({ type: 'result', id, ...result }, transfer);
}

/** The core's progress callback for request `id`: posts at most every PROGRESS_MS, and on every level change. */
function throttledProgress(id: number) {
  let last = -Infinity;
  let lastLevel = -1;
  return (level: number, nLevels: number, steps: number, frames: number, iteration: number, energy: number): boolean => {
    const now = performance.now();
    if (level !== lastLevel || now - last >= PROGRESS_MS) {
      last = now;
      lastLevel = level;
      post({ type: 'progress', id, level, nLevels, steps, frames, iteration, energy });
    }
    return true;
  };
}

/** A typed array's own buffer to transfer, or a copy's when it is a view into a larger one. */
function own(a: Float64Array): Float64Array {
  return a.byteOffset === 0 && a.byteLength === a.buffer.byteLength && a.buffer instanceof ArrayBuffer ? a : a.slice();
}

/**
 * The core's `levelDone` for request `id`: posts each ladder level's path (transferred).
 * Always returns true: the core would take a throw or `false` as cancel, and a preview
 * that cannot be sent must not stop the solve.
 */
function levelPoster(id: number) {
  return (steps: number, nFrames: number, frames: Float64Array, directors: Float64Array, energy: number): boolean => {
    try {
      const f = own(frames);
      const d = own(directors);
      post({ type: 'level', id, steps, nFrames, frames: f, directors: d, energy }, [f.buffer as ArrayBuffer, d.buffer as ArrayBuffer]);
    } catch {
      // No preview for this level; the result still comes.
    }
    return true;
  };
}

/** The input as a problem file's text and options JSON. */
function textOf(input: SolveInput): { text: string; optionsJson: string } {
  switch (input.kind) {
    case 'plane':
      return problemText(input.problem, input.options);
    case 'shell':
      return toProblemText(input.problem, input.options);
    case 'text':
      return { text: input.text, optionsJson: input.optionsJson };
  }
}

/**
 * A shell problem as the arrays of `solveFrom`: six values per node and key (position,
 * director). Keys without directors in the file take them from the start's key frames
 * (the core's default directors, which a path of the same problem carries).
 */
function shellArrays(p: Problem3, steps: number, start: Float64Array) {
  const n = p.keys[0]!.length;
  const nk = p.keys.length;
  const keys = new Float64Array(nk * n * 6);
  for (let k = 0; k < nk; k++)
    for (let i = 0; i < n; i++) {
      const o = (k * n + i) * 6;
      keys.set(p.keys[k]![i]!, o);
      const d = p.directors?.[k]?.[i];
      if (d) keys.set(d, o + 3);
      else keys.set(start.subarray((k * steps * n + i) * 6 + 3, (k * steps * n + i) * 6 + 6), o + 3);
    }
  const quads = Uint32Array.from(p.quads.flat());
  const json = problem3ToJson(p) as { material: { young: number; poisson: number }; pins: number[] };
  const optionsJson = JSON.stringify({ dim: 3, young: json.material.young, poisson: json.material.poisson, steps, pins: json.pins });
  return { quads, keys, nKeys: nk, optionsJson };
}

function solve(req: Extract<Request, { type: 'solve' }>): Core.MorphResult {
  const progress = throttledProgress(req.id);
  const { input, start } = req;
  if (start && input.kind === 'plane') {
    const f = flatten(input.problem, input.options);
    return core.solveFrom(f.quads, f.keys, f.nKeys, f.optionsJson, start, progress);
  }
  if (start && input.kind === 'shell') {
    const f = shellArrays(input.problem, input.options.steps ?? input.problem.steps, start);
    return core.solveFrom(f.quads, f.keys, f.nKeys, f.optionsJson, start, progress);
  }
  if (start) throw Object.assign(new Error('a warm start needs a plane or shell problem, not a file text'), { code: 'bad-option' });
  // A 2D problem without previews: the arrays (no text round trip).
  if (input.kind === 'plane' && !req.previews) {
    const f = flatten(input.problem, input.options);
    return core.solve(f.quads, f.keys, f.nKeys, f.optionsJson, progress);
  }
  const t = textOf(input);
  return core.solveProblem(t.text, t.optionsJson, progress, req.previews ? levelPoster(req.id) : null);
}

function handle(req: Request): void {
  switch (req.type) {
    case 'version':
      post({ type: 'version', id: req.id, version: core.version(), scope: ctx.constructor.name });
      return;
    case 'solve': {
      const t0 = performance.now();
      const r = solve(req);
      sendResult(req.id, collect(req.id, r, 'solve', performance.now() - t0));
      return;
    }
    case 'baseline': {
      const t0 = performance.now();
      let r: Core.MorphResult;
      if (req.input.kind === 'plane') {
        const f = flatten(req.input.problem, req.input.options);
        r = core.baseline(f.quads, f.keys, f.nKeys, f.optionsJson, req.which);
      } else {
        const t = textOf(req.input);
        r = core.baselineProblem(t.text, t.optionsJson, req.which);
      }
      sendResult(req.id, collect(req.id, r, req.which, performance.now() - t0));
      return;
    }
    case 'export': {
      const r = kept.get(req.of);
      if (!r)
        throw Object.assign(new Error('the worker no longer holds this path: solve it again to export it'), { code: 'export-unavailable' });
      post({ type: 'path', id: req.id, json: r.pathJson() });
      return;
    }
    case 'parseSurface': {
      const s = core.parseSurface(req.bytes, req.format);
      let positions: Float64Array;
      let triangles: Uint32Array;
      try {
        positions = s.positions();
        triangles = s.triangles();
      } finally {
        s.free();
      }
      post({ type: 'surface', id: req.id, positions, triangles }, [positions.buffer as ArrayBuffer, triangles.buffer as ArrayBuffer]);
      return;
    }
    case 'crash':
      setTimeout(() => {
        throw new Error('simulated worker crash');
      });
      return;
    default: {
      const unknown: never = req;
      throw new Error(`unknown request ${JSON.stringify(unknown)}`);
    }
  }
}

ctx.onmessage = async (ev: MessageEvent<Request>) => {
  const req = ev.data;
  try {
    core = await ready;
  } catch (e) {
    post(errorReply(req.id, e, 'wasm init'));
    return;
  }
  try {
    handle(req);
  } catch (e) {
    post(errorReply(req.id, e, req.type));
  }
};
