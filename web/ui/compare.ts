// Compare: the physical path, the linear blend and ARAP side by side, in sync, each
// labelled with its energy and worst area change, and on request the physical path under
// the other step energy (paper ↔ symmetric). The baselines come from the core.
import type { SourceImage, ViewData, ViewStyle } from '../scene/view';
import { MorphView } from '../scene/view';
import { bounds, type Box } from '../scene/shape';
import type { PathResult } from '../solver/protocol';
import { fmt } from './plots';

export type CompareKind = 'solve' | 'linear' | 'arap' | 'other';

export const KINDS: [kind: CompareKind, title: string][] = [
  ['solve', 'Physics: least strain energy'],
  ['linear', 'Linear blend of positions'],
  ['arap', 'ARAP interpolation'],
  ['other', 'Physics, the other step energy'],
];

/** The title of the physics views under step energy `energy`. */
export function physicsTitle(energy: string | undefined): string {
  return energy === 'symmetric' ? 'Physics: symmetric step energy (beyond the paper)' : 'Physics: least strain energy (the paper’s Eq. 8)';
}

export class CompareViews {
  private views: Map<string, MorphView> | null = null;
  private style: Partial<ViewStyle> = {};
  private image: SourceImage | null = null;
  /** Called once per view as it is made (e.g. to draw a detailed shape over it too). */
  onView: ((v: MorphView) => void) | null = null;

  constructor(private readonly root: HTMLElement) {}

  /**
   * Show the paths of the same mesh (`base` carries the topology and key 0): physics,
   * linear, ARAP and, when given, `other` (the physical path under the other step energy).
   */
  show(
    base: Omit<ViewData, 'result'>,
    results: Record<'solve' | 'linear' | 'arap', PathResult> & { other?: PathResult },
    frame: number,
    extra: (r: PathResult) => string,
  ): void {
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
    for (const [kind] of KINDS) {
      const r = results[kind];
      if (r) box = bounds(r.frames, box);
    }
    this.root.dataset.kinds = results.other ? '4' : '3';
    for (const [kind, fallback] of KINDS) {
      const r = results[kind];
      const fig = this.root.querySelector<HTMLElement>(`figure[data-kind=${kind}]`);
      if (fig) fig.hidden = !r;
      const v = this.views.get(kind);
      if (!r || !v) continue;
      const title = kind === 'solve' || kind === 'other' ? physicsTitle(r.report.energy) : fallback;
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
