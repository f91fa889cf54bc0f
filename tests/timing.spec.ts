// Browser timings of issue 10, recorded into tests/artifacts/timings.json: a bar demo, the
// gymnast demo and the gymnast refined in the editor (35 → 140 quads), each from the click to
// its least-energy path drawn. Absolute times drift 2–3× with this machine's load, so the
// test asserts only ratios measured in the same page: the refined gymnast against the bar.
import { expect, test, type Page } from '@playwright/test';
import { openApp, recordTiming, solved, watchProblems } from './helpers';

/** Click `selector` and wait for the next accepted full solve; returns ms from the click to it and the core's own time. */
async function clickToSolved(page: Page, selector: string, timeout = 60_000): Promise<{ wallMs: number; coreMs: number; quads: number }> {
  const before = await page.evaluate(() => window.__morph.solves);
  const t0 = await page.evaluate(() => performance.now());
  await page.click(selector);
  await solved(page, before + 1, timeout);
  // The solved path is drawn in the next animation frame.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const t1 = await page.evaluate(() => performance.now());
  const r = await page.evaluate(() => ({ core: window.__morph.result!.report.total_ms, quads: window.__morph.problem!.quads.length }));
  return { wallMs: t1 - t0, coreMs: r.core, quads: r.quads };
}

test('browser timings: bar demo, gymnast demo, gymnast refined to 140 quads (ratios only)', async ({ page }) => {
  test.setTimeout(180_000);
  const problems = watchProblems(page);
  await openApp(page);
  const bar = await clickToSolved(page, '[data-demo=bar-rot90]');
  const gymnast = await clickToSolved(page, '[data-demo=gymnast-ab]');
  await page.click('[data-mode=edit]');
  const refine = await clickToSolved(page, '[data-act=refine]', 120_000);
  expect(bar.quads).toBe(14);
  expect(gymnast.quads).toBe(35);
  expect(refine.quads).toBe(140);
  const ratio = { refineOverBar: refine.wallMs / bar.wallMs, gymnastOverBar: gymnast.wallMs / bar.wallMs };
  recordTiming('browser', { bar, gymnast, refine, ratio });
  console.log(
    `timings (click → solved path drawn, ms): bar ${bar.wallMs.toFixed(0)}, gymnast ${gymnast.wallMs.toFixed(0)}, refined gymnast ${refine.wallMs.toFixed(0)}; refine ÷ bar ${ratio.refineOverBar.toFixed(1)}`,
  );
  // Issue 10's bound: the refined gymnast (10× the bar's quads) within 20× the bar demo.
  expect(ratio.refineOverBar).toBeLessThan(20);
  expect(problems).toEqual([]);
});
