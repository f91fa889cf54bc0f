// The one error type of the front ends: what the wasm core threw (a JS Error carrying
// `code` and, where known, `quad`, `node`, `key`, `position`), what the worker client
// adds (`superseded`, `cancelled`, `worker-crashed`, …) and the pages' own (`bad-file`).
// Every catch normalises through `coreError`, once.
import type { ErrorCode } from '../solver/generated';

/** A core code (generated from the crate), or a code of the web layer. */
export type Code = ErrorCode | WebCode | (string & {});

/** The web layer's own codes (the worker client, the pages). */
export type WebCode =
  | 'internal'
  | 'superseded'
  | 'cancelled'
  | 'disposed'
  | 'worker-crashed'
  | 'worker-hung'
  | 'export-unavailable'
  | 'bad-file'
  | 'incomplete';

/** Where a rejected input is wrong, as far as the core knows (0-based). */
export interface ErrorWhere {
  quad?: number;
  node?: number;
  key?: number;
  /** Detail morphs: the position in an SVG path's data. */
  position?: number;
}

const WHERE = ['quad', 'node', 'key', 'position'] as const;

export class SolverError extends Error implements ErrorWhere {
  readonly code: Code;
  quad?: number;
  node?: number;
  key?: number;
  position?: number;
  constructor(message: string, code: Code, where: ErrorWhere = {}) {
    super(message);
    this.name = 'SolverError';
    this.code = code;
    for (const k of WHERE) if (where[k] !== undefined) this[k] = where[k];
  }

  /** The fields a structured clone keeps (for a worker reply or a debug hook). */
  toJSON(): { message: string; code: string } & ErrorWhere {
    const o: { message: string; code: string } & ErrorWhere = { message: this.message, code: this.code };
    for (const k of WHERE) if (this[k] !== undefined) o[k] = this[k];
    return o;
  }
}

/** Any thrown value as a SolverError: its `code` and location kept, else `fallback`. */
export function coreError(e: unknown, fallback: Code = 'internal'): SolverError {
  if (e instanceof SolverError) return e;
  const o = (typeof e === 'object' && e !== null ? e : {}) as Record<string, unknown>;
  const where: ErrorWhere = {};
  for (const k of WHERE) if (typeof o[k] === 'number') where[k] = o[k] as number;
  const message = e instanceof Error ? e.message : typeof o.message === 'string' ? o.message : String(e);
  return new SolverError(message, typeof o.code === 'string' ? o.code : fallback, where);
}

export function isSolverError(e: unknown, code?: Code): e is SolverError {
  return e instanceof SolverError && (code === undefined || e.code === code);
}

/** True for the codes that mean "a newer request replaced this one" (not a failure to show). */
export function isSuperseded(e: unknown): boolean {
  return isSolverError(e, 'superseded') || isSolverError(e, 'disposed');
}

/** A readable line: the message, and the code when it is a named one. */
export function errorText(e: unknown): string {
  const err = coreError(e);
  return err.code !== 'internal' && err.code !== 'error' ? `${err.message} (${err.code})` : err.message;
}
