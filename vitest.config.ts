import { defineConfig } from 'vitest/config';

// Unit tests of the pure TypeScript (no DOM, no worker): tests/unit/*.test.ts in Node.
export default defineConfig({
  test: { include: ['tests/unit/**/*.test.ts'], environment: 'node', reporters: ['default', './tests/unit/reporter.ts'] },
});
