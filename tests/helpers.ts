// Shared helpers for the end-to-end tests.
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { expect, type Locator, type Page } from '@playwright/test';

export const ARTIFACTS = 'tests/artifacts';
mkdirSync(ARTIFACTS, { recursive: true });

export interface ProblemFile {
  quads: number[][];
  keys: [number, number][][];
}

export function caseFile(name: string): ProblemFile {
  return JSON.parse(readFileSync(new URL(`../cases/${name}.json`, import.meta.url), 'utf8')) as ProblemFile;
}

/** Collects console errors, page errors and failed requests. */
export function watchProblems(page: Page): string[] {
  const problems: string[] = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console.error: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problems.push(`pageerror: ${err.message}`));
  page.on('requestfailed', (req) => problems.push(`requestfailed: ${req.url()} ${req.failure()?.errorText}`));
  page.on('response', (res) => {
    if (res.status() >= 400) problems.push(`HTTP ${res.status()}: ${res.url()}`);
  });
  return problems;
}

/** Wait until at least `n` full solves were accepted. */
export async function solved(page: Page, n = 1, timeout = 20_000): Promise<void> {
  await page.waitForFunction((n) => (window.__morph?.solves ?? 0) >= n, n, { timeout });
}

/** The bounding box of `loc` once it is drawn: the editor redraws a pane when a live
 * re-solve or its error arrives, and between the two drawings the element has no box. */
export async function drawnBox(loc: Locator, timeout = 5_000): Promise<{ x: number; y: number; width: number; height: number }> {
  const t0 = Date.now();
  for (;;) {
    const box = await loc.boundingBox();
    if (box) return box;
    if (Date.now() - t0 > timeout) throw new Error(`no box for ${loc} within ${timeout} ms`);
    await loc.page().waitForTimeout(25);
  }
}

export async function openApp(page: Page): Promise<void> {
  await page.goto('/');
  await solved(page);
}

export async function seek(page: Page, f: number): Promise<void> {
  await page.evaluate((f) => {
    const s = document.querySelector<HTMLInputElement>('#scrub')!;
    s.value = String(f);
    s.dispatchEvent(new Event('input'));
  }, f);
  await page.waitForFunction((f) => window.__morph.frame === f, f);
  // Let the requested render land.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

/** RGB of the main canvas at a page position (the WebGL canvas keeps its drawing buffer). */
export async function pixelAt(page: Page, x: number, y: number): Promise<[number, number, number]> {
  return page.evaluate(
    ([x, y]) => {
      const c = document.querySelector<HTMLCanvasElement>('#morph-view canvas.view-canvas')!;
      const r = c.getBoundingClientRect();
      const g = document.createElement('canvas');
      g.width = c.width;
      g.height = c.height;
      const ctx = g.getContext('2d')!;
      ctx.drawImage(c, 0, 0);
      const px = Math.round(((x - r.left) / r.width) * c.width);
      const py = Math.round(((y - r.top) / r.height) * c.height);
      const d = ctx.getImageData(px, py, 1, 1).data;
      return [d[0]!, d[1]!, d[2]!] as [number, number, number];
    },
    [x, y] as [number, number],
  );
}

/** Record a measurement in tests/artifacts/timings.json (merged across tests). */
export function recordTiming(name: string, value: unknown): void {
  const file = `${ARTIFACTS}/timings.json`;
  let all: Record<string, unknown> = {};
  try {
    all = JSON.parse(readFileSync(file, 'utf8')) as Record<string, unknown>;
  } catch {
    /* first entry */
  }
  all[name] = value;
  writeFileSync(file, JSON.stringify(all, null, 2));
}

export function expectNoProblems(problems: string[]): void {
  expect(problems).toEqual([]);
}

/** A plain PNG of one colour, drawn by the page (for image imports). */
export async function solidPng(page: Page, colour: string, size = 64): Promise<Buffer> {
  const b64 = await page.evaluate(
    ([colour, size]) => {
      const c = document.createElement('canvas');
      c.width = c.height = size;
      const g = c.getContext('2d')!;
      g.fillStyle = colour;
      g.fillRect(0, 0, size, size);
      return c.toDataURL('image/png').split(',')[1]!;
    },
    [colour, size] as [string, number],
  );
  return Buffer.from(b64, 'base64');
}

/**
 * Share of the pixels of canvas `pane` in the shadow root of element `#id` (a widget) in a
 * colour class: `ink` (anything but the widget's background #fbfaf7), `blue`, `orange`.
 */
export async function widgetCanvasShare(page: Page, id: string, what: 'ink' | 'blue' | 'orange' = 'ink', pane = 0): Promise<number> {
  return page.evaluate(
    ([id, what, pane]) => {
      const c = document.getElementById(id)!.shadowRoot!.querySelectorAll('canvas')[pane]!;
      const t = document.createElement('canvas');
      t.width = c.width;
      t.height = c.height;
      const g = t.getContext('2d')!;
      g.drawImage(c, 0, 0);
      const d = g.getImageData(0, 0, t.width, t.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) {
        const [r, gr, b, a] = [d[i]!, d[i + 1]!, d[i + 2]!, d[i + 3]!];
        const ink = a > 0 && Math.abs(r - 251) + Math.abs(gr - 250) + Math.abs(b - 247) > 60;
        if (what === 'ink' ? ink : what === 'blue' ? b > r + 60 && b > gr + 20 : r > 200 && gr > 90 && gr < 200 && b < 90) n++;
      }
      return n / (t.width * t.height);
    },
    [id, what, pane] as const,
  );
}
