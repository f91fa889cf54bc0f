// A detail morph is one file (issue 13): the app's Save writes each key's SVG outline and
// image into the problem file's `detail` section, the autosave keeps the same section (a
// reload brings the imported outlines and images back), and opening the saved file restores
// the detailed shape — the core's file parser accepts the section.
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { openApp, solidPng, solved, watchProblems } from './helpers';

const demoFile = (name: string) => readFileSync(new URL(`../web/demos/${name}`, import.meta.url), 'utf8');

async function expectDetail(page: Page): Promise<void> {
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on', { timeout: 20_000 });
  await expect(page.locator('.detail-key').nth(0)).toContainText('figure-a.svg');
  await expect(page.locator('.detail-key').nth(1)).toContainText('figure-b.svg');
  await expect(page.locator('.detail-key').nth(1)).toContainText('blue.png');
  await page.waitForFunction(() => window.__detail.grid !== null, null, { timeout: 20_000 });
}

test('imported outlines and images survive a reload, are saved in the problem file and come back when it is opened', async ({ page }) => {
  test.setTimeout(90_000);
  const problems = watchProblems(page);
  await openApp(page);
  await page.click('[data-demo=gymnast-ab]');
  await solved(page, 2, 30_000);
  for (const [k, name] of ['figure-a.svg', 'figure-b.svg'].entries())
    await page.setInputFiles(`#detail-outline-${k}`, { name, mimeType: 'image/svg+xml', buffer: Buffer.from(demoFile(name)) });
  await page.setInputFiles('#detail-image-0', { name: 'red.png', mimeType: 'image/png', buffer: await solidPng(page, '#ff0000', 32) });
  await page.setInputFiles('#detail-image-1', { name: 'blue.png', mimeType: 'image/png', buffer: await solidPng(page, '#0000ff', 32) });
  await expectDetail(page);
  // The autosave is written as the section is ready (a data: URL per image).
  await page.waitForTimeout(500);

  await page.reload();
  await expectDetail(page);

  const dl = page.waitForEvent('download');
  await page.click('#save');
  const text = readFileSync(await (await dl).path(), 'utf8');
  const file = JSON.parse(text) as { keys: unknown[]; detail: { keys: { svg: string; name: string; image: string; imageName: string }[] } };
  expect(file.detail.keys).toHaveLength(file.keys.length);
  expect(file.detail.keys.map((k) => k.name)).toEqual(['figure-a.svg', 'figure-b.svg']);
  expect(file.detail.keys[1]!.svg.trim()).toBe(demoFile('figure-b.svg').trim());
  expect(file.detail.keys.map((k) => k.imageName)).toEqual(['red.png', 'blue.png']);
  for (const k of file.detail.keys) expect(k.image).toMatch(/^data:image\/png;base64,/);

  // Another demo (no detail), then the saved file: the detailed shape comes back with it.
  await page.click('[data-demo=bar-arch]');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'off');
  await page.setInputFiles('#open-file', { name: 'figure.problem.json', mimeType: 'application/json', buffer: Buffer.from(text) });
  await expectDetail(page);
  // A section with a key missing is refused by the core, naming the count; the project stays.
  const bad = JSON.parse(text) as { detail: { keys: unknown[] } };
  bad.detail.keys.pop();
  await page.setInputFiles('#open-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
  await expect(page.locator('#banner')).toContainText('1 detail outlines, expected 2');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on');
  expect(problems).toEqual([]);
});
