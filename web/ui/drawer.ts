// The side panel as a drawer on small screens (and in the editor below 1100 px): CSS
// decides when it is one (`.drawer-toggle` is then shown); this opens and closes it.
import { $ } from './panel';

export function bindDrawer(): { close: () => void } {
  const toggle = $('#panel-toggle');
  const panel = $('#panel');
  const set = (open: boolean) => {
    document.body.dataset.drawer = open ? 'open' : 'closed';
    toggle.setAttribute('aria-expanded', String(open));
    if (open) $('#panel-close').focus();
  };
  toggle.addEventListener('click', () => set(document.body.dataset.drawer !== 'open'));
  $('#panel-close').addEventListener('click', () => {
    set(false);
    toggle.focus();
  });
  panel.addEventListener('keydown', (ev) => {
    if (ev.key === 'Escape' && document.body.dataset.drawer === 'open') {
      set(false);
      toggle.focus();
    }
  });
  set(false);
  return { close: () => set(false) };
}
