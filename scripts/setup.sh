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
fi

# binaryen's wasm-opt, which scripts/build-web.sh runs on the generator module (6.6 % smaller;
# without it the page is built as before), and the page tests' tools. Without the browser
# (scripts/serve.sh) a failing npm is not fatal.
step "npm packages: binaryen's wasm-opt and the page tests' tools (tests/package-lock.json)"
if [ -d tests/node_modules/playwright-core ] && [ -x tests/node_modules/.bin/wasm-opt ] &&
    [ tests/node_modules/.package-lock.json -nt tests/package-lock.json ]; then
  echo "    already installed"
elif [ "$WITH_BROWSER" = 1 ]; then
  (cd tests && npm ci --no-audit --no-fund --loglevel=error)
else
  (cd tests && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "    npm ci failed: the page is built without wasm-opt"
fi
done_step
echo "==> setup: everything is in place"
