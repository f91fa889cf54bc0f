// SVG import: an SVG document → closed rings in world units (y up). The document is
// parsed with DOMParser; every <path> and basic shape (rect, circle, ellipse, polygon,
// polyline, line) becomes path data, the core's `svgOutline` parses and flattens it (in
// the element's own user units), and the element's transform (its own and its ancestors',
// composed through the SVG DOM) and the y flip are applied to the flattened points.
// Coordinates are the SVG's user units (the root's viewBox is ignored): 1 unit = 1 mesh
// unit, y flipped. `fitRings` rescales an outline drawn at another scale onto a mesh.
import { detailError, DetailError, rings as toRings, type Core, type Rings } from './core';
import type { Box } from '../scene/shape';

export interface SvgOutline {
  rings: Rings;
  /** Shapes taken, and what was skipped (and why). */
  shapes: number;
  warnings: string[];
  /** The root's viewBox (or 0 0 width height) in world units: where an image drawn with the SVG lies. */
  viewBox: Box | null;
}

const SVG_NS = 'http://www.w3.org/2000/svg';
/** Containers whose content is not drawn where it stands. */
const SKIP = new Set([
  'defs',
  'clipPath',
  'mask',
  'symbol',
  'marker',
  'pattern',
  'metadata',
  'title',
  'desc',
  'style',
  'script',
  'foreignObject',
  'linearGradient',
  'radialGradient',
  'filter',
]);
const SHAPES = new Set(['path', 'rect', 'circle', 'ellipse', 'polygon', 'polyline', 'line']);

function num(el: Element, name: string, fallback = 0): number {
  const v = el.getAttribute(name);
  if (v === null || v.trim() === '') return fallback;
  const n = parseFloat(v);
  if (!Number.isFinite(n)) throw new DetailError(`${describe(el)}: attribute ${name}="${v}" is not a number`, 'bad-svg-attribute');
  return n;
}

function describe(el: Element): string {
  const id = el.getAttribute('id');
  return `<${el.localName}${id ? ` id="${id}"` : ''}>`;
}

/** Path data of a shape element (in its own user units), or null for an empty shape. */
export function shapePathData(el: Element): string | null {
  switch (el.localName) {
    case 'path':
      return el.getAttribute('d');
    case 'rect': {
      const [x, y, w, h] = [num(el, 'x'), num(el, 'y'), num(el, 'width'), num(el, 'height')];
      if (!(w > 0 && h > 0)) return null;
      let rx = el.hasAttribute('rx') ? num(el, 'rx') : NaN;
      let ry = el.hasAttribute('ry') ? num(el, 'ry') : NaN;
      if (Number.isNaN(rx)) rx = Number.isNaN(ry) ? 0 : ry;
      if (Number.isNaN(ry)) ry = rx;
      rx = Math.min(Math.max(0, rx), w / 2);
      ry = Math.min(Math.max(0, ry), h / 2);
      if (rx === 0 || ry === 0) return `M${x} ${y}H${x + w}V${y + h}H${x}Z`;
      return (
        `M${x + rx} ${y}H${x + w - rx}A${rx} ${ry} 0 0 1 ${x + w} ${y + ry}V${y + h - ry}` +
        `A${rx} ${ry} 0 0 1 ${x + w - rx} ${y + h}H${x + rx}A${rx} ${ry} 0 0 1 ${x} ${y + h - ry}` +
        `V${y + ry}A${rx} ${ry} 0 0 1 ${x + rx} ${y}Z`
      );
    }
    case 'circle':
    case 'ellipse': {
      const [cx, cy] = [num(el, 'cx'), num(el, 'cy')];
      const rx = el.localName === 'circle' ? num(el, 'r') : num(el, 'rx');
      const ry = el.localName === 'circle' ? rx : num(el, 'ry');
      if (!(rx > 0 && ry > 0)) return null;
      return `M${cx + rx} ${cy}A${rx} ${ry} 0 1 1 ${cx - rx} ${cy}A${rx} ${ry} 0 1 1 ${cx + rx} ${cy}Z`;
    }
    case 'polygon':
    case 'polyline': {
      const p = (el.getAttribute('points') ?? '').trim();
      if (!p) return null;
      // "x,y x,y …" → "M x,y L x,y …": the core's path parser takes the rest as line-tos.
      return `M${p}Z`;
    }
    case 'line':
      return `M${num(el, 'x1')} ${num(el, 'y1')}L${num(el, 'x2')} ${num(el, 'y2')}Z`;
    default:
      return null;
  }
}

