// A path file (`actual-morph/path`, version 1, schema/path.schema.json: what `morph solve -o`
// and the core's `pathJson()` write) as the widget's PathResult, so a page can play a
// precomputed morph with no solve and no worker. The file has the frames, not the mesh: it is
// played on its problem's quads, and must have the problem's nodes and key frames.
import type { PathResult, SolveReport } from '../solver/protocol';

export class PathFileError extends Error {
  constructor(
    message: string,
    readonly code = 'bad-path',
  ) {
    super(message);
  }
}

/** What a path must match: the problem's node count, dimension, key shapes and quad count. */
export interface PathTarget {
  dim: 2 | 3;
  nQuads: number;
  /** keys[k] = flat node positions (nNodes × dim). */
  keys: Float64Array[];
}

const isNum = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);

/** Flatten frames × nodes × dim into one array (throws on a ragged or non-numeric array). */
function flatFrames(raw: unknown, dim: number, what: string, nNodes?: number): { flat: Float64Array; nFrames: number; nNodes: number } {
  if (!Array.isArray(raw) || raw.length === 0) throw new PathFileError(`"${what}" must be a non-empty array of frames`);
  const n = nNodes ?? (Array.isArray(raw[0]) ? raw[0].length : 0);
  const flat = new Float64Array(raw.length * n * dim);
  raw.forEach((fr: unknown, f: number) => {
    if (!Array.isArray(fr) || fr.length !== n)
      throw new PathFileError(`${what} frame ${f} has ${Array.isArray(fr) ? fr.length : 0} nodes, expected ${n}`);
    fr.forEach((p: unknown, a: number) => {
      if (!Array.isArray(p) || p.length !== dim || !p.every(isNum))
        throw new PathFileError(`${what} frame ${f}, node ${a} is not a point of ${dim} numbers`);
      flat.set(p as number[], (f * n + a) * dim);
    });
  });
  return { flat, nFrames: raw.length, nNodes: n };
}

/** rows × cols of numbers (null → 0), or zeros when absent or of the wrong size. */
function table(raw: unknown, rows: number, cols: number): Float64Array {
  const out = new Float64Array(rows * cols);
  if (!Array.isArray(raw) || raw.length !== rows) return out;
  raw.forEach((row: unknown, i: number) => {
    if (!Array.isArray(row) || row.length !== cols) return;
    row.forEach((v: unknown, j: number) => {
      out[i * cols + j] = isNum(v) ? v : 0;
    });
  });
  return out;
}

/** Parse a path file (text or object) for `target`; `text` is kept as the result's pathJson. */
export function readPathFile(input: string | object, target: PathTarget): PathResult {
  let raw: unknown = input;
  let text = typeof input === 'string' ? input : '';
  if (typeof input === 'string') {
    try {
      raw = JSON.parse(input);
    } catch (e) {
      throw new PathFileError(`not JSON: ${e instanceof Error ? e.message : String(e)}`);
    }
  } else text = JSON.stringify(input);
  if (typeof raw !== 'object' || raw === null || Array.isArray(raw)) throw new PathFileError('not a JSON object');
  const o = raw as Record<string, unknown>;
  if (o.format !== 'actual-morph/path') throw new PathFileError('not an actual-morph/path file');
  if (o.version !== 1) throw new PathFileError(`unsupported path version ${String(o.version)}`);
  const dim = o.dim === 3 ? 3 : 2;
  if (dim !== target.dim) throw new PathFileError(`the path is ${dim}D, the problem ${target.dim}D`, 'path-mismatch');
  const nNodes = target.keys[0]!.length / dim;
  const { flat: frames, nFrames } = flatFrames(o.frames, dim, 'frames', nNodes);
  const nKeys = target.keys.length;
  const steps = (nFrames - 1) / (nKeys - 1);
  if (!Number.isInteger(steps) || steps < 1)
    throw new PathFileError(`${nFrames} frames do not fit ${nKeys} keys ((keys − 1)·steps + 1 frames)`, 'path-mismatch');
  // Key k is frame k·steps: the path must be of this problem.
  let diag = 0;
  const k0 = target.keys[0]!;
  for (let c = 0; c < dim; c++) {
    let lo = Infinity;
    let hi = -Infinity;
    for (let i = c; i < k0.length; i += dim) {
      lo = Math.min(lo, k0[i]!);
      hi = Math.max(hi, k0[i]!);
    }
    diag += (hi - lo) ** 2;
  }
  const tol = 1e-6 * Math.sqrt(diag) + 1e-12;
  target.keys.forEach((key, k) => {
    const at = k * steps * nNodes * dim;
    for (let i = 0; i < key.length; i++)
      if (Math.abs(frames[at + i]! - key[i]!) > tol)
        throw new PathFileError(
          `frame ${k * steps} is not key ${k} of the problem (node ${Math.floor(i / dim)} differs): the path belongs to another problem`,
          'path-mismatch',
        );
  });
  const nq = target.nQuads;
  const m = (typeof o.metrics === 'object' && o.metrics !== null ? o.metrics : {}) as Record<string, unknown>;
  const areaChange = table(m.area_change, nFrames, nq);
  const inverted = new Uint8Array(nFrames * nq);
  if (Array.isArray(m.inverted) && m.inverted.length === nFrames)
    m.inverted.forEach((row: unknown, f: number) => {
      if (Array.isArray(row)) for (const e of row) if (Number.isInteger(e) && e >= 0 && e < nq) inverted[f * nq + e] = 1;
    });
  let worst = 0;
  for (const v of areaChange) worst = Math.max(worst, Math.abs(v));
  const stepEnergy = new Float64Array(nFrames - 1);
  if (Array.isArray(o.step_energy))
    o.step_energy.forEach((v: unknown, i: number) => {
      if (i < stepEnergy.length && isNum(v)) stepEnergy[i] = v;
    });
  const result: PathResult = {
    kind: 'solve',
    nNodes,
    nFrames,
    nQuads: nq,
    frames,
    stepEnergy,
    areaChange,
    inverted,
    energyDensity: table(m.energy_density, nFrames - 1, nq),
    energy: isNum(o.energy) ? o.energy : stepEnergy.reduce((a, b) => a + b, 0),
    worstAreaChange: isNum(m.worst_area_change) ? m.worst_area_change : worst,
    report: (typeof o.report === 'object' && o.report !== null
      ? o.report
      : { method: 'none', init: 'none', levels: [], converged: false, total_ms: 0, notes: [] }) as SolveReport,
    pathJson: text,
    workerMs: 0,
  };
  if (Array.isArray(m.min_area_ratio) && m.min_area_ratio.length === nFrames)
    result.minAreaRatio = Float64Array.from(m.min_area_ratio as unknown[], (v) => (isNum(v) ? v : 0));
  if (dim === 3) {
    result.dim = 3;
    result.directors = flatFrames(o.directors, 3, 'directors', nNodes).flat;
    if (result.directors.length !== frames.length) throw new PathFileError('"directors" must have one set per frame');
  }
  return result;
}
