// A Vite plugin (build-time only, not part of the widget): serves the demo problem files
// web/demos/*.json, the widget's demo files web/demos/widget/* (a detail problem with its
// images, a path file) and the 3D problems web/demos/3d/*.json at /demos/… in `vite` dev and
// emits them into the build, so that web/embed.html can use them as
// <actual-morph src="demos/bar-arch.json"> like a user would.
import { readFileSync, readdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import type { Plugin } from 'vite';

const DIR = fileURLToPath(new URL('../demos/', import.meta.url));

function demoNames(): string[] {
  return [
    ...readdirSync(DIR).filter((f) => /^[\w-]+\.json$/.test(f)),
    ...readdirSync(`${DIR}widget`)
      .filter((f) => /^[\w.-]+\.(json|svg)$/.test(f))
      .map((f) => `widget/${f}`),
    ...readdirSync(`${DIR}3d`)
      .filter((f) => /^[\w-]+\.json$/.test(f))
      .map((f) => `3d/${f}`),
  ];
}

const TYPES: Record<string, string> = { json: 'application/json', svg: 'image/svg+xml' };

export function demoFiles(): Plugin {
  return {
    name: 'actual-morph:demo-files',
    configureServer(server) {
      server.middlewares.use('/demos/', (req, res, next) => {
        // Module imports of the same files (`/demos/bar-arch.json?import`) are Vite's to transform.
        if ((req.url ?? '').includes('?') || req.headers['sec-fetch-dest'] === 'script') return next();
        const name = decodeURIComponent((req.url ?? '').split('?')[0]!.replace(/^\//, ''));
        if (!demoNames().includes(name)) return next();
        res.setHeader('Content-Type', TYPES[name.split('.').pop()!] ?? 'application/octet-stream');
        res.end(readFileSync(DIR + name));
      });
    },
    generateBundle() {
      for (const name of demoNames()) this.emitFile({ type: 'asset', fileName: `demos/${name}`, source: readFileSync(DIR + name) });
    },
  };
}
