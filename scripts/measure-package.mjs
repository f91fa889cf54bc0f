// Measures the npm package `actual-morph`: the tarball (npm pack --dry-run), the entry with
// three.js bundled and the shared-three entry (three.js left external, the page's), and
// three.js's own minified build, raw and gzip -9. Run after
// `npm run build:wasm`:  node scripts/measure-package.mjs
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { build } from 'vite';

const kb = (n) => `${(n / 1000).toFixed(1)} kB`;
const sizes = (file) => {
  const b = readFileSync(file);
  return { raw: b.length, gzip: gzipSync(b, { level: 9 }).length };
};
const row = (name, s) => console.log(`| ${name} | ${kb(s.raw)} | ${kb(s.gzip)} |`);

async function entry(external) {
  const out = mkdtempSync(join(tmpdir(), 'am-measure-'));
  await build({
    configFile: 'vite.lib.config.ts',
    logLevel: 'warn',
    build: { outDir: out, emptyOutDir: true, ...(external ? { rolldownOptions: { external: [/^three($|\/)/] } } : {}) },
  });
  const s = sizes(join(out, 'actual-morph.js'));
  const assets = readdirSync(join(out, 'assets')).map((f) => [f, sizes(join(out, 'assets', f))]);
  rmSync(out, { recursive: true, force: true });
  return { s, assets };
}

const bundled = await entry(false);
const external = await entry(true);
/** All of three.js, minified as a page that uses it would load it (`export * from 'three'`). */
async function wholeThree() {
  const out = mkdtempSync(join(tmpdir(), 'am-three-'));
  writeFileSync(join(out, 'entry.js'), "export * from 'three';\n");
  await build({
    configFile: false,
    logLevel: 'warn',
    resolve: { alias: { three: join(process.cwd(), 'node_modules/three/build/three.module.js') } },
    build: { outDir: join(out, 'dist'), minify: true, lib: { entry: join(out, 'entry.js'), formats: ['es'], fileName: () => 'three.js' } },
  });
  const s = sizes(join(out, 'dist/three.js'));
  rmSync(out, { recursive: true, force: true });
  return s;
}
const three = await wholeThree();
console.log('| file | raw | gzip -9 |\n|---|---|---|');
row('dist/actual-morph.js, three.js bundled (shipped)', bundled.s);
row("dist/actual-morph.shared-three.js, three.js external (the page's)", external.s);
for (const [f, s] of bundled.assets) row(`dist/assets/${f.replace(/-[\w-]{8}\./, '-[hash].')}`, s);
row('three.js 0.187, all of it, minified (what a three.js page loads)', three);
console.log(`\nthree.js inside the bundle: ${kb(bundled.s.raw - external.s.raw)} raw, ${kb(bundled.s.gzip - external.s.gzip)} gzip`);
const pack = JSON.parse(execFileSync('npm', ['pack', './packages/actual-morph', '--dry-run', '--json'], { encoding: 'utf8' }))[0];
console.log(
  `tarball (npm pack, from packages/actual-morph/dist as built): ${kb(pack.size)} packed, ${kb(pack.unpackedSize)} unpacked, ${pack.entryCount} files`,
);
