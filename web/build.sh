#!/usr/bin/env bash
# Builds the web bundle into web/dist (index.html, bladesim.js, bladesim_bg.wasm, assets/).
#   cargo build (wasm32, profile wasm-release) -> wasm-bindgen --target web -> wasm-opt -> copy.
# Idempotent: installs what is missing (wasm32 target, wasm-bindgen-cli at the version in
# Cargo.lock, npm's binaryen under web/node_modules), and skips wasm-bindgen/wasm-opt when the
# cargo output did not change.
# Env: BLADESIM_WASM_PROFILE (default wasm-release), BLADESIM_WASM_OPT (wasm-opt's optimisation
# flags, default below; "off" skips wasm-opt).
set -euo pipefail
cd "$(dirname "$0")/.."

PROFILE="${BLADESIM_WASM_PROFILE:-wasm-release}"
# -Os by default. npm's binaryen runs as JavaScript (one thread); measured here on the 8.31 MB
# wasm-bindgen output (loaded machine): -O1 30 s -> 6.54 MB (2.43 MB gz), -O2 147 s -> 6.10 MB
# (2.41), -Os 202 s -> 5.98 MB (2.40). (Before the simd128 build, -Os took > 9 min: the scalar
# SIMD fallback had huge functions.) For quick local iterations: BLADESIM_WASM_OPT=-O1.
WASM_OPT_LEVEL="${BLADESIM_WASM_OPT:--Os}"
DIST=web/dist
START=$(date +%s)

if ! rustup target list --installed | grep -q '^wasm32-unknown-unknown$'; then
  echo "build: adding rustup target wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi

# wasm-bindgen-cli must match the wasm-bindgen crate exactly (Cargo.lock).
WB_VERSION=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if [ -z "$WB_VERSION" ]; then
  echo "build: wasm-bindgen not found in Cargo.lock" >&2
  exit 1
fi
export PATH="$HOME/.cargo/bin:$PATH"
if [ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$WB_VERSION" ]; then
  echo "build: cargo install wasm-bindgen-cli --version $WB_VERSION (one-time, a few minutes)"
  # Without --locked: with it the install fails on this toolchain.
  cargo install wasm-bindgen-cli --version "$WB_VERSION"
fi

# wasm-opt from npm's binaryen (v132); Debian's binaryen 108 produces a bundle that crashes.
WASM_OPT=web/node_modules/.bin/wasm-opt
if [ "$WASM_OPT_LEVEL" != off ] && [ ! -x "$WASM_OPT" ]; then
  echo "build: npm ci in web/ (binaryen)"
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi
# The features rustc enables for wasm32-unknown-unknown (plus simd128, below).
WASM_OPT_FEATURES=(--enable-bulk-memory --enable-mutable-globals --enable-nontrapping-float-to-int
  --enable-sign-ext --enable-reference-types --enable-multivalue --enable-simd)

# simd128: egui's glyph rasteriser (vello_cpu via fearless_simd) otherwise compiles a scalar
# fallback of every vector op (1.7 MB of code); every current browser runs wasm SIMD (index.html
# checks and says so). Set through the target's rustflags so only wasm32 builds see it; a
# global RUSTFLAGS would override it, which the check after the build catches.
export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS="${CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUSTFLAGS:--C target-feature=+simd128}"
# The app's cdylib when it has a library (app/src/lib.rs), otherwise its binary; both are app.wasm.
if [ -f app/src/lib.rs ]; then WHAT=(--lib); else WHAT=(--bin app); fi
echo "build: cargo build -p app ${WHAT[*]} --target wasm32-unknown-unknown --profile $PROFILE"
cargo build -p app "${WHAT[@]}" --target wasm32-unknown-unknown --profile "$PROFILE"
RAW="target/wasm32-unknown-unknown/$PROFILE/app.wasm"
# The target_features section lists "+simd128" when the module was compiled with it.
if ! LC_ALL=C grep -aqP '\+\x07simd128' "$RAW"; then
  echo "build: $RAW was built without +simd128 (is RUSTFLAGS set? it overrides the target's rustflags)" >&2
  exit 1
fi

STAMP="$DIST/.built-from"
STAMP_NOW="$(sha256sum "$RAW" | cut -d' ' -f1) $WB_VERSION $WASM_OPT_LEVEL ${WASM_OPT_FEATURES[*]}"
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$STAMP_NOW" ] && [ -f "$DIST/bladesim_bg.wasm" ]; then
  echo "build: wasm unchanged, keeping $DIST/bladesim_bg.wasm"
else
  rm -rf "$DIST"
  mkdir -p "$DIST"
  echo "build: wasm-bindgen --target web"
  wasm-bindgen --target web --no-typescript --out-dir "$DIST" --out-name bladesim "$RAW"
  if [ "$WASM_OPT_LEVEL" != off ]; then
    echo "build: wasm-opt $WASM_OPT_LEVEL"
    "$WASM_OPT" $WASM_OPT_LEVEL "${WASM_OPT_FEATURES[@]}" \
      "$DIST/bladesim_bg.wasm" -o "$DIST/bladesim_bg.opt.wasm"
    mv "$DIST/bladesim_bg.opt.wasm" "$DIST/bladesim_bg.wasm"
  fi
  echo "$STAMP_NOW" > "$STAMP"
fi

# The design worker (web/design-worker.js): sim-core's LMI solver as its own wasm module, built
# for WASI (the BLAS bindings Clarabel calls through need libc's C types; see
# sim-core/src/design_worker.rs). The page's bundle has no solver; this module is fetched only
# when a mixed design is redesigned.
if ! rustup target list --installed | grep -q '^wasm32-wasip1$'; then
  echo "build: adding rustup target wasm32-wasip1"
  rustup target add wasm32-wasip1
fi
echo "build: cargo rustc -p sim-core --lib --crate-type cdylib --target wasm32-wasip1 --features worker"
cargo rustc -p sim-core --lib --crate-type cdylib --target wasm32-wasip1 --profile "$PROFILE" \
  --features worker
cp "target/wasm32-wasip1/$PROFILE/sim_core.wasm" "$DIST/bladesim_lmi.wasm"
cp web/design-worker.js web/lmi-wasi.mjs web/sw.js "$DIST/"

cp index.html "$DIST/index.html"
if [ -d assets ]; then
  rm -rf "$DIST/assets"
  cp -r assets "$DIST/assets"
fi

RAW_BYTES=$(stat -c %s "$DIST/bladesim_bg.wasm")
GZ_BYTES=$(gzip -9 -c "$DIST/bladesim_bg.wasm" | wc -c)
echo "build: $DIST/bladesim_bg.wasm $RAW_BYTES bytes raw, $GZ_BYTES bytes gzipped; $(( $(date +%s) - START )) s"
