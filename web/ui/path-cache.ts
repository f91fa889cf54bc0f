// The last solved path, kept with the autosave (IndexedDB: it is megabytes of frames), so
// a reload shows it at once and re-solves only if the inputs changed.
import { problemToJson, type Problem, type SolveOptions } from '../solver/problem';
import type { PathResult } from '../solver/protocol';
import * as idb from './idb';

const KEY = 'last-path/v1';

interface Entry {
  inputs: string;
  result: PathResult;
}

/** What the path depends on: the problem file and the solver's choices. */
export function inputsOf(problem: Problem, options: SolveOptions): string {
  return JSON.stringify([problemToJson(problem), options.method, options.init]);
}

export function savePath(problem: Problem, options: SolveOptions, result: PathResult): Promise<boolean> {
  return idb.put(KEY, { inputs: inputsOf(problem, options), result } satisfies Entry);
}

/** The kept path if it was solved from exactly these inputs. */
export async function loadPath(problem: Problem, options: SolveOptions): Promise<PathResult | null> {
  const e = await idb.get<Entry>(KEY);
  return e && e.inputs === inputsOf(problem, options) && e.result?.frames instanceof Float64Array ? e.result : null;
}
