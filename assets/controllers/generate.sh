#!/usr/bin/env bash
# Regenerates the shipped controller designs (used by the wasm app, where the LMI solver is
# absent): the JSON output of `bladesim --json design` for each preset, on the real plants
# (sim_core::plant built from assets/presets/<preset>.json), without the evaluation plant
# ("plant" key, dropped with jq to keep the files small). Run from the repo root:
#   bash assets/controllers/generate.sh
# Files: P.mixed.json (Design-1, named by the presets), P.mixed-d2.json, P.mixed-d3.json
# (sim_core::scenario::design::shipped_mixed_name) and the LQG for reference.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build -p sim-core --bin bladesim
out=assets/controllers
# One design: preset, method, design, file stem. A failed design ships nothing (no stale file
# from an earlier plant).
ship() {
  local p=$1 m=$2 d=$3 name=$4
  if ./target/debug/bladesim --json design --live --preset "$p" --method "$m" --design "$d" \
    | jq 'del(.plant)' > "$out/$name.json.tmp" 2> "$out/$name.err"; then
    mv "$out/$name.json.tmp" "$out/$name.json"; rm -f "$out/$name.err"
  else
    rm -f "$out/$name.json.tmp" "$out/$name.json"
    echo "$name failed: $(cat "$out/$name.err")"; rm -f "$out/$name.err"
  fi
}
for p in mr-patch-h2hinf pzt-patch-h2hinf mr-filled-h2hinf; do
  ship "$p" mixed 1 "$p.mixed"
  ship "$p" mixed 2 "$p.mixed-d2"
  ship "$p" mixed 3 "$p.mixed-d3"
done
# Reference only: the switching LQG is designed live (milliseconds).
ship mr-filled-switching-lqg lqg 1 mr-filled-switching-lqg.lqg
