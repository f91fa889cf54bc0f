// Feedback over the stage, wherever the user works (view, compare, editor): the solve's
// ladder progress with Cancel, and a dismissible banner for errors and notes.
import type { ProgressInfo } from '../solver/protocol';
import { fmt } from './plots';

/** Fill `host` with one cell per ladder level (frames), marking the done and the active ones. */
export function renderLadder(host: HTMLElement, frames: number[], active: number, done: boolean): void {
  host.replaceChildren(
    ...frames.map((f, i) => {
      const s = document.createElement('span');
      s.textContent = String(f);
      s.title = `level ${i + 1}: ${f} frames`;
      if (done || i < active) s.className = 'done';
      else if (i === active) s.className = 'active';
      return s;
    }),
  );
}

/** The solve card: shown a moment after a full solve starts (quick solves do not flash it). */
export class SolveHud {
  private readonly card: HTMLElement;
  private readonly title: HTMLElement;
  private readonly detail: HTMLElement;
  private readonly ladder: HTMLElement;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private started = 0;

  constructor(
    root: HTMLElement,
    onCancel: () => void,
    private readonly delayMs = 250,
  ) {
    this.card = root.querySelector<HTMLElement>('.solve-card')!;
    this.title = this.card.querySelector<HTMLElement>('.solve-card-title')!;
    this.detail = this.card.querySelector<HTMLElement>('.solve-card-detail')!;
    this.ladder = this.card.querySelector<HTMLElement>('.ladder')!;
    this.card.querySelector('button')!.addEventListener('click', onCancel);
  }

  /** A full solve started: `title` says what is solved, `frames` the ladder's levels. */
  start(title: string, frames: number[]): void {
    this.stop();
    this.started = performance.now();
    this.title.textContent = title;
    this.detail.textContent = 'starting…';
    renderLadder(this.ladder, frames, 0, false);
    this.timer = setTimeout(() => {
      this.card.hidden = false;
      document.body.dataset.hud = 'solving';
    }, this.delayMs);
  }

  progress(p: ProgressInfo, frames: number[]): void {
    const full = frames.length === p.nLevels;
    renderLadder(this.ladder, full ? frames : [p.frames], full ? p.level : 0, false);
    const s = Math.round((performance.now() - this.started) / 1000);
    this.detail.textContent = `level ${p.level + 1} of ${p.nLevels}: ${p.frames} frames · iteration ${p.iteration} · U = ${fmt(p.energy, 4)}${s >= 2 ? ` · ${s} s` : ''}`;
  }

  stop(): void {
    if (this.timer) clearTimeout(this.timer);
    this.timer = null;
    this.card.hidden = true;
    delete document.body.dataset.hud;
  }
}

/**
 * The banner over the stage: errors stay until closed or fixed (`clear`); notes
 * (`info`) fade after a few seconds.
 */
export class Banner {
  private readonly text: HTMLElement;
  private timer: ReturnType<typeof setTimeout> | null = null;
  private tag = '';

  constructor(private readonly root: HTMLElement) {
    this.text = root.querySelector<HTMLElement>('.banner-text')!;
    root.querySelector('.banner-close')!.addEventListener('click', () => this.clear());
  }

  /** `tag` names the problem shown, so that fixing it clears only its own banner. */
  show(text: string | null, kind: 'error' | 'info' = 'error', tag = ''): void {
    if (this.timer) clearTimeout(this.timer);
    this.timer = null;
    this.tag = tag;
    this.root.hidden = !text;
    this.text.textContent = text ?? '';
    this.root.dataset.kind = kind;
    if (text && kind === 'info') this.timer = setTimeout(() => this.clear(), 6000);
  }

  /** Hide the banner (closed, or the problem `tag` was fixed). */
  clear(tag?: string): void {
    if (tag === undefined || tag === this.tag) this.show(null);
  }

  get kind(): string | null {
    return this.root.hidden ? null : (this.root.dataset.kind ?? null);
  }
}
