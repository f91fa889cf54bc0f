// Keeping work: autosave and reload, save/open, exports.
import { readFileSync } from 'node:fs';
import { expect, test } from '@playwright/test';
import { ARTIFACTS, openApp, solved } from './helpers';

test('reload restores the project', async ({ page }) => {
  await openApp(page);
  await page.click('[data-demo=bar-rot90]');
  await solved(page, 2);
  await page.selectOption('#steps', '16');
  await solved(page, 3);
  await page.selectOption('#colour', 'checker');
  const before = await page.evaluate(() => JSON.stringify(window.__morph.editor()));
  await page.reload();
  // The kept path is shown at once (same inputs: no re-solve).
  await page.waitForFunction(() => window.__morph?.restoredPath === true);
  await expect(page.locator('body')).toHaveAttribute('data-restored', 'true');
  expect(await page.evaluate(() => window.__morph.solves)).toBe(0);
  expect(await page.evaluate(() => JSON.stringify(window.__morph.editor()))).toBe(before);
  expect(await page.evaluate(() => window.__morph.result!.nFrames)).toBe(17);
  await expect(page.locator('[data-demo=bar-rot90]')).toHaveAttribute('aria-pressed', 'true');
  await expect(page.locator('#steps')).toHaveValue('16');
  await expect(page.locator('#colour')).toHaveValue('checker');
  await page.screenshot({ path: 'tests/artifacts/restored.png' });
});

test('export downloads the path as valid JSON; save and open round-trip the problem file', async ({ page }) => {
  await openApp(page);
  await page.click('summary');
  const dl = page.waitForEvent('download');
  await page.click('#export-path');
  const file = await (await dl).path();
  const path = JSON.parse(readFileSync(file, 'utf8')) as { format: string; version: number; frames: unknown[]; energy: number };
  expect(path.format).toBe('actual-morph/path');
  expect(path.version).toBe(1);
  expect(path.frames).toHaveLength(65);
  expect(path.energy).toBeCloseTo(await page.evaluate(() => window.__morph.result!.energy), 12);
  // Save the problem, open it again.
  const dl2 = page.waitForEvent('download');
  await page.click('#save');
  const saved = readFileSync(await (await dl2).path(), 'utf8');
  const problem = JSON.parse(saved) as { format: string; quads: unknown[] };
  expect(problem.format).toBe('actual-morph/problem');
  expect(problem.quads).toHaveLength(14);
  await page.setInputFiles('#open-file', { name: 'bar.json', mimeType: 'application/json', buffer: Buffer.from(saved) });
  await solved(page, 2);
  // An unreadable file says so and changes nothing.
  await page.setInputFiles('#open-file', { name: 'junk.json', mimeType: 'application/json', buffer: Buffer.from('{ nope') });
  await expect(page.locator('#banner')).toContainText('Cannot open “junk.json”');
  // SVG and PNG of the current frame.
  await page.click('summary');
  const dl3 = page.waitForEvent('download');
  await page.click('#export-svg');
  const svg = readFileSync(await (await dl3).path(), 'utf8');
  expect(svg).toContain('<svg');
  // 8×8 cells per quad, cut further along the colour bands' edges.
  expect(svg.match(/<polygon/g)!.length).toBeGreaterThanOrEqual(14 * 64);
  await page.click('summary');
  const dl4 = page.waitForEvent('download');
  await page.click('#export-png');
  const png = readFileSync(await (await dl4).path());
  expect([...png.subarray(1, 4)].map((c) => String.fromCharCode(c)).join('')).toBe('PNG');
  await page.screenshot({ path: `${ARTIFACTS}/files.png` });
});

test('the animation records as WebM', async ({ page }) => {
  await openApp(page);
  await page.click('summary');
  const dl = page.waitForEvent('download', { timeout: 20_000 });
  await page.click('#export-webm');
  const webm = readFileSync(await (await dl).path());
  expect(webm.length).toBeGreaterThan(2000);
  // EBML magic number.
  expect([...webm.subarray(0, 4)]).toEqual([0x1a, 0x45, 0xdf, 0xa3]);
  await expect(page.locator('#banner')).toContainText('Recorded 65 frames');
});
