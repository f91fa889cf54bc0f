// Actual Morph, the 2D app: demos, the solved path drawn and played back, compare,
// editor. A view over MorphSession (web/session/): the session solves (latest wins, live
// warm starts, the ARAP preview, baselines, cancel, export); this file wires the page.
import '../styles.css';
import '../ui/ui.css';
import { demo } from '../demos/index';
import { DetailController } from '../detail/index';
import { type DetailSection, readDetailSection, withDetailSection } from '../detail/problem-section';
import type { DetailDemoSpec } from '../demos/detail-demos';
import { Editor, type ChangeMode } from '../editor/editor';
import { editorMessage } from '../editor/messages';
import * as M from '../editor/model';
import { Playback } from '../playback/clock';
import { bindKeys } from '../playback/keyboard';
import { MorphView, type ViewData } from '../scene/view';
import { errorText, type SolverError } from '../session/errors';
import { MorphSession } from '../session/session';
import { SolverClient } from '../solver/client';
import { problemToJson, type Problem, type SolveOptions, type StepEnergy } from '../solver/problem';
import type { PathResult, SolveInput } from '../solver/protocol';
import { download } from '../ui/files';
import { barLengthDeviation } from '../ui/bar-length';
import { CompareViews } from '../ui/compare';
import { bindExports } from '../ui/exports';
import { Onboarding } from '../ui/onboarding';
import * as idb from '../ui/idb';
import { loadPath, savePath } from '../ui/path-cache';
import { readProblemFile } from '../ui/problem-file';
import { Banner, SolveHud } from '../ui/hud';
import { $, Panel, drawLegend } from '../ui/panel';
import { fmt } from '../ui/plots';
import * as store from '../ui/storage';
import { bindAppControls, type Display, type Mode } from './controls';
import { DrawTimer, installDebug } from './debug';

/** Steps per segment while dragging. */
const LIVE_STEPS = 16;
/** The user's outlines and images in IndexedDB (web/ui/idb.ts). */
const DETAIL_KEY = 'detail/v2';

const client = new SolverClient({
  onRestart: (why) => {
    if (why === 'worker-crashed' || why === 'worker-hung' || why === 'internal')
      banner('The solver stopped and was restarted; your project is intact.', 'info');
  },
});
const session = new MorphSession(client);
const debug = installDebug(
  {
    workerStarts: () => client.starts,
    crashWorker: () => client.crashForTest(),
    editor: () => editor.project,
    pageXY: (x, y) => {
      const r = view.canvas.getBoundingClientRect();
      const [sx, sy] = view.toScreen(x, y);
      return [r.left + sx, r.top + sy];
    },
  },
  { get: () => session.liveWarm, set: (v) => (session.liveWarm = v) },
);
const timer = new DrawTimer(debug);

const panel = new Panel();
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
/** The path on screen (the session's) with its problem, topology and key 0. */
let shown: { result: PathResult; problem: Problem; quads: Uint32Array; source: Float64Array; preview: boolean } | null = null;
/** The baselines last shown beside the path (the step plot's ARAP curve). */
let baselines: PathResult[] = [];

// ---------------------------------------------------------------- drawing & playback

