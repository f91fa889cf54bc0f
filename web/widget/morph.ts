// createMorph(element, options): the widget's engine. It plays 2D problems (coarse, or with
// the file's detail section: outline, fill and image morph), 3D shell problems and
// precomputed path files. It owns one Playback clock, one view per shown path (2D: the app's
// MorphView, drawn through the bilinear shape functions; 3D: the 3D page's orbit viewport)
// and a thin view over the shared MorphSession (web/session/session.ts: latest wins, the
// paths per kind kept, progress, 3D level previews, export). The session's worker starts on
// the first request only (LazySolver): a widget that plays a path file starts none, and the
// automatic solve waits until the element is first on screen (IntersectionObserver). It draws
// into a shadow root of the element (styles adopted, no inline styles), sizes to the element's
// box and pauses while off screen. Events (`solved`, `progress`, `frame`, `error`) are
// CustomEvents dispatched on the element. Every string that comes from a problem, a URL or an
// error goes into the DOM as textContent.
import { Playback, type LoopMode } from '../playback/clock';
import type { ColourMode } from '../scene/colors';
import { bounds, type Box } from '../scene/shape';
import { MorphView } from '../scene/view';
import { coreError, isSolverError } from '../session/errors';
import { LazySolver } from '../session/lazy';
import { MorphSession, type Preview } from '../session/session';
import { SolverClient } from '../solver/client';
import type { Init, Method, Problem, SolveOptions, StepEnergy } from '../solver/problem';
import type { PathResult, ProgressInfo, SolveInput } from '../solver/protocol';
import { keyFlat } from '../view3d/problem3';
import { WidgetDetail } from './detail';
import { PathFileError, readPathFile, type PathTarget } from './path-file';
import { ShellView } from './pane3d';
import {
  MorphError,
  fetchProblem,
  fetchText,
  toLoaded,
  type Loaded,
  type MorphErrorInfo,
  type ProblemInput,
  type ShellProblem,
} from './source';
import { adoptStyles } from './styles';

export type { PathResult, ProgressInfo } from '../solver/protocol';
export type { Init, Method, Problem } from '../solver/problem';
export type { ShellProblem } from './source';

/** The kind of a computed path: the least-energy path or a baseline. */
export type PathKind = 'physics' | 'linear' | 'arap';

/** A path file (`actual-morph/path`): its URL, its JSON text or the parsed object. */
export type PathFileInput = string | URL | object;

/** What is drawn: the least-energy path, a baseline, or all three side by side. */
export type ViewMode = 'physics' | 'linear' | 'arap' | 'compare';
/** `texture`: the source's colour bands carried by the correspondence; `strain`: energy-density heat map. */
export type ColourScheme = 'texture' | 'strain';

export interface MorphOptions {
  /** The problem: a problem file object or its JSON text. */
  problem?: ProblemInput;
  /** Or a URL of a problem file (ignored when `problem` is given). */
  src?: string | URL;
  /**
   * A precomputed path of that problem (`morph solve -o`, or a solved widget's
   * `exportPath()`): its URL, JSON text or object. Played as the physics path with no
   * solve and no worker.
   */
  pathFile?: PathFileInput;
  /** Optimiser (default `newton`). */
  method?: Method;
  /** Start path (default `linear`; the core switches to ARAP when it must). */
  init?: Init;
  /** Steps per key segment (default: the problem's `steps`, else 64). */
  steps?: number | null;
  /** Step energy, `paper` (Eq. 8) or `symmetric` (no snap on twists); default: the problem's `energy`, else `paper`. */
  energy?: StepEnergy | null;
  /** Default `physics`. */
  view?: ViewMode;
  /** Default `texture`. */
  colour?: ColourScheme;
  /** Play as soon as solved (default false). */
  autoplay?: boolean;
  /** `true`/`'loop'` wraps round, `'pingpong'` bounces, `false`/`'once'` stops at the end (default false). */
  loop?: boolean | LoopMode;
  /** Playback speed, 1 = 30 frames per second (default 1). */
  speed?: number;
  /** Show play/pause, a scrub bar and the frame number (default false). */
  controls?: boolean;
  /** Draw the element edges (default false). */
  wireframe?: boolean;
  /** Solve as soon as a problem is loaded and the element is first on screen (default true). */
  autoSolve?: boolean;
}

type EngineOptions = Required<Omit<MorphOptions, 'problem' | 'src' | 'pathFile'>>;

export interface SolvedDetail {
  /** The main path (the least-energy path, or the baseline of a `linear`/`arap` view). */
  path: PathResult;
  /** Every path computed for the current view. */
  paths: Partial<Record<PathKind, PathResult>>;
  /** Wall time of the solve, from request to result (ms). */
  ms: number;
}

export interface FrameDetail {
  frame: number;
  nFrames: number;
}

/** The events dispatched on the element. */
export interface MorphEventMap {
  solved: CustomEvent<SolvedDetail>;
  progress: CustomEvent<ProgressInfo>;
  frame: CustomEvent<FrameDetail>;
  error: CustomEvent<MorphErrorInfo>;
}

