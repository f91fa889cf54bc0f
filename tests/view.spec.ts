// The main view, playback, demos and compare, on the real app in headless Chromium.
import { expect, test } from '@playwright/test';
import { ARTIFACTS, caseFile, expectNoProblems, openApp, pixelAt, recordTiming, seek, solved, watchProblems } from './helpers';

const bar = caseFile('bar-arch');
// The bar is 8 nodes long × 3 wide; its centre line is the middle row (y = 0 in key 0).
const centre = bar.keys[0]!.map((p, i) => ({ i, x: p[0], y: p[1] }))
  .filter((p) => Math.abs(p.y) < 1e-12)
  .sort((a, b) => a.x - b.x)
  .map((p) => p.i);

test('the bar demo opens solved and playing; every drawn frame keeps the bar length within 2 %', async ({ page }) => {
  const problems = watchProblems(page);
  const worker = page.waitForEvent('worker');
  await openApp(page);
  await worker;
  expect(centre).toHaveLength(8);
  await expect(page.locator('body')).toHaveAttribute('data-playing', 'true');
  await expect(page.locator('[data-demo=bar-arch]')).toHaveAttribute('aria-pressed', 'true');
  const path = await page.evaluate(() => {
    const r = window.__morph.result!;
    return { frames: [...r.frames], nFrames: r.nFrames, nNodes: r.nNodes, drawn: window.__morph.drawn };
  });
  expect(path.nFrames).toBe(65);
  expect(path.nNodes).toBe(24);
  expect(path.drawn).toBeGreaterThan(0);
  const len = (f: number) => {
    const o = f * path.nNodes * 2;
    let L = 0;
    for (let k = 1; k < centre.length; k++) {
      const a = centre[k - 1]!;
      const b = centre[k]!;
      L += Math.hypot(path.frames[o + 2 * b]! - path.frames[o + 2 * a]!, path.frames[o + 2 * b + 1]! - path.frames[o + 2 * a + 1]!);
    }
    return L;
  };
  const L0 = len(0);
  expect(L0).toBeCloseTo(7, 9);
  let worst = 0;
  for (let f = 0; f < path.nFrames; f++) worst = Math.max(worst, Math.abs(len(f) / L0 - 1));
  expect(worst).toBeLessThan(0.02);
  // The last frame is the arch (key B).
  const last = (path.nFrames - 1) * path.nNodes * 2;
  for (let n = 0; n < path.nNodes; n++) {
    expect(path.frames[last + 2 * n]!).toBeCloseTo(bar.keys[1]![n]![0], 6);
    expect(path.frames[last + 2 * n + 1]!).toBeCloseTo(bar.keys[1]![n]![1], 6);
  }
  // Frames that were actually drawn: pause, show the middle frame, check it is that frame.
  await page.keyboard.press('Space');
  await expect(page.locator('body')).toHaveAttribute('data-playing', 'false');
  await seek(page, 32);
  await expect(page.locator('#frame-label')).toHaveText('32 / 64');
  await page.screenshot({ path: `${ARTIFACTS}/bar-arch.png` });
  await page.keyboard.press('ArrowRight');
  await expect(page.locator('#frame-label')).toHaveText('33 / 64');
  await page.keyboard.press('ArrowLeft');
  await page.keyboard.press('ArrowLeft');
  await expect(page.locator('#frame-label')).toHaveText('31 / 64');
  // Ping-pong: after the last frame it plays backwards.
  await page.selectOption('#loop', 'pingpong');
  await page.selectOption('#speed', '4');
  await page.keyboard.press('Space');
  await page.waitForFunction(() => window.__morph.frame >= 60);
  await page.evaluate(() => (window.__morph.drawnFrames = []));
  await page.waitForFunction(() => window.__morph.frame <= 40);
  const back = await page.evaluate(() => window.__morph.drawnFrames);
  expect(back[back.length - 1]!).toBeLessThan(back[0]!);
  expectNoProblems(problems);
});

