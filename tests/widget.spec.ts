// The embeddable widget (<actual-morph>, createMorph) on its docs page web/embed.html, under
// a strict Content-Security-Policy: the page's <meta> policy, and the same policy as a
// response header on every response so that the solver workers run under it too.
import { expect, test, type Page, type Worker } from '@playwright/test';
import type { ActualMorphElement } from '../web/widget/element';
import { ARTIFACTS, watchProblems } from './helpers';

const STRICT_CSP =
  "default-src 'none'; script-src 'self' 'wasm-unsafe-eval'; worker-src 'self'; connect-src 'self'; style-src 'self'; img-src 'self' data:";

declare global {
  interface Window {
    __csp: string[];
  }
}

/** Serve every response with `csp` as a header and record CSP violations in the page. */
async function withCsp(page: Page, csp: string): Promise<string[]> {
  const routed: string[] = [];
  await page.route('**/*', async (route) => {
    try {
      const res = await route.fetch();
      routed.push(new URL(route.request().url()).pathname);
      await route.fulfill({ response: res, headers: { ...res.headers(), 'content-security-policy': csp } });
    } catch {
      // The page closed while this request was in flight (end of a test).
    }
  });
  await page.addInitScript(() => {
    window.__csp = [];
    document.addEventListener('securitypolicyviolation', (e) => window.__csp.push(`${e.violatedDirective}: ${e.blockedURI}`));
  });
  return routed;
}

/** Track the page's dedicated workers: how many started and how many have ended. */
function trackWorkers(page: Page): { started: Worker[]; closed: Worker[] } {
  const t = { started: [] as Worker[], closed: [] as Worker[] };
  page.on('worker', (w) => {
    t.started.push(w);
    w.on('close', () => t.closed.push(w));
  });
  return t;
}

async function waitSolved(page: Page, id: string, timeout = 25_000): Promise<void> {
  await page.waitForFunction((id) => (document.getElementById(id) as ActualMorphElement | null)?.path != null, id, { timeout });
}

/** The frame the element's clock is on, after `ms` of wall time. */
async function frameAfter(page: Page, id: string, ms: number): Promise<[number, number]> {
  return page.evaluate(
    ([id, ms]) =>
      new Promise<[number, number]>((resolve) => {
        const el = document.getElementById(id) as ActualMorphElement;
        const a = el.frame;
        setTimeout(() => resolve([a, el.frame]), ms);
      }),
    [id, ms] as const,
  );
}

/** Is the element's clock advancing? (frames change within ~0.6 s, allowing for a wrap.) */
async function advancing(page: Page, id: string): Promise<boolean> {
  const [a, b] = await frameAfter(page, id, 600);
  return a !== b;
}

/** Summary of the drawn canvas of a widget: count and centroid of non-background pixels. */
async function drawn(page: Page, id: string, pane = 0): Promise<{ n: number; cx: number; cy: number; hash: number }> {
  return page.evaluate(
    ([id, pane]) => {
      const c = (document.getElementById(id) as ActualMorphElement).shadowRoot!.querySelectorAll<HTMLCanvasElement>('canvas.view-canvas')[
        pane
      ]!;
      const g = document.createElement('canvas');
      g.width = c.width;
      g.height = c.height;
      const ctx = g.getContext('2d', { willReadFrequently: true })!;
      ctx.drawImage(c, 0, 0);
      const d = ctx.getImageData(0, 0, g.width, g.height).data;
      let n = 0;
      let sx = 0;
      let sy = 0;
      let hash = 0;
      for (let y = 0; y < g.height; y += 2)
        for (let x = 0; x < g.width; x += 2) {
          const i = 4 * (y * g.width + x);
          const r = d[i]!;
          const gg = d[i + 1]!;
          const b = d[i + 2]!;
          // Background is #fbfaf7; the body is saturated colour.
          if (Math.max(r, gg, b) - Math.min(r, gg, b) > 40) {
            n++;
            sx += x;
            sy += y;
            hash = (hash * 31 + r + 7 * gg + 13 * b + x) >>> 0;
          }
        }
      return { n, cx: n ? sx / n / g.width : 0, cy: n ? sy / n / g.height : 0, hash };
    },
    [id, pane] as const,
  );
}

