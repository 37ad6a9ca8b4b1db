#!/usr/bin/env bash
# Serves dist/ on http://127.0.0.1:${PORT:-8080}/ (python's server sends application/wasm).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f dist/index.html ] || { echo "dist/ is missing: run npm run build" >&2; exit 1; }
PORT=${PORT:-8080}
echo "serving dist/ on http://127.0.0.1:$PORT/ (Ctrl-C stops)"
exec python3 -m http.server --bind 127.0.0.1 "$PORT" -d dist
