// Actual Morph 3D: shell morphs of fine surfaces (the paper's §4.3–4.4): demos, solve in
// the worker with progress and cancel, playback, physics vs linear blend, and a point-pair
// picker that builds a coarse mesh on two surfaces. The core does the math (solve,
// elevation maps, frame rebuild); this page draws.
import '../styles.css';
import '../ui/ui.css';
import './view3d.css';
import * as THREE from 'three';
import { Playback, type LoopMode } from '../playback/clock';
import { bindKeys } from '../playback/keyboard';
import { SolverError, coreError } from '../session/errors';
import { MorphSession, type Preview as LevelPreview } from '../session/session';
import { SolverClient } from '../solver/client';
import type { PathResult, SolveInput } from '../solver/protocol';
import { demoButtons } from '../ui/demo-buttons';
import { bindDrawer } from '../ui/drawer';
import { download } from '../ui/files';
import { drawStepPlot, fmt } from '../ui/plots';
import { boxOf } from './meshes';
import type { View3dDebug } from './debug';
import { DEMOS, type Demo3 } from './demos';
import { fetchDemo, parseNamed, readFiles } from './load';
import { elevationMaps, type ElevationMaps } from './elevation';
import { renderMetrics } from './panel';
import { ShapeView } from './shape-view';
import { Picker } from './picker';
import { Problem3Error, keyFlat, nNodes, problem3ToJson, type Problem3, type Vec3 } from './problem3';
import * as S from './surface';
import { Viewport } from './viewport';

type Mode = 'view' | 'compare' | 'pick';

interface Loaded {
  id: string;
  label: string;
  /** Null: surfaces only (pick a mesh on them). */
  problem: Problem3 | null;
  /** Per key: its fine surface, if given. */
  surfaces: (S.Mesh3 | null)[];
  names: string[];
  /** The elevation maps, built after the first solve (they depend on the keys only); null model: they failed. */
  detail?: ElevationMaps;
}

interface Solved {
  problem: Problem3;
  result: PathResult;
  linear: PathResult | null;
  detail: S.SurfaceDetail | null;
  steps: number;
}

/** The session's latest ladder level (drawn and played until the result replaces it; kept, marked cancelled, after Cancel). */
interface Preview extends LevelPreview {
  problem: Problem3;
  nNodes: number;
}

const $ = <T extends HTMLElement = HTMLElement>(sel: string): T => {
  const el = document.querySelector<T>(sel);
  if (!el) throw new Error(`missing ${sel}`);
  return el;
};

// ---- page state ----
const debug: View3dDebug = {
  demo: null,
  solves: 0,
  preview: null,
  previews: 0,
  frame: 0,
  nFrames: 0,
  energy: null,
  init: null,
  linearEnergy: null,
  invertedCount: null,
  nQuads: 0,
  nNodes: 0,
  detail: false,
  error: null,
  timings: {},
  showKey: (k) => {
    keyShown = k;
    drawFrame(pb.frame);
    vSolve.render();
  },
  pick: () => ({
    nodes: picker.nodes.length,
    quads: picker.quads.map((q) => [...q]),
    corners: [...picker.corners],
    pending: !!picker.pending,
  }),
  pickClient: (side, p) => picker.client(side, p),
  surfaceVertices: (k, every) => {
    const s = loaded?.surfaces[k];
    const out: Vec3[] = [];
    if (s)
      for (let i = 0; 3 * i < s.positions.length; i += every)
        out.push([s.positions[3 * i]!, s.positions[3 * i + 1]!, s.positions[3 * i + 2]!]);
    return out;
  },
  renders: () => vSolve.renders,
};
window.__view3d = debug;

const client = new SolverClient();
const session = new MorphSession(client);
const vSolve = new Viewport($('#host-solve'));
const vLinear = new Viewport($('#host-linear'));
vSolve.onCamera = () => vLinear.copyCamera(vSolve);
vLinear.onCamera = () => vSolve.copyCamera(vLinear);
const picker = new Picker($('#host-pick-a'), $('#host-pick-b'));
const pb = new Playback();
pb.mode = 'pingpong';

