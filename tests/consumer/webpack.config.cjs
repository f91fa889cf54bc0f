// The same user code (main.js) bundled by webpack 5 with nothing package-specific: webpack
// finds the worker (new Worker(new URL(…, import.meta.url))) and the wasm (new URL(…)) itself.
const path = require('node:path');

module.exports = {
  mode: 'production',
  entry: './main.js',
  output: { path: path.resolve(__dirname, 'dist-webpack'), filename: 'main.js', clean: true },
  performance: { hints: false },
  // The package is minified already; terser over its 0.8 MB would take ~25 s of the test.
  optimization: { minimize: false },
};
