#!/usr/bin/env bash
# Installs what a new machine lacks for building and testing bladesim. Idempotent: each step
# checks first. Used by `web/serve.sh` and `tests/run-all.sh` (and so by `.ci/run`).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! rustup target list --installed | grep -q '^wasm32-unknown-unknown$'; then
  echo "setup: adding rustup target wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi
# The page's design worker (sim-core's LMI solver, web/build.sh) is built for WASI.
if ! rustup target list --installed | grep -q '^wasm32-wasip1$'; then
  echo "setup: adding rustup target wasm32-wasip1"
  rustup target add wasm32-wasip1
fi
if ! rustup component list --installed 2>/dev/null | grep -q '^clippy'; then
  rustup component add clippy
fi
if ! rustup component list --installed 2>/dev/null | grep -q '^rustfmt'; then
  rustup component add rustfmt
fi

# Debian packages: one list, installed only when one is missing.
#   libopenblas-dev: BLAS/LAPACK for Clarabel's SDP solver (native LMI synthesis).
#   chromium, chromium-driver: the headless browser of the browser tests (tests/browser);
#     Playwright drives Debian's /usr/bin/chromium, no browser is downloaded.
#   libgfortran-12-dev: openblas-src links OpenBLAS statically, which needs -lgfortran.
#   pkg-config: openblas-src finds the system OpenBLAS through it.
#   mesa-vulkan-drivers, libvulkan1: Mesa's software Vulkan (lavapipe), on which the app's test
#     renders the blade view's own wgpu pipeline offscreen (no GPU needed).
#   nodejs, npm: run wasm-opt (npm's binaryen), the static server and the browser tests; only
#     when the machine has no node/npm of its own (this machine kind ships Node.js 20).
APT_PACKAGES=(pkg-config libopenblas-dev libgfortran-12-dev chromium chromium-driver
  mesa-vulkan-drivers libvulkan1)
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  APT_PACKAGES+=(nodejs npm)
fi
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: apt-get install ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  SUDO=()
  [ "$(id -u)" -eq 0 ] || SUDO=(sudo)
  "${SUDO[@]}" apt-get update -qq
  "${SUDO[@]}" apt-get install -y -qq "${missing[@]}"
fi

# npm packages (versions pinned in each package-lock.json), installed where missing or when the
# lock file changed since the last install (a stamp of its hash in node_modules):
#   web/: binaryen (wasm-opt for web/build.sh); tests/browser/: playwright-core.
for d in web tests/browser; do
  [ -f "$d/package-lock.json" ] || continue
  lock_sha=$(sha256sum "$d/package-lock.json" | cut -d' ' -f1)
  if [ "$(cat "$d/node_modules/.bladesim-lock-sha256" 2>/dev/null)" != "$lock_sha" ]; then
    echo "setup: npm ci in $d"
    (cd "$d" && npm ci --no-audit --no-fund --loglevel=error)
    echo "$lock_sha" > "$d/node_modules/.bladesim-lock-sha256"
  fi
done
