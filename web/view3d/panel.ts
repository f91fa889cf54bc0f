// The 3D page's side panel: metrics, the solve report and its notes.
import type { PathResult } from '../solver/protocol';
import { $ } from '../ui/panel';
import { fmt, reportTable } from '../ui/plots';
import { nNodes, type Problem3 } from './problem3';

/** The panel's metrics, report and notes for a solved path (or the loaded problem's size). */
export function renderMetrics(
  solved: {
    result: PathResult;
    linear: PathResult | null;
    inverted: number;
    workerMs: number | undefined;
    fineTriangles: number | null;
  } | null,
  problem: Problem3 | null,
): void {
  const rows: [string, string][] = [];
  if (solved) {
    const r = solved.result;
    rows.push(['U, physics', fmt(r.energy, 4)]);
    if (solved.linear) rows.push(['U, linear blend', fmt(solved.linear.energy, 4)]);
    if (solved.linear && r.energy > 0) rows.push(['linear / physics', `${fmt(solved.linear.energy / r.energy, 3)}×`]);
    rows.push(['frames', String(r.nFrames)]);
    rows.push(['quads · nodes', `${r.nQuads} · ${r.nNodes}`]);
    rows.push(['inverted elements', String(solved.inverted)]);
    if (solved.workerMs !== undefined) rows.push(['solve time', `${(solved.workerMs / 1000).toFixed(2)} s`]);
    if (solved.fineTriangles) rows.push(['fine triangles', String(solved.fineTriangles)]);
  } else if (problem) {
    rows.push(['quads · nodes', `${problem.quads.length} · ${nNodes(problem)}`]);
    rows.push(['keys', String(problem.keys.length)]);
  }
  $('#metrics').replaceChildren(
    ...rows.flatMap(([k, v]) => {
      const dt = document.createElement('dt');
      dt.textContent = k;
      const dd = document.createElement('dd');
      dd.textContent = v;
      dd.dataset.metric = k;
      return [dt, dd];
    }),
  );
  $('#step-plot').hidden = !solved;
  $('#report').hidden = !solved;
  $('.plot-key').hidden = !solved;
  $('#u-solve').textContent = solved ? `U = ${fmt(solved.result.energy, 4)}` : '';
  $('#u-linear').textContent = solved?.linear ? `U = ${fmt(solved.linear.energy, 4)}` : solved ? 'not available' : '';
  reportTable($('#report') as HTMLTableElement, solved?.result.report ?? null);
  $('#notes').replaceChildren(
    ...(solved?.result.report.notes ?? []).map((n) => {
      const li = document.createElement('li');
      li.textContent = n;
      return li;
    }),
  );
}
