// <actual-morph>: the custom element, a thin layer over createMorph. Attributes reflect to
// properties (and back); the problem comes from the `problem` property, else `src`, else an
// inline <script type="application/json"> child; `path-src` names a precomputed path file
// played with no solve. Removing the element disposes the widget (its worker ends); moving it
// within the page keeps it. Safe to import without a DOM (server-side rendering): the class
// extends HTMLElement only where there is one, and nothing else runs at module load.
import type { LoopMode } from '../playback/clock';
import {
  createMorph,
  type ColourScheme,
  type Morph,
  type MorphEventMap,
  type MorphOptions,
  type PathKind,
  type PathFileInput,
  type PathResult,
  type ShellProblem,
  type ViewMode,
} from './morph';
import type { Init, Method, Problem, StepEnergy } from '../solver/problem';
import type { MorphErrorInfo, ProblemInput } from './source';

const METHODS: readonly Method[] = ['newton', 'lbfgs', 'gradient'];
const INITS: readonly Init[] = ['linear', 'arap'];
const ENERGIES: readonly StepEnergy[] = ['paper', 'symmetric'];
const VIEWS: readonly ViewMode[] = ['physics', 'linear', 'arap', 'compare'];
const COLOURS: readonly ColourScheme[] = ['texture', 'strain'];

function oneOf<T extends string>(v: string | null, allowed: readonly T[], fallback: T): T {
  const s = (v ?? '').trim().toLowerCase();
  return (allowed as readonly string[]).includes(s) ? (s as T) : fallback;
}

/** HTMLElement where there is a DOM; elsewhere (Node, SSR) a placeholder that is never constructed. */
const Base: typeof HTMLElement = typeof HTMLElement === 'undefined' ? (class {} as unknown as typeof HTMLElement) : HTMLElement;

// biome-ignore lint/suspicious/noUnsafeDeclarationMerging: the interface below only adds typed event listeners
export class ActualMorphElement extends Base {
  static readonly observedAttributes = [
    'src',
    'path-src',
    'autoplay',
    'loop',
    'controls',
    'method',
    'init',
    'steps',
    'energy',
    'view',
    'colour',
    'color',
    'speed',
    'wireframe',
  ];

  #morph: Morph | null = null;
  #problem: ProblemInput | null = null;
  #pathFile: PathFileInput | null = null;
  #pending = false;
  #waitingForParse = false;

  constructor() {
    super();
    if (!this.shadowRoot) this.attachShadow({ mode: 'open' });
  }

  // ------------------------------------------------------------------ lifecycle