let mode: Mode = 'view';
let loaded: Loaded | null = null;
let solved: Solved | null = null;
let preview: Preview | null = null;
let keyShown: number | null = null;
let up = new THREE.Vector3(0, 1, 0);
let loadGen = 0;
let solveGen = 0;
let pickedFor: Loaded | null = null;
let bannerTimer: ReturnType<typeof setTimeout> | null = null;

// ---- elements ----
const showDetail = $<HTMLInputElement>('#show-detail');
const showMesh = $<HTMLInputElement>('#show-mesh');
const stepsSel = $<HTMLSelectElement>('#steps');
const solveBtn = $<HTMLButtonElement>('#solve');
const cancelBtn = $<HTMLButtonElement>('#cancel');
const statusEl = $('#status');
const ladderEl = $('#ladder');
const plot = $<HTMLCanvasElement>('#step-plot');
const scrub = $<HTMLInputElement>('#scrub');
const frameLabel = $('#frame-label');
const playBtn = $<HTMLButtonElement>('#play');
const viewStyle = () => ({ detail: showDetail.checked, mesh: showMesh.checked });
const shapeSolve = new ShapeView(vSolve, viewStyle);
const shapeLinear = new ShapeView(vLinear, viewStyle);

function setStatus(text: string, state: 'loading' | 'solving' | 'ready' | 'error' | 'idle'): void {
  statusEl.textContent = text;
  statusEl.dataset.state = state;
}

function setLoading(text: string | null): void {
  $('#loading').hidden = text === null;
  if (text !== null) $('#loading-text').textContent = text;
  document.body.dataset.state = text === null ? 'ready' : 'loading';
}

function banner(text: string | null, kind: 'error' | 'info' = 'error'): void {
  const b = $('#banner');
  if (bannerTimer) clearTimeout(bannerTimer);
  b.hidden = text === null;
  if (text === null) return;
  b.textContent = text;
  b.dataset.kind = kind;
  bannerTimer = setTimeout(() => (b.hidden = true), kind === 'error' ? 12_000 : 5000);
}

function fail(what: string, e: unknown): void {
  const code = coreError(e, e instanceof Problem3Error ? 'bad-file' : 'error').code;
  const message = `${what}: ${S.errorText(e)}`;
  debug.error = { code, message };
  setStatus(message, 'error');
  banner(message);
  setLoading(null);
}

// ---- drawing ----
function quadsOf(p: Problem3): Uint32Array {
  return Uint32Array.from(p.quads.flat());
}
const quadCache = new WeakMap<Problem3, Uint32Array>();
function quadArray(p: Problem3): Uint32Array {
  let q = quadCache.get(p);
  if (!q) {
    q = quadsOf(p);
    quadCache.set(p, q);
  }
  return q;
}

/** The fine surface of a path's frame f, rebuilt by the core (null without detail). */
function fineAt(s: Solved, r: PathResult, f: number): { tris: Uint32Array; pos: Float64Array } | null {
  if (!s.detail || !r.directors || !detailTris) return null;
  const out = fineOf(s.detail, detailTris, s.steps, r.nNodes, r.nFrames, r.frames, r.directors, f);
  if (!out) s.detail = null;
  return out;
}

/** `surfaceAt` of frame f of a path with `steps` per key segment; null (and the error shown) when the core refuses. */
function fineOf(
  detail: S.SurfaceDetail,
  tris: Uint32Array,
  steps: number,
  nNodes: number,
  nFrames: number,
  frames: Float64Array,
  directors: Float64Array,
  f: number,
): { tris: Uint32Array; pos: Float64Array } | null {
  const n = nNodes * 3;
  const { segment, t } = S.segmentOf(f, steps, nFrames);
  const t0 = performance.now();
  try {
    const pos = detail.surfaceAt(frames.subarray(f * n, (f + 1) * n), directors.subarray(f * n, (f + 1) * n), segment, t);
    debug.timings.surfaceAtMs = performance.now() - t0;
    return { tris, pos };
  } catch (e) {
    fail('Rebuilding the surface', e);
    return null;
  }
}

