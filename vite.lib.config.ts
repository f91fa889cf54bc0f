// Library build of the embeddable widget (npm package `actual-morph`, packages/actual-morph/):
//   vite build -c vite.lib.config.ts   →  packages/actual-morph/dist/
//     actual-morph.js              ESM entry (the element + createMorph; three.js bundled in)
//     actual-morph.shared-three.js the same with `three` imported (--mode shared-three)
//     assets/worker-[hash].js      the solver's module worker
//     assets/morph_core_bg-[hash].wasm  the core (the worker's, and the page's for detail outlines)
// The declarations come from `tsc -p packages/actual-morph/tsconfig.build.json`.
//
// Vite's library mode inlines every asset as a data: URL. A data: worker or wasm would break
// under a strict CSP (worker-src/script-src 'self') and a base64 wasm is a third larger, so
// the plugin below keeps the wasm a file (`?no-inline`); the worker is emitted as a file by
// Vite anyway. `relativeAssetUrls` then rewrites the two asset references into the plain
// `new URL('./assets/…', import.meta.url)` form that bundlers (Vite, webpack 5, Parcel,
// Rollup with its URL plugin) recognise and copy, and that works as is from a static server.
import type { Plugin } from 'vite';
import { defineConfig } from 'vite';

const OUT = 'packages/actual-morph/dist';

/** Keep the wasm (imported as `…_bg.wasm?url` by web/solver/worker.ts) out of the JS. */
function wasmAsFile(): Plugin {
  return {
    name: 'actual-morph:wasm-as-file',
    enforce: 'pre',
    async resolveId(source, importer, options) {
      if (!/_bg\.wasm\?url$/.test(source)) return null;
      const r = await this.resolve(source.replace(/\?url$/, ''), importer, { ...options, skipSelf: true });
      return r ? `${r.id}?url&no-inline` : null;
    },
    transform(code, id) {
      // wasm-bindgen's default path (unused: the worker passes the URL) would be inlined too.
      if (!/morph_core\.js$/.test(id)) return null;
      return code.replace(/new URL\('morph_core_bg\.wasm', import\.meta\.url\)/g, 'undefined');
    },
  };
}

/** Rewrite Vite's `new URL("assets/x", "" + import.meta.url)` into `new URL("./assets/x", import.meta.url)`. */
function relativeAssetUrls(): Plugin {
  return {
    name: 'actual-morph:relative-asset-urls',
    enforce: 'post',
    generateBundle(_options, bundle) {
      for (const chunk of Object.values(bundle)) {
        if (chunk.type !== 'chunk') continue;
        chunk.code = rewrite(chunk.code, chunk.fileName);
      }
    },
  };
}

export function rewrite(code: string, fileName: string): string {
  // In the entry, assets are under ./assets/; inside assets/worker-*.js, next to it.
  const inAssets = fileName.startsWith('assets/');
  const rel = (path: string) => {
    let p = path.replace(/^\.?\//, '');
    if (inAssets && p.startsWith('assets/')) p = p.slice('assets/'.length);
    return `new URL(${JSON.stringify(`./${p}`)}, import.meta.url)`;
  };
  const IGNORE = String.raw`(?:\/\*[^*]*\*\/\s*)?`;
  const LIT = String.raw`(["'\`])([^"'\`]+)\1`;
  const META = String.raw`(?:(?:""|'')\s*\+\s*)?import\.meta\.url`;
  return code
    .replace(
      // new URL(/* @vite-ignore */ new URL("x", import.meta.url).href, "" + import.meta.url)
      new RegExp(String.raw`new URL\(\s*${IGNORE}new URL\(\s*${LIT}\s*,\s*${META}\s*\)\.href\s*,\s*${META}\s*\)`, 'g'),
      (_m, _q: string, path: string) => rel(path),
    )
    .replace(
      // new URL(/* @vite-ignore */ "x", "" + import.meta.url)
      new RegExp(String.raw`new URL\(\s*${IGNORE}${LIT}\s*,\s*${META}\s*\)`, 'g'),
      (_m, _q: string, path: string) => rel(path),
    );
}

/**
 * `vite build -c vite.lib.config.ts` builds dist/actual-morph.js (three.js bundled);
 * `--mode shared-three` adds dist/actual-morph.shared-three.js, the same widget importing
 * `three` from the page's own copy (the package's optional peer dependency), next to it.
 */
export default defineConfig(({ mode }) => {
  const shared = mode === 'shared-three';
  return {
    root: '.',
    // Relative asset URLs (`new URL(…, import.meta.url)`), not '/assets/…' from the site root.
    base: './',
    publicDir: false,
    plugins: [wasmAsFile(), relativeAssetUrls()],
    worker: { format: 'es', plugins: () => [wasmAsFile(), relativeAssetUrls()] },
    build: {
      target: 'es2022',
      outDir: OUT,
      emptyOutDir: !shared,
      copyPublicDir: false,
      sourcemap: false,
      // Mangled and compressed; Vite keeps the whitespace of an ES library build (a full
      // re-print turned string literals into template literals, which webpack's worker
      // detection does not take).
      minify: true,
      lib: {
        entry: 'web/widget/index.ts',
        formats: ['es'],
        fileName: () => (shared ? 'actual-morph.shared-three.js' : 'actual-morph.js'),
      },
      // The page's own wasm instance (detail outlines) and the worker's are the same file:
      // the same hashed name in assets/ makes it one file in the package.
      rolldownOptions: {
        output: { assetFileNames: 'assets/[name]-[hash][extname]' },
        ...(shared ? { external: [/^three($|\/)/] } : {}),
      },
    },
  };
});
