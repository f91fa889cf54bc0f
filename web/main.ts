// Actual Morph, the page: demos, the solved path drawn and played back, compare, editor.
import './styles.css';
import './ui/ui.css';
import { DEMOS, demo } from './demos/index';
import { DetailController } from './detail/index';
import { type DetailSection, readDetailSection, withDetailSection } from './detail/problem-section';
import type { DetailDemoSpec } from './demos/detail-demos';
import { Editor, type ChangeMode } from './editor/editor';
import { editorMessage } from './editor/messages';
import * as M from './editor/model';
import { Playback, type LoopMode } from './playback/clock';
import { bindKeys } from './playback/keyboard';
import type { ColourMode } from './scene/colors';
import { MorphView, type ViewData } from './scene/view';
import { SolverClient, SolverError, isSolverError } from './solver/client';
import { problemToJson, type Init, type Method, type Problem, type SolveOptions, type StepEnergy } from './solver/problem';
import type { PathResult, SolveReport } from './solver/protocol';
import { bindDrawer } from './ui/drawer';
import { download, readText } from './ui/files';
import { barLengthDeviation } from './ui/bar-length';
import { CompareViews } from './ui/compare';
import { demoButtons } from './ui/demo-buttons';
import { bindExports } from './ui/exports';
import { Onboarding } from './ui/onboarding';
import * as idb from './ui/idb';
import { loadPath, savePath } from './ui/path-cache';
import { readProblemFile } from './ui/problem-file';
import { Banner, SolveHud } from './ui/hud';
import { $, Panel, drawLegend, ladderFrames } from './ui/panel';
import { fmt } from './ui/plots';
import * as store from './ui/storage';

type Mode = 'morph' | 'compare' | 'edit';

/** Steps per segment while dragging. */
const LIVE_STEPS = 16;
/** The user's outlines and images in IndexedDB (web/ui/idb.ts): the problem file's `detail` section. */
const DETAIL_KEY = 'detail/v2';

interface Display {
  colour: ColourMode;
  wireframe: boolean;
  onionEvery: number;
}

/** What tests (and the curious) can read: the path on screen and timings. */
interface MorphDebug {
  result: PathResult | null;
  problem: Problem | null;
  quads: number[];
  frame: number;
  nFrames: number;
  drawn: number;
  drawnFrames: number[];
  solves: number;
  /** The path on screen after a reload was the kept one (no re-solve). */
  restoredPath: boolean;
  liveSolves: number;
  error: { code: string; message: string; quad?: number; node?: number; key?: number } | null;
  timings: {
    demoClick?: number;
    demoFirstDraw?: number;
    demoSolvedDraw?: number;
    lastRoundTripMs?: number;
    lastWorkerMs?: number;
    /** Per live solve: page → worker → page, and the core call inside the worker (ms). */
    liveRoundTripMs: number[];
    liveWorkerMs: number[];
    /** Per live solve: the core's report (`init` = `given` for a warm start, iterations, `total_ms`, notes). */
    liveReports: SolveReport[];
  };
  /** Warm-start the live re-solve from the previous path when it fits (default true; tests turn it off to compare). */
  liveWarm: boolean;
  baselines: Record<string, PathResult>;
  workerStarts: () => number;
  crashWorker: () => void;
  editor: () => M.Project;
  /** Page (CSS px) position of a world point in the main view. */
  pageXY: (x: number, y: number) => [number, number];
}

declare global {
  interface Window {
    __morph: MorphDebug;
  }
}

const debug: MorphDebug = {
  result: null,
  problem: null,
  quads: [],
  frame: 0,
  nFrames: 0,
  drawn: 0,
  drawnFrames: [],
  solves: 0,
  restoredPath: false,
  liveSolves: 0,
  error: null,
  timings: { liveRoundTripMs: [], liveWorkerMs: [], liveReports: [] },
  liveWarm: true,
  baselines: {},
  workerStarts: () => client.starts,
  crashWorker: () => client.crashForTest(),
  editor: () => editor.project,
  pageXY: (x, y) => {
    const r = view.canvas.getBoundingClientRect();
    const [sx, sy] = view.toScreen(x, y);
    return [r.left + sx, r.top + sy];
  },
};
window.__morph = debug;