/** The handle createMorph returns. */
export interface Morph {
  /** The element the widget draws into and dispatches its events on. */
  readonly element: HTMLElement;
  /** The current main path (null before the first solve). */
  readonly path: PathResult | null;
  /** Every path computed for the current view. */
  readonly paths: Partial<Record<PathKind, PathResult>>;
  /** The loaded problem (normalised; a 3D one has `dim: 3`), or null. */
  readonly problem: Problem | ShellProblem | null;
  /** What is played: `coarse` (2D), `detail` (2D with outlines), `shell` (3D); null before a load. */
  readonly kind: 'coarse' | 'detail' | 'shell' | null;
  /** Solver workers this widget started (0 while it only plays a path file or waits to be seen). */
  readonly workersStarted: number;
  /** The frame the clock is on, and the frame last drawn on the canvas. */
  readonly frame: number;
  readonly drawnFrame: number;
  readonly nFrames: number;
  /** True while playing (or waiting to resume once back on screen). */
  readonly playing: boolean;
  readonly solving: boolean;
  /** The last error, cleared by a successful load/solve. */
  readonly error: MorphErrorInfo | null;
  readonly options: Readonly<EngineOptions>;
  /** Load a problem (object or JSON text) and optionally its path file; solves it (once on screen) unless `autoSolve` is false or the path is given. */
  load(problem: ProblemInput, pathFile?: PathFileInput): Promise<void>;
  /** Fetch a problem file (and a path file), then as `load`. */
  loadUrl(url: string | URL, pathFile?: PathFileInput): Promise<void>;
  /** Solve the loaded problem for the current view: resolves with the main path. */
  solve(): Promise<PathResult>;
  /** The current main path as a path file (`actual-morph/path`), made by the worker on request. */
  exportPath(): Promise<string>;
  play(): void;
  pause(): void;
  /** Show frame `frame` (clamped); does not change the play state. */
  seek(frame: number): void;
  /** Change options; re-solves when the method, init, steps or view need new paths. */
  set(options: Partial<EngineOptions>): void;
  /** Typed listener for the events dispatched on `element`; returns a function that removes it. */
  on<K extends keyof MorphEventMap>(type: K, listener: (event: MorphEventMap[K]) => void): () => void;
  /** End the worker, free the WebGL contexts and remove what the widget drew. */
  dispose(): void;
  readonly disposed: boolean;
}

const DEFAULTS: EngineOptions = {
  method: 'newton',
  init: 'linear',
  steps: null,
  energy: null,
  view: 'physics',
  colour: 'texture',
  autoplay: false,
  loop: false,
  speed: 1,
  controls: false,
  wireframe: false,
  autoSolve: true,
};

const KIND_TITLE: Record<PathKind, string> = {
  physics: 'Physics: least strain energy',
  linear: 'Linear blend',
  arap: 'ARAP interpolation',
};

function kindsOf(view: ViewMode): PathKind[] {
  return view === 'compare' ? ['physics', 'linear', 'arap'] : [view];
}

function superseded(): MorphError {
  return new MorphError('a newer load or solve replaced this one', 'superseded');
}

function loopMode(loop: boolean | LoopMode): LoopMode {
  return loop === true ? 'loop' : loop === false ? 'once' : loop;
}

function colourMode(c: ColourScheme): ColourMode {
  return c === 'strain' ? 'energy' : 'bands';
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, cls: string, part?: string): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  e.className = cls;
  if (part) e.part.add(...part.split(' '));
  return e;
}

function fmt(x: number): string {
  if (!Number.isFinite(x)) return '∞';
  return Math.abs(x) >= 1e-3 && Math.abs(x) < 1e4 ? x.toPrecision(3) : x.toExponential(2);
}

/** A path that just shows the key shapes (drawn until the first solve is done). */
function keysPath(l: Loaded): PathResult {
  const keys = l.problem.keys as number[][][];
  return drawnPath(new Float64Array(keys.flat(2)), keys[0]!.length, keys.length, l.problem.quads.length, l.dim);
}

/** A path to draw while the least-energy one is solved (the keys, or a 3D ladder level's path). */
function drawnPath(frames: Float64Array, nNodes: number, nFrames: number, nQuads: number, dim: 2 | 3, energy = 0): PathResult {
  return {
    kind: 'linear',
    nNodes,
    nFrames,
    nQuads,
    frames,
    ...(dim === 3 ? { dim: 3 } : {}),
    stepEnergy: new Float64Array(Math.max(0, nFrames - 1)),
    areaChange: new Float64Array(nFrames * nQuads),
    inverted: new Uint8Array(nFrames * nQuads),
    energyDensity: new Float64Array(Math.max(0, nFrames - 1) * nQuads),
    energy,
    worstAreaChange: 0,
    report: { method: 'none', init: 'none', levels: [], converged: false, total_ms: 0, notes: [] },
    pathJson: '',
    workerMs: 0,
  };
}

/** What a path file must match for this problem. */
function pathTarget(l: Loaded): PathTarget {
  if (l.dim === 3) return { dim: 3, nQuads: l.problem.quads.length, keys: l.problem.keys.map((_, k) => keyFlat(l.problem, k)) };
  return { dim: 2, nQuads: l.problem.quads.length, keys: l.problem.keys.map((k) => new Float64Array(k.flat())) };
}

