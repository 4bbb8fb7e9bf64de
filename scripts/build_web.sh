#!/usr/bin/env bash
# Builds the web version into dist/ (docs/WEB.md): the sample compiled to
# wasm32-unknown-unknown (release profile; the default head is embedded in
# the wasm, as in the desktop binary), miniquad's gl.js copied unchanged
# from the miniquad version Cargo.lock resolves (a gl.js of another version
# does not link), index.html and the page's plugin web/skin_web.js.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGET=wasm32-unknown-unknown
if ! rustup target list --installed | grep -qx "$TARGET"; then
  echo "installing the Rust target $TARGET"
  rustup target add "$TARGET"
fi

cargo build --release --target "$TARGET" --bin skin-sample

# Where cargo put the wasm and miniquad's sources, from cargo itself.
meta=$(cargo metadata --format-version 1 --filter-platform "$TARGET")
target_dir=$(python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])' <<<"$meta")
gl_js=$(python3 -c '
import json, os, sys
m = json.load(sys.stdin)
[p] = [p for p in m["packages"] if p["name"] == "miniquad"]
print(os.path.join(os.path.dirname(p["manifest_path"]), "js", "gl.js"))
' <<<"$meta")
wasm="$target_dir/$TARGET/release/skin-sample.wasm"
[ -f "$gl_js" ] || { echo "build_web.sh: $gl_js not found" >&2; exit 1; }

rm -rf dist
mkdir -p dist
cp "$wasm" dist/skin-sample.wasm
cp "$gl_js" dist/gl.js
cp web/index.html web/skin_web.js dist/

wasm_bytes=$(stat -c %s dist/skin-sample.wasm)
total=$(cat dist/* | wc -c)
gz=$(cat dist/* | gzip -9 | wc -c)
echo "gl.js from $gl_js"
echo "dist/: skin-sample.wasm $wasm_bytes bytes; the page $total bytes in all ($gz gzipped)"
echo "serve it: bash scripts/serve_web.sh  (then open http://127.0.0.1:8080/)"
