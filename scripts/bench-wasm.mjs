// WASM-in-Node timing of the same Newton ladder as `cargo bench` (web/pkg must be built:
// `npm run build:wasm`), then the 3D demos through solveProblem. Usage: node scripts/bench-wasm.mjs [reps]
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { dirname, join } from 'node:path';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const core = await import(join(root, 'web/pkg/morph_core.js'));
core.initSync({ module: readFileSync(join(root, 'web/pkg/morph_core_bg.wasm')) });
const reps = Number(process.argv[2] ?? 7);

console.log(`| case | frames | wasm ms (median of ${reps}) | U |`);
console.log('|---|---|---|---|');
for (const name of ['bar-arch', 'bar-rot90', 'gymnast-ab', 'gymnast-abc']) {
  const p = JSON.parse(readFileSync(join(root, 'cases', `${name}.json`), 'utf8'));
  const quads = Uint32Array.from(p.quads.flat());
  const keys = Float64Array.from(p.keys.flat(2));
  const times = [];
  let res;
  for (let i = 0; i < reps; i++) {
    const t0 = performance.now();
    res?.free();
    res = core.solve(quads, keys, p.keys.length, JSON.stringify({ steps: 64 }));
    times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  console.log(`| ${name} | ${res.nFrames} | ${times[times.length >> 1].toFixed(1)} | ${res.energy.toExponential(10)} |`);
  res.free();
}

console.log(`\n| 3D demo | frames | wasm ms (median of ${Math.min(reps, 3)}) | U |`);
console.log('|---|---|---|---|');
for (const name of ['vase', 'heads']) {
  const text = readFileSync(join(root, 'web/demos/3d', `${name}.json`), 'utf8');
  const times = [];
  let res;
  for (let i = 0; i < Math.min(reps, 3); i++) {
    const t0 = performance.now();
    res?.free();
    res = core.solveProblem(text, JSON.stringify({ steps: 64 }));
    times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  console.log(`| ${name} | ${res.nFrames} | ${times[times.length >> 1].toFixed(0)} | ${res.energy.toExponential(6)} |`);
  res.free();
}
