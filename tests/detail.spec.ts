// Detailed shapes (issue 5, the app part) on the real app in headless Chromium: SVG
// outlines imported through the file inputs, the drawn silhouette of the last frame
// compared with the target SVG as the browser itself renders it, named errors for bad
// files, and the image morph's scrub rate.
import { readFileSync, writeFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { ARTIFACTS, expectNoProblems, openApp, pixelAt, seek, solved, watchProblems } from './helpers';

const demoFile = (name: string) => readFileSync(new URL(`../web/demos/${name}`, import.meta.url), 'utf8');
const FIGURE_A = demoFile('figure-a.svg');
const FIGURE_B = demoFile('figure-b.svg');
/** The layer's flat fill colour (web/detail/layer.ts FILL). */
const FILL: [number, number, number] = [0xd9, 0xa4, 0x41];

async function importOutline(page: Page, key: number, name: string, text: string): Promise<void> {
  await page.setInputFiles(`#detail-outline-${key}`, { name, mimeType: 'image/svg+xml', buffer: Buffer.from(text) });
}

interface Overlap {
  app: number;
  target: number;
  both: number;
  iou: number;
  /** |app ∩ target| / |target| */
  ofTarget: number;
}

/**
 * Pixel overlap of the app's drawn silhouette (pixels nearer the fill colour than the
 * background, in the WebGL canvas) and the target SVG rendered by the browser's own SVG
 * renderer at the view's transform (its root viewBox replaced by the world rectangle on
 * screen, y flipped: SVG user units are world units with y down).
 */
async function overlap(page: Page, svg: string): Promise<Overlap> {
  return page.evaluate(
    async ({ svg, fill }) => {
      const c = document.querySelector<HTMLCanvasElement>('#morph-view canvas.view-canvas')!;
      const r = c.getBoundingClientRect();
      const W = c.width;
      const H = c.height;
      // World → device pixels from two points of the app's own projection.
      const [x0, y0] = window.__morph.pageXY(0, 0);
      const [x1, y1] = window.__morph.pageXY(1, 1);
      const sx = ((x1 - x0) * W) / r.width;
      const sy = ((y0 - y1) * H) / r.height;
      const ox = ((x0 - r.left) * W) / r.width;
      const oy = ((y0 - r.top) * H) / r.height;
      const left = -ox / sx;
      const top = oy / sy; // world y at the canvas top
      const doc = new DOMParser().parseFromString(svg, 'image/svg+xml');
      const root = doc.documentElement;
      root.setAttribute('viewBox', `${left} ${-top} ${W / sx} ${H / sy}`);
      root.setAttribute('width', String(W));
      root.setAttribute('height', String(H));
      root.setAttribute('preserveAspectRatio', 'none');
      const url = URL.createObjectURL(new Blob([new XMLSerializer().serializeToString(doc)], { type: 'image/svg+xml' }));
      const img = new Image();
      await new Promise<void>((ok, bad) => {
        img.onload = () => ok();
        img.onerror = () => bad(new Error('target SVG did not load'));
        img.src = url;
      });
      const t = document.createElement('canvas');
      t.width = W;
      t.height = H;
      const tg = t.getContext('2d')!;
      tg.drawImage(img, 0, 0, W, H);
      const target = tg.getImageData(0, 0, W, H).data;
      const a = document.createElement('canvas');
      a.width = W;
      a.height = H;
      const ag = a.getContext('2d')!;
      ag.drawImage(c, 0, 0);
      const app = ag.getImageData(0, 0, W, H).data;
      const bg = [0xfb, 0xfa, 0xf7];
      let nA = 0;
      let nT = 0;
      let both = 0;
      for (let i = 0; i < W * H; i++) {
        const [R, G, B] = [app[4 * i]!, app[4 * i + 1]!, app[4 * i + 2]!];
        const dF = (R - fill[0]) ** 2 + (G - fill[1]) ** 2 + (B - fill[2]) ** 2;
        const dB = (R - bg[0]!) ** 2 + (G - bg[1]!) ** 2 + (B - bg[2]!) ** 2;
        const inA = dF < dB;
        const inT = target[4 * i + 3]! >= 128;
        if (inA) nA++;
        if (inT) nT++;
        if (inA && inT) both++;
      }
      URL.revokeObjectURL(url);
      return { app: nA, target: nT, both, iou: both / (nA + nT - both), ofTarget: both / nT };
    },
    { svg, fill: FILL },
  );
}

interface ScrubRate {
  scrubFrames: number;
  drawn: number;
  detailUpdates: number;
  seconds: number;
  fps: number;
  frameMsMedian: number;
  frameMsP95: number;
  updateMsMedian: number;
  updateMsP95: number;
  canvas: number[];
  devicePixelRatio: number;
}

/** Scrub one frame per requestAnimationFrame, back and forth, for `ms`; rAF timing. */
async function scrubRate(page: Page, ms: number): Promise<ScrubRate> {
  return page.evaluate(async (ms) => {
    const s = document.querySelector<HTMLInputElement>('#scrub')!;
    const n = window.__morph.nFrames;
    const drawn0 = window.__morph.drawn;
    const updates0 = window.__detail.updateMs.length;
    const gaps: number[] = [];
    let f = Number(s.value);
    let dir = 1;
    let last = performance.now();
    const t0 = last;
    let frames = 0;
    await new Promise<void>((done) => {
      const tick = (now: number) => {
        if (frames > 0) gaps.push(now - last);
        last = now;
        if (now - t0 > ms) return done();
        if (f + dir > n - 1 || f + dir < 0) dir = -dir;
        f += dir;
        s.value = String(f);
        s.dispatchEvent(new Event('input'));
        frames++;
        requestAnimationFrame(tick);
      };
      requestAnimationFrame(tick);
    });
    const sorted = [...gaps].sort((a, b) => a - b);
    const upd = window.__detail.updateMs.slice(updates0).sort((a, b) => a - b);
    const q = (a: number[], p: number) => a[Math.min(a.length - 1, Math.floor(p * a.length))] ?? NaN;
    const c = document.querySelector<HTMLCanvasElement>('#morph-view canvas.view-canvas')!;
    return {
      scrubFrames: frames,
      drawn: window.__morph.drawn - drawn0,
      detailUpdates: upd.length,
      seconds: (last - t0) / 1000,
      fps: gaps.length / (gaps.reduce((a, b) => a + b, 0) / 1000),
      frameMsMedian: q(sorted, 0.5),
      frameMsP95: q(sorted, 0.95),
      updateMsMedian: q(upd, 0.5),
      updateMsP95: q(upd, 0.95),
      canvas: [c.width, c.height],
      devicePixelRatio: window.devicePixelRatio,
    };
  }, ms);
}

async function showOnly(page: Page, on: { outline: boolean; fill: boolean; image: boolean; mesh: boolean }): Promise<void> {
  for (const [k, v] of Object.entries(on)) await page.locator(`#detail-${k}`).setChecked(v);
}

test('two SVG outlines imported per key: the last frame’s drawn silhouette matches the target SVG (IoU ≥ 95 %)', async ({ page }) => {
  test.setTimeout(60_000);
  const problems = watchProblems(page);
  await openApp(page);
  // The coarse gymnast mesh (no detail of its own).
  await page.click('[data-demo=gymnast-ab]');
  await solved(page, 2, 30_000);
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'off');
  await importOutline(page, 0, 'figure-a.svg', FIGURE_A);
  await expect(page.locator('#detail-status')).toContainText('Import an outline for key B');
  await importOutline(page, 1, 'figure-b.svg', FIGURE_B);
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on');
  await expect(page.locator('#detail-status')).toContainText('boundary edges');
  await expect(page.locator('.detail-key').nth(1)).toContainText('figure-b.svg');
  // Solve again, then scrub to the last frame with only the filled shape drawn.
  await page.click('#solve');
  await solved(page, 3, 30_000);
  await showOnly(page, { outline: false, fill: true, image: false, mesh: false });
  const last = await page.evaluate(() => window.__morph.nFrames - 1);
  expect(last).toBe(64);
  await seek(page, last);
  await page.screenshot({ path: `${ARTIFACTS}/detail-import-last.png` });
  const atB = await overlap(page, FIGURE_B);
  // The same drawing against the other key's outline must not pass (the check can fail).
  const againstA = await overlap(page, FIGURE_A);
  await seek(page, 0);
  const atA = await overlap(page, FIGURE_A);
  await seek(page, 32);
  await page.screenshot({ path: `${ARTIFACTS}/detail-import-mid.png` });
  // Images per key through the file inputs: solid red on A, solid blue on B; half way the
  // image morph dissolves them (the flat fill gives way to the images).
  const png = async (colour: string) =>
    Buffer.from(
      await page.evaluate((colour) => {
        const c = document.createElement('canvas');
        c.width = c.height = 64;
        const g = c.getContext('2d')!;
        g.fillStyle = colour;
        g.fillRect(0, 0, 64, 64);
        return c.toDataURL('image/png').split(',')[1]!;
      }, colour),
      'base64',
    );
  await page.locator('#detail-image').setChecked(true);
  await page.setInputFiles('#detail-image-0', { name: 'red.png', mimeType: 'image/png', buffer: await png('#ff0000') });
  await page.setInputFiles('#detail-image-1', { name: 'blue.png', mimeType: 'image/png', buffer: await png('#0000ff') });
  await page.waitForFunction(() => window.__detail.grid !== null, null, { timeout: 20_000 });
  await expect(page.locator('.detail-key').nth(1)).toContainText('blue.png');
  const centre = async () => {
    const [x, y] = await page.evaluate(() => {
      const r = window.__morph.result!;
      const o = window.__morph.frame * r.nNodes * 2;
      return window.__morph.pageXY((r.frames[o + 4]! + r.frames[o + 24]!) / 2, (r.frames[o + 5]! + r.frames[o + 25]!) / 2);
    });
    return pixelAt(page, x, y);
  };
  await seek(page, 0);
  const c0 = await centre();
  await seek(page, 32);
  const c32 = await centre();
  await seek(page, 64);
  const c64 = await centre();
  expect(c0[0]).toBeGreaterThan(200);
  expect(c0[2]).toBeLessThan(60);
  expect(c64[2]).toBeGreaterThan(200);
  expect(c64[0]).toBeLessThan(60);
  expect(Math.abs(c32[0] - c32[2])).toBeLessThan(40);
  expect(c32[0]).toBeGreaterThan(90);
  writeFileSync(
    `${ARTIFACTS}/detail-overlap.json`,
    JSON.stringify({ lastFrameVsB: atB, lastFrameVsA: againstA, firstFrameVsA: atA }, null, 2),
  );
  expect(atB.target).toBeGreaterThan(20_000);
  expect(atB.iou).toBeGreaterThanOrEqual(0.95);
  expect(atB.ofTarget).toBeGreaterThanOrEqual(0.95);
  expect(atA.iou).toBeGreaterThanOrEqual(0.95);
  expect(againstA.iou).toBeLessThan(0.8);
  expectNoProblems(problems.filter((p) => !p.includes('GPU stall')));
});

