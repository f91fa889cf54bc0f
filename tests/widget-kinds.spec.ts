// The widget's kinds of morph on its docs page (web/embed.html): a 2D detail morph from the
// problem file's `detail` section (outline + image morph), a 3D shell problem (physics and
// linear blend, ladder-level previews while it solves), a precomputed path file played with no worker, and the automatic solve
// that waits until a widget is first on screen. Screenshots at 1280 and 390 px.
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import type { ActualMorphElement } from '../web/widget/element';
import { ARTIFACTS, watchProblems, widgetCanvasShare } from './helpers';

const el = (page: Page, id: string) => page.locator(`#${id}`);

async function waitSolved(page: Page, id: string, timeout = 40_000): Promise<void> {
  await page.waitForFunction((id) => (document.getElementById(id) as ActualMorphElement | null)?.path != null, id, { timeout });
}

const share = widgetCanvasShare;

/** Show frame f of element `id` and wait until it is drawn. */
async function showFrame(page: Page, id: string, f: number): Promise<void> {
  await page.evaluate(
    ([id, f]) => {
      const e = document.getElementById(id) as ActualMorphElement;
      e.pause();
      e.seek(f);
    },
    [id, f] as const,
  );
  await page.waitForFunction(([id, f]) => (document.getElementById(id) as ActualMorphElement).drawnFrame === f, [id, f] as const);
  await page.waitForTimeout(100);
}

