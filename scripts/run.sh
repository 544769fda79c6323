#!/usr/bin/env bash
# Sets up, builds (Release) and runs the main job on a scene (default: the bundled default
# scene) into out/<scene name>/. Extra arguments go to `masonry fit`.
set -euo pipefail
cd "$(dirname "$0")/.."
scene="${1:-scenes/default.json}"
shift || true
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j 2 --target masonry
name="$(basename "$scene" .json)"
./build/masonry fit "$scene" --out "out/$name" "$@"
echo "results: out/$name/report.json, thrust.obj, diagrams.json, form.svg, force.svg"
