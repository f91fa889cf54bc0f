// A SolverPort that makes its solver on the first request that needs one: a view that may
// never solve (a widget that only plays a path file, or is never scrolled into view) starts
// no worker, yet owns a MorphSession from the start (to restore a path into it).
import type { RunOptions } from '../solver/client';
import type { PathResult, SolveInput } from '../solver/protocol';
import { SolverError } from './errors';
import type { SolverPort } from './session';

export class LazySolver<S extends SolverPort> implements SolverPort {
  private made: S | null = null;
  private disposed = false;

  constructor(private readonly make: () => S) {}

  /** The solver, once a request has made it. */
  get current(): S | null {
    return this.made;
  }

  get solving(): boolean {
    return this.made?.solving ?? false;
  }

  async run(input: SolveInput, opts?: RunOptions): Promise<PathResult> {
    return this.solver().run(input, opts);
  }

  async baselineOf(input: SolveInput, which: 'linear' | 'arap'): Promise<PathResult> {
    return this.solver().baselineOf(input, which);
  }

  /** A path that carries its file (e.g. one read from a path file) needs no solver. */
  async exportPath(result: PathResult): Promise<string> {
    if (result.pathJson) return result.pathJson;
    return this.solver().exportPath(result);
  }

  cancel(): boolean {
    return this.made?.cancel() ?? false;
  }

  dispose(): void {
    this.disposed = true;
    this.made?.dispose();
  }

  private solver(): S {
    if (this.disposed) throw new SolverError('solver disposed', 'disposed');
    this.made ??= this.make();
    return this.made;
  }
}
