// The 3D problem file (`actual-morph/problem`, version 1, `"dim": 3`) as the 3D page holds
// it, and its flattening into the typed arrays of the wasm core's `solve`/`baseline`.
// Structural checks only: the core judges the geometry and names what is wrong.

export type Vec3 = [number, number, number];
export type Quad = [number, number, number, number];

export interface Problem3 {
  quads: Quad[];
  /** keys[k][node] = mid-surface position of the node in key shape k. */
  keys: Vec3[][];
  /** directors[k][node] = the thickness vector d (brick nodes x ± d), optional. */
  directors?: Vec3[][];
  thickness?: number;
  material: { young: number; poisson: number };
  steps: number;
  pins: number[];
}

export class Problem3Error extends Error {}

const isNum = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);

function points(raw: unknown, what: string, nNodes?: number): Vec3[][] {
  if (!Array.isArray(raw) || raw.length < 2) throw new Problem3Error(`"${what}" must hold at least two key shapes`);
  return raw.map((key, ki) => {
    if (!Array.isArray(key)) throw new Problem3Error(`${what} ${ki} is not an array`);
    if (nNodes !== undefined && key.length !== nNodes)
      throw new Problem3Error(`${what} ${ki} has ${key.length} nodes, key 0 has ${nNodes}`);
    return key.map((p, ni) => {
      if (!Array.isArray(p) || p.length !== 3 || !isNum(p[0]) || !isNum(p[1]) || !isNum(p[2]))
        throw new Problem3Error(`${what} ${ki}, node ${ni} is not a point [x, y, z]`);
      return [p[0], p[1], p[2]] as Vec3;
    });
  });
}

export function parseProblem3(text: string): Problem3 {
  let raw: unknown;
  try {
    raw = JSON.parse(text);
  } catch (e) {
    throw new Problem3Error(`not JSON: ${e instanceof Error ? e.message : String(e)}`);
  }
  return problem3FromJson(raw);
}

export function problem3FromJson(raw: unknown): Problem3 {
  if (typeof raw !== 'object' || raw === null || Array.isArray(raw)) throw new Problem3Error('not a JSON object');
  const o = raw as Record<string, unknown>;
  if (o.format !== 'actual-morph/problem') throw new Problem3Error('not an actual-morph/problem file');
  if (o.version !== 1) throw new Problem3Error(`unsupported version ${String(o.version)}`);
  if (o.dim !== 3) throw new Problem3Error(`this page morphs 3D surfaces ("dim": 3); this file has "dim": ${String(o.dim ?? 2)}`);
  if (!Array.isArray(o.quads) || o.quads.length === 0) throw new Problem3Error('"quads" must be a non-empty array');
  const quads: Quad[] = o.quads.map((e: unknown, i: number) => {
    if (!Array.isArray(e) || e.length !== 4 || !e.every((v) => Number.isInteger(v) && v >= 0))
      throw new Problem3Error(`quad ${i} is not four node indices`);
    return [e[0], e[1], e[2], e[3]] as Quad;
  });
  const keys = points(o.keys, 'key');
  const n = keys[0]!.length;
  keys.forEach((k, i) => {
    if (k.length !== n) throw new Problem3Error(`key ${i} has ${k.length} nodes, key 0 has ${n}`);
  });
  quads.forEach((q, i) => {
    const bad = q.find((v) => v >= n);
    if (bad !== undefined) throw new Problem3Error(`quad ${i} refers to node ${bad}, but the keys have ${n} nodes`);
  });
  const p: Problem3 = {
    quads,
    keys,
    material: { young: 1, poisson: 0.3 },
    steps: Number.isInteger(o.steps) ? (o.steps as number) : 64,
    pins: Array.isArray(o.pins) ? o.pins.filter((v): v is number => Number.isInteger(v)) : [],
  };
  if (o.directors !== undefined) {
    p.directors = points(o.directors, 'directors', n);
    if (p.directors.length !== keys.length) throw new Problem3Error(`${p.directors.length} director sets for ${keys.length} keys`);
  }
  if (isNum(o.thickness)) p.thickness = o.thickness;
  const m = o.material as Record<string, unknown> | undefined;
  if (m && isNum(m.young)) p.material.young = m.young;
  if (m && isNum(m.poisson)) p.material.poisson = m.poisson;
  return p;
}

export function problem3ToJson(p: Problem3): object {
  const out: Record<string, unknown> = { format: 'actual-morph/problem', version: 1, dim: 3, quads: p.quads, keys: p.keys };
  if (p.directors) out.directors = p.directors;
  if (p.thickness !== undefined) out.thickness = p.thickness;
  out.material = p.material;
  out.steps = p.steps;
  out.pins = p.pins;
  return out;
}

export function nNodes(p: Problem3): number {
  return p.keys[0]?.length ?? 0;
}

/** The problem as the core's `solveProblem(text, options)` takes it; `steps` overrides the file's. */
export function toProblemText(p: Problem3, steps?: number): { text: string; optionsJson: string } {
  return {
    text: JSON.stringify(problem3ToJson(p)),
    optionsJson: JSON.stringify({ steps: steps ?? p.steps, method: 'newton', init: 'linear' }),
  };
}

/** Key k's node positions, flat (nNodes × 3). */
export function keyFlat(p: Problem3, k: number): Float64Array {
  const key = p.keys[k]!;
  const out = new Float64Array(key.length * 3);
  key.forEach((v, i) => {
    out.set(v, 3 * i);
  });
  return out;
}
