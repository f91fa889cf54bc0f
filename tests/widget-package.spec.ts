// The npm package as a user gets it: build the library (vite.lib.config.ts + the .d.ts),
// `npm pack` it, install the tarball into a fresh project outside the repository
// (tests/consumer/ copied to a temp dir), type-check the user's code against the .d.ts,
// build it with Vite and no Vite config and with webpack 5, and run it — bundled by each,
// from plain static files, and from `vite` dev. Each page must draw the morph (pixels of the
// mesh on its canvas) and play it. Takes ~20 s (most of it the library build and the solves).
import { execFileSync, spawn, type ChildProcess } from 'node:child_process';
import { cpSync, existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { createServer, type Server } from 'node:http';
import type { AddressInfo } from 'node:net';
import { tmpdir } from 'node:os';
import { extname, join, normalize, resolve } from 'node:path';
import { expect, test, type Page } from '@playwright/test';
import type { ActualMorphElement } from '../web/widget/element';
import { ARTIFACTS, watchProblems, widgetCanvasShare } from './helpers';

const ROOT = resolve(import.meta.dirname, '..');
const NODE = process.execPath;
const VITE = join(ROOT, 'node_modules/vite/bin/vite.js');
const TSC = join(ROOT, 'node_modules/typescript/bin/tsc');
const WEBPACK = join(ROOT, 'node_modules/webpack-cli/bin/cli.js');
const CSP =
  "default-src 'none'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self'; connect-src 'self'; style-src 'self'; img-src 'self' data:";
const MIME: Record<string, string> = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
};

let tmp = '';
let dir = '';
let server: Server | undefined;
let base = '';

function run(cmd: string, args: string[], cwd: string): string {
  return execFileSync(cmd, args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, NO_COLOR: '1' } });
}

/** A static file server with a strict CSP on every response: `/static/…` → the project, else → its dist/. */
function serve(root: string): Promise<Server> {
  const s = createServer((req, res) => {
    const url = new URL(req.url ?? '/', 'http://x');
    let path = decodeURIComponent(url.pathname);
    let from = join(root, 'dist');
    if (path.startsWith('/static/')) {
      from = root;
      path = path.slice('/static'.length);
    }
    if (path.endsWith('/')) path += 'index.html';
    const file = normalize(join(from, path));
    if (!file.startsWith(from) || !existsSync(file) || !statSync(file).isFile()) {
      res.writeHead(404, { 'content-type': 'text/plain', 'content-security-policy': CSP }).end('not found');
      return;
    }
    res.writeHead(200, { 'content-type': MIME[extname(file)] ?? 'application/octet-stream', 'content-security-policy': CSP });
    res.end(readFileSync(file));
  });
  return new Promise((r) => s.listen(0, '127.0.0.1', () => r(s)));
}

function freePort(): Promise<number> {
  return new Promise((ok) => {
    const s = createServer();
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address() as AddressInfo;
      s.close(() => ok(port));
    });
  });
}

async function expectSolvedAndPlaying(page: Page): Promise<void> {
  await page.waitForFunction(() => (document.querySelector('#el') as ActualMorphElement).path !== null, undefined, { timeout: 20_000 });
  expect(await page.evaluate(() => (document.querySelector('#el') as ActualMorphElement).nFrames)).toBe(65);
  await expect
    .poll(() =>
      page.evaluate(
        () =>
          new Promise<boolean>((r) => {
            const el = document.querySelector('#el') as ActualMorphElement;
            const a = el.frame;
            setTimeout(() => r(el.frame !== a), 400);
          }),
      ),
    )
    .toBe(true);
  // The bar covers a few per cent of the canvas (a blank or failed WebGL draw covers none).
  await expect.poll(() => widgetCanvasShare(page, 'el')).toBeGreaterThan(0.02);
}

