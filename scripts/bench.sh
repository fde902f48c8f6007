#!/usr/bin/env bash
# The benchmark: every stage of the pipeline, natively and in wasm (headless Chromium), on
# building-small-c.glb, a 200,000-triangle procedural organic model, the deep building
# (sample:deep) and the path programme's worst cases (sample:stair, sample:wedge: long runs in
# every column) at N = 64, 128, 256 and 512; medians of RUNS runs (default 5), peak memory,
# output sizes, the placement search apart from the card, and the wasm/native ratio measured
# in the same run on the same machine; then the time after voxelization at eleven sizes
# against N² log N, as a table and a chart (target/growth.svg); and the page itself (headless
# Chromium, its worker pool): file picked -> searched card for four models × the presets
# (tests/bench/presets-page.mjs, PAGE_RUNS runs, default 3).
#   [PAGE_RUNS=3] bash scripts/bench.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"
RUNS=${1:-5}
bash scripts/setup.sh >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/{print $2}') GiB"
echo
echo "## native (release, one thread)"
cargo build --release -q -p popup --bin popup-bench
json=$(mktemp)
./target/release/popup-bench --runs "$RUNS" --json "$json"
echo
echo "## wasm in headless Chromium (release build of web/pkg)"
bash scripts/build-web.sh >/dev/null
echo "| model | N | import | voxelize | visible | realize | refine | openings | layout | verify | view | outputs | wasm total | native total | wasm/native | outputs wasm/native | wasm memory MB | native peak MB | search wasm | search native |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
node tests/bench/wasm-bench.mjs "$json" --runs "$RUNS"
rm -f "$json"
echo
echo "## the page in headless Chromium: file picked -> searched card, per model and preset (worker pool; median of PAGE_RUNS, default 3)"
node tests/bench/presets-page.mjs --runs "${PAGE_RUNS:-3}"
echo
echo "## growth after voxelization, native (chart: target/growth.svg; docs/growth.svg, shown in docs/performance.md, is a copy)"
./target/release/popup-bench --runs "$RUNS" --growth target/growth.svg
