// The page-side client of the solver worker: a promise API over the worker protocol.
//
// - `solve` supersedes a solve in flight: the wasm solve is synchronous inside the worker,
//   so the client terminates that worker, starts a fresh one and re-sends the other
//   requests that were waiting (baselines, validations). The superseded promise rejects
//   with code `superseded`; `cancel()` rejects it with `cancelled`.
// - A worker that crashes (error event) or stays silent for `hangMs` while a request is
//   pending is restarted; the requests in flight reject with `worker-crashed`/`worker-hung`.
// - Replies to ids that are no longer pending are dropped.
import { SolverError, coreError } from '../session/errors';
import type { LevelInfo, PathResult, ProgressInfo, Request, Response, SolveInput, SolveRequest } from './protocol';

export { SolverError, isSolverError } from '../session/errors';

export interface VersionInfo {
  version: string;
  scope: string;
}

/** What a solve may ask for besides its input. */
export interface RunOptions {
  onProgress?: (p: ProgressInfo) => void;
  /** Each ladder level's path, before the result (asks the worker for previews). */
  onLevel?: (l: LevelInfo) => void;
  /** A warm start (see `SolveRequest.start`); a copy is transferred, the caller's array stays usable. */
  start?: Float64Array;
}

function toResult(r: Extract<Response, { type: 'result' }>, worker: number): PathResult {
  const { type: _type, id, ...result } = r;
  return { ...result, ref: { worker, id } };
}

type Pending = {
  req: Request;
  resolve: (r: Response) => void;
  reject: (e: Error) => void;
  onProgress?: (p: ProgressInfo) => void;
  onLevel?: (l: LevelInfo) => void;
};

export interface ClientOptions {
  /** Restart a worker that sends nothing for this long while busy (ms). */
  hangMs?: number;
  /** Called after every worker (re)start, with the reason. */
  onRestart?: (reason: string) => void;
}

export class SolverClient {
  private worker!: Worker;
  private readonly pending = new Map<number, Pending>();
  private nextId = 1;
  private solveId: number | null = null;
  private lastHeard = 0;
  private watchdog: ReturnType<typeof setInterval> | null = null;
  private disposed = false;
  private readonly hangMs: number;
  private readonly onRestart?: (reason: string) => void;
  /** Number of workers started (1 + restarts). */
  starts = 0;

  constructor(opts: ClientOptions = {}) {
    this.hangMs = opts.hangMs ?? 30_000;
    if (opts.onRestart) this.onRestart = opts.onRestart;
    this.start();
  }

  /** True while a solve is in flight. */
  get solving(): boolean {
    return this.solveId !== null;
  }

  /** The wasm core's version, answered from inside the worker. */
  async version(): Promise<VersionInfo> {
    const r = await this.request({ type: 'version', id: this.nextId++ });
    if (r.type !== 'version') throw new Error(`unexpected reply ${r.type}`);
    return { version: r.version, scope: r.scope };
  }

  /**
   * Solve `input` (2D, 3D or a file's text); supersedes any solve in flight. `onLevel`
   * receives each ladder level's path as soon as it is found (the arrays are the
   * caller's), before the result.
   */
  async run(input: SolveInput, opts: RunOptions = {}): Promise<PathResult> {
    if (this.solveId !== null) this.abortSolve('superseded', 'a newer solve replaced this one');
    const id = this.nextId++;
    this.solveId = id;
    try {
      const req: SolveRequest = { type: 'solve', id, input };
      if (opts.start) req.start = opts.start;
      if (opts.onLevel) req.previews = true;
      const r = await this.request(req, opts.onProgress, opts.onLevel);
      if (r.type !== 'result') throw new Error(`unexpected reply ${r.type}`);
      return toResult(r, this.starts);
    } finally {
      if (this.solveId === id) this.solveId = null;
    }
  }

  /** A baseline path (linear blend, or ARAP in 2D) of `input`; waits behind a solve in flight. */
  async baselineOf(input: SolveInput, which: 'linear' | 'arap'): Promise<PathResult> {
    const r = await this.request({ type: 'baseline', id: this.nextId++, input, which });
    if (r.type !== 'result') throw new Error(`unexpected reply ${r.type}`);
    return toResult(r, this.starts);
  }

  /**
   * The path file (`actual-morph/path`) of a result of this client, made on request by
   * the worker that holds it; rejects with `export-unavailable` when that worker was
   * restarted since or has let the result go (solve again, see `MorphSession.exportPath`).
   */
  async exportPath(result: PathResult): Promise<string> {
    if (result.pathJson) return result.pathJson;
    if (!result.ref || result.ref.worker !== this.starts)
      throw new SolverError('the solver was restarted since this path was solved: solve it again to export it', 'export-unavailable');
    const r = await this.request({ type: 'export', id: this.nextId++, of: result.ref.id });
    if (r.type !== 'path') throw new Error(`unexpected reply ${r.type}`);
    return r.json;
  }

