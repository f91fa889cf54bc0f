// Detailed shapes in the app (issue 5): per key an SVG outline (and optionally an image),
// the core's elevation maps built on the main thread, and a layer over the morph view
// that draws every frame's detailed outline, filled shape and image morph. The panel
// section #detail holds the imports and switches.
import type { DetailDemoSpec } from '../demos/detail-demos';
import { keyName } from '../editor/model';
import type { MorphView } from '../scene/view';
import type { Box } from '../scene/shape';
import type { Problem } from '../solver/problem';
import { DetailError, detailError, loadCore, type Core, type Detail, type Rings } from './core';
import type { GridStats, KeyImage } from './image-morph';
import { drawOutline } from './draw';
import { buildMaps, placeOutline } from './build';
import { DetailLayer, type LayerStyle } from './layer';
import { type DetailSection, svgDocument } from './problem-section';
import { parseSvgOutline, ringsBox } from './svg';

interface Slot {
  /** As imported (world units, y up), where its image goes, and the SVG text (for the file). */
  source: { name: string; rings: Rings; rect: Box; warnings: string[]; exact?: boolean; text: string } | null;
  /** `file`: the imported file; `url`: where a file's section had it (both kept for Save and the autosave). */
  image: { name: string; image: TexImageSource; file?: Blob; url?: string } | null;
  error: string | null;
}

export interface DetailDebug {
  active: boolean;
  builds: number;
  buildMs: number[];
  error: { code: string; message: string; key?: number } | null;
  grid: GridStats | null;
  /** ms per frame update (outline, fill, image placement), the last 2000. */
  updateMs: number[];
  lastOutline: () => number[][];
  style: () => LayerStyle;
  /** The SVG importer alone: rings in world units (y up), or the error's code and message. */
  parseSvg: (text: string) => Promise<{ rings: number[][]; warnings: string[]; viewBox: Box | null } | { code: string; message: string }>;
}

declare global {
  interface Window {
    __detail: DetailDebug;
  }
}

function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  props: Record<string, unknown> = {},
  ...kids: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  Object.assign(e, props);
  e.append(...kids);
  return e;
}

/** Elevation samples per boundary edge for imported outlines (fingers need ~30). */
const DEFAULT_RESOLUTION = 32;
/** Image-morph grid cells along the longer side of key 0's shape (the boundary ribbon gives the edge; inside, ~5 cells an element follow the bilinear map). */
const GRID_CELLS = 72;

function fmtInt(n: number): string {
  return n.toLocaleString('en-US').replace(/,/g, ' ');
}

/** Image (a file, or a URL) → a decoded image. */
function loadImage(from: Blob | string): Promise<HTMLImageElement> {
  return new Promise((resolve, reject) => {
    const url = typeof from === 'string' ? from : URL.createObjectURL(from);
    const done = () => typeof from !== 'string' && URL.revokeObjectURL(url);
    const img = new Image();
    img.onload = () => {
      done();
      resolve(img);
    };
    img.onerror = () => {
      done();
      reject(new Error('the file is not an image the browser can read'));
    };
    img.src = url;
  });
}

/** A file's bytes as a data: URL (an image in the problem file). */
function dataUrl(file: Blob): Promise<string> {
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onerror = () => reject(new Error('could not read the image'));
    r.onload = () => resolve(String(r.result));
    r.readAsDataURL(file);
  });
}

export class DetailController {
  readonly layer: DetailLayer;
  /** Other views drawing the same detail (see `attach`). */
  private readonly mirrors: { view: MorphView; layer: DetailLayer }[] = [];
  private core: Core | null = null;
  private slots: Slot[] = [];
  private problem: Problem | null = null;
  private detail: Detail | null = null;
  private builtFor = '';
  private resolution = DEFAULT_RESOLUTION;
  private placement: 'drawn' | 'fit' = 'drawn';
  private paint: DetailDemoSpec['paint'] | null = null;
  private gridTimer: ReturnType<typeof setTimeout> | null = null;
  private gridGen = 0;
  /** Per key, the fit's scale adjustment (fit mode: tried until the mesh covers the outline). */
  private fitScale: number[] = [];
  private buildNote = '';
  private imageNote = '';
  private readonly keysHost: HTMLElement;
  private readonly opts = el('div', { className: 'detail-opts' });
  private readonly status: HTMLElement;
  readonly debug: DetailDebug;
  /** Show frame f (pauses playback); set by the page. */
  seek: ((f: number) => void) | null = null;
  /** The user changed the outlines or images (import, draw, remove, options). */
  onUserChange: (() => void) | null = null;
  /** Errors worth a banner (import and build failures); null once a build succeeds. */
  onError: ((message: string | null) => void) | null = null;

