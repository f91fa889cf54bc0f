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

/** The problem-text entry points of a 3D-capable core (checked at run time). */
interface TextApi {
  solveProblem?: (text: string, options: string, progress: (...a: number[]) => boolean) => core.MorphResult;
  baselineProblem?: (text: string, options: string, which: string) => core.MorphResult;
}

function textApi<K extends keyof TextApi>(k: K): NonNullable<TextApi[K]> {
  const f = (core as unknown as TextApi)[k];
  if (typeof f !== 'function') throw new Error(`this build of the core has no ${k} (3D problems need a newer wasm build)`);
  return f as NonNullable<TextApi[K]>;
}

/** Getters a 3D-capable core adds to `MorphResult` (read only when present). */
interface MorphResult3 {
  dim?: number;
  directors?: () => Float64Array;
}

/** A getter the 3D result may lack (2D-only metrics): an empty array then. */
function optional<T>(r: core.MorphResult, get: (r: core.MorphResult) => T, empty: T): T {
  try {
    return get(r);
  } catch {
    return empty;
  }
}

function collect(r: core.MorphResult, kind: PathResult['kind'], workerMs: number): PathResult {
  const r3 = r as unknown as MorphResult3;
  if (typeof r3.dim === 'number' && r3.dim === 3) {
    try {
      return {
        kind,
        nNodes: r.nNodes,
        nFrames: r.nFrames,
        nQuads: r.nQuads,
        dim: 3,
        frames: r.frames(),
        ...(typeof r3.directors === 'function' ? { directors: r3.directors.call(r) } : {}),
        stepEnergy: r.stepEnergy(),
        areaChange: optional(r, (r) => r.areaChange(), new Float64Array(0)),
        inverted: r.inverted(),
        energyDensity: optional(r, (r) => r.energyDensity(), new Float64Array(0)),
        energy: r.energy,
        worstAreaChange: optional(r, (r) => r.worstAreaChange, NaN),
        report: JSON.parse(r.report()) as SolveReport,
        pathJson: optional(r, (r) => r.pathJson(), ''),
        workerMs,
      };
    } finally {
      r.free();
    }
  }
  try {
    return {
      kind,
      nNodes: r.nNodes,
      nFrames: r.nFrames,
      nQuads: r.nQuads,
      frames: r.frames(),
      stepEnergy: r.stepEnergy(),
      areaChange: r.areaChange(),
      inverted: r.inverted(),
      energyDensity: r.energyDensity(),
      energy: r.energy,
      worstAreaChange: r.worstAreaChange,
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
  const transfer = arrays.map((a) => a.buffer as ArrayBuffer);
  post({ type: 'result', id, ...result }, transfer);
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
      let last = -Infinity;
      let lastLevel = -1;
      const progress = (
        level: number,
        nLevels: number,
        steps: number,
        frames: number,
        iteration: number,
        energy: number,
      ): boolean => {
        const now = performance.now();
        if (level !== lastLevel || now - last >= PROGRESS_MS) {
          last = now;
          lastLevel = level;
          post({ type: 'progress', id: req.id, level, nLevels, steps, frames, iteration, energy });
        }
        return true;
      };
      const t0 = performance.now();
      const r = req.start
        ? core.solveFrom(f.quads, f.keys, f.nKeys, f.optionsJson, req.start, progress)
        : core.solve(f.quads, f.keys, f.nKeys, f.optionsJson, progress);
      sendResult(req.id, collect(r, 'solve', performance.now() - t0));
      return;
    }
    case 'solveText': {
      const solveProblem = textApi('solveProblem');
      let last = -Infinity;
      let lastLevel = -1;
      const progress = (level: number, nLevels: number, steps: number, frames: number, iteration: number, energy: number): boolean => {
        const now = performance.now();
        if (level !== lastLevel || now - last >= PROGRESS_MS) {
          last = now;
          lastLevel = level;
          post({ type: 'progress', id: req.id, level, nLevels, steps, frames, iteration, energy });
        }
        return true;
      };
      const t0 = performance.now();
      const r = solveProblem(req.problem.text, req.problem.optionsJson, progress);
      sendResult(req.id, collect(r, 'solve', performance.now() - t0));
      return;
    }
    case 'baselineText': {
      const baselineProblem = textApi('baselineProblem');
      const t0 = performance.now();
      const r = baselineProblem(req.problem.text, req.problem.optionsJson, req.which);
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