async function nextPaint(page: Page): Promise<void> {
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

test.describe('widget on the docs page', () => {
  test('bar and gymnast solve and play under a strict CSP; a broken src shows its error in its box; the others keep playing', async ({
    page,
  }) => {
    test.setTimeout(60_000);
    const routed = await withCsp(page, STRICT_CSP);
    const problems = watchProblems(page);
    const workers = trackWorkers(page);
    await page.goto('/embed.html');

    // The bar is on screen: it solves and plays.
    await waitSolved(page, 'demo-bar');
    const bar = await page.evaluate(() => {
      const el = document.getElementById('demo-bar') as ActualMorphElement;
      return { nFrames: el.nFrames, energy: el.path!.energy, converged: el.path!.report.converged };
    });
    expect(bar.nFrames).toBe(65);
    expect(bar.converged).toBe(true);
    expect(bar.energy).toBeGreaterThan(0);
    await expect.poll(() => advancing(page, 'demo-bar')).toBe(true);
    await page.locator('#demo-bar').screenshot({ path: `${ARTIFACTS}/widget-bar.png` });

    // The gymnast (three keys, 2 × 64 steps) solves in its own worker once on screen, and plays.
    await page.locator('#demo-gymnast').scrollIntoViewIfNeeded();
    await waitSolved(page, 'demo-gymnast');
    expect(await page.evaluate(() => (document.getElementById('demo-gymnast') as ActualMorphElement).nFrames)).toBe(129);
    await expect.poll(() => advancing(page, 'demo-gymnast')).toBe(true);
    // Off screen, the bar pauses (it still means to play: it resumes when back).
    expect(await advancing(page, 'demo-bar')).toBe(false);
    expect(await page.evaluate(() => (document.getElementById('demo-bar') as ActualMorphElement).playing)).toBe(true);
    await page.locator('#demo-gymnast').screenshot({ path: `${ARTIFACTS}/widget-gymnast.png` });

    // A third widget with a broken src: an error inside its own box, an `error` event.
    const errorEvent = page.evaluate(
      () =>
        new Promise<{ code: string; message: string }>((resolve) => {
          const el = document.createElement('actual-morph');
          el.id = 'demo-broken';
          el.setAttribute('controls', '');
          el.addEventListener('error', (e) => resolve((e as CustomEvent<{ code: string; message: string }>).detail));
          // Markup in the src must come out as text, not as elements.
          el.setAttribute('src', 'demos/no-such-<b>problem</b>.json');
          document.getElementById('demo-gymnast')!.after(el);
        }),
    );
    const err = await errorEvent;
    expect(err.code).toBe('load-failed');
    expect(err.message).toContain('no-such-<b>problem</b>.json');
    const box = page.locator('#demo-broken');
    const msg = box.locator('.am-error');
    await expect(msg).toBeVisible();
    await expect(msg).toContainText('Could not load the morph');
    await expect(msg).toContainText('no-such-<b>problem</b>.json');
    await expect(box.locator('.am-error b')).toHaveCount(0);
    const outer = (await box.boundingBox())!;
    const inner = (await msg.boundingBox())!;
    expect(inner.x).toBeGreaterThanOrEqual(outer.x - 0.5);
    expect(inner.y).toBeGreaterThanOrEqual(outer.y - 0.5);
    expect(inner.x + inner.width).toBeLessThanOrEqual(outer.x + outer.width + 0.5);
    expect(inner.y + inner.height).toBeLessThanOrEqual(outer.y + outer.height + 0.5);
    await box.scrollIntoViewIfNeeded();
    await box.screenshot({ path: `${ARTIFACTS}/widget-error.png` });

    // The others are unaffected: the gymnast plays on, the bar resumes when scrolled back.
    await page.locator('#demo-gymnast').scrollIntoViewIfNeeded();
    await expect.poll(() => advancing(page, 'demo-gymnast')).toBe(true);
    await page.locator('#demo-bar').scrollIntoViewIfNeeded();
    await expect.poll(() => advancing(page, 'demo-bar')).toBe(true);
    expect(await page.evaluate(() => (document.getElementById('demo-bar') as ActualMorphElement).error)).toBeNull();

    // Each widget that solved has its own worker (the broken one never needed one), and the
    // workers ran under the policy (served with the header).
    expect(workers.started.length).toBeGreaterThanOrEqual(2);
    expect(
      await page.evaluate(() =>
        [...document.querySelectorAll('actual-morph')].reduce((n, e) => n + (e as ActualMorphElement).workersStarted, 0),
      ),
    ).toBe(workers.started.length);
    expect(await page.evaluate(() => (document.getElementById('demo-broken') as ActualMorphElement).workersStarted)).toBe(0);
    expect(routed.some((p) => /\/assets\/worker-[\w-]+\.js$/.test(p))).toBe(true);
    expect(await page.evaluate(() => window.__csp)).toEqual([]);
    expect(problems.filter((p) => !p.includes('no-such-'))).toEqual([]);
    await page.screenshot({ path: `${ARTIFACTS}/widget-page.png`, fullPage: true });
  });

  test('seek() moves the drawn frame; attributes reflect; compare shows three paths', async ({ page }) => {
    test.setTimeout(60_000);
    await withCsp(page, STRICT_CSP);
    const problems = watchProblems(page);
    await page.goto('/embed.html');
    await waitSolved(page, 'demo-bar');

    await page.evaluate(() => (document.getElementById('demo-bar') as ActualMorphElement).pause());
    const last = await page.evaluate(() => (document.getElementById('demo-bar') as ActualMorphElement).nFrames - 1);
    const frameEvent = page.evaluate(
      (last) =>
        new Promise<number>((resolve) =>
          (document.getElementById('demo-bar') as ActualMorphElement).addEventListener('frame', (e) => {
            const f = (e as CustomEvent<{ frame: number }>).detail.frame;
            if (f === last) resolve(f);
          }),
        ),
      last,
    );
    await page.evaluate(() => (document.getElementById('demo-bar') as ActualMorphElement).seek(0));
    await page.waitForFunction(() => (document.getElementById('demo-bar') as ActualMorphElement).drawnFrame === 0);
    await nextPaint(page);
    const first = await drawn(page, 'demo-bar');
    await page.evaluate((f) => (document.getElementById('demo-bar') as ActualMorphElement).seek(f), last);
    expect(await frameEvent).toBe(last);
    await page.waitForFunction((f) => (document.getElementById('demo-bar') as ActualMorphElement).drawnFrame === f, last);
    await nextPaint(page);
    const end = await drawn(page, 'demo-bar');
    // Straight bar (a horizontal band) → arch: the coloured pixels move and change.
    expect(first.n).toBeGreaterThan(1000);
    expect(end.n).toBeGreaterThan(1000);
    expect(end.hash).not.toBe(first.hash);
    expect(Math.hypot(end.cx - first.cx, end.cy - first.cy)).toBeGreaterThan(0.03);
    await expect(page.locator('#demo-bar').locator('.am-frame')).toHaveText(`${last} / ${last}`);
    await page.locator('#demo-bar').screenshot({ path: `${ARTIFACTS}/widget-bar-last.png` });
    // Back to frame 0 draws the first picture again.
    await page.evaluate(() => (document.getElementById('demo-bar') as ActualMorphElement).seek(0));
    await page.waitForFunction(() => (document.getElementById('demo-bar') as ActualMorphElement).drawnFrame === 0);
    await nextPaint(page);
    expect((await drawn(page, 'demo-bar')).hash).toBe(first.hash);

    // Attributes ↔ properties; a new step count re-solves.
    const inline = page.locator('#demo-inline');
    await inline.scrollIntoViewIfNeeded();
    await waitSolved(page, 'demo-inline');
    expect(await page.evaluate(() => (document.getElementById('demo-inline') as ActualMorphElement).nFrames)).toBe(33);
    await page.evaluate(() => {
      (window as unknown as { firstPath: unknown }).firstPath = (document.getElementById('demo-inline') as ActualMorphElement).path;
    });
    const events = page.evaluate(
      () =>
        new Promise<string[]>((resolve) => {
          const el = document.getElementById('demo-inline') as ActualMorphElement;
          const seen: string[] = [];
          el.addEventListener('progress', () => seen.push('progress'));
          el.addEventListener('solved', () => {
            seen.push('solved');
            resolve(seen);
          });
        }),
    );
    const reflected = await page.evaluate(() => {
      const el = document.getElementById('demo-inline') as ActualMorphElement;
      el.steps = 8;
      el.colour = 'strain';
      el.setAttribute('method', 'lbfgs');
      return {
        steps: el.getAttribute('steps'),
        colour: el.getAttribute('colour'),
        method: el.method,
        loop: el.loop,
        controls: el.controls,
      };
    });
    expect(reflected).toEqual({ steps: '8', colour: 'strain', method: 'lbfgs', loop: true, controls: true });
    await page.waitForFunction(() => (document.getElementById('demo-inline') as ActualMorphElement).nFrames === 9);
    const seen = await events;
    expect(seen.at(-1)).toBe('solved');
    expect(seen.filter((e) => e === 'progress').length).toBeGreaterThan(0);
    expect(await page.evaluate(() => (document.getElementById('demo-inline') as ActualMorphElement).path!.report.method)).toBe('lbfgs');
    await expect(inline.locator('.am-legend')).toBeVisible();
    // Back to the first options: the session kept that path, so it is shown again with no solve.
    // (Through a solve of other options, L-BFGS at 32 steps, left running: it shows no progress.)
    const back = await page.evaluate(
      () =>
        new Promise<{ same: boolean; nFrames: number; method: string }>((resolve) => {
          const el = document.getElementById('demo-inline') as ActualMorphElement;
          const w = window as unknown as { firstPath: unknown; progressAfter: number };
          w.progressAfter = -1;
          el.addEventListener('progress', () => {
            if (w.progressAfter++ >= 0) return;
            el.addEventListener(
              'solved',
              () => resolve({ same: el.path === w.firstPath, nFrames: el.nFrames, method: el.path!.report.method }),
              {
                once: true,
              },
            );
            el.method = 'newton';
          });
          el.steps = null;
        }),
    );
    expect(back).toEqual({ same: true, nFrames: 33, method: 'newton' });
    await page.waitForTimeout(1500);
    expect(await page.evaluate(() => (window as unknown as { progressAfter: number }).progressAfter)).toBe(0);
    await expect(inline.locator('.am-status')).toBeHidden();

    // A mesh the core rejects: its message in the box, an `error` event with the core's code.
    const rejected = await page.evaluate(
      () =>
        new Promise<{ code: string; message: string; quad?: number }>((resolve) => {
          const el = document.createElement('actual-morph');
          el.id = 'demo-rejected';
          el.addEventListener('error', (e) => resolve((e as CustomEvent<{ code: string; message: string; quad?: number }>).detail));
          // Quad 0 runs clockwise.
          el.problem = {
            quads: [[0, 3, 2, 1]],
            keys: [
              [
                [0, 0],
                [1, 0],
                [1, 1],
                [0, 1],
              ],
              [
                [0, 0],
                [2, 0],
                [2, 1],
                [0, 1],
              ],
            ],
          };
          document.getElementById('demo-inline')!.after(el);
        }),
    );
    expect(rejected.code).not.toBe('internal');
    expect(rejected.code).toMatch(/clockwise|orientation|inverted/);
    const rej = page.locator('#demo-rejected .am-error');
    await expect(rej).toBeVisible();
    await expect(rej).toContainText('Could not solve the morph');
    await expect(rej).toContainText(rejected.code);
    await page.locator('#demo-rejected').scrollIntoViewIfNeeded();
    await page.locator('#demo-rejected').screenshot({ path: `${ARTIFACTS}/widget-rejected.png` });

    // It sizes to its box.
    const sized = await page.evaluate(async () => {
      const el = document.getElementById('demo-rejected') as ActualMorphElement;
      el.style.width = '400px';
      el.style.height = '200px';
      await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
      const c = el.shadowRoot!.querySelector<HTMLCanvasElement>('canvas.view-canvas')!;
      const r = c.getBoundingClientRect();
      return { w: r.width, h: r.height, bw: c.width, inner: el.clientWidth, innerH: el.clientHeight, dpr: devicePixelRatio };
    });
    expect(sized.inner).toBeGreaterThan(390); // 400 less the page's border
    expect(sized.w).toBeCloseTo(sized.inner, 0);
    expect(sized.h).toBeGreaterThan(0.7 * sized.innerH);
    expect(sized.h).toBeLessThanOrEqual(sized.innerH);
    expect(sized.bw).toBe(Math.round(sized.inner * Math.min(2, sized.dpr)));

    // Compare: physics, linear blend, ARAP side by side, in sync; the linear blend collapses the bar.
    const cmp = page.locator('#demo-compare');
    await cmp.scrollIntoViewIfNeeded();
    await page.waitForFunction(
      () => Object.keys((document.getElementById('demo-compare') as ActualMorphElement).paths).length === 3,
      undefined,
      { timeout: 25_000 },
    );
    await expect(cmp.locator('canvas.view-canvas')).toHaveCount(3);
    await expect(cmp.locator('.am-label')).toHaveCount(3);
    const e = await page.evaluate(() => {
      const p = (document.getElementById('demo-compare') as ActualMorphElement).paths;
      return {
        physics: p.physics!.worstAreaChange,
        linear: p.linear!.worstAreaChange,
        frames: [p.physics!.nFrames, p.linear!.nFrames, p.arap!.nFrames],
      };
    });
    expect(e.frames).toEqual([33, 33, 33]);
    expect(e.physics).toBeLessThan(0.1);
    expect(e.linear).toBeGreaterThan(0.9);
    await page.evaluate(() => {
      const el = document.getElementById('demo-compare') as ActualMorphElement;
      el.pause();
      el.seek(16);
    });
    await page.waitForFunction(() => (document.getElementById('demo-compare') as ActualMorphElement).drawnFrame === 16);
    await nextPaint(page);
    await cmp.screenshot({ path: `${ARTIFACTS}/widget-compare.png` });
    expect(problems).toEqual([]);
  });

  test('dispose() ends the worker; removing an element frees its worker; the rest plays on', async ({ page }) => {
    test.setTimeout(60_000);
    await withCsp(page, STRICT_CSP);
    const problems = watchProblems(page);
    const workers = trackWorkers(page);
    await page.goto('/embed.html');
    await waitSolved(page, 'demo-bar');
    // Widgets solve once on screen: bring the gymnast and the inline problem into view.
    for (const id of ['demo-gymnast', 'demo-inline']) {
      await page.locator(`#${id}`).scrollIntoViewIfNeeded();
      await waitSolved(page, id);
    }
    const api = page.locator('#api-box');
    await api.scrollIntoViewIfNeeded();
    await expect(page.locator('#api-log')).toContainText(/solved|frame/, { timeout: 25_000 });
    const before = workers.closed.length;
    const live = page.workers().length;
    expect(live).toBeGreaterThanOrEqual(4);

    // createMorph(…).dispose(): the worker ends, the drawing goes.
    await page.getByRole('button', { name: 'dispose()' }).click();
    await expect.poll(() => workers.closed.length).toBe(before + 1);
    await expect(api.locator('canvas')).toHaveCount(0);
    // …and createMorph again gives a fresh widget with a fresh worker.
    await page.getByRole('button', { name: 'createMorph again' }).click();
    await expect(page.locator('#api-log')).toContainText(/solved|frame/, { timeout: 25_000 });
    await expect(api.locator('canvas')).toHaveCount(1);

    // The element's own handle: el.morph.dispose().
    await page.evaluate(() => (document.getElementById('demo-inline') as ActualMorphElement).morph!.dispose());
    await expect.poll(() => workers.closed.length).toBe(before + 2);
    // Removing an element disposes it (its worker ends); moving one does not.
    await page.evaluate(() => {
      const el = document.getElementById('demo-bar') as ActualMorphElement;
      document.querySelector('main')!.prepend(el); // a move
    });
    await page.waitForTimeout(300);
    expect(workers.closed.length).toBe(before + 2);
    expect(await page.evaluate(() => (document.getElementById('demo-bar') as ActualMorphElement).path !== null)).toBe(true);
    await page.evaluate(() => (document.getElementById('demo-gymnast') as ActualMorphElement).remove());
    await expect.poll(() => workers.closed.length).toBe(before + 3);
    expect(page.workers().length).toBe(live - 2);
    // The bar still plays.
    await page.locator('#demo-bar').scrollIntoViewIfNeeded();
    await expect.poll(() => advancing(page, 'demo-bar')).toBe(true);
    expect(problems).toEqual([]);
  });

  test('without wasm-unsafe-eval the worker cannot compile the core: the error shows in the box', async ({ page }) => {
    await withCsp(page, STRICT_CSP.replace(" 'wasm-unsafe-eval'", ''));
    await page.goto('/embed.html');
    const msg = page.locator('#demo-bar .am-error');
    await expect(msg).toBeVisible({ timeout: 20_000 });
    await expect(msg).toContainText(/WebAssembly|wasm/i);
  });
});
