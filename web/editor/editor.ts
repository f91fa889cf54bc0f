// The editor: two panes, each showing one key shape as an SVG drawing of numbered points
// and quads. Click to add/place points (point pairs share numbers), join four points into
// a quad, drag points (the path re-solves live), pin, delete, grid template, refine,
// keys, undo/redo, a background image per pane.
import type { Vec2 } from '../solver/problem';
import type { ErrorWhere } from '../solver/protocol';
import type { Box } from '../scene/shape';
import { History } from './history';
import { quadPickHint } from './messages';
import * as M from './model';
import type { Project } from './model';

export type Tool = 'move' | 'point' | 'quad' | 'pin' | 'delete';
export type ChangeMode = 'live' | 'full';

export interface Background {
  url: string;
  /** Where the image lies, in world coordinates (y up). */
  rect: Box;
}

export interface EditorError extends ErrorWhere {
  message: string;
}

const SVGNS = 'http://www.w3.org/2000/svg';

function el<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string | number>): SVGElementTagNameMap[K] {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  return e;
}

class Pane {
  readonly root: HTMLElement;
  readonly svg: SVGSVGElement;
  readonly select: HTMLSelectElement;
  readonly status: HTMLElement;
  readonly callout: HTMLElement;
  readonly fileInput: HTMLInputElement;
  key: number;

  constructor(
    readonly editor: Editor,
    readonly side: 'source' | 'target',
    host: HTMLElement,
    key: number,
  ) {
    this.key = key;
    this.root = document.createElement('div');
    this.root.className = 'pane';
    this.root.dataset.side = side;
    const head = document.createElement('div');
    head.className = 'pane-head';
    const label = document.createElement('span');
    label.className = 'pane-title';
    label.textContent = side === 'source' ? 'Source' : 'Target';
    this.select = document.createElement('select');
    this.select.className = 'pane-key';
    this.select.title = 'Which key shape this pane shows';
    this.select.setAttribute('aria-label', `Key shape in the ${side} pane`);
    this.select.addEventListener('change', () => {
      this.key = Number(this.select.value);
      editor.render();
    });
    this.status = document.createElement('span');
    this.status.className = 'pane-status';
    const img = document.createElement('button');
    img.type = 'button';
    img.textContent = 'Image…';
    img.title = 'Background image to trace (or drop one on the pane)';
    this.fileInput = document.createElement('input');
    this.fileInput.type = 'file';
    this.fileInput.accept = 'image/*';
    this.fileInput.hidden = true;
    this.fileInput.dataset.role = `${side}-image`;
    img.addEventListener('click', () => this.fileInput.click());
    this.fileInput.addEventListener('change', () => {
      const f = this.fileInput.files?.[0];
      if (f) editor.loadBackground(this.key, f);
      this.fileInput.value = '';
    });
    const clear = document.createElement('button');
    clear.type = 'button';
    clear.textContent = '✕';
    clear.title = 'Remove the background image';
    clear.addEventListener('click', () => editor.setBackground(this.key, null));
    head.append(label, this.select, this.status, img, clear, this.fileInput);
    this.svg = document.createElementNS(SVGNS, 'svg');
    this.svg.classList.add('pane-svg');
    // By keyboard: focus the pane, [ and ] pick a point, the arrows move it (Shift: further).
    this.svg.setAttribute('tabindex', '0');
    this.svg.setAttribute('role', 'application');
    this.svg.setAttribute('aria-roledescription', 'editor pane');
    this.svg.dataset.ownsKeys = '';
    this.callout = document.createElement('div');
    this.callout.className = 'callout';
    this.callout.hidden = true;
    const body = document.createElement('div');
    body.className = 'pane-body';
    body.append(this.svg, this.callout);
    this.root.append(head, body);
    host.appendChild(this.root);
    this.bindPointer();
    this.bindKeys();
    body.addEventListener('dragover', (ev) => {
      ev.preventDefault();
      body.classList.add('drop');
    });
    body.addEventListener('dragleave', () => body.classList.remove('drop'));
    body.addEventListener('drop', (ev) => {
      ev.preventDefault();
      body.classList.remove('drop');
      const f = ev.dataTransfer?.files?.[0];
      if (f) editor.loadBackground(this.key, f);
    });
  }

  get size(): [number, number] {
    const r = this.svg.getBoundingClientRect();
    return [Math.max(1, r.width), Math.max(1, r.height)];
  }

