// Prints one line `unit: N passed, M failed` that scripts/test.sh counts.
import type { Reporter, TestModule } from 'vitest/node';

export default class CountReporter implements Reporter {
  onTestRunEnd(modules: ReadonlyArray<TestModule>): void {
    let passed = 0;
    let failed = 0;
    for (const m of modules)
      for (const t of m.children.allTests()) {
        const s = t.result().state;
        if (s === 'passed') passed++;
        else if (s === 'failed') failed++;
      }
    // A module that failed to load has no tests: count it as a failure.
    for (const m of modules) if (m.state() === 'failed' && [...m.children.allTests()].length === 0) failed++;
    console.log(`unit: ${passed} passed, ${failed} failed`);
  }
}
