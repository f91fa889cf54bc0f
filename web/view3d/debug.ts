// The 3D page's debug hook `window.__view3d`: what tests (and the curious) can read.
import type { Side } from './picker';
import type { Vec3 } from './problem3';

export interface View3dDebug {
  demo: string | null;
  solves: number;
  /** The preview on screen (a ladder level's path while solving, or after Cancel), or null. */
  preview: { steps: number; nFrames: number; level: number; nLevels: number; energy: number; cancelled: boolean; fine: boolean } | null;
  /** Ladder-level previews received since the page opened. */
  previews: number;
  frame: number;
  nFrames: number;
  energy: number | null;
  /** The last solve's start: `linear` (the ladder) or `given` (a warm start from the solved path). */
  init: string | null;
  linearEnergy: number | null;
  invertedCount: number | null;
  nQuads: number;
  nNodes: number;
  detail: boolean;
  error: { code: string; message: string } | null;
  timings: {
    solveRoundTripMs?: number;
    solveWorkerMs?: number;
    linearWorkerMs?: number;
    detailMs?: number;
    surfaceAtMs?: number;
    loadMs?: number;
  };
  /** Draw key k's input shape in the main view instead of the path (null: the path again). */
  showKey: (k: number | null) => void;
  pick: () => { nodes: number; quads: number[][]; corners: number[]; pending: boolean };
  /** Client position of a world point in pick view A (0) or B (1). */
  pickClient: (side: Side, p: Vec3) => [number, number];
  /** A few vertices of key k's fine surface (every `every`-th), for tests. */
  surfaceVertices: (k: number, every: number) => Vec3[];
  renders: () => number;
}

declare global {
  interface Window {
    __view3d: View3dDebug;
  }
}
