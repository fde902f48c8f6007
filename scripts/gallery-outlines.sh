#!/usr/bin/env bash
# The README's "Cut edges follow the model" pictures (docs/gallery/outlines): the temple's
# cutter card with the grid's cut lines and on the model's outlines, the columns' part of
# the sheet drawn by headless Chromium from the CLI's SVG.
# Usage: bash scripts/gallery-outlines.sh   (after cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/gallery/outlines
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
chrome=$(command -v chromium || command -v chromium-browser || command -v google-chrome)
# The region of the sheet (mm): x, y, width, height.
view="28 112 80 84"
for kind in grid outlines; do
  flag=""
  [ "$kind" = grid ] && flag="--grid-cuts"
  ./target/release/popup sample:temple --for cutter $flag --no-colour --svg "$tmp/$kind.svg" > /dev/null
  # The region at 900 px wide, lines thin enough to see the corners.
  sed -E "s/width=\"[0-9.]+mm\" height=\"[0-9.]+mm\" viewBox=\"[^\"]*\"/width=\"900\" height=\"945\" viewBox=\"$view\"/; s/stroke-width=\"0.25\"/stroke-width=\"0.12\"/g" \
    "$tmp/$kind.svg" > "$tmp/$kind-crop.svg"
  "$chrome" --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=900,945 \
    --screenshot="$out/temple-$kind.png" "file://$tmp/$kind-crop.svg" 2> /dev/null
done
echo "wrote $out/temple-grid.png and $out/temple-outlines.png"
