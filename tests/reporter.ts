// Prints one plain line `playwright: N passed, M failed` that scripts/test.sh adds up,
// after one `playwright failed|flaky: file:line title — first error line` per failed test
// and per test that passed only on its retry.
import type { FullResult, Reporter, Suite, TestCase } from '@playwright/test/reporter';

const ESC = String.fromCharCode(27);
const plain = (s: string): string => s.replace(new RegExp(`${ESC}\\[[0-9;]*[A-Za-z]`, 'g'), '');

function failureLine(kind: 'failed' | 'flaky', test: TestCase): string {
  const result = kind === 'failed' ? test.results[test.results.length - 1] : test.results.find((r) => r.status !== 'passed');
  const message = plain(result?.error?.message ?? result?.status ?? 'failed')
    .split('\n')
    .find((l) => l.trim() !== '');
  const file = test.location.file.replace(/^.*\/tests\//, 'tests/');
  return `playwright ${kind}: ${file}:${test.location.line} ${test.titlePath().slice(3).join(' › ')} — ${message?.trim() ?? ''}`;
}

export default class SummaryReporter implements Reporter {
  private root: Suite | undefined;

  onBegin(_config: unknown, suite: Suite): void {
    this.root = suite;
  }

  onEnd(result: FullResult): void {
    let passed = 0;
    let failed = 0;
    for (const test of this.root?.allTests() ?? []) {
      const outcome = test.outcome();
      if (outcome === 'expected') passed++;
      else if (outcome === 'flaky') {
        // Passed on the retry (CI retries once: this machine's load spikes); named so it is seen.
        passed++;
        console.log(failureLine('flaky', test));
      } else if (outcome === 'unexpected') {
        failed++;
        console.log(failureLine('failed', test));
      }
    }
    // A run that broke outside any test (web server, config, global setup) is a failure too.
    if (failed === 0 && result.status !== 'passed') failed = 1;
    console.log(`playwright: ${passed} passed, ${failed} failed`);
  }

  printsToStdio(): boolean {
    return false;
  }
}