  toScreen([x, y]: Vec2): [number, number] {
    const { s, cx, cy } = this.editor.transform(this.size);
    const [w, h] = this.size;
    return [(x - cx) * s + w / 2, h / 2 - (y - cy) * s];
  }

  toWorld(px: number, py: number): Vec2 {
    const { s, cx, cy } = this.editor.transform(this.size);
    const [w, h] = this.size;
    return [(px - w / 2) / s + cx, cy - (py - h / 2) / s];
  }

  /** [ ] select the previous/next point; arrows move it (a drag: live solves, a full one after). */
  private bindKeys(): void {
    let idle: ReturnType<typeof setTimeout> | null = null;
    this.svg.addEventListener('keydown', (ev) => {
      const ed = this.editor;
      const n = M.nNodes(ed.project);
      if (n === 0) return;
      const cur = ed.selected && 'node' in ed.selected ? ed.selected.node : -1;
      if (ev.key === '[' || ev.key === ']') {
        ev.preventDefault();
        ed.selected = { node: (cur + (ev.key === ']' ? 1 : n - 1) + (cur < 0 && ev.key === '[' ? 1 : 0)) % n };
        ed.render();
        return;
      }
      const d = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] }[ev.key];
      if (!d || cur < 0) return;
      const v = ed.project.keys[this.key]![cur];
      if (!v) return;
      ev.preventDefault();
      const box = ed.visibleBox();
      const stepW = (ev.shiftKey ? 0.05 : 0.01) * Math.max(box.maxX - box.minX, box.maxY - box.minY);
      if (!idle) ed.beginDrag();
      else clearTimeout(idle);
      ed.dragTo(this.key, cur, [v[0] + d[0]! * stepW, v[1] + d[1]! * stepW]);
      idle = setTimeout(() => {
        idle = null;
        ed.endDrag();
      }, 400);
    });
  }

  private bindPointer(): void {
    let drag: { node: number; id: number } | null = null;
    const local = (ev: PointerEvent): [number, number] => {
      const r = this.svg.getBoundingClientRect();
      return [ev.clientX - r.left, ev.clientY - r.top];
    };
    this.svg.addEventListener('pointerdown', (ev) => {
      if (ev.button !== 0) return;
      const t = ev.target as Element;
      const nodeEl = t.closest('[data-node]');
      const quadEl = t.closest('[data-quad]');
      const [px, py] = local(ev);
      const node = nodeEl ? Number(nodeEl.getAttribute('data-node')) : null;
      const quad = quadEl ? Number(quadEl.getAttribute('data-quad')) : null;
      const ed = this.editor;
      ev.preventDefault();
      if (node !== null) {
        if (ed.tool === 'quad') return ed.pickForQuad(node, this.key);
        if (ed.tool === 'pin') return ed.commit(M.togglePin(ed.project, node));
        if (ed.tool === 'delete') return ed.commit(M.deleteNode(ed.project, node));
        ed.selected = { node };
        ed.beginDrag();
        drag = { node, id: ev.pointerId };
        this.svg.setPointerCapture(ev.pointerId);
        ed.render();
        return;
      }
      if (quad !== null && ed.tool !== 'point') {
        if (ed.tool === 'delete') return ed.commit(M.deleteQuad(ed.project, quad));
        ed.selected = { quad };
        ed.render();
        return;
      }
      if (ed.tool === 'point' || ed.tool === 'move') {
        if (ed.tool === 'move' && M.nNodes(ed.project) > 0 && ed.project.keys[this.key]!.every((v) => v)) {
          ed.selected = null;
          ed.render();
          return;
        }
        const { project, node: n } = M.addPoint(ed.project, this.key, this.toWorld(px, py));
        ed.selected = { node: n };
        ed.commit(project);
      }
    });
    this.svg.addEventListener('pointermove', (ev) => {
      if (!drag || ev.pointerId !== drag.id) return;
      const [px, py] = local(ev);
      // Kept inside the pane, so a point cannot be dragged out of sight.
      const [w, h] = this.size;
      const m = 6;
      this.editor.dragTo(this.key, drag.node, this.toWorld(Math.max(m, Math.min(w - m, px)), Math.max(m, Math.min(h - m, py))));
    });
    const end = (ev: PointerEvent) => {
      if (!drag || ev.pointerId !== drag.id) return;
      drag = null;
      this.editor.endDrag();
    };
    this.svg.addEventListener('pointerup', end);
    this.svg.addEventListener('pointercancel', end);
  }

  render(): void {
    const ed = this.editor;
    const p = ed.project;
    const nKeys = p.keys.length;
    if (this.key >= nKeys) this.key = nKeys - 1;
    this.select.replaceChildren(
      ...p.keys.map((_, k) => {
        const o = document.createElement('option');
        o.value = String(k);
        o.textContent = `Key ${M.keyName(k)}${k === 0 ? ' (first)' : k === nKeys - 1 ? ' (last)' : ''}`;
        return o;
      }),
    );
    this.select.value = String(this.key);
    const key = p.keys[this.key]!;
    const missing = key.map((v, i) => (v ? -1 : i)).filter((i) => i >= 0);
    this.status.textContent = missing.length ? `place ${missing[0]! + 1}` : '';
    this.status.dataset.missing = String(missing.length);
    const [w, h] = this.size;
    this.svg.setAttribute('viewBox', `0 0 ${w} ${h}`);
    const sel = ed.selected && 'node' in ed.selected ? `, point ${ed.selected.node + 1} selected` : '';
    this.svg.setAttribute(
      'aria-label',
      `${this.side === 'source' ? 'Source' : 'Target'} pane, key ${M.keyName(this.key)}: ${key.length} points${sel}. [ and ] pick a point, the arrow keys move it.`,
    );
    const parts: SVGElement[] = [];
    const bg = ed.backgrounds.get(this.key);
    if (bg) {
      const [x0, y0] = this.toScreen([bg.rect.minX, bg.rect.maxY]);
      const [x1, y1] = this.toScreen([bg.rect.maxX, bg.rect.minY]);
      const im = el('image', { x: x0, y: y0, width: x1 - x0, height: y1 - y0, preserveAspectRatio: 'none', opacity: 0.55 });
      im.setAttribute('href', bg.url);
      parts.push(im);
    }
    const err = ed.error;
    const errHere = err && (err.key === undefined || err.key === this.key);
    p.quads.forEach((q, qi) => {
      const pts = q.map((n) => key[n]);
      if (pts.some((v) => !v)) return;
      const sp = pts.map((v) => this.toScreen(v!));
      const cls = ['quad'];
      if (ed.selected && 'quad' in ed.selected && ed.selected.quad === qi) cls.push('selected');
      if (errHere && err!.quad === qi) cls.push('bad');
      parts.push(el('polygon', { points: sp.map((v) => v.join(',')).join(' '), class: cls.join(' '), 'data-quad': qi }));
    });
    const pending = new Set(ed.quadPick);
    const pins = new Set(p.pins);
    // Size the points by the mesh's typical edge on screen, so dense meshes stay readable.
    const lens: number[] = [];
    for (const q of p.quads)
      for (let a = 0; a < 4; a++) {
        const u = key[q[a]!];
        const v = key[q[(a + 1) % 4]!];
        if (u && v) lens.push(Math.hypot(u[0] - v[0], u[1] - v[1]));
      }
    lens.sort((a, b) => a - b);
    const edgePx = lens.length ? lens[Math.floor(lens.length / 2)]! * this.editor.transform(this.size).s : 100;
    // Points shrink with the mesh (a refined mesh stays visible between them).
    const r = Math.max(1.6, Math.min(8, edgePx / 6));
    this.svg.style.setProperty('--dot-stroke', `${Math.max(0.8, Math.min(2, r / 2.5)).toFixed(2)}px`);
    const showNum = edgePx >= 26;
    this.svg.style.setProperty('--num-size', `${edgePx >= 40 ? 15 : 12}px`);
    key.forEach((v, n) => {
      if (!v) return;
      const [x, y] = this.toScreen(v);
      const cls = ['node'];
      if (ed.selected && 'node' in ed.selected && ed.selected.node === n) cls.push('selected');
      if (pending.has(n)) cls.push('picked');
      if (pins.has(n)) cls.push('pinned');
      if (errHere && err!.node === n) cls.push('bad');
      const g = el('g', { class: cls.join(' '), 'data-node': n, transform: `translate(${x.toFixed(1)},${y.toFixed(1)})` });
      g.append(el('circle', { r: Math.max(Math.min(9, edgePx / 2), 2 * r), class: 'hit' }));
      g.append(pins.has(n) ? el('rect', { x: -r, y: -r, width: 2 * r, height: 2 * r, class: 'dot' }) : el('circle', { r, class: 'dot' }));
      if (showNum || cls.length > 1) {
        const t = el('text', { x: r + 2, y: -r - 1, class: 'num' });
        t.textContent = String(n + 1);
        g.append(t);
      }
      parts.push(g);
    });
    this.svg.replaceChildren(...parts);
    this.placeCallout();
  }

  private placeCallout(): void {
    const err = this.editor.error;
    const p = this.editor.project;
    const key = p.keys[this.key]!;
    if (!err || (err.key !== undefined && err.key !== this.key)) {
      this.callout.hidden = true;
      return;
    }
    let at: Vec2 | null = null;
    if (err.quad !== undefined && p.quads[err.quad]) {
      const pts = p.quads[err.quad]!.map((n) => key[n]).filter((v): v is Vec2 => !!v);
      if (pts.length) at = [pts.reduce((s, v) => s + v[0], 0) / pts.length, pts.reduce((s, v) => s + v[1], 0) / pts.length];
    } else if (err.node !== undefined && key[err.node]) at = key[err.node]!;
    const [w, h] = this.size;
    const [x, y] = at ? this.toScreen(at) : [w / 2, 24];
    this.callout.hidden = false;
    this.callout.textContent = err.message;
    const cw = this.callout.offsetWidth;
    const ch = this.callout.offsetHeight;
    // Beside the offending quad/point, flipped to the other side near the pane's edges.
    const left = x + 14 + cw > w - 8 ? x - 14 - cw : x + 14;
    const top = y + 14 + ch > h - 8 ? y - 14 - ch : y + 14;
    this.callout.style.left = `${Math.max(8, Math.min(left, w - cw - 8))}px`;
    this.callout.style.top = `${Math.max(8, Math.min(top, h - ch - 8))}px`;
  }
}