test.describe('widget kinds on the docs page', () => {
  test('on a phone (390 px): a widget off screen does not solve (no worker) until scrolled into view; each new kind fits', async ({
    page,
  }) => {
    test.setTimeout(90_000);
    const width = 390;
    await page.setViewportSize({ width, height: 900 });
    const problems = watchProblems(page);
    const workers: string[] = [];
    page.on('worker', (w) => workers.push(w.url()));
    await page.goto('/embed.html');
    await waitSolved(page, 'demo-bar');
    await page.waitForTimeout(1000);
    const below = await page.evaluate(() => {
      const e = document.getElementById('demo-shell') as ActualMorphElement;
      return { top: e.getBoundingClientRect().top, inner: innerHeight, solving: e.solving, path: e.path, workers: e.workersStarted };
    });
    expect(below.top).toBeGreaterThan(below.inner);
    expect(below).toMatchObject({ solving: false, path: null, workers: 0 });
    await expect(el(page, 'demo-shell').locator('.am-status')).toHaveText('Solves when scrolled into view');
    // Every worker of the page belongs to a widget that has been on screen.
    const started = () =>
      page.evaluate(() => [...document.querySelectorAll('actual-morph')].reduce((n, e) => n + (e as ActualMorphElement).workersStarted, 0));
    expect(workers.length).toBe(await started());
    const before = workers.length;
    for (const id of ['detail', 'shell', 'path-file']) {
      const section = page.locator(`#${id}`);
      await section.scrollIntoViewIfNeeded();
      const w = section.locator('actual-morph');
      await page.waitForFunction((e) => (e as ActualMorphElement).path != null, await w.elementHandle(), { timeout: 80_000 });
      await page.waitForTimeout(id === 'detail' ? 2000 : 500);
      expect((await section.boundingBox())!.width).toBeLessThanOrEqual(width);
      await section.screenshot({ path: `${ARTIFACTS}/widget-${id}-${width}.png` });
    }
    expect(workers.length).toBeGreaterThan(before);
    expect(workers.length).toBe(await started());
    expect(await page.evaluate(() => (document.getElementById('demo-shell') as ActualMorphElement).workersStarted)).toBe(1);
    expect(problems).toEqual([]);
  });

  test('detail: the file’s outlines and images are drawn; the image morph turns an orange into porcelain', async ({ page }) => {
    test.setTimeout(60_000);
    const problems = watchProblems(page);
    await page.goto('/embed.html#detail');
    await el(page, 'demo-detail').scrollIntoViewIfNeeded();
    await waitSolved(page, 'demo-detail');
    await expect(el(page, 'demo-detail')).toHaveAttribute('data-detail', 'image', { timeout: 30_000 });
    expect(await page.evaluate(() => (document.getElementById('demo-detail') as ActualMorphElement).kind)).toBe('detail');
    await showFrame(page, 'demo-detail', 0);
    const first = { orange: await share(page, 'demo-detail', 'orange'), blue: await share(page, 'demo-detail', 'blue') };
    await el(page, 'demo-detail').screenshot({ path: `${ARTIFACTS}/widget-detail-first.png` });
    await showFrame(page, 'demo-detail', 64);
    const last = { orange: await share(page, 'demo-detail', 'orange'), blue: await share(page, 'demo-detail', 'blue') };
    await el(page, 'demo-detail').screenshot({ path: `${ARTIFACTS}/widget-detail-last.png` });
    await page.locator('#detail').screenshot({ path: `${ARTIFACTS}/widget-detail-1280.png` });
    // Key A's image (an orange) at the start, key B's (blue-and-white porcelain) at the end.
    expect(first.orange).toBeGreaterThan(0.05);
    expect(first.blue).toBeLessThan(0.005);
    expect(last.blue).toBeGreaterThan(0.03);
    expect(last.orange).toBeLessThan(0.005);
    expect(problems).toEqual([]);
  });

  test('3D shell: solved in the worker, physics beside the linear blend, both drawn', async ({ page }) => {
    test.setTimeout(90_000);
    await page.goto('/embed.html#shell');
    // The physics pane's label while solving: the ladder levels' previews (the session's `level` events).
    await page.evaluate(() => {
      const e = document.getElementById('demo-shell') as ActualMorphElement;
      const seen: string[] = [];
      (window as unknown as { levelLabels: string[] }).levelLabels = seen;
      new MutationObserver(() => {
        const t = e.shadowRoot!.querySelector('.am-view[data-kind="physics"] .am-label')?.textContent ?? '';
        if (/ladder level/.test(t) && !seen.includes(t)) seen.push(t);
      }).observe(e.shadowRoot!, { subtree: true, childList: true, characterData: true });
    });
    await el(page, 'demo-shell').scrollIntoViewIfNeeded();
    await waitSolved(page, 'demo-shell', 80_000);
    const levels = await page.evaluate(() => (window as unknown as { levelLabels: string[] }).levelLabels);
    expect(levels.length).toBeGreaterThan(0);
    for (const t of levels) expect(t).toMatch(/ladder level [1-3]\/3: U = [0-9.e+-]+ · solving…$/);
    const r = await page.evaluate(() => {
      const e = document.getElementById('demo-shell') as ActualMorphElement;
      const p = e.paths;
      return {
        kind: e.kind,
        dim: e.path!.dim,
        nFrames: e.nFrames,
        panes: e.shadowRoot!.querySelectorAll('canvas').length,
        physics: p.physics?.energy,
        linear: p.linear?.energy,
        directors: e.path!.directors?.length,
        nNodes: e.path!.nNodes,
      };
    });
    expect(r).toMatchObject({ kind: 'shell', dim: 3, nFrames: 9, panes: 2 });
    expect(r.directors).toBe(9 * r.nNodes * 3);
    expect(r.physics!).toBeLessThan(r.linear!);
    await showFrame(page, 'demo-shell', 4);
    expect(await share(page, 'demo-shell', 'ink', 0)).toBeGreaterThan(0.03);
    expect(await share(page, 'demo-shell', 'ink', 1)).toBeGreaterThan(0.03);
    await page.locator('#shell').screenshot({ path: `${ARTIFACTS}/widget-shell-1280.png` });
    // The solved 3D path as a path file (directors included): played by a new widget with no worker.
    const replay = await page.evaluate(async () => {
      const solved = document.getElementById('demo-shell') as ActualMorphElement;
      const e = document.createElement('actual-morph') as ActualMorphElement;
      e.id = 'test-shell-path';
      e.pathFile = await solved.exportPath();
      e.setAttribute('src', 'demos/3d/vase.json');
      solved.after(e);
      await new Promise<void>((r) => e.addEventListener('solved', () => r(), { once: true }));
      const a = solved.path!;
      const b = e.path!;
      return {
        kind: e.kind,
        workers: e.workersStarted,
        same: a.nFrames === b.nFrames && a.frames.every((v, i) => Math.abs(v - b.frames[i]!) <= 1e-12 * (1 + Math.abs(v))),
        directors: b.directors?.length === a.directors?.length,
      };
    });
    expect(replay).toEqual({ kind: 'shell', workers: 0, same: true, directors: true });
  });

  test('path file: played with no solve and no worker; a path of another problem is refused', async ({ page }) => {
    const problems = watchProblems(page);
    const workers: string[] = [];
    await page.goto('/embed.html');
    await waitSolved(page, 'demo-bar');
    await page.waitForTimeout(1500);
    page.on('worker', (w) => workers.push(w.url()));
    // A new widget at the top of the page (on screen) with a path file.
    await page.evaluate(() => {
      const e = document.createElement('actual-morph');
      e.id = 'test-path';
      e.setAttribute('src', 'demos/bar-arch.json');
      e.setAttribute('path-src', 'demos/widget/bar-arch.path.json');
      e.setAttribute('controls', '');
      document.body.prepend(e);
    });
    await waitSolved(page, 'test-path');
    const file = JSON.parse(readFileSync('web/demos/widget/bar-arch.path.json', 'utf8')) as { frames: number[][][]; energy: number };
    const got = await page.evaluate(() => {
      const e = document.getElementById('test-path') as ActualMorphElement;
      return {
        n: e.nFrames,
        energy: e.path!.energy,
        f10: Array.from(e.path!.frames.subarray(10 * 2 * e.path!.nNodes, 11 * 2 * e.path!.nNodes)),
      };
    });
    expect(got.n).toBe(file.frames.length);
    expect(got.energy).toBe(file.energy);
    expect(got.f10).toEqual(file.frames[10]!.flat());
    await showFrame(page, 'test-path', 40);
    expect(await share(page, 'test-path', 'ink')).toBeGreaterThan(0.02);
    await page.waitForTimeout(500);
    expect(workers).toEqual([]);
    // The docs page's own path widget (the widgets around it may come into view and solve).
    await page.locator('#path-file').scrollIntoViewIfNeeded();
    await waitSolved(page, 'demo-path');
    await page.locator('#path-file').screenshot({ path: `${ARTIFACTS}/widget-path-file-1280.png` });
    expect(await page.evaluate(() => (document.getElementById('test-path') as ActualMorphElement).workersStarted)).toBe(0);
    expect(await page.evaluate(() => (document.getElementById('demo-path') as ActualMorphElement).workersStarted)).toBe(0);
    // The same path on another problem's mesh: refused, named, shown in the box.
    await page.evaluate(() => document.getElementById('test-path')!.setAttribute('src', 'demos/bar-rot90.json'));
    await expect(el(page, 'test-path').locator('.am-error')).toBeVisible();
    await expect(el(page, 'test-path').locator('.am-error-code')).toHaveText('path-mismatch');
    expect(await page.evaluate(() => (document.getElementById('test-path') as ActualMorphElement).workersStarted)).toBe(0);
    expect(problems).toEqual([]);
  });
});
