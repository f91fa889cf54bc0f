// The newcomer and the teacher (issue 14): feedback over the view, files that are refused
// without harm, editor hints, small screens, onboarding, accessibility, reload.
import { readFileSync } from 'node:fs';
import { expect, test, type Page } from '@playwright/test';
import { ARTIFACTS, drawnBox, openApp, solidPng, solved } from './helpers';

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

test('the solve card shows where the user is: after Refine in the editor and after a reload that re-solves', async ({ page }) => {
  await openApp(page);
  const card = page.locator('#hud .solve-card');
  // A slow method, cancelled at once: the kept path stays the Newton one.
  await setControl(page, '#method', 'gradient');
  await expect(card).toBeVisible();
  await page.click('#hud-cancel');
  await expect(card).toBeHidden();
  // Refine in the editor: the card over the preview, with the ladder and Cancel.
  await page.click('[data-mode=edit]');
  await page.click('[data-act=refine]');
  await expect(card).toBeVisible();
  await expect(card).toContainText('iteration', { timeout: 10_000 });
  await expect(card.locator('.ladder span')).not.toHaveCount(0);
  await expect(card.locator('#hud-cancel')).toBeInViewport({ ratio: 1 });
  await page.screenshot({ path: `${ARTIFACTS}/ux/solving-refine.png` });
  await page.click('#hud-cancel');
  await expect(card).toBeHidden();
  // A reload: the kept path was solved with other inputs (Newton, unrefined), so it solves again, on screen.
  await page.reload();
  await expect(card).toBeVisible({ timeout: 10_000 });
  await expect(card).toContainText('iteration', { timeout: 10_000 });
  await expect(card).toBeInViewport({ ratio: 1 });
  await page.screenshot({ path: `${ARTIFACTS}/ux/solving-reload.png` });
  await page.click('#hud-cancel');
  await expect(card).toBeHidden();
  await expect(page.locator('#status')).toContainText('cancelled');
});

const BAR = JSON.parse(readFileSync(new URL('../web/demos/bar-arch.json', import.meta.url), 'utf8')) as {
  quads: number[][];
  keys: number[][][];
};

function file(name: string, o: unknown) {
  return { name, mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(o)) };
}

test('a refused problem file leaves the project and the autosave untouched and shows the core’s (the CLI’s) message', async ({ page }) => {
  await openApp(page);
  const project = () => page.evaluate(() => JSON.stringify(window.__morph.editor()));
  const autosave = () => page.evaluate(() => localStorage.getItem('actual-morph/autosave/v1'));
  const [p0, a0, solves0] = [await project(), await autosave(), await page.evaluate(() => window.__morph.solves)];
  expect(a0).not.toBeNull();
  const banner = page.locator('#banner');
  // The two files; the messages are the `morph` CLI's (target/…/morph linear FILE).
  const half = {
    format: 'actual-morph/problem',
    version: 1,
    quads: [[0, 1, 2, 3]],
    keys: [
      [
        [0, 0],
        [1, 0],
        [1, 1],
        [0, 1],
      ],
      [
        [0, 0],
        [1, 0],
        [1, 1],
      ],
    ],
  };
  await page.setInputFiles('#open-file', file('half.json', half));
  await expect(banner).toContainText('Cannot open “half.json”: key 1 has 3 nodes, key 0 has 4');
  await expect(banner).toContainText('Your project is unchanged');
  const bar21 = { format: 'actual-morph/problem', version: 1, ...BAR, keys: [BAR.keys[0], BAR.keys[1]!.slice(0, 21)] };
  await page.setInputFiles('#open-file', file('bar21.json', bar21));
  await expect(banner).toContainText('key 1 has 21 nodes, key 0 has 24');
  for (const [w, h] of SIZES) {
    await page.setViewportSize({ width: w, height: h });
    await page.screenshot({ path: `${ARTIFACTS}/ux/file-refused-${w}.png` });
  }
  await page.setViewportSize({ width: 1280, height: 800 });
  expect(await project()).toBe(p0);
  expect(await autosave()).toBe(a0);
  expect(await page.evaluate(() => window.__morph.solves)).toBe(solves0);
  // Closed by its button.
  await banner.locator('.banner-close').click();
  await expect(banner).toBeHidden();
  // A geometric error is the core's too, numbered as in the file.
  const cw = { format: 'actual-morph/problem', version: 1, ...BAR, quads: BAR.quads.map((q, i) => (i === 12 ? [...q].reverse() : q)) };
  await page.setInputFiles('#open-file', file('cw.json', cw));
  await expect(banner).toContainText('quad 12 of key 0 is clockwise');
  expect(await project()).toBe(p0);
  // A good file opens, and the banner about the bad one clears.
  await page.setInputFiles('#open-file', file('bar.json', { format: 'actual-morph/problem', version: 1, ...BAR }));
  await expect(banner).toBeHidden();
  await solved(page, solves0 + 1);
});

