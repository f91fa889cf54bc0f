// Accessibility: axe-core (injected from node_modules) on every page and mode, with no
// serious or critical violation; keyboard reachability with a visible focus.
import { createRequire } from 'node:module';
import { expect, test, type Page } from '@playwright/test';
import { ARTIFACTS, openApp, solved } from './helpers';

// The embed page sets a strict CSP in a meta tag; the injected axe script is the test's, not the page's.
test.use({ bypassCSP: true });

const AXE = createRequire(import.meta.url).resolve('axe-core/axe.min.js');

interface Violation {
  id: string;
  impact: string | null;
  help: string;
  nodes: { target: string[] }[];
}

/** Serious and critical violations on the page as it is now (one line each). */
async function axe(page: Page): Promise<string[]> {
  if (!(await page.evaluate(() => 'axe' in window))) await page.addScriptTag({ path: AXE });
  const v = await page.evaluate(async () => {
    const r = await (window as unknown as { axe: { run: (ctx: Document, o: object) => Promise<{ violations: Violation[] }> } }).axe.run(
      document,
      {
        resultTypes: ['violations'],
      },
    );
    return r.violations;
  });
  return v
    .filter((x) => x.impact === 'serious' || x.impact === 'critical')
    .map(
      (x) =>
        `${x.impact} ${x.id}: ${x.help} — ${x.nodes
          .slice(0, 4)
          .map((n) => n.target.join(' '))
          .join(', ')}`,
    );
}

test('axe: the app in every mode, its dialogs and drawer, at desktop and phone sizes', async ({ page }) => {
  test.setTimeout(60_000);
  await openApp(page);
  const report: Record<string, string[]> = {};
  report['morph + welcome'] = await axe(page);
  await page.click('[data-tour=skip]');
  await page.click('[data-mode=compare]');
  await expect(page.locator('body')).toHaveAttribute('data-compare', 'ready');
  report.compare = await axe(page);
  await page.click('[data-mode=edit]');
  report.edit = await axe(page);
  await page.click('[data-mode=morph]');
  await page.selectOption('#colour', 'energy');
  report['morph, energy legend'] = await axe(page);
  await page.click('#open-help');
  report.help = await axe(page);
  await page.keyboard.press('Escape');
  await page.click('#open-about');
  report.about = await axe(page);
  await page.keyboard.press('Escape');
  await page.setViewportSize({ width: 390, height: 844 });
  report['phone morph'] = await axe(page);
  await page.click('#panel-toggle');
  await page.waitForTimeout(300);
  report['phone drawer'] = await axe(page);
  expect(report).toEqual(Object.fromEntries(Object.keys(report).map((k) => [k, []])));
});

test('axe: the embed docs page and the 3D page', async ({ page }) => {
  test.setTimeout(60_000);
  const report: Record<string, string[]> = {};
  await page.goto('/embed.html');
  await page.waitForTimeout(1500);
  report.embed = await axe(page);
  await page.goto('/view3d.html');
  await page.waitForTimeout(1500);
  report.view3d = await axe(page);
  await page.setViewportSize({ width: 390, height: 844 });
  report['view3d phone'] = await axe(page);
  await page.click('#panel-toggle');
  await page.waitForTimeout(300);
  report['view3d phone drawer'] = await axe(page);
  await page.keyboard.press('Escape');
  await page.click('[data-mode=pick]');
  report['view3d phone pick'] = await axe(page);
  expect(report).toEqual(Object.fromEntries(Object.keys(report).map((k) => [k, []])));
});

/** The focused element: its name, whether it is on screen, and whether a focus ring is drawn. */
async function focused(page: Page): Promise<{ name: string; visible: boolean; ring: boolean }> {
  return page.evaluate(() => {
    const e = document.activeElement as HTMLElement | null;
    if (!e || e === document.body) return { name: 'body', visible: false, ring: false };
    const r = e.getBoundingClientRect();
    const s = getComputedStyle(e);
    const ring = (s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2) || s.boxShadow !== 'none';
    const name = e.id || e.getAttribute('aria-label') || e.textContent?.trim().slice(0, 24) || e.tagName;
    return {
      name,
      visible: r.width > 0 && r.height > 0 && r.bottom > 0 && r.right > 0 && r.top < innerHeight && r.left < innerWidth,
      ring,
    };
  });
}

test('keyboard: Tab reaches every header, playback and panel control, each with a visible focus ring', async ({ page }) => {
  test.setTimeout(60_000);
  await openApp(page);
  await page.click('[data-tour=skip]');
  const seen = new Set<string>();
  const unringed: string[] = [];
  for (let i = 0; i < 80; i++) {
    await page.keyboard.press('Tab');
    const f = await focused(page);
    if (f.name === 'body') continue;
    seen.add(f.name);
    if (!f.ring) unringed.push(f.name);
  }
  for (const id of [
    'open',
    'save',
    'open-help',
    'open-about',
    'play',
    'scrub',
    'speed',
    'loop',
    'colour',
    'young',
    'poisson',
    'method',
    'init',
    'steps',
    'solve',
  ])
    expect([...seen]).toContain(id);
  expect(unringed).toEqual([]);
  // Space on a focused button presses it (it does not toggle playback).
  await page.focus('#open-help');
  await page.keyboard.press('Space');
  await expect(page.locator('#help')).toBeVisible();
  await page.screenshot({ path: `${ARTIFACTS}/ux/help-keyboard-1280.png` });
  await page.keyboard.press('Escape');
  await expect(page.locator('#help')).toBeHidden();
  // The mode buttons and the editor's tools by keyboard.
  await page.focus('button[data-mode=edit]');
  await page.keyboard.press('Enter');
  await expect(page.locator('body')).toHaveAttribute('data-mode', 'edit');
  await page.focus('[data-tool=quad]');
  await page.keyboard.press('Space');
  await expect(page.locator('[data-tool=quad]')).toHaveAttribute('aria-pressed', 'true');
  await page.screenshot({ path: `${ARTIFACTS}/ux/focus-edit-1280.png` });
  // The panes by keyboard: ] picks point 1, the arrows move it (a full solve follows).
  await page.focus('[data-tool=move]');
  await page.keyboard.press('Space');
  const solves = await page.evaluate(() => window.__morph.solves);
  const target = page.locator('.pane[data-side=target] svg');
  await target.focus();
  await page.keyboard.press(']');
  await expect(target.locator('.node.selected')).toHaveAttribute('data-node', '0');
  await expect(target).toHaveAttribute('aria-label', /point 1 selected/);
  const x0 = await page.evaluate(() => window.__morph.editor().keys[1]![0]![0]);
  for (let i = 0; i < 3; i++) await page.keyboard.press('ArrowRight');
  await solved(page, solves + 1);
  const x1 = await page.evaluate(() => window.__morph.editor().keys[1]![0]![0]);
  expect(x1).toBeGreaterThan(x0);
  expect(await page.evaluate(() => window.__morph.problem!.keys[1]![0]![0])).toBe(x1);
  await page.screenshot({ path: `${ARTIFACTS}/ux/focus-pane-1280.png` });
});