const panel = new Panel();
const client = new SolverClient({
  onRestart: (why) => {
    if (why === 'worker-crashed' || why === 'worker-hung' || why === 'internal')
      banner('The solver stopped and was restarted; your project is intact.', 'info');
  },
});
const editor = new Editor($('#editor'));
const mainHost = $('#morph-view');
const view = new MorphView(mainHost);
// The path is fitted below the view's caption.
view.topInset = () => {
  const l = $('#view-label');
  return l.textContent ? l.offsetTop + l.offsetHeight : 0;
};
/** Detailed outlines and images per key, drawn over the morph (web/detail/). */
const detail = new DetailController(view, $('#detail'));
detail.onError = (m) => (m ? banner(m, 'error', 'detail') : bannerBox.clear('detail'));
detail.seek = (f) => {
  pb.pause();
  pb.seek(f);
};
const pb = new Playback();
const compare = new CompareViews($('#compare'));
compare.onView = (v) => detail.attach(v);

let mode: Mode = 'morph';
let demoId: string | null = null;
/** The project was changed since the demo (or file) was loaded. */
let edited = false;
let options: SolveOptions = { method: 'newton', init: 'linear' };
let display: Display = { colour: 'bands', wireframe: true, onionEvery: 0 };
/** The last good path and the problem it solves. */
let shown: { result: PathResult; problem: Problem; quads: Uint32Array; source: Float64Array; preview: boolean } | null = null;
let baselines: { forProblem: string; results: Map<string, PathResult> } | null = null;
let fullGen = 0;
let liveBusy = false;
let livePending = false;
let pendingFirstDraw: number | null = null;
let pendingSolvedDraw: number | null = null;

// ---------------------------------------------------------------- drawing & playback

view.onDrawn = (f) => {
  debug.drawn++;
  debug.frame = f;
  if (debug.drawnFrames.length < 10_000) debug.drawnFrames.push(f);
  if (pendingFirstDraw !== null && shown) {
    debug.timings.demoFirstDraw = performance.now() - pendingFirstDraw;
    pendingFirstDraw = null;
  }
  if (pendingSolvedDraw !== null && shown && !shown.preview) {
    debug.timings.demoSolvedDraw = performance.now() - pendingSolvedDraw;
    pendingSolvedDraw = null;
  }
};

pb.onFrame = (f) => {
  // Drawn at once, so the canvas and the frame label never disagree.
  view.setFrame(f, !mainHost.closest('[hidden]'));
  if (mode === 'compare') compare.setFrame(f);
  const scrub = $('#scrub') as HTMLInputElement;
  scrub.value = String(f);
  const n = pb.nFrames;
  let label = `${f} / ${Math.max(0, n - 1)}`;
  if (shown) {
    const steps = (n - 1) / Math.max(1, shown.problem.keys.length - 1);
    if (Number.isInteger(steps) && steps > 0 && f % steps === 0) label += ` · key ${M.keyName(f / steps)}`;
  }
  $('#frame-label').textContent = label;
  panel.drawPlot(f);
};
pb.onState = () => {
  $('#play').textContent = pb.playing ? '❚❚' : '▶';
  $('#play').setAttribute('aria-label', pb.playing ? 'Pause' : 'Play');
  document.body.dataset.playing = String(pb.playing);
};
bindKeys(pb);

function viewData(s: NonNullable<typeof shown>, r: PathResult = s.result): ViewData {
  return { quads: s.quads, source: s.source, result: r };
}

function flatKey0(p: Problem): Float64Array {
  return new Float64Array(p.keys[0]!.flat());
}

/** The bar's centre-line length change over a path (bar demos only). */
function barLength(r: PathResult): number | null {
  return demoId?.startsWith('bar') ? barLengthDeviation(r) : null;
}

