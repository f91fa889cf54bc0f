#!/usr/bin/env bash
# Idempotent set-up for a fresh machine that has only Rust (rustup), Node and npm.
# Installs only what is missing and says what it does. Fails loudly on any error.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
export PATH="$HOME/.cargo/bin:$PATH"

say() { printf '[setup] %s\n' "$*"; }
die() { printf '[setup] ERROR: %s\n' "$*" >&2; exit 1; }
trap 'die "failed at line $LINENO: $BASH_COMMAND"' ERR

command -v rustup >/dev/null || die "rustup not found (install Rust first: https://rustup.rs)"
command -v cargo  >/dev/null || die "cargo not found"
command -v npm    >/dev/null || die "npm not found (install Node.js first)"

# 1. The wasm target.
INSTALLED_TARGETS="$(rustup target list --installed)"
if grep -qx wasm32-unknown-unknown <<<"$INSTALLED_TARGETS"; then
  say "rust target wasm32-unknown-unknown: present"
else
  say "rustup target add wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi

# 1b. rustfmt and clippy (npm test runs cargo fmt --check and cargo clippy).
INSTALLED_COMPONENTS="$(rustup component list --installed)"
for comp in rustfmt clippy; do
  if grep -q "^${comp}-" <<<"$INSTALLED_COMPONENTS"; then
    say "rust component $comp: present"
  else
    say "rustup component add $comp"
    rustup component add "$comp"
  fi
done

# 2. Chromium + chromedriver from Debian (Playwright and wasm-pack test use them;
#    downloads of prebuilt browsers do not work here).
if [ -x /usr/bin/chromium ]; then
  say "chromium: present ($(/usr/bin/chromium --version 2>/dev/null || echo '?'))"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || die "not root and no sudo: cannot apt-get install chromium"
    SUDO="sudo"
  fi
  say "apt-get install chromium chromium-driver"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y chromium chromium-driver
  [ -x /usr/bin/chromium ] || die "chromium still missing after apt-get install"
fi

# 3. wasm-pack.
if command -v wasm-pack >/dev/null; then
  say "wasm-pack: present ($(wasm-pack --version))"
else
  say "cargo install --locked wasm-pack"
  cargo install --locked wasm-pack
fi

# 4. wasm-bindgen-cli, exactly the version in Cargo.lock (else wasm-pack silently
#    installs its own on every run). No --locked: a locked dependency of it is not in
#    the reachable index.
WB_VERSION="$(awk '
  /^\[\[package\]\]/ { name = "" }
  /^name = "wasm-bindgen"$/ { name = "wasm-bindgen"; next }
  name == "wasm-bindgen" && /^version = / { gsub(/"/, "", $3); print $3; exit }
' Cargo.lock)"
[ -n "$WB_VERSION" ] || die "could not read the wasm-bindgen version from Cargo.lock"
HAVE_WB="$(wasm-bindgen --version 2>/dev/null || true)"
if [ "$HAVE_WB" = "wasm-bindgen $WB_VERSION" ]; then
  say "wasm-bindgen-cli: present ($HAVE_WB)"
else
  say "cargo install wasm-bindgen-cli --version $WB_VERSION (found: ${HAVE_WB:-none})"
  cargo install wasm-bindgen-cli --version "$WB_VERSION"
fi

# 5. sympy for the kernel check (scripts/check_kernel.sh): src/element/kernel.rs is the
#    output of tools/gen_kernel.py under sympy 1.14.0. Best effort: if it cannot be
#    installed, that check fails with a message saying so (the rest still runs).
SYMPY_VERSION=1.14.0
if ! command -v python3 >/dev/null; then
  say "python3: missing (the kernel check will fail; it needs python3 with sympy $SYMPY_VERSION)"
elif python3 -c "import sympy, sys; sys.exit(sympy.__version__ != '$SYMPY_VERSION')" 2>/dev/null; then
  say "sympy: present ($SYMPY_VERSION)"
else
  say "python3 -m pip install sympy==$SYMPY_VERSION"
  python3 -m pip install --quiet "sympy==$SYMPY_VERSION" ||
    say "WARNING: could not install sympy $SYMPY_VERSION; the kernel check will fail"
fi

# 6. Node dependencies.
if [ -d node_modules ]; then
  say "node_modules: present"
elif [ -f package-lock.json ]; then
  say "npm ci"
  npm ci
else
  say "npm install"
  npm install
fi

say "done"
