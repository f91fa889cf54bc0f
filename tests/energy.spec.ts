// Issue 11 in the app: the swirl (a square whose centre turns 90°) snaps at the end under
// the paper's energy; the report says so with a one-click switch to the symmetric step
// energy, which removes the snap; compare can add the other energy's path.
import { readFileSync } from 'node:fs';
import { expect, test } from '@playwright/test';
import { ARTIFACTS, openApp, seek, solved, watchProblems } from './helpers';

const SWIRL = readFileSync(new URL('../cases/scale/swirl16.json', import.meta.url), 'utf8');

test('the swirl snaps under the paper energy; one click switches to the symmetric energy', async ({ page }) => {
  const problems = watchProblems(page);
  await page.setViewportSize({ width: 1280, height: 800 });
  await openApp(page);
  await page.setInputFiles('#open-file', { name: 'swirl16.json', mimeType: 'application/json', buffer: Buffer.from(SWIRL) });
  await solved(page, 2, 60_000);
  const paper = await page.evaluate(() => window.__morph.result!.report);
  expect(paper.energy).toBe('paper');
  expect(paper.smoothness![0]).toBeGreaterThan(8);
  const note = page.locator('#notes li', { hasText: 'the path snaps' });
  await expect(note).toBeVisible();
  await note.scrollIntoViewIfNeeded();
  await note.screenshot({ path: `${ARTIFACTS}/swirl-paper-note.png` });
  const n = await page.evaluate(() => window.__morph.nFrames);
  await seek(page, n - 2);
  await page.screenshot({ path: `${ARTIFACTS}/swirl-paper-last-frames.png` });
  // The step from frame n−2 to n−1 (0-based) is the snap: compare the nodes' motion there.
  const lastStep = await page.evaluate(() => {
    const r = window.__morph.result!;
    const m = 2 * r.nNodes;
    const a = r.frames.subarray((r.nFrames - 2) * m, (r.nFrames - 1) * m);
    const b = r.frames.subarray((r.nFrames - 1) * m, r.nFrames * m);
    let worst = 0;
    for (let i = 0; i < m; i += 2) worst = Math.max(worst, Math.hypot(b[i]! - a[i]!, b[i + 1]! - a[i + 1]!));
    return worst;
  });
  expect(lastStep).toBeGreaterThan(0.5);

  await note.locator('button[data-action=switch-energy]').click();
  await solved(page, 3, 60_000);
  const sym = await page.evaluate(() => window.__morph.result!.report);
  expect(sym.energy).toBe('symmetric');
  expect(sym.smoothness![0]).toBeLessThan(1.2);
  await expect(page.locator('#notes li', { hasText: 'the path snaps' })).toHaveCount(0);
  await expect(page.locator('#energy')).toHaveValue('symmetric');
  await seek(page, n - 2);
  await page.screenshot({ path: `${ARTIFACTS}/swirl-symmetric-last-frames.png` });

  // Compare: the optional fourth view is the other energy's (here the paper's) path.
  await page.click('[data-mode=compare]');
  await page.waitForFunction(() => document.body.dataset.compare === 'ready');
  await expect(page.locator('figure[data-kind=other]')).toBeHidden();
  await page.check('#compare-other');
  await expect(page.locator('figure[data-kind=other]')).toBeVisible({ timeout: 60_000 });
  await expect(page.locator('figcaption[data-kind=other]')).toContainText('Eq. 8');
  await expect(page.locator('figcaption[data-kind=solve]')).toContainText('symmetric');
  await page.screenshot({ path: `${ARTIFACTS}/swirl-compare-energies.png` });
  expect(problems).toEqual([]);
});