function accept(r: PathResult, problem: Problem, fit: boolean, preview = false): void {
  const quads = new Uint32Array(problem.quads.flat());
  shown = { result: r, problem, quads, source: flatKey0(problem), preview };
  $('#view-label').textContent = preview
    ? 'ARAP start path (preview) — solving the least-energy path…'
    : edited || !demoId
      ? `Your morph${demoId ? ` (from “${demo(demoId)?.label ?? demoId}”)` : ''}: the least-strain-energy path`
      : (demo(demoId)?.title ?? '');
  document.body.dataset.preview = String(preview);
  debug.result = r;
  debug.problem = problem;
  debug.quads = [...quads];
  debug.nFrames = r.nFrames;
  detail.setProblem(problem);
  view.setData(viewData(shown), fit);
  pb.setFrames(r.nFrames);
  const scrub = $('#scrub') as HTMLInputElement;
  scrub.max = String(r.nFrames - 1);
  const ticks = $('#key-ticks');
  const nk = problem.keys.length;
  ticks.replaceChildren(
    ...Array.from({ length: nk }, (_, k) => {
      const o = document.createElement('option');
      o.value = String(Math.round((k * (r.nFrames - 1)) / (nk - 1)));
      return o;
    }),
  );
  panel.showResult(r, baselines ? [...baselines.results.values()] : [], barLength(r));
  panel.drawPlot(pb.frame);
  drawLegend(r);
  updateImageTexture();
  pb.onFrame(pb.frame);
}

// ---------------------------------------------------------------- solving

function currentProblem(): Problem | null {
  const p = M.toProblem(editor.project);
  if (M.isIncomplete(p)) {
    showError(p.message, 'incomplete', p);
    return null;
  }
  return p;
}

function showError(message: string, code: string, where: { quad?: number; node?: number; key?: number } = {}): void {
  debug.error = { code, message, ...where };
  document.body.dataset.error = code;
  if (code === 'incomplete') {
    // A normal step while picking point pairs, not a failure: the panes say what is next.
    panel.setStatus(message, 'info');
    $('#view-label').textContent = shown
      ? 'The last solved path: finish your mesh in the editor to solve it'
      : 'Nothing solved yet: finish your mesh in the editor (the hint above the panes says what is next)';
    editor.setError(null);
    bannerBox.clear('solve');
    return;
  }
  // In the editor's numbering (points from 1, keys by letter); the culprit is drawn in red.
  const text = editorMessage({ code, message, ...where });
  panel.setStatus(text, 'error');
  editor.setError({ message: text, ...where });
  banner(shown ? `${text} — showing the last good path.` : text, 'error', 'solve');
}

function clearError(): void {
  debug.error = null;
  delete document.body.dataset.error;
  editor.setError(null);
  bannerBox.clear('solve');
}

const bannerBox = new Banner($('#banner'));
function banner(text: string | null, kind: 'error' | 'info' = 'error', tag = ''): void {
  bannerBox.show(text, kind, tag);
}

/** Solve with step energy `e` (the select, the note's one-click switch). */
function setEnergy(e: StepEnergy): void {
  options = { ...options, energy: e };
  ($('#energy') as HTMLSelectElement).value = e;
  autosave();
  void solveFull();
}

function setSolving(on: boolean): void {
  ($('#cancel') as HTMLButtonElement).disabled = !on;
  document.body.dataset.solving = String(on);
  if (!on) hud.stop();
}

function cancelSolve(): void {
  fullGen++;
  client.cancel();
  setSolving(false);
  panel.setStatus('cancelled — the last good path stays on screen', 'info');
  panel.setLadder([], 0, false);
}
const hud = new SolveHud($('#hud'), cancelSolve);