/** The preview's fine surface at frame f: the loaded problem's elevation maps, once built. */
function previewFine(p: Preview, f: number): { tris: Uint32Array; pos: Float64Array } | null {
  const d = loaded?.problem === p.problem ? loaded.detail : undefined;
  if (!d?.model || !d.tris || p.directors.length !== p.frames.length) return null;
  const out = fineOf(d.model, d.tris, p.steps, p.nNodes, p.nFrames, p.frames, p.directors, f);
  if (!out) d.model = null;
  return out;
}
let detailTris: Uint32Array | null = null;

function drawFrame(f: number): void {
  debug.frame = f;
  scrub.value = String(f);
  frameLabel.textContent = `${f} / ${Math.max(0, pb.nFrames - 1)}`;
  if (keyShown !== null && loaded?.problem) {
    const p = loaded.problem;
    const s = loaded.surfaces[keyShown];
    shapeSolve.show(quadArray(p), nNodes(p), keyFlat(p, keyShown), 0, s ? { tris: s.triangles, pos: s.positions } : null);
  } else if (preview) {
    const p = preview;
    const fp = Math.min(f, p.nFrames - 1);
    const fine = previewFine(p, fp);
    if (debug.preview) debug.preview.fine = !!fine;
    shapeSolve.show(quadArray(p.problem), p.nNodes, p.frames, fp * p.nNodes * 3, fine);
  } else if (solved) {
    const s = solved;
    const q = quadArray(s.problem);
    shapeSolve.show(q, s.result.nNodes, s.result.frames, f * s.result.nNodes * 3, fineAt(s, s.result, f));
    if (mode === 'compare' && s.linear) {
      const fl = Math.min(f, s.linear.nFrames - 1);
      shapeLinear.show(q, s.linear.nNodes, s.linear.frames, fl * s.linear.nNodes * 3, fineAt(s, s.linear, fl));
    }
  } else if (loaded?.problem) {
    const p = loaded.problem;
    const s0 = loaded.surfaces[0];
    shapeSolve.show(quadArray(p), nNodes(p), keyFlat(p, 0), 0, s0 ? { tris: s0.triangles, pos: s0.positions } : null);
  }
  if (solved && !preview) drawStepPlot(plot, plotSeries(), f - 1);
}

function plotSeries(): { label: string; values: ArrayLike<number>; colour: string }[] {
  if (!solved) return [];
  const out = [{ label: 'physics', values: solved.result.stepEnergy, colour: '#1f5fbf' }];
  if (solved.linear) out.push({ label: 'linear', values: solved.linear.stepEnergy, colour: '#c2410c' });
  return out;
}

/** Frame the camera on every key (nodes and fine surfaces). */
function fitCamera(): void {
  if (!loaded) return;
  const box = new THREE.Box3();
  const pts: ArrayLike<number>[] = [];
  for (const k of loaded.problem?.keys ?? []) pts.push(k.flat());
  // A picked mesh may cover a small part of the surfaces: frame the mesh then.
  if (loaded.id !== 'picked' || !loaded.problem) for (const s of loaded.surfaces) if (s) pts.push(s.positions);
  for (const p of pts) boxOf(p, box);
  if (box.isEmpty()) return;
  vSolve.fit(box, up, pts);
  vLinear.copyCamera(vSolve);
}

/** The up axis: the normal of a flat key (the disk), else +y. */
function upAxis(l: Loaded): THREE.Vector3 {
  const boxes: THREE.Box3[] = [];
  for (const k of l.problem?.keys ?? []) boxes.push(boxOf(k.flat()));
  for (const s of l.surfaces) if (s) boxes.push(boxOf(s.positions));
  for (const b of boxes) {
    const s = b.getSize(new THREE.Vector3()).toArray();
    const max = Math.max(...s);
    const i = s.indexOf(Math.min(...s));
    if (max > 0 && s[i]! < 0.1 * max) return new THREE.Vector3(i === 0 ? 1 : 0, i === 1 ? 1 : 0, i === 2 ? 1 : 0);
  }
  return new THREE.Vector3(0, 1, 0);
}

// ---- metrics ----
function metrics(): void {
  renderMetrics(
    solved && {
      ...solved,
      inverted: debug.invertedCount ?? 0,
      workerMs: debug.timings.solveWorkerMs,
      fineTriangles: detailTris && detailTris.length / 3,
    },
    loaded?.problem ?? null,
  );
}