  constructor(
    private readonly view: MorphView,
    private readonly host: HTMLElement,
  ) {
    this.layer = new DetailLayer(view);
    view.overlay.add(this.layer.group);
    view.beforeRender = (f) => this.layer.update(f);
    this.debug = {
      active: false,
      builds: 0,
      buildMs: [],
      error: null,
      grid: null,
      updateMs: [],
      lastOutline: () => this.layer.lastOutline.map((r) => [...r]),
      style: () => this.layer.getStyle(),
      parseSvg: async (text) => {
        try {
          const o = parseSvgOutline(await this.loadCore(), text);
          return { rings: o.rings.map((r) => [...r]), warnings: o.warnings, viewBox: o.viewBox };
        } catch (e) {
          const d = detailError(e);
          return { code: d.code, message: d.message };
        }
      },
    };
    window.__detail = this.debug;
    this.layer.onUpdate = (_f, ms) => {
      if (this.debug.updateMs.length >= 2000) this.debug.updateMs.shift();
      this.debug.updateMs.push(ms);
    };
    this.keysHost = el('div', { className: 'detail-keys' });
    this.status = el('p', { className: 'status detail-status', id: 'detail-status' });
    this.status.setAttribute('role', 'status');
    this.buildPanel();
  }

  // ------------------------------------------------------------------ panel

  private buildPanel(): void {
    const check = (id: string, label: string, key: keyof LayerStyle) => {
      const i = el('input', { type: 'checkbox', id, checked: this.layer.getStyle()[key] });
      i.addEventListener('change', () => this.setLayerStyle({ [key]: i.checked }));
      return el('label', { className: 'row' }, i, ` ${label}`);
    };
    const res = el('select', { id: 'detail-res' });
    for (const n of [8, 16, 24, 32, 64]) res.append(el('option', { value: String(n), textContent: String(n) }));
    res.value = String(this.resolution);
    res.addEventListener('change', () => {
      this.resolution = Number(res.value);
      this.onUserChange?.();
      void this.rebuild(true);
    });
    const place = el('select', { id: 'detail-place' });
    place.append(el('option', { value: 'drawn', textContent: 'as drawn' }), el('option', { value: 'fit', textContent: 'fit to mesh' }));
    place.addEventListener('change', () => {
      this.placement = place.value === 'fit' ? 'fit' : 'drawn';
      this.onUserChange?.();
      void this.rebuild(true);
    });
    const clear = el('button', { type: 'button', id: 'detail-clear', textContent: 'Remove detail' });
    clear.addEventListener('click', () => {
      this.clear();
      this.onUserChange?.();
    });
    this.host.replaceChildren(
      el('h2', { textContent: 'Detailed shape' }),
      el('p', {
        className: 'hint',
        textContent:
          'Per key, an outline (SVG) and optionally an image. The outline is stored as elevations along the mesh boundary; every frame draws its solved mesh plus the elevations blended between its keys.',
      }),
      this.keysHost,
      this.opts,
      this.status,
    );
    this.opts.append(
      el(
        'label',
        {
          className: 'row',
          title:
            'As drawn: SVG user units are mesh units (y flipped). Fit: the outline is scaled and moved to the key mesh’s area and centre.',
        },
        'Placement',
        place,
      ),
      el('label', { className: 'row', title: 'Elevation samples per boundary edge (the same on every key)' }, 'Samples per edge', res),
      el(
        'div',
        { className: 'detail-show' },
        check('detail-outline', 'Outline', 'outline'),
        check('detail-fill', 'Filled shape', 'fill'),
        check('detail-image', 'Image morph', 'image'),
        check('detail-mesh', 'Mesh', 'mesh'),
      ),
      clear,
    );
    this.renderKeys();
  }

