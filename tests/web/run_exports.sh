#!/usr/bin/env bash
# ctest fixture (exports.run): one small `masonry run` whose files the real-client checks open:
# a 2 m dome of ~40 blocks, every export, the print kit at 1:10 on the default 250 x 210 bed.
set -euo pipefail
masonry="$1"; src="$2"; out="$3"
rm -rf "$out"
"$masonry" run "$src/tests/data/scenes/base.json" --out "$out" -q --formats glb,obj,stl,3mf \
  --set blocks.count=40 --set blocks.thickness=0.08 --set blocks.print_scale=0.1 \
  --set simulation.settle=1.5 --set simulation.load_rate=0.6 --set simulation.gravity_ramp=1.0
ls "$out"
