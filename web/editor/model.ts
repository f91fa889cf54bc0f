// The editable project: a problem whose nodes may not be placed in every key yet (while
// picking point pairs). Pure operations: each returns a new project. Topology and
// bookkeeping only; the core judges the geometry.
import { DEFAULT_MATERIAL, type Material, type Problem, type Quad, type Vec2 } from '../solver/problem';

export interface Project {
  quads: Quad[];
  /** keys[k][node]; null = not placed in key k yet. */
  keys: (Vec2 | null)[][];
  material: Material;
  steps: number;
  pins: number[];
}

export function nNodes(p: Project): number {
  return p.keys[0]?.length ?? 0;
}

export function keyName(k: number): string {
  return String.fromCharCode(65 + (k % 26)) + (k >= 26 ? String(Math.floor(k / 26)) : '');
}

export function clone(p: Project): Project {
  return {
    quads: p.quads.map((q) => [...q] as Quad),
    keys: p.keys.map((k) => k.map((v) => (v ? ([v[0], v[1]] as Vec2) : null))),
    material: { ...p.material },
    steps: p.steps,
    pins: [...p.pins],
  };
}

export function blank(nKeys = 2): Project {
  return { quads: [], keys: Array.from({ length: nKeys }, () => []), material: { ...DEFAULT_MATERIAL }, steps: 64, pins: [] };
}

export function fromProblem(pr: Problem): Project {
  return {
    quads: pr.quads.map((q) => [...q] as Quad),
    keys: pr.keys.map((k) => k.map((v) => [v[0], v[1]] as Vec2)),
    material: { ...pr.material },
    steps: pr.steps,
    pins: [...pr.pins],
  };
}

/** What keeps a project from being a problem (before the core's checks). */
export interface Incomplete {
  message: string;
  node?: number;
  key?: number;
}

/** Point numbers as the editor shows them (1-based), runs shortened: "5–8, 11". */
export function pointList(nodes: number[]): string {
  const out: string[] = [];
  for (let i = 0; i < nodes.length; ) {
    let j = i;
    while (j + 1 < nodes.length && nodes[j + 1] === nodes[j]! + 1) j++;
    out.push(j > i + 1 ? `${nodes[i]! + 1}–${nodes[j]! + 1}` : j === i + 1 ? `${nodes[i]! + 1}, ${nodes[j]! + 1}` : String(nodes[i]! + 1));
    i = j + 1;
  }
  return out.join(', ');
}

/**
 * The project as a problem, or the next step while it is being built (a state, not an
 * error: points to place in another key, points to join into a quad).
 */
export function toProblem(p: Project): Problem | Incomplete {
  if (nNodes(p) === 0) return { message: 'No points yet: click on the source pane to place point 1.' };
  for (let k = 0; k < p.keys.length; k++) {
    const n = p.keys[k]!.indexOf(null);
    if (n >= 0)
      return { message: `Point ${n + 1} is not placed in key ${keyName(k)} yet: click on that key’s pane to place it.`, node: n, key: k };
  }
  const used = new Set(p.quads.flat());
  const free = Array.from({ length: nNodes(p) }, (_, n) => n).filter((n) => !used.has(n));
  if (free.length > 0) {
    const what = `${free.length} ${free.length === 1 ? 'point' : 'points'} (${pointList(free)}) in no quad yet`;
    const next =
      free.length < 4
        ? `place ${4 - free.length} more, then choose “Quad” and click four points to join them`
        : 'choose “Quad” and click four points to join them';
    return { message: `${what}: ${next}.`, node: free[0]! };
  }
  if (p.quads.length === 0) return { message: 'No quads yet: choose “Quad” and click four points.' };
  return {
    quads: p.quads.map((q) => [...q] as Quad),
    keys: p.keys.map((k) => k.map((v) => [v![0], v![1]] as Vec2)),
    material: { ...p.material },
    steps: p.steps,
    pins: [...p.pins],
  };
}

export function isIncomplete(x: Problem | Incomplete): x is Incomplete {
  return (x as Incomplete).message !== undefined;
}

/**
 * A click on empty space of key `key`'s pane: places the lowest-numbered point that key
 * is missing, or else adds a new point (placed in this key only).
 */
