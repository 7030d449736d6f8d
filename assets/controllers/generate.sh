#!/usr/bin/env bash
# Regenerates the shipped controller designs (used by the wasm app, where the LMI solver is
# absent): the JSON output of `bladesim --json design` for each preset, on the real plants
# (sim_core::plant built from assets/presets/<preset>.json), without the evaluation plant
# ("plant" key, dropped with jq to keep the files small). Run from the repo root:
#   bash assets/controllers/generate.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build -p sim-core --bin bladesim
for p in mr-patch-h2hinf pzt-patch-h2hinf mr-filled-h2hinf mr-filled-switching-lqg; do
  # mixed: what the presets ship for the web; hinf (Riccati) and lqg design live everywhere in
  # milliseconds (the lqg file is for reference: the switching controller is built live).
  for m in mixed; do
    [ "$p" = mr-filled-switching-lqg ] && m=lqg
    if ./target/debug/bladesim --json design --preset "$p" --method "$m" | jq 'del(.plant)' > "assets/controllers/$p.$m.json.tmp" 2> "assets/controllers/$p.$m.err"; then
      mv "assets/controllers/$p.$m.json.tmp" "assets/controllers/$p.$m.json"; rm -f "assets/controllers/$p.$m.err"
    else
      # a failed design ships nothing (no stale file from an earlier plant)
      rm -f "assets/controllers/$p.$m.json.tmp" "assets/controllers/$p.$m.json"
      echo "$p $m failed: $(cat "assets/controllers/$p.$m.err")"; rm -f "assets/controllers/$p.$m.err"
    fi
    [ "$p" = mr-filled-switching-lqg ] && break
  done
done
