// MorphSession: the solve model under the 2D app, the 3D page and (to come) the widget,
// with no DOM and no three.js. It owns the problem and options (a `SolveInput`), the
// path on screen, the paths per kind (physics, linear, ARAP, the other step energy),
// latest-wins ordering, ladder-level previews, warm starts, cancel, and the export of
// the path file. Views listen to its typed events and draw.
//
// Latest wins: every full or live solve takes a new generation; replies of an older one
// are dropped (the worker client also supersedes the solve in flight). A solve resolves
// with its path, or null when a newer one replaced it, it was cancelled or it failed
// (the `error` event and `error` say why).
import type { RunOptions } from '../solver/client';
import { problemToJson, type SolveOptions } from '../solver/problem';
import type { LevelInfo, PathResult, ProgressInfo, SolveInput } from '../solver/protocol';
import { problem3ToJson } from '../view3d/problem3';
import { Emitter } from './emitter';
import { SolverError, coreError } from './errors';
import { shellWarmStart, warmStart } from './warm';

type PlaneInput = Extract<SolveInput, { kind: 'plane' }>;

/** The part of `SolverClient` the session uses (a fake one in the unit tests). */
export interface SolverPort {
  run(input: SolveInput, opts?: RunOptions): Promise<PathResult>;
  baselineOf(input: SolveInput, which: 'linear' | 'arap'): Promise<PathResult>;
  exportPath(result: PathResult): Promise<string>;
  cancel(): boolean;
  readonly solving: boolean;
  dispose(): void;
}

/** The kinds of path of one problem. `other`: the least-energy path under the other step energy. */
export type PathKind = 'physics' | 'linear' | 'arap' | 'other';

/** A path and what it solves. */
export interface Shown {
  result: PathResult;
  input: SolveInput;
  /** A quick path drawn while the least-energy one is solved (the ARAP start path). */
  preview: boolean;
  /** A live (dragging) solve at fewer steps. */
  live: boolean;
}

/** The latest ladder level of the solve in flight (kept, marked cancelled, after Cancel). */
export interface Preview extends LevelInfo {
  input: SolveInput;
  /** 1-based level and the ladder's length (0: not known yet). */
  level: number;
  nLevels: number;
  cancelled: boolean;
}

export interface SessionEvents {
  /** A full solve started: the ladder's frame counts (one for an ARAP or warm start). */
  start: { input: SolveInput; ladder: number[] };
  progress: ProgressInfo & { ladder: number[] };
  level: Preview;
  /** A path to show: a solve's (live or full), the ARAP preview, or one restored after a reload. */
  path: Shown & { restored: boolean; ms: number };
  error: { error: SolverError; live: boolean };
  cancelled: { preview: Preview | null };
  /** `solving` changed. */
  state: { solving: boolean };
}

export interface SolveOptionsOf {
  /** The problem and options to solve (default: the last ones). */
  input?: SolveInput;
  /** 2D: draw the ARAP path first while nothing (or only a preview) is shown. */
  arapPreview?: boolean;
  /** Ask for each ladder level's path (`level` events). */
  levels?: boolean;
  /** Baselines to compute beside the solve (sent first: they are quick). */
  baselines?: ('linear' | 'arap')[];
  /** Start from the path on screen when it fits (one Newton level instead of the ladder). */
  warm?: boolean;
}

/** The frame counts of the ladder 2 → 4 → … → steps for `nKeys` keys (the core's `ladder`). */
export function ladderFrames(steps: number, nKeys: number): number[] {
  const levels: number[] = [];
  let s = Math.min(2, steps);
  for (;;) {
    levels.push(s);
    if (s >= steps) break;
    s = Math.min(2 * s, steps);
  }
  return levels.map((l) => l * (nKeys - 1) + 1);
}

/** Steps per key segment of `input` (the options' override, else the file's). */
export function stepsOf(input: SolveInput): number {
  if (input.kind === 'text') return (JSON.parse(input.optionsJson) as { steps?: number }).steps ?? 64;
  return input.options.steps ?? input.problem.steps;
}

function keysOf(input: SolveInput): number {
  return input.kind === 'text' ? 2 : input.problem.keys.length;
}