  connectedCallback(): void {
    if (this.#morph) return; // moved within the page: keep going
    this.#morph = createMorph(this, { ...this.#options(), autoSolve: true });
    this.#loadSource();
  }

  disconnectedCallback(): void {
    // A move (remove + insert in one task) reconnects before the microtask runs.
    queueMicrotask(() => {
      if (!this.isConnected && this.#morph) {
        this.#morph.dispose();
        this.#morph = null;
      }
    });
  }

  attributeChangedCallback(name: string, old: string | null, value: string | null): void {
    if (!this.#morph || old === value) return;
    if (name === 'src' || name === 'path-src') {
      if (this.#problem === null || name === 'path-src') this.#loadSource();
      return;
    }
    // Batch several attribute changes into one update (one re-solve at most).
    if (this.#pending) return;
    this.#pending = true;
    queueMicrotask(() => {
      this.#pending = false;
      this.#morph?.set(this.#options());
    });
  }

  #options(): Omit<MorphOptions, 'problem' | 'src'> {
    const loopAttr = this.getAttribute('loop');
    const loop: boolean | LoopMode = loopAttr === null ? false : loopAttr.trim().toLowerCase() === 'pingpong' ? 'pingpong' : true;
    return {
      method: this.method,
      init: this.init,
      steps: this.steps,
      energy: this.energy,
      view: this.view,
      colour: this.colour,
      autoplay: this.autoplay,
      loop,
      speed: this.speed,
      controls: this.controls,
      wireframe: this.wireframe,
    };
  }

  #loadSource(): void {
    const m = this.#morph;
    if (!m) return;
    const ps = this.getAttribute('path-src')?.trim();
    const path = this.#pathFile ?? (ps ? ps : undefined);
    if (this.#problem !== null) {
      void m.load(this.#problem, path).catch(() => {});
      return;
    }
    const src = this.getAttribute('src');
    if (src !== null && src.trim() !== '') {
      void m.loadUrl(src.trim(), path).catch(() => {});
      return;
    }
    const inline = this.querySelector<HTMLScriptElement>(':scope > script[type="application/json"]');
    if (inline) {
      void m.load(inline.textContent ?? '', path).catch(() => {});
      return;
    }
    // Parsed before its children (the element was defined before the parser reached it).
    if (document.readyState === 'loading' && !this.#waitingForParse) {
      this.#waitingForParse = true;
      document.addEventListener(
        'DOMContentLoaded',
        () => {
          this.#waitingForParse = false;
          if (this.#morph === m && !m.problem) this.#loadSource();
        },
        { once: true },
      );
    }
  }

  // ------------------------------------------------------------------ reflected attributes

  get src(): string {
    return this.getAttribute('src') ?? '';
  }
  set src(v: string) {
    this.setAttribute('src', v);
  }
  /** `path-src`: the URL of a precomputed path file of the problem (played with no solve and no worker). */
  get pathSrc(): string {
    return this.getAttribute('path-src') ?? '';
  }
  set pathSrc(v: string) {
    this.setAttribute('path-src', v);
  }
  /** A path file's JSON text or object (wins over `path-src`); null to drop it. */
  get pathFile(): PathFileInput | null {
    return this.#pathFile;
  }
  set pathFile(v: PathFileInput | null) {
    this.#pathFile = v;
    this.#loadSource();
  }
  get autoplay(): boolean {
    return this.hasAttribute('autoplay');
  }
  set autoplay(v: boolean) {
    this.toggleAttribute('autoplay', !!v);
  }
  /** `loop` attribute present (any value; `loop="pingpong"` bounces). */
  get loop(): boolean {
    return this.hasAttribute('loop');
  }
  set loop(v: boolean) {
    this.toggleAttribute('loop', !!v);
  }
  get controls(): boolean {
    return this.hasAttribute('controls');
  }
  set controls(v: boolean) {
    this.toggleAttribute('controls', !!v);
  }
  get wireframe(): boolean {
    return this.hasAttribute('wireframe');
  }
  set wireframe(v: boolean) {
    this.toggleAttribute('wireframe', !!v);
  }
  get method(): Method {
    return oneOf(this.getAttribute('method'), METHODS, 'newton');
  }
  set method(v: Method) {
    this.setAttribute('method', v);
  }
  get init(): Init {
    return oneOf(this.getAttribute('init'), INITS, 'linear');
  }
  set init(v: Init) {
    this.setAttribute('init', v);
  }
  /** Steps per key segment; null = the problem's own `steps`. */
  get steps(): number | null {
    const a = this.getAttribute('steps');
    if (a === null) return null;
    const n = Number.parseInt(a, 10);
    return Number.isInteger(n) && n >= 1 ? n : null;
  }
  set steps(v: number | null) {
    if (v === null || v === undefined) this.removeAttribute('steps');
    else this.setAttribute('steps', String(Math.round(v)));
  }
  /** `paper` or `symmetric`; null = the problem's own `energy` (else `paper`). */
  get energy(): StepEnergy | null {
    const a = this.getAttribute('energy');
    return a === null ? null : oneOf(a, ENERGIES, 'paper');
  }
  set energy(v: StepEnergy | null) {
    if (v === null || v === undefined) this.removeAttribute('energy');
    else this.setAttribute('energy', v);
  }
  get view(): ViewMode {
    return oneOf(this.getAttribute('view'), VIEWS, 'physics');
  }
  set view(v: ViewMode) {
    this.setAttribute('view', v);
  }
  /** `colour` (or `color`): `texture` or `strain`. */
  get colour(): ColourScheme {
    return oneOf(this.getAttribute('colour') ?? this.getAttribute('color'), COLOURS, 'texture');
  }
  set colour(v: ColourScheme) {
    this.setAttribute('colour', v);
  }
  get color(): ColourScheme {
    return this.colour;
  }
  set color(v: ColourScheme) {
    this.colour = v;
  }
  get speed(): number {
    const s = Number.parseFloat(this.getAttribute('speed') ?? '');
    return Number.isFinite(s) && s > 0 ? s : 1;
  }
  set speed(v: number) {
    this.setAttribute('speed', String(v));
  }

  // ------------------------------------------------------------------ properties and methods

  /** The problem (set: a problem file object or its JSON text; takes precedence over `src`). */
  get problem(): Problem | ShellProblem | null {
    return this.#morph?.problem ?? null;
  }
  /** What is played: `coarse`, `detail` (2D with outlines) or `shell` (3D); null before a load. */
  get kind(): 'coarse' | 'detail' | 'shell' | null {
    return this.#morph?.kind ?? null;
  }
  /** Solver workers this element started (0 while it plays a path file, or waits to be scrolled into view). */
  get workersStarted(): number {
    return this.#morph?.workersStarted ?? 0;
  }
  set problem(v: ProblemInput | null) {
    this.#problem = v;
    if (v === null) this.#loadSource();
    else void this.#morph?.load(v, this.#pathFile ?? undefined).catch(() => {});
  }
  /** The engine under the element (null while disconnected). */
  get morph(): Morph | null {
    return this.#morph;
  }
  get path(): PathResult | null {
    return this.#morph?.path ?? null;
  }
  get paths(): Partial<Record<PathKind, PathResult>> {
    return this.#morph?.paths ?? {};
  }
  get frame(): number {
    return this.#morph?.frame ?? 0;
  }
  set frame(f: number) {
    this.#morph?.seek(f);
  }
  get drawnFrame(): number {
    return this.#morph?.drawnFrame ?? -1;
  }
  get nFrames(): number {
    return this.#morph?.nFrames ?? 0;
  }
  get playing(): boolean {
    return this.#morph?.playing ?? false;
  }
  get solving(): boolean {
    return this.#morph?.solving ?? false;
  }
  get error(): MorphErrorInfo | null {
    return this.#morph?.error ?? null;
  }
  play(): void {
    this.#morph?.play();
  }
  pause(): void {
    this.#morph?.pause();
  }
  seek(frame: number): void {
    this.#morph?.seek(frame);
  }
  /** Solve again (resolves with the main path). */
  solve(): Promise<PathResult> {
    return this.#morph ? this.#morph.solve() : Promise.reject(new Error('actual-morph: not connected'));
  }

  /** The current path as a path file (`actual-morph/path`). */
  exportPath(): Promise<string> {
    return this.#morph ? this.#morph.exportPath() : Promise.reject(new Error('actual-morph: not connected'));
  }
  /** Load a problem (and optionally its path file), as setting `problem` does, and wait for its solve. */
  load(problem: ProblemInput, pathFile?: PathFileInput): Promise<void> {
    this.#problem = problem;
    if (pathFile !== undefined) this.#pathFile = pathFile;
    return this.#morph ? this.#morph.load(problem, this.#pathFile ?? undefined) : Promise.resolve();
  }
}

// Typed events: el.addEventListener('solved', (e) => e.detail.path).
export interface ActualMorphElement {
  addEventListener<K extends keyof MorphEventMap>(
    type: K,
    listener: (this: ActualMorphElement, ev: MorphEventMap[K]) => unknown,
    options?: boolean | AddEventListenerOptions,
  ): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  removeEventListener<K extends keyof MorphEventMap>(
    type: K,
    listener: (this: ActualMorphElement, ev: MorphEventMap[K]) => unknown,
    options?: boolean | EventListenerOptions,
  ): void;
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
}

declare global {
  interface HTMLElementTagNameMap {
    'actual-morph': ActualMorphElement;
  }
}

/** Register <actual-morph> (or another tag name) unless already registered. */
export function defineActualMorph(tag = 'actual-morph'): void {
  if (typeof customElements === 'undefined' || customElements.get(tag)) return;
  customElements.define(tag, tag === 'actual-morph' ? ActualMorphElement : class extends ActualMorphElement {});
}
