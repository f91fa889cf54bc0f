// The 2D app's debug hook `window.__morph`: what tests (and the curious) can read — the
// path on screen, draw counts and timings — and a few actions.
import type * as M from '../editor/model';
import type { Problem } from '../solver/problem';
import type { PathResult, SolveReport } from '../solver/protocol';

export interface MorphDebug {
  result: PathResult | null;
  problem: Problem | null;
  quads: number[];
  frame: number;
  nFrames: number;
  drawn: number;
  drawnFrames: number[];
  solves: number;
  /** The path on screen after a reload was the kept one (no re-solve). */
  restoredPath: boolean;
  liveSolves: number;
  error: { code: string; message: string; quad?: number; node?: number; key?: number } | null;
  timings: {
    demoClick?: number;
    demoFirstDraw?: number;
    demoSolvedDraw?: number;
    lastRoundTripMs?: number;
    lastWorkerMs?: number;
    /** Per live solve: page → worker → page, and the core call inside the worker (ms). */
    liveRoundTripMs: number[];
    liveWorkerMs: number[];
    /** Per live solve: the core's report (`init` = `given` for a warm start, iterations, `total_ms`, notes). */
    liveReports: SolveReport[];
  };
  /** Warm-start the live re-solve from the previous path when it fits (default true; tests turn it off to compare). */
  liveWarm: boolean;
  baselines: Record<string, PathResult>;
  workerStarts: () => number;
  crashWorker: () => void;
  editor: () => M.Project;
  /** Page (CSS px) position of a world point in the main view. */
  pageXY: (x: number, y: number) => [number, number];
}

declare global {
  interface Window {
    __morph: MorphDebug;
  }
}

/** Install the hook; `live` reads and sets the session's warm-start switch. */
export function installDebug(
  actions: Pick<MorphDebug, 'workerStarts' | 'crashWorker' | 'editor' | 'pageXY'>,
  live: { get: () => boolean; set: (v: boolean) => void },
): MorphDebug {
  const debug = {
    result: null,
    problem: null,
    quads: [],
    frame: 0,
    nFrames: 0,
    drawn: 0,
    drawnFrames: [],
    solves: 0,
    restoredPath: false,
    liveSolves: 0,
    error: null,
    timings: { liveRoundTripMs: [], liveWorkerMs: [], liveReports: [] },
    baselines: {},
    ...actions,
  } as Omit<MorphDebug, 'liveWarm'> as MorphDebug;
  Object.defineProperty(debug, 'liveWarm', { get: live.get, set: live.set, enumerable: true });
  window.__morph = debug;
  return debug;
}

/** Time from a demo click to its first drawn path and to its solved path. */
export class DrawTimer {
  private first: number | null = null;
  private solved: number | null = null;
  constructor(private readonly debug: MorphDebug) {}

  /** A demo was clicked: time its first and its solved draw. */
  start(): void {
    const t = performance.now();
    this.first = this.solved = t;
    this.debug.timings.demoClick = t;
    delete this.debug.timings.demoFirstDraw;
    delete this.debug.timings.demoSolvedDraw;
  }

  /** A file was opened: its first draw is not a demo's. */
  skipFirst(): void {
    this.first = null;
  }

  /** A frame was drawn; `hasPath`/`preview` say what is on screen. */
  drawn(hasPath: boolean, preview: boolean): void {
    if (this.first !== null && hasPath) {
      this.debug.timings.demoFirstDraw = performance.now() - this.first;
      this.first = null;
    }
    if (this.solved !== null && hasPath && !preview) {
      this.debug.timings.demoSolvedDraw = performance.now() - this.solved;
      this.solved = null;
    }
  }
}