export class Editor {
  project: Project = M.blank();
  tool: Tool = 'move';
  selected: { node: number } | { quad: number } | null = null;
  quadPick: number[] = [];
  error: EditorError | null = null;
  readonly backgrounds = new Map<number, Background>();
  readonly history = new History();
  private view: Box = { minX: -5, minY: -4, maxX: 5, maxY: 4 };
  private dragStart: Project | null = null;
  private readonly panes: Pane[];
  readonly toolbar: HTMLElement;
  /** The project changed: 'live' while dragging (solve fast), 'full' otherwise. */
  onChange: (p: Project, mode: ChangeMode) => void = () => {};
  onBackgrounds: () => void = () => {};
  /**
   * The shape for “+ Key”: a frame of the solved path (key index to insert at, and node
   * positions), or null to copy the target pane's key. A frame of the path is a better new
   * key than a copy: two equal keys in a row make a segment that stands still.
   */
  newKey: () => { at: number; shape: Vec2[] } | null = () => null;
  onMessage: (text: string) => void = () => {};

  /** The next step while the mesh is being built (neutral; red is for real errors). */
  private readonly hint: HTMLElement;

  constructor(readonly root: HTMLElement) {
    this.toolbar = root.querySelector<HTMLElement>('.editor-tools')!;
    this.hint = document.createElement('p');
    this.hint.className = 'editor-hint';
    this.hint.setAttribute('role', 'status');
    this.toolbar.after(this.hint);
    const panesHost = root.querySelector<HTMLElement>('.editor-panes')!;
    this.panes = [new Pane(this, 'source', panesHost, 0), new Pane(this, 'target', panesHost, 1)];
    this.bindToolbar();
    new ResizeObserver(() => this.render()).observe(panesHost);
    window.addEventListener('keydown', (ev) => {
      if (this.root.hidden) return;
      const t = ev.target as HTMLElement | null;
      if (t && (t.tagName === 'INPUT' || t.tagName === 'SELECT' || t.tagName === 'TEXTAREA')) return;
      const mod = ev.ctrlKey || ev.metaKey;
      if (mod && ev.key.toLowerCase() === 'z') {
        ev.preventDefault();
        if (ev.shiftKey) this.redo();
        else this.undo();
      } else if (mod && ev.key.toLowerCase() === 'y') {
        ev.preventDefault();
        this.redo();
      } else if (ev.key === 'Delete' || ev.key === 'Backspace') {
        if (!this.selected) return;
        ev.preventDefault();
        const s = this.selected;
        this.selected = null;
        this.commit('node' in s ? M.deleteNode(this.project, s.node) : M.deleteQuad(this.project, s.quad));
      } else if (ev.key === 'Escape') {
        this.quadPick = [];
        this.selected = null;
        this.render();
      }
    });
  }

