#!/usr/bin/env bash
# Fail when morph-core (library, CLI, tests, benches; any target) depends on a JavaScript
# binding crate: those belong to crates/morph-wasm only.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
tree="$(cargo tree -p morph-core -e normal,dev,build --target all --prefix none)"
js="$(grep -E '^(wasm-bindgen|wasm-bindgen-test|js-sys|web-sys|gloo[a-z-]*) ' <<<"$tree" | sort -u || true)"
if [ -n "$js" ]; then
  printf 'morph-core depends on JavaScript binding crates:\n%s\n' "$js"
  exit 1
fi
echo "morph-core: $(sort -u <<<"$tree" | wc -l) crates in its tree, no JavaScript bindings"
