#!/usr/bin/env bash
# ctest: generates a small block model and validates its blocks.glb with the Khronos validator.
set -euo pipefail
masonry="$1"; src="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$masonry" blocks "$src/tests/data/scenes/generate.json" --out "$out/b" --quiet --count 60 --formats glb
node "$src/tests/web/validate_gltf.js" "$out/b/blocks.glb"
