#!/usr/bin/env bash
# Builds the wasm package the page loads (web/pkg: popup.js, popup_bg.wasm, popup.d.ts).
# Never downloads anything: wasm-pack runs with --mode no-install, wasm-opt is disabled in
# crate/Cargo.toml, and wasm-bindgen-cli (the exact version in Cargo.lock) must be on PATH
# (scripts/setup.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

for tool in wasm-pack wasm-bindgen; do
  if ! command -v "$tool" >/dev/null; then
    echo "build-web: $tool is not installed; run scripts/setup.sh first" >&2
    exit 1
  fi
done

t0=$(date +%s)
echo "==> build-web: wasm-pack build (release, --target web) into web/pkg"
wasm-pack --log-level warn build crate --release --target web --out-dir ../web/pkg --mode no-install "$@"
for f in popup.js popup_bg.wasm popup.d.ts; do
  [ -s "web/pkg/$f" ] || { echo "build-web: web/pkg/$f is missing after the build" >&2; exit 1; }
done
# wasm-pack writes a .gitignore of '*' into the output; web/pkg is ignored by the repository anyway.
echo "    web/pkg/popup_bg.wasm: $(( $(stat -c %s web/pkg/popup_bg.wasm) / 1024 )) KiB, built in $(( $(date +%s) - t0 ))s"
