// The solver worker: owns the wasm module. Runs as a module worker.
import init, * as core from '../pkg/morph_core.js';
import wasmUrl from '../pkg/morph_core_bg.wasm?url';
import { flatten } from './problem';
import type { PathResult, Request, Response, SolveReport } from './protocol';

const ctx = self as unknown as DedicatedWorkerGlobalScope;

// Start loading at once, but register onmessage synchronously so no message is lost.
const ready: Promise<unknown> = init({ module_or_path: wasmUrl });

/** Minimum time between two progress messages (a level change is always sent). */
const PROGRESS_MS = 50;

function post(msg: Response, transfer: Transferable[] = []): void {
  ctx.postMessage(msg, transfer);
}

function errorReply(id: number | null, e: unknown, where?: string): Response {
  const o = (typeof e === 'object' && e !== null ? e : {}) as Record<string, unknown>;
  const msg: Response = {
    type: 'error',
    id,
    message: e instanceof Error ? e.message : String(e),
    code: typeof o.code === 'string' ? o.code : 'internal',
  };
  if (where) msg.where = where;
  for (const k of ['quad', 'node', 'key'] as const) if (typeof o[k] === 'number') msg[k] = o[k] as number;
  return msg;
}

function collect(r: core.MorphResult, kind: PathResult['kind'], workerMs: number): PathResult {
  try {
    return {
      kind,
      nNodes: r.nNodes,
      nFrames: r.nFrames,
      nQuads: r.nQuads,
      frames: r.frames(),
      // A shell (3D) path: positions in `frames`, the directors beside them.
      ...(r.dim === 3 ? { dim: 3, directors: r.directors() } : {}),
      stepEnergy: r.stepEnergy(),
      areaChange: r.areaChange(),
      inverted: r.inverted(),
      energyDensity: r.energyDensity(),
      energy: r.energy,
      worstAreaChange: r.worstAreaChange,
      minAreaRatio: r.minAreaRatio(),
      report: JSON.parse(r.report()) as SolveReport,
      pathJson: r.pathJson(),
      workerMs,
    };
  } finally {
    r.free();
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

function handle(req: Request): void {
  switch (req.type) {
    case 'version':
      post({ type: 'version', id: req.id, version: core.version(), scope: ctx.constructor.name });
      return;
    case 'validate': {
      const f = flatten(req.problem, req.options);
      core.validate(f.quads, f.keys, f.nKeys, f.optionsJson);
      post({ type: 'valid', id: req.id });
      return;
    }
    case 'solve': {
      const f = flatten(req.problem, req.options);
      const progress = throttledProgress(req.id);
      const t0 = performance.now();
      const r = req.start
        ? core.solveFrom(f.quads, f.keys, f.nKeys, f.optionsJson, req.start, progress)
        : core.solve(f.quads, f.keys, f.nKeys, f.optionsJson, progress);
      sendResult(req.id, collect(r, 'solve', performance.now() - t0));
      return;
    }
    case 'solveText': {
      const t0 = performance.now();
      const r = core.solveProblem(req.problem.text, req.problem.optionsJson, throttledProgress(req.id), levelPoster(req.id));
      sendResult(req.id, collect(r, 'solve', performance.now() - t0));
      return;
    }
    case 'baselineText': {
      const t0 = performance.now();
      const r = core.baselineProblem(req.problem.text, req.problem.optionsJson, req.which);
      sendResult(req.id, collect(r, req.which, performance.now() - t0));
      return;
    }
    case 'baseline': {
      const f = flatten(req.problem, req.options);
      const t0 = performance.now();
      const r = core.baseline(f.quads, f.keys, f.nKeys, f.optionsJson, req.which);
      sendResult(req.id, collect(r, req.which, performance.now() - t0));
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
    await ready;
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
