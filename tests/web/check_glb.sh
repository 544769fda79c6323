#!/usr/bin/env bash
# ctest: records an arch simulation and validates its collapse.glb with the Khronos validator.
set -euo pipefail
masonry="$1"; src="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$masonry" simulate "$src/scenes/arch.json" --out "$out/arch" --record --quiet \
  --set assembly.arch.blocks=8 --set simulation.settle=1
node "$src/tests/web/validate_gltf.js" "$out/arch/collapse.glb"