test('pixels: the colour bands follow the material (first band red, last violet, at any frame)', async ({ page }) => {
  await openApp(page);
  await page.keyboard.press('Space');
  await page.locator('#wireframe').uncheck();
  for (const f of [0, 40]) {
    await seek(page, f);
    // Source-key points in the first and the last of the 10 bands along the bar, off the centre line.
    const probes = await page.evaluate(
      ({ f, quads }) => {
        const m = window.__morph;
        const r = m.result!;
        const o = f * r.nNodes * 2;
        // Bilinear point (ξ, η) of a quad in frame f.
        const at = (q: number[], xi: number, eta: number): [number, number] => {
          const N = [(1 - xi) * (1 - eta), (1 + xi) * (1 - eta), (1 + xi) * (1 + eta), (1 - xi) * (1 + eta)].map((v) => v / 4);
          let x = 0;
          let y = 0;
          q.forEach((n, a) => {
            x += N[a]! * r.frames[o + 2 * n]!;
            y += N[a]! * r.frames[o + 2 * n + 1]!;
          });
          return [x, y];
        };
        // Quad 1 = [1,4,5,2] spans x ∈ [0,1], y ∈ [0,0.5] in key 0; ξ runs along the bar.
        // Its ξ = −0.6 is x = 0.2 (first band, 0–0.7); quad 13 = [19,22,23,20] at ξ = 0.6 is x = 6.8 (last band).
        return { first: m.pageXY(...at(quads[1]!, -0.6, 0.2)), last: m.pageXY(...at(quads[13]!, 0.6, 0.2)) };
      },
      { f, quads: bar.quads },
    );
    const red = await pixelAt(page, ...probes.first);
    const violet = await pixelAt(page, ...probes.last);
    // #d7263d and #a33ab8.
    expect(red[0], `frame ${f} first band ${red}`).toBeGreaterThan(180);
    expect(red[1]).toBeLessThan(80);
    expect(red[2]).toBeLessThan(100);
    expect(violet[2], `frame ${f} last band ${violet}`).toBeGreaterThan(150);
    expect(violet[1]).toBeLessThan(90);
    expect(violet[0]).toBeGreaterThan(120);
  }
  // Background stays the paper colour far from the body.
  const box = (await page.locator('#morph-view canvas.view-canvas').boundingBox())!;
  const bg = await pixelAt(page, box.x + box.width - 5, box.y + 5);
  expect(bg[0]).toBeGreaterThan(240);
  // The onion skin of every 8th frame, as in the paper's figures.
  await page.selectOption('#onion', '8');
  await page.locator('#wireframe').check();
  await seek(page, 40);
  await page.screenshot({ path: `${ARTIFACTS}/bar-onion.png` });
});

test('the gymnast plays through its three keys; time from click to first frame', async ({ page }) => {
  const problems = watchProblems(page);
  await openApp(page);
  const gym = caseFile('gymnast-abc');
  await page.click('[data-demo=gymnast-abc]');
  await solved(page, 2);
  await page.waitForFunction(() => window.__morph.timings.demoSolvedDraw !== undefined);
  const t = await page.evaluate(() => window.__morph.timings);
  recordTiming('gymnast click → first frame drawn, the ARAP preview (ms)', Math.round(t.demoFirstDraw!));
  recordTiming('gymnast click → least-energy path drawn (ms)', Math.round(t.demoSolvedDraw!));
  expect(t.demoFirstDraw!).toBeLessThanOrEqual(t.demoSolvedDraw!);
  recordTiming('gymnast solve, worker (ms)', Math.round(t.lastWorkerMs!));
  const path = await page.evaluate(() => {
    const r = window.__morph.result!;
    return { frames: [...r.frames], nFrames: r.nFrames, nNodes: r.nNodes };
  });
  expect(path.nFrames).toBe(129);
  // The keys are frames 0, 64 and 128.
  gym.keys.forEach((key, k) => {
    const o = k * 64 * path.nNodes * 2;
    key.forEach(([x, y], n) => {
      expect(path.frames[o + 2 * n]!).toBeCloseTo(x, 6);
      expect(path.frames[o + 2 * n + 1]!).toBeCloseTo(y, 6);
    });
  });
  // Play from the start and watch the drawn frames pass every key.
  await page.selectOption('#speed', '2');
  await page.selectOption('#loop', 'once');
  await page.keyboard.press('Home');
  await page.waitForFunction(() => window.__morph.frame === 0);
  await page.evaluate(() => (window.__morph.drawnFrames = []));
  await page.keyboard.press('Space');
  await page.waitForFunction(() => window.__morph.frame === 128, null, { timeout: 10_000 });
  const drawn = await page.evaluate(() => window.__morph.drawnFrames);
  // (rAF in headless Chromium may skip a frame or two.)
  expect(drawn[0]!).toBeLessThanOrEqual(3);
  expect(drawn.some((f) => f >= 60 && f <= 68)).toBe(true);
  expect(drawn).toContain(128);
  // Monotone playback (“once” mode).
  for (let i = 1; i < drawn.length; i++) expect(drawn[i]!).toBeGreaterThanOrEqual(drawn[i - 1]!);
  await expect(page.locator('#frame-label')).toHaveText('128 / 128 · key C');
  await seek(page, 64);
  await expect(page.locator('#frame-label')).toHaveText('64 / 128 · key B');
  await page.screenshot({ path: `${ARTIFACTS}/gymnast-key-b.png` });
  await page.selectOption('#colour', 'energy');
  await seek(page, 96);
  await expect(page.locator('#legend')).toBeVisible();
  await page.screenshot({ path: `${ARTIFACTS}/gymnast-energy.png` });
  expectNoProblems(problems);
});

