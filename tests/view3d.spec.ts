// The 3D page (web/view3d.html): the disk → vase and heads demos solved in the worker,
// playback, the silhouette of the last frame against the keys', compare, picking a quad on
// the two keys' surfaces and solving it, and clear errors for bad files.
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { ARTIFACTS, expectNoProblems, recordTiming, watchProblems } from './helpers';

const STRICT_CSP =
  "default-src 'none'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self'; connect-src 'self'; style-src 'self'; img-src 'self' data:";

async function solved3(page: Page, n = 1, timeout = 60_000): Promise<void> {
  await page.waitForFunction((n) => (window.__view3d?.solves ?? 0) >= n, n, { timeout });
}

async function frames(page: Page, k = 2): Promise<void> {
  await page.evaluate(
    (k) =>
      new Promise<void>((r) => {
        const step = (i: number) => (i <= 0 ? r() : requestAnimationFrame(() => step(i - 1)));
        step(k);
      }),
    k,
  );
}

/** Coverage mask of the main 3D canvas (alpha > 0 on a transparent clear), every 3rd pixel. */
async function mask(page: Page, sel = '#host-solve canvas'): Promise<{ w: number; h: number; on: number[] }> {
  await frames(page);
  return page.evaluate((sel) => {
    const c = document.querySelector<HTMLCanvasElement>(sel)!;
    const g = document.createElement('canvas');
    g.width = c.width;
    g.height = c.height;
    const ctx = g.getContext('2d')!;
    ctx.drawImage(c, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const on: number[] = [];
    const S = 3;
    const w = Math.floor(c.width / S);
    const h = Math.floor(c.height / S);
    for (let y = 0; y < h; y++) for (let x = 0; x < w; x++) if (d[4 * (y * S * c.width + x * S) + 3]! > 128) on.push(y * w + x);
    return { w, h, on };
  }, sel);
}

function iou(a: { on: number[] }, b: { on: number[] }): number {
  const A = new Set(a.on);
  let inter = 0;
  for (const i of b.on) if (A.has(i)) inter++;
  const uni = A.size + b.on.length - inter;
  return uni ? inter / uni : 0;
}

function bbox(m: { w: number; on: number[] }): { w: number; h: number } {
  let x0 = Infinity,
    x1 = -Infinity,
    y0 = Infinity,
    y1 = -Infinity;
  for (const i of m.on) {
    const x = i % m.w;
    const y = Math.floor(i / m.w);
    x0 = Math.min(x0, x);
    x1 = Math.max(x1, x);
    y0 = Math.min(y0, y);
    y1 = Math.max(y1, y);
  }
  return { w: x1 - x0 + 1, h: y1 - y0 + 1 };
}

test('disk → vase: solved in the worker, U shown, plays; the last frame looks like the vase, not the disk', async ({ page }) => {
  test.setTimeout(90_000);
  const problems = watchProblems(page);
  const worker = page.waitForEvent('worker');
  const t0 = Date.now();
  await page.goto('/view3d.html?demo=vase');
  await worker;
  await expect(page.locator('[data-demo=vase]')).toHaveAttribute('aria-pressed', 'true');
  // While it solves: a coarse ladder level's path plays (its own frame count), labelled.
  // The drawn frame must change under one and the same level, before the final result.
  // The state is read in the same tick as the condition: a later read can meet the next
  // level's preview before its first frame (and label) is drawn.
  const seen = await (
    await page.waitForFunction(
      () => {
        const d = window.__view3d;
        const p = d.preview;
        if (!p || p.cancelled || d.solves > 0 || p.nFrames >= 65) return false;
        const w = window as unknown as { __seen?: { steps: number; frame: number } };
        if (w.__seen?.steps !== p.steps) {
          w.__seen = { steps: p.steps, frame: d.frame };
          return false;
        }
        if (d.frame === w.__seen.frame) return false;
        return {
          solves: d.solves,
          preview: p,
          frame: d.frame,
          pill: document.querySelector('#loading-text')?.textContent ?? '',
          pillShown: !(document.querySelector<HTMLElement>('#loading')?.hidden ?? true),
          label: document.querySelector('#frame-label')?.textContent ?? '',
          playing: document.body.dataset.playing,
        };
      },
      null,
      { polling: 50, timeout: 40_000 },
    )
  ).jsonValue();
  if (!seen) throw new Error('waitForFunction resolved without the preview state');
  const during = seen;
  // A still of the preview's middle frame (paused, so the canvas has caught up), then play on.
  await page.locator('#play').click();
  await page.evaluate(() => {
    const s = document.querySelector<HTMLInputElement>('#scrub')!;
    s.value = String(Math.round(Number(s.max) / 2));
    s.dispatchEvent(new Event('input'));
  });
  await frames(page);
  await page.screenshot({ path: `${ARTIFACTS}/view3d-vase-preview.png` });
  // Play on, unless the final result has arrived meanwhile and started playing itself (a
  // click then would pause it): checked and clicked in one turn of the page.
  await page.evaluate(() => {
    if (document.body.dataset.playing !== 'true') document.querySelector<HTMLButtonElement>('#play')!.click();
  });
  recordTiming('view3d: vase preview seen (steps, frames, level)', [during.preview?.steps, during.preview?.nFrames, during.preview?.level]);
  expect(during.solves).toBe(0);
  const pv = during.preview!;
  expect(pv.nFrames).toBeLessThan(65);
  expect(pv.nFrames).toBe(pv.steps + 1); // two keys: steps + 1 frames
  expect(pv.level).toBeGreaterThanOrEqual(1);
  expect(pv.level).toBeLessThan(pv.nLevels);
  expect(pv.fine).toBe(true); // the detailed surface, rebuilt per frame
  expect(during.playing).toBe('true');
  expect(during.pillShown).toBe(true);
  expect(during.pill).toMatch(
    new RegExp(`^Preview: ladder level ${pv.level}/${pv.nLevels} \\(${pv.nFrames} frames, U = [0-9.e+-]+\\) — solving`),
  );
  expect(during.label).toMatch(new RegExp(`^\\d+ / ${pv.nFrames - 1}$`));
  await solved3(page);
  expect(await page.evaluate(() => window.__view3d.preview)).toBeNull();
  await expect(page.locator('#loading')).toBeHidden();
  const d = await page.evaluate(() => ({ ...window.__view3d }));
  expect(d.nFrames).toBe(65);
  await expect(page.locator('#frame-label')).toHaveText(/ \/ 64$/);
  recordTiming('view3d: vase solve (worker ms)', d.timings.solveWorkerMs);
  recordTiming('view3d: vase solve, request → final path on the page (ms)', d.timings.solveRoundTripMs);
  recordTiming('view3d: vase demo, page open → solved (ms)', Date.now() - t0);
  recordTiming('view3d: vase U (physics, linear blend)', [d.energy, d.linearEnergy]);
  expect(d.energy).not.toBeNull();
  expect(Number.isFinite(d.energy!)).toBe(true);
  expect(d.energy!).toBeGreaterThan(0);
  expect(d.invertedCount).toBe(0);
  expect(d.nFrames).toBeGreaterThan(2);
  // U is on the page, as the page formats it, and it is below the linear blend's.
  const shown = await page.locator('[data-metric="U, physics"]').textContent();
  expect(Number(shown)).toBeCloseTo(d.energy!, Math.max(0, 3 - Math.ceil(Math.log10(d.energy!))));
  expect(d.linearEnergy).not.toBeNull();
  expect(d.energy!).toBeLessThan(d.linearEnergy!);
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'ready');
  // Playing: the frame moves.
  await expect(page.locator('body')).toHaveAttribute('data-playing', 'true');
  const f0 = await page.evaluate(() => window.__view3d.frame);
  await page.waitForFunction((f0) => window.__view3d.frame !== f0, f0);
  // The last frame, without the mesh lines: its silhouette against each key's, same camera.
  await page.keyboard.press('End');
  await expect(page.locator('body')).toHaveAttribute('data-playing', 'false');
  await expect(page.locator('#frame-label')).toHaveText(`${d.nFrames - 1} / ${d.nFrames - 1}`);
  await page.screenshot({ path: `${ARTIFACTS}/view3d-vase-last.png` });
  await page.locator('#show-mesh').uncheck();
  const last = await mask(page);
  await page.evaluate(() => window.__view3d.showKey(1));
  const vase = await mask(page);
  await page.evaluate(() => window.__view3d.showKey(0));
  const disk = await mask(page);
  await page.evaluate(() => window.__view3d.showKey(null));
  expect(last.on.length).toBeGreaterThan(500);
  const toVase = iou(last, vase);
  const toDisk = iou(last, disk);
  const bl = bbox(last);
  const bv = bbox(vase);
  const bd = bbox(disk);
  recordTiming('view3d: last-frame silhouette IoU (vase, disk)', [toVase, toDisk]);
  expect(toVase).toBeGreaterThan(0.85);
  expect(toDisk).toBeLessThan(0.6);
  expect(toVase - toDisk).toBeGreaterThan(0.3);
  // Aspect (height / width of the silhouette's box) is the vase's, not the disk's.
  const asp = (b: { w: number; h: number }) => b.h / b.w;
  expect(Math.abs(asp(bl) - asp(bv))).toBeLessThan(0.1 * asp(bv));
  expect(Math.abs(asp(bl) - asp(bd))).toBeGreaterThan(0.3 * asp(bd));
  // A middle frame is neither key.
  await page.keyboard.press('Home');
  await page.locator('#show-mesh').check();
  for (let i = 0; i < 3; i++) await page.keyboard.press('ArrowRight');
  await expect(page.locator('#frame-label')).toHaveText(`3 / ${d.nFrames - 1}`);
  // Compare: physics and linear blend side by side, each with its U.
  await page.locator('[data-mode=compare]').click();
  await expect(page.locator('#view-linear')).toBeVisible();
  await expect(page.locator('#u-solve')).toContainText('U = ');
  await expect(page.locator('#u-linear')).toContainText('U = ');
  await page.evaluate((n) => {
    const s = document.querySelector<HTMLInputElement>('#scrub')!;
    s.value = String(Math.round(n / 2));
    s.dispatchEvent(new Event('input'));
  }, d.nFrames - 1);
  const lin = await mask(page, '#host-linear canvas');
  expect(lin.on.length).toBeGreaterThan(500);
  await page.screenshot({ path: `${ARTIFACTS}/view3d-vase-compare.png` });
  expectNoProblems(problems);
});

