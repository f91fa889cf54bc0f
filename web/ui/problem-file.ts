// Opening a problem file: the core judges it first, with the same parser and checks (and
// so the same message) as the `morph` CLI; only a file it accepts replaces the project.
import type { SolverClient } from '../solver/client';
import { parseProblem, type Problem } from '../solver/problem';

/**
 * The problem in `text`, or a rejection with the core's message. The core's checks run
 * inside its file parser; its cheapest call that runs them is a one-step linear baseline,
 * whose path is dropped.
 */
export async function readProblemFile(client: SolverClient, text: string): Promise<Problem> {
  await client.baselineOf({ kind: 'text', text, optionsJson: JSON.stringify({ steps: 1 }) }, 'linear');
  return parseProblem(text);
}