function detailNote(text: string): void {
  $('#detail-note').textContent = text;
}

// ---- loading ----
async function loadDemo(d: Demo3): Promise<void> {
  const gen = ++loadGen;
  const t0 = performance.now();
  markDemo(d.id);
  setLoading(`Loading ${d.label}…`);
  setStatus('Loading…', 'loading');
  try {
    const f = await fetchDemo(d, (bytes, name, format) => parseNamed(client, bytes, name, format));
    if (gen !== loadGen) return;
    debug.timings.loadMs = performance.now() - t0;
    await setLoaded({ id: d.id, label: d.label, ...f });
  } catch (e) {
    if (gen === loadGen) fail(`Could not load ${d.label}`, e);
  }
}

async function openFiles(files: File[]): Promise<void> {
  const gen = ++loadGen;
  markDemo(null);
  try {
    setLoading('Reading the files…');
    const f = await readFiles(files, (bytes, name, format) => parseNamed(client, bytes, name, format));
    if (gen !== loadGen) return;
    await setLoaded({ id: 'file', ...f });
    if (!f.problem) setMode('pick');
  } catch (e) {
    if (gen === loadGen) fail('Could not open the files', e);
  }
}

async function setLoaded(l: Loaded): Promise<void> {
  if (loaded && loaded !== l) loaded.detail?.model?.free?.();
  loaded = l;
  debug.demo = l.id === 'file' ? null : l.id;
  debug.error = null;
  banner(null);
  solveGen++; // the solve in flight (if any) is for the old problem: drop its replies
  session.reset();
  cancelBtn.disabled = true;
  solveBtn.disabled = !l.problem;
  ladder(0, 0);
  solved = null;
  clearPreview();
  detailTris = null;
  debug.energy = debug.linearEnergy = debug.invertedCount = null;
  debug.timings = { ...(debug.timings.loadMs !== undefined ? { loadMs: debug.timings.loadMs } : {}) };
  shapeSolve.reset();
  shapeLinear.reset();
  up = upAxis(l);
  keyShown = null;
  pickedFor = null;
  if (l.problem) {
    // Steps: the file's, unless the page's URL asks for others (?steps=16).
    const want = Number(new URLSearchParams(location.search).get('steps'));
    const steps = Number.isInteger(want) && want >= 1 && want <= 1024 ? want : l.problem.steps;
    const opts = [...stepsSel.options].map((o) => Number(o.value));
    if (!opts.includes(steps)) stepsSel.add(new Option(String(steps), String(steps)));
    stepsSel.value = String(steps);
  }
  pb.pause();
  pb.setFrames(1);
  fitCamera();
  drawFrame(0);
  metrics();
  detailNote(
    l.surfaces.length ? `Fine surfaces: ${l.names.join(', ')}.` : 'No fine surfaces given: the coarse shell patches are shown shaded.',
  );
  if (mode === 'pick') preparePick();
  if (l.problem) {
    // The worker solves while this thread builds the elevation maps (they need the keys only).
    const solving = solve();
    if (l.surfaces.length) {
      await new Promise((res) => requestAnimationFrame(() => setTimeout(res)));
      if (loaded === l && !l.detail) {
        l.detail = buildDetail(l.problem, l);
        if (l.detail.banner) banner(l.detail.banner, 'info');
      }
    }
    await solving;
  } else {
    setLoading(null);
    setStatus('Pick a mesh on the two surfaces, then solve it.', 'idle');
  }
}

// ---- solving ----
function ladder(n: number, active: number): void {
  ladderEl.replaceChildren(
    ...Array.from({ length: n }, (_, i) => {
      const s = document.createElement('span');
      s.textContent = String(i + 1);
      if (i < active) s.className = 'done';
      else if (i === active) s.className = 'active';
      return s;
    }),
  );
}

session.on('progress', (p) => {
  ladder(p.nLevels, p.level);
  const text = `Solving: level ${p.level + 1}/${p.nLevels}, ${p.frames} frames, iteration ${p.iteration}, U = ${fmt(p.energy, 4)}`;
  setStatus(text, 'solving');
  setLoading(preview ? previewPill(preview) : text);
});

