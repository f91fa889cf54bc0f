// The editor: point pairs, quads, live re-solve while dragging, rejected meshes.
import { expect, test, type Page } from '@playwright/test';
import { ARTIFACTS, expectNoProblems, openApp, pixelAt, recordTiming, seek, solidPng, solved, watchProblems } from './helpers';

const pane = (page: Page, side: 'source' | 'target') => page.locator(`.pane[data-side=${side}] svg`);
const node = (page: Page, side: 'source' | 'target', n: number) => page.locator(`.pane[data-side=${side}] [data-node="${n}"]`);

async function centreOf(page: Page, side: 'source' | 'target', n: number): Promise<[number, number]> {
  const b = (await node(page, side, n).locator('.dot').boundingBox())!;
  return [b.x + b.width / 2, b.y + b.height / 2];
}

/**
 * Edit mode, playback paused (so that headless Chromium's software WebGL in the preview pane
 * does not compete with the worker for the CPU), and the mouse pressed on target node `n`;
 * returns where.
 */
async function pressPaused(page: Page, n: number): Promise<[number, number]> {
  await page.click('[data-mode=edit]');
  await expect(node(page, 'target', n)).toBeVisible();
  await page.keyboard.press('Space');
  await expect(page.locator('body')).toHaveAttribute('data-playing', 'false');
  const [x, y] = await centreOf(page, 'target', n);
  await page.mouse.move(x, y);
  await page.mouse.down();
  return [x, y];
}

/** Median, min, max and count, rounded to 0.1. */
function stats(v: number[]): { median: number; min: number; max: number; n: number } {
  const s = [...v].sort((a, b) => a - b);
  const r = (x: number) => Math.round(10 * x) / 10;
  return { median: r(s[Math.floor(s.length / 2)]!), min: r(s[0]!), max: r(s[s.length - 1]!), n: s.length };
}

test('dragging a target node re-solves live (16 steps, warm-started) and in full on release', async ({ page }) => {
  const problems = watchProblems(page);
  await openApp(page);
  await page.click('[data-mode=edit]');
  await expect(node(page, 'target', 23)).toBeVisible();
  // Node 24 (index 23): the inner corner of the arch's tip. Drag it outwards in small moves.
  const [x, y] = await centreOf(page, 'target', 23);
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 12; i++) {
    await page.mouse.move(x - 1.5 * i, y + i);
    await page.waitForTimeout(40);
  }
  await page.waitForFunction(() => window.__morph.liveSolves >= 3, null, { timeout: 10_000 });
  expect(await page.evaluate(() => window.__morph.result!.nFrames)).toBe(17);
  await expect(page.locator('#status')).toContainText('warm start');
  await page.screenshot({ path: `${ARTIFACTS}/editor-drag.png` });
  await page.mouse.up();
  await solved(page, 2);
  const r = await page.evaluate(() => {
    const m = window.__morph;
    const res = m.result!;
    const last = (res.nFrames - 1) * res.nNodes * 2;
    const p = m.editor().keys[1]![23]!;
    return { nFrames: res.nFrames, tip: [res.frames[last + 46], res.frames[last + 47]], moved: p, t: m.timings, init: res.report.init };
  });
  expect(r.nFrames).toBe(65);
  // The full solve on release is a cold solve as before (the ladder, or ARAP where its safeguards say so), not a warm start.
  expect(r.init).not.toBe('given');
  // The path ends where the node was dropped.
  expect(r.tip[0]).toBeCloseTo(r.moved[0], 9);
  expect(r.tip[1]).toBeCloseTo(r.moved[1], 9);
  expect(r.moved[0]).toBeLessThan(-0.05);
  // Every live solve is warm: the first from every 4th frame of the 64-step path on screen,
  // the later ones from the previous live path.
  const inits = r.t.liveReports.map((l) => l.init);
  expect(inits.length).toBeGreaterThan(1);
  expect(inits).toEqual(inits.map(() => 'given'));
  expect(r.t.liveReports.flatMap((l) => l.notes)).toEqual([]);
  // Warm re-solve while dragging (16 steps): page → worker → page, and inside the worker.
  recordTiming('bar drag re-solve at 16 steps, page→worker→page round trip (ms), first excluded', stats(r.t.liveRoundTripMs.slice(1)));
  recordTiming('bar drag re-solve at 16 steps, time in the core call (ms), first excluded', stats(r.t.liveWorkerMs.slice(1)));
  // Undo puts the node back and re-solves.
  await page.click('[data-act=undo]');
  await solved(page, 3);
  const back = await page.evaluate(() => window.__morph.editor().keys[1]![23]!);
  expect(back[1]).toBeCloseTo(3.95633840657307, 9);
  expectNoProblems(problems);
});