export function addPoint(p: Project, key: number, pos: Vec2): { project: Project; node: number } {
  const q = clone(p);
  const missing = q.keys[key]!.indexOf(null);
  if (missing >= 0) {
    q.keys[key]![missing] = [pos[0], pos[1]];
    return { project: q, node: missing };
  }
  const node = nNodes(q);
  q.keys.forEach((k, i) => {
    k.push(i === key ? [pos[0], pos[1]] : null);
  });
  return { project: q, node };
}

export function moveNode(p: Project, key: number, node: number, pos: Vec2): Project {
  const q = clone(p);
  q.keys[key]![node] = [pos[0], pos[1]];
  return q;
}

/** Move a node in place (for live dragging without copying the project per event). */
export function moveNodeInPlace(p: Project, key: number, node: number, pos: Vec2): void {
  p.keys[key]![node] = [pos[0], pos[1]];
}

function signedArea(pts: Vec2[]): number {
  let a = 0;
  for (let i = 0; i < pts.length; i++) {
    const [x0, y0] = pts[i]!;
    const [x1, y1] = pts[(i + 1) % pts.length]!;
    a += x0 * y1 - x1 * y0;
  }
  return a / 2;
}

/**
 * Join four points into a quad, ordered counter-clockwise (sorted by angle about their
 * centroid in the first key where all four are placed, preferring `key`).
 */
export function makeQuad(p: Project, nodes: number[], key: number): { project: Project } | { error: string } {
  const set = new Set(nodes);
  if (nodes.length !== 4 || set.size !== 4) return { error: 'a quad needs four different points' };
  const order = [key, ...p.keys.map((_, i) => i).filter((i) => i !== key)];
  const k = order.find((i) => nodes.every((n) => p.keys[i]![n]));
  if (k === undefined) return { error: 'place the four points in some key first' };
  const pts = nodes.map((n) => p.keys[k]![n]!);
  const cx = pts.reduce((s, v) => s + v[0], 0) / 4;
  const cy = pts.reduce((s, v) => s + v[1], 0) / 4;
  const sorted = nodes
    .map((n, i) => ({ n, a: Math.atan2(pts[i]![1] - cy, pts[i]![0] - cx) }))
    .sort((a, b) => a.a - b.a)
    .map((o) => o.n);
  const sp = sorted.map((n) => p.keys[k]![n]!);
  if (signedArea(sp) < 0) sorted.reverse();
  const key4 = [...sorted].sort((a, b) => a - b).join(',');
  if (p.quads.some((q) => [...q].sort((a, b) => a - b).join(',') === key4)) return { error: 'that quad exists already' };
  const q = clone(p);
  q.quads.push(sorted as Quad);
  return { project: q };
}

export function deleteQuad(p: Project, qi: number): Project {
  const q = clone(p);
  q.quads.splice(qi, 1);
  return q;
}

/** Remove a node, the quads that use it, and renumber. */
export function deleteNode(p: Project, node: number): Project {
  const q = clone(p);
  const re = (n: number) => (n > node ? n - 1 : n);
  q.quads = q.quads.filter((qq) => !qq.includes(node)).map((qq) => qq.map(re) as Quad);
  q.keys.forEach((k) => {
    k.splice(node, 1);
  });
  q.pins = q.pins.filter((n) => n !== node).map(re);
  return q;
}

export function togglePin(p: Project, node: number): Project {
  const q = clone(p);
  const i = q.pins.indexOf(node);
  if (i >= 0) q.pins.splice(i, 1);
  else {
    q.pins.push(node);
    q.pins.sort((a, b) => a - b);
  }
  return q;
}

/** A rows × cols grid of unit-size quads inside the box, the same in every key. */
export function grid(p: Project, rows: number, cols: number, box: { minX: number; minY: number; maxX: number; maxY: number }): Project {
  const nKeys = Math.max(2, p.keys.length);
  const w = box.maxX - box.minX;
  const h = box.maxY - box.minY;
  const cell = Math.min(w / cols, h / rows);
  const x0 = (box.minX + box.maxX) / 2 - (cell * cols) / 2;
  const y0 = (box.minY + box.maxY) / 2 - (cell * rows) / 2;
  const pos: Vec2[] = [];
  for (let j = 0; j <= rows; j++) for (let i = 0; i <= cols; i++) pos.push([x0 + i * cell, y0 + j * cell]);
  const id = (i: number, j: number) => j * (cols + 1) + i;
  const quads: Quad[] = [];
  for (let j = 0; j < rows; j++) for (let i = 0; i < cols; i++) quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
  return {
    quads,
    keys: Array.from({ length: nKeys }, () => pos.map((v) => [v[0], v[1]] as Vec2)),
    material: { ...p.material },
    steps: p.steps,
    pins: [],
  };
}

