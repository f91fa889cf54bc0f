// Where a widget's problem comes from: a problem object, a problem file's JSON text or a
// URL; 2D (with the optional detail section) or 3D (`"dim": 3`). Parsing is the app's
// (web/solver/problem.ts, web/view3d/problem3.ts, web/detail/problem-section.ts); the wasm
// core judges the geometry.
import { DetailSectionError, readDetailSection, type DetailSection } from '../detail/problem-section';
import { ProblemFormatError, problemFromJson, type Problem } from '../solver/problem';
import { Problem3Error, problem3FromJson, type Problem3 } from '../view3d/problem3';

/** A 3D shell problem (`"dim": 3`) as the widget holds it. */
export type ShellProblem = Problem3 & { dim: 3 };

/** A loaded problem: 2D (with its detail section, if any) or 3D with the file's text for the core. */
export type Loaded =
  { dim: 2; problem: Problem; detail: DetailSection | null; base: string } | { dim: 3; problem: ShellProblem; text: string; base: string };

/** A problem file object (`{"format":"actual-morph/problem","version":1,…}`), the same
 *  object without `format`/`version`, or the file's JSON text. */
export type ProblemInput = string | ProblemFileObject | Problem;

/** The problem file's fields (see schema/problem.schema.json). */
export interface ProblemFileObject {
  format?: 'actual-morph/problem';
  version?: 1;
  quads: number[][];
  keys: number[][][];
  material?: { young?: number; poisson?: number };
  steps?: number;
  pins?: number[];
  energy?: 'paper' | 'symmetric';
  /** 3 for a shell problem (points [x, y, z], optional `directors` or `thickness`). */
  dim?: 2 | 3;
  directors?: number[][][];
  thickness?: number;
  /** 2D: per key an SVG outline and image (see schema/problem.schema.json). */
  detail?: { keys: { svg: string; image?: string; name?: string }[]; resolution?: number; placement?: 'drawn' | 'fit' };
}

/** What the widget reports when something goes wrong (also the `error` event's detail). */
export interface MorphErrorInfo {
  /** A readable sentence, as the core or the loader wrote it. */
  message: string;
  /**
   * `load-failed` (the URL could not be fetched), `bad-problem` (not a problem file), a core
   * code such as `clockwise-quad` or `node-count-mismatch`, `worker-crashed`, `internal`…
   */
  code: string;
  quad?: number;
  node?: number;
  key?: number;
}

/** An Error carrying a `MorphErrorInfo`. */
export class MorphError extends Error implements MorphErrorInfo {
  readonly code: string;
  quad?: number;
  node?: number;
  key?: number;
  constructor(message: string, code: string, where: { quad?: number; node?: number; key?: number } = {}) {
    super(message);
    this.name = 'MorphError';
    this.code = code;
    if (where.quad !== undefined) this.quad = where.quad;
    if (where.node !== undefined) this.node = where.node;
    if (where.key !== undefined) this.key = where.key;
  }
}

/** Normalise any accepted input (throws MorphError `bad-problem`); `base` resolves the detail's image URLs. */
export function toLoaded(input: ProblemInput, base = ''): Loaded {
  try {
    let raw: unknown = input;
    if (typeof input === 'string') {
      try {
        raw = JSON.parse(input);
      } catch (e) {
        throw new ProblemFormatError(`not JSON: ${e instanceof Error ? e.message : String(e)}`);
      }
    }
    if (typeof raw !== 'object' || raw === null || Array.isArray(raw)) throw new ProblemFormatError('not a problem object');
    let o = raw as Record<string, unknown>;
    if (o.format === undefined) o = { format: 'actual-morph/problem', version: 1, ...o };
    if (o.dim === 3) {
      const { detail: _d, ...rest } = o;
      return { dim: 3, problem: { ...problem3FromJson(rest), dim: 3 }, text: JSON.stringify(rest), base };
    }
    const problem = problemFromJson(o);
    return { dim: 2, problem, detail: readDetailSection(o.detail, problem.keys.length), base };
  } catch (e) {
    if (e instanceof ProblemFormatError || e instanceof Problem3Error || e instanceof DetailSectionError)
      throw new MorphError(`not a valid problem: ${e.message}`, 'bad-problem');
    throw e;
  }
}

/** The 2D problem of an input (throws MorphError `bad-problem`, also for a 3D one). */
export function toProblem(input: ProblemInput): Problem {
  const l = toLoaded(input);
  if (l.dim !== 2) throw new MorphError('not a valid problem: a 3D problem where a 2D one is needed', 'bad-problem');
  return l.problem;
}

/** Fetch a text file (relative URLs against the document): its text and absolute URL. */
export async function fetchText(url: string | URL, signal?: AbortSignal): Promise<{ text: string; href: string }> {
  const href = new URL(String(url), document.baseURI);
  const name = String(url);
  let res: Response;
  try {
    res = await fetch(href, signal ? { signal, credentials: 'same-origin' } : { credentials: 'same-origin' });
  } catch (e) {
    if (signal?.aborted) throw e;
    throw new MorphError(`could not load “${name}”: ${e instanceof Error ? e.message : String(e)}`, 'load-failed');
  }
  if (!res.ok) throw new MorphError(`could not load “${name}”: HTTP ${res.status} ${res.statusText}`.trim(), 'load-failed');
  const type = res.headers.get('content-type') ?? '';
  if (/text\/html/i.test(type))
    throw new MorphError(`could not load “${name}”: the server sent a web page, not a JSON file`, 'load-failed');
  return { text: await res.text(), href: href.href };
}

/** Fetch a problem file (relative URLs against the document). */
export async function fetchProblem(url: string | URL, signal?: AbortSignal): Promise<Loaded> {
  const { text, href } = await fetchText(url, signal);
  try {
    return toLoaded(text, href);
  } catch (e) {
    if (e instanceof MorphError) throw new MorphError(`“${String(url)}” is ${e.message}`, e.code);
    throw e;
  }
}
