// The current frame as an SVG document: each element drawn as k×k cells through the shape
// functions. Cells are cut along the texture's band and checker lines (in the source key's
// coordinates), so its edges are smooth curves, not staircases; each piece has one colour.
import type { PathResult } from '../solver/protocol';
import { BAND_COLOURS, HeatScale, heatCss, type ColourMode } from './colors';
import { bounds, meshEdges, shape } from './shape';

const K = 8;

/** A vertex of a cell piece: its (ξ, η) in the element and its texture-lattice coordinates. */
interface Vert {
  xi: number;
  eta: number;
  a: number;
  b: number;
}

/** Split a convex polygon by the line `v[key]` = level (values interpolated along edges). */
function cut(poly: Vert[], key: 'a' | 'b', level: number): Vert[][] {
  const lo: Vert[] = [];
  const hi: Vert[] = [];
  for (let i = 0; i < poly.length; i++) {
    const p = poly[i]!;
    const q = poly[(i + 1) % poly.length]!;
    (p[key] < level ? lo : hi).push(p);
    if (p[key] < level !== q[key] < level) {
      const f = (level - p[key]) / (q[key] - p[key]);
      const v = { xi: p.xi + f * (q.xi - p.xi), eta: p.eta + f * (q.eta - p.eta), a: p.a + f * (q.a - p.a), b: p.b + f * (q.b - p.b) };
      v[key] = level;
      lo.push(v);
      hi.push({ ...v });
    }
  }
  return [lo, hi].filter((x) => x.length >= 3);
}

/** Cut a polygon along every integer line of `a` and `b` it crosses. */
function cutLattice(poly: Vert[]): Vert[][] {
  let pieces = [poly];
  for (const key of ['a', 'b'] as const) {
    const next: Vert[][] = [];
    for (const pc of pieces) {
      const vs = pc.map((v) => v[key]);
      let parts = [pc];
      for (let l = Math.floor(Math.min(...vs)) + 1; l < Math.max(...vs); l++) parts = parts.flatMap((x) => cut(x, key, l));
      next.push(...parts);
    }
    pieces = next;
  }
  return pieces;
}

export function frameSvg(
  quads: Uint32Array,
  source: Float64Array,
  r: PathResult,
  frame: number,
  colour: ColourMode,
  wireframe: boolean,
): string {
  const nn = r.nNodes;
  const off = frame * nn * 2;
  const fr = r.frames.subarray(off, off + 2 * nn);
  const all = bounds(r.frames);
  const pad = 0.06 * Math.max(all.maxX - all.minX, all.maxY - all.minY);
  const vb = [all.minX - pad, -(all.maxY + pad), all.maxX - all.minX + 2 * pad, all.maxY - all.minY + 2 * pad];
  const src = bounds(source);
  const sw = src.maxX - src.minX || 1;
  const sh = src.maxY - src.minY || 1;
  const alongX = sw >= sh;
  const scale = new HeatScale(r.energyDensity);
  const nq = r.nQuads;
  const step = Math.max(0, Math.min(r.nFrames - 2, frame - 1));
  const cells: string[] = [];
  // Each piece is also stroked in its own colour so neighbours overlap and no seam shows.
  const seam = (0.0015 * Math.max(vb[2]!, vb[3]!)).toFixed(5);
  const p = (x: number, y: number) => `${x.toFixed(4)},${(-y).toFixed(4)}`;
  const CHECKER = 12;
  /** The texture's lattice at a source-key point: bands are a ∈ [0, n), checker squares (a, b) unit cells. */
  const lattice = (sx: number, sy: number): [number, number] => {
    const u = (sx - src.minX) / sw;
    const v = (sy - src.minY) / sh;
    if (colour === 'checker') return alongX ? [u * CHECKER, v * CHECKER * (sh / sw)] : [v * CHECKER, u * CHECKER * (sw / sh)];
    return [Math.min(BAND_COLOURS.length - 1e-9, Math.max(0, (alongX ? u : v) * BAND_COLOURS.length)), 0];
  };
  const textured = colour !== 'energy';
  const fill = (e: number, a: number, b: number): string => {
    if (r.inverted[frame * nq + e]) return '#eb1a1a';
    if (colour === 'energy') return heatCss(scale.t(r.energyDensity[step * nq + e] ?? 0));
    if (colour === 'checker') {
      const [i, j] = [Math.floor(a), Math.floor(b)];
      return `hsl(${((i / CHECKER) * 300).toFixed(0)} 75% ${(i + j) % 2 === 0 ? 58 : 78}%)`;
    }
    return BAND_COLOURS[Math.min(BAND_COLOURS.length - 1, Math.max(0, Math.floor(a)))]!;
  };
  const n = [0, 0, 0, 0];
  const at = (xy: ArrayLike<number>, q: Uint32Array, xi: number, eta: number): [number, number] => {
    shape(xi, eta, n);
    let x = 0;
    let y = 0;
    for (let k = 0; k < 4; k++) {
      x += n[k]! * xy[2 * q[k]!]!;
      y += n[k]! * xy[2 * q[k]! + 1]!;
    }
    return [x, y];
  };
  for (let e = 0; e < nq; e++) {
    const q = quads.subarray(4 * e, 4 * e + 4);
    const flat = r.inverted[frame * nq + e] === 1 || !textured;
    for (let j = 0; j < K; j++)
      for (let i = 0; i < K; i++) {
        const corner = (ii: number, jj: number): Vert => {
          const [xi, eta] = [-1 + (2 * ii) / K, -1 + (2 * jj) / K];
          const [a, b] = lattice(...at(source, q, xi, eta));
          return { xi, eta, a, b };
        };
        const cell = [corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)];
        for (const piece of flat ? [cell] : cutLattice(cell)) {
          const ca = piece.reduce((s, v) => s + v.a, 0) / piece.length;
          const cb = piece.reduce((s, v) => s + v.b, 0) / piece.length;
          const c = fill(e, ca, cb);
          const pts = piece.map((v) => p(...at(fr, q, v.xi, v.eta))).join(' ');
          cells.push(`<polygon points="${pts}" fill="${c}" stroke="${c}" stroke-width="${seam}"/>`);
        }
      }
  }
  const edges = meshEdges(quads);
  const lines = (list: number[], width: number, colourCss: string) => {
    const out: string[] = [];
    for (let i = 0; i < list.length; i += 2) {
      const a = list[i]!;
      const b = list[i + 1]!;
      out.push(`M${p(fr[2 * a]!, fr[2 * a + 1]!)}L${p(fr[2 * b]!, fr[2 * b + 1]!)}`);
    }
    return `<path d="${out.join('')}" fill="none" stroke="${colourCss}" stroke-width="${width}" stroke-linecap="round"/>`;
  };
  const lw = 0.004 * Math.max(vb[2]!, vb[3]!);
  return [
    `<?xml version="1.0" encoding="UTF-8"?>`,
    `<svg xmlns="http://www.w3.org/2000/svg" viewBox="${vb.map((v) => v.toFixed(4)).join(' ')}" width="1200" height="${Math.round((1200 * vb[3]!) / vb[2]!)}">`,
    `<title>Actual Morph, frame ${frame} of ${r.nFrames - 1}</title>`,
    `<rect x="${vb[0]}" y="${vb[1]}" width="${vb[2]}" height="${vb[3]}" fill="#fbfaf7"/>`,
    ...cells,
    wireframe ? lines(edges.all, lw, '#1d2430') : lines(edges.boundary, lw, '#1d2430'),
    `</svg>`,
  ].join('\n');
}