/** One shown path: a 2D MorphView or a 3D ShellView. */
interface Pane {
  kind: PathKind;
  host: HTMLElement;
  view2: MorphView | null;
  view3: ShellView | null;
  label: HTMLElement | null;
  drawn: number;
}

class MorphImpl implements Morph {
  readonly element: HTMLElement;
  private readonly root: ShadowRoot;
  private readonly unadopt: () => void;
  private readonly dom: {
    wrap: HTMLElement;
    views: HTMLElement;
    controls: HTMLElement;
    play: HTMLButtonElement;
    scrub: HTMLInputElement;
    frameLabel: HTMLElement;
    status: HTMLElement;
    statusText: HTMLElement;
    statusBar: HTMLProgressElement;
    error: HTMLElement;
    empty: HTMLElement;
    legend: HTMLElement;
  };
  private opts: EngineOptions;
  /** The solver worker, started by the session's first request. */
  private readonly solver = new LazySolver(() => new SolverClient());
  /** Latest wins, the paths per kind and input (kept), progress, level previews, export. */
  private readonly session = new MorphSession(this.solver);
  private readonly pb = new Playback();
  private panes: Pane[] = [];
  private current: Loaded | null = null;
  /** What the session solves for the current problem and solve options (a new object when they change). */
  private input: SolveInput | null = null;
  private quads = new Uint32Array(0);
  private source = new Float64Array(0);
  /** The paths of `input` the session has given so far (what the panes draw). */
  private got: Partial<Record<PathKind, PathResult>> = {};
  /** The key shapes, drawn until the first path is there. */
  private preview: PathResult | null = null;
  /** 3D: the latest ladder level's path of the solve in flight (drawn in the physics pane). */
  private level: { path: PathResult; of: Preview } | null = null;
  /** The paths on screen (kept while a re-solve with other options runs). */
  private shown: Partial<Record<PathKind, PathResult>> = {};
  private readonly detail = new WidgetDetail();
  private fetchAbort: AbortController | null = null;
  private pendingFetch: Promise<unknown> | null = null;
  /** The solve of a view in flight (shared by a second solve() of the same input and view). */
  private running: { input: SolveInput; view: ViewMode; promise: Promise<PathResult> } | null = null;
  /** The least-energy solve in flight (shared by the views that need it). */
  private physicsRun: { input: SolveInput; promise: Promise<PathResult> } | null = null;
  private lastError: MorphErrorInfo | null = null;
  private lastFrame = -1;
  private visible = typeof IntersectionObserver === 'undefined';
  /** The element has been on screen (the automatic solve waits for it). */
  private seen = typeof IntersectionObserver === 'undefined';
  private autoSolvePending = false;
  private resumeOnVisible = false;
  private readonly io: IntersectionObserver | null;
  private isDisposed = false;
  private listeners: (() => void)[] = [];

  constructor(element: HTMLElement, options: MorphOptions) {
    this.element = element;
    this.root = shadowFor(element);
    this.unadopt = adoptStyles(this.root);
    const { problem, src, pathFile, ...rest } = options;
    this.opts = { ...DEFAULTS, ...stripUndefined(rest) };

    const wrap = el('div', 'am', 'root');
    wrap.setAttribute('role', 'group');
    wrap.setAttribute('aria-label', 'Actual Morph animation');
    const views = el('div', 'am-views', 'views');
    const controls = el('div', 'am-controls', 'controls');
    const play = el('button', 'am-play', 'play');
    play.type = 'button';
    const scrub = el('input', 'am-scrub', 'scrub');
    scrub.type = 'range';
    scrub.min = '0';
    scrub.max = '0';
    scrub.step = '1';
    scrub.value = '0';
    scrub.setAttribute('aria-label', 'Frame');
    const frameLabel = el('span', 'am-frame', 'frame');
    controls.append(play, scrub, frameLabel);
    const status = el('div', 'am-status', 'status');
    status.setAttribute('role', 'status');
    const statusBar = el('progress', '');
    const statusText = el('span', '');
    status.append(statusBar, statusText);
    status.hidden = true;
    const error = el('div', 'am-error', 'error');
    error.setAttribute('role', 'alert');
    error.hidden = true;
    const empty = el('div', 'am-empty', 'empty');
    empty.textContent = 'No problem loaded';
    const legend = el('div', 'am-legend', 'legend');
    const lo = el('span', '');
    lo.textContent = 'low';
    const hi = el('span', '');
    hi.textContent = 'high strain energy';
    legend.append(lo, el('span', 'am-legend-bar'), hi);
    views.append(status, legend, empty);
    wrap.append(views, controls, error);
    this.root.append(wrap);
    this.dom = { wrap, views, controls, play, scrub, frameLabel, status, statusText, statusBar, error, empty, legend };

    play.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    scrub.addEventListener('input', () => {
      this.pause();
      this.seek(Number(scrub.value));
    });

    this.pb.mode = loopMode(this.opts.loop);
    this.pb.speed = this.opts.speed;
    this.pb.onFrame = (f) => this.onFrame(f);
    this.pb.onState = () => this.updateControls();

    this.updateControls();
    this.detail.onImageReady = () => this.element.setAttribute('data-detail', 'image');

    if (typeof IntersectionObserver !== 'undefined') {
      this.io = new IntersectionObserver((entries) => {
        const e = entries[entries.length - 1];
        if (e) this.setVisible(e.isIntersecting);
      });
      this.io.observe(element);
    } else this.io = null;

    this.listen();
    if (problem !== undefined) void this.load(problem, pathFile).catch(() => {});
    else if (src !== undefined) void this.loadUrl(src, pathFile).catch(() => {});
  }