  /**
   * Read a surface file in the worker (the page never runs the parser, so a hostile file
   * cannot freeze it); rejects with the core's error (`malformed-surface`, `too-large`, …).
   * Waits behind a solve in flight. The bytes are copied.
   */
  async parseSurface(bytes: Uint8Array, format: string): Promise<{ positions: Float64Array; triangles: Uint32Array }> {
    const r = await this.request({ type: 'parseSurface', id: this.nextId++, bytes, format });
    if (r.type !== 'surface') throw new Error(`unexpected reply ${r.type}`);
    return { positions: r.positions, triangles: r.triangles };
  }

  /** Diagnostics: make the worker crash (it is restarted; requests in flight reject). */
  crashForTest(): void {
    this.worker.postMessage({ type: 'crash', id: this.nextId++ } satisfies Request);
  }

  /** Cancel the solve in flight, if any (its promise rejects with code `cancelled`). */
  cancel(): boolean {
    if (this.solveId === null) return false;
    this.abortSolve('cancelled', 'cancelled');
    return true;
  }

  /** End the worker; every pending request rejects. */
  dispose(): void {
    this.disposed = true;
    if (this.watchdog) clearInterval(this.watchdog);
    this.worker.terminate();
    this.failAll(new SolverError('solver disposed', 'disposed'));
  }

  private start(): void {
    this.starts++;
    const w = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module' });
    w.onmessage = (ev: MessageEvent<Response>) => {
      if (w !== this.worker) return;
      this.lastHeard = performance.now();
      this.onMessage(ev.data);
    };
    w.onerror = (ev: ErrorEvent) => {
      ev.preventDefault();
      if (w !== this.worker) return;
      this.crash('worker-crashed', `solver worker crashed: ${ev.message || 'could not load'}`);
    };
    w.onmessageerror = () => {
      if (w === this.worker) this.crash('worker-crashed', 'solver worker: message could not be decoded');
    };
    this.worker = w;
    this.lastHeard = performance.now();
    if (!this.watchdog)
      this.watchdog = setInterval(() => {
        if (this.pending.size > 0 && performance.now() - this.lastHeard > this.hangMs)
          this.crash('worker-hung', `the solver did not answer for ${Math.round(this.hangMs / 1000)} s; restarted`);
      }, 1000);
  }

  /** Terminate and start afresh, re-sending the requests in `keep`. */
  private restart(reason: string, keep: Pending[]): void {
    this.worker.terminate();
    this.start();
    for (const p of keep) this.send(p.req);
    this.onRestart?.(reason);
  }

  private abortSolve(code: string, message: string): void {
    const id = this.solveId!;
    const p = this.pending.get(id);
    this.pending.delete(id);
    this.solveId = null;
    this.restart(code, [...this.pending.values()]);
    p?.reject(new SolverError(message, code));
  }

  private crash(code: string, message: string): void {
    if (this.disposed) return;
    this.solveId = null;
    this.failAll(new SolverError(message, code));
    this.restart(code, []);
  }

  /** Post a request; a warm start travels as a transferred copy (so a re-send still has it). */
  private send(req: Request): void {
    if (req.type === 'solve' && req.start) {
      const start = req.start.slice();
      this.worker.postMessage({ ...req, start } satisfies Request, [start.buffer]);
    } else this.worker.postMessage(req);
  }

  private request(req: Request, onProgress?: (p: ProgressInfo) => void, onLevel?: (l: LevelInfo) => void): Promise<Response> {
    if (this.disposed) return Promise.reject(new SolverError('solver disposed', 'disposed'));
    return new Promise<Response>((resolve, reject) => {
      const p: Pending = { req, resolve, reject };
      if (onProgress) p.onProgress = onProgress;
      if (onLevel) p.onLevel = onLevel;
      if (this.pending.size === 0) this.lastHeard = performance.now();
      this.pending.set(req.id, p);
      this.send(req);
    });
  }

  private onMessage(msg: Response): void {
    if (msg.id === null) {
      // A failure not tied to a request: everything in flight has failed.
      this.failAll(msg.type === 'error' ? coreError(msg) : new SolverError('reply without id', 'internal'));
      return;
    }
    const p = this.pending.get(msg.id);
    if (!p) return; // stale reply
    if (msg.type === 'progress') {
      p.onProgress?.(msg);
      return;
    }
    if (msg.type === 'level') {
      const { type: _type, id: _id, ...level } = msg;
      p.onLevel?.(level);
      return;
    }
    this.pending.delete(msg.id);
    if (msg.type === 'error') {
      p.reject(coreError(msg));
      // A trap inside the wasm (not a named core error) may leave its state broken.
      if (msg.code === 'internal') this.restart('internal', [...this.pending.values()]);
    } else p.resolve(msg);
  }

  private failAll(err: Error): void {
    const all = [...this.pending.values()];
    this.pending.clear();
    for (const p of all) p.reject(err);
  }
}
