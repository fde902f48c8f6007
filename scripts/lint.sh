#!/usr/bin/env bash
# The gates: formatting (cargo fmt, the workspace and the fuzz crate), clippy with every
# warning an error (native and wasm32, all targets, and each wasm module's features alone; the
# lints are in Cargo.toml's [workspace.lints]), and the fuzz target still building (it is outside the workspace).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

# rustfmt and clippy are rustup components that a minimal toolchain lacks.
if ! cargo fmt --version >/dev/null 2>&1 || ! cargo clippy --version >/dev/null 2>&1; then
  step_add="rustup component add rustfmt clippy"
  echo "--> lint: $step_add"
  $step_add
fi

step() {
  echo "--> lint: $*"
  "$@"
}

step cargo fmt --all --check
step cargo fmt --manifest-path fuzz/Cargo.toml --check
step cargo clippy --all-targets --locked -- -D warnings
step cargo clippy --target wasm32-unknown-unknown --all-targets --locked -- -D warnings
# The page's two wasm modules (scripts/build-web.sh): each feature alone.
step cargo clippy --target wasm32-unknown-unknown --lib --locked --no-default-features --features generator -- -D warnings
step cargo clippy --target wasm32-unknown-unknown --lib --locked --no-default-features --features webgpu -- -D warnings
step cargo clippy --target wasm32-unknown-unknown --lib --locked --no-default-features --features webgl -- -D warnings
step cargo check --manifest-path fuzz/Cargo.toml --locked