view.onDrawn = (f) => {
  debug.drawn++;
  debug.frame = f;
  if (debug.drawnFrames.length < 10_000) debug.drawnFrames.push(f);
  timer.drawn(!!shown, !!shown?.preview);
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
  panel.showResult(r, baselines, barLength(r));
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

function planeInput(problem: Problem, o: SolveOptions = options): SolveInput {
  return { kind: 'plane', problem, options: { ...o } };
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

const hud = new SolveHud($('#hud'), () => session.cancel());

/** The least-energy path of the editor's project (the session reports through its events). */
async function solveFull(arapPreview = false): Promise<void> {
  const problem = currentProblem();
  if (!problem) return;
  // An error was about the inputs before this change; the solve says again if it stays.
  clearError();
  await session.solve({ input: planeInput(problem), arapPreview });
}

session.on('start', ({ ladder }) => {
  panel.setLadder(ladder, 0, false);
  panel.setStatus(`solving (${options.method})…`, 'solving');
  hud.start(`Solving the least-energy path (${options.method})`, ladder);
});
session.on('state', ({ solving }) => setSolving(solving));
session.on('progress', (p) => {
  panel.progress(p, p.ladder);
  hud.progress(p, p.ladder);
});
session.on('cancelled', () => {
  panel.setStatus('cancelled — the last good path stays on screen', 'info');
  panel.setLadder([], 0, false);
});
session.on('error', ({ error }) => showError(error.message, error.code, error));
session.on('path', (e) => {
  const problem = (e.input as Extract<SolveInput, { kind: 'plane' }>).problem;
  const r = e.result;
  if (e.preview) return accept(r, problem, true, true);
  if (e.live) return acceptLive(r, problem, e.ms);
  if (e.restored) return acceptRestored(r, problem);
  debug.timings.lastRoundTripMs = e.ms;
  debug.timings.lastWorkerMs = r.workerMs;
  debug.solves++;
  clearError();
  baselines = [];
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
  if (e.input.kind === 'plane') void savePath(problem, e.input.options, r);
});

function acceptLive(r: PathResult, problem: Problem, ms: number): void {
  debug.timings.liveRoundTripMs.push(ms);
  debug.timings.liveWorkerMs.push(r.workerMs);
  debug.timings.liveReports.push(r.report);
  debug.liveSolves++;
  clearError();
  accept(r, problem, false);
  const from = r.report.init === 'given' ? 'warm start' : `from ${r.report.init}`;
  panel.setStatus(`live: ${r.nFrames} frames in ${r.report.total_ms.toFixed(0)} ms, ${from} (full solve on release)`, 'solving');
}

function acceptRestored(r: PathResult, problem: Problem): void {
  accept(r, problem, true);
  panel.setLadder(
    r.report.levels.map((l) => l.frames),
    0,
    true,
  );
  panel.setStatus(`restored: ${r.nFrames} frames, U = ${fmt(r.energy, 4)} (solved before the reload; the inputs are unchanged)`, 'ready');
  debug.restoredPath = true;
  document.body.dataset.solved = 'restored';
}

/** While dragging: a quick warm-started solve (the session keeps one in flight, latest wins). */
function solveLive(): void {
  const problem = M.toProblem(editor.project);
  if (!M.isIncomplete(problem)) void session.solveLive(planeInput(problem), LIVE_STEPS);
}

editor.onChange = (_p, how: ChangeMode) => {
  edited = true;
  if (how === 'live') solveLive();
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
  const s = shown;
  if (!s) return;
  let lin: PathResult | null;
  let arap: PathResult | null;
  try {
    [lin, arap] = await Promise.all([session.path('linear'), session.path('arap')]);
  } catch (e) {
    banner(`baseline failed: ${errorText(e)}`);
    return;
  }
  if (shown !== s || !lin || !arap) return;
  baselines = [lin, arap];
  debug.baselines = { linear: lin, arap };
  panel.showResult(s.result, baselines, barLength(s.result));
  let other: PathResult | undefined;
  if (($('#compare-other') as HTMLInputElement).checked) {
    // Not while a full solve runs (a solve would replace it): that solve redraws compare.
    other =
      (await session.path('other').catch((e: SolverError) => void banner(`the other-energy path failed: ${errorText(e)}`))) ?? undefined;
  }
  if (shown !== s) return;
  compare.show({ quads: s.quads, source: s.source }, { solve: s.result, linear: lin, arap, other }, pb.frame, (r) => {
    const dev = barLength(r);
    return dev === null ? '' : ` · bar length within ${(100 * dev).toFixed(1)} %`;
  });
  document.body.dataset.compare = 'ready';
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

function loadDemo(id: string): void {
  const d = demo(id);
  if (!d) return;
  timer.start();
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
  session.reset();
  syncControls();
  for (const b of document.querySelectorAll<HTMLButtonElement>('[data-demo]'))
    b.setAttribute('aria-pressed', String(b.dataset.demo === id));
  pb.seek(0);
  pb.play();
  void solveFull(true);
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
  bindAppControls({
    pb,
    loadDemo,
    setMode,
    setDisplay,
    setOptions: (o) => {
      options = { ...options, ...o };
      autosave();
      void solveFull();
    },
    setEnergy,
    updateCompare: () => void updateCompare(),
    editProject,
    project: () => editor.project,
    banner,
    solve: () => void solveFull(),
    cancel: () => session.cancel(),
    open: async (text) => {
      const p = await readProblemFile(client, text);
      const section = readDetailSection((JSON.parse(text) as { detail?: unknown }).detail, p.keys.length);
      bannerBox.clear('file');
      void (section ? detail.loadSection(section, p) : detail.loadDemo(null, p)).then(saveDetail);
      editor.history.push(editor.project);
      editor.load(M.fromProblem(p));
      demoId = null;
      options = { ...options, energy: p.energy ?? 'paper' };
      syncControls();
      timer.skipFirst();
      autosave();
      void solveFull();
    },
    save: async () => {
      const p = M.toProblem(editor.project);
      if (M.isIncomplete(p)) return banner(`Not saved: ${p.message}`, 'info');
      const file = withDetailSection(problemToJson({ ...p, energy: options.energy ?? 'paper' }), await detail.section());
      download(`${demoId ?? 'morph'}.problem.json`, JSON.stringify(file, null, 1));
    },
  });
  panel.onSwitchEnergy = () => setEnergy('symmetric');
  bindExports({
    view,
    pb,
    shown: () => shown,
    name: () => demoId ?? 'morph',
    pathFile: () => session.exportPath(),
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
  if (path) session.restore(path, planeInput(problem));
  else await solveFull(true);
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
