#!/usr/bin/env bash
# Installs what building, serving and testing Popup needs, skipping whatever is already there.
# Run by scripts/serve.sh and scripts/test.sh; safe to run again. Stops at the first failing
# step and names it.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"
WITH_BROWSER=${WITH_BROWSER:-1}

step() { STEP="$1"; STEP_T0=$(date +%s); echo "==> setup: $1"; }
done_step() { echo "    done in $(( $(date +%s) - STEP_T0 ))s"; }
trap 'echo "setup FAILED at step: ${STEP:-start}. Fix the problem above and run the command again." >&2' ERR

lock_version() { # version of a crate in Cargo.lock
  awk -v n="$1" '$0 == "name = \"" n "\"" { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock
}

wasm_std_present() {
  local dir
  dir=$(rustc --print target-libdir --target wasm32-unknown-unknown 2>/dev/null) || return 1
  ls "$dir"/libstd-*.rlib >/dev/null 2>&1
}

step "wasm32-unknown-unknown target"
if wasm_std_present; then
  echo "    already installed"
elif command -v rustup >/dev/null && rustup target add wasm32-unknown-unknown && wasm_std_present; then
  echo "    added with rustup"
else
  echo "    rustup could not add the target; building std for wasm with Debian's rustc-web (TOOLCHAIN.md)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq rustc-web cargo-web rust-web-src lld-22
  scratch=$(mktemp -d)
  (cd "$scratch" && PATH=/usr/bin:$PATH cargo new -q --lib wasmstd && cd wasmstd &&
     PATH=/usr/bin:$PATH RUSTC_BOOTSTRAP=1 cargo build -q --release --target wasm32-unknown-unknown \
       -Zbuild-std=std,panic_abort,test,proc_macro)
  dest=/usr/lib/rustlib/wasm32-unknown-unknown/lib
  mkdir -p "$dest"
  find "$scratch/wasmstd/target/wasm32-unknown-unknown/release/deps" -name '*.rlib' ! -name 'libwasmstd*' -exec cp {} "$dest/" \;
  export PATH=/usr/bin:$PATH
  wasm_std_present || { echo "the wasm standard library is still missing" >&2; false; }
fi
done_step

WB_VERSION=$(lock_version wasm-bindgen)
step "wasm-bindgen-cli $WB_VERSION (the version in Cargo.lock)"
if command -v wasm-bindgen >/dev/null && [ "$(wasm-bindgen --version | awk '{print $2}')" = "$WB_VERSION" ]; then
  echo "    already installed"
else
  # Without --locked: with it, one of its dependencies is missing from this registry.
  cargo install -q wasm-bindgen-cli --version "$WB_VERSION" --force
fi
done_step

WP_VERSION=0.15.1
step "wasm-pack $WP_VERSION"
if command -v wasm-pack >/dev/null && [ "$(wasm-pack --version | awk '{print $2}')" = "$WP_VERSION" ]; then
  echo "    already installed"
else
  cargo install -q wasm-pack --version "$WP_VERSION" --force
fi
done_step

# Optional: scripts/build-web.sh runs the generator module through wasm-opt where it is on PATH
# (6 % smaller) and builds without it otherwise, so a machine without apt (or not root) skips this.
step "binaryen's wasm-opt (Debian package, optional)"
if command -v wasm-opt >/dev/null; then
  echo "    already installed: $(wasm-opt --version | head -1)"
elif command -v apt-get >/dev/null && [ "$(id -u)" = 0 ] &&
    { DEBIAN_FRONTEND=noninteractive apt-get install -y -qq binaryen >/dev/null 2>&1 ||
      { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq binaryen; }; }; then
  echo "    installed: $(wasm-opt --version | head -1)"
else
  echo "    skipped (no apt, or it failed): the page is built without wasm-opt"
fi
done_step

if [ "$WITH_BROWSER" = 1 ]; then
  step "Chromium and ChromeDriver (Debian packages)"
  if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then
    echo "    already installed: $(/usr/bin/chromium --version 2>/dev/null | head -1)"
  else
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq chromium chromium-driver
  fi
  done_step

  step "npm packages for the end-to-end tests (tests/package-lock.json)"
  if [ -d tests/node_modules/playwright-core ] && [ tests/node_modules/.package-lock.json -nt tests/package-lock.json ]; then
    echo "    already installed"
  else
    (cd tests && npm ci --no-audit --no-fund --loglevel=error)
  fi
  done_step
fi
echo "==> setup: everything is in place"