/** The element's transform to the root's user space (its own and every ancestor's `transform`). */
function toRoot(el: Element, root: Element): DOMMatrix {
  let m = new DOMMatrix();
  for (let e: Element | null = el; e; e = e.parentElement) {
    const t = (e as Partial<SVGGraphicsElement>).transform?.baseVal.consolidate();
    if (t) m = new DOMMatrix([t.matrix.a, t.matrix.b, t.matrix.c, t.matrix.d, t.matrix.e, t.matrix.f]).multiply(m);
    if (e === root) break;
  }
  return m;
}

function hidden(el: Element): boolean {
  return el.getAttribute('display') === 'none' || /(^|;)\s*display\s*:\s*none/.test(el.getAttribute('style') ?? '');
}

/**
 * Parse an SVG document into an outline. `tolerance` is the chord tolerance of the curve
 * flattening in world units. Throws DetailError: `malformed-svg` (not XML / not SVG),
 * `malformed-svg-path` (with the element and position), `empty-outline`, and the core's.
 */
export function parseSvgOutline(c: Core, text: string, tolerance = 0.004): SvgOutline {
  if (
    !text
      .replace(/^\uFEFF/, '')
      .trimStart()
      .startsWith('<')
  ) {
    throw new DetailError('not an SVG file: an SVG outline is XML text starting with “<” (pictures go to “Image…”)', 'malformed-svg');
  }
  const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
  const err = doc.getElementsByTagName('parsererror')[0];
  if (err) {
    // The browser's report wraps one line ("error on line 3 at column 7: …") in prose.
    const at = /error on line \d+ at column \d+: [^\n]*?(?=Below is|$)/i.exec((err.textContent ?? '').replace(/\s+/g, ' '));
    throw new DetailError(`not a well-formed SVG (XML) file${at ? `: ${at[0].trim()}` : ''}`, 'malformed-svg');
  }
  const root = doc.documentElement;
  if (root.localName !== 'svg' || root.namespaceURI !== SVG_NS) {
    throw new DetailError(
      `not an SVG file: the root element is <${root.localName}>${root.localName === 'svg' ? ' without the SVG namespace (xmlns="http://www.w3.org/2000/svg")' : ''}`,
      'malformed-svg',
    );
  }
  const out: Rings = [];
  const warnings: string[] = [];
  let shapes = 0;
  const walk = (el: Element): void => {
    if (SKIP.has(el.localName) || hidden(el)) return;
    if (SHAPES.has(el.localName)) {
      const d = shapePathData(el);
      if (d === null || d.trim() === '') {
        warnings.push(`${describe(el)} is empty and was skipped`);
        return;
      }
      const m = toRoot(el, root);
      const scale = Math.sqrt(Math.abs(m.a * m.d - m.b * m.c)) || 1;
      let rs: Rings;
      try {
        rs = toRings(c.svgOutline(d, tolerance / scale, 0));
      } catch (e) {
        const de = detailError(e);
        if (de.code === 'degenerate-outline' || de.code === 'empty-outline') {
          warnings.push(`${describe(el)} encloses no area and was skipped`);
          return;
        }
        const at = de.position !== undefined ? ` at character ${de.position} of its d` : '';
        throw new DetailError(`${describe(el)}${at}: ${de.message}`, de.code, undefined, de.position);
      }
      for (const r of rs) {
        const w = new Float64Array(r.length);
        for (let i = 0; i < r.length; i += 2) {
          const [x, y] = [r[i]!, r[i + 1]!];
          w[i] = m.a * x + m.c * y + m.e;
          w[i + 1] = 0 - (m.b * x + m.d * y + m.f); // SVG y points down; the world's up (0 − v: no −0)
        }
        out.push(w);
      }
      shapes++;
      return;
    }
    if (el.localName === 'use' || el.localName === 'text' || el.localName === 'image')
      warnings.push(`${describe(el)} is not an outline and was ignored`);
    for (const ch of el.children) walk(ch);
  };
  walk(root);
  if (out.length === 0) {
    throw new DetailError(
      `the SVG has no closed shape to use as an outline (it needs a <path>, <rect>, <circle>, <ellipse> or <polygon>${warnings.length ? `; ${warnings.join('; ')}` : ''})`,
      'empty-outline',
    );
  }
  return { rings: out, shapes, warnings, viewBox: rootBox(root) };
}

