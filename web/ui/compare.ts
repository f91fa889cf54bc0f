// Compare: the physical path, the linear blend and ARAP side by side, in sync, each
// labelled with its energy and worst area change. The baselines come from the core.
import type { SourceImage, ViewData, ViewStyle } from '../scene/view';
import { MorphView } from '../scene/view';
import { bounds, type Box } from '../scene/shape';
import type { PathResult } from '../solver/protocol';
import { fmt } from './plots';

export const KINDS: [kind: 'solve' | 'linear' | 'arap', title: string][] = [
  ['solve', 'Physics: least strain energy'],
  ['linear', 'Linear blend of positions'],
  ['arap', 'ARAP interpolation'],
];

export class CompareViews {
  private views: Map<string, MorphView> | null = null;
  private style: Partial<ViewStyle> = {};
  private image: SourceImage | null = null;
  /** Called once per view as it is made (e.g. to draw a detailed shape over it too). */
  onView: ((v: MorphView) => void) | null = null;

  constructor(private readonly root: HTMLElement) {}

  /** Show three paths of the same mesh (`base` carries the topology and key 0). */
  show(base: Omit<ViewData, 'result'>, results: Record<'solve' | 'linear' | 'arap', PathResult>, frame: number, extra: (r: PathResult) => string): void {
    if (!this.views) {
      this.views = new Map();
      for (const host of this.root.querySelectorAll<HTMLElement>('.view-host')) {
        const v = new MorphView(host);
        v.setStyle(this.style);
        v.setImage(this.image);
        this.views.set(host.dataset.kind!, v);
        this.onView?.(v);
      }
    }
    let box: Box | undefined;
    for (const [kind] of KINDS) box = bounds(results[kind].frames, box);
    for (const [kind, title] of KINDS) {
      const r = results[kind];
      const v = this.views.get(kind)!;
      v.setData({ ...base, result: r }, false);
      v.fit(box!);
      v.setFrame(frame);
      const cap = this.root.querySelector<HTMLElement>(`figcaption[data-kind=${kind}]`)!;
      const e = Number.isFinite(r.energy) ? fmt(r.energy, 4) : '∞ (an element collapses)';
      const strong = document.createElement('strong');
      strong.textContent = title;
      cap.replaceChildren(strong, `energy U = ${e} · worst area change ${(100 * r.worstAreaChange).toFixed(1)} %${extra(r)}`);
      cap.dataset.energy = String(r.energy);
      cap.dataset.worstAreaChange = String(r.worstAreaChange);
    }
  }

  setFrame(f: number): void {
    if (this.views) for (const v of this.views.values()) v.setFrame(f, true);
  }

  setStyle(s: Partial<ViewStyle>): void {
    this.style = { ...this.style, ...s };
    if (this.views) for (const v of this.views.values()) v.setStyle(s);
  }

  setImage(im: SourceImage | null): void {
    this.image = im;
    if (this.views) for (const v of this.views.values()) v.setImage(im);
  }
}