  private renderKeys(): void {
    const rows = this.slots.map((s, k) => {
      const outline = el('input', { type: 'file', accept: '.svg,image/svg+xml', id: `detail-outline-${k}`, hidden: true });
      outline.addEventListener('change', () => {
        const f = outline.files?.[0];
        outline.value = '';
        if (f) void this.importOutline(k, f);
      });
      const image = el('input', { type: 'file', accept: 'image/*', id: `detail-image-${k}`, hidden: true });
      image.addEventListener('change', () => {
        const f = image.files?.[0];
        image.value = '';
        if (f) void this.importImage(k, f);
      });
      const draw = el('button', {
        type: 'button',
        className: 'file-btn',
        id: `detail-draw-${k}`,
        textContent: 'Draw',
        title: `Draw key ${keyName(k)}’s outline by hand over the view`,
      });
      draw.addEventListener('click', () => void this.drawKey(k));
      const info = s.error
        ? el('span', { className: 'detail-info bad', textContent: s.error })
        : el(
            'span',
            { className: 'detail-info' },
            s.source ? `${s.source.name} · ${fmtInt(s.source.rings.reduce((n, r) => n + r.length / 2, 0))} pts` : 'no outline',
            s.image ? ` · ${s.image.name}` : '',
          );
      return el(
        'div',
        { className: 'detail-key' },
        el('span', { className: 'detail-k', textContent: keyName(k) }),
        el('label', { className: 'file-btn', title: `Import key ${keyName(k)}’s outline (SVG)` }, 'SVG…', outline),
        el('label', { className: 'file-btn', title: `Image for key ${keyName(k)} (the image morph)` }, 'Image…', image),
        draw,
        info,
      );
    });
    this.keysHost.replaceChildren(...rows);
    // The options once there is something to show.
    this.opts.hidden = !this.slots.some((s) => s.source);
    this.debug.active = this.detail !== null;
    document.body.dataset.detail = this.detail ? 'on' : 'off';
  }

  private showNote(): void {
    if (this.detail) this.setStatus(this.buildNote + (this.imageNote ? ` · ${this.imageNote}` : ''), 'ready');
  }

  private setStatus(text: string, state: 'ready' | 'error' | 'info' = 'info'): void {
    this.status.textContent = text;
    this.status.dataset.state = state;
  }

  // ------------------------------------------------------------------ state

  /** The problem on screen changed (a solve was accepted): rebuild if the keys moved. */
  setProblem(problem: Problem): void {
    const nk = problem.keys.length;
    const resized = this.slots.length !== nk;
    while (this.slots.length < nk) this.slots.push({ source: null, image: null, error: null });
    this.slots.length = nk;
    this.problem = problem;
    if (resized) this.renderKeys();
    void this.rebuild();
  }

  /** Remove every outline and image (the coarse drawing comes back). */
  clear(): void {
    this.slots = this.slots.map(() => ({ source: null, image: null, error: null }));
    this.paint = null;
    this.setDetail(null);
    this.setStatus('');
    this.renderKeys();
  }

  /** A demo's outlines and painted images (or none). */
  async loadDemo(spec: DetailDemoSpec | null, problem: Problem): Promise<void> {
    this.problem = problem;
    this.slots = problem.keys.map(() => ({ source: null, image: null, error: null }));
    this.paint = spec?.paint ?? null;
    this.setDetail(null);
    this.setStatus('');
    this.resolution = spec?.resolution ?? DEFAULT_RESOLUTION;
    (this.host.querySelector('#detail-res') as HTMLSelectElement).value = String(this.resolution);
    if (!spec) return this.renderKeys();
    const c = await this.loadCore();
    spec.outlines.forEach((o, k) => {
      if (k < this.slots.length) this.setOutline(c, k, o.name, o.text);
    });
    this.renderKeys();
    await this.rebuild(true);
  }

  /**
   * Draw the detailed shape over another view of a path of the same mesh too (Compare's
   * three views): outline, fill and mesh as set here; the image morph stays in the main view.
   */
  attach(view: MorphView): void {
    const layer = new DetailLayer(view);
    layer.setStyle({ ...this.layer.getStyle(), image: false });
    view.overlay.add(layer.group);
    view.beforeRender = (f) => layer.update(f);
    this.mirrors.push({ view, layer });
    const p = this.problem;
    layer.setDetail(this.detail, p ? new Uint32Array(p.quads.flat()) : new Uint32Array(), p?.keys.length ?? 0);
    view.setStyle({ body: this.detail === null });
  }