  // ------------------------------------------------------------------ state

  get path(): PathResult | null {
    const k = this.mainKind();
    return this.got[k] ?? this.shown[k] ?? null;
  }
  get paths(): Partial<Record<PathKind, PathResult>> {
    return { ...this.shown, ...this.got };
  }
  get problem(): Problem | ShellProblem | null {
    return this.current?.problem ?? null;
  }
  get kind(): 'coarse' | 'detail' | 'shell' | null {
    const c = this.current;
    return !c ? null : c.dim === 3 ? 'shell' : c.detail ? 'detail' : 'coarse';
  }
  get workersStarted(): number {
    return this.solver.current?.starts ?? 0;
  }
  get frame(): number {
    return this.pb.frame;
  }
  get drawnFrame(): number {
    return this.panes[0]?.drawn ?? -1;
  }
  get nFrames(): number {
    return this.path?.nFrames ?? 0;
  }
  get playing(): boolean {
    return this.pb.playing || this.resumeOnVisible;
  }
  get solving(): boolean {
    return this.running !== null;
  }
  get error(): MorphErrorInfo | null {
    return this.lastError;
  }
  get options(): Readonly<EngineOptions> {
    return { ...this.opts };
  }
  get disposed(): boolean {
    return this.isDisposed;
  }

  // ------------------------------------------------------------------ loading and solving

  async load(input: ProblemInput, pathFile?: PathFileInput): Promise<void> {
    this.checkAlive();
    this.fetchAbort?.abort();
    const abort = new AbortController();
    this.fetchAbort = abort;
    this.pendingFetch = null;
    let l: Loaded;
    try {
      l = toLoaded(input, document.baseURI);
    } catch (e) {
      this.fail(e);
      throw e;
    }
    await this.accept(l, pathFile, abort);
  }

  async loadUrl(url: string | URL, pathFile?: PathFileInput): Promise<void> {
    this.checkAlive();
    this.fetchAbort?.abort();
    const abort = new AbortController();
    this.fetchAbort = abort;
    this.setStatus(`Loading ${String(url)}…`);
    const l = await this.settle(fetchProblem(url, abort.signal), abort);
    if (l) await this.accept(l, pathFile, abort);
  }

  /**
   * Wait for a file of the load `abort` belongs to (solve() waits for it too): undefined when
   * a newer load or dispose made it moot; a failure is shown in the box and rethrown.
   */
  private async settle<T>(p: Promise<T>, abort: AbortController): Promise<T | undefined> {
    this.pendingFetch = p;
    // Kept pending until the problem is set (accept()), so a solve() waiting on it finds it.
    const moot = () => {
      const m = abort.signal.aborted || this.isDisposed;
      if (m && this.pendingFetch === p) this.pendingFetch = null;
      return m;
    };
    try {
      const v = await p;
      return moot() ? undefined : v;
    } catch (e) {
      if (moot()) return undefined;
      if (this.pendingFetch === p) this.pendingFetch = null;
      this.setStatus(null);
      this.fail(e);
      throw e;
    }
  }

  /** Take a loaded problem (and its path file); solve it unless the path is given. */
  private async accept(l: Loaded, pathFile: PathFileInput | undefined, abort: AbortController): Promise<void> {
    let given: PathResult | null = null;
    if (pathFile !== undefined) {
      const r = await this.settle(this.readPath(pathFile, l, abort.signal), abort);
      if (!r) return;
      given = r;
    }
    this.fetchAbort = null;
    this.pendingFetch = null;
    this.setProblem(l, given);
    if (this.current?.dim === 2 && this.current.detail) void this.buildDetail(this.current);
    if (given) await this.solveQuietly();
    else if (this.opts.autoSolve) await this.autoSolve();
  }

  private async readPath(input: PathFileInput, l: Loaded, signal: AbortSignal): Promise<PathResult> {
    let data: string | object = input;
    let name = 'the path file';
    if (input instanceof URL || (typeof input === 'string' && !input.trimStart().startsWith('{'))) {
      name = `“${String(input)}”`;
      data = (await fetchText(input, signal)).text;
    }
    try {
      return readPathFile(data, pathTarget(l));
    } catch (e) {
      if (e instanceof PathFileError) throw new MorphError(`${name}: ${e.message}`, e.code);
      throw e;
    }
  }

  /** The automatic solve: now if the element has been on screen, else when it first is. */
  private async autoSolve(): Promise<void> {
    if (!this.seen) {
      this.autoSolvePending = true;
      this.setStatus('Solves when scrolled into view');
      return;
    }
    await this.solveQuietly();
  }

  /** Solve; a superseded solve is not a failure of `load`. */
  private async solveQuietly(): Promise<void> {
    try {
      await this.solve();
    } catch (e) {
      if (!(e instanceof MorphError && (e.code === 'superseded' || e.code === 'disposed'))) throw e;
    }
  }