/** The same input at `steps` per segment. */
export function withSteps(input: SolveInput, steps: number): SolveInput {
  if (input.kind === 'text') return { ...input, optionsJson: JSON.stringify({ ...JSON.parse(input.optionsJson), steps }) };
  if (input.kind === 'plane') return { ...input, options: { ...input.options, steps } };
  return { ...input, options: { ...input.options, steps } };
}

/** A key naming what a path depends on. */
export function signature(input: SolveInput): string {
  switch (input.kind) {
    case 'plane':
      return JSON.stringify(['plane', problemToJson(input.problem), input.options]);
    case 'shell':
      return JSON.stringify(['shell', problem3ToJson(input.problem), input.options]);
    case 'text':
      return JSON.stringify(['text', input.text, input.optionsJson]);
  }
}

/** A 2D problem whose keys are all equal: its morph stands still. */
function standsStill(input: SolveInput): boolean {
  if (input.kind !== 'plane') return false;
  const k0 = input.problem.keys[0]!;
  return input.problem.keys.every((k) => k.every((v, n) => v[0] === k0[n]![0] && v[1] === k0[n]![1]));
}

/** Paths kept per session (per kind and input). */
const KEEP_PATHS = 12;

export class MorphSession extends Emitter<SessionEvents> {
  /** The problem and options solved last (or about to be). */
  input: SolveInput | null = null;
  /** The path on screen: the last good one. */
  shown: Shown | null = null;
  /** The latest ladder level of the solve in flight, or the one kept after Cancel. */
  preview: Preview | null = null;
  /** The last progress of the solve in flight (null before the first). */
  progress: ProgressInfo | null = null;
  /** The last error (cleared by the next solve that succeeds). */
  error: SolverError | null = null;
  /** Warm-start live solves from the path on screen (tests turn it off to compare). */
  liveWarm = true;
  private gen = 0;
  private solvingGen: number | null = null;
  private liveBusy = false;
  private livePending: { input: SolveInput; steps: number } | null = null;
  private readonly paths = new Map<string, Promise<PathResult>>();
  /** How each path was made, to make it again when its path file is asked for after a worker restart. */
  private readonly made = new WeakMap<PathResult, { input: SolveInput; start?: Float64Array }>();
  private disposed = false;

  constructor(readonly solver: SolverPort) {
    super();
  }

  /** True while a full solve is in flight. */
  get solving(): boolean {
    return this.solvingGen !== null;
  }

  /**
   * Solve `opts.input` (or the last input) for the least-energy path. Emits `start`,
   * `progress`, `level` (with `levels`), `path` and `error`; resolves with the path, or
   * null when it was replaced, cancelled or failed.
   */
  async solve(opts: SolveOptionsOf = {}): Promise<PathResult | null> {
    const input = opts.input ?? this.input;
    if (!input || this.disposed) return null;
    this.input = input;
    const gen = ++this.gen;
    this.livePending = null;
    this.preview = null;
    this.progress = null;
    const steps = stepsOf(input);
    const start = opts.warm ? this.warmStartFor(input, steps) : undefined;
    const ladder =
      start || (input.kind === 'plane' && input.options.init === 'arap')
        ? [steps * (keysOf(input) - 1) + 1]
        : ladderFrames(steps, keysOf(input));
    this.setSolving(gen);
    this.emit('start', { input, ladder });
    for (const which of opts.baselines ?? []) void this.ensure(which === 'linear' ? 'linear' : 'arap', input).catch(() => undefined);
    if (opts.arapPreview && input.kind === 'plane') this.arapPreview(input, gen);
    const t0 = now();
    let levelsSeen = 0;
    try {
      let r: PathResult;
      if (standsStill(input)) {
        r = await this.solver.baselineOf(input, 'linear');
        r.report.notes.push('all keys are equal, so the morph stands still: drag points on the target pane');
      } else {
        const run: RunOptions = {
          onProgress: (p) => {
            if (gen !== this.gen) return;
            this.progress = p;
            this.emit('progress', { ...p, ladder });
          },
        };
        if (opts.levels)
          run.onLevel = (l) => {
            if (gen !== this.gen) return;
            levelsSeen++;
            this.preview = { ...l, input, level: levelsSeen, nLevels: this.progress?.nLevels ?? 0, cancelled: false };
            this.emit('level', this.preview);
          };
        if (start) run.start = start;
        r = await this.solver.run(input, run);
      }
      if (gen !== this.gen) return null;
      this.made.set(r, start ? { input, start } : { input });
      this.keep(this.key('physics', input), Promise.resolve(r));
      this.error = null;
      this.preview = null;
      this.shown = { result: r, input, preview: false, live: false };
      this.emit('path', { ...this.shown, restored: false, ms: now() - t0 });
      return r;
    } catch (e) {
      const err = coreError(e);
      if (gen !== this.gen || err.code === 'superseded' || err.code === 'cancelled') return null;
      this.error = err;
      this.preview = null;
      this.emit('error', { error: this.error, live: false });
      return null;
    } finally {
      if (gen === this.gen) this.setSolving(null);
    }
  }