test('heads: the head pair solves in the worker with a finite U and no inverted element', async ({ page }) => {
  test.setTimeout(90_000);
  const problems = watchProblems(page);
  await page.goto('/view3d.html?demo=heads');
  await expect(page.locator('[data-demo=heads]')).toHaveAttribute('aria-pressed', 'true');
  await solved3(page, 1, 80_000);
  const d = await page.evaluate(() => ({ ...window.__view3d }));
  recordTiming('view3d: heads solve (worker ms)', d.timings.solveWorkerMs);
  recordTiming('view3d: heads solve, request → final path on the page (ms)', d.timings.solveRoundTripMs);
  recordTiming('view3d: heads U (physics, linear blend)', [d.energy, d.linearEnergy]);
  recordTiming('view3d: elevation maps, heads (ms)', d.timings.detailMs);
  expect(Number.isFinite(d.energy!)).toBe(true);
  expect(d.invertedCount).toBe(0);
  // The second head is turned by 70°: turning is nearly free, the linear blend's chord
  // is not.
  expect(d.energy!).toBeLessThan(0.2 * d.linearEnergy!);
  await page.keyboard.press('End');
  await page.screenshot({ path: `${ARTIFACTS}/view3d-heads-last.png` });
  // Half-way, the linear blend's head has shrunk; the least-energy one has not.
  await page.locator('[data-mode=compare]').click();
  await expect(page.locator('#view-linear')).toBeVisible();
  await page.evaluate((n) => {
    const s = document.querySelector<HTMLInputElement>('#scrub')!;
    s.value = String(Math.round(n / 2));
    s.dispatchEvent(new Event('input'));
  }, d.nFrames - 1);
  const phys = await mask(page, '#host-solve canvas');
  const lin = await mask(page, '#host-linear canvas');
  recordTiming('view3d: heads half-way silhouette pixels (physics, linear)', [phys.on.length, lin.on.length]);
  expect(phys.on.length).toBeGreaterThan(1.05 * lin.on.length);
  await page.screenshot({ path: `${ARTIFACTS}/view3d-heads-compare.png` });
  expectNoProblems(problems);
});