test('SVG import: basic shapes, composed transforms, y flipped; hidden and <defs> content skipped', async ({ page }) => {
  await page.goto('/');
  const svg = `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 -10 20 10">
    <defs><rect id="unused" width="100" height="100"/></defs>
    <g transform="translate(10 0)"><rect transform="rotate(90)" x="0" y="0" width="2" height="1"/></g>
    <g transform="matrix(2 0 0 1 0 0)"><g transform="translate(1 1)"><polygon points="0,0 1,0 0,1"/></g></g>
    <circle cx="5" cy="5" r="1" transform="scale(1 2)"/>
    <rect x="0" y="0" width="4" height="2" rx="1" transform="translate(0 -8)"/>
    <path d="M0 0h50v50z" display="none"/>
    <line x1="0" y1="0" x2="1" y2="1"/>
  </svg>`;
  const r = await page.evaluate(async (svg) => window.__detail.parseSvg(svg), svg);
  if (!('rings' in r)) throw new Error(`import failed: ${r.message}`);
  expect(r.rings).toHaveLength(4);
  const box = (ring: number[]) => {
    const xs = ring.filter((_, i) => i % 2 === 0);
    const ys = ring.filter((_, i) => i % 2 === 1);
    return [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)].map((v) => Math.round(v * 1000) / 1000 + 0); // + 0: no −0
  };
  // rect 2×1 rotated by 90° about the origin, moved by (10, 0), y flipped.
  expect(r.rings[0]).toHaveLength(8);
  expect(box(r.rings[0]!)).toEqual([9, -2, 10, 0]);
  // Triangle (0,0) (1,0) (0,1) moved by (1,1) then x doubled: (2,1) (4,1) (2,2) → y flipped.
  expect(box(r.rings[1]!)).toEqual([2, -2, 4, -1]);
  // Circle at (5, 5) r 1, y scaled by 2: an ellipse around (5, 10) → (5, −10).
  // (Flattened to the importer's chord tolerance, 0.004 in world units, scaled by the transform.)
  box(r.rings[2]!).forEach((v, i) => {
    expect(Math.abs(v - [4, -12, 6, -8][i]!)).toBeLessThan(0.02);
  });
  // Rounded rect 4×2 at (0, −8): y from 8 down to 6 after the flip.
  box(r.rings[3]!).forEach((v, i) => {
    expect(Math.abs(v - [0, 6, 4, 8][i]!)).toBeLessThan(0.01);
  });
  expect(r.warnings.join(' ')).toContain('<line> encloses no area');
  expect(r.viewBox).toEqual({ minX: 0, maxX: 20, minY: 0, maxY: 10 });
});

