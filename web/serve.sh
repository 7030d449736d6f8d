#!/usr/bin/env bash
# The one command for the web app: installs what the machine lacks, builds the bundle and
# serves it on http://127.0.0.1:8080 (or the port given as the first argument or $PORT).
#   bash web/serve.sh [port]
set -euo pipefail
cd "$(dirname "$0")/.."
PORT="${1:-${PORT:-8080}}"
bash web/setup.sh
bash web/build.sh
exec node web/serve.mjs --port "$PORT" --dir web/dist
