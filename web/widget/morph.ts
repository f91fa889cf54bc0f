// createMorph(element, options): the widget's engine. It owns one solver worker (through
// the app's SolverClient), one three.js MorphView per shown path (the app's drawing through
// the bilinear shape functions) and one Playback clock. It draws into a shadow root of the
// element (styles adopted, no inline styles), sizes to the element's box (each view has a
// ResizeObserver) and pauses while the element is off screen (IntersectionObserver). Events
// (`solved`, `progress`, `frame`, `error`) are CustomEvents dispatched on the element.
// Every string that comes from a problem, a URL or an error goes into the DOM as textContent.
import { Playback, type LoopMode } from '../playback/clock';
import type { ColourMode } from '../scene/colors';
import { bounds, type Box } from '../scene/shape';
import { MorphView } from '../scene/view';
import { SolverClient, isSolverError } from '../solver/client';
import type { Init, Method, Problem, SolveOptions, StepEnergy } from '../solver/problem';
import type { PathResult, ProgressInfo } from '../solver/protocol';
import { MorphError, errorInfo, fetchProblem, toProblem, type MorphErrorInfo, type ProblemInput } from './source';
import { adoptStyles } from './styles';

export type { PathResult, ProgressInfo } from '../solver/protocol';
export type { Init, Method, Problem } from '../solver/problem';

/** What is drawn: the least-energy path, a baseline, or all three side by side. */
export type ViewMode = 'physics' | 'linear' | 'arap' | 'compare';
/** `texture`: the source's colour bands carried by the correspondence; `strain`: energy-density heat map. */
export type ColourScheme = 'texture' | 'strain';
/** The kind of a computed path. */
export type PathKind = 'physics' | 'linear' | 'arap';

export interface MorphOptions {
  /** The problem: a problem file object or its JSON text. */
  problem?: ProblemInput;
  /** Or a URL of a problem file (ignored when `problem` is given). */
  src?: string | URL;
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
  /** Solve as soon as a problem is loaded (default true). */
  autoSolve?: boolean;
}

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
  /** The loaded problem (normalised), or null. */
  readonly problem: Problem | null;
  /** The frame the clock is on, and the frame last drawn on the canvas. */
  readonly frame: number;
  readonly drawnFrame: number;
  readonly nFrames: number;
  /** True while playing (or waiting to resume once back on screen). */
  readonly playing: boolean;
  readonly solving: boolean;
  /** The last error, cleared by a successful load/solve. */
  readonly error: MorphErrorInfo | null;
  readonly options: Readonly<Required<Omit<MorphOptions, 'problem' | 'src'>>>;
  /** Load a problem (object or JSON text); solves it unless `autoSolve` is false. */
  load(problem: ProblemInput): Promise<void>;
  /** Fetch a problem file, then as `load`. */
  loadUrl(url: string | URL): Promise<void>;
  /** Solve the loaded problem for the current view: resolves with the main path. */
  solve(): Promise<PathResult>;
  play(): void;
  pause(): void;
  /** Show frame `frame` (clamped); does not change the play state. */
  seek(frame: number): void;
  /** Change options; re-solves when the method, init, steps or view need new paths. */
  set(options: Partial<Omit<MorphOptions, 'problem' | 'src'>>): void;
  /** Typed listener for the events dispatched on `element`; returns a function that removes it. */
  on<K extends keyof MorphEventMap>(type: K, listener: (event: MorphEventMap[K]) => void): () => void;
  /** End the worker, free the WebGL contexts and remove what the widget drew. */
  dispose(): void;
  readonly disposed: boolean;
}

