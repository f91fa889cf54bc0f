// A page that uses three.js itself and the widget's shared-three entry: one copy of three.js.
import * as THREE from 'three';
import { createMorph } from 'actual-morph/shared-three';

document.body.dataset.three = THREE.REVISION;
const el = document.querySelector('actual-morph');
el?.addEventListener('solved', (e) => {
  document.body.dataset.element = String(e.detail.path.nFrames);
});
const box = /** @type {HTMLElement} */ (document.getElementById('api'));
createMorph(box, { src: 'bar.json', colour: 'strain' })
  .solve()
  .then(
    (path) => {
      document.body.dataset.api = String(path.nFrames);
    },
    (/** @type {Error} */ e) => {
      document.body.dataset.apiError = e.message;
    },
  );