  /** Replace the project without recording history (load, restore). */
  load(p: Project, resetHistory = false): void {
    this.project = M.clone(p);
    if (resetHistory) this.history.clear();
    this.selected = null;
    this.quadPick = [];
    this.panes[0]!.key = 0;
    this.panes[1]!.key = Math.max(1, p.keys.length - 1);
    this.fit();
  }

  /** An edit: recorded for undo; the path re-solves in full. */
  commit(p: Project): void {
    this.history.push(this.project);
    this.project = p;
    this.quadPick = this.quadPick.filter((n) => n < M.nNodes(p));
    if (this.selected && 'node' in this.selected && this.selected.node >= M.nNodes(p)) this.selected = null;
    if (this.selected && 'quad' in this.selected && this.selected.quad >= p.quads.length) this.selected = null;
    this.render();
    this.onChange(this.project, 'full');
  }

  undo(): void {
    const p = this.history.undo(this.project);
    if (!p) return;
    this.project = p;
    this.selected = null;
    this.quadPick = [];
    this.render();
    this.onChange(this.project, 'full');
  }

  redo(): void {
    const p = this.history.redo(this.project);
    if (!p) return;
    this.project = p;
    this.selected = null;
    this.render();
    this.onChange(this.project, 'full');
  }

  beginDrag(): void {
    this.dragStart = M.clone(this.project);
  }

