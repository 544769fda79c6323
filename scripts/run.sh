#!/usr/bin/env bash
# Sets up, builds (Release) and runs the main job on a scene (default: the Teaser, paper Fig. 1)
# into out/<scene name>/: form diagram -> fit -> blocks -> Bullet. Extra arguments go to `masonry run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-scenes/teaser.json}"
shift || true
bash scripts/setup.sh
bash scripts/configure.sh build
cmake --build build -j 2 --target masonry
name="$(basename "$scene" .json)"
rm -rf "out/$name"
./build/masonry run "$scene" --out "out/$name" "$@"
echo "results: out/$name/report.json (Table 1 keys + simulation verdict), form.svg, force.svg, pattern.svg, render.png, blocks.glb, blocks.obj, parts.json, collapse.glb, frame_*.png"
