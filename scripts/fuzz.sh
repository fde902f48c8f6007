#!/usr/bin/env bash
# Fuzzes import + generation (fuzz/fuzz_targets/generate.rs) with cargo-fuzz / libFuzzer.
#
#   scripts/fuzz.sh [SECONDS]      # default 600
#
# What it does, each step idempotent:
#   1. installs cargo-fuzz with `cargo install cargo-fuzz --locked` if it is missing;
#   2. seeds fuzz/corpus/generate/ from tests/models/*.glb (copied at run time, never
#      committed), as they are and as .gltf + .bin pairs in the target's tagged layout, and
#      with their texture (tests/models/Textures/colormap.png) inside the GLB, as it is (the
#      library decodes it) and tagged for the page's path (the target hands the images over
#      as a browser might);
#   3. runs the target for SECONDS (-max_total_time) and prints the executions.
#
# Toolchain: cargo-fuzz passes nightly-only flags (-Zsanitizer, sancov passes). On the stable
# toolchain this works with RUSTC_BOOTSTRAP=1, which this script sets; FUZZ_TOOLCHAIN=nightly
# uses `cargo +nightly fuzz` instead when a nightly is installed. The code is safe Rust, so the
# default sanitizer is none (about twice the executions of ASan); FUZZ_SANITIZER=address turns
# ASan on. Debug assertions are on (-a), so integer overflow is a crash, as in `cargo test`.
#
# Crashes and timeouts land in fuzz/artifacts/generate/; reproduce one with
#   RUSTC_BOOTSTRAP=1 cargo fuzz run -s none -a generate fuzz/artifacts/generate/crash-...
# and keep it as a regression test in crate/tests/hostile.rs (bytes inline, not a file).
#
# Extra arguments after SECONDS go to libFuzzer (e.g. -jobs=2 -workers=2).
set -euo pipefail

seconds="${1:-600}"
shift || true
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
fuzz="$root/fuzz"
models="$root/tests/models"
corpus="$fuzz/corpus/generate"
log="$fuzz/artifacts/generate.log"
sanitizer="${FUZZ_SANITIZER:-none}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$fuzz/target}"

if [ -n "${FUZZ_TOOLCHAIN:-}" ]; then
    cargo_fuzz=(cargo "+$FUZZ_TOOLCHAIN" fuzz)
else
    export RUSTC_BOOTSTRAP=1
    cargo_fuzz=(cargo fuzz)
fi

# 1. cargo-fuzz.
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "installing cargo-fuzz ..."
    cargo install cargo-fuzz --locked
fi
cargo fuzz --version

# 2. Seed corpus.
mkdir -p "$corpus" "$fuzz/artifacts/generate"
if compgen -G "$models/*.glb" >/dev/null; then
    for m in "$models"/*.glb; do
        cp -f "$m" "$corpus/$(basename "$m")"
    done
    # The same models in the target's tagged layout: tag 0, four option bytes and the GLB;
    # and as a .gltf plus a .bin: tag 1, four option bytes, the JSON's length (u16 LE), the
    # JSON, the bin.
    if command -v python3 >/dev/null; then
        python3 - "$corpus" "$models"/*.glb <<'PY'
import json, os, struct, sys
out = sys.argv[1]
for path in sys.argv[2:]:
    b = open(path, "rb").read()
    pos, js, bin_ = 12, None, b""
    while pos + 8 <= len(b):
        n, t = struct.unpack_from("<II", b, pos)
        body = b[pos + 8:pos + 8 + n]
        if t == 0x4E4F534A:
            js = json.loads(body)
        elif t == 0x004E4942:
            bin_ = body
        pos += 8 + n
    if js is None or not js.get("buffers"):
        continue
    js["buffers"][0]["uri"] = "model.bin"
    j = json.dumps(js, separators=(",", ":")).encode()
    if len(j) > 0xFFFF:
        continue
    name = os.path.splitext(os.path.basename(path))[0]
    with open(os.path.join(out, name + ".glb-tagged"), "wb") as f:
        f.write(bytes([0, 0, 40, 0x10, 0x81]) + b)
    with open(os.path.join(out, name + ".gltf-pair"), "wb") as f:
        f.write(bytes([1, 20, 100, 0x21, 3]) + struct.pack("<H", len(j)) + j + bin_)
    # The model with its texture inside the GLB (a buffer view), so that colour is decoded:
    # as it is (the library decodes it), and tagged with byte 1's top bit (the page's path:
    # the target hands the images over as a browser might).
    png = os.path.join(os.path.dirname(path), "Textures", "colormap.png")
    if js.get("images") and os.path.exists(png) and len(b) < 60000:
        img = open(png, "rb").read()
        off = (len(bin_) + 3) // 4 * 4
        data = bin_.ljust(off, b"\0") + img
        data = data.ljust((len(data) + 3) // 4 * 4, b"\0")
        js.setdefault("bufferViews", []).append({"buffer": 0, "byteOffset": off, "byteLength": len(img)})
        js["images"] = [{"bufferView": len(js["bufferViews"]) - 1, "mimeType": "image/png"}]
        js["buffers"][0] = {"byteLength": len(data)}
        jj = json.dumps(js, separators=(",", ":")).encode()
        jj = jj.ljust((len(jj) + 3) // 4 * 4, b" ")
        body = struct.pack("<II", len(jj), 0x4E4F534A) + jj + struct.pack("<II", len(data), 0x004E4942) + data
        glb = struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body
        with open(os.path.join(out, name + "-textured.glb"), "wb") as f:
            f.write(glb)
        with open(os.path.join(out, name + "-textured.glb-browser"), "wb") as f:
            f.write(bytes([0, 0x80 | 40, 40, 0x10, 0x81]) + glb)
PY
    fi
else
    echo "no seed models at $models: starting from an empty corpus" >&2
fi
echo "corpus: $(ls "$corpus" | wc -l) inputs in $corpus"

# 3. Run. -timeout: one execution over 10 s is a finding; -rss_limit_mb: so is 2 GB.
cd "$root"
set +e
"${cargo_fuzz[@]}" run -s "$sanitizer" -a generate "$corpus" -- \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=131072 \
    -print_final_stats=1 "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}
set -e
runs=$(grep -E '^Done [0-9]+ runs' "$log" | tail -1)
last=$(grep -E '^#[0-9]+' "$log" | tail -1)
echo "----"
echo "last status: ${last:-none}"
echo "${runs:-no 'Done' line (the run stopped early: see $log)}"
grep -E 'stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb' "$log" || true
ls "$fuzz/artifacts/generate" | grep -E '^(crash|timeout|oom|leak|slow-unit)-' || echo "no crash, timeout or oom artifacts"
exit "$status"
