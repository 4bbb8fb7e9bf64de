#!/usr/bin/env bash
# The one test command (README, .ci/run): installs what a fresh Debian or
# Ubuntu machine lacks, then runs every check: formatting, lints, the
# Windows and macOS builds (checked, not linked), the unit tests, and the GL
# tests under one Xvfb (one server for the whole run, so parallel xvfb-run
# calls cannot race for a display number).
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian/Ubuntu packages: Xvfb and Mesa's llvmpipe for the GL tests, the X
# libraries miniquad opens at run time, glslangValidator for build.rs.
PACKAGES=(xvfb xauth libgl1-mesa-dri libglx-mesa0 libegl1 libxi6 libxkbcommon0 libx11-6 glslang-tools)
# Installs the Debian packages given that are not installed yet.
install_missing() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "installing: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}
install_missing "${PACKAGES[@]}"
rustup component add clippy rustfmt >/dev/null 2>&1 || true

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy -- -D warnings"
cargo clippy --release --all-targets -- -D warnings

# Only Linux is built and run here. Checking the sample for the other
# platforms' targets (type-checked, not linked: no SDK needed) catches a
# change that would break their build; rustup adds the standard libraries.
# The web build's own code (src/main.rs's web module, the page's file
# table) is linted for its target too.
CHECK_TARGETS=(x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin)
WEB_TARGET=wasm32-unknown-unknown
for target in "${CHECK_TARGETS[@]}" "$WEB_TARGET"; do
  if ! rustup target list --installed | grep -qx "$target"; then
    echo "installing the Rust target $target"
    rustup target add "$target"
  fi
done
for target in "${CHECK_TARGETS[@]}"; do
  echo "== cargo check --target $target"
  cargo check --release --target "$target"
done
echo "== cargo clippy --target $WEB_TARGET -- -D warnings"
cargo clippy --release --target "$WEB_TARGET" --lib --bin skin-sample -- -D warnings
echo "== cargo test (GL tests under Xvfb)"
xvfb-run -a -s '-screen 0 1920x1080x24' cargo test --release

# --- The web build and its browser test (docs/WEB.md) ----------------------
# Debian's chromium (headless, WebGL on SwiftShader) against dist/ served on
# 127.0.0.1; the wasm target for rustup. Runs everywhere, CI included: no skip.
echo "== web: build dist/ and test it in headless chromium"
install_missing chromium python3
bash scripts/build_web.sh
python3 web/test_web.py --chromium "${CHROMIUM:-/usr/bin/chromium}"
