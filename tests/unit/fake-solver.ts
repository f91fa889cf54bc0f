// A fake SolverPort for the session's unit tests: every call is recorded and answered
// by the test (resolve/reject by hand), so the order of replies is the test's to choose.
import { SolverError } from '../../web/session/errors';
import type { SolverPort } from '../../web/session/session';
import type { RunOptions } from '../../web/solver/client';
import type { Problem } from '../../web/solver/problem';
import type { PathResult, SolveInput } from '../../web/solver/protocol';

export interface Call {
  what: 'run' | 'baseline' | 'export';
  input?: SolveInput;
  opts?: RunOptions;
  which?: 'linear' | 'arap';
  result?: PathResult;
  resolve: (v: never) => void;
  reject: (e: unknown) => void;
}

export class FakeSolver implements SolverPort {
  calls: Call[] = [];
  cancels = 0;
  disposed = false;
  solving = false;

  private call<T>(c: Omit<Call, 'resolve' | 'reject'>): Promise<T> {
    return new Promise<T>((resolve, reject) => this.calls.push({ ...c, resolve: resolve as (v: never) => void, reject }));
  }
  run(input: SolveInput, opts: RunOptions = {}): Promise<PathResult> {
    return this.call({ what: 'run', input, opts });
  }
  baselineOf(input: SolveInput, which: 'linear' | 'arap'): Promise<PathResult> {
    return this.call({ what: 'baseline', input, which });
  }
  exportPath(result: PathResult): Promise<string> {
    return this.call({ what: 'export', result });
  }
  cancel(): boolean {
    this.cancels++;
    // As the client does: the solve in flight rejects.
    for (const c of this.calls.filter((c) => c.what === 'run')) c.reject(new SolverError('cancelled', 'cancelled'));
    return true;
  }
  dispose(): void {
    this.disposed = true;
  }
  /** The calls of one kind, in order. */
  of(what: Call['what']): Call[] {
    return this.calls.filter((c) => c.what === what);
  }
}

/** A 2D path of `nFrames` frames over `nNodes` nodes whose coordinates are `fill(frame, value index)`. */
export function path2d(
  nNodes: number,
  nFrames: number,
  fill: (f: number, j: number) => number = (f, j) => f * 100 + j,
  kind: PathResult['kind'] = 'solve',
): PathResult {
  const frames = new Float64Array(nFrames * nNodes * 2);
  for (let f = 0; f < nFrames; f++) for (let j = 0; j < 2 * nNodes; j++) frames[f * 2 * nNodes + j] = fill(f, j);
  return {
    kind,
    nNodes,
    nFrames,
    nQuads: 1,
    frames,
    stepEnergy: new Float64Array(nFrames - 1),
    areaChange: new Float64Array(nFrames),
    inverted: new Uint8Array(nFrames),
    energyDensity: new Float64Array(nFrames - 1),
    energy: 1,
    worstAreaChange: 0,
    report: { method: 'newton', init: 'linear', levels: [], converged: true, total_ms: 1, notes: [] },
    workerMs: 1,
  };
}

/** Let the promise callbacks run. */
export const flush = () => new Promise<void>((r) => setTimeout(r, 0));

/** A unit square morphing to a wider rectangle (one quad, two keys). */
export function square(dx = 1): Problem {
  return {
    quads: [[0, 1, 2, 3]],
    keys: [
      [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ],
      [
        [0, 0],
        [1 + dx, 0],
        [1 + dx, 1],
        [0, 1],
      ],
    ],
    material: { young: 1, poisson: 0.3 },
    steps: 4,
    pins: [],
  };
}
