#!/usr/bin/env bash
# Runs every test of the repository: formatting, clippy, the Rust test suites of every crate,
# the wasm32 build of sim-core, the web bundle and its browser tests. This is the README's test command; `.ci/run` calls it.
set -euo pipefail
cd "$(dirname "$0")/.."

# A cold build needs about 3 GB in target/ (debug, wasm, release tools); say so before the
# linker dies of a full disk with a bare "signal 7 [Bus error]".
avail_kb=$(df -Pk . | awk 'NR == 2 { print $4 }')
if [ -n "$avail_kb" ] && [ "$avail_kb" -lt 5000000 ]; then
  echo "warning: only $((avail_kb / 1024)) MB free on $(pwd); a cold build needs about 3 GB" >&2
fi

bash web/setup.sh

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== sim-core for wasm32-unknown-unknown (the page's main thread: no LMI solver)"
cargo build -p sim-core --lib --target wasm32-unknown-unknown --no-default-features
echo "== clippy for the page's design worker (sim-core's LMI solver on wasm32-wasip1)"
cargo clippy -p sim-core --lib --target wasm32-wasip1 --features worker -- -D warnings
echo "== cargo test"
# The blade view's wgpu pipeline test must find an adapter here (lavapipe, from setup.sh)
# instead of skipping.
BLADESIM_REQUIRE_GPU=1 cargo test --workspace
echo "== clippy for the web build (app on wasm32)"
cargo clippy -p app --target wasm32-unknown-unknown -- -D warnings
echo "== web bundle (web/build.sh) and browser tests + budgets (tests/browser/run.mjs)"
bash web/build.sh
# The page-vs-CLI test runs the `bladesim` that `cargo test` built above (cargo run would
# rebuild it with other dependency features).
BLADESIM_CLI="$(pwd)/target/debug/bladesim" node tests/browser/run.mjs