const DEFAULTS: Required<Omit<MorphOptions, 'problem' | 'src'>> = {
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

/** A path that just shows the key shapes (drawn while the first solve runs). */
function keysPath(p: Problem): PathResult {
  const nNodes = p.keys[0]!.length;
  const nFrames = p.keys.length;
  const nQuads = p.quads.length;
  const frames = new Float64Array(p.keys.flat(2));
  return {
    kind: 'linear',
    nNodes,
    nFrames,
    nQuads,
    frames,
    stepEnergy: new Float64Array(Math.max(0, nFrames - 1)),
    areaChange: new Float64Array(nFrames * nQuads),
    inverted: new Uint8Array(nFrames * nQuads),
    energyDensity: new Float64Array(Math.max(0, nFrames - 1) * nQuads),
    energy: 0,
    worstAreaChange: 0,
    report: { method: 'none', init: 'none', levels: [], converged: false, total_ms: 0, notes: [] },
    pathJson: '',
    workerMs: 0,
  };
}

interface Pane {
  kind: PathKind;
  host: HTMLElement;
  view: MorphView;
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
  private opts: Required<Omit<MorphOptions, 'problem' | 'src'>>;
  private client: SolverClient;
  private readonly pb = new Playback();
  private panes: Pane[] = [];
  private current: Problem | null = null;
  private quads = new Uint32Array(0);
  private source = new Float64Array(0);
  /** Paths for the current problem and solve options (`sig`). */
  private cache: { sig: string; paths: Partial<Record<PathKind, PathResult>> } = { sig: '', paths: {} };
  private preview: PathResult | null = null;
  /** The paths on screen (kept while a re-solve with other options runs). */
  private shown: Partial<Record<PathKind, PathResult>> = {};
  private generation = 0;
  private problemId = 0;
  private inFlight = 0;
  private fetchAbort: AbortController | null = null;
  private pendingFetch: Promise<Problem> | null = null;
  private running: { key: string; promise: Promise<PathResult> } | null = null;
  private lastError: MorphErrorInfo | null = null;
  private lastFrame = -1;
  private visible = typeof IntersectionObserver === 'undefined';
  private resumeOnVisible = false;
  private readonly io: IntersectionObserver | null;
  private isDisposed = false;
  private listeners: (() => void)[] = [];

  constructor(element: HTMLElement, options: MorphOptions) {
    this.element = element;
    this.root = shadowFor(element);
    this.unadopt = adoptStyles(this.root);
    const { problem, src, ...rest } = options;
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

    this.client = new SolverClient();
    this.buildPanes();
    this.applyStyle();
    this.updateControls();

    if (typeof IntersectionObserver !== 'undefined') {
      this.io = new IntersectionObserver((entries) => {
        const e = entries[entries.length - 1];
        if (e) this.setVisible(e.isIntersecting);
      });
      this.io.observe(element);
    } else this.io = null;

    if (problem !== undefined) void this.load(problem).catch(() => {});
    else if (src !== undefined) void this.loadUrl(src).catch(() => {});
  }

  // ------------------------------------------------------------------ state

  get path(): PathResult | null {
    const k = this.mainKind();
    return this.cache.paths[k] ?? this.shown[k] ?? null;
  }
  get paths(): Partial<Record<PathKind, PathResult>> {
    return { ...this.shown, ...this.cache.paths };
  }
  get problem(): Problem | null {
    return this.current;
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
    return this.inFlight > 0;
  }
  get error(): MorphErrorInfo | null {
    return this.lastError;
  }
  get options(): Readonly<Required<Omit<MorphOptions, 'problem' | 'src'>>> {
    return { ...this.opts };
  }
  get disposed(): boolean {
    return this.isDisposed;
  }

  // ------------------------------------------------------------------ loading and solving

  async load(input: ProblemInput): Promise<void> {
    this.checkAlive();
    this.fetchAbort?.abort();
    this.fetchAbort = null;
    this.pendingFetch = null;
    let p: Problem;
    try {
      p = toProblem(input);
    } catch (e) {
      this.fail(e);
      throw e;
    }
    this.setProblem(p);
    if (this.opts.autoSolve) await this.solveQuietly();
  }

  async loadUrl(url: string | URL): Promise<void> {
    this.checkAlive();
    this.fetchAbort?.abort();
    const abort = new AbortController();
    this.fetchAbort = abort;
    const gen = ++this.generation;
    this.setStatus(`Loading ${String(url)}…`);
    const fetching = fetchProblem(url, abort.signal);
    this.pendingFetch = fetching;
    let p: Problem;
    try {
      p = await fetching;
    } catch (e) {
      if (abort.signal.aborted || this.isDisposed) return;
      this.pendingFetch = null;
      if (gen === this.generation) this.setStatus(null);
      this.fail(e);
      throw e;
    }
    if (abort.signal.aborted || this.isDisposed) return;
    this.fetchAbort = null;
    this.pendingFetch = null;
    this.setProblem(p);
    if (this.opts.autoSolve) await this.solveQuietly();
  }

  /** Solve; a superseded solve is not a failure of `load`. */
  private async solveQuietly(): Promise<void> {
    try {
      await this.solve();
    } catch (e) {
      if (!(e instanceof MorphError && (e.code === 'superseded' || e.code === 'disposed'))) throw e;
    }
  }

  private setProblem(p: Problem): void {
    this.current = p;
    this.problemId++;
    this.generation++;
    this.lastError = null;
    this.dom.error.hidden = true;
    this.dom.empty.hidden = true;
    this.quads = new Uint32Array(p.quads.flat());
    this.source = new Float64Array(p.keys[0]!.flat());
    this.cache = { sig: '', paths: {} };
    this.shown = {};
    this.preview = keysPath(p);
    this.pb.pause();
    this.resumeOnVisible = false;
    this.pb.seek(0);
    this.show();
  }

  private signature(): string {
    return JSON.stringify([this.problemId, this.opts.method, this.opts.init, this.opts.steps, this.opts.energy]);
  }

  private solveOptions(): SolveOptions {
    const o: SolveOptions = { method: this.opts.method, init: this.opts.init };
    if (this.opts.steps !== null && this.opts.steps !== undefined) o.steps = this.opts.steps;
    if (this.opts.energy === 'paper' || this.opts.energy === 'symmetric') o.energy = this.opts.energy;
    return o;
  }

  solve(): Promise<PathResult> {
    if (this.isDisposed) return Promise.reject(new MorphError('the widget was disposed', 'disposed'));
    // A problem file still on its way: solve it once it is here.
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
    // The same solve already running (e.g. the automatic one after a load): share it.
    const key = `${this.signature()}|${this.opts.view}`;
    if (this.running?.key === key) return this.running.promise;
    const promise = this.runSolve();
    this.running = { key, promise };
    const clear = () => {
      if (this.running?.promise === promise) this.running = null;
    };
    promise.then(clear, clear);
    return promise;
  }

  private runSolve(): Promise<PathResult> {
    const problem = this.current;
    if (!problem) return Promise.reject(new MorphError('no problem loaded', 'no-problem'));
    const sig = this.signature();
    if (this.cache.sig !== sig) this.cache = { sig, paths: {} };
    const gen = ++this.generation;
    const kinds = kindsOf(this.opts.view);
    const missing = kinds.filter((k) => !this.cache.paths[k]);
    const opts = this.solveOptions();
    const t0 = performance.now();
    this.inFlight++;
    if (missing.includes('physics')) this.setStatus('Solving…');
    else if (missing.length) this.setStatus('Computing baselines…');
    const jobs = missing.map(async (k): Promise<[PathKind, PathResult]> => {
      if (k === 'physics')
        return [
          k,
          await this.client.solve(problem, opts, (p) => {
            if (gen !== this.generation) return;
            this.setStatus(`Solving… level ${p.level + 1} of ${p.nLevels} · ${p.frames} frames`, p.level + 1, p.nLevels);
            const { level, nLevels, steps, frames, iteration, energy } = p;
            this.emit('progress', { level, nLevels, steps, frames, iteration, energy });
          }),
        ];
      return [k, await this.client.baseline(problem, opts, k)];
    });
    return Promise.all(jobs).then(
      (done) => {
        this.inFlight--;
        if (this.isDisposed) throw new MorphError('the widget was disposed', 'disposed');
        if (this.cache.sig === sig) for (const [k, r] of done) this.cache.paths[k] = r;
        if (gen !== this.generation) {
          const main = this.cache.sig === sig ? this.cache.paths[kinds.includes('physics') ? 'physics' : kinds[0]!] : undefined;
          if (main) return main;
          throw new MorphError('a newer load or solve replaced this one', 'superseded');
        }
        this.setStatus(null);
        this.lastError = null;
        this.dom.error.hidden = true;
        this.preview = null;
        this.show();
        const path = this.path!;
        this.emit('solved', { path, paths: this.paths, ms: performance.now() - t0 });
        if (this.opts.autoplay) this.play();
        return path;
      },
      (e: unknown) => {
        this.inFlight--;
        if (this.isDisposed || isSolverError(e, 'disposed')) throw new MorphError('the widget was disposed', 'disposed');
        // Only a replaced request is silent: the widget never cancels, so any other error
        // (`cancelled` included) is a real failure and is shown.
        if (isSolverError(e, 'superseded') || gen !== this.generation) {
          throw new MorphError('a newer load or solve replaced this one', 'superseded');
        }
        this.setStatus(null);
        this.fail(e);
        throw new MorphError(errorInfo(e).message, errorInfo(e).code, errorInfo(e));
      },
    );
  }

  private fail(e: unknown): void {
    if (this.isDisposed) return;
    const info = errorInfo(e);
    this.lastError = info;
    const box = this.dom.error;
    const title = el('strong', '');
    title.textContent =
      info.code === 'load-failed'
        ? 'Could not load the morph'
        : info.code === 'bad-problem'
          ? 'Not a problem file'
          : 'Could not solve the morph';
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
    for (const p of this.panes) p.view.setFrame(f);
    this.updateControls();
    const n = this.path?.nFrames ?? 0;
    if (n > 0 && f !== this.lastFrame) {
      this.lastFrame = f;
      this.emit('frame', { frame: f, nFrames: n });
    }
  }

  // ------------------------------------------------------------------ options

  set(options: Partial<Omit<MorphOptions, 'problem' | 'src'>>): void {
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
    const needSolve =
      o.method !== before.method ||
      o.init !== before.init ||
      o.steps !== before.steps ||
      o.energy !== before.energy ||
      o.view !== before.view;
    if (needSolve && this.current && o.autoSolve) {
      const missing = this.cache.sig !== this.signature() || kindsOf(o.view).some((k) => !this.cache.paths[k]);
      if (missing) void this.solve().catch(() => {});
    }
    if (o.autoplay && !before.autoplay && this.path) this.play();
  }

  // ------------------------------------------------------------------ drawing

  private mainKind(): PathKind {
    return this.opts.view === 'compare' ? 'physics' : this.opts.view;
  }

  private buildPanes(): void {
    for (const p of this.panes) disposeView(p.view), p.host.remove();
    this.panes = [];
    const kinds = kindsOf(this.opts.view);
    for (const kind of kinds) {
      const host = el('div', 'am-view', `view view-${kind}`);
      host.dataset.kind = kind;
      this.dom.views.insertBefore(host, this.dom.status);
      const view = new MorphView(host);
      let label: HTMLElement | null = null;
      if (kinds.length > 1) {
        label = el('div', 'am-label', 'label');
        host.append(label);
      }
      const pane: Pane = { kind, host, view, label, drawn: -1 };
      view.onDrawn = (f) => (pane.drawn = f);
      this.panes.push(pane);
    }
    this.applyStyle();
  }

  private applyStyle(): void {
    for (const p of this.panes) p.view.setStyle({ colour: colourMode(this.opts.colour), wireframe: this.opts.wireframe, onionEvery: 0 });
    this.dom.legend.hidden = this.opts.colour !== 'strain' || !this.path;
  }

  /** Put the current paths (or the key preview) into the panes. */
  private show(): void {
    if (!this.current) return;
    const shown: [Pane, PathResult][] = [];
    for (const p of this.panes) {
      const r = this.cache.paths[p.kind] ?? this.preview;
      if (r) shown.push([p, r]);
      else if (p.label && !p.label.hasChildNodes()) p.label.textContent = `${KIND_TITLE[p.kind]}: computing…`;
    }
    if (!shown.length) return;
    let box: Box | undefined;
    for (const [, r] of shown) box = bounds(r.frames, box);
    const nFrames = shown[0]![1].nFrames;
    for (const [p, r] of shown) {
      if (r !== this.preview) this.shown[p.kind] = r;
      p.view.setData({ quads: this.quads, source: this.source, result: r }, false);
      p.view.fit(box!);
      if (p.label) {
        const t = el('strong', '');
        t.textContent = KIND_TITLE[p.kind];
        const s = el('span', '');
        s.textContent =
          r === this.preview ? 'computing…' : `U = ${fmt(r.energy)} · worst area change ${(100 * r.worstAreaChange).toFixed(1)} %`;
        p.label.replaceChildren(t, s);
      }
    }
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
    this.generation++;
    this.fetchAbort?.abort();
    this.pb.pause();
    this.pb.onFrame = () => {};
    this.pb.onState = () => {};
    this.io?.disconnect();
    this.client.dispose();
    for (const p of this.panes) disposeView(p.view);
    this.panes = [];
    this.dom.wrap.remove();
    this.unadopt();
    this.element.removeAttribute('data-playing');
    this.cache = { sig: '', paths: {} };
    this.shown = {};
    this.preview = null;
    // Listeners added with on() go at the end of this task, after a last event they may want.
    const offs = this.listeners;
    this.listeners = [];
    queueMicrotask(() => offs.forEach((off) => off()));
  }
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