function rootBox(root: Element): Box | null {
  const vb = (root.getAttribute('viewBox') ?? '')
    .trim()
    .split(/[\s,]+/)
    .map(Number);
  const [x, y, w, h] =
    vb.length === 4 && vb.every(Number.isFinite)
      ? vb
      : [0, 0, parseFloat(root.getAttribute('width') ?? ''), parseFloat(root.getAttribute('height') ?? '')];
  if (!(w! > 0 && h! > 0)) return null;
  return { minX: x!, maxX: x! + w!, minY: 0 - (y! + h!), maxY: 0 - y! };
}

export function ringsBox(rs: Rings): Box {
  const b: Box = { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
  for (const r of rs)
    for (let i = 0; i < r.length; i += 2) {
      b.minX = Math.min(b.minX, r[i]!);
      b.maxX = Math.max(b.maxX, r[i]!);
      b.minY = Math.min(b.minY, r[i + 1]!);
      b.maxY = Math.max(b.maxY, r[i + 1]!);
    }
  return b;
}

/** Area and centroid of a region: rings by the even-odd rule (signed areas, orientation-free). */
export function areaCentroid(rs: Rings): { area: number; cx: number; cy: number } {
  // Each ring's |area| counts positive; holes are rare in outlines and make the fit approximate only.
  let A = 0;
  let X = 0;
  let Y = 0;
  for (const r of rs) {
    let a = 0;
    let x = 0;
    let y = 0;
    for (let i = 0, n = r.length / 2; i < n; i++) {
      const j = (i + 1) % n;
      const c = r[2 * i]! * r[2 * j + 1]! - r[2 * j]! * r[2 * i + 1]!;
      a += c;
      x += (r[2 * i]! + r[2 * j]!) * c;
      y += (r[2 * i + 1]! + r[2 * j + 1]!) * c;
    }
    const s = Math.sign(a) || 1;
    A += (s * a) / 2;
    X += (s * x) / 6;
    Y += (s * y) / 6;
  }
  return { area: A, cx: X / (A || 1), cy: Y / (A || 1) };
}

/**
 * Scale (uniformly) and move rings so that their area and centroid are `target`'s (e.g. a
 * key's mesh): an outline drawn at another scale or place, traced around the same shape.
 * Returns the map, to apply to the rings and to anything placed with them (an image rect).
 */
export function fitRings(rs: Rings, target: { area: number; cx: number; cy: number }): (r: Float64Array) => Float64Array {
  const own = areaCentroid(rs);
  const s = Math.sqrt(target.area / (own.area || 1));
  return (r) => {
    const o = new Float64Array(r.length);
    for (let i = 0; i < r.length; i += 2) {
      o[i] = target.cx + s * (r[i]! - own.cx);
      o[i + 1] = target.cy + s * (r[i + 1]! - own.cy);
    }
    return o;
  };
}
