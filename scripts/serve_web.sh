#!/usr/bin/env bash
# Serves dist/ (scripts/build_web.sh), or another folder, on
# http://127.0.0.1:PORT/ (default 8080), to this machine only.
# usage: bash scripts/serve_web.sh [PORT [DIR]]
set -euo pipefail
cd "$(dirname "$0")/.."
port="${1:-8080}"
dir="${2:-dist}"
if [ ! -f "$dir/index.html" ]; then
  echo "serve_web.sh: $dir/ holds no site: run bash scripts/build_web.sh" >&2
  exit 1
fi
echo "serving $dir/ on http://127.0.0.1:$port/ (Ctrl-C stops)"
exec python3 -m http.server "$port" --bind 127.0.0.1 --directory "$dir"
