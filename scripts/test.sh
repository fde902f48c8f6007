#!/usr/bin/env bash
# Runs every test: native `cargo test`, wasm-bindgen tests in headless Chromium, and the
# end-to-end page tests. Installs what is missing first (scripts/setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

T0=$(date +%s)
SUMMARY=()
# A clean clone's build of everything is about 5 GB (target/, 4.6 GB measured): say so at the
# start when the disk is shorter than that, not as a compiler's "No space left on device"
# half an hour in.
free_kb=$(df -Pk . | awk 'NR == 2 { print $4 }')
if [ "${free_kb:-0}" -lt $((6 * 1024 * 1024)) ]; then
  echo "warning: $((${free_kb:-0} / 1024)) MB free on this disk; building and testing everything takes about 5 GB (target/): free some space or the run may fail" >&2
fi
# A one-off build gains nothing from incremental state (a third of target/ in a clean clone).
if [ -n "${CI:-}" ]; then
  export CARGO_INCREMENTAL=0
fi
phase() {
  local name="$1"; shift
  local t=$(date +%s)
  echo "==> test: $name"
  if ! "$@"; then
    echo "test FAILED in phase: $name" >&2
    exit 1
  fi
  SUMMARY+=("$name: $(( $(date +%s) - t ))s")
}

phase "setup" bash scripts/setup.sh
phase "format and lints (cargo fmt --check, clippy native and wasm32, fuzz target builds)" bash scripts/lint.sh
phase "native tests (cargo test)" cargo test --workspace --locked
phase "wasm tests in headless Chromium (wasm-bindgen-test)" \
  env CHROMEDRIVER=/usr/bin/chromedriver WASM_BINDGEN_TEST_TIMEOUT=300 \
  cargo test -p popup --locked --target wasm32-unknown-unknown --test web --test render
phase "build the page (wasm-pack, release)" bash scripts/build-web.sh
phase "page: TypeScript check and unit tests (tsc, node:test)" bash -c 'cd tests && npm run typecheck && npm run unit'
phase "end-to-end page tests (Playwright, headless Chromium)" bash -c 'cd tests && npm test'

echo "==> test: all passed in $(( $(date +%s) - T0 ))s"
printf '    %s\n' "${SUMMARY[@]}"
