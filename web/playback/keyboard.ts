// Keyboard: space = play/pause, ← → = one frame, Home/End = first/last frame. A frame
// slider is marked `data-frames`; other controls keep their own keys, and the arrows belong
// to anything inside `data-owns-keys` (the editor's panes).
import type { Playback } from './clock';

/** The focused control uses this key itself (typing, a slider other than the frame one, Space on a keyboard-focused button), or a dialog is open. */
function ownsKey(t: EventTarget | null, key: string): boolean {
  if (t instanceof Element && t.closest('[data-owns-keys]')) return key.startsWith('Arrow');
  if (!(t instanceof HTMLElement)) return false;
  if (t.closest('dialog')) return true;
  if (t.isContentEditable) return true;
  if (t instanceof HTMLTextAreaElement || t instanceof HTMLSelectElement) return true;
  // Space presses a button reached by keyboard; after a click on it, Space still plays.
  if (key === ' ' && (t instanceof HTMLButtonElement || t instanceof HTMLAnchorElement || t.tagName === 'SUMMARY')) return t !== clicked;
  if (!(t instanceof HTMLInputElement)) return false;
  if (t.type === 'range') return !t.hasAttribute('data-frames');
  return t.type !== 'checkbox' || key === ' ';
}

/** The control the pointer last pressed (focused by a click, not by Tab). */
let clicked: Element | null = null;

export function bindKeys(pb: Playback, enabled: () => boolean = () => true): void {
  window.addEventListener(
    'pointerdown',
    (ev) => (clicked = ev.target instanceof Element ? ev.target.closest('button, a, summary') : null),
    true,
  );
  window.addEventListener('focusin', (ev) => {
    if (ev.target !== clicked) clicked = null;
  });
  window.addEventListener('keydown', (ev) => {
    if (!enabled() || ownsKey(ev.target, ev.key) || ev.ctrlKey || ev.metaKey || ev.altKey) return;
    switch (ev.key) {
      case ' ':
        ev.preventDefault();
        pb.toggle();
        break;
      case 'ArrowRight':
        ev.preventDefault();
        pb.step(1);
        break;
      case 'ArrowLeft':
        ev.preventDefault();
        pb.step(-1);
        break;
      case 'Home':
        ev.preventDefault();
        pb.pause();
        pb.seek(0);
        break;
      case 'End':
        ev.preventDefault();
        pb.pause();
        pb.seek(pb.nFrames - 1);
        break;
    }
  });
}
