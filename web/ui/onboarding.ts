// First visit and help: a short welcome with a one-click tour (demo → compare → edit),
// and the Help and About dialogs (their text is in index.html).
import { $ } from './panel';

const SEEN_KEY = 'actual-morph/welcome/v1';

export interface TourHooks {
  /** Show the bar demo playing in the morph view. */
  demo: () => void;
  compare: () => void;
  edit: () => void;
}

interface Step {
  title: string;
  text: string;
  next: string;
  enter?: (h: TourHooks) => void;
}

const STEPS: Step[] = [
  {
    title: 'Welcome to Actual Morph',
    text: 'It blends one shape into another along the path of least strain energy — the way an elastic body would move (Hu, Li, Zhang, “Actual Morphing”). A one-minute tour shows a demo, the comparison with geometric blends, and the editor.',
    next: 'Start the tour',
  },
  {
    title: 'Tour 1 of 3 · The demo',
    text: 'The paper’s coloured bar bends into an arch. The colours are painted on the material, so you can follow each part; the bar keeps its length all the way. Space plays and pauses, the arrow keys step.',
    next: 'Next: compare',
    enter: (h) => h.demo(),
  },
  {
    title: 'Tour 2 of 3 · Compare',
    text: 'Left, physics. Middle, the linear blend: every point moves on a straight line and the turning bar shrinks (see its length change and its far higher U). Right, ARAP, a geometric method that lands close to physics here.',
    next: 'Next: edit',
    enter: (h) => h.compare(),
  },
  {
    title: 'Tour 3 of 3 · Edit',
    text: 'Drag a point on the Target pane: the path re-solves while you drag, and in full when you let go. Ctrl+Z undoes. Help, at the top, lists every shortcut and explains U.',
    next: 'Done',
    enter: (h) => h.edit(),
  },
];

export class Onboarding {
  private readonly card = $('.tour-card');
  private readonly title = $('.tour-step');
  private readonly text = $('.tour-text');
  private readonly nextButton = this.card.querySelector<HTMLButtonElement>('[data-tour=next]')!;
  private step = -1;

  constructor(private readonly hooks: TourHooks) {
    this.nextButton.addEventListener('click', () => this.go(this.step + 1));
    this.card.querySelector('[data-tour=skip]')!.addEventListener('click', () => this.go(-1));
    // The welcome (not the tour) steps aside at the first click elsewhere.
    document.addEventListener(
      'pointerdown',
      (ev) => {
        if (this.step === 0 && !this.card.contains(ev.target as Node)) this.go(-1);
      },
      true,
    );
    for (const id of ['help', 'about'] as const) {
      const d = $(`#${id}`) as HTMLDialogElement;
      $(`#open-${id}`).addEventListener('click', () => d.showModal());
      d.querySelector('.doc-close')!.addEventListener('click', () => d.close());
      // A click on the backdrop (outside the dialog's box) closes it.
      d.addEventListener('click', (ev) => {
        if (ev.target === d) d.close();
      });
    }
    for (const b of document.querySelectorAll<HTMLElement>('[data-tour=start]'))
      b.addEventListener('click', () => {
        ($('#help') as HTMLDialogElement).close();
        this.go(1);
      });
  }

  /** Show the welcome on a first visit (never again after). */
  welcomeOnce(): void {
    let seen = true;
    try {
      seen = localStorage.getItem(SEEN_KEY) !== null;
      localStorage.setItem(SEEN_KEY, String(Date.now()));
    } catch {
      // No storage: no welcome (it would come back on every visit).
    }
    if (!seen) this.go(0);
  }

  /** Go to step `i` of the tour (0 = the welcome; −1 or past the end closes it). */
  go(i: number): void {
    const s = STEPS[i];
    this.step = s ? i : -1;
    this.card.hidden = !s;
    document.body.dataset.tour = s ? String(i) : 'off';
    if (!s) return;
    this.title.textContent = s.title;
    this.text.textContent = s.text;
    this.nextButton.textContent = s.next;
    s.enter?.(this.hooks);
  }
}
