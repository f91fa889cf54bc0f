// Small plots: energy per step (canvas) and the per-level solve report (table).
import type { SolveReport } from '../solver/protocol';

export interface Series {
  label: string;
  values: ArrayLike<number>;
  colour: string;
}

export function fmt(v: number, digits = 3): string {
  if (!Number.isFinite(v)) return v > 0 ? '∞' : '—';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e4 || a < 1e-3) return v.toExponential(digits - 1);
  return v.toPrecision(digits);
}

/** Energy Uⁱ per step, with the current step marked. */
export function drawStepPlot(canvas: HTMLCanvasElement, series: Series[], current: number): void {
  const dpr = Math.min(2, window.devicePixelRatio || 1);
  const cw = Math.max(50, canvas.clientWidth);
  const ch = Math.max(50, canvas.clientHeight);
  if (canvas.width !== Math.round(cw * dpr) || canvas.height !== Math.round(ch * dpr)) {
    canvas.width = Math.round(cw * dpr);
    canvas.height = Math.round(ch * dpr);
  }
  const g = canvas.getContext('2d')!;
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, cw, ch);
  const L = 58;
  const R = 10;
  const T = 26;
  const B = 26;
  const w = cw - L - R;
  const h = ch - T - B;
  let max = 0;
  let n = 0;
  for (const s of series) {
    n = Math.max(n, s.values.length);
    for (let i = 0; i < s.values.length; i++) {
      const v = s.values[i]!;
      if (Number.isFinite(v)) max = Math.max(max, v);
    }
  }
  if (n === 0) return;
  max = max > 0 ? max * 1.08 : 1;
  g.strokeStyle = '#8a8f98';
  g.lineWidth = 1;
  g.beginPath();
  g.moveTo(L, T);
  g.lineTo(L, T + h);
  g.lineTo(L + w, T + h);
  g.stroke();
  g.fillStyle = '#30343b';
  // Title, and the series in their colours (the dashed line is the frame on screen).
  g.font = '600 13px system-ui, sans-serif';
  g.textAlign = 'left';
  g.textBaseline = 'top';
  g.fillText('Energy per step, Uⁱ', 0, 2);
  g.font = '13px system-ui, sans-serif';
  g.textAlign = 'right';
  let lx = cw - R;
  for (const s of [...series].reverse()) {
    g.fillStyle = s.colour;
    g.fillText(`— ${s.label}`, lx, 2);
    lx -= g.measureText(`— ${s.label}`).width + 10;
  }
  g.fillStyle = '#30343b';
  g.textAlign = 'right';
  g.textBaseline = 'middle';
  g.fillText(fmt(max, 2), L - 5, T + 6);
  g.fillText('0', L - 5, T + h);
  g.textAlign = 'center';
  g.textBaseline = 'top';
  g.fillText('step i', L + w / 2, T + h + 6);
  g.textAlign = 'left';
  g.fillText('1', L, T + h + 6);
  g.textAlign = 'right';
  g.fillText(String(n), L + w, T + h + 6);
  const x = (i: number) => L + (n > 1 ? (i / (n - 1)) * w : w / 2);
  const y = (v: number) => T + h - (Math.min(v, max) / max) * h;
  if (current >= 0 && current < n) {
    g.strokeStyle = '#c2410c';
    g.setLineDash([4, 3]);
    g.beginPath();
    g.moveTo(x(current), T);
    g.lineTo(x(current), T + h);
    g.stroke();
    g.setLineDash([]);
  }
  for (const s of series) {
    g.strokeStyle = s.colour;
    g.lineWidth = 2.5;
    g.beginPath();
    let pen = false;
    for (let i = 0; i < s.values.length; i++) {
      const v = s.values[i]!;
      if (!Number.isFinite(v)) {
        pen = false;
        continue;
      }
      if (pen) g.lineTo(x(i), y(v));
      else g.moveTo(x(i), y(v));
      pen = true;
    }
    g.stroke();
  }
}

export function reportTable(table: HTMLTableElement, report: SolveReport | null): void {
  const head = ['#', 'frames', 'iter.', 'U', '‖∇U‖', 'ms', 'stop'];
  const titles = [
    'ladder level',
    'frames at this level',
    'iterations',
    'energy U at the end of the level',
    'gradient norm at the end',
    'time (ms)',
    'why the level stopped',
  ];
  const rows = report?.levels ?? [];
  const thead = document.createElement('thead');
  const tr = document.createElement('tr');
  for (const [i, h] of head.entries()) {
    const th = document.createElement('th');
    th.textContent = h;
    th.title = titles[i]!;
    th.scope = 'col';
    tr.appendChild(th);
  }
  thead.appendChild(tr);
  const tbody = document.createElement('tbody');
  rows.forEach((l, i) => {
    const r = document.createElement('tr');
    for (const v of [
      String(i + 1),
      String(l.frames),
      String(l.iterations),
      fmt(l.energy, 4),
      fmt(l.gradient_norm, 1),
      l.time_ms.toFixed(0),
      l.stop,
    ]) {
      const td = document.createElement('td');
      td.textContent = v;
      r.appendChild(td);
    }
    tbody.appendChild(r);
  });
  table.replaceChildren(thead, tbody);
}