test('outline files: a picture or a non-XML file gets a clean one-line message in the detail row', async ({ page }) => {
  await openApp(page);
  const status = page.locator('#detail-status');
  await page.setInputFiles('#detail-outline-0', {
    name: 'photo.png',
    mimeType: 'image/png',
    buffer: Buffer.from([0x89, 0x50, 0x4e, 0x47, 0, 0]),
  });
  await expect(status).toContainText('photo.png is a picture, not an SVG outline');
  await page.setInputFiles('#detail-outline-0', { name: 'notes.svg', mimeType: 'image/svg+xml', buffer: Buffer.from('just some words') });
  await expect(status).toContainText('not an SVG file');
  await page.setInputFiles('#detail-outline-0', {
    name: 'cut.svg',
    mimeType: 'image/svg+xml',
    buffer: Buffer.from('<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0"</svg>'),
  });
  await expect(status).toContainText(/not a well-formed SVG \(XML\) file: error on line 1 at column \d+/);
  await expect(status).not.toContainText('This page contains');
  await expect(status).not.toContainText('Below is');
  // The row's message is laid out as text, not a one-word column.
  const info = page.locator('.detail-key').first().locator('.detail-info.bad');
  const box = (await info.boundingBox())!;
  expect(box.width).toBeGreaterThan(150);
  await info.scrollIntoViewIfNeeded();
  await page.screenshot({ path: `${ARTIFACTS}/ux/outline-refused-1280.png` });
});

test('building a mesh: neutral next-step hints in the editor’s numbering, no red until a real error', async ({ page }) => {
  await openApp(page);
  await page.click('[data-mode=edit]');
  await page.click('[data-act=new]');
  const hint = page.locator('.editor-hint');
  const red = page.locator('.callout:visible, #banner[data-kind=error]:visible, #status[data-state=error]');
  await expect(hint).toHaveText('No points yet: click on the source pane to place point 1.');
  const src = (await page.locator('.pane[data-side=source] svg').boundingBox())!;
  const tgt = (await page.locator('.pane[data-side=target] svg').boundingBox())!;
  const at = (b: typeof src, dx: number, dy: number) => [b.x + b.width / 2 + dx, b.y + b.height / 2 + dy] as const;
  const square: [number, number][] = [
    [-50, 40],
    [50, 40],
    [50, -40],
    [-50, -40],
  ];
  for (const [dx, dy] of square) await page.mouse.click(...at(src, dx, dy));
  await expect(hint).toHaveText('Point 1 is not placed in key B yet: click on that key’s pane to place it.');
  for (const [dx, dy] of square) await page.mouse.click(...at(tgt, dx + 10, dy));
  await expect(hint).toHaveText('4 points (1–4) in no quad yet: choose “Quad” and click four points to join them.');
  await expect(red).toHaveCount(0);
  await page.click('[data-tool=quad]');
  const dot = (n: number) => page.locator(`.pane[data-side=source] [data-node="${n}"] .dot`);
  await dot(0).click();
  await dot(1).click();
  await expect(hint).toHaveText('Quad: 2 of 4 points picked (1, 2); pick 2 more.');
  await dot(2).click();
  await dot(3).click();
  await solved(page, 2);
  await expect(hint).toBeHidden();
  // Two more points: a state on the way to the next quad, not the core's "unused node" error.
  await page.click('[data-tool=point]');
  await page.mouse.click(...at(src, 110, 40));
  await page.mouse.click(...at(src, 110, -40));
  await page.mouse.click(...at(tgt, 120, 40));
  await page.mouse.click(...at(tgt, 120, -40));
  await expect(hint).toHaveText('2 points (5, 6) in no quad yet: place 2 more, then choose “Quad” and click four points to join them.');
  await expect(red).toHaveCount(0);
  await expect(page.locator('body')).toHaveAttribute('data-error', 'incomplete');
  for (const [w, h] of SIZES) {
    await page.setViewportSize({ width: w, height: h });
    await page.screenshot({ path: `${ARTIFACTS}/ux/editor-hint-${w}.png` });
  }
  // Reloaded half-built: the editor opens with the same hint; the view says why it is empty.
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.reload();
  await expect(page.locator('body')).toHaveAttribute('data-mode', 'edit');
  await expect(hint).toContainText('2 points (5, 6) in no quad yet');
  await expect(page.locator('#view-label')).toContainText('Nothing solved yet');
  await expect(red).toHaveCount(0);
  await page.screenshot({ path: `${ARTIFACTS}/ux/editor-reloaded-1280.png` });
});