test('bad SVG files get named, specific errors; the coarse drawing stays', async ({ page }) => {
  await openApp(page);
  await page.click('[data-demo=gymnast-ab]');
  await solved(page, 2, 30_000);
  await importOutline(page, 0, 'broken.svg', '<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0 L1 0 L1 x Z"/></svg>');
  await expect(page.locator('#detail-status')).toContainText('broken.svg: <path> at character');
  await expect(page.locator('#detail-status')).toHaveAttribute('data-state', 'error');
  expect(await page.evaluate(() => window.__detail.error?.code)).toBe('malformed-svg-path');
  await importOutline(page, 0, 'notxml.svg', '<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0"</svg>');
  await expect(page.locator('#detail-status')).toContainText('not a well-formed SVG');
  await importOutline(
    page,
    0,
    'empty.svg',
    '<svg xmlns="http://www.w3.org/2000/svg"><line x1="0" y1="0" x2="3" y2="3"/><text>hi</text></svg>',
  );
  await expect(page.locator('#detail-status')).toContainText('no closed shape');
  expect(await page.evaluate(() => window.__detail.error?.code)).toBe('empty-outline');
  // An outline far from the mesh: the core's outline-not-covered, named by key.
  await importOutline(page, 0, 'far.svg', '<svg xmlns="http://www.w3.org/2000/svg"><circle cx="40" cy="40" r="3"/></svg>');
  await importOutline(page, 1, 'figure-b.svg', FIGURE_B);
  await expect(page.locator('#detail-status')).toContainText('Key A:');
  expect(await page.evaluate(() => window.__detail.error?.code)).toBe('outline-not-covered');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'off');
  // "Fit to the key's mesh" places an outline drawn at another scale.
  // "Fit to mesh" places outlines drawn at another scale and place (area and centre of the key's mesh).
  await page.click('[data-demo=vase]');
  await solved(page, 3, 30_000);
  await importOutline(page, 0, 'big-disk.svg', demoFile('vase-disk.svg').replace('translate(0 -2.85)', 'translate(100 50) scale(40)'));
  await importOutline(page, 1, 'big-vase.svg', demoFile('vase.svg').replace('scale(0.02)', 'translate(-30 20) scale(0.8)'));
  await expect(page.locator('#detail-status')).toContainText('fit to mesh');
  await page.selectOption('#detail-place', 'fit');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on');
  // Drawing key A's outline by hand: a circle traced with the mouse around the disk key.
  const builds = await page.evaluate(() => window.__detail.builds);
  await page.click('#detail-draw-0');
  await expect(page.locator('.detail-draw')).toBeVisible();
  await page.waitForFunction(() => window.__morph.frame === 0);
  const ring = await page.evaluate(() =>
    Array.from({ length: 73 }, (_, i) =>
      window.__morph.pageXY(2.03 * Math.cos((i * Math.PI) / 36), 2.85 + 2.03 * Math.sin((i * Math.PI) / 36)),
    ),
  );
  await page.mouse.move(ring[0]![0], ring[0]![1]);
  await page.mouse.down();
  for (const [x, y] of ring.slice(1)) await page.mouse.move(x, y);
  await page.mouse.up();
  await expect(page.locator('.detail-draw')).toHaveCount(0);
  await page.waitForFunction((n) => window.__detail.builds > n, builds);
  await expect(page.locator('.detail-key').nth(0)).toContainText('drawn outline');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on');
  await expect(page.locator('#detail-status')).toHaveAttribute('data-state', 'ready');
});

