/** One toggle button per demo in `nav` (`data-demo`, `aria-pressed`), for the 2D and 3D pages. */
export function demoButtons<T extends { id: string; label: string; title: string }>(
  nav: HTMLElement,
  demos: readonly T[],
  pick: (demo: T) => void,
): void {
  for (const d of demos) {
    const b = document.createElement('button');
    b.type = 'button';
    b.dataset.demo = d.id;
    b.textContent = d.label;
    b.title = d.title;
    b.setAttribute('aria-pressed', 'false');
    b.addEventListener('click', () => pick(d));
    nav.appendChild(b);
  }
}