  private setLayerStyle(s: Partial<LayerStyle>): void {
    this.layer.setStyle(s);
    for (const m of this.mirrors) m.layer.setStyle({ ...s, image: false });
  }

  /**
   * The user's outlines and images as the problem file's `detail` section (images as data:
   * URLs, or the URL a file gave), or null if there are none (nothing, or a demo's).
   */
  async section(): Promise<DetailSection | null> {
    if (this.paint || !this.slots.some((s) => s.source)) return null;
    const keys = await Promise.all(
      this.slots.map(async (s) => {
        if (!s.source) return null;
        const k: DetailSection['keys'][number] = { svg: s.source.text, name: s.source.name };
        if (s.source.exact) k.exact = true;
        const url = s.image?.url ?? (s.image?.file ? await dataUrl(s.image.file) : undefined);
        if (url) {
          k.image = url;
          k.imageName = s.image!.name;
        }
        return k;
      }),
    );
    // A half-imported detail (a key without outline) is not a section yet.
    if (keys.some((k) => k === null)) return null;
    return { keys: keys as DetailSection['keys'], resolution: this.resolution, placement: this.placement };
  }

  /** Bring back a problem file's (or the autosave's) `detail` section for `problem`; image URLs relative to `base`. */
  async loadSection(section: DetailSection, problem: Problem, base = document.baseURI): Promise<void> {
    if (section.keys.length !== problem.keys.length) return;
    await this.loadDemo(null, problem);
    this.placement = section.placement === 'fit' ? 'fit' : 'drawn';
    this.resolution = section.resolution ?? DEFAULT_RESOLUTION;
    (this.host.querySelector('#detail-res') as HTMLSelectElement).value = String(this.resolution);
    (this.host.querySelector('#detail-place') as HTMLSelectElement).value = this.placement;
    const c = await this.loadCore();
    for (const [k, key] of section.keys.entries()) {
      if (!this.setOutline(c, k, key.name ?? `key ${keyName(k)} outline`, svgDocument(key.svg))) continue;
      if (key.exact) this.slots[k]!.source!.exact = true;
      if (key.image) {
        const url = new URL(key.image, base).href;
        try {
          this.slots[k]!.image = {
            name: key.imageName ?? (url.startsWith('data:') ? 'image' : url.split('/').pop()!),
            image: await loadImage(url),
            url,
          };
        } catch {
          // An image the browser cannot decode (or reach): the outline still comes back.
        }
      }
    }
    this.renderKeys();
    await this.rebuild(true);
  }

  private async loadCore(): Promise<Core> {
    this.core ??= await loadCore();
    return this.core;
  }

  private setOutline(c: Core, k: number, name: string, text: string): boolean {
    const slot = this.slots[k]!;
    try {
      const o = parseSvgOutline(c, text);
      slot.source = { name, rings: o.rings, rect: o.viewBox ?? ringsBox(o.rings), warnings: o.warnings, text };
      slot.error = null;
      return true;
    } catch (e) {
      const d = detailError(e);
      slot.error = `${name}: ${d.message}`;
      this.debug.error = { code: d.code, message: slot.error, key: k };
      this.setStatus(`Key ${keyName(k)}: ${slot.error}`, 'error');
      this.onError?.(`Key ${keyName(k)} outline: ${slot.error}`);
      return false;
    }
  }

  async importOutline(k: number, file: File): Promise<void> {
    if (file.type.startsWith('image/') && file.type !== 'image/svg+xml') {
      const msg = `${file.name} is a picture, not an SVG outline: use “Image…” for pictures`;
      this.slots[k]!.error = msg;
      this.debug.error = { code: 'malformed-svg', message: msg, key: k };
      this.setStatus(`Key ${keyName(k)}: ${msg}`, 'error');
      this.onError?.(`Key ${keyName(k)} outline: ${msg}`);
      this.renderKeys();
      return;
    }
    const c = await this.loadCore();
    const text = await file.text();
    // A user's outline replaces the demo's painted pictures (they belong to the demo's outlines).
    this.paint = null;
    const ok = this.setOutline(c, k, file.name, text);
    this.renderKeys();
    if (ok) this.onUserChange?.();
    if (ok) await this.rebuild(true);
  }