  private setProblem(l: Loaded, given: PathResult | null): void {
    const dimChanged = this.current?.dim !== l.dim;
    this.detail.clear();
    this.element.removeAttribute('data-detail');
    this.current = l;
    // The solve in flight (if any) was for the old problem.
    this.session.reset();
    this.input = this.inputOf(l);
    this.got = {};
    if (given) {
      this.session.restore(given, this.input);
      this.got.physics = given;
    }
    this.autoSolvePending = false;
    this.lastError = null;
    this.dom.error.hidden = true;
    this.dom.empty.hidden = true;
    this.quads = new Uint32Array(l.problem.quads.flat());
    this.source = l.dim === 2 ? new Float64Array(l.problem.keys[0]!.flat()) : new Float64Array(0);
    this.shown = {};
    this.preview = keysPath(l);
    this.level = null;
    this.pb.pause();
    this.resumeOnVisible = false;
    this.pb.seek(0);
    if (dimChanged || !this.panes.length) this.buildPanes();
    this.show();
  }

  private async buildDetail(l: Loaded & { dim: 2 }): Promise<void> {
    try {
      await this.detail.build(l.problem, l.detail!, l.base, this.views2(), this.opts.wireframe);
      if (l !== this.current || this.isDisposed) return;
      this.refit();
      if (!this.detail.imageReady) this.element.setAttribute('data-detail', 'outline');
    } catch (e) {
      if (l === this.current && !this.isDisposed) this.fail(e, 'Could not build the detailed shape');
    }
  }

  private views2(): MorphView[] {
    return this.panes.flatMap((p) => (p.view2 ? [p.view2] : []));
  }

  /** The session's input for `l` under the current solve options (3D: the file's text, as the core reads it). */
  private inputOf(l: Loaded): SolveInput {
    const options: SolveOptions = { method: this.opts.method, init: this.opts.init };
    if (this.opts.steps !== null && this.opts.steps !== undefined) options.steps = this.opts.steps;
    if (this.opts.energy === 'paper' || this.opts.energy === 'symmetric') options.energy = this.opts.energy;
    return l.dim === 2
      ? { kind: 'plane', problem: l.problem, options }
      : { kind: 'text', text: l.text, optionsJson: JSON.stringify(options) };
  }

  /** The session's events: progress into the status line and `progress` events; 3D ladder levels into the physics pane. */
  private listen(): void {
    this.session.on('progress', (p) => {
      // A solve of options no longer chosen may run on (its path is kept for later): it shows nothing.
      if (this.session.input !== this.input) return;
      this.setStatus(`Solving… level ${p.level + 1} of ${p.nLevels} · ${p.frames} frames`, p.level + 1, p.nLevels);
      const { level, nLevels, steps, frames, iteration, energy } = p;
      this.emit('progress', { level, nLevels, steps, frames, iteration, energy });
    });
    this.session.on('level', (l) => {
      const c = this.current;
      if (c?.dim !== 3 || l.input !== this.input || this.got.physics) return;
      const nNodes = c.problem.keys[0]!.length;
      if (l.nFrames < 1 || l.frames.length !== l.nFrames * nNodes * 3) return; // not a path of this mesh
      this.level = { path: drawnPath(l.frames, nNodes, l.nFrames, c.problem.quads.length, 3, l.energy), of: l };
      this.show();
      // Play the previews from the first level on when the widget plays as soon as solved.
      if (l.level === 1 && this.opts.autoplay && this.visible) this.pb.play();
    });
    // A failed solve drops its previews (runSolve shows the error).
    this.session.on('error', () => {
      if (!this.level) return;
      this.level = null;
      this.show();
    });
  }

  exportPath(): Promise<string> {
    const p = this.path;
    if (!p) return Promise.reject(new MorphError('nothing is solved yet', 'no-path'));
    return this.session.exportPath(p);
  }

  solve(): Promise<PathResult> {
    if (this.isDisposed) return Promise.reject(new MorphError('the widget was disposed', 'disposed'));
    // A problem or path file still on its way: solve it once it is here.
    const fetching = this.pendingFetch;
    if (fetching)
      return fetching.then(
        () => this.solve(),
        (e: unknown) => {
          // Aborted by a newer load: solve that one instead.
          if (e instanceof DOMException && e.name === 'AbortError') return this.solve();
          throw e;
        },
      );
    this.autoSolvePending = false;
    const input = this.input;
    if (!input) return Promise.reject(new MorphError('no problem loaded', 'no-problem'));
    // The same solve already running (e.g. the automatic one after a load): share it.
    const view = this.opts.view;
    if (this.running?.input === input && this.running.view === view) return this.running.promise;
    const done = () => {
      if (this.running?.promise === promise) this.running = null;
    };
    const promise = this.runSolve(input, done);
    this.running = { input, view, promise };
    promise.then(done, done);
    return promise;
  }

