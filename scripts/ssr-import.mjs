// Server-side rendering check: the built package entries (packages/actual-morph/dist, from
// `npm run build:lib`) imports in plain Node, where there is no DOM, without throwing,
// touching nothing of the page (no custom element defined, no globals added), and exports
// its API. Run by scripts/test.sh; exits 1 with the reason on failure.
import { strict as assert } from 'node:assert';
import { pathToFileURL } from 'node:url';

const entry = new URL('../packages/actual-morph/dist/actual-morph.js', import.meta.url);
for (const g of ['window', 'document', 'HTMLElement', 'customElements', 'IntersectionObserver'])
  assert.equal(typeof globalThis[g], 'undefined', `this check needs a Node without ${g}`);
const before = new Set(Object.getOwnPropertyNames(globalThis));
const m = await import(pathToFileURL(entry.pathname).href);
const added = Object.getOwnPropertyNames(globalThis).filter((k) => !before.has(k));
assert.deepEqual(added, [], `importing the package added globals: ${added.join(', ')}`);
for (const name of ['createMorph', 'defineActualMorph', 'ActualMorphElement', 'MorphError'])
  assert.equal(typeof m[name], 'function', `the package exports ${name}`);
// Defining the element is a no-op where customElements does not exist.
m.defineActualMorph();
assert.equal(typeof globalThis.customElements, 'undefined');
// Errors are usable on the server too.
const e = new m.MorphError('x', 'bad-problem');
assert.equal(e.code, 'bad-problem');
// The shared-three entry (three.js from the page's own copy) too.
const shared = await import(new URL('../packages/actual-morph/dist/actual-morph.shared-three.js', import.meta.url).href);
assert.equal(typeof shared.createMorph, 'function', 'the shared-three entry exports createMorph');
assert.equal(typeof globalThis.customElements, 'undefined');
console.log(`ok: ${entry.pathname} imports in Node ${process.version} without a DOM (exports: ${Object.keys(m).join(', ')})`);