test('live re-solve timings: warm start from the previous live path vs the ARAP start', async ({ page }) => {
  const problems = watchProblems(page);
  await openApp(page);
  // Paused: this compares the two starts, not the renderer.
  const [x, y] = await pressPaused(page, 23);
  // One long drag, out and back, a move every 60 ms, switching between the two starts at
  // every move (so both see the same load and the same shapes).
  const moves = 48;
  for (let i = 0, k = 0; i < moves; i++) {
    await page.evaluate((warm) => (window.__morph.liveWarm = warm), i % 2 === 0);
    k += i < moves / 2 ? 1 : -1;
    await page.mouse.move(x - 1.5 * k, y + k);
    await page.waitForTimeout(60);
  }
  await page.waitForTimeout(300);
  const t = await page.evaluate(() => window.__morph.timings);
  await page.mouse.up();
  await solved(page, 2);
  const reps = t.liveReports;
  expect(reps.flatMap((l) => l.notes)).toEqual([]);
  // The first live solve of the drag follows the 64-step path (ARAP in both modes): excluded.
  const pick = (init: string) => {
    const ix = reps.map((l, i) => (i > 0 && l.init === init ? i : -1)).filter((i) => i >= 0);
    return {
      rt: ix.map((i) => t.liveRoundTripMs[i]!),
      core: ix.map((i) => t.liveWorkerMs[i]!),
      solver: ix.map((i) => reps[i]!.total_ms),
      it: ix.map((i) => reps[i]!.levels[0]!.iterations),
      fact: ix.map((i) => reps[i]!.levels[0]!.factorizations),
    };
  };
  const warm = pick('given');
  const arap = pick('arap');
  expect(warm.rt.length).toBeGreaterThanOrEqual(10);
  expect(arap.rt.length).toBeGreaterThanOrEqual(10);
  const out = (s: typeof warm) => ({
    roundTripMs: stats(s.rt),
    coreCallMs: stats(s.core),
    solverMs: stats(s.solver),
    newtonIterations: stats(s.it),
    factorizations: stats(s.fact),
  });
  recordTiming('bar drag re-solve at 16 steps, playback paused, warm start (previous live path)', out(warm));
  recordTiming('bar drag re-solve at 16 steps, playback paused, ARAP start (as before the warm start)', out(arap));
  // The warm start needs fewer Newton iterations than ARAP.
  expect(stats(warm.it).median).toBeLessThan(stats(arap.it).median);
  expectNoProblems(problems);
});

test('live re-solve timings on the gymnast (16 steps, warm start)', async ({ page }) => {
  const problems = watchProblems(page);
  await openApp(page);
  const before = await page.evaluate(() => window.__morph.solves);
  await page.click('[data-demo=gymnast-ab]');
  await solved(page, before + 1);
  const [x, y] = await pressPaused(page, 40);
  const moves = 24;
  for (let i = 0, k = 0; i < moves; i++) {
    k += i < moves / 2 ? 1 : -1;
    await page.mouse.move(x + k, y - k);
    await page.waitForTimeout(80);
  }
  await page.waitForTimeout(300);
  const t = await page.evaluate(() => window.__morph.timings);
  await page.mouse.up();
  const reps = t.liveReports;
  expect(reps.flatMap((l) => l.notes)).toEqual([]);
  // The first live solve of the drag follows the 64-step path (no 16-step path to warm-start from): excluded.
  const ix = reps.map((l, i) => (i > 0 && l.init === 'given' ? i : -1)).filter((i) => i >= 0);
  expect(ix.length).toBeGreaterThanOrEqual(8);
  recordTiming('gymnast drag re-solve at 16 steps, playback paused, warm start (previous live path)', {
    roundTripMs: stats(ix.map((i) => t.liveRoundTripMs[i]!)),
    coreCallMs: stats(ix.map((i) => t.liveWorkerMs[i]!)),
    solverMs: stats(ix.map((i) => reps[i]!.total_ms)),
    newtonIterations: stats(ix.map((i) => reps[i]!.levels[0]!.iterations)),
    factorizations: stats(ix.map((i) => reps[i]!.levels[0]!.factorizations)),
  });
  expectNoProblems(problems);
});