test('picking: four point pairs on the two surfaces make a quad; it is drawn and solves (under the app’s strict CSP)', async ({ page }) => {
  test.setTimeout(60_000);
  const problems = watchProblems(page);
  await page.route('**/*', async (route) => {
    try {
      const res = await route.fetch();
      await route.fulfill({ response: res, headers: { ...res.headers(), 'content-security-policy': STRICT_CSP } });
    } catch {
      // The page closed while this request was in flight.
    }
  });
  await page.addInitScript(() =>
    document.addEventListener('securitypolicyviolation', (e) => console.error(`CSP violation: ${e.violatedDirective} ${e.blockedURI}`)),
  );
  // Pick while the demo solves (its surfaces are what we pick on); the picked solve replaces it.
  await page.goto('/view3d.html?demo=vase');
  await page.locator('[data-mode=pick]').click();
  await expect(page.locator('#pick')).toBeVisible();
  await expect(page.locator('#pick-name-a')).toHaveText('vase-0.obj');
  await expect(page.locator('#pick-name-b')).toHaveText('vase-1.obj');
  const a = (await page.locator('#host-pick-a canvas').boundingBox())!;
  const b = (await page.locator('#host-pick-b canvas').boundingBox())!;
  // A square around each view's centre, clicked in the same order on both keys.
  const corners = [
    [-0.08, 0.06],
    [0.08, 0.06],
    [0.08, -0.05],
    [-0.08, -0.05],
  ] as const;
  const at = (r: typeof a, [dx, dy]: readonly [number, number]) => [r.x + r.width * (0.5 + dx), r.y + r.height * (0.5 - dy)] as const;
  const colourAt = (sel: string, x: number, y: number) =>
    page.evaluate(
      ([sel, x, y]) => {
        const c = document.querySelector<HTMLCanvasElement>(sel)!;
        const r = c.getBoundingClientRect();
        const g = document.createElement('canvas');
        g.width = c.width;
        g.height = c.height;
        const ctx = g.getContext('2d')!;
        ctx.drawImage(c, 0, 0);
        const px = ctx.getImageData(
          Math.round(((x - r.left) / r.width) * c.width),
          Math.round(((y - r.top) / r.height) * c.height),
          1,
          1,
        ).data;
        return [px[0]!, px[1]!, px[2]!, px[3]!];
      },
      [sel, x, y] as const,
    );
  const centreA = at(a, [0, 0.01]);
  const centreB = at(b, [0, 0.01]);
  await frames(page);
  const beforeA = await colourAt('#host-pick-a canvas', ...centreA);
  const beforeB = await colourAt('#host-pick-b canvas', ...centreB);
  for (const c of corners) {
    await page.mouse.click(...at(a, c));
    await page.mouse.click(...at(b, c));
  }
  const pick = await page.evaluate(() => window.__view3d.pick());
  expect(pick.nodes).toBe(4);
  expect(pick.quads).toHaveLength(1);
  expect([...pick.quads[0]!].sort()).toEqual([0, 1, 2, 3]);
  await expect(page.locator('#pick')).toHaveAttribute('data-quads', '1');
  await expect(page.locator('#pick-solve')).toBeEnabled();
  // The quad is drawn (translucent blue) over both surfaces at its centre.
  await frames(page);
  const afterA = await colourAt('#host-pick-a canvas', ...centreA);
  const afterB = await colourAt('#host-pick-b canvas', ...centreB);
  await page.screenshot({ path: `${ARTIFACTS}/view3d-pick.png` });
  const blue = (p: number[]) => p[2]! - p[0]!;
  expect(blue(afterA)).toBeGreaterThan(blue(beforeA) + 40);
  expect(blue(afterB)).toBeGreaterThan(blue(beforeB) + 40);
  // Saved as a 3D problem file.
  const dl = page.waitForEvent('download');
  await page.locator('#save').click();
  const file = JSON.parse(readFileSync((await (await dl).path())!, 'utf8')) as { dim: number; quads: number[][]; keys: number[][][] };
  expect(file.dim).toBe(3);
  expect(file.quads).toHaveLength(1);
  expect(file.keys.map((k) => k.length)).toEqual([4, 4]);
  // Solve the one-quad problem.
  await page.locator('#pick-solve').click();
  await solved3(page, 1);
  const d = await page.evaluate(() => ({ ...window.__view3d }));
  expect(d.nQuads).toBe(1);
  expect(d.nNodes).toBe(4);
  expect(Number.isFinite(d.energy!)).toBe(true);
  expect(d.invertedCount).toBe(0);
  await expect(page.locator('body')).toHaveAttribute('data-mode', 'view');
  expectNoProblems(problems);
});

