import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';
import { demoFiles } from './web/widget/vite-demo-files';

// The demo lives in web/; the wasm package is built into web/pkg by `npm run build:wasm`.
export default defineConfig({
  root: 'web',
  // Module workers: `new Worker(new URL('./worker.ts', import.meta.url), { type: 'module' })`.
  worker: { format: 'es' },
  // The embeddable widget's docs page (web/embed.html) needs the demo files at /demos/*.json.
  plugins: [demoFiles()],
  build: {
    target: 'es2022',
    outDir: '../dist',
    emptyOutDir: true,
    // three.js alone is ~500 kB minified.
    chunkSizeWarningLimit: 1000,
    rolldownOptions: {
      input: {
        main: fileURLToPath(new URL('./web/index.html', import.meta.url)),
        embed: fileURLToPath(new URL('./web/embed.html', import.meta.url)),
        view3d: fileURLToPath(new URL('./web/view3d.html', import.meta.url)),
      },
    },
  },
  server: { host: '127.0.0.1', port: 5173, strictPort: true },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true },
});
