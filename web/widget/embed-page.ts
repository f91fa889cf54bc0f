// The script of web/embed.html (the widget's docs page): registers <actual-morph> and wires
// the createMorph demo. No inline handlers (the page runs under a strict CSP).
import { createMorph, type Morph } from './index';

const box = document.querySelector<HTMLElement>('#api-box')!;
const log = document.querySelector<HTMLOutputElement>('#api-log')!;
let morph: Morph | null = null;

function say(text: string): void {
  log.textContent = text;
}

function create(): void {
  morph = createMorph(box, { src: 'demos/bar-rot90.json', loop: true, controls: true, wireframe: true });
  listen(morph);
  say('createMorph(…): loading demos/bar-rot90.json');
}

function listen(m: Morph): void {
  m.on('progress', (e) => say(`progress: level ${e.detail.level + 1} of ${e.detail.nLevels}, ${e.detail.frames} frames`));
  m.on('solved', (e) =>
    say(`solved: ${e.detail.path.nFrames} frames, U = ${e.detail.path.energy.toPrecision(4)}, ${Math.round(e.detail.ms)} ms`),
  );
  m.on('frame', (e) => say(`frame ${e.detail.frame} of ${e.detail.nFrames - 1}`));
  m.on('error', (e) => say(`error (${e.detail.code}): ${e.detail.message}`));
}

document.querySelector('.api-buttons')!.addEventListener('click', (ev) => {
  const act = (ev.target as HTMLElement).closest<HTMLButtonElement>('button[data-act]')?.dataset.act;
  if (!act) return;
  if (act === 'create') {
    if (!morph || morph.disposed) create();
    return;
  }
  if (!morph || morph.disposed) {
    say('disposed: press “createMorph again”');
    return;
  }
  const m = morph;
  if (act === 'play') m.play();
  else if (act === 'pause') m.pause();
  else if (act === 'first') m.seek(0);
  else if (act === 'last') m.seek(m.nFrames - 1);
  else if (act === 'gradient') m.set({ method: 'gradient' });
  else if (act === 'dispose') {
    m.dispose();
    say('disposed: the worker has ended');
  }
});

create();
