#!/usr/bin/env bash
# Fail when crates/morph-core/src/element/kernel.rs is not exactly what its generator
# (crates/morph-core/tools/gen_kernel.py, sympy) prints. The file was generated with
# sympy 1.14.0 (scripts/setup.sh installs it); without python3 or sympy the check FAILS.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../crates/morph-core"
WANT=1.14.0
if ! command -v python3 >/dev/null; then
  echo "kernel check: python3 not found; it needs python3 with sympy $WANT (npm run setup installs sympy)"
  exit 1
fi
if ! HAVE="$(python3 -c 'import sympy; print(sympy.__version__)' 2>/dev/null)"; then
  echo "kernel check: sympy is not installed for $(command -v python3); run npm run setup, or python3 -m pip install sympy==$WANT"
  exit 1
fi
OUT="$(mktemp "${TMPDIR:-/tmp}/kernel.XXXXXX.rs")"
trap 'rm -f "$OUT"' EXIT
python3 tools/gen_kernel.py >"$OUT"
if ! cmp -s src/element/kernel.rs "$OUT"; then
  diff -u src/element/kernel.rs "$OUT" | head -n 40 || true
  echo "kernel check: src/element/kernel.rs differs from the output of tools/gen_kernel.py (sympy $HAVE; the file was generated with $WANT)."
  echo "Regenerate it (cd crates/morph-core && python3 tools/gen_kernel.py > src/element/kernel.rs) or fix the generator."
  exit 1
fi
echo "kernel check: src/element/kernel.rs is exactly the output of tools/gen_kernel.py (sympy $HAVE)"
