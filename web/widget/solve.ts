// The widget's one place that talks to the solver: which requests compute the paths of a
// view, for a 2D or a 3D (shell) problem. It starts the solver worker on the first request
// only, so a widget that plays a path file, or that is never scrolled into view, starts none.
// (Meant to become a thin call into the shared session once there is one.)
import { SolverClient } from '../solver/client';
import type { Problem, SolveOptions } from '../solver/problem';
import type { PathResult, ProgressInfo } from '../solver/protocol';

/** The kind of a computed path. */
export type PathKind = 'physics' | 'linear' | 'arap';

/** What to solve: the app's 2D problem, or a 3D problem file's text. */
export type SolveJob = { dim: 2; problem: Problem; options: SolveOptions } | { dim: 3; text: string; options: SolveOptions };

export class WidgetSolver {
  private client: SolverClient | null = null;

  /** Workers started so far (0 until the first request). */
  get workersStarted(): number {
    return this.client?.starts ?? 0;
  }

  /** Compute the paths `kinds` of `job` (physics: the least-energy solve; the others: baselines). */
  compute(job: SolveJob, kinds: PathKind[], onProgress: (p: ProgressInfo) => void): Promise<[PathKind, PathResult][]> {
    this.client ??= new SolverClient();
    const c = this.client;
    return Promise.all(
      kinds.map(async (k): Promise<[PathKind, PathResult]> => {
        if (job.dim === 2)
          return [k, k === 'physics' ? await c.solve(job.problem, job.options, onProgress) : await c.baseline(job.problem, job.options, k)];
        const o = job.options;
        const text = {
          text: job.text,
          optionsJson: JSON.stringify({
            method: o.method,
            init: o.init,
            ...(o.steps ? { steps: o.steps } : {}),
            ...(o.energy ? { energy: o.energy } : {}),
          }),
        };
        if (k === 'arap') throw Object.assign(new Error('ARAP interpolation is 2D only'), { code: 'unsupported' });
        const input = { kind: 'text' as const, ...text };
        return [k, k === 'physics' ? await c.run(input, { onProgress }) : await c.baselineOf(input, k)];
      }),
    );
  }

  /** The path file of `result`, made by the worker that solved it. */
  exportPath(result: PathResult): Promise<string> {
    if (!this.client) return Promise.reject(new Error('no solver has run'));
    return this.client.exportPath(result);
  }

  dispose(): void {
    this.client?.dispose();
    this.client = null;
  }
}