/** Split every quad into four (edge midpoints and centre, in every key). Needs all points placed. */
export function refine(p: Project): Project | { error: string } {
  if (p.keys.some((k) => k.some((v) => v === null))) return { error: 'place every point in every key before refining' };
  const q = clone(p);
  const keys = q.keys as Vec2[][];
  const mid = new Map<string, number>();
  const add = (f: (k: Vec2[]) => Vec2): number => {
    const n = keys[0]!.length;
    for (const k of keys) k.push(f(k));
    return n;
  };
  const edge = (a: number, b: number): number => {
    const key = a < b ? `${a},${b}` : `${b},${a}`;
    let m = mid.get(key);
    if (m === undefined) {
      m = add((k) => [(k[a]![0] + k[b]![0]) / 2, (k[a]![1] + k[b]![1]) / 2]);
      mid.set(key, m);
    }
    return m;
  };
  const quads: Quad[] = [];
  for (const [a, b, c, d] of p.quads) {
    const ab = edge(a, b);
    const bc = edge(b, c);
    const cd = edge(c, d);
    const da = edge(d, a);
    const m = add((k) => [(k[a]![0] + k[b]![0] + k[c]![0] + k[d]![0]) / 4, (k[a]![1] + k[b]![1] + k[c]![1] + k[d]![1]) / 4]);
    quads.push([a, ab, m, da], [ab, b, bc, m], [m, bc, c, cd], [da, m, cd, d]);
  }
  q.quads = quads;
  return q;
}

/** Insert a copy of key `k` after it. */
export function addKey(p: Project, k: number): Project {
  const q = clone(p);
  q.keys.splice(
    k + 1,
    0,
    q.keys[k]!.map((v) => (v ? ([v[0], v[1]] as Vec2) : null)),
  );
  return q;
}

export function removeKey(p: Project, k: number): Project | { error: string } {
  if (p.keys.length <= 2) return { error: 'a morph needs at least two keys' };
  const q = clone(p);
  q.keys.splice(k, 1);
  return q;
}

export function extent(p: Project): { minX: number; minY: number; maxX: number; maxY: number } | null {
  let b = { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
  for (const k of p.keys)
    for (const v of k)
      if (v) b = { minX: Math.min(b.minX, v[0]), minY: Math.min(b.minY, v[1]), maxX: Math.max(b.maxX, v[0]), maxY: Math.max(b.maxY, v[1]) };
  return Number.isFinite(b.minX) ? b : null;
}

/** Parse a saved project (autosave format: a problem whose keys may hold nulls). */
export function projectFromJson(raw: unknown): Project | null {
  if (typeof raw !== 'object' || raw === null) return null;
  const o = raw as Record<string, unknown>;
  if (!Array.isArray(o.quads) || !Array.isArray(o.keys) || o.keys.length < 2) return null;
  const pt = (v: unknown): Vec2 | null =>
    Array.isArray(v) && v.length === 2 && typeof v[0] === 'number' && typeof v[1] === 'number' ? [v[0], v[1]] : null;
  const keys = (o.keys as unknown[]).map((k) => (Array.isArray(k) ? k.map(pt) : []));
  const n = keys[0]!.length;
  if (keys.some((k) => k.length !== n)) return null;
  const quads = (o.quads as unknown[]).filter(
    (q): q is Quad => Array.isArray(q) && q.length === 4 && q.every((v) => Number.isInteger(v) && v >= 0 && v < n),
  );
  const m = (o.material ?? {}) as Record<string, unknown>;
  return {
    quads,
    keys,
    material: {
      young: typeof m.young === 'number' ? m.young : DEFAULT_MATERIAL.young,
      poisson: typeof m.poisson === 'number' ? m.poisson : DEFAULT_MATERIAL.poisson,
    },
    steps: Number.isInteger(o.steps) ? (o.steps as number) : 64,
    pins: Array.isArray(o.pins) ? o.pins.filter((v): v is number => Number.isInteger(v) && v < n) : [],
  };
}