  /** Draw key k's outline by hand (shown at key k's frame). */
  async drawKey(k: number): Promise<void> {
    const r = this.view.result;
    const nk = this.slots.length;
    if (r && nk > 1) this.seek?.(Math.round((k * (r.nFrames - 1)) / (nk - 1)));
    const text = await drawOutline(this.view, `key ${keyName(k)}’s outline`);
    if (!text) return;
    const c = await this.loadCore();
    this.paint = null;
    const ok = this.setOutline(c, k, 'drawn outline', text);
    // Drawn over the view: in world units already, whatever the placement.
    if (ok) this.slots[k]!.source!.exact = true;
    this.renderKeys();
    if (ok) this.onUserChange?.();
    if (ok) await this.rebuild(true);
  }

  async importImage(k: number, file: File): Promise<void> {
    try {
      const img = await loadImage(file);
      this.slots[k]!.image = { name: file.name, image: img, file };
      this.paint = null;
      this.renderKeys();
      this.onUserChange?.();
      this.scheduleGrid(0);
    } catch (e) {
      this.setStatus(`Key ${keyName(k)} image “${file.name}”: ${e instanceof Error ? e.message : String(e)}`, 'error');
    }
  }

  /** Key k's outline as used (placed as drawn, or fitted onto the key's mesh, with the fit's scale) and its image rect. */
  private placed(k: number): { rings: Rings; rect: Box } | null {
    const s = this.slots[k]?.source;
    if (!s || !this.problem) return null;
    return placeOutline(this.problem, k, s, this.placement, this.fitScale[k] ?? 1);
  }

  private setDetail(d: Detail | null): void {
    if (this.detail && this.detail !== d) this.detail.free();
    this.detail = d;
    if (!d) {
      this.builtFor = '';
      this.layer.image.clear();
      this.view.fitExtra = null;
    }
    const p = this.problem;
    this.layer.setDetail(d, p ? new Uint32Array(p.quads.flat()) : new Uint32Array(), p?.keys.length ?? 0);
    this.view.setStyle({ body: d === null });
    for (const m of this.mirrors) {
      m.layer.setDetail(d, p ? new Uint32Array(p.quads.flat()) : new Uint32Array(), p?.keys.length ?? 0);
      m.view.setStyle({ body: d === null });
    }
    this.debug.active = d !== null;
    document.body.dataset.detail = d ? 'on' : 'off';
  }