function previewLabel(p: Preview): string {
  return `ladder level ${p.level}/${p.nLevels || '?'} (${p.nFrames} frames, U = ${fmt(p.energy, 4)})`;
}

/** The pill over the view while a preview plays: which level it is, and what is being solved now. */
function previewPill(p: Preview): string {
  const q = session.progress;
  const next = q && q.level + 1 > p.level ? ` level ${q.level + 1}/${q.nLevels}` : '';
  return `Preview: ${previewLabel(p)} — solving${next}…`;
}

/** A ladder level's path arrived: draw and play it (its own frame count) until the result replaces it. */
session.on('level', (l) => {
  if (l.input.kind !== 'shell') return;
  const problem = l.input.problem;
  const n = nNodes(problem);
  if (l.nFrames < 1 || l.frames.length !== l.nFrames * n * 3) return; // not a shell path of this mesh
  preview = { ...l, problem, nNodes: n };
  debug.previews++;
  syncPreviewDebug();
  keyShown = null;
  setLoading(previewPill(preview));
  $('#u-solve').textContent = `preview, level ${preview.level}: U = ${fmt(l.energy, 4)}`;
  setPathFrames(l.nFrames);
  // Play from the solve's first level on; later levels keep the user's pause and place.
  if (l.level === 1 && mode !== 'pick') pb.play();
});

function syncPreviewDebug(): void {
  const p = preview;
  debug.preview = p && {
    steps: p.steps,
    nFrames: p.nFrames,
    level: p.level,
    nLevels: p.nLevels,
    energy: p.energy,
    cancelled: p.cancelled,
    fine: debug.preview?.fine ?? false,
  };
}

/** Playback and scrub over n frames (redraws). */
function setPathFrames(n: number): void {
  scrub.max = String(Math.max(0, n - 1));
  pb.setFrames(n);
}

/** Drop the preview (the view goes back to the solved path, or the keys). */
function clearPreview(): void {
  if (!preview) return;
  preview = null;
  syncPreviewDebug();
  setPathFrames(solved ? solved.result.nFrames : 1);
  $('#u-solve').textContent = solved ? `U = ${fmt(solved.result.energy, 4)}` : '';
}

session.on('state', ({ solving }) => {
  solveBtn.disabled = solving || !loaded?.problem;
  cancelBtn.disabled = !solving;
});
session.on('error', ({ error }) => {
  clearPreview();
  fail('The solve failed', error);
});
session.on('cancelled', () => cancelled());

/**
 * Solve the loaded problem at the chosen steps: the ladder with level previews, the
 * linear blend beside it; a warm start from the solved path when only the step count
 * went down to a divisor of its own (one Newton level, no ladder).
 */
async function solve(): Promise<void> {
  const l = loaded;
  if (!l?.problem) return;
  const problem = l.problem;
  const gen = ++solveGen;
  const steps = Number(stepsSel.value) || problem.steps;
  const input: SolveInput = { kind: 'shell', problem, options: { steps } };
  clearPreview();
  ladder(0, 0);
  setStatus('Solving…', 'solving');
  setLoading(`Solving ${l.label} in the worker…`);
  const t0 = performance.now();
  const r = await session.solve({ input, levels: true, baselines: ['linear'], warm: true });
  if (gen !== solveGen || !r) return;
  try {
    debug.timings.solveRoundTripMs = performance.now() - t0;
    debug.timings.solveWorkerMs = r.workerMs;
    if (r.dim !== 3)
      throw new SolverError(
        'this build of the core solved the problem as 2D (its result has no dim 3): rebuild the wasm with the 3D shell solver',
        'no-3d',
      );
    const lin = await session.path('linear', input).catch(() => null);
    if (gen !== solveGen) return;
    if (lin) debug.timings.linearWorkerMs = lin.workerMs;
    let inv = 0;
    for (let i = 0; i < r.inverted.length; i++) inv += r.inverted[i]!;
    solved = { problem, result: r, linear: lin && lin.dim === 3 ? lin : null, detail: null, steps };
    debug.energy = r.energy;
    debug.init = r.report.init;
    debug.linearEnergy = solved.linear?.energy ?? null;
    debug.invertedCount = inv;
    debug.nQuads = r.nQuads;
    debug.nNodes = r.nNodes;
    ladder(r.report.levels.length, r.report.levels.length);
    if (l.surfaces.length) {
      if (!l.detail) {
        setLoading('Building the elevation maps…');
        await new Promise((res) => requestAnimationFrame(() => setTimeout(res)));
        if (gen !== solveGen) return;
        l.detail = buildDetail(problem, l);
        if (l.detail.banner) banner(l.detail.banner, 'info');
      }
      solved.detail = l.detail.model;
      detailTris = l.detail.tris;
      detailNote(l.detail.note);
    }
    debug.detail = !!solved.detail;
    preview = null;
    syncPreviewDebug();
    setLoading(null);
    const converged = r.report.converged ? '' : ' (not converged: the best path found)';
    setStatus(`Solved in ${(r.workerMs / 1000).toFixed(2)} s: U = ${fmt(r.energy, 4)}${converged}`, r.report.converged ? 'ready' : 'error');
    if (inv) banner(`${inv} element-frames are inverted (det J ≤ 0).`, 'info');
    pb.setFrames(r.nFrames);
    scrub.max = String(r.nFrames - 1);
    metrics();
    debug.nFrames = r.nFrames;
    debug.solves++;
    drawFrame(pb.frame);
    if (mode !== 'pick') pb.play();
  } catch (e) {
    if (gen !== solveGen) return;
    clearPreview();
    fail('The solve failed', e);
  }
}