test.describe('the packed npm package in a separate project', () => {
  test.describe.configure({ mode: 'serial' });

  test.beforeAll(async () => {
    test.setTimeout(120_000);
    tmp = mkdtempSync(join(tmpdir(), 'actual-morph-consumer-'));
    // The library and its tarball, as `npm run pack:lib` makes them.
    run(NODE, [VITE, 'build', '-c', 'vite.lib.config.ts', '--logLevel', 'warn'], ROOT);
    run(NODE, [VITE, 'build', '-c', 'vite.lib.config.ts', '--mode', 'shared-three', '--logLevel', 'warn'], ROOT);
    run(NODE, [TSC, '-p', 'packages/actual-morph/tsconfig.build.json'], ROOT);
    const packed = JSON.parse(run('npm', ['pack', './packages/actual-morph', '--pack-destination', tmp, '--json'], ROOT)) as {
      filename: string;
      files: { path: string }[];
    }[];
    const files = packed[0]!.files.map((f) => f.path);
    expect(files).toContain('dist/actual-morph.js');
    expect(files).toContain('dist/actual-morph.shared-three.js');
    expect(files).toContain('dist/types/widget/index.d.ts');
    expect(files.some((f) => /^dist\/assets\/worker-[\w-]+\.js$/.test(f))).toBe(true);
    expect(files.some((f) => /^dist\/assets\/morph_core_bg-[\w-]+\.wasm$/.test(f))).toBe(true);
    const tarball = join(tmp, packed[0]!.filename);

    // The user's project.
    const app = join(tmp, 'app');
    cpSync(join(ROOT, 'tests/consumer'), app, { recursive: true });
    mkdirSync(join(app, 'public'));
    cpSync(join(ROOT, 'web/demos/bar-arch.json'), join(app, 'public/bar.json'));
    cpSync(join(ROOT, 'web/demos/bar-arch.json'), join(app, 'bar.json'));
    writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'consumer', private: true, type: 'module' }, null, 2));
    // three.js too, for the page that brings its own (the shared-three entry's peer).
    run('npm', ['install', '--offline', '--no-audit', '--no-fund', tarball, join(ROOT, 'node_modules/three')], app);
    dir = app;
    server = await serve(dir);
    base = `http://127.0.0.1:${(server.address() as AddressInfo).port}`;
  });

  test.afterAll(async () => {
    server?.close();
    if (tmp.startsWith(join(tmpdir(), 'actual-morph-consumer-'))) rmSync(tmp, { recursive: true, force: true });
  });

  test('types: the user code type-checks against the shipped .d.ts', () => {
    run(NODE, [TSC, '-p', 'tsconfig.json'], dir);
  });

  test('Vite build with no config: worker and wasm emitted as files; solves and plays under a strict CSP', async ({ page }) => {
    expect(existsSync(join(dir, 'vite.config.js')) || existsSync(join(dir, 'vite.config.ts'))).toBe(false);
    run(NODE, [VITE, 'build', '--logLevel', 'warn'], dir);
    const assets = readdirSync(join(dir, 'dist/assets'));
    expect(assets.some((f) => /^worker-.*\.js$/.test(f))).toBe(true);
    expect(assets.some((f) => /\.wasm$/.test(f))).toBe(true);
    for (const f of assets.filter((f) => f.endsWith('.js')))
      expect(readFileSync(join(dir, 'dist/assets', f), 'utf8')).not.toContain('data:application/wasm');

    const problems = watchProblems(page);
    await page.goto(`${base}/`);
    await expectSolvedAndPlaying(page);
    // createMorph: solve() resolved with the path (even though src was still loading), seek(last) drew it.
    await expect(page.locator('body')).toHaveAttribute('data-api', '65', { timeout: 20_000 });
    await expect(page.locator('#api')).toHaveAttribute('data-frame', '64');
    await expect(page.locator('body')).toHaveAttribute('data-element', '65');
    await page.screenshot({ path: `${ARTIFACTS}/widget-consumer-vite.png` });
    expect(problems).toEqual([]);
  });

  test('webpack 5 with no package-specific config: worker chunk and wasm emitted; solves and plays under a strict CSP', async ({
    page,
  }) => {
    run(NODE, [WEBPACK, '--config', 'webpack.config.cjs', '--json', 'stats.json'], dir);
    const out = readdirSync(join(dir, 'dist-webpack'));
    expect(out.filter((f) => f.endsWith('.wasm'))).toHaveLength(1); // the page's and the worker's: one file
    expect(out.filter((f) => f.endsWith('.js')).length).toBeGreaterThanOrEqual(2); // main + the worker chunk
    const problems = watchProblems(page);
    await page.goto(`${base}/static/webpack.html`);
    await expectSolvedAndPlaying(page);
    await expect(page.locator('body')).toHaveAttribute('data-api', '65', { timeout: 20_000 });
    await page.screenshot({ path: `${ARTIFACTS}/widget-consumer-webpack.png` });

    // A page with its own three.js and `actual-morph/shared-three`: one copy of three.js in
    // its bundle (the widget imports the page's), and the widget draws with it.
    const stats = JSON.parse(readFileSync(join(dir, 'stats.json'), 'utf8')) as {
      modules: { name: string; chunks: (string | number)[]; modules?: { name: string }[] }[];
      chunks: { id: string | number; names: string[] }[];
    };
    const sharedChunk = stats.chunks.find((c) => c.names.includes('shared'))!.id;
    // Concatenated modules list their parts.
    const inShared = stats.modules
      .filter((m) => m.chunks.includes(sharedChunk))
      .flatMap((m) => [m.name, ...(m.modules ?? []).map((x) => x.name)]);
    expect(inShared.some((n) => n.endsWith('actual-morph/dist/actual-morph.shared-three.js'))).toBe(true);
    expect(inShared.some((n) => n.endsWith('actual-morph/dist/actual-morph.js'))).toBe(false);
    expect(inShared.filter((n) => /three\/build\/three\.core\.js/.test(n))).toHaveLength(1);
    await page.goto(`${base}/static/webpack-shared.html`);
    await expectSolvedAndPlaying(page);
    await expect(page.locator('body')).toHaveAttribute('data-api', '65', { timeout: 20_000 });
    await expect(page.locator('body')).toHaveAttribute('data-three', /^\d+$/);
    await page.screenshot({ path: `${ARTIFACTS}/widget-consumer-webpack-shared-three.png` });
    expect(problems).toEqual([]);
  });

  test('plain <script type="module"> from a static server, no build step', async ({ page }) => {
    const problems = watchProblems(page);
    await page.goto(`${base}/static/static.html`);
    await expectSolvedAndPlaying(page);
    await page.screenshot({ path: `${ARTIFACTS}/widget-consumer-static.png` });
    expect(problems).toEqual([]);
  });

  test('vite dev server (pre-bundled dependency) with no config', async ({ page }) => {
    test.setTimeout(60_000);
    const port = await freePort();
    const dev: ChildProcess = spawn(NODE, [VITE, '--host', '127.0.0.1', '--port', String(port), '--strictPort'], {
      cwd: dir,
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let out = '';
    dev.stdout!.on('data', (b: Buffer) => (out += b.toString()));
    dev.stderr!.on('data', (b: Buffer) => (out += b.toString()));
    try {
      const deadline = Date.now() + 20_000;
      for (;;) {
        if (dev.exitCode !== null) throw new Error(`vite dev exited with ${dev.exitCode}:\n${out}`);
        const status = await fetch(`http://127.0.0.1:${port}/`).then(
          (r) => r.status,
          () => 0,
        );
        if (status === 200) break;
        if (Date.now() > deadline) throw new Error(`vite dev did not answer on ${port}:\n${out}`);
        await new Promise((r) => setTimeout(r, 200));
      }
      const problems = watchProblems(page);
      await page.goto(`http://127.0.0.1:${port}/`);
      await expectSolvedAndPlaying(page);
      await expect(page.locator('body')).toHaveAttribute('data-api', '65', { timeout: 20_000 });
      expect(problems).toEqual([]);
    } finally {
      dev.kill();
    }
  });
});
