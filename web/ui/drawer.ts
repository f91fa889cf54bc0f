// The side panel as a drawer on phones (the 2D app and the 3D page), and in the 2D editor
// below 1100 px (the panes get the width): sets body[data-panel=drawer] (ui.css draws it),
// opens and closes it.
import { $ } from './panel';

const PHONE = matchMedia('(max-width: 760px)');
const NARROW = matchMedia('(max-width: 1100px)');

/** Is the panel a drawer now (the screen's width and the page's mode)? */
function isDrawer(): boolean {
  return PHONE.matches || (NARROW.matches && document.body.dataset.mode === 'edit');
}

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
  // A press outside the open drawer closes it.
  document.addEventListener(
    'pointerdown',
    (ev) => {
      const t = ev.target as Node;
      if (document.body.dataset.drawer === 'open' && !panel.contains(t) && !toggle.contains(t)) set(false);
    },
    true,
  );
  const update = () => {
    const drawer = isDrawer();
    if (drawer !== (document.body.dataset.panel === 'drawer')) set(false);
    document.body.dataset.panel = drawer ? 'drawer' : 'side';
  };
  PHONE.addEventListener('change', update);
  NARROW.addEventListener('change', update);
  new MutationObserver(update).observe(document.body, { attributes: true, attributeFilter: ['data-mode'] });
  set(false);
  update();
  return { close: () => set(false) };
}