/** The elevation maps of the loaded surfaces (the loading pill says so; the time goes to the debug hook). */
function buildDetail(problem: Problem3, l: Loaded): NonNullable<Loaded['detail']> {
  setLoading('Building the elevation maps…');
  const d = elevationMaps(problem, l.surfaces, l.names);
  if (d.ms !== undefined) debug.timings.detailMs = d.ms;
  return d;
}

// ---- modes ----
function setMode(m: Mode): void {
  mode = m;
  document.body.dataset.mode = m;
  for (const b of document.querySelectorAll<HTMLButtonElement>('button[data-mode]'))
    b.setAttribute('aria-pressed', String(b.dataset.mode === m));
  $('#views').hidden = m === 'pick';
  $('#view-linear').hidden = m !== 'compare';
  $('#pick').hidden = m !== 'pick';
  if (m === 'pick') {
    pb.pause();
    preparePick();
  } else {
    vLinear.copyCamera(vSolve);
    drawFrame(pb.frame);
  }
}

function preparePick(): void {
  if (!loaded || pickedFor === loaded) return;
  pickedFor = loaded;
  const s = loaded.surfaces;
  picker.setKeys([s[0] ?? null, s[1] ?? null], loaded.problem, up);
  $('#pick-name-a').textContent = loaded.names[0] ?? '(coarse patches of key 0)';
  $('#pick-name-b').textContent = loaded.names[1] ?? '(coarse patches of key 1)';
  pickHint(picker.hint());
}

function pickHint(text: string, bad = false): void {
  const h = $('#pick-hint');
  h.textContent = text;
  h.dataset.bad = String(bad);
  $<HTMLButtonElement>('#pick-solve').disabled = picker.quads.length === 0;
  $('#pick').dataset.quads = String(picker.quads.length);
}
picker.onChange = pickHint;

$('#pick-undo').addEventListener('click', () => picker.undo());
$('#pick-clear').addEventListener('click', () => {
  picker.clear();
  pickHint(picker.hint());
});
$('#pick-solve').addEventListener('click', () => {
  const p = picker.problem(Number(stepsSel.value) || 32);
  if (!p || !loaded) return;
  const base = loaded;
  const surfaces = base.surfaces.slice(0, 2);
  setMode('view');
  void setLoaded({ id: 'picked', label: 'your mesh', problem: p, surfaces, names: base.names.slice(0, 2) }).then(() => {
    // Keep the picked points in pick mode for more editing.
    pickedFor = loaded;
  });
});

// ---- controls ----
function markDemo(id: string | null): void {
  for (const b of document.querySelectorAll<HTMLButtonElement>('[data-demo]'))
    b.setAttribute('aria-pressed', String(b.dataset.demo === id));
}

demoButtons($('#demos'), DEMOS, (d) => void loadDemo(d));