test('errors: a bad problem file and a bad surface file are named; cancel stops a solve', async ({ page }) => {
  test.setTimeout(60_000);
  const problems = watchProblems(page);
  await page.goto('/view3d.html?demo=vase&steps=8');
  await solved3(page);
  await page.setInputFiles('#open-file', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"format": ') });
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'error');
  await expect(page.locator('#status')).toContainText('broken.json: not JSON');
  await expect(page.locator('#banner')).toContainText('broken.json');
  await page.setInputFiles('#open-file', [
    { name: 'a.obj', mimeType: 'text/plain', buffer: Buffer.from('v 0 0 0\nv 1 0 0\nf 1 2 7\n') },
    { name: 'b.obj', mimeType: 'text/plain', buffer: Buffer.from('v 0 0 0\n') },
  ]);
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'error');
  await expect(page.locator('#status')).toContainText('a.obj');
  expect((await page.evaluate(() => window.__view3d.error))?.code).toMatch(/surface/);
  const twoD = {
    format: 'actual-morph/problem',
    version: 1,
    quads: [[0, 1, 2, 3]],
    keys: [
      [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ],
      [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ],
    ],
  };
  await page.setInputFiles('#open-file', { name: 'flat.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(twoD)) });
  await expect(page.locator('#status')).toContainText('"dim": 3');
  const square = [
    [0, 0, 0],
    [1, 0, 0],
    [1, 1, 0],
    [0, 1, 0],
  ];
  const outOfRange = { format: 'actual-morph/problem', version: 1, dim: 3, quads: [[0, 1, 2, 9]], keys: [square, square] };
  await page.setInputFiles('#open-file', {
    name: 'range.json',
    mimeType: 'application/json',
    buffer: Buffer.from(JSON.stringify(outOfRange)),
  });
  await expect(page.locator('#status')).toContainText('range.json: quad 0 refers to node 9');
  // A solve the core rejects: its message and code.
  const bad = {
    format: 'actual-morph/problem',
    version: 1,
    dim: 3,
    quads: [[0, 1, 2, 3]],
    keys: [square, square],
    material: { young: 1, poisson: 0.7 },
  };
  await page.setInputFiles('#open-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'error');
  await expect(page.locator('#status')).toContainText('The solve failed');
  const err = await page.evaluate(() => window.__view3d.error);
  expect(err?.code).toBe('bad-material');
  // Cancel: the vase reloaded (its demo click solves at the URL's 8 steps, whatever the
  // select says: let it finish), then a 64-step solve cancelled at once. Only 64 steps run
  // long enough: at 8 or 32 the solve could end before the click, which also waits for the
  // page thread (busy with the elevation maps after a load), and then waited for a Cancel
  // that stayed disabled.
  await page.locator('[data-demo=vase]').click();
  await solved3(page, 2);
  await page.locator('#steps').selectOption('64');
  await expect(page.locator('#cancel')).toBeEnabled();
  await page.locator('#cancel').click();
  await expect(page.locator('#status')).toHaveText(/^Cancelled\./);
  await expect(page.locator('#solve')).toBeEnabled();
  // Cancel after a ladder level has come: its coarse path stays, said to be unfinished
  // (64 steps again: the finer levels take long enough to cancel in between).
  await page.locator('#solve').click();
  await page.waitForFunction(() => (window.__view3d.preview?.nFrames ?? 0) > 0, null, { timeout: 30_000 });
  await page.locator('#cancel').click();
  await expect(page.locator('#status')).toContainText('Cancelled. Shown: the unfinished coarse path of ladder level');
  const kept = await page.evaluate(() => window.__view3d.preview);
  expect(kept?.cancelled).toBe(true);
  expect(kept!.nFrames).toBeLessThan(65);
  await expect(page.locator('#frame-label')).toHaveText(new RegExp(` / ${kept!.nFrames - 1}$`));
  expect(await page.evaluate(() => window.__view3d.solves)).toBe(2);
  await page.locator('#steps').selectOption('8');
  await solved3(page, 3);
  expect(await page.evaluate(() => window.__view3d.preview)).toBeNull();
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'ready');
  expectNoProblems(problems);
});

test('a smaller step count starts from the solved path: one Newton level, the ladder’s optimum', async ({ page }) => {
  test.setTimeout(90_000);
  const problems = watchProblems(page);
  await page.goto('/view3d.html?demo=vase&steps=8');
  await solved3(page);
  const ladder = await page.evaluate(() => ({
    energy: window.__view3d.energy!,
    init: window.__view3d.init,
    ms: window.__view3d.timings.solveWorkerMs,
  }));
  expect(ladder.init).toBe('linear');
  await page.goto('/view3d.html?demo=vase&steps=16');
  await solved3(page);
  await page.locator('#steps').selectOption('8');
  await solved3(page, 2);
  const warm = await page.evaluate(() => ({
    energy: window.__view3d.energy!,
    init: window.__view3d.init,
    nFrames: window.__view3d.nFrames,
    ms: window.__view3d.timings.solveWorkerMs,
  }));
  recordTiming('view3d: vase at 8 steps, worker ms: ladder vs warm start from the 16-step path', [ladder.ms, warm.ms]);
  expect(warm.init).toBe('given');
  expect(warm.nFrames).toBe(9);
  expect(Math.abs(warm.energy - ladder.energy) / ladder.energy).toBeLessThan(1e-6);
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'ready');
  expectNoProblems(problems);
});