  /** Ask the session for the paths of the current view; `done` runs before the result is shown or the error reported. */
  private runSolve(input: SolveInput, done: () => void): Promise<PathResult> {
    const kinds = this.kinds();
    const view = this.opts.view;
    const t0 = performance.now();
    if (kinds.some((k) => !this.got[k]))
      this.setStatus(kinds.includes('physics') && !this.got.physics ? 'Solving…' : 'Computing baselines…');
    // The baselines' requests go first (the solve's waits on the session's kept-path check): the worker answers them quickly.
    const paths = Promise.all(kinds.map((k) => (k === 'physics' ? this.physics(input) : this.baseline(k, input))));
    return paths.then(
      (rs) => {
        done();
        if (this.isDisposed) throw new MorphError('the widget was disposed', 'disposed');
        const main = rs[kinds.includes('physics') ? kinds.indexOf('physics') : 0]!;
        if (input !== this.input) throw superseded();
        kinds.forEach((k, i) => {
          this.got[k] = rs[i]!;
        });
        // A newer solve of another view shows the paths.
        if (view !== this.opts.view) return main;
        this.setStatus(null);
        this.lastError = null;
        this.dom.error.hidden = true;
        this.preview = null;
        this.level = null;
        this.show();
        const path = this.path!;
        this.emit('solved', { path, paths: this.paths, ms: performance.now() - t0 });
        if (this.opts.autoplay) this.play();
        return path;
      },
      (e: unknown) => {
        done();
        if (this.isDisposed || isSolverError(e, 'disposed')) throw new MorphError('the widget was disposed', 'disposed');
        const err = coreError(e);
        // Only a replaced request is silent: the widget never cancels, so any other error
        // (`cancelled` included) is a real failure and is shown.
        if (err.code === 'superseded' || input !== this.input) throw superseded();
        this.setStatus(null);
        this.fail(err);
        throw new MorphError(err.message, err.code, err);
      },
    );
  }

  /** The least-energy path of `input`: kept by the session (solved before, or a path file), else solved now. */
  private physics(input: SolveInput): Promise<PathResult> {
    if (this.physicsRun?.input === input) return this.physicsRun.promise;
    const promise = (async () => {
      const kept = await this.session.path('physics', input);
      if (kept) return kept;
      if (input !== this.input) throw superseded(); // the options changed meanwhile: no solve
      const before = this.session.error;
      const r = await this.session.solve({ input, levels: input.kind === 'text' });
      if (r) return r;
      // Null: this solve failed (the session's error is new) or a newer one replaced it.
      const err = this.session.error;
      throw err && err !== before && this.session.input === input ? err : superseded();
    })();
    this.physicsRun = { input, promise };
    const clear = () => {
      if (this.physicsRun?.promise === promise) this.physicsRun = null;
    };
    promise.then(clear, clear);
    return promise;
  }

  /** A baseline of `input`, computed once by the session and kept. */
  private async baseline(kind: 'linear' | 'arap', input: SolveInput): Promise<PathResult> {
    const r = await this.session.path(kind, input);
    if (!r) throw superseded();
    return r;
  }

  private fail(e: unknown, what?: string): void {
    if (this.isDisposed) return;
    const err = coreError(e);
    const info: MorphErrorInfo = { message: err.message, code: err.code };
    for (const k of ['quad', 'node', 'key'] as const) if (err[k] !== undefined) info[k] = err[k];
    this.lastError = info;
    const box = this.dom.error;
    const title = el('strong', '');
    title.textContent =
      what ??
      (info.code === 'load-failed'
        ? 'Could not load the morph'
        : info.code === 'bad-problem'
          ? 'Not a problem file'
          : info.code === 'bad-path' || info.code === 'path-mismatch'
            ? 'Not a path of this problem'
            : 'Could not solve the morph');
    const msg = el('span', 'am-error-message');
    msg.textContent = info.message;
    const where = [
      info.quad !== undefined ? `quad ${info.quad}` : '',
      info.node !== undefined ? `node ${info.node}` : '',
      info.key !== undefined ? `key ${info.key}` : '',
    ]
      .filter(Boolean)
      .join(', ');
    const code = el('span', 'am-error-code');
    code.textContent = where ? `${info.code} (${where})` : info.code;
    box.replaceChildren(title, msg, code);
    box.hidden = false;
    this.dom.empty.hidden = true;
    this.emit('error', info);
  }

  // ------------------------------------------------------------------ playback

  play(): void {
    this.checkAlive();
    if (!this.path) {
      this.resumeOnVisible = false;
      return;
    }
    if (!this.visible) {
      this.resumeOnVisible = true;
      this.updateControls();
      return;
    }
    this.pb.play();
  }

  pause(): void {
    this.resumeOnVisible = false;
    this.pb.pause();
    this.updateControls();
  }

  seek(frame: number): void {
    this.checkAlive();
    if (!Number.isFinite(frame)) return;
    this.pb.seek(frame);
  }

  private setVisible(v: boolean): void {
    if (this.isDisposed || v === this.visible) return;
    this.visible = v;
    if (v && !this.seen) {
      this.seen = true;
      if (this.autoSolvePending && this.current) {
        this.setStatus(null);
        void this.solveQuietly().catch(() => {});
      }
    }
    if (!v && this.pb.playing) {
      this.pb.pause();
      this.resumeOnVisible = true;
    } else if (v && this.resumeOnVisible) {
      this.resumeOnVisible = false;
      if (this.path) this.pb.play();
    }
    this.updateControls();
  }

