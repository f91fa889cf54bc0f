// `npm start` serves the app with Vite's dev server (not the production build the other
// specs use): the app solves its demo and the docs page's widgets load their demo files.
import { type ChildProcess, spawn } from 'node:child_process';
import { createServer } from 'node:net';
import { join, resolve } from 'node:path';
import { expect, test } from '@playwright/test';
import { watchProblems } from './helpers';

const ROOT = resolve(import.meta.dirname, '..');
const VITE = join(ROOT, 'node_modules/vite/bin/vite.js');

function freePort(): Promise<number> {
  return new Promise((ok, fail) => {
    const s = createServer();
    s.once('error', fail);
    s.listen(0, '127.0.0.1', () => {
      const a = s.address();
      const port = typeof a === 'object' && a ? a.port : 0;
      s.close(() => ok(port));
    });
  });
}

test('the dev server (npm start) serves the app, which solves, and the docs page’s widgets', async ({ page }) => {
  test.setTimeout(90_000);
  const port = await freePort();
  const dev: ChildProcess = spawn(process.execPath, [VITE, '--port', String(port)], { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  dev.stdout!.on('data', (b: Buffer) => {
    out += b.toString();
  });
  dev.stderr!.on('data', (b: Buffer) => {
    out += b.toString();
  });
  try {
    const base = `http://127.0.0.1:${port}`;
    const deadline = Date.now() + 20_000;
    for (;;) {
      if (dev.exitCode !== null) throw new Error(`vite exited with ${dev.exitCode}:\n${out}`);
      const status = await fetch(`${base}/`).then(
        (r) => r.status,
        () => 0,
      );
      if (status === 200) break;
      if (Date.now() > deadline) throw new Error(`vite did not answer on ${port}:\n${out}`);
      await new Promise((r) => setTimeout(r, 200));
    }
    const problems = watchProblems(page);
    await page.goto(`${base}/`);
    await page.waitForFunction(() => (window.__morph?.solves ?? 0) >= 1, null, { timeout: 40_000 });
    await expect(page.locator('#status')).toContainText('solved');
    // The docs page fetches demos/*.json as files (the same names are module imports in the app).
    await page.goto(`${base}/embed.html`);
    await page.waitForFunction(() => (document.getElementById('demo-bar') as unknown as { path: unknown } | null)?.path != null, null, {
      timeout: 40_000,
    });
    expect(problems.filter((p) => !p.includes('GPU stall'))).toEqual([]);
  } finally {
    dev.kill();
  }
});
