#!/usr/bin/env bash
# ctest exports.teaser_kit_slices: the Teaser's print kit at 1:10 (261 parts, six 250 x 210 mm
# plates) sliced plate by plate by PrusaSlicer's CLI, every part's first layer >= 30 % of its
# footprint. Exit 77 (SKIP) without prusa-slicer.
set -euo pipefail
masonry="$1"; src="$2"
command -v prusa-slicer > /dev/null 2>&1 || { echo "SKIP: no prusa-slicer" >&2; exit 77; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$masonry" blocks "$src/scenes/teaser.json" --out "$out/kit" --quiet --formats 3mf --print-scale 0.1
ls "$out/kit/plates"
bash "$src/tests/web/slice_check.sh" "$out/gcode" "$out"/kit/plates/*.3mf
bash "$src/tests/web/slice_check.sh" --first-layer "$out"/kit/plates/*.3mf > "$out/first_layer.txt" || { grep FAIL "$out/first_layer.txt"; exit 1; }
echo "first layer / footprint over $(grep -c ratio= "$out/first_layer.txt") parts: min $(grep -o 'ratio=[0-9.]*' "$out/first_layer.txt" | cut -d= -f2 | sort -n | head -1)"