  private onFrame(f: number): void {
    for (const p of this.panes) {
      p.view2?.setFrame(f);
      p.view3?.setFrame(f);
    }
    this.updateControls();
    const n = this.path?.nFrames ?? 0;
    if (n > 0 && f !== this.lastFrame) {
      this.lastFrame = f;
      this.emit('frame', { frame: f, nFrames: n });
    }
  }

  // ------------------------------------------------------------------ options

  set(options: Partial<EngineOptions>): void {
    this.checkAlive();
    const before = this.opts;
    this.opts = { ...this.opts, ...stripUndefined(options) };
    const o = this.opts;
    this.pb.mode = loopMode(o.loop);
    this.pb.speed = Number.isFinite(o.speed) && o.speed > 0 ? o.speed : 1;
    if (o.view !== before.view) {
      this.buildPanes();
      this.show();
    }
    if (o.colour !== before.colour || o.wireframe !== before.wireframe) this.applyStyle();
    if (o.controls !== before.controls) this.updateControls();
    const newInput = o.method !== before.method || o.init !== before.init || o.steps !== before.steps || o.energy !== before.energy;
    if (newInput && this.current) {
      // Other paths: the session has them if they were solved before, else solves them.
      this.input = this.inputOf(this.current);
      this.got = {};
    }
    if ((newInput || o.view !== before.view) && this.current && o.autoSolve && this.kinds().some((k) => !this.got[k]))
      void this.autoSolve().catch(() => {});
    if (o.autoplay && !before.autoplay && this.path) this.play();
  }

  // ------------------------------------------------------------------ drawing

  /** The paths of the current view (3D has no ARAP: compare is physics and linear blend, `arap` shows physics). */
  private kinds(): PathKind[] {
    const k = kindsOf(this.opts.view);
    if (this.current?.dim !== 3) return k;
    const three = k.filter((x) => x !== 'arap');
    return three.length ? three : ['physics'];
  }

  private mainKind(): PathKind {
    return this.opts.view === 'compare' ? 'physics' : this.opts.view === 'arap' && this.current?.dim === 3 ? 'physics' : this.opts.view;
  }

  private buildPanes(): void {
    for (const p of this.panes) disposePane(p);
    this.panes = [];
    const kinds = this.kinds();
    const three = this.current?.dim === 3;
    this.dom.views.classList.toggle('am-labelled', kinds.length > 1);
    for (const kind of kinds) {
      const host = el('div', 'am-view', `view view-${kind}`);
      host.dataset.kind = kind;
      this.dom.views.insertBefore(host, this.dom.status);
      let label: HTMLElement | null = null;
      const pane: Pane = { kind, host, view2: null, view3: null, label, drawn: -1 };
      if (three) {
        pane.view3 = new ShellView(host);
        pane.view3.onDrawn = (f) => (pane.drawn = f);
      } else {
        pane.view2 = new MorphView(host);
        pane.view2.onDrawn = (f) => (pane.drawn = f);
      }
      if (kinds.length > 1) {
        label = el('div', 'am-label', 'label');
        host.append(label);
        pane.label = label;
      }
      this.panes.push(pane);
    }
    if (this.detail.active) this.detail.attach(this.views2(), this.opts.wireframe);
    this.applyStyle();
  }

  private applyStyle(): void {
    for (const p of this.panes) {
      p.view2?.setStyle({ colour: colourMode(this.opts.colour), wireframe: this.opts.wireframe, onionEvery: 0 });
      p.view3?.setStyle(this.opts.wireframe || !this.detail.active);
    }
    this.detail.setWireframe(this.opts.wireframe);
    this.dom.legend.hidden = this.opts.colour !== 'strain' || !this.path || this.current?.dim === 3 || this.detail.active;
  }

  /** Fit every view to the shown paths (and the detailed outlines). */
  private refit(): void {
    const shown = this.panes.map((p) => this.drawn(p.kind)).filter((r): r is PathResult => !!r);
    if (!shown.length || this.current?.dim !== 2) return;
    let box: Box | undefined;
    for (const r of shown) box = bounds(r.frames, box);
    const extra = this.detail.box;
    if (extra) box = bounds([extra.minX, extra.minY, extra.maxX, extra.maxY], box);
    for (const p of this.panes) p.view2?.fit(box!);
  }

  /** What a pane of `kind` draws: its path, else (physics) the latest 3D ladder level, else the keys. */
  private drawn(kind: PathKind): PathResult | null {
    return this.got[kind] ?? (kind === 'physics' ? this.level?.path : null) ?? this.preview;
  }

