// The side panel: ladder progress, status, metrics, plots, legend.
import type { PathResult, ProgressInfo } from '../solver/protocol';
import { HeatScale, heatCss } from '../scene/colors';
import { renderLadder } from './hud';
import { drawStepPlot, fmt, reportTable, type Series } from './plots';

export function $(sel: string): HTMLElement {
  const e = document.querySelector<HTMLElement>(sel);
  if (!e) throw new Error(`missing element ${sel}`);
  return e;
}

export class Panel {
  private readonly ladder = $('#ladder');
  private readonly status = $('#status');
  private readonly metrics = $('#metrics');
  private readonly plot = $('#step-plot') as HTMLCanvasElement;
  private readonly report = $('#report') as HTMLTableElement;
  private readonly notes = $('#notes');
  private series: Series[] = [];
  /** Called by the one-click switch shown beside a note that names the symmetric energy. */
  onSwitchEnergy: (() => void) | null = null;

  setLadder(frames: number[], active: number, done: boolean): void {
    renderLadder(this.ladder, frames, active, done);
  }

  setStatus(text: string, state: 'loading' | 'solving' | 'ready' | 'error' | 'info'): void {
    this.status.textContent = text;
    this.status.dataset.state = state;
  }

  progress(p: ProgressInfo, frames: number[]): void {
    const ladder = frames.length === p.nLevels ? frames : [p.frames];
    const active = frames.length === p.nLevels ? p.level : 0;
    this.setLadder(ladder, active, false);
    this.setStatus(`level ${p.level + 1}/${p.nLevels}: ${p.frames} frames · iteration ${p.iteration} · U = ${fmt(p.energy, 5)}`, 'solving');
  }

  showResult(r: PathResult, baselines: PathResult[], lengthDev: number | null): void {
    const rows: [string, string][] = [
      ['energy U', fmt(r.energy, 4)],
      ['worst area change', `${(100 * r.worstAreaChange).toFixed(2)} %`],
      ['frames', String(r.nFrames)],
      ['solve time', `${r.report.total_ms.toFixed(0)} ms`],
    ];
    if (lengthDev !== null) rows.push(['bar length kept within', `${(100 * lengthDev).toFixed(2)} %`]);
    const least = smallestArea(r);
    if (least) rows.push(['smallest element area', `${(100 * least.ratio).toFixed(1)} % of key A’s (frame ${least.frame})`]);
    this.metrics.replaceChildren(
      ...rows.flatMap(([k, v]) => {
        const dt = document.createElement('dt');
        dt.textContent = k;
        const dd = document.createElement('dd');
        dd.textContent = v;
        return [dt, dd];
      }),
    );
    reportTable(this.report, r.report);
    const items = r.report.notes.map((n) => {
      const li = document.createElement('li');
      li.textContent = n;
      // The core's near-collapse note (an element under 10 % of its key-A area).
      if (n.startsWith('near collapse')) {
        li.classList.add('warn');
        li.dataset.flag = 'near-collapse';
      }
      if (r.report.energy === 'paper' && n.includes('(energy: symmetric)') && this.onSwitchEnergy) {
        li.classList.add('warn');
        const b = document.createElement('button');
        b.type = 'button';
        b.className = 'note-action';
        b.dataset.action = 'switch-energy';
        b.textContent = 'Switch to the symmetric energy';
        const act = this.onSwitchEnergy;
        b.addEventListener('click', () => act());
        li.append(b);
      }
      return li;
    });
    this.notes.replaceChildren(...items);
    this.series = [{ label: 'physics', values: r.stepEnergy, colour: '#1f5fbf' }];
    for (const b of baselines) if (b.kind === 'arap') this.series.push({ label: 'ARAP', values: b.stepEnergy, colour: '#f0a202' });
  }

  drawPlot(frame: number): void {
    drawStepPlot(this.plot, this.series, frame - 1);
  }
}

/** The smallest element area ratio of a path and its (0-based) frame, if the core sent it. */
export function smallestArea(r: PathResult): { ratio: number; frame: number } | null {
  const m = r.minAreaRatio;
  if (!m || m.length === 0) return null;
  let frame = 0;
  for (let f = 1; f < m.length; f++) if (m[f]! < m[frame]!) frame = f;
  return { ratio: m[frame]!, frame };
}

export function drawLegend(r: PathResult | null): void {
  const bar = $('#legend-bar') as HTMLCanvasElement;
  const g = bar.getContext('2d')!;
  for (let x = 0; x < bar.width; x++) {
    g.fillStyle = heatCss(x / (bar.width - 1));
    g.fillRect(x, 0, 1, bar.height);
  }
  if (r) {
    const s = new HeatScale(r.energyDensity);
    $('#legend-min').textContent = `≤ ${fmt(s.min, 2)}`;
    $('#legend-max').textContent = `${fmt(s.max, 2)} (log scale)`;
  }
}
