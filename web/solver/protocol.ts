// The worker protocol, for 2D and 3D alike: one file of message types, imported by both
// the worker and its page-side client. Every request carries an `id`; replies echo it.
// Bulk arrays of a result are transferred, not copied. Cancel = the client terminates the
// worker (the wasm solve is synchronous) and starts a fresh one; replies to old ids are
// dropped. The report's and the error codes' types are generated from the crate
// (generated.ts).
import type * as G from './generated';
import type { Problem, SolveOptions } from './problem';
import type { Problem3 } from '../view3d/problem3';
import type { ErrorWhere } from '../session/errors';

export type { ErrorWhere } from '../session/errors';

/** What to solve: a 2D problem, a 3D shell problem, or a problem file's text (2D or 3D). */
export type SolveInput =
  | { kind: 'plane'; problem: Problem; options: SolveOptions }
  | { kind: 'shell'; problem: Problem3; options: ShellOptions }
  /** A problem file's text and the core's options JSON (`{"steps", "method", "init", "energy"}`). */
  | { kind: 'text'; text: string; optionsJson: string };

/** Solver choices for a shell problem (the file's `steps` unless given). */
export interface ShellOptions {
  steps?: number;
  method?: G.Method;
  energy?: G.StepEnergy;
}

/** A solve request. */
export interface SolveRequest {
  type: 'solve';
  id: number;
  input: SolveInput;
  /**
   * A warm start (the core's `solveFrom`): every frame at the final step count,
   * frame-major, `dim` values per node (2D: x, y; shells: x, y, z, dx, dy, dz); its key
   * frames and pinned nodes are reset to the problem's and one Newton level is run
   * instead of the ladder (report `init` = `given`; a degenerate start falls back to
   * ARAP, said in the report's notes). Transferred, not copied (the client sends its own
   * copy). Not for `text` inputs.
   */
  start?: Float64Array;
  /** Send each ladder level's path as it is found (`level` replies) before the result. */
  previews?: boolean;
}

/** Page → worker. */
export type Request =
  | { type: 'version'; id: number }
  | SolveRequest
  | { type: 'baseline'; id: number; input: SolveInput; which: 'linear' | 'arap' }
  /** The path file (`actual-morph/path`) of result `of` (a `result` reply's id), if the worker still holds it. */
  | { type: 'export'; id: number; of: number }
  /** Read a fine surface file (`obj`, `ply`, `gltf`, `glb`) off the page's thread: the core's `parseSurface`. */
  | { type: 'parseSurface'; id: number; bytes: Uint8Array; format: string }
  /** Diagnostics: the worker throws outside any handler, as a crash would (tests use it). */
  | { type: 'crash'; id: number };

export type LevelReport = G.LevelReport;

/**
 * `MorphResult.report()`, parsed: the generated `SolveReport`. `method` and `init` admit
 * `'none'` and the per-path metrics are optional for paths that no solve made (the
 * widget's key preview).
 */
export type SolveReport = Omit<G.SolveReport, 'method' | 'init' | 'energy' | 'smoothness' | 'detour' | 'smallest_area_ratio'> & {
  method: G.Method | 'none';
  init: G.Init | 'none';
  energy?: G.StepEnergy;
  smoothness?: number[];
  detour?: number[];
  smallest_area_ratio?: number;
};

/** A solved (or baseline) path with its metrics. */
export interface PathResult {
  kind: 'solve' | 'linear' | 'arap';
  nNodes: number;
  nFrames: number;
  nQuads: number;
  /** nFrames × nNodes × dim, frame-major. */
  frames: Float64Array;
  /** 2 or 3 (`MorphResult.dim`). */
  dim?: number;
  /** dim 3: the shell directors, nFrames × nNodes × 3 (`MorphResult.directors()`). */
  directors?: Float64Array;
  /** nFrames − 1 */
  stepEnergy: Float64Array;
  /** nFrames × nQuads: area / area in key 0 − 1. */
  areaChange: Float64Array;
  /** nFrames × nQuads: 1 = inverted or collapsed. */
  inverted: Uint8Array;
  /** (nFrames − 1) × nQuads */
  energyDensity: Float64Array;
  energy: number;
  worstAreaChange: number;
  /** Per frame: the smallest element area ÷ its key-0 area (near-collapse below 0.1). */
  minAreaRatio?: Float64Array;
  report: SolveReport;
  /** The path file, once exported (`SolverClient.exportPath`); not sent with a solve. */
  pathJson?: string;
  /** Time spent in the core call, measured in the worker. */
  workerMs: number;
  /** Which worker reply this is (for `export`): the worker start and the request id. */
  ref?: { worker: number; id: number };
}

export interface ProgressInfo {
  level: number;
  nLevels: number;
  steps: number;
  frames: number;
  iteration: number;
  energy: number;
}

/**
 * One ladder level's optimum, sent while a solve with `previews` goes on (the core's
 * `levelDone`): at most one per level (2, 4, 8, … steps), the last one just before the
 * result. Its arrays are transferred.
 */
export interface LevelInfo {
  /** Steps per key segment at this level. */
  steps: number;
  nFrames: number;
  /** nFrames × nNodes × dim (positions in 3D), frame-major. */
  frames: Float64Array;
  /** 3D: nFrames × nNodes × 3 directors; empty in 2D. */
  directors: Float64Array;
  /** U of this level's path. */
  energy: number;
}

/** The worker's error reply: the core's code (or `internal`), message and location. */
export interface ErrorReply extends ErrorWhere {
  type: 'error';
  /** The request that failed, or `null` for a failure not tied to one (e.g. init). */
  id: number | null;
  message: string;
  code: G.ErrorCode | 'internal' | 'export-unavailable';
  /** Which step failed (`wasm init`, the request type). */
  where?: string;
}

/** Worker → page. */
export type Response =
  | { type: 'version'; id: number; version: string; scope: string }
  | ({ type: 'progress'; id: number } & ProgressInfo)
  | ({ type: 'level'; id: number } & LevelInfo)
  | ({ type: 'result'; id: number } & PathResult)
  | { type: 'path'; id: number; json: string }
  /** A parsed surface: x, y, z per vertex and three vertex indices per triangle (transferred). */
  | { type: 'surface'; id: number; positions: Float64Array; triangles: Uint32Array }
  | ErrorReply;