/** Controls that stick out of the viewport (the demo row scrolls inside itself). */
async function outside(page: Page): Promise<string[]> {
  return page.evaluate(() => {
    const w = document.documentElement.clientWidth;
    const out: string[] = [];
    for (const e of document.querySelectorAll<HTMLElement>(
      'header button, header summary, footer button, footer select, footer input, .editor-tools button, .editor-tools input, .pane-head button, .pane-head select',
    )) {
      if (e.closest('.demos') || !e.offsetParent) continue;
      const r = e.getBoundingClientRect();
      if (r.left < -0.5 || r.right > w + 0.5) out.push(`${e.id || e.textContent} ${Math.round(r.left)}–${Math.round(r.right)}`);
    }
    return out;
  });
}

test('phone (390 px): no horizontal overflow in any mode, the panel is a drawer, the controls wrap', async ({ page }) => {
  await page.setViewportSize({ width: 390, height: 844 });
  await openApp(page);
  const width = () => page.evaluate(() => [document.documentElement.scrollWidth, document.body.scrollWidth, window.innerWidth]);
  expect(await width()).toEqual([390, 390, 390]);
  expect(await outside(page)).toEqual([]);
  await expect(page.locator('#panel')).toBeHidden();
  await page.screenshot({ path: `${ARTIFACTS}/ux/phone-morph-390.png` });
  await page.click('#panel-toggle');
  await expect(page.locator('#panel')).toBeVisible();
  await expect(page.locator('#panel-toggle')).toHaveAttribute('aria-expanded', 'true');
  await expect(page.locator('#panel-close')).toBeFocused();
  await page.waitForTimeout(300);
  expect(await width()).toEqual([390, 390, 390]);
  await page.screenshot({ path: `${ARTIFACTS}/ux/phone-drawer-390.png` });
  await page.keyboard.press('Escape');
  await expect(page.locator('#panel')).toBeHidden();
  await expect(page.locator('#panel-toggle')).toBeFocused();
  // A press beside the open drawer closes it too.
  await page.click('#panel-toggle');
  await expect(page.locator('#panel')).toBeVisible();
  await page.mouse.click(20, 400);
  await expect(page.locator('#panel')).toBeHidden();
  await page.click('[data-mode=compare]');
  await expect(page.locator('body')).toHaveAttribute('data-compare', 'ready');
  expect(await width()).toEqual([390, 390, 390]);
  expect(await outside(page)).toEqual([]);
  await page.screenshot({ path: `${ARTIFACTS}/ux/phone-compare-390.png` });
  await page.click('[data-mode=edit]');
  await page.waitForTimeout(200);
  expect(await width()).toEqual([390, 390, 390]);
  expect(await outside(page)).toEqual([]);
  const pane = (await page.locator('.pane[data-side=target] svg').boundingBox())!;
  expect(pane.height).toBeGreaterThan(120);
  await page.screenshot({ path: `${ARTIFACTS}/ux/phone-edit-390.png` });
});

test('1024×640: the editor gets the width (panel in a drawer) and usable panes', async ({ page }) => {
  await page.setViewportSize({ width: 1024, height: 640 });
  await openApp(page);
  await expect(page.locator('#panel')).toBeVisible();
  await page.click('[data-mode=edit]');
  await page.waitForTimeout(300);
  await expect(page.locator('#panel')).toBeHidden();
  expect(await outside(page)).toEqual([]);
  const pane = (await page.locator('.pane[data-side=target] svg').boundingBox())!;
  expect(pane.width).toBeGreaterThan(420);
  expect(pane.height).toBeGreaterThan(220);
  await page.screenshot({ path: `${ARTIFACTS}/ux/edit-1024.png` });
  await page.click('#panel-toggle');
  await expect(page.locator('#panel')).toBeVisible();
  await page.waitForTimeout(300);
  await page.screenshot({ path: `${ARTIFACTS}/ux/edit-drawer-1024.png` });
  await page.click('[data-mode=morph]');
  await expect(page.locator('#panel')).toBeVisible();
});