async function solveFull(): Promise<void> {
  const problem = currentProblem();
  if (!problem) return;
  const gen = ++fullGen;
  const solvedWith = { ...options };
  livePending = false;
  // An error was about the inputs before this change; the solve says again if it stays.
  clearError();
  const frames = ladderFrames(problem.steps, problem.keys.length);
  panel.setLadder(options.init === 'arap' ? [frames[frames.length - 1]!] : frames, 0, false);
  panel.setStatus(`solving (${options.method})…`, 'solving');
  setSolving(true);
  hud.start(`Solving the least-energy path (${options.method})`, frames);
  const t0 = performance.now();
  try {
    // All keys equal (e.g. a fresh grid template): the morph stands still, and the linear
    // blend (computed by the core, no solve needed) is that path.
    const still = problem.keys.every((k) => k.every((v, n) => v[0] === problem.keys[0]![n]![0] && v[1] === problem.keys[0]![n]![1]));
    const r = still
      ? await client.baseline(problem, options, 'linear')
      : await client.solve(problem, options, (p) => {
          if (gen === fullGen) {
            panel.progress(p, frames);
            hud.progress(p, frames);
          }
        });
    if (gen !== fullGen) return;
    if (still) r.report.notes.push('all keys are equal, so the morph stands still: drag points on the target pane');
    debug.timings.lastRoundTripMs = performance.now() - t0;
    debug.timings.lastWorkerMs = r.workerMs;
    debug.solves++;
    clearError();
    baselines = null;
    accept(r, problem, true);
    panel.setLadder(
      r.report.levels.map((l) => l.frames),
      0,
      true,
    );
    panel.setStatus(
      `solved: ${r.nFrames} frames, U = ${fmt(r.energy, 4)} in ${r.report.total_ms.toFixed(0)} ms${r.report.converged ? '' : ' (not converged)'}`,
      'ready',
    );
    document.body.dataset.solved = String(debug.solves);
    if (mode === 'compare') void updateCompare();
    autosave();
    void savePath(problem, solvedWith, r);
  } catch (e) {
    if (gen !== fullGen || isSolverError(e, 'superseded')) return;
    if (isSolverError(e, 'cancelled')) {
      panel.setStatus('cancelled — the last good path stays on screen', 'info');
      panel.setLadder([], 0, false);
      return;
    }
    const err = e instanceof SolverError ? e : new SolverError(e instanceof Error ? e.message : String(e), 'internal');
    showError(err.message, err.code, err);
  } finally {
    if (gen === fullGen) setSolving(false);
  }
}

/**
 * A warm start for `problem` at `steps` per segment from the path on screen, if that path
 * has the same mesh (quads and node count), the same number of keys and a step count that
 * is a multiple of `steps` (every stride-th frame is taken); else undefined. The keys' changes since that path (the drag) are added to it, blended
 * linearly in time within each segment, so the frames next to a moved key follow it rather
 * than leave a jump there (a jump starts Newton where the Hessian is indefinite, which
 * costs damped extra factorisations on larger drags).
 */
function warmStart(problem: Problem, steps: number): Float64Array | undefined {
  const s = shown;
  if (!s || s.preview || s.result.kind !== 'solve') return undefined;
  const nk = problem.keys.length;
  const nNodes = problem.keys[0]?.length ?? 0;
  // The path on screen may have more steps (the full solve): take every stride-th frame.
  const shownSteps = (s.result.nFrames - 1) / (nk - 1);
  if (s.problem.keys.length !== nk || s.result.nNodes !== nNodes || !Number.isInteger(shownSteps) || shownSteps % steps !== 0)
    return undefined;
  if (s.quads.length !== 4 * problem.quads.length || !problem.quads.every((q, i) => q.every((n, j) => s.quads[4 * i + j] === n)))
    return undefined;
  const m = 2 * nNodes;
  const stride = shownSteps / steps;
  const start = new Float64Array(((nk - 1) * steps + 1) * m);
  for (let f = 0; f <= (nk - 1) * steps; f++) start.set(s.result.frames.subarray(f * stride * m, (f * stride + 1) * m), f * m);
  const delta = problem.keys.map((key, k) => {
    const d = new Float64Array(m);
    key.forEach(([x, y], n) => {
      const [x0, y0] = s.problem.keys[k]![n]!;
      d[2 * n] = x - x0;
      d[2 * n + 1] = y - y0;
    });
    return d;
  });
  for (let k = 0; k + 1 < nk; k++) {
    const [a, b] = [delta[k]!, delta[k + 1]!];
    if (a.every((v) => v === 0) && b.every((v) => v === 0)) continue;
    for (let i = 1; i < steps; i++) {
      const t = i / steps;
      const o = (k * steps + i) * m;
      for (let j = 0; j < m; j++) start[o + j] += (1 - t) * a[j]! + t * b[j]!;
    }
  }
  return start;
}