  /** Build the elevation maps for the current problem (if every key has an outline). */
  async rebuild(force = false): Promise<void> {
    const p = this.problem;
    if (!p || this.slots.every((s) => !s.source)) return;
    const missing = this.slots.findIndex((s) => !s.source);
    if (missing >= 0) {
      this.setDetail(null);
      if (!this.slots.some((s) => s.error)) this.setStatus(`Import an outline for key ${keyName(missing)} too.`, 'info');
      return;
    }
    const fingerprint = JSON.stringify([p.quads, p.keys, this.resolution, this.placement]);
    if (!force && fingerprint === this.builtFor) return;
    const c = await this.loadCore();
    const t0 = performance.now();
    try {
      // Fit mode: area and centre matched to the mesh's, then the scale of a key whose
      // outline the mesh does not cover adjusted by up to ±9 % (web/detail/build.ts).
      const built = buildMaps(
        c,
        p,
        this.slots.map((s) => s.source!),
        this.placement,
        this.resolution,
      );
      this.fitScale = built.scale;
      const { detail: d, placed } = built;
      const ms = performance.now() - t0;
      this.builtFor = fingerprint;
      this.debug.builds++;
      this.debug.buildMs.push(ms);
      this.debug.error = null;
      for (const s of this.slots) s.error = null;
      this.onError?.(null);
      this.setDetail(d);
      // Fit the view to the mesh path and the outlines.
      const all = placed
        .map((o) => ringsBox(o.rings))
        .reduce((a, b) => ({
          minX: Math.min(a.minX, b.minX),
          minY: Math.min(a.minY, b.minY),
          maxX: Math.max(a.maxX, b.maxX),
          maxY: Math.max(a.maxY, b.maxY),
        }));
      // A little room on top for the view's caption.
      const extra = { ...all, maxY: all.maxY + 0.06 * (all.maxY - all.minY) };
      this.view.fitExtra = extra;
      const box = this.view.pathBox();
      if (box)
        this.view.fit({
          minX: Math.min(box.minX, extra.minX),
          minY: Math.min(box.minY, extra.minY),
          maxX: Math.max(box.maxX, extra.maxX),
          maxY: Math.max(box.maxY, extra.maxY),
        });
      const missed = placed.map((_, k) => d.missed(k).reduce((a, b) => a + b, 0));
      const warn = this.slots.flatMap((s) => s.source?.warnings ?? []);
      this.buildNote =
        `${d.nEdges} boundary edges × ${d.resolution + 1} samples per key, built in ${ms.toFixed(0)} ms` +
        (missed.some((m) => m > 0)
          ? ` (${missed.map((m, k) => `${m} in ${keyName(k)}`).join(', ')} samples missed the outline, interpolated)`
          : '') +
        (warn.length ? `; ${warn.join('; ')}` : '');
      this.imageNote = '';
      this.showNote();
      this.renderKeys();
      this.scheduleGrid(force ? 0 : 250);
    } catch (e) {
      const de = e instanceof DetailError ? e : detailError(e);
      this.fitScale = [];
      this.setDetail(null);
      const who = de.key !== undefined ? `Key ${keyName(de.key)}: ` : '';
      const hint =
        de.code === 'outline-not-covered' && this.placement === 'drawn'
          ? ' (if the SVG is drawn at another scale, choose Placement “fit to mesh”)'
          : '';
      const msg = `${who}${de.message}${hint}`;
      this.debug.error = { code: de.code, message: msg, ...(de.key !== undefined ? { key: de.key } : {}) };
      if (de.key !== undefined && this.slots[de.key]) this.slots[de.key]!.error = de.code;
      this.setStatus(msg, 'error');
      this.renderKeys();
      this.onError?.(`Detailed shape: ${msg}`);
    }
  }

  /** (Re)build the image grid after a short quiet time (locating is the slow part). */
  private scheduleGrid(ms: number): void {
    if (this.gridTimer) clearTimeout(this.gridTimer);
    this.gridTimer = setTimeout(() => this.prepareGrid(), ms);
  }

  private prepareGrid(): void {
    const d = this.detail;
    const p = this.problem;
    if (!d || !p) return;
    const placed = this.slots.map((_, k) => this.placed(k)!);
    let images: KeyImage[] | null = null;
    if (this.slots.every((s) => s.image)) images = this.slots.map((s, k) => ({ image: s.image!.image, rect: placed[k]!.rect }));
    else if (this.paint) {
      const quads = new Uint32Array(p.quads.flat());
      images = placed.map((o, k) => {
        const b = ringsBox(o.rings);
        const pad = 0.03 * Math.max(b.maxX - b.minX, b.maxY - b.minY);
        const rect = { minX: b.minX - pad, minY: b.minY - pad, maxX: b.maxX + pad, maxY: b.maxY + pad };
        return { image: this.paint!(k, o.rings, rect, new Float64Array(p.keys[k]!.flat()), quads), rect };
      });
    }
    if (!images) {
      this.layer.image.clear();
      this.debug.grid = null;
      this.layer.invalidate();
      return;
    }
    const b = ringsBox(placed[0]!.rings);
    const keys = p.keys.map((k) => new Float64Array(k.flat()));
    const gen = ++this.gridGen;
    const t0 = performance.now();
    this.debug.grid = null;
    this.layer.image
      .prepare(
        d,
        new Uint32Array(p.quads.flat()),
        keys,
        images,
        b,
        GRID_CELLS,
        () => gen === this.gridGen && this.detail === d,
        (f) => {
          this.imageNote = f < 1 ? `image morph: locating grid points ${Math.round(100 * f)} %` : '';
          this.showNote();
        },
      )
      .then((stats) => {
        if (!stats) return;
        this.debug.grid = { ...stats, ms: performance.now() - t0 };
        this.imageNote = `image morph: ${fmtInt(stats.located)} grid points, ${fmtInt(stats.triangles)} triangles`;
        this.showNote();
        this.layer.invalidate();
      })
      .catch((e: unknown) => this.setStatus(`Image morph: ${detailError(e).message}`, 'error'));
    this.layer.invalidate();
  }
}
