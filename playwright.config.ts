import { defineConfig } from '@playwright/test';

// Uses Debian's Chromium (downloads of Playwright's own browsers do not work here).
// The web server serves the production build: run `vite build` first (npm test does).
// MORPH_PORT picks another preview port (several checkouts testing at once).
const port = Number(process.env.MORPH_PORT ?? 4173);
export default defineConfig({
  testDir: 'tests',
  testMatch: '**/*.spec.ts',
  outputDir: 'tests/artifacts/results',
  timeout: 30_000,
  expect: { timeout: 10_000 },
  fullyParallel: false,
  workers: 1,
  forbidOnly: !!process.env.CI,
  // On CI one retry absorbs a load spike of this shared machine; the summary names every
  // test that needed it (tests/reporter.ts), so a flaky test is seen, not hidden.
  retries: process.env.CI ? 1 : 0,
  reporter: [['list'], ['./tests/reporter.ts']],
  use: {
    baseURL: `http://127.0.0.1:${port}`,
    viewport: { width: 1280, height: 800 },
    screenshot: 'only-on-failure',
    trace: 'off',
    launchOptions: {
      executablePath: '/usr/bin/chromium',
      args: [
        '--headless=new',
        '--no-sandbox',
        '--disable-gpu',
        '--disable-quic',
        '--no-first-run',
        '--disable-background-networking',
        '--disable-component-update',
        '--disable-sync',
      ],
    },
  },
  projects: [{ name: 'chromium', use: { browserName: 'chromium' } }],
  webServer: {
    command: `npx vite preview --port ${port}`,
    url: `http://127.0.0.1:${port}`,
    reuseExistingServer: !process.env.CI,
    timeout: 30_000,
  },
});
