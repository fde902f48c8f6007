#!/usr/bin/env bash
# Builds the wasm packages the page loads (DESIGN §5):
#   web/pkg         popup.js, popup_bg.wasm, popup.d.ts: the generator (`generate`, …), the
#                   module the worker runs (cargo feature `generator`, profile wasm-generator);
#   web/pkg-webgpu  popup_webgpu.js, …: the wgpu renderer on WebGPU and the small helpers the
#                   page's main thread uses (feature `webgpu`, profile wasm-render, for size);
#   web/pkg-webgl   popup_webgl.js, …: the same on WebGL2 (feature `webgl`), loaded instead
#                   where WebGPU is missing or fails.
# Never downloads anything: wasm-pack runs with --mode no-install and --no-opt, and
# wasm-bindgen-cli (the exact version in Cargo.lock) must be on PATH (scripts/setup.sh
# installs it). Prints the sizes, raw and gzip -9.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

for tool in wasm-pack wasm-bindgen node; do
  if ! command -v "$tool" >/dev/null; then
    echo "build-web: $tool is not installed; run scripts/setup.sh first" >&2
    exit 1
  fi
done

build() { # out-dir out-name profile feature
  echo "==> build-web: wasm-pack build ($4, profile $3, --target web) into web/$1"
  wasm-pack --log-level warn build crate --profile "$3" --target web --out-dir "../web/$1" \
    --out-name "$2" --mode no-install --no-opt --no-default-features --features "$4"
  for f in "$2.js" "$2_bg.wasm" "$2.d.ts"; do
    [ -s "web/$1/$f" ] || { echo "build-web: web/$1/$f is missing after the build" >&2; exit 1; }
  done
  node scripts/wasm-strip-names.mjs "web/$1/$2_bg.wasm"
  # wasm-pack writes a .gitignore of '*' (npm pack would obey it) and a package.json into the
  # output: the repository ignores both directories, and web/package.json is the npm package.
  rm -f "web/$1/package.json" "web/$1/.gitignore"
}

t0=$(date +%s)
build pkg popup wasm-generator generator
build pkg-webgpu popup_webgpu wasm-render webgpu
build pkg-webgl popup_webgl wasm-render webgl
rm -rf web/pkg-render # the single renderer module of earlier builds
for f in web/pkg/popup_bg.wasm web/pkg-webgpu/popup_webgpu_bg.wasm web/pkg-webgl/popup_webgl_bg.wasm; do
  echo "    $f: $(( $(stat -c %s "$f") / 1024 )) KiB, gzip -9 $(( $(gzip -9c "$f" | wc -c) / 1024 )) KiB"
done
echo "    built in $(( $(date +%s) - t0 ))s"