  /**
   * While dragging (2D): a quick solve of `input` at `steps` per segment, never more than
   * one in flight (the latest input waits, older waiting ones are dropped). Warm-started
   * from the path on screen when it fits, else one Newton level from the ARAP path, with
   * the options' own start as the fallback when ARAP has an inverted element.
   */
  async solveLive(input: SolveInput, steps: number): Promise<void> {
    if (input.kind !== 'plane' || this.disposed) return;
    if (this.liveBusy) {
      this.livePending = { input, steps };
      return;
    }
    this.liveBusy = true;
    this.livePending = null;
    this.input = input;
    const gen = ++this.gen;
    const t0 = now();
    try {
      const options: SolveOptions = input.options;
      const live: PlaneInput = { ...input, options: { ...options, steps, init: 'arap' } };
      const start = this.liveWarm ? this.warmStartFor(input, steps) : undefined;
      const r = await this.solver.run(live, start ? { start } : {}).catch((e: unknown) => {
        const code = coreError(e).code;
        if (code === 'no-valid-start' || code === 'bad-option')
          return this.solver.run({ ...live, options: { ...live.options, init: options.init } });
        throw e;
      });
      if (gen === this.gen) {
        this.made.set(r, start ? { input: live, start } : { input: live });
        this.error = null;
        this.shown = { result: r, input: live, preview: false, live: true };
        this.emit('path', { ...this.shown, restored: false, ms: now() - t0 });
      }
    } catch (e) {
      const err = coreError(e);
      if (gen === this.gen && err.code !== 'superseded' && err.code !== 'cancelled') {
        this.error = err;
        this.emit('error', { error: this.error, live: true });
      }
    } finally {
      this.liveBusy = false;
      const next = this.livePending as { input: SolveInput; steps: number } | null;
      if (next) void this.solveLive(next.input, next.steps);
    }
  }

  /** Show a path kept from before (a reload), as if just solved from `input`. */
  restore(result: PathResult, input: SolveInput): void {
    // Its worker reference belonged to the page that solved it.
    delete result.ref;
    this.input = input;
    this.gen++;
    this.shown = { result, input, preview: false, live: false };
    this.made.set(result, { input });
    this.keep(this.key('physics', input), Promise.resolve(result));
    this.emit('path', { ...this.shown, restored: true, ms: 0 });
  }

  /** Cancel the solve in flight: the path on screen (or the last level's preview) stays. */
  cancel(): boolean {
    if (this.solvingGen === null) return false;
    this.gen++;
    this.solver.cancel();
    this.livePending = null;
    if (this.preview) this.preview = { ...this.preview, cancelled: true };
    this.setSolving(null);
    this.emit('cancelled', { preview: this.preview });
    return true;
  }

  /** Forget a preview (e.g. a new problem is loaded). */
  reset(): void {
    this.gen++;
    if (this.solvingGen !== null) this.solver.cancel();
    this.setSolving(null);
    this.shown = null;
    this.preview = null;
    this.progress = null;
    this.error = null;
    this.livePending = null;
  }

  /**
   * The path of `kind` for `input` (default: the path on screen's problem at its step
   * count), computed once per input and kept: baselines through the worker, `other`
   * (the other step energy) as a solve, which waits while a full solve runs (null then).
   */
  async path(kind: PathKind, input?: SolveInput): Promise<PathResult | null> {
    const base = input ?? this.shownInput();
    if (!base) return null;
    if (kind === 'physics') return (await this.paths.get(this.key('physics', base))) ?? null;
    if (kind === 'other' && !this.paths.has(this.key('other', base)) && this.solving) return null;
    try {
      return await this.ensure(kind, base);
    } catch (e) {
      if (coreError(e).code === 'superseded') return null;
      throw coreError(e);
    }
  }

