// The 3D page (web/view3d.html) on a phone (390×844): no sideways scroll in any mode, the
// view large, the panel a drawer (web/ui/drawer.ts) that opens inside the screen, the
// playback controls on screen, compare and pick with their two views one above the other;
// and on a desktop (1280×800) the panel stays at the side. Screenshots in tests/artifacts/view3d-phone/.
import { expect, test, type Page } from '@playwright/test';
import { ARTIFACTS, expectNoProblems, watchProblems } from './helpers';

const OUT = `${ARTIFACTS}/view3d-phone`;

type Box = { x: number; y: number; width: number; height: number };

/** The page's scroll width against the window's. */
function widths(page: Page): Promise<{ scroll: number; inner: number }> {
  return page.evaluate(() => ({ scroll: document.scrollingElement!.scrollWidth, inner: window.innerWidth }));
}

async function box(page: Page, sel: string): Promise<Box> {
  const b = await page.locator(sel).boundingBox();
  expect(b, `${sel} is laid out`).not.toBeNull();
  return b!;
}

/** Is the box inside the window (half a pixel of rounding allowed)? */
function inside(b: Box, w: number, h: number): boolean {
  return b.x >= -0.5 && b.y >= -0.5 && b.x + b.width <= w + 0.5 && b.y + b.height <= h + 0.5;
}

/** Visible header, footer and pick-tool controls that stick out of the window (the demo row scrolls in itself). */
function outside(page: Page): Promise<string[]> {
  return page.evaluate(() => {
    const out: string[] = [];
    for (const e of document.querySelectorAll<HTMLElement>(
      'header button, header a, footer button, footer select, footer input, .pick-tools button',
    )) {
      if (e.closest('.demos') || !e.offsetParent) continue;
      const r = e.getBoundingClientRect();
      if (r.left < -0.5 || r.right > innerWidth + 0.5 || r.top < -0.5 || r.bottom > innerHeight + 0.5)
        out.push(`${e.id || e.textContent} ${Math.round(r.left)}–${Math.round(r.right)}`);
    }
    return out;
  });
}

test('phone (390×844): no sideways scroll, a large view, the panel a drawer on screen, compare and pick stacked', async ({ page }) => {
  test.setTimeout(120_000);
  const problems = watchProblems(page);
  const W = 390;
  const H = 844;
  await page.setViewportSize({ width: W, height: H });
  await page.goto('/view3d.html?demo=vase&steps=8');
  await page.waitForFunction(() => (window.__view3d?.solves ?? 0) >= 1, null, { timeout: 100_000 });

  // Morph: the view takes the width and most of the height; the panel waits off screen.
  expect(await widths(page)).toEqual({ scroll: W, inner: W });
  await expect(page.locator('body')).toHaveAttribute('data-panel', 'drawer');
  const view = await box(page, '#host-solve canvas');
  expect(inside(view, W, H)).toBe(true);
  expect(view.width).toBeGreaterThan(0.9 * W);
  expect(view.height).toBeGreaterThan(0.6 * H);
  await expect(page.locator('#panel')).toBeHidden();
  expect(await outside(page)).toEqual([]);
  for (const id of ['#play', '#prev', '#next', '#scrub', '#speed', '#loop']) await expect(page.locator(id)).toBeInViewport({ ratio: 1 });
  // The frame slider is wide enough to scrub.
  expect((await box(page, '#scrub')).width).toBeGreaterThan(0.5 * W);
  await page.screenshot({ path: `${OUT}/morph-390.png` });

  // The panel opens as a drawer inside the screen, with the solver's controls reachable.
  await page.click('#panel-toggle');
  await expect(page.locator('#panel')).toBeVisible();
  await expect(page.locator('#panel-close')).toBeFocused();
  await page.waitForTimeout(300); // the slide-in
  expect(inside(await box(page, '#panel'), W, H)).toBe(true);
  await expect(page.locator('#solve')).toBeInViewport({ ratio: 1 });
  await expect(page.locator('#steps')).toBeInViewport({ ratio: 1 });
  expect(await widths(page)).toEqual({ scroll: W, inner: W });
  await page.screenshot({ path: `${OUT}/drawer-390.png` });
  await page.keyboard.press('Escape');
  await expect(page.locator('#panel')).toBeHidden();
  await expect(page.locator('#panel-toggle')).toBeFocused();

  // Compare: physics above the linear blend, each the full width, both on screen.
  await page.click('[data-mode=compare]');
  await expect(page.locator('#view-linear')).toBeVisible();
  await page.waitForTimeout(200);
  expect(await widths(page)).toEqual({ scroll: W, inner: W });
  const phys = await box(page, '#host-solve canvas');
  const lin = await box(page, '#host-linear canvas');
  for (const b of [phys, lin]) {
    expect(inside(b, W, H)).toBe(true);
    expect(b.width).toBeGreaterThan(0.9 * W);
    expect(b.height).toBeGreaterThan(0.25 * H);
  }
  expect(lin.y).toBeGreaterThanOrEqual(phys.y + phys.height);
  await expect(page.locator('#panel')).toBeHidden();
  expect(await outside(page)).toEqual([]);
  await page.screenshot({ path: `${OUT}/compare-390.png` });

  // Pick: key A above key B, the tools on screen; a click on A then on B makes a node.
  await page.click('[data-mode=pick]');
  await expect(page.locator('#pick')).toBeVisible();
  await page.waitForTimeout(300);
  expect(await widths(page)).toEqual({ scroll: W, inner: W });
  const a = await box(page, '#host-pick-a canvas');
  const b = await box(page, '#host-pick-b canvas');
  for (const v of [a, b]) {
    expect(inside(v, W, H)).toBe(true);
    expect(v.width).toBeGreaterThan(0.9 * W);
    expect(v.height).toBeGreaterThan(0.2 * H);
  }
  expect(b.y).toBeGreaterThanOrEqual(a.y + a.height);
  expect(await outside(page)).toEqual([]);
  await page.mouse.click(a.x + a.width / 2, a.y + a.height / 2);
  await page.mouse.click(b.x + b.width / 2, b.y + b.height / 2);
  await expect.poll(() => page.evaluate(() => window.__view3d.pick().nodes)).toBe(1);
  await page.screenshot({ path: `${OUT}/pick-390.png` });
  expectNoProblems(problems);
});

test('desktop (1280×800): the panel stays at the side, no drawer button, no sideways scroll', async ({ page }) => {
  await page.goto('/view3d.html?demo=vase&steps=8');
  await expect(page.locator('body')).toHaveAttribute('data-panel', 'side');
  await expect(page.locator('#panel-toggle')).toBeHidden();
  await expect(page.locator('#panel-close')).toBeHidden();
  await expect(page.locator('#panel')).toBeVisible();
  const panel = await box(page, '#panel');
  const view = await box(page, '#host-solve canvas');
  expect(inside(panel, 1280, 800)).toBe(true);
  expect(view.x + view.width).toBeLessThanOrEqual(panel.x);
  expect(view.width).toBeGreaterThan(800);
  expect(await widths(page)).toEqual({ scroll: 1280, inner: 1280 });
  for (const mode of ['compare', 'pick'] as const) {
    await page.click(`[data-mode=${mode}]`);
    await expect(page.locator('#panel')).toBeVisible();
    expect(await widths(page)).toEqual({ scroll: 1280, inner: 1280 });
    expect(await outside(page)).toEqual([]);
  }
  const a = await box(page, '#host-pick-a canvas');
  const b = await box(page, '#host-pick-b canvas');
  expect(Math.abs(a.y - b.y)).toBeLessThan(1); // side by side
});