  dragTo(key: number, node: number, pos: Vec2): void {
    M.moveNodeInPlace(this.project, key, node, pos);
    this.render();
    this.onChange(this.project, 'live');
  }

  endDrag(): void {
    if (this.dragStart) {
      const moved = JSON.stringify(this.dragStart.keys) !== JSON.stringify(this.project.keys);
      if (moved) {
        this.history.push(this.dragStart);
        this.onChange(this.project, 'full');
      }
    }
    this.dragStart = null;
  }

  pickForQuad(node: number, key: number): void {
    const i = this.quadPick.indexOf(node);
    if (i >= 0) this.quadPick.splice(i, 1);
    else this.quadPick.push(node);
    if (this.quadPick.length === 4) {
      const r = M.makeQuad(this.project, this.quadPick, key);
      this.quadPick = [];
      if ('error' in r) this.onMessage(r.error);
      else {
        this.commit(r.project);
        return;
      }
    }
    this.render();
  }

  setTool(t: Tool): void {
    this.tool = t;
    this.quadPick = [];
    for (const b of this.toolbar.querySelectorAll<HTMLButtonElement>('[data-tool]'))
      b.setAttribute('aria-pressed', String(b.dataset.tool === t));
    this.render();
  }

  setError(e: EditorError | null): void {
    this.error = e;
    this.render();
  }

  /** Fit both panes to the extent of every key (and the backgrounds). */
  fit(): void {
    const e = M.extent(this.project);
    let b = e ?? { minX: -5, minY: -4, maxX: 5, maxY: 4 };
    for (const bg of this.backgrounds.values())
      b = {
        minX: Math.min(b.minX, bg.rect.minX),
        minY: Math.min(b.minY, bg.rect.minY),
        maxX: Math.max(b.maxX, bg.rect.maxX),
        maxY: Math.max(b.maxY, bg.rect.maxY),
      };
    const w = Math.max(b.maxX - b.minX, 1);
    const h = Math.max(b.maxY - b.minY, 1);
    const m = 0.12 * Math.max(w, h);
    const cx = (b.minX + b.maxX) / 2;
    const cy = (b.minY + b.maxY) / 2;
    this.view = { minX: cx - w / 2 - m, maxX: cx + w / 2 + m, minY: cy - h / 2 - m, maxY: cy + h / 2 + m };
    this.render();
  }

  /** The world box the panes show now. */
  visibleBox(): Box {
    return { ...this.view };
  }

  transform([w, h]: [number, number]): { s: number; cx: number; cy: number } {
    const v = this.view;
    const s = Math.min(w / (v.maxX - v.minX), h / (v.maxY - v.minY));
    return { s, cx: (v.minX + v.maxX) / 2, cy: (v.minY + v.maxY) / 2 };
  }

  paneKeys(): [number, number] {
    return [this.panes[0]!.key, this.panes[1]!.key];
  }