/** While dragging: a quick solve at LIVE_STEPS; never more than one in flight (latest wins). */
async function solveLive(): Promise<void> {
  if (liveBusy) {
    livePending = true;
    return;
  }
  const problem = M.toProblem(editor.project);
  if (M.isIncomplete(problem)) return;
  liveBusy = true;
  livePending = false;
  const gen = ++fullGen;
  const t0 = performance.now();
  try {
    // Warm start: one Newton level from the previous path, which is a few pixels of drag
    // away from the new optimum (the core resets its keys and pins to the new problem's,
    // and falls back to ARAP if it has a collapsed element). Otherwise one Newton level
    // from the ARAP path; the linear ladder is the fallback when ARAP has an inverted element.
    const live: SolveOptions = { ...options, steps: LIVE_STEPS, init: 'arap' };
    const start = debug.liveWarm ? warmStart(problem, LIVE_STEPS) : undefined;
    const r = await client.solve(problem, live, undefined, start).catch((e: unknown) => {
      if (isSolverError(e, 'no-valid-start') || isSolverError(e, 'bad-option'))
        return client.solve(problem, { ...live, init: options.init });
      throw e;
    });
    if (gen === fullGen) {
      debug.timings.liveRoundTripMs.push(performance.now() - t0);
      debug.timings.liveWorkerMs.push(r.workerMs);
      debug.timings.liveReports.push(r.report);
      debug.liveSolves++;
      clearError();
      accept(r, problem, false);
      const from = r.report.init === 'given' ? 'warm start' : `from ${r.report.init}`;
      panel.setStatus(`live: ${r.nFrames} frames in ${r.report.total_ms.toFixed(0)} ms, ${from} (full solve on release)`, 'solving');
    }
  } catch (e) {
    if (gen === fullGen && e instanceof SolverError && e.code !== 'superseded' && e.code !== 'cancelled') showError(e.message, e.code, e);
  } finally {
    liveBusy = false;
    if (livePending) void solveLive();
  }
}

editor.onChange = (_p, how: ChangeMode) => {
  edited = true;
  if (how === 'live') void solveLive();
  else {
    syncControls();
    void solveFull();
    autosave();
  }
};
editor.onMessage = (t) => banner(t, 'info');
editor.newKey = () => {
  const s = shown;
  if (!s || s.problem.quads.length !== editor.project.quads.length) return null;
  const r = s.result;
  const nk = s.problem.keys.length;
  const steps = (r.nFrames - 1) / (nk - 1);
  if (!Number.isInteger(steps) || steps < 2) return null;
  let f = pb.frame;
  // At a key frame, take the middle of the next segment (or of the last one).
  if (f % steps === 0) f = f >= r.nFrames - 1 ? f - Math.floor(steps / 2) : f + Math.floor(steps / 2);
  const o = f * r.nNodes * 2;
  const shape = Array.from({ length: r.nNodes }, (_, n) => [r.frames[o + 2 * n]!, r.frames[o + 2 * n + 1]!] as [number, number]);
  return { at: Math.floor(f / steps) + 1, shape };
};
editor.onBackgrounds = () => {
  if (!store.saveBackgrounds(editor.backgrounds)) banner('The browser’s storage is full: the background image is not autosaved.', 'info');
  updateImageTexture();
};

// ---------------------------------------------------------------- compare

async function updateCompare(): Promise<void> {
  if (!shown) return;
  const s = shown;
  const key = JSON.stringify(problemToJson(s.problem));
  if (!baselines || baselines.forProblem !== key) {
    const opts: SolveOptions = { ...options, steps: (s.result.nFrames - 1) / (s.problem.keys.length - 1) };
    try {
      const [lin, arap] = await Promise.all([client.baseline(s.problem, opts, 'linear'), client.baseline(s.problem, opts, 'arap')]);
      if (shown !== s) return;
      baselines = {
        forProblem: key,
        results: new Map([
          ['linear', lin],
          ['arap', arap],
        ]),
      };
      debug.baselines = { linear: lin, arap };
      panel.showResult(s.result, [lin, arap], barLength(s.result));
    } catch (e) {
      if (!isSolverError(e, 'superseded')) banner(`baseline failed: ${e instanceof Error ? e.message : String(e)}`);
      return;
    }
  }
  const other = ($('#compare-other') as HTMLInputElement).checked ? await otherEnergyPath(s) : undefined;
  if (shown !== s) return;
  const results = { solve: s.result, linear: baselines.results.get('linear')!, arap: baselines.results.get('arap')!, other };
  compare.show({ quads: s.quads, source: s.source }, results, pb.frame, (r) => {
    const dev = barLength(r);
    return dev === null ? '' : ` · bar length within ${(100 * dev).toFixed(1)} %`;
  });
  document.body.dataset.compare = 'ready';
}

