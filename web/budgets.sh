#!/usr/bin/env bash
# Prints the web app's budgets table (wasm size raw/gzipped, time to first frame, frame time
# with all panels open, real-time factor in the browser) for the bundle in web/dist.
# The size budgets and a 100x floor of the real-time factor are asserted (exit 1 when over);
# the other budgets are reported.
#   bash web/budgets.sh            (builds first: BLADESIM_NO_BUILD=1 skips the build)
set -euo pipefail
cd "$(dirname "$0")/.."
bash web/setup.sh
[ "${BLADESIM_NO_BUILD:-0}" = 1 ] || bash web/build.sh
exec node tests/browser/budgets.mjs