test('first visit: a welcome with a one-click tour (demo → compare → edit); Help and About', async ({ page }) => {
  await openApp(page);
  const card = page.locator('.tour-card');
  await expect(card).toBeVisible();
  await expect(card).toContainText('Welcome to Actual Morph');
  for (const [w, h] of SIZES) {
    await page.setViewportSize({ width: w, height: h });
    await expect(card).toBeInViewport({ ratio: 1 });
    await page.screenshot({ path: `${ARTIFACTS}/ux/welcome-${w}.png` });
  }
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.click('[data-tour=next]');
  await expect(card).toContainText('Tour 1 of 3');
  await expect(page.locator('body')).toHaveAttribute('data-mode', 'morph');
  await expect(page.locator('body')).toHaveAttribute('data-playing', 'true');
  await page.click('[data-tour=next]');
  await expect(card).toContainText('Tour 2 of 3');
  await expect(page.locator('body')).toHaveAttribute('data-mode', 'compare');
  await expect(page.locator('body')).toHaveAttribute('data-compare', 'ready');
  await expect(card).toBeInViewport({ ratio: 1 });
  await page.screenshot({ path: `${ARTIFACTS}/ux/tour-compare-1280.png` });
  await page.click('[data-tour=next]');
  await expect(card).toContainText('Tour 3 of 3');
  await expect(page.locator('body')).toHaveAttribute('data-mode', 'edit');
  await page.screenshot({ path: `${ARTIFACTS}/ux/tour-edit-1280.png` });
  await page.click('[data-tour=next]');
  await expect(card).toBeHidden();
  // Help: shortcuts, U, metrics, colours, ARAP, the embed docs; Esc closes it.
  await page.click('#open-help');
  const help = page.locator('#help');
  await expect(help).toBeVisible();
  for (const t of ['Keyboard', 'What U means', 'worst area change', 'strain-energy density', 'ARAP']) await expect(help).toContainText(t);
  await expect(help.locator('a[href="./embed.html"]')).toHaveCount(1);
  for (const [w, h] of SIZES) {
    await page.setViewportSize({ width: w, height: h });
    await page.screenshot({ path: `${ARTIFACTS}/ux/help-${w}.png` });
  }
  await page.keyboard.press('Escape');
  await expect(help).toBeHidden();
  await page.click('#open-about');
  const about = page.locator('#about');
  await expect(about).toContainText('Actual Morphing: A Physics-Based Approach to Blending');
  await expect(about).toContainText('Shi-Min Hu, Chen-Feng Li, Hui Zhang');
  await page.screenshot({ path: `${ARTIFACTS}/ux/about-390.png` });
  await about.locator('.doc-close').click();
  await expect(about).toBeHidden();
  // The tour starts from Help too; the welcome does not come back.
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.reload();
  await expect(page.locator('body')).toHaveAttribute('data-restored', 'true');
  await expect(card).toBeHidden();
  await page.click('#open-help');
  await page.click('#help [data-tour=start]');
  await expect(help).toBeHidden();
  await expect(card).toContainText('Tour 1 of 3');
});

const demoSvg = (name: string) => readFileSync(new URL(`../web/demos/${name}`, import.meta.url), 'utf8');

