// The widget's styles, as constructable stylesheets adopted by its shadow root: no inline
// <style> element and no style attribute, so a page's CSP needs no 'unsafe-inline' in
// style-src. (Old browsers without adoptedStyleSheets get a <style> element instead.)
import { heatCss } from '../scene/colors';

const STOPS = Array.from({ length: 11 }, (_, i) => heatCss(i / 10)).join(', ');

/** Shared by every widget: the shadow host, the views, controls, status, error, legend. */
export const WIDGET_CSS = `
:host {
  display: block;
  position: relative;
  box-sizing: border-box;
  aspect-ratio: 16 / 10;
  min-height: 160px;
  overflow: hidden;
  contain: layout paint;
  border-radius: 6px;
  background: #fbfaf7;
  color: #1d2430;
  font: 13px/1.35 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
}
:host([hidden]) { display: none; }
.am { position: absolute; inset: 0; display: flex; flex-direction: column; }
.am-views {
  position: relative;
  flex: 1 1 auto;
  min-height: 0;
  display: grid;
  grid-auto-flow: column;
  grid-auto-columns: minmax(0, 1fr);
  gap: 2px;
  background: #e4e1da;
}
.am-view { position: relative; min-width: 0; min-height: 0; overflow: hidden; background: #fbfaf7; }
.view-canvas { position: absolute; inset: 0; width: 100%; height: 100%; display: block; }
.view-warn {
  position: absolute; left: 6px; bottom: 6px; max-width: calc(100% - 12px);
  padding: 1px 6px; border-radius: 3px; background: rgba(235, 26, 26, 0.9); color: #fff; font-size: 11px;
}
.view-warn[hidden] { display: none; }
.am-label {
  position: absolute; left: 6px; top: 4px; right: 6px; pointer-events: none;
  font-size: 11px; color: #394150; text-shadow: 0 0 3px #fbfaf7, 0 0 3px #fbfaf7;
}
.am-label strong { display: block; font-size: 12px; color: #1d2430; }
.am-controls {
  flex: 0 0 auto; display: flex; align-items: center; gap: 8px;
  padding: 4px 8px; background: #f1efe9; border-top: 1px solid #e4e1da;
}
.am-controls[hidden] { display: none; }
.am-play {
  flex: 0 0 auto; width: 30px; height: 26px; padding: 0; border: 1px solid #c9c5bb; border-radius: 4px;
  background: #fff; color: #1d2430; font: inherit; font-size: 12px; cursor: pointer;
}
.am-play:hover { background: #f7f5f0; }
.am-play:focus-visible, .am-scrub:focus-visible { outline: 2px solid #2470c7; outline-offset: 1px; }
.am-play:disabled { opacity: 0.5; cursor: default; }
.am-scrub { flex: 1 1 auto; min-width: 40px; margin: 0; accent-color: #2470c7; }
.am-frame { flex: 0 0 auto; min-width: 5.5em; text-align: right; font-variant-numeric: tabular-nums; color: #394150; font-size: 12px; }
.am-status {
  position: absolute; left: 8px; top: 6px; right: 8px; display: flex; align-items: center; gap: 8px;
  pointer-events: none; font-size: 12px; color: #394150; text-shadow: 0 0 3px #fbfaf7;
}
.am-status[hidden] { display: none; }
/* Side-by-side panes carry labels at the top: the status goes to the bottom. */
.am-labelled > .am-status { top: auto; bottom: 6px; right: auto; }
.am-status progress { width: 90px; height: 6px; flex: 0 0 auto; accent-color: #2470c7; }
.am-error {
  position: absolute; inset: 0; display: flex; flex-direction: column; justify-content: center; gap: 4px;
  padding: 12px 16px; background: rgba(251, 250, 247, 0.94); color: #8a1020; overflow: auto;
}
.am-error[hidden] { display: none; }
.am-error strong { font-size: 14px; }
.am-error .am-error-code { color: #5b6270; font-size: 11px; font-family: ui-monospace, SFMono-Regular, Menlo, monospace; }
.am-empty { position: absolute; inset: 0; display: flex; align-items: center; justify-content: center; color: #5b6270; }
.am-empty[hidden] { display: none; }
.am-legend {
  position: absolute; right: 8px; bottom: 6px; display: flex; align-items: center; gap: 4px;
  font-size: 10px; color: #394150; pointer-events: none; text-shadow: 0 0 3px #fbfaf7;
}
.am-legend[hidden] { display: none; }
.am-legend-bar { display: inline-block; width: 80px; height: 8px; border-radius: 2px; background: linear-gradient(to right, ${STOPS}); }
`;

let shared: CSSStyleSheet | null = null;

/** True where shadow roots can adopt constructed stylesheets. */
export function canAdopt(): boolean {
  return typeof CSSStyleSheet !== 'undefined' && 'replaceSync' in CSSStyleSheet.prototype && 'adoptedStyleSheets' in ShadowRoot.prototype;
}

/** The widget's constructed stylesheet (one instance for every widget of the document). */
export function widgetSheet(): CSSStyleSheet {
  if (!shared) {
    shared = new CSSStyleSheet();
    shared.replaceSync(WIDGET_CSS);
  }
  return shared;
}

/** Adopt the widget's styles into a shadow root; returns a function that removes them again. */
export function adoptStyles(root: ShadowRoot): () => void {
  if (canAdopt()) {
    const sheet = widgetSheet();
    if (!root.adoptedStyleSheets.includes(sheet)) root.adoptedStyleSheets = [...root.adoptedStyleSheets, sheet];
    return () => {
      root.adoptedStyleSheets = root.adoptedStyleSheets.filter((s) => s !== sheet);
    };
  }
  // Fallback (no constructable stylesheets): a <style> element, which a strict CSP blocks.
  const style = document.createElement('style');
  style.textContent = WIDGET_CSS;
  root.prepend(style);
  return () => style.remove();
}
