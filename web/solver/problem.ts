// The problem file (`actual-morph/problem`, version 1) as the page holds it, and its
// flattening into the typed arrays the wasm core takes. Parsing here is structural only;
// the core is the judge of geometry (orientation, degeneracy, …).
import type * as G from './generated';

export type Vec2 = [number, number];
export type Quad = [number, number, number, number];

export interface Material {
  young: number;
  poisson: number;
}

export interface Problem {
  quads: Quad[];
  /** keys[k][node] = position of the node in key shape k. */
  keys: Vec2[][];
  material: Material;
  /** Steps per key segment. */
  steps: number;
  pins: number[];
  /** The step energy (the file's `energy`): the paper's Eq. 8 when absent. */
  energy?: StepEnergy;
}

/**
 * `paper`: Eq. 8, uᵀKₑ(Xⁱ⁻¹)u. `symmetric`: ½[uᵀKₑ(Xⁱ⁻¹)u + uᵀKₑ(Xⁱ)u], beyond the paper:
 * no snap at the end of a twist.
 */
export type StepEnergy = G.StepEnergy;

export type Method = G.Method;
/** The start of a solve the caller picks (`given` is a warm start's, see `SolveRequest.start`). */
export type Init = Exclude<G.Init, 'given'>;

/** Solver choices that are not part of the problem file. */
export interface SolveOptions {
  method: Method;
  init: Init;
  /** Overrides `problem.steps` (e.g. fewer steps while dragging). */
  steps?: number;
  /** Overrides `problem.energy` (e.g. the compare view's symmetric path). */
  energy?: StepEnergy;
}

export const DEFAULT_MATERIAL: Material = { young: 1, poisson: 0.3 };

export class ProblemFormatError extends Error {}

function isNum(v: unknown): v is number {
  return typeof v === 'number' && Number.isFinite(v);
}

/** Parse a problem file's text (throws ProblemFormatError with a readable message). */
export function parseProblem(text: string): Problem {
  let raw: unknown;
  try {
    raw = JSON.parse(text);
  } catch (e) {
    throw new ProblemFormatError(`not JSON: ${e instanceof Error ? e.message : String(e)}`);
  }
  return problemFromJson(raw);
}

export function problemFromJson(raw: unknown): Problem {
  if (typeof raw !== 'object' || raw === null) throw new ProblemFormatError('not a JSON object');
  const o = raw as Record<string, unknown>;
  if (o.format !== 'actual-morph/problem') throw new ProblemFormatError('not an actual-morph/problem file');
  if (o.version !== 1) throw new ProblemFormatError(`unsupported version ${String(o.version)}`);
  const quads = o.quads;
  if (!Array.isArray(quads) || quads.length === 0) throw new ProblemFormatError('"quads" must be a non-empty array');
  const q: Quad[] = quads.map((e, i) => {
    if (!Array.isArray(e) || e.length !== 4 || !e.every((v) => Number.isInteger(v) && v >= 0))
      throw new ProblemFormatError(`quad ${i} is not four node indices`);
    return [e[0], e[1], e[2], e[3]];
  });
  const keys = o.keys;
  if (!Array.isArray(keys) || keys.length < 2) throw new ProblemFormatError('"keys" must hold at least two key shapes');
  const k: Vec2[][] = keys.map((key, ki) => {
    if (!Array.isArray(key)) throw new ProblemFormatError(`key ${ki} is not an array`);
    return key.map((p, ni) => {
      if (!Array.isArray(p) || p.length !== 2 || !isNum(p[0]) || !isNum(p[1]))
        throw new ProblemFormatError(`key ${ki}, node ${ni} is not a point [x, y]`);
      return [p[0], p[1]] as Vec2;
    });
  });
  const m = (o.material ?? DEFAULT_MATERIAL) as Record<string, unknown>;
  const material: Material = {
    young: isNum(m.young) ? m.young : DEFAULT_MATERIAL.young,
    poisson: isNum(m.poisson) ? m.poisson : DEFAULT_MATERIAL.poisson,
  };
  const steps = Number.isInteger(o.steps) ? (o.steps as number) : 64;
  const pins = Array.isArray(o.pins) ? o.pins.filter((v): v is number => Number.isInteger(v)) : [];
  if (o.energy !== undefined && o.energy !== 'paper' && o.energy !== 'symmetric')
    throw new ProblemFormatError(`"energy" must be "paper" or "symmetric", got ${JSON.stringify(o.energy)}`);
  const problem: Problem = { quads: q, keys: k, material, steps, pins };
  if (o.energy === 'symmetric') problem.energy = 'symmetric';
  return problem;
}

/** The problem file object (ready for JSON.stringify). */
export function problemToJson(p: Problem): object {
  const out: Record<string, unknown> = {
    format: 'actual-morph/problem',
    version: 1,
    quads: p.quads,
    keys: p.keys,
    material: p.material,
    steps: p.steps,
  };
  if (p.pins.length) out.pins = p.pins;
  if (p.energy && p.energy !== 'paper') out.energy = p.energy;
  return out;
}

export interface FlatProblem {
  quads: Uint32Array;
  keys: Float64Array;
  nKeys: number;
  optionsJson: string;
}

/** The arrays and options JSON of the wasm API. */
export function flatten(p: Problem, opts: SolveOptions): FlatProblem {
  const quads = new Uint32Array(p.quads.length * 4);
  p.quads.forEach((q, i) => {
    quads.set(q, 4 * i);
  });
  const nNodes = p.keys[0]?.length ?? 0;
  const keys = new Float64Array(p.keys.length * nNodes * 2);
  let j = 0;
  for (const key of p.keys)
    for (const [x, y] of key) {
      keys[j++] = x;
      keys[j++] = y;
    }
  const optionsJson = JSON.stringify({
    young: p.material.young,
    poisson: p.material.poisson,
    steps: opts.steps ?? p.steps,
    method: opts.method,
    init: opts.init,
    pins: p.pins,
    energy: opts.energy ?? p.energy ?? 'paper',
  });
  return { quads, keys, nKeys: p.keys.length, optionsJson };
}

/** The problem file's text and the options JSON of the core's `solveProblem`/`baselineProblem`. */
export function problemText(p: Problem, opts: SolveOptions): { text: string; optionsJson: string } {
  return {
    text: JSON.stringify(problemToJson(p)),
    optionsJson: JSON.stringify({
      steps: opts.steps ?? p.steps,
      method: opts.method,
      init: opts.init,
      energy: opts.energy ?? p.energy ?? 'paper',
    }),
  };
}

export function cloneProblem(p: Problem): Problem {
  return {
    quads: p.quads.map((q) => [...q] as Quad),
    keys: p.keys.map((k) => k.map((v) => [v[0], v[1]] as Vec2)),
    material: { ...p.material },
    steps: p.steps,
    pins: [...p.pins],
    ...(p.energy ? { energy: p.energy } : {}),
  };
}
