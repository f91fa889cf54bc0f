// WASM-in-Node timing of the same Newton ladder as `cargo bench` (web/pkg must be built:
// `npm run build:wasm`), then the 3D demos through solveProblem, then the editor drag of
// `examples/drag.rs`. Usage: node scripts/bench-wasm.mjs [reps]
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

// The editor's live drag, as `cargo run --release --example drag -- cases/gymnast-ab.json`
// does natively: the gymnast at 16 steps, then 20 moves of its last key's node farthest
// from the key's centroid (the last such node, as Rust's max_by picks) by 0.5 % of the
// key's width, each re-solved from the previous path (solveFrom, one Newton level).
{
  const p = JSON.parse(readFileSync(join(root, 'cases', 'gymnast-ab.json'), 'utf8'));
  const quads = Uint32Array.from(p.quads.flat());
  const keys = p.keys.map((k) => k.flat());
  const key = keys[keys.length - 1];
  const n = key.length / 2;
  const mean = (k) => key.filter((_, i) => i % 2 === k).reduce((a, b) => a + b, 0) / n;
  const [cx, cy] = [mean(0), mean(1)];
  const xs = key.filter((_, i) => i % 2 === 0);
  const width = Math.max(...xs) - Math.min(...xs);
  let node = 0;
  let best = -1;
  for (let a = 0; a < n; a++) {
    const d = (key[2 * a] - cx) ** 2 + (key[2 * a + 1] - cy) ** 2;
    if (d >= best) [best, node] = [d, a];
  }
  const opts = JSON.stringify({ steps: 16 });
  let res = core.solve(quads, Float64Array.from(keys.flat()), keys.length, opts, null);
  const times = [];
  for (let m = 0; m < 20; m++) {
    key[2 * node] += 0.005 * width;
    key[2 * node + 1] += 0.005 * width;
    const t0 = performance.now();
    const next = core.solveFrom(quads, Float64Array.from(keys.flat()), keys.length, opts, res.frames(), null);
    times.push(performance.now() - t0);
    res.free();
    res = next;
  }
  res.free();
  times.sort((a, b) => a - b);
  console.log(
    `\ngymnast drag (16 steps, node ${node}, 20 warm-started moves): median ${times[10].toFixed(2)} ms, ` +
      `min ${times[0].toFixed(2)}, max ${times[19].toFixed(2)}`,
  );
}
