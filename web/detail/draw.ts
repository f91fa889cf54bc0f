// Drawing a key's outline by hand: a pointer overlay on the morph view (shown at that
// key's frame); the stroke, in world units, becomes SVG path data that goes through the
// same import as a file (the core's svgOutline validates it).
import type { MorphView } from '../scene/view';

/** Page → world, inverting the view's (orthographic, axis-aligned) projection. */
function toWorld(view: MorphView, px: number, py: number): [number, number] {
  const r = view.canvas.getBoundingClientRect();
  const [x0, y0] = view.toScreen(0, 0);
  const [x1, y1] = view.toScreen(1, 1);
  return [(px - r.left - x0) / (x1 - x0), (py - r.top - y0) / (y1 - y0)];
}

/**
 * Let the user draw one closed outline over `view`. Resolves with an SVG document (y
 * flipped, world units), or null when cancelled (Esc, or a stroke too short to enclose anything).
 */
export function drawOutline(view: MorphView, label: string): Promise<string | null> {
  return new Promise((resolve) => {
    const host = view.host;
    const pad = document.createElement('div');
    pad.className = 'detail-draw';
    const hint = document.createElement('div');
    hint.className = 'detail-draw-hint';
    hint.textContent = `Draw ${label}: press, trace around the shape, release (Esc cancels)`;
    const svg = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
    svg.setAttribute('class', 'detail-draw-ink');
    const line = document.createElementNS('http://www.w3.org/2000/svg', 'polyline');
    svg.appendChild(line);
    pad.append(svg, hint);
    host.appendChild(pad);
    const page: [number, number][] = [];
    let down = false;
    const done = (text: string | null) => {
      pad.remove();
      window.removeEventListener('keydown', onKey);
      resolve(text);
    };
    const onKey = (e: KeyboardEvent) => {
      if (e.key === 'Escape') done(null);
    };
    window.addEventListener('keydown', onKey);
    const local = (e: PointerEvent): [number, number] => {
      const r = pad.getBoundingClientRect();
      return [e.clientX - r.left, e.clientY - r.top];
    };
    pad.addEventListener('pointerdown', (e) => {
      down = true;
      pad.setPointerCapture(e.pointerId);
      page.length = 0;
      page.push([e.clientX, e.clientY]);
      line.setAttribute('points', local(e).join(','));
      e.preventDefault();
    });
    pad.addEventListener('pointermove', (e) => {
      if (!down) return;
      const last = page[page.length - 1]!;
      if (Math.hypot(e.clientX - last[0], e.clientY - last[1]) < 2) return;
      page.push([e.clientX, e.clientY]);
      line.setAttribute('points', `${line.getAttribute('points') ?? ''} ${local(e).join(',')}`);
    });
    pad.addEventListener('pointerup', () => {
      if (!down) return;
      down = false;
      if (page.length < 8) return done(null);
      const w = page.map(([x, y]) => toWorld(view, x, y));
      const d = `M${w.map(([x, y]) => `${x.toFixed(4)} ${(0 - y).toFixed(4)}`).join('L')}Z`;
      done(`<svg xmlns="http://www.w3.org/2000/svg"><path d="${d}"/></svg>`);
    });
  });
}