test('hostile surface files: parsed in the worker, named errors, the page never freezes', async ({ page }) => {
  test.setTimeout(60_000);
  await page.goto('/view3d.html?demo=vase&steps=8');
  await solved3(page);
  const corpus = new URL('../crates/morph-core/tests/corpus/', import.meta.url);
  const file = (name: string) => ({ name, mimeType: 'application/octet-stream', buffer: readFileSync(new URL(name, corpus)) });
  // 20 M vertices declared without data, in 8 primitives (it exhausted the page's memory).
  await page.setInputFiles('#open-file', [file('gltf-bomb-8prims.gltf'), file('gltf-bomb-1prims.gltf')]);
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'error');
  await expect(page.locator('#status')).toContainText('gltf-bomb-1prims.gltf');
  expect((await page.evaluate(() => window.__view3d.error))?.code).toBe('unsupported-surface');
  // 13 elements of 50 M empty items (2 s at 1 KB before): read at once; the main thread
  // answers throughout (the parser runs in the worker).
  const t0 = Date.now();
  await page.setInputFiles('#open-file', [file('ply-empty-elements-hang.ply'), file('ply-empty-elements-hang.ply')]);
  const lag = await page.evaluate(
    () =>
      new Promise<number>((ok) => {
        const t = performance.now();
        setTimeout(() => ok(performance.now() - t), 0);
      }),
  );
  expect(lag).toBeLessThan(500);
  await expect(page.locator('#status')).not.toHaveAttribute('data-state', 'loading');
  expect(Date.now() - t0).toBeLessThan(10_000);
});
