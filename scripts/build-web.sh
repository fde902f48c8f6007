#!/usr/bin/env bash
# Builds the wasm packages the page loads (DESIGN §5):
#   web/pkg         popup.js, popup_bg.wasm, popup.d.ts: the generator (`generate`, …), the
#                   module the worker runs (cargo feature `generator`, profile wasm-generator;
#                   without the feature `decoders`: the browser decodes texture images, web/images.js);
#   web/pkg-webgpu  popup_webgpu.js, …: the wgpu renderer on WebGPU and the small helpers the
#                   page's main thread uses (feature `webgpu`, profile wasm-render, for size);
#   web/pkg-webgl   popup_webgl.js, …: the same on WebGL2 (feature `webgl`), loaded instead
#                   where WebGPU is missing or fails.
# Never downloads anything: wasm-pack runs with --mode no-install and --no-opt, and
# wasm-bindgen-cli (the exact version in Cargo.lock) must be on PATH (scripts/setup.sh
# installs it). Prints the sizes, raw and gzip -9.
# Where binaryen's wasm-opt is installed (the npm package `binaryen`, pinned in
# tests/package.json; scripts/setup.sh installs it into tests/node_modules), each module is run
# through it after wasm-bindgen. The generator: `wasm-opt -Oz`, 7 % smaller raw (issue 16) with
# the same results and no measured cost in speed (V8 optimises the code again; LLVM's own
# opt-level "s" or "z" for the generator would be smaller still but 20-80 % slower, so the
# generator keeps opt-level 3). The renderers: `-Oz` without binaryen's inlining (`-aimfs 0
# -ocimfs 0`): WebGL2's 8 % smaller raw and 1-2 % smaller compressed, where plain -Oz is 9 %
# smaller raw but 3.5 % larger gzipped (the inlined copies compress worse). A wasm-opt
# elsewhere on PATH is not used (Debian's binaryen 108 writes a broken table export). Without
# it, or when its output does not pass scripts/wasm-opt-check.mjs, the module is used as
# wasm-bindgen wrote it.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

for tool in wasm-pack wasm-bindgen node; do
  if ! command -v "$tool" >/dev/null; then
    echo "build-web: $tool is not installed; run scripts/setup.sh first" >&2
    exit 1
  fi
done

# The features rustc enables for wasm32 (its defaults and simd128, .cargo/config.toml): wasm-opt
# must be told of each, or it rejects the module.
WASM_OPT_FEATURES=(--enable-simd --enable-bulk-memory --enable-sign-ext --enable-mutable-globals
  --enable-nontrapping-float-to-int --enable-reference-types --enable-multivalue)
WASM_OPT=tests/node_modules/.bin/wasm-opt
optimise() { # wasm-file wasm-opt-flags...
  local file=$1
  shift
  if [ ! -x "$WASM_OPT" ]; then
    echo "    $WASM_OPT is not installed (scripts/setup.sh): $file is left as wasm-bindgen wrote it"
    return
  fi
  local before=$(( $(stat -c %s "$file") / 1024 )) t=$(date +%s)
  if "$WASM_OPT" "$@" "${WASM_OPT_FEATURES[@]}" "$file" -o "$file.opt" && node scripts/wasm-opt-check.mjs "$file" "$file.opt"; then
    mv "$file.opt" "$file"
    echo "    $file: wasm-opt $* ($("$WASM_OPT" --version | head -1)): $before KiB -> $(( $(stat -c %s "$file") / 1024 )) KiB in $(( $(date +%s) - t ))s"
  else
    rm -f "$file.opt"
    echo "    wasm-opt failed on $file: it is left as wasm-bindgen wrote it" >&2
  fi
}

build() { # out-dir out-name profile feature [wasm-opt-flags...]
  echo "==> build-web: wasm-pack build ($4, profile $3, --target web) into web/$1"
  wasm-pack --log-level warn build crate --profile "$3" --target web --out-dir "../web/$1" \
    --out-name "$2" --mode no-install --no-opt --no-default-features --features "$4"
  for f in "$2.js" "$2_bg.wasm" "$2.d.ts"; do
    [ -s "web/$1/$f" ] || { echo "build-web: web/$1/$f is missing after the build" >&2; exit 1; }
  done
  if [ $# -gt 4 ]; then optimise "web/$1/$2_bg.wasm" "${@:5}"; fi
  node scripts/wasm-strip-names.mjs "web/$1/$2_bg.wasm"
  # wasm-pack writes a .gitignore of '*' (npm pack would obey it) and a package.json into the
  # output: the repository ignores both directories, and web/package.json is the npm package.
  rm -f "web/$1/package.json" "web/$1/.gitignore"
}

t0=$(date +%s)
build pkg popup wasm-generator generator -Oz
build pkg-webgpu popup_webgpu wasm-render webgpu -Oz -aimfs 0 -ocimfs 0
build pkg-webgl popup_webgl wasm-render webgl -Oz -aimfs 0 -ocimfs 0
rm -rf web/pkg-render # the single renderer module of earlier builds
for f in web/pkg/popup_bg.wasm web/pkg-webgpu/popup_webgpu_bg.wasm web/pkg-webgl/popup_webgl_bg.wasm; do
  echo "    $f: $(( $(stat -c %s "$f") / 1024 )) KiB, gzip -9 $(( $(gzip -9c "$f" | wc -c) / 1024 )) KiB"
done
echo "    built in $(( $(date +%s) - t0 ))s"
