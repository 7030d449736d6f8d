#!/usr/bin/env bash
# Runs every test of the repository: formatting, clippy, the Rust test suites of every crate,
# the wasm32 build of sim-core. This is the README's test command; `.ci/run` calls it.
set -euo pipefail
cd "$(dirname "$0")/.."

bash web/setup.sh

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== sim-core for wasm32-unknown-unknown"
cargo build -p sim-core --lib --target wasm32-unknown-unknown
echo "== cargo test"
cargo test --workspace