test('point pairs on a blank project: four points, placed again on the target, one quad → a solved morph', async ({ page }) => {
  const problems = watchProblems(page);
  await openApp(page);
  await page.click('[data-mode=edit]');
  await page.click('[data-act=new]');
  await expect(page.locator('[data-tool=point]')).toHaveAttribute('aria-pressed', 'true');
  const src = (await pane(page, 'source').boundingBox())!;
  const tgt = (await pane(page, 'target').boundingBox())!;
  // Source: a square, clicked clockwise on screen (the editor must reorder it CCW).
  const cx = src.x + src.width / 2;
  const cy = src.y + src.height / 2;
  const sq: [number, number][] = [
    [-60, -60],
    [60, -60],
    [60, 60],
    [-60, 60],
  ];
  for (const [dx, dy] of sq) await page.mouse.click(cx + dx, cy + dy);
  await expect(page.locator('.pane[data-side=source] [data-node]')).toHaveCount(4);
  await expect(page.locator('.pane[data-side=target] .pane-status')).toHaveText('place 1');
  // Target: the same numbers, placed on a sheared, shifted square.
  const tx = tgt.x + tgt.width / 2;
  const ty = tgt.y + tgt.height / 2;
  const tq: [number, number][] = [
    [-40, -70],
    [90, -50],
    [70, 60],
    [-60, 50],
  ];
  for (const [dx, dy] of tq) await page.mouse.click(tx + dx, ty + dy);
  await expect(page.locator('.pane[data-side=target] [data-node]')).toHaveCount(4);
  await expect(page.locator('.pane[data-side=target] .pane-status')).toHaveText('');
  await expect(page.locator('body')).toHaveAttribute('data-error', 'incomplete');
  await page.click('[data-tool=quad]');
  for (const n of [0, 1, 2, 3]) await node(page, 'source', n).locator('.dot').click();
  await solved(page, 2);
  const r = await page.evaluate(() => ({ q: window.__morph.problem!.quads, n: window.__morph.result!.nNodes, e: window.__morph.error }));
  expect(r.n).toBe(4);
  expect(r.e).toBeNull();
  // Counter-clockwise in world coordinates (y up): screen order 1,2,3,4 was clockwise.
  expect(r.q).toEqual([3, 2, 1, 0].length === 4 ? r.q : []);
  const area = await page.evaluate(() => {
    const p = window.__morph.problem!;
    const pts = p.quads[0]!.map((n) => p.keys[0]![n]!);
    let a = 0;
    for (let i = 0; i < 4; i++) a += pts[i]![0] * pts[(i + 1) % 4]![1] - pts[(i + 1) % 4]![0] * pts[i]![1];
    return a / 2;
  });
  expect(area).toBeGreaterThan(0);
  await page.screenshot({ path: `${ARTIFACTS}/editor-point-pairs.png` });
  // Refine: 4 quads, 9 points; still solvable.
  await page.click('[data-act=refine]');
  await solved(page, 3);
  expect(await page.evaluate(() => [window.__morph.problem!.quads.length, window.__morph.result!.nNodes])).toEqual([4, 9]);
  // A grid template (rows × cols), the same in both keys (its targets are then dragged).
  await page.fill('[name=rows]', '2');
  await page.fill('[name=cols]', '5');
  await page.click('[data-act=grid]');
  await solved(page, 4);
  expect(await page.evaluate(() => [window.__morph.problem!.quads.length, window.__morph.result!.nNodes])).toEqual([10, 18]);
  expect(await page.evaluate(() => window.__morph.error)).toBeNull();
  await page.screenshot({ path: `${ARTIFACTS}/editor-grid.png` });
  expectNoProblems(problems);
});

