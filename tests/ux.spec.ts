// The newcomer and the teacher (issue 14): feedback over the view, files that are refused
// without harm, editor hints, small screens, onboarding, accessibility, reload.
import { expect, test, type Page } from '@playwright/test';
import { ARTIFACTS, openApp } from './helpers';

const SIZES = [
  [1280, 800],
  [1024, 640],
  [390, 844],
] as const;

/** Change a control by script (it may sit in the closed drawer on a phone). */
async function setControl(page: Page, sel: string, value: string): Promise<void> {
  await page.evaluate(
    ([sel, value]) => {
      const e = document.querySelector<HTMLSelectElement | HTMLInputElement>(sel!)!;
      e.value = value!;
      e.dispatchEvent(new Event('change'));
    },
    [sel, value],
  );
}

for (const [w, h] of SIZES) {
  test(`the solve card shows progress and Cancel over the view and the editor (${w}×${h})`, async ({ page }) => {
    await page.setViewportSize({ width: w, height: h });
    await openApp(page);
    const card = page.locator('#hud .solve-card');
    await expect(card).toBeHidden();
    await setControl(page, '#method', 'gradient');
    await expect(card).toBeVisible();
    await expect(card).toContainText('iteration', { timeout: 10_000 });
    await expect(card.locator('.ladder .active')).toHaveCount(1);
    await expect(card).toBeInViewport({ ratio: 1 });
    await page.screenshot({ path: `${ARTIFACTS}/ux/solving-view-${w}.png` });
    await page.click('#hud-cancel');
    await expect(card).toBeHidden();
    await expect(page.locator('#status')).toContainText('cancelled');
    // In the editor the card sits over the preview, above the fold.
    await page.click('[data-mode=edit]');
    await setControl(page, '#steps', '32');
    await expect(card).toBeVisible();
    await expect(card).toContainText('iteration', { timeout: 10_000 });
    await expect(card).toBeInViewport({ ratio: 1 });
    await page.screenshot({ path: `${ARTIFACTS}/ux/solving-edit-${w}.png` });
    await page.click('#hud-cancel');
    await expect(card).toBeHidden();
  });
}
