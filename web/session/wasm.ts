// The wasm core, initialised once per JavaScript realm: the solver worker and the page's
// own instance (detail outlines, elevation maps) both load it through here.
import init, * as core from '../pkg/morph_core.js';
import wasmUrl from '../pkg/morph_core_bg.wasm?url';

export type Core = typeof core;

let loading: Promise<Core> | null = null;

/** The initialised module (the first call starts the download; later calls share it). */
export function loadCore(): Promise<Core> {
  loading ??= init({ module_or_path: wasmUrl }).then(() => core);
  return loading;
}
