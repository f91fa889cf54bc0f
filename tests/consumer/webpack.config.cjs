// The same user code (main.js) bundled by webpack 5 with nothing package-specific: webpack
// finds the worker (new Worker(new URL(…, import.meta.url))) and the wasm (new URL(…)) itself.
// shared.js: a page with its own three.js and the widget's `actual-morph/shared-three` entry.
const path = require('node:path');

module.exports = {
  mode: 'production',
  entry: { main: './main.js', shared: './shared.js' },
  output: { path: path.resolve(__dirname, 'dist-webpack'), filename: '[name].js', clean: true },
  performance: { hints: false },
  // The package is minified already; terser over its 0.8 MB would take ~25 s of the test.
  optimization: { minimize: false },
};