/** The shown path's problem solved under the other step energy (cached with the baselines). */
async function otherEnergyPath(s: NonNullable<typeof shown>): Promise<PathResult | undefined> {
  if (!baselines) return undefined;
  const cached = baselines.results.get('other');
  if (cached) return cached;
  // A solve supersedes the one in flight: wait for the full solve, which redraws compare.
  if (document.body.dataset.solving === 'true') return undefined;
  const energy = (s.result.report.energy ?? 'paper') === 'paper' ? 'symmetric' : 'paper';
  const steps = (s.result.nFrames - 1) / (s.problem.keys.length - 1);
  try {
    const r = await client.solve(s.problem, { ...options, steps, energy });
    baselines?.results.set('other', r);
    return r;
  } catch (e) {
    if (!isSolverError(e, 'superseded')) banner(`the ${energy} path failed: ${e instanceof Error ? e.message : String(e)}`);
    return undefined;
  }
}

// ---------------------------------------------------------------- modes, demos, controls

function setMode(m: Mode): void {
  mode = m;
  for (const b of document.querySelectorAll<HTMLButtonElement>('button[data-mode]'))
    b.setAttribute('aria-pressed', String(b.dataset.mode === m));
  $('#stage-main').hidden = m !== 'morph';
  $('#compare').hidden = m !== 'compare';
  $('#editor').hidden = m !== 'edit';
  const home = m === 'edit' ? $('#editor-preview') : $('#stage-main');
  if (mainHost.parentElement !== home) home.appendChild(mainHost);
  document.body.dataset.mode = m;
  if (m === 'edit') {
    editor.render();
    requestAnimationFrame(() => editor.fit());
  }
  if (m === 'compare') void updateCompare();
}

/** Draw the (cheap) ARAP path at once while the least-energy path is solved. */
function preview(problem: Problem): void {
  const gen = fullGen + 1; // the solve that solveFull() is about to start
  client
    .baseline(problem, options, 'arap')
    .then((r) => {
      if (fullGen === gen && (shown === null || shown.preview)) accept(r, problem, true, true);
    })
    .catch(() => undefined); // the solve reports the error
}

function loadDemo(id: string): void {
  const d = demo(id);
  if (!d) return;
  pendingFirstDraw = performance.now();
  pendingSolvedDraw = pendingFirstDraw;
  debug.timings.demoClick = pendingFirstDraw;
  delete debug.timings.demoFirstDraw;
  delete debug.timings.demoSolvedDraw;
  const p = d.problem();
  void detail.loadDemo(d.detail ?? null, p);
  saveDetail();
  editor.history.push(editor.project);
  editor.load(M.fromProblem(p));
  editor.backgrounds.clear();
  store.saveBackgrounds(editor.backgrounds);
  demoId = id;
  edited = false;
  shown = null;
  syncControls();
  for (const b of document.querySelectorAll<HTMLButtonElement>('[data-demo]'))
    b.setAttribute('aria-pressed', String(b.dataset.demo === id));
  pb.seek(0);
  preview(p);
  pb.play();
  void solveFull();
  autosave();
}

function syncControls(): void {
  const p = editor.project;
  ($('#young') as HTMLInputElement).value = String(p.material.young);
  ($('#poisson') as HTMLInputElement).value = String(p.material.poisson);
  $('#poisson-out').textContent = p.material.poisson.toFixed(2);
  const steps = $('#steps') as HTMLSelectElement;
  if (![...steps.options].some((o) => o.value === String(p.steps))) {
    const o = document.createElement('option');
    o.value = o.textContent = String(p.steps);
    steps.appendChild(o);
  }
  steps.value = String(p.steps);
  ($('#method') as HTMLSelectElement).value = options.method;
  ($('#init') as HTMLSelectElement).value = options.init;
  ($('#energy') as HTMLSelectElement).value = options.energy ?? 'paper';
  ($('#colour') as HTMLSelectElement).value = display.colour;
  ($('#wireframe') as HTMLInputElement).checked = display.wireframe;
  ($('#onion') as HTMLSelectElement).value = String(display.onionEvery);
  for (const b of document.querySelectorAll<HTMLButtonElement>('[data-demo]'))
    b.setAttribute('aria-pressed', String(b.dataset.demo === demoId));
  $('#legend').hidden = display.colour !== 'energy';
}

