#!/usr/bin/env bash
# Installs what is missing (without the browser), builds the wasm package and serves the page
# on http://127.0.0.1:$PORT/ (default 8080).
set -euo pipefail
cd "$(dirname "$0")/.."
WITH_BROWSER=0 bash scripts/setup.sh
bash scripts/build-web.sh
export PORT="${PORT:-8080}"
exec node web/serve.mjs