  /**
   * The path file of `result` (default: the path on screen), made by the worker on
   * request. After a worker restart the path is solved again from its own inputs (not
   * while another solve runs: that would replace it).
   */
  async exportPath(result: PathResult | undefined = this.shown?.result): Promise<string> {
    if (!result) throw new SolverError('nothing solved yet', 'export-unavailable');
    try {
      result.pathJson = await this.solver.exportPath(result);
    } catch (e) {
      const how = this.made.get(result);
      if (coreError(e).code !== 'export-unavailable' || !how || this.solving) throw coreError(e);
      const again =
        result.kind === 'solve'
          ? await this.solver.run(how.input, how.start ? { start: how.start } : {})
          : await this.solver.baselineOf(how.input, result.kind);
      result.pathJson = await this.solver.exportPath(again);
    }
    return result.pathJson;
  }

  dispose(): void {
    this.disposed = true;
    this.gen++;
    this.clear();
    this.solver.dispose();
  }

  // ------------------------------------------------------------------ private

  /** The input of the path on screen at its own step count. */
  private shownInput(): SolveInput | null {
    const s = this.shown;
    if (!s) return this.input;
    const steps = (s.result.nFrames - 1) / Math.max(1, keysOf(s.input) - 1);
    return Number.isInteger(steps) ? withSteps(s.input, steps) : s.input;
  }

  private key(kind: PathKind, input: SolveInput): string {
    return `${kind}|${signature(input)}`;
  }

  private ensure(kind: Exclude<PathKind, 'physics'>, input: SolveInput): Promise<PathResult> {
    const key = this.key(kind, input);
    let p = this.paths.get(key);
    if (!p) {
      if (kind === 'other') {
        if (input.kind === 'text') return Promise.reject(new SolverError('no other energy for a file text', 'bad-option'));
        const mine = input.options.energy ?? (input.kind === 'plane' ? input.problem.energy : undefined) ?? 'paper';
        const energy = mine === 'symmetric' ? 'paper' : 'symmetric';
        p = this.solver.run(
          input.kind === 'plane'
            ? { ...input, options: { ...input.options, energy } }
            : { ...input, options: { ...input.options, energy } },
        );
      } else p = this.solver.baselineOf(input, kind);
      this.keep(key, p);
      p.then(
        (r) => this.made.set(r, { input }),
        () => this.paths.get(key) === p && this.paths.delete(key),
      );
    }
    return p;
  }

  /** Keep a path; the oldest go beyond KEEP_PATHS (a drag makes a new problem every frame). */
  private keep(key: string, p: Promise<PathResult>): void {
    this.paths.delete(key);
    this.paths.set(key, p);
    for (const k of this.paths.keys()) {
      if (this.paths.size <= KEEP_PATHS) break;
      this.paths.delete(k);
    }
  }

  private arapPreview(input: SolveInput, gen: number): void {
    this.ensure('arap', input).then(
      (r) => {
        if (gen !== this.gen || (this.shown && !this.shown.preview)) return;
        this.shown = { result: r, input, preview: true, live: false };
        this.emit('path', { ...this.shown, restored: false, ms: 0 });
      },
      () => undefined, // the solve reports the error
    );
  }

  /** A warm start for `input` at `steps` from the path on screen, if it fits. */
  private warmStartFor(input: SolveInput, steps: number): Float64Array | undefined {
    const s = this.shown;
    if (!s || s.preview || s.result.kind !== 'solve' || s.input.kind !== input.kind) return undefined;
    if (input.kind === 'plane' && s.input.kind === 'plane')
      return warmStart({ ...s.result, problem: s.input.problem }, input.problem, steps);
    if (input.kind === 'shell' && s.input.kind === 'shell' && s.result.directors) {
      // Same problem only (keys and directors unchanged): a new step count.
      if (JSON.stringify(problem3ToJson(s.input.problem)) !== JSON.stringify(problem3ToJson(input.problem))) return undefined;
      return shellWarmStart({ ...s.result, directors: s.result.directors }, input.problem.keys.length, steps);
    }
    return undefined;
  }

  private setSolving(gen: number | null): void {
    const was = this.solvingGen !== null;
    this.solvingGen = gen;
    if (was !== (gen !== null)) this.emit('state', { solving: gen !== null });
  }
}

function now(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}