function setDisplay(d: Partial<Display>): void {
  display = { ...display, ...d };
  if (d.colour === 'image' && !editor.backgrounds.get(0))
    banner(
      '“Source image” paints the picture of key A onto the material, and there is none yet: in Edit, use “Image…” on the Source pane (or drop a picture there). Coloured bands until then.',
      'info',
    );
  view.setStyle(display);
  compare.setStyle(display);
  $('#legend').hidden = display.colour !== 'energy';
  updateImageTexture();
  autosave();
}

function updateImageTexture(): void {
  const bg = editor.backgrounds.get(0);
  if (!bg) {
    view.setImage(null);
    return;
  }
  const img = new Image();
  img.onload = () => {
    const im = { image: img, rect: bg.rect };
    view.setImage(im);
    compare.setImage(im);
  };
  img.src = bg.url;
}

function editProject(f: (p: M.Project) => void): void {
  const p = M.clone(editor.project);
  f(p);
  editor.commit(p);
}

function autosave(): void {
  store.save({ project: editor.project, options: { ...options }, display: { ...display, edited }, demo: demoId });
}

function bindControls(): void {
  bindDrawer();
  demoButtons($('.demos'), DEMOS, (d) => loadDemo(d.id));
  for (const b of document.querySelectorAll<HTMLButtonElement>('button[data-mode]'))
    b.addEventListener('click', () => setMode(b.dataset.mode as Mode));
  $('#play').addEventListener('click', () => pb.toggle());
  $('#prev').addEventListener('click', () => pb.step(-1));
  $('#next').addEventListener('click', () => pb.step(1));
  const scrub = $('#scrub') as HTMLInputElement;
  scrub.addEventListener('input', () => {
    pb.pause();
    pb.seek(Number(scrub.value));
  });
  $('#speed').addEventListener('change', (e) => (pb.speed = Number((e.target as HTMLSelectElement).value)));
  $('#loop').addEventListener('change', (e) => (pb.mode = (e.target as HTMLSelectElement).value as LoopMode));
  $('#colour').addEventListener('change', (e) => setDisplay({ colour: (e.target as HTMLSelectElement).value as ColourMode }));
  $('#wireframe').addEventListener('change', (e) => setDisplay({ wireframe: (e.target as HTMLInputElement).checked }));
  $('#onion').addEventListener('change', (e) => setDisplay({ onionEvery: Number((e.target as HTMLSelectElement).value) }));
  $('#method').addEventListener('change', (e) => {
    options = { ...options, method: (e.target as HTMLSelectElement).value as Method };
    autosave();
    void solveFull();
  });
  $('#init').addEventListener('change', (e) => {
    options = { ...options, init: (e.target as HTMLSelectElement).value as Init };
    autosave();
    void solveFull();
  });
  $('#energy').addEventListener('change', (e) => setEnergy((e.target as HTMLSelectElement).value === 'symmetric' ? 'symmetric' : 'paper'));
  panel.onSwitchEnergy = () => setEnergy('symmetric');
  $('#compare-other').addEventListener('change', () => void updateCompare());
  $('#steps').addEventListener('change', (e) => editProject((p) => (p.steps = Number((e.target as HTMLSelectElement).value))));
  const young = $('#young') as HTMLInputElement;
  young.addEventListener('change', () => {
    const v = Number(young.value);
    if (!(v > 0)) {
      young.value = String(editor.project.material.young);
      return banner('E must be positive', 'info');
    }
    editProject((p) => (p.material.young = v));
  });
  const nu = $('#poisson') as HTMLInputElement;
  nu.addEventListener('input', () => ($('#poisson-out').textContent = Number(nu.value).toFixed(2)));
  nu.addEventListener('change', () => editProject((p) => (p.material.poisson = Math.max(-0.95, Math.min(0.49, Number(nu.value))))));
  $('#solve').addEventListener('click', () => void solveFull());
  $('#cancel').addEventListener('click', cancelSolve);
  // Files.
  const open = $('#open-file') as HTMLInputElement;
  $('#open').addEventListener('click', () => open.click());
  open.addEventListener('change', async () => {
    const f = open.files?.[0];
    open.value = '';
    if (!f) return;
    let p: Problem;
    let section: DetailSection | null;
    try {
      const text = await readText(f);
      p = await readProblemFile(client, text);
      section = readDetailSection((JSON.parse(text) as { detail?: unknown }).detail, p.keys.length);
    } catch (e) {
      banner(`Cannot open “${f.name}”: ${e instanceof Error ? e.message : String(e)}. Your project is unchanged.`, 'error', 'file');
      return;
    }
    bannerBox.clear('file');
    void (section ? detail.loadSection(section, p) : detail.loadDemo(null, p)).then(saveDetail);
    editor.history.push(editor.project);
    editor.load(M.fromProblem(p));
    demoId = null;
    options = { ...options, energy: p.energy ?? 'paper' };
    syncControls();
    pendingFirstDraw = null;
    autosave();
    await solveFull();
  });
  $('#save').addEventListener('click', async () => {
    const p = M.toProblem(editor.project);
    if (M.isIncomplete(p)) return banner(`Not saved: ${p.message}`, 'info');
    const file = withDetailSection(problemToJson({ ...p, energy: options.energy ?? 'paper' }), await detail.section());
    download(`${demoId ?? 'morph'}.problem.json`, JSON.stringify(file, null, 1));
  });
  bindExports({
    view,
    pb,
    shown: () => shown,
    name: () => demoId ?? 'morph',
    display: () => display,
    banner,
  });
}

