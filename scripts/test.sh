#!/usr/bin/env bash
# Runs every check and test, then prints ONE summary line `N passed, M failed` (last line).
# N/M add up cargo's native tests, the wasm tests (wasm-pack test --node), the
# TypeScript unit tests (vitest, tests/unit/) and the Playwright tests. A check that
# fails (fmt, clippy, a build, tsc) or a test step that breaks without reporting a
# failed test (e.g. a compile error) counts as 1 failed.
# Exits non-zero if anything failed.
set -uo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$PWD/node_modules/.bin:$HOME/.cargo/bin:$PATH"

LOGS="$(mktemp -d "${TMPDIR:-/tmp}/morph-test.XXXXXX")"
PASSED=0
FAILED=0
RESULTS=()
T_ALL=$SECONDS

strip_ansi() { sed 's/\x1b\[[0-9;]*[A-Za-z]//g'; }

# run NAME CMD... : runs CMD, tees its output to $LOGS/NAME.log, sets RC.
run() {
  local name=$1; shift
  local t0=$SECONDS
  printf '\n==> %s: %s\n' "$name" "$*"
  "$@" 2>&1 | tee "$LOGS/$name.log"
  RC=${PIPESTATUS[0]}
  DT=$((SECONDS - t0))
}

# A check: passes or counts as one failure.
check() {
  local name=$1
  run "$@"
  if [ "$RC" -eq 0 ]; then
    RESULTS+=("ok      $name (${DT}s)")
  else
    FAILED=$((FAILED + 1))
    RESULTS+=("FAILED  $name (${DT}s, exit $RC)")
    # Its first error lines, so the summary's tail says why.
    while IFS= read -r line; do RESULTS+=("          $line"); done < <(strip_ansi <"$LOGS/$name.log" | grep -E -m 3 -A 2 '^(error|Error|ERROR|✖|×)' | cut -c1-160 | head -n 9)
  fi
  return "$RC"
}

# Sum cargo / wasm-bindgen-test-runner `test result: … N passed; M failed` lines of a log.
cargo_counts() {
  strip_ansi <"$1" | awk '
    /test result: / {
      for (i = 1; i <= NF; i++) {
        if ($(i+1) ~ /^passed;?$/) p += $i
        if ($(i+1) ~ /^failed;?$/) f += $i
      }
    }
    END { printf "%d %d\n", p, f }'
}

# Playwright: the line printed by tests/reporter.ts.
playwright_counts() {
  strip_ansi <"$1" | sed -n 's/^playwright: \([0-9][0-9]*\) passed, \([0-9][0-9]*\) failed$/\1 \2/p' | tail -n 1
}

# Vitest: the line printed by tests/unit/reporter.ts.
unit_counts() {
  strip_ansi <"$1" | sed -n 's/^unit: \([0-9][0-9]*\) passed, \([0-9][0-9]*\) failed$/\1 \2/p' | tail -n 1
}

# A test step: adds its counted tests.
tests() {
  local name=$1 parser=$2; shift 2
  run "$name" "$@"
  local counts p f
  counts="$($parser "$LOGS/$name.log")"
  read -r p f <<<"${counts:-0 0}"
  p=${p:-0}; f=${f:-0}
  if [ "$RC" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi # broke before/outside the tests
  PASSED=$((PASSED + p))
  FAILED=$((FAILED + f))
  if [ "$RC" -eq 0 ] && [ "$f" -eq 0 ]; then
    RESULTS+=("ok      $name: $p passed (${DT}s)")
  else
    RESULTS+=("FAILED  $name: $p passed, $f failed (${DT}s, exit $RC)")
  fi
}

skip() {
  FAILED=$((FAILED + 1))
  RESULTS+=("SKIPPED $1 ($2) — counted as failed")
}

if ! check setup bash scripts/setup.sh; then
  printf '\nset-up failed; nothing else can run\n'
  echo "$PASSED passed, $FAILED failed"
  exit 1
fi

check fmt cargo fmt --all --check
check biome biome ci --colors=off --error-on-warnings .
check clippy cargo clippy --all-targets -- -D warnings
check clippy-wasm cargo clippy -p morph-wasm --target wasm32-unknown-unknown --all-targets -- -D warnings
check module-graph python3 scripts/check_module_graph.py
check core-no-js bash scripts/check_core_deps.sh
check kernel-generated bash scripts/check_kernel.sh
check case-copies bash scripts/check_case_copies.sh
check doc env RUSTDOCFLAGS=-Dwarnings cargo doc -p morph-core --no-deps
check doc-wasm env RUSTDOCFLAGS=-Dwarnings cargo doc -p morph-wasm --target wasm32-unknown-unknown --no-deps
tests cargo-test cargo_counts cargo test --profile fasttest
tests wasm-test cargo_counts wasm-pack test --node --release crates/morph-wasm
tests wasm-chrome cargo_counts env WASM_BINDGEN_USE_BROWSER=1 wasm-pack test --headless --chrome --release crates/morph-wasm --test wasm

if check wasm-build wasm-pack build crates/morph-wasm --release --target web --out-dir ../../web/pkg --out-name morph_core; then
  check tsc tsc --noEmit -p .
  # The unit tests import web/pkg's module (not initialised): after the wasm build.
  tests unit unit_counts vitest run
  if check lib-build npm run build:lib; then
    # The package entry imports in plain Node (server-side rendering) without a DOM.
    check ssr-import node scripts/ssr-import.mjs
  else
    skip ssr-import "library build failed"
  fi
  if check vite-build vite build; then
    tests playwright playwright_counts playwright test
  else
    skip playwright "vite build failed"
  fi
else
  skip tsc "wasm build failed"
  skip unit "wasm build failed"
  skip vite-build "wasm build failed"
  skip playwright "wasm build failed"
fi

printf '\n==> summary (%ss, logs in %s)\n' "$((SECONDS - T_ALL))" "$LOGS"
printf '  %s\n' "${RESULTS[@]}"
# The failed (and retried-then-passed) tests by name, so the tail of the output says which one broke.
for log in "$LOGS"/*.log; do
  strip_ansi <"$log" | grep -E '^playwright (failed|flaky): |^test .* \.\.\. FAILED$|^ *(×|FAIL) ' | head -n 20 | sed "s|^|  $(basename "$log" .log): |"
done
echo "$PASSED passed, $FAILED failed"
[ "$FAILED" -eq 0 ]