  render(): void {
    if (this.root.hidden) return;
    for (const p of this.panes) p.render();
    const undo = this.toolbar.querySelector<HTMLButtonElement>('[data-act=undo]');
    const redo = this.toolbar.querySelector<HTMLButtonElement>('[data-act=redo]');
    if (undo) undo.disabled = !this.history.canUndo;
    if (redo) redo.disabled = !this.history.canRedo;
    const next = M.toProblem(this.project);
    const hint = (this.tool === 'quad' ? quadPickHint(this.quadPick) : null) ?? (M.isIncomplete(next) ? next.message : '');
    this.hint.textContent = hint;
    this.hint.hidden = !hint;
    const info = this.toolbar.querySelector<HTMLElement>('.editor-info');
    if (info) {
      info.textContent =
        `${M.nNodes(this.project)} points · ${this.project.quads.length} quads · ${this.project.keys.length} keys` +
        (this.tool === 'quad' ? ` · picked ${this.quadPick.map((n) => n + 1).join(', ') || '—'}` : '');
    }
  }

  loadBackground(key: number, file: File): void {
    if (!file.type.startsWith('image/')) {
      this.onMessage(`“${file.name}” is not an image`);
      return;
    }
    const reader = new FileReader();
    reader.onerror = () => this.onMessage(`could not read “${file.name}”`);
    reader.onload = () => {
      const url = String(reader.result);
      const img = new Image();
      img.onerror = () => this.onMessage(`“${file.name}” is not a readable image`);
      img.onload = () => {
        const v = this.view;
        const vw = v.maxX - v.minX;
        const vh = v.maxY - v.minY;
        const a = img.naturalWidth / Math.max(1, img.naturalHeight);
        const w = Math.min(vw, vh * a) * 0.9;
        const h = w / a;
        const cx = (v.minX + v.maxX) / 2;
        const cy = (v.minY + v.maxY) / 2;
        this.setBackground(key, { url, rect: { minX: cx - w / 2, maxX: cx + w / 2, minY: cy - h / 2, maxY: cy + h / 2 } });
      };
      img.src = url;
    };
    reader.readAsDataURL(file);
  }

  setBackground(key: number, bg: Background | null): void {
    if (bg) this.backgrounds.set(key, bg);
    else this.backgrounds.delete(key);
    this.render();
    this.onBackgrounds();
  }

  private bindToolbar(): void {
    const tb = this.toolbar;
    for (const b of tb.querySelectorAll<HTMLButtonElement>('[data-tool]'))
      b.addEventListener('click', () => this.setTool(b.dataset.tool as Tool));
    const act = (name: string, f: () => void) => tb.querySelector(`[data-act=${name}]`)?.addEventListener('click', f);
    act('undo', () => this.undo());
    act('redo', () => this.redo());
    act('new', () => {
      this.commit(M.blank(2));
      this.backgrounds.clear();
      this.onBackgrounds();
      this.panes[0]!.key = 0;
      this.panes[1]!.key = 1;
      this.fit();
      this.setTool('point');
    });
    act('grid', () => {
      const rows = Math.max(1, Math.min(40, Number(tb.querySelector<HTMLInputElement>('[name=rows]')!.value) || 2));
      const cols = Math.max(1, Math.min(40, Number(tb.querySelector<HTMLInputElement>('[name=cols]')!.value) || 6));
      const v = this.view;
      const m = 0.15 * Math.min(v.maxX - v.minX, v.maxY - v.minY);
      this.commit(M.grid(this.project, rows, cols, { minX: v.minX + m, maxX: v.maxX - m, minY: v.minY + m, maxY: v.maxY - m }));
      this.panes[1]!.key = this.project.keys.length - 1;
      this.setTool('move');
    });
    act('refine', () => {
      const r = M.refine(this.project);
      if ('error' in r) this.onMessage(r.error);
      else this.commit(r);
    });
    act('add-key', () => {
      const nk = this.newKey();
      if (nk && nk.shape.length === M.nNodes(this.project)) {
        const p = M.clone(this.project);
        p.keys.splice(
          nk.at,
          0,
          nk.shape.map((v) => [v[0], v[1]] as Vec2),
        );
        this.commit(p);
        this.panes[1]!.key = nk.at;
      } else {
        const k = this.panes[1]!.key;
        this.commit(M.addKey(this.project, k));
        this.panes[1]!.key = k + 1;
      }
      this.render();
    });
    act('remove-key', () => {
      const k = this.panes[1]!.key;
      const r = M.removeKey(this.project, k);
      if ('error' in r) return this.onMessage(r.error);
      this.commit(r);
      this.panes[0]!.key = Math.min(this.panes[0]!.key, r.keys.length - 1);
      this.panes[1]!.key = Math.min(k, r.keys.length - 1);
      this.render();
    });
    act('fit', () => this.fit());
  }
}