test('compare: physics, linear blend and ARAP side by side, with energy and worst area change', async ({ page }) => {
  await openApp(page);
  await page.click('[data-demo=bar-rot180]');
  await solved(page, 2);
  await page.click('[data-mode=compare]');
  await expect(page.locator('body')).toHaveAttribute('data-compare', 'ready');
  const caps = page.locator('#compare figure:not([hidden]) figcaption');
  await expect(caps).toHaveCount(3);
  const phys = Number(await caps.nth(0).getAttribute('data-energy'));
  const lin = Number(await caps.nth(1).getAttribute('data-energy'));
  const arap = Number(await caps.nth(2).getAttribute('data-energy'));
  expect(phys).toBeGreaterThan(0);
  expect(phys).toBeLessThanOrEqual(arap * (1 + 1e-9));
  // The linear blend of a half turn passes through a point: infinite energy.
  expect(lin === Infinity || lin > 100 * phys).toBe(true);
  await expect(caps.nth(1)).toContainText('∞');
  await expect(caps.nth(0)).toContainText('worst area change');
  // The core's note: the linear start collapsed, so it started from ARAP.
  await expect(page.locator('#notes')).toContainText('ARAP');
  await seek(page, 32);
  await page.screenshot({ path: `${ARTIFACTS}/compare-rot180.png` });
  await page.click('[data-demo=bar-arch]');
  await solved(page, 3);
  await expect(page.locator('body')).toHaveAttribute('data-compare', 'ready');
  await page.waitForFunction(
    () => Number(document.querySelector('#compare figcaption[data-kind=linear]')?.getAttribute('data-energy')) < 10,
  );
  await seek(page, 32);
  await page.screenshot({ path: `${ARTIFACTS}/compare-arch.png` });
});

test('a slow gradient solve shows ladder progress and can be cancelled; the path stays', async ({ page }) => {
  await openApp(page);
  const before = await page.evaluate(() => [...window.__morph.result!.frames]);
  await page.selectOption('#method', 'gradient');
  await expect(page.locator('#status')).toHaveAttribute('data-state', 'solving');
  await expect(page.locator('#status')).toContainText('iteration', { timeout: 10_000 });
  await expect(page.locator('#ladder .active')).toHaveCount(1);
  await page.screenshot({ path: `${ARTIFACTS}/progress.png` });
  await page.click('#cancel');
  await expect(page.locator('#status')).toContainText('cancelled');
  expect(await page.evaluate(() => window.__morph.workerStarts())).toBe(2);
  expect(await page.evaluate(() => [...window.__morph.result!.frames])).toEqual(before);
  // The fresh worker solves again.
  await page.selectOption('#method', 'newton');
  await solved(page, 2);
  // A worker that crashes is restarted; the project and the path stay.
  await page.evaluate(() => window.__morph.crashWorker());
  await expect(page.locator('#banner')).toContainText('restarted');
  expect(await page.evaluate(() => window.__morph.workerStarts())).toBe(3);
  await page.click('#solve');
  await solved(page, 3);
});
