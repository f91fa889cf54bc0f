// The worker protocol: one file of message types, imported by both the worker and its
// page-side client. Every request carries an `id`; replies echo it. Bulk arrays of a
// result are transferred, not copied. Cancel = the client terminates the worker (the wasm
// solve is synchronous) and starts a fresh one; replies to old ids are dropped.
import type { Problem, SolveOptions } from './problem';

/** A solve request. */
export interface SolveRequest {
  type: 'solve';
  id: number;
  problem: Problem;
  options: SolveOptions;
  /**
   * A warm start (the core's `solveFrom`): every frame at the final step count,
   * frame-major like `PathResult.frames` ((keys − 1) · steps + 1 frames × nodes × 2). Its
   * key frames and pinned nodes are reset to the problem's and one Newton level is run
   * instead of the ladder (report `init` = `given`; a degenerate start falls back to ARAP,
   * said in the report's notes). Transferred, not copied (the client sends its own copy).
   */
  start?: Float64Array;
}

/**
 * A problem file's text (2D or 3D, `"dim": 3`) and solver options (`{"steps", "method",
 * "init"}`), for the core's `solveProblem`/`baselineProblem` (the 3D page's problems).
 */
export interface ProblemText {
  text: string;
  optionsJson: string;
}

/** Page → worker. */
export type Request =
  | { type: 'version'; id: number }
  | { type: 'solveText'; id: number; problem: ProblemText }
  | { type: 'baselineText'; id: number; problem: ProblemText; which: 'linear' | 'arap' }
  | { type: 'validate'; id: number; problem: Problem; options: SolveOptions }
  | SolveRequest
  | { type: 'baseline'; id: number; problem: Problem; options: SolveOptions; which: 'linear' | 'arap' }
  /** Read a fine surface file (`obj`, `ply`, `gltf`, `glb`) off the page's thread: the core's `parseSurface`. */
  | { type: 'parseSurface'; id: number; bytes: Uint8Array; format: string }
  /** Diagnostics: the worker throws outside any handler, as a crash would (tests use it). */
  | { type: 'crash'; id: number };

/** One level of the frame-doubling ladder, as the core reports it. */
export interface LevelReport {
  steps: number;
  frames: number;
  iterations: number;
  factorizations: number;
  energy: number;
  gradient_norm: number;
  time_ms: number;
  /** `converged`, `max-iterations`, `line-search-failed`, `no-unknowns` or `stationary`. */
  stop: string;
}

/** `MorphResult.report()`, parsed. */
export interface SolveReport {
  method: string;
  /** `linear`, `arap`, or `given` (a warm start that was used). */
  init: string;
  /** The step energy minimised: `paper` or `symmetric` (absent from older cores). */
  energy?: string;
  levels: LevelReport[];
  converged: boolean;
  total_ms: number;
  /** Per key segment: largest ÷ median step (1 = even; a snap above 3). */
  smoothness?: number[];
  /** Per key segment: nodal path length ÷ key-to-key distance (a zig-zag above 3). */
  detour?: number[];
  /** The smallest element area ÷ its key-0 area over the path (near-collapse below 0.1). */
  smallest_area_ratio?: number;
  notes: string[];
}

/** A solved (or baseline) path with its metrics. */
export interface PathResult {
  kind: 'solve' | 'linear' | 'arap';
  nNodes: number;
  nFrames: number;
  nQuads: number;
  /** nFrames × nNodes × dim, frame-major. */
  frames: Float64Array;
  /** 2 or 3 (`MorphResult.dim`; 2 for a core without it). */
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
  pathJson: string;
  /** Time spent in the core call, measured in the worker. */
  workerMs: number;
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
 * One ladder level's optimum, sent while a `solveText` solve goes on (the core's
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

/** Where a rejected mesh is wrong, as far as the core knows. */
export interface ErrorWhere {
  quad?: number;
  node?: number;
  key?: number;
}

/** Worker → page. */
export type Response =
  | { type: 'version'; id: number; version: string; scope: string }
  | { type: 'valid'; id: number }
  | ({ type: 'progress'; id: number } & ProgressInfo)
  | ({ type: 'level'; id: number } & LevelInfo)
  | ({ type: 'result'; id: number } & PathResult)
  /** A parsed surface: x, y, z per vertex and three vertex indices per triangle (transferred). */
  | { type: 'surface'; id: number; positions: Float64Array; triangles: Uint32Array }
  | ({
      type: 'error';
      /** The request that failed, or `null` for a failure not tied to one (e.g. init). */
      id: number | null;
      message: string;
      /** The core's error code (`clockwise-quad`, …), or `internal`. */
      code: string;
      where?: string;
    } & ErrorWhere);