for (const b of document.querySelectorAll<HTMLButtonElement>('button[data-mode]'))
  b.addEventListener('click', () => setMode(b.dataset.mode as Mode));
showDetail.addEventListener('change', () => drawFrame(pb.frame));
showMesh.addEventListener('change', () => drawFrame(pb.frame));
solveBtn.addEventListener('click', () => void solve());
stepsSel.addEventListener('change', () => void solve());
/** After Cancel: the last preview stays on screen, said to be an unfinished coarse level. */
function cancelled(): void {
  solveGen++;
  setLoading(null);
  if (!preview) {
    setStatus('Cancelled.', 'idle');
    return;
  }
  preview.cancelled = true;
  syncPreviewDebug();
  const text = `Cancelled. Shown: the unfinished coarse path of ${previewLabel(preview)}, not the solved morph.`;
  setStatus(text, 'idle');
  banner(text, 'info');
  $('#u-solve').textContent = `cancelled preview, level ${preview.level}: U = ${fmt(preview.energy, 4)}`;
}
cancelBtn.addEventListener('click', () => session.cancel());
$('#save').addEventListener('click', () => {
  const p = mode === 'pick' ? (picker.problem(Number(stepsSel.value) || 32) ?? loaded?.problem) : loaded?.problem;
  if (!p) return banner('Nothing to save yet: load a demo or pick a mesh.', 'info');
  const name = mode === 'pick' || loaded?.id === 'picked' ? 'picked-mesh' : (loaded?.id ?? 'problem');
  download(`${name}.json`, JSON.stringify(problem3ToJson(p)));
});
const fileInput = $<HTMLInputElement>('#open-file');
$('#open').addEventListener('click', () => fileInput.click());
fileInput.addEventListener('change', () => {
  const files = [...(fileInput.files ?? [])];
  fileInput.value = '';
  if (files.length) void openFiles(files);
});

/**
 * Redraws of a preview while the worker still solves: at most one per PREVIEW_DRAW_MS (the
 * page's software rendering shares the 2 cores with the solve; at 30 fps it cost the vase
 * solve ≈ 15 %), the last frame asked for always drawn.
 */
const PREVIEW_DRAW_MS = 80;
let lastDraw = 0;
let drawPending = false;
pb.onFrame = (f) => {
  if (!preview || preview.cancelled || !session.solving) return drawFrame(f);
  const wait = PREVIEW_DRAW_MS - (performance.now() - lastDraw);
  if (wait <= 0) {
    lastDraw = performance.now();
    drawFrame(f);
  } else if (!drawPending) {
    drawPending = true;
    setTimeout(() => {
      drawPending = false;
      lastDraw = performance.now();
      drawFrame(pb.frame);
    }, wait);
  }
};
pb.onState = () => {
  playBtn.textContent = pb.playing ? '❚❚' : '▶';
  document.body.dataset.playing = String(pb.playing);
};
playBtn.addEventListener('click', () => pb.toggle());
$('#prev').addEventListener('click', () => pb.step(-1));
$('#next').addEventListener('click', () => pb.step(1));
scrub.addEventListener('input', () => {
  pb.pause();
  pb.seek(Number(scrub.value));
});
$<HTMLSelectElement>('#speed').addEventListener('change', (ev) => (pb.speed = Number((ev.target as HTMLSelectElement).value)));
$<HTMLSelectElement>('#loop').addEventListener('change', (ev) => (pb.mode = (ev.target as HTMLSelectElement).value as LoopMode));
bindKeys(pb, () => mode !== 'pick');
bindDrawer();
window.addEventListener('resize', () => solved && drawStepPlot(plot, plotSeries(), pb.frame - 1));

// ---- start ----
async function start(): Promise<void> {
  setLoading('Loading the core…');
  try {
    await S.loadCore();
  } catch (e) {
    fail('The wasm core did not load', e);
    return;
  }
  const want = new URLSearchParams(location.search).get('demo');
  const d = DEMOS.find((x) => x.id === want) ?? DEMOS[0];
  if (d) await loadDemo(d);
  else {
    setLoading(null);
    setStatus('No 3D demos in this build: open a problem or two surfaces.', 'idle');
  }
}
void start();
