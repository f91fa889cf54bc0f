// The page-side client of the solver worker: a promise API over the worker protocol.
//
// - `solve` supersedes a solve in flight: the wasm solve is synchronous inside the worker,
//   so the client terminates that worker, starts a fresh one and re-sends the other
//   requests that were waiting (baselines, validations). The superseded promise rejects
//   with code `superseded`; `cancel()` rejects it with `cancelled`.
// - A worker that crashes (error event) or stays silent for `hangMs` while a request is
//   pending is restarted; the requests in flight reject with `worker-crashed`/`worker-hung`.
// - Replies to ids that are no longer pending are dropped.
import type { Problem, SolveOptions } from './problem';
import type { ErrorWhere, LevelInfo, ProblemText, PathResult, ProgressInfo, Request, Response, SolveRequest } from './protocol';

export interface VersionInfo {
  version: string;
  scope: string;
}

/** A rejection from the solver: the core's message and code, and where the mesh is wrong. */
export class SolverError extends Error implements ErrorWhere {
  readonly code: string;
  quad?: number;
  node?: number;
  key?: number;
  constructor(message: string, code: string, where: ErrorWhere = {}) {
    super(message);
    this.name = 'SolverError';
    this.code = code;
    if (where.quad !== undefined) this.quad = where.quad;
    if (where.node !== undefined) this.node = where.node;
    if (where.key !== undefined) this.key = where.key;
  }
}

export function isSolverError(e: unknown, code?: string): e is SolverError {
  return e instanceof SolverError && (code === undefined || e.code === code);
}

function toResult(r: Extract<Response, { type: 'result' }>): PathResult {
  const { type: _type, id: _id, ...result } = r;
  return result;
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

  /** Check a problem without solving; rejects with the core's error. */
  async validate(problem: Problem, options: SolveOptions): Promise<void> {
    await this.request({ type: 'validate', id: this.nextId++, problem, options });
  }

  /**
   * Solve (supersedes any solve in flight). `start`, if given, is a warm start (see
   * `SolveRequest.start`); a copy of it is transferred to the worker, so the caller's array
   * stays usable (e.g. the frames of the path on screen).
   */
  async solve(problem: Problem, options: SolveOptions, onProgress?: (p: ProgressInfo) => void, start?: Float64Array): Promise<PathResult> {
    if (this.solveId !== null) this.abortSolve('superseded', 'a newer solve replaced this one');
    const id = this.nextId++;
    this.solveId = id;
    try {
      const req: SolveRequest = { type: 'solve', id, problem, options };
      if (start) req.start = start;
      const r = await this.request(req, onProgress);
      if (r.type !== 'result') throw new Error(`unexpected reply ${r.type}`);
      return toResult(r);
    } finally {
      if (this.solveId === id) this.solveId = null;
    }
  }

  /**
   * Solve a problem file's text (the 3D page's problems); supersedes and cancels like
   * `solve`. `onLevel` receives each ladder level's path as soon as it is found (the
   * arrays are the caller's), before the result.
   */
  async solveText(problem: ProblemText, onProgress?: (p: ProgressInfo) => void, onLevel?: (l: LevelInfo) => void): Promise<PathResult> {
    if (this.solveId !== null) this.abortSolve('superseded', 'a newer solve replaced this one');
    const id = this.nextId++;
    this.solveId = id;
    try {
      const r = await this.request({ type: 'solveText', id, problem }, onProgress, onLevel);
      if (r.type !== 'result') throw new Error(`unexpected reply ${r.type}`);
      return toResult(r);
    } finally {
      if (this.solveId === id) this.solveId = null;
    }
  }

  /** `baseline` for a problem file's text. */
  async baselineText(problem: ProblemText, which: 'linear' | 'arap'): Promise<PathResult> {
    const r = await this.request({ type: 'baselineText', id: this.nextId++, problem, which });
    if (r.type !== 'result') throw new Error(`unexpected reply ${r.type}`);
    return toResult(r);
  }

  /** A baseline path (linear blend or ARAP), same outputs as `solve`. */
  async baseline(problem: Problem, options: SolveOptions, which: 'linear' | 'arap'): Promise<PathResult> {
    const r = await this.request({ type: 'baseline', id: this.nextId++, problem, options, which });
    if (r.type !== 'result') throw new Error(`unexpected reply ${r.type}`);
    return toResult(r);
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
      this.failAll(new SolverError(msg.type === 'error' ? msg.message : 'reply without id', 'internal'));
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
      const where: ErrorWhere = {};
      if (msg.quad !== undefined) where.quad = msg.quad;
      if (msg.node !== undefined) where.node = msg.node;
      if (msg.key !== undefined) where.key = msg.key;
      p.reject(new SolverError(msg.message, msg.code, where));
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