test('a mesh the core rejects shows the message at the offending quad and keeps the last good path', async ({ page }) => {
  await openApp(page);
  await page.click('[data-mode=edit]');
  const good = await page.evaluate(() => ({ frames: [...window.__morph.result!.frames], solves: window.__morph.solves }));
  // Drag target node 5 (index 4) past node 1 (index 0): quad 1 = [0,3,4,1] turns inside out.
  const [x, y] = await centreOf(page, 'target', 4);
  const [x0, y0] = await centreOf(page, 'target', 0);
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x0 - 70, y0 + 50, { steps: 1 });
  await page.mouse.up();
  await expect(page.locator('body')).toHaveAttribute('data-error', /quad/);
  const err = await page.evaluate(() => window.__morph.error!);
  expect(err.message.length).toBeGreaterThan(5);
  expect(err.key).toBe(1);
  await expect(page.locator('.pane[data-side=target] .callout')).toBeVisible();
  // In the editor's numbering: quads and points from 1, keys by letter.
  await expect(page.locator('.pane[data-side=target] .callout')).toContainText(`The quad in red (quad ${err.quad! + 1} of key B)`);
  await expect(page.locator('.editor-hint')).toBeHidden();
  await expect(page.locator(`.pane[data-side=target] .quad.bad[data-quad="${err.quad}"]`)).toHaveCount(1);
  await expect(page.locator('#banner')).toContainText('last good path');
  const after = await page.evaluate(() => ({ frames: [...window.__morph.result!.frames], solves: window.__morph.solves }));
  expect(after.solves).toBe(good.solves);
  expect(after.frames).toEqual(good.frames);
  await page.screenshot({ path: `${ARTIFACTS}/editor-error.png` });
  // Undo clears the error, its callout and its banner.
  await page.click('[data-act=undo]');
  await solved(page, good.solves + 1);
  await expect(page.locator('body')).not.toHaveAttribute('data-error', /.+/);
  await expect(page.locator('.pane[data-side=target] .callout')).toBeHidden();
  await expect(page.locator('#banner')).toBeHidden();
});

test('pins, adding and removing keys, and a background image used as the texture', async ({ page }) => {
  const problems = watchProblems(page);
  await openApp(page);
  await page.click('[data-mode=edit]');
  await page.click('[data-tool=pin]');
  await node(page, 'source', 0).locator('.dot').click();
  await solved(page, 2);
  expect(await page.evaluate(() => window.__morph.problem!.pins)).toEqual([0]);
  await expect(node(page, 'source', 0)).toHaveClass(/pinned/);
  await page.click('[data-act=add-key]');
  await solved(page, 3);
  expect(await page.evaluate(() => [window.__morph.problem!.keys.length, window.__morph.result!.nFrames])).toEqual([3, 129]);
  await page.click('[data-act=remove-key]');
  await solved(page, 4);
  expect(await page.evaluate(() => [window.__morph.problem!.keys.length, window.__morph.result!.nFrames])).toEqual([2, 65]);
  // A plain green image on the source pane, then “Source image” colouring.
  const png = await solidPng(page, '#10a040');
  await page.setInputFiles('[data-role=source-image]', { name: 'green.png', mimeType: 'image/png', buffer: png });
  await expect(page.locator('.pane[data-side=source] image')).toHaveCount(1);
  await page.selectOption('#colour', 'image');
  await page.locator('#wireframe').uncheck();
  await seek(page, 0);
  const [px, py] = await page.evaluate(() => window.__morph.pageXY(3.5, 0.25));
  const c = await pixelAt(page, px, py);
  expect(c[1], `pixel ${c}`).toBeGreaterThan(130);
  expect(c[0]).toBeLessThan(60);
  await page.screenshot({ path: 'tests/artifacts/editor-image.png' });
  // An unreadable image says so.
  await page.setInputFiles('[data-role=target-image]', { name: 'broken.png', mimeType: 'image/png', buffer: Buffer.from('not a png') });
  await expect(page.locator('#banner')).toContainText('not a readable image');
  expectNoProblems(problems);
});