test('reload shows the kept path at once and re-solves only when the inputs changed; user outlines and images come back', async ({
  page,
}) => {
  test.setTimeout(60_000);
  await openApp(page);
  await page.click('[data-demo=gymnast-ab]');
  await solved(page, 2, 30_000);
  const before = await page.evaluate(() => ({
    e: window.__morph.result!.energy,
    n: window.__morph.result!.nFrames,
    f: [...window.__morph.result!.frames.slice(0, 50)],
  }));
  // The user's own outlines and an image per key.
  await page.setInputFiles('#detail-outline-0', {
    name: 'mine-a.svg',
    mimeType: 'image/svg+xml',
    buffer: Buffer.from(demoSvg('figure-a.svg')),
  });
  await page.setInputFiles('#detail-outline-1', {
    name: 'mine-b.svg',
    mimeType: 'image/svg+xml',
    buffer: Buffer.from(demoSvg('figure-b.svg')),
  });
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on');
  const png = await solidPng(page, '#2060c0');
  for (const k of [0, 1]) await page.setInputFiles(`#detail-image-${k}`, { name: `paint-${k}.png`, mimeType: 'image/png', buffer: png });
  await expect(page.locator('.detail-key').nth(1)).toContainText('paint-1.png');
  await page.waitForTimeout(300);
  const t0 = Date.now();
  await page.reload();
  await page.waitForFunction(() => window.__morph?.restoredPath === true && window.__morph.drawn > 0);
  const ms = Date.now() - t0;
  const after = await page.evaluate(() => ({
    e: window.__morph.result!.energy,
    n: window.__morph.result!.nFrames,
    f: [...window.__morph.result!.frames.slice(0, 50)],
  }));
  expect(after).toEqual(before);
  await expect(page.locator('#status')).toContainText('restored');
  await expect(page.locator('.detail-key').nth(0)).toContainText('mine-a.svg');
  await expect(page.locator('.detail-key').nth(1)).toContainText('paint-1.png');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on');
  await page.waitForTimeout(1000);
  expect(await page.evaluate(() => window.__morph.solves)).toBe(0);
  console.log(`reload → kept path drawn in ${ms} ms (gymnast-ab, 65 frames)`);
  for (const [w, h] of SIZES) {
    await page.setViewportSize({ width: w, height: h });
    await page.screenshot({ path: `${ARTIFACTS}/ux/reloaded-${w}.png` });
  }
  // Other inputs (ν changed in the autosave): the path is solved again.
  await page.evaluate(() => {
    const k = 'actual-morph/autosave/v1';
    const o = JSON.parse(localStorage.getItem(k)!);
    o.project.material.poisson = 0.1;
    localStorage.setItem(k, JSON.stringify(o));
  });
  await page.reload();
  await solved(page, 1, 30_000);
  expect(await page.evaluate(() => window.__morph.restoredPath)).toBe(false);
  expect(await page.evaluate(() => window.__morph.result!.energy)).not.toBe(before.e);
});

