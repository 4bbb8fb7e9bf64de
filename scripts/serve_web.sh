#!/usr/bin/env bash
# Serves dist/ (scripts/build_web.sh) on http://127.0.0.1:PORT/ (default
# 8080), to this machine only. usage: bash scripts/serve_web.sh [PORT]
set -euo pipefail
cd "$(dirname "$0")/.."
port="${1:-8080}"
if [ ! -f dist/index.html ]; then
  echo "serve_web.sh: dist/ is not built: run bash scripts/build_web.sh" >&2
  exit 1
fi
echo "serving dist/ on http://127.0.0.1:$port/ (Ctrl-C stops)"
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory dist