  /** Put the current paths (or the key preview) into the panes. */
  private show(): void {
    const l = this.current;
    if (!l) return;
    const shown: [Pane, PathResult][] = [];
    for (const p of this.panes) {
      const r = this.drawn(p.kind);
      if (r) shown.push([p, r]);
      else if (p.label && !p.label.hasChildNodes()) p.label.textContent = `${KIND_TITLE[p.kind]}: computing…`;
    }
    if (!shown.length) return;
    const nFrames = shown[0]![1].nFrames;
    const keys3 = l.dim === 3 ? l.problem.keys.map((_, k) => keyFlat(l.problem, k)) : [];
    for (const [p, r] of shown) {
      const level = r === this.level?.path ? this.level.of : null;
      if (r !== this.preview && !level) this.shown[p.kind] = r;
      p.view2?.setData({ quads: this.quads, source: this.source, result: r }, false);
      p.view3?.setData(this.quads, r, keys3, true);
      if (p.label) {
        const t = el('strong', '');
        t.textContent = KIND_TITLE[p.kind];
        const s = el('span', '');
        s.textContent =
          r === this.preview
            ? 'computing…'
            : level
              ? `ladder level ${level.level}/${level.nLevels || '?'}: U = ${fmt(r.energy)} · solving…`
              : `U = ${fmt(r.energy)} · worst area change ${(100 * r.worstAreaChange).toFixed(1)} %`;
        p.label.replaceChildren(t, s);
      }
    }
    this.refit();
    this.pb.setFrames(nFrames);
    this.dom.scrub.max = String(Math.max(0, nFrames - 1));
    this.applyStyle();
    this.onFrame(this.pb.frame);
  }

  private setStatus(text: string | null, value?: number, max?: number): void {
    const s = this.dom.status;
    s.hidden = text === null;
    this.dom.statusText.textContent = text ?? '';
    if (value !== undefined && max !== undefined) {
      this.dom.statusBar.max = max;
      this.dom.statusBar.value = value;
    } else this.dom.statusBar.removeAttribute('value');
  }

  private updateControls(): void {
    const d = this.dom;
    d.controls.hidden = !this.opts.controls;
    const n = this.path?.nFrames ?? 0;
    const playing = this.playing;
    d.play.textContent = playing ? '❚❚' : '▶';
    d.play.setAttribute('aria-label', playing ? 'Pause' : 'Play');
    d.play.disabled = n === 0;
    d.scrub.disabled = n === 0;
    d.scrub.value = String(this.pb.frame);
    d.frameLabel.textContent = n ? `${this.pb.frame} / ${n - 1}` : '– / –';
    this.element.toggleAttribute('data-playing', playing);
  }

  private emit<K extends keyof MorphEventMap>(type: K, detail: MorphEventMap[K]['detail']): void {
    // `error` does not bubble: a bubbling `error` would reach window.onerror handlers.
    this.element.dispatchEvent(new CustomEvent(type, { detail, bubbles: type !== 'error', composed: false }));
  }

  on<K extends keyof MorphEventMap>(type: K, listener: (event: MorphEventMap[K]) => void): () => void {
    const l = listener as unknown as EventListener;
    this.element.addEventListener(type, l);
    const off = () => this.element.removeEventListener(type, l);
    this.listeners.push(off);
    return off;
  }

  private checkAlive(): void {
    if (this.isDisposed) throw new MorphError('the widget was disposed', 'disposed');
  }

  dispose(): void {
    if (this.isDisposed) return;
    this.isDisposed = true;
    this.fetchAbort?.abort();
    this.pb.pause();
    this.pb.onFrame = () => {};
    this.pb.onState = () => {};
    this.io?.disconnect();
    this.session.dispose();
    this.detail.dispose();
    for (const p of this.panes) disposePane(p);
    this.panes = [];
    this.dom.wrap.remove();
    this.unadopt();
    this.element.removeAttribute('data-playing');
    this.element.removeAttribute('data-detail');
    this.got = {};
    this.shown = {};
    this.preview = null;
    this.level = null;
    // Listeners added with on() go at the end of this task, after a last event they may want.
    const offs = this.listeners;
    this.listeners = [];
    queueMicrotask(() => {
      for (const off of offs) off();
    });
  }
}

function disposePane(p: Pane): void {
  if (p.view2) disposeView(p.view2);
  p.view3?.dispose();
  p.host.remove();
}

/** Free a view and its WebGL context now (not at garbage collection: browsers cap live contexts). */
function disposeView(v: MorphView): void {
  const gl = v.renderer.getContext();
  v.dispose();
  gl.getExtension('WEBGL_lose_context')?.loseContext();
}

/** The shadow root to draw into: the element's own open one, a new one, or one on a child. */
function shadowFor(element: HTMLElement): ShadowRoot {
  if (element.shadowRoot) return element.shadowRoot;
  try {
    return element.attachShadow({ mode: 'open' });
  } catch {
    // Elements that cannot host a shadow root (e.g. <canvas>, <li>): draw into a child div.
    const child = document.createElement('div');
    child.className = 'actual-morph-host';
    element.append(child);
    return child.attachShadow({ mode: 'open' });
  }
}

function stripUndefined<T extends object>(o: T): Partial<T> {
  const out: Partial<T> = {};
  for (const [k, v] of Object.entries(o)) if (v !== undefined) (out as Record<string, unknown>)[k] = v;
  return out;
}

/**
 * Make `element` an Actual Morph widget: it draws into the element's shadow root (creating
 * one if the element has none), solves in its own worker and plays back.
 *
 * ```js
 * import { createMorph } from 'actual-morph';
 * const morph = createMorph(document.querySelector('#box'), { src: 'bar.json', autoplay: true, loop: true });
 * const path = await morph.solve();
 * morph.seek(path.nFrames - 1);
 * morph.dispose();
 * ```
 */
export function createMorph(element: HTMLElement, options: MorphOptions = {}): Morph {
  return new MorphImpl(element, options);
}