test('smaller things: plot labels, report fits, drag clamp, point size, preview caption, source image note, compare detail, smooth SVG checker', async ({
  page,
}) => {
  test.setTimeout(90_000);
  await openApp(page);
  await page.click('[data-tour=skip]');
  // The report table fits the panel: no cell is clipped.
  const clipped = await page.evaluate(() => {
    const wrap = document.querySelector<HTMLElement>('.report-wrap')!;
    return {
      over: wrap.scrollWidth - wrap.clientWidth,
      cells: [...document.querySelectorAll<HTMLElement>('#report td, #report th')].filter((c) => c.scrollWidth > c.clientWidth + 1).length,
    };
  });
  expect(clipped).toEqual({ over: 0, cells: 0 });
  await page.locator('#step-plot').scrollIntoViewIfNeeded();
  await page.locator('#panel').screenshot({ path: `${ARTIFACTS}/ux/panel-result-1280.png` });
  // The SVG export's checker: at frame 0 (the source key) every piece lies in one checker square.
  await page.selectOption('#colour', 'checker');
  await page.evaluate(() => {
    const s = document.querySelector<HTMLInputElement>('#scrub')!;
    s.value = '0';
    s.dispatchEvent(new Event('input'));
  });
  await page.click('summary');
  const dl = page.waitForEvent('download');
  await page.click('#export-svg');
  const svg = readFileSync((await (await dl).path())!, 'utf8');
  const polys = [...svg.matchAll(/<polygon points="([^"]+)"/g)].map((m) =>
    m[1]!.split(' ').map((p) => p.split(',').map(Number) as [number, number]),
  );
  const xs = polys.flat().map((p) => p[0]);
  const ys = polys.flat().map((p) => -p[1]);
  const [x0, x1, y0] = [Math.min(...xs), Math.max(...xs), Math.min(...ys)];
  const cellOf = ([x, y]: [number, number]) => [((x - x0) / (x1 - x0)) * 12, ((-y - y0) / (x1 - x0)) * 12] as const;
  let straddling = 0;
  for (const poly of polys) {
    const c = poly.map(cellOf);
    const ca = c.reduce((s, v) => s + v[0], 0) / c.length;
    const cb = c.reduce((s, v) => s + v[1], 0) / c.length;
    const [ia, ib] = [Math.floor(ca), Math.floor(cb)];
    if (c.some(([a, b]) => a < ia - 1e-3 || a > ia + 1 + 1e-3 || b < ib - 1e-3 || b > ib + 1 + 1e-3)) straddling++;
  }
  expect(polys.length).toBeGreaterThan(14 * 64);
  expect(straddling).toBe(0);
  // “Source image” without an image says so.
  await page.selectOption('#colour', 'image');
  await expect(page.locator('#banner')).toContainText('there is none yet');
  await page.selectOption('#colour', 'bands');
  // The preview's caption does not cover the drawing.
  await page.click('[data-mode=edit]');
  await page.waitForTimeout(300);
  const overlap = await page.evaluate(() => {
    const label = document.querySelector<HTMLElement>('#view-label')!.getBoundingClientRect();
    const r = window.__morph.result!;
    let top = Infinity;
    for (let i = 0; i < r.frames.length; i += 2) top = Math.min(top, window.__morph.pageXY(r.frames[i]!, r.frames[i + 1]!)[1]);
    return label.bottom - top;
  });
  expect(overlap).toBeLessThanOrEqual(0);
  // Dragged out of the pane, a point stays inside it.
  const dot = page.locator('.pane[data-side=target] [data-node="23"] .dot');
  const b = (await dot.boundingBox())!;
  const pane = (await page.locator('.pane[data-side=target] svg').boundingBox())!;
  await page.mouse.move(b.x + b.width / 2, b.y + b.height / 2);
  await page.mouse.down();
  await page.mouse.move(pane.x + pane.width + 300, pane.y - 200, { steps: 4 });
  await page.mouse.up();
  const after = await drawnBox(dot);
  expect(after.x + after.width / 2).toBeLessThanOrEqual(pane.x + pane.width);
  expect(after.y + after.height / 2).toBeGreaterThanOrEqual(pane.y);
  await page.click('[data-act=undo]');
  // After refining twice the points are smaller than a fifth of the mesh's edges on screen.
  await page.click('[data-act=refine]');
  await page.click('[data-act=refine]');
  await page.waitForFunction(() => window.__morph.editor().quads.length === 14 * 16);
  const sizes = await page.evaluate(() => {
    const svg = document.querySelector('.pane[data-side=source] svg')!;
    const r = Number(svg.querySelector('.node .dot')!.getAttribute('r'));
    const q = svg
      .querySelector('.quad')!
      .getAttribute('points')!
      .split(' ')
      .map((p) => p.split(',').map(Number));
    return { r, edge: Math.hypot(q[1]![0]! - q[0]![0]!, q[1]![1]! - q[0]![1]!) };
  });
  expect(2 * sizes.r).toBeLessThan(sizes.edge / 2);
  for (const [w, h] of SIZES) {
    await page.setViewportSize({ width: w, height: h });
    await page.waitForTimeout(200);
    await page.screenshot({ path: `${ARTIFACTS}/ux/refined-edit-${w}.png` });
  }
  await page.setViewportSize({ width: 1280, height: 800 });
  // Compare keeps the figure's detailed outline: its fill colour is drawn in the physics view.
  await page.click('[data-demo=figure-detail]');
  await page.click('[data-mode=compare]');
  await expect(page.locator('body')).toHaveAttribute('data-detail', 'on', { timeout: 30_000 });
  await expect(page.locator('body')).toHaveAttribute('data-compare', 'ready', { timeout: 30_000 });
  await page.waitForTimeout(500);
  const fillPixels = await page.evaluate(() => {
    const c = document.querySelector<HTMLCanvasElement>('#compare .view-host[data-kind=solve] canvas')!;
    const g = document.createElement('canvas');
    g.width = c.width;
    g.height = c.height;
    const ctx = g.getContext('2d')!;
    ctx.drawImage(c, 0, 0);
    const d = ctx.getImageData(0, 0, g.width, g.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4)
      if (Math.abs(d[i]! - 0xd9) < 12 && Math.abs(d[i + 1]! - 0xa4) < 12 && Math.abs(d[i + 2]! - 0x41) < 12) n++;
    return n;
  });
  expect(fillPixels).toBeGreaterThan(2000);
  await page.screenshot({ path: `${ARTIFACTS}/ux/compare-figure-1280.png` });
});