test('image morph: both key images warped through the correspondence and cross-dissolved; scrub rate measured', async ({ page }) => {
  test.setTimeout(60_000);
  const problems = watchProblems(page);
  await openApp(page);
  await page.click('[data-demo=figure-detail]');
  await solved(page, 2, 30_000);
  await page.waitForFunction(() => window.__detail.grid !== null, null, { timeout: 30_000 });
  await page.click('#play'); // pause
  await expect(page.locator('body')).toHaveAttribute('data-playing', 'false');
  // The torso's colour: red leotard at key A, blue at key B, a mix half way.
  const torso = async () =>
    page.evaluate(() => {
      const r = window.__morph.result!;
      const f = window.__morph.frame;
      const o = f * r.nNodes * 2;
      // Node 2 (1, 1) and node 12 (2, 2) of the gymnast mesh: the torso's inner square.
      const [x, y] = [(r.frames[o + 4]! + r.frames[o + 24]!) / 2, (r.frames[o + 5]! + r.frames[o + 25]!) / 2 - 0.2];
      const [px, py] = window.__morph.pageXY(x, y);
      const c = document.querySelector<HTMLCanvasElement>('#morph-view canvas.view-canvas')!;
      const b = c.getBoundingClientRect();
      const g = document.createElement('canvas');
      g.width = c.width;
      g.height = c.height;
      const ctx = g.getContext('2d')!;
      ctx.drawImage(c, 0, 0);
      const d = ctx.getImageData(
        Math.round(((px - b.left) * c.width) / b.width),
        Math.round(((py - b.top) * c.height) / b.height),
        1,
        1,
      ).data;
      return [d[0]!, d[1]!, d[2]!];
    });
  await seek(page, 0);
  const red = await torso();
  await page.screenshot({ path: `${ARTIFACTS}/detail-image-0.png` });
  await seek(page, 32);
  const mid = await torso();
  await page.screenshot({ path: `${ARTIFACTS}/detail-image-32.png` });
  await seek(page, 64);
  const blue = await torso();
  await page.screenshot({ path: `${ARTIFACTS}/detail-image-64.png` });
  expect(red[0]).toBeGreaterThan(150);
  expect(red[2]).toBeLessThan(100);
  expect(blue[2]).toBeGreaterThan(150);
  expect(blue[0]).toBeLessThan(100);
  expect(mid[0]).toBeGreaterThan(blue[0]! + 30);
  expect(mid[2]).toBeGreaterThan(red[2]! + 30);
  // Scrub: one frame per animation frame, back and forth; the same with the image morph
  // off (outline + fill) and with no detail (the coarse patches), for comparison.
  const image = await scrubRate(page, 3000);
  await page.locator('#detail-image').setChecked(false);
  const outlineFill = await scrubRate(page, 2000);
  await page.locator('#detail-image').setChecked(true);
  await page.click('#detail-clear');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'off');
  const coarse = await scrubRate(page, 2000);
  const m = {
    ...image,
    outlineFill,
    coarse,
    grid: await page.evaluate(() => window.__detail.grid),
    buildMs: await page.evaluate(() => window.__detail.buildMs),
  };
  const load = readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).map(Number);
  const record = {
    demo: 'figure-detail',
    what: 'image morph on, scrubbing one frame per requestAnimationFrame (headless Chromium, SwiftShader WebGL)',
    ...m,
    loadAverage: load,
    at: new Date().toISOString(),
  };
  writeFileSync(`${ARTIFACTS}/timings-detail.json`, JSON.stringify(record, null, 2));
  console.log(
    `image-morph scrub: ${m.fps.toFixed(1)} fps (frame ${m.frameMsMedian.toFixed(1)} ms median, detail update ${m.updateMsMedian.toFixed(2)} ms median) over ${m.scrubFrames} frames; ` +
      `outline+fill ${outlineFill.fps.toFixed(1)} fps; coarse app ${coarse.fps.toFixed(1)} fps; load ${load.join(' ')}`,
  );
  expect(m.detailUpdates).toBeGreaterThan(m.scrubFrames * 0.9);
  expect(m.drawn).toBeGreaterThanOrEqual(m.scrubFrames);
  expect(coarse.detailUpdates).toBe(0);
  // A regression guard, not a benchmark: software WebGL under other builds' load varies by
  // 2×; the image morph draws ~3× the coarse app's triangles, measured 0.44–0.96 of its rate.
  expect(m.fps).toBeGreaterThan(0.3 * coarse.fps);
  expectNoProblems(problems.filter((p) => !p.includes('GPU stall')));
});
