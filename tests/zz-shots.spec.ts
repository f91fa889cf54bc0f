import { test } from '@playwright/test';

for (const [w, h] of [
  [1280, 800],
  [390, 844],
] as const)
  test(`shots ${w}`, async ({ page }) => {
    test.setTimeout(120_000);
    await page.setViewportSize({ width: w, height: h });
    await page.goto('/');
    await page.waitForFunction(() => (window.__morph?.solves ?? 0) >= 1);
    await page.keyboard.press('Escape');
    await page.waitForTimeout(800);
    await page.screenshot({ path: `/tmp/shots/app-${w}.png` });
    // The editor after Refine, with the solve card (gradient: slow enough to see it).
    await page.evaluate(() => {
      const e = document.querySelector<HTMLSelectElement>('#method')!;
      e.value = 'gradient';
      e.dispatchEvent(new Event('change'));
    });
    await page.click('#hud-cancel');
    await page.click('[data-mode=edit]');
    await page.click('[data-act=refine]');
    await page.waitForSelector('#hud .solve-card:not([hidden])');
    await page.waitForTimeout(1500);
    await page.screenshot({ path: `/tmp/shots/app-refine-${w}.png` });
    await page.click('#hud-cancel');
    await page.goto('/view3d.html?demo=vase&steps=8');
    await page.waitForFunction(() => (window.__view3d?.solves ?? 0) >= 1, null, { timeout: 60_000 });
    await page.waitForTimeout(800);
    await page.screenshot({ path: `/tmp/shots/view3d-${w}.png` });
  });