// ---------------------------------------------------------------- start

/**
 * After a reload: the kept path at once if it was solved from these inputs (else the ARAP
 * preview and a solve), and the user's outlines and images (or the demo's).
 */
async function resume(problem: Problem, spec: DetailDemoSpec | undefined): Promise<void> {
  const [path, snap] = await Promise.all([loadPath(problem, options), idb.get<DetailSection>(DETAIL_KEY)]);
  if (snap) void detail.loadSection(snap, problem);
  else if (spec) void detail.loadDemo(spec, problem);
  if (path) {
    accept(path, problem, true);
    panel.setLadder(
      path.report.levels.map((l) => l.frames),
      0,
      true,
    );
    panel.setStatus(
      `restored: ${path.nFrames} frames, U = ${fmt(path.energy, 4)} (solved before the reload; the inputs are unchanged)`,
      'ready',
    );
    debug.restoredPath = true;
    document.body.dataset.solved = 'restored';
  } else {
    preview(problem);
    await solveFull();
  }
  pb.play();
}

/** Keep the user's outlines and images with the autosave (none for a demo's). */
function saveDetail(): void {
  void detail.section().then((s) => idb.put(DETAIL_KEY, s));
}
detail.onUserChange = saveDetail;

bindControls();
view.setStyle(display);
const saved = store.restore();
for (const [k, bg] of store.restoreBackgrounds()) editor.backgrounds.set(k, bg);
client
  .version()
  .then((v) => {
    document.body.dataset.core = v.version;
  })
  .catch((e: unknown) => panel.setStatus(`solver failed to load: ${e instanceof Error ? e.message : String(e)}`, 'error'));
if (saved) {
  options = {
    method: (['newton', 'lbfgs', 'gradient'] as const).find((m) => m === saved.options.method) ?? 'newton',
    init: saved.options.init === 'arap' ? 'arap' : 'linear',
    energy: saved.options.energy === 'symmetric' ? 'symmetric' : 'paper',
  };
  display = {
    colour: (['bands', 'checker', 'energy', 'image'] as const).find((c) => c === saved.display.colour) ?? 'bands',
    wireframe: saved.display.wireframe !== false,
    onionEvery: Number(saved.display.onionEvery) || 0,
  };
  view.setStyle(display);
  editor.load(saved.project, true);
  demoId = saved.demo;
  edited = saved.display.edited === true;
  const restored = M.toProblem(saved.project);
  const spec = demoId ? demo(demoId)?.detail : undefined;
  syncControls();
  setMode('morph');
  document.body.dataset.restored = 'true';
  if (M.isIncomplete(restored)) {
    setMode('edit');
    showError(restored.message, 'incomplete', restored);
  } else void resume(restored, spec);
} else {
  setMode('morph');
  loadDemo('bar-arch');
  editor.history.clear();
}
const onboarding = new Onboarding({
  demo: () => {
    setMode('morph');
    if (demoId !== 'bar-arch' || edited) loadDemo('bar-arch');
    pb.play();
  },
  compare: () => setMode('compare'),
  edit: () => setMode('edit'),
});
if (!saved) onboarding.welcomeOnce();
