import { test } from '@playwright/test';
import { openApp, solved } from './helpers';
test('dbg', async ({ page }) => {
  test.setTimeout(90_000);
  await openApp(page);
  let n = 1;
  for (const d of ['bar-arch', 'bar-rot90', 'gymnast-ab', 'gymnast-abc']) {
    if (d !== 'bar-arch') { await page.click(`[data-demo=${d}]`); n++; await solved(page, n, 60_000); }
    await page.click('[data-mode=compare]');
    await page.waitForFunction(() => document.body.dataset.compare === 'ready' && window.__morph.baselines.arap && window.__morph.baselines.arap.nFrames === window.__morph.result!.nFrames);
    await page.waitForTimeout(500);
    console.log(d, JSON.stringify(await page.evaluate(() => {
      const r = window.__morph.result!, a = window.__morph.baselines.arap!;
      const m = r.nNodes * 2;
      let xs = [Infinity, -Infinity, Infinity, -Infinity];
      for (let i = 0; i < m; i += 2) { xs = [Math.min(xs[0]!, r.frames[i]!), Math.max(xs[1]!, r.frames[i]!), Math.min(xs[2]!, r.frames[i + 1]!), Math.max(xs[3]!, r.frames[i + 1]!)]; }
      const size = Math.hypot(xs[1]! - xs[0]!, xs[3]! - xs[2]!);
      let worst = 0, wf = 0;
      for (let f = 0; f < r.nFrames; f++) {
        let mx = 0;
        for (let j = 0; j < m; j += 2) mx = Math.max(mx, Math.hypot(r.frames[f * m + j]! - a.frames[f * m + j]!, r.frames[f * m + j + 1]! - a.frames[f * m + j + 1]!));
        if (mx > worst) { worst = mx; wf = f; }
      }
      return { U: r.energy, Uarap: a.energy, maxNodeDistOverSize: worst / size, atFrame: wf, n: r.nFrames };
    })));
    await page.click('[data-mode=morph]');
  }
});
