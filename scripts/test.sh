#!/usr/bin/env bash
# Sets up, builds and runs every test. `--sanitize` builds with ASan + UBSan in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-asan
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # Once is enough for: the Teaser kit's slicing (the slicer's view of the files), and the full
  # pipelines (blocks, verify, run) of the robustness test's valid scenes, which the Run/Verify
  # tests already take through the sanitizers, and Bullet's scatter against the LP (twelve arch
  # runs of physics; the separating-axis cache's memory paths run in SatCache.*); every bad input
  # and hostile path still runs here.
  exclude=(-LE slow_client -E 'Robustness\.DocumentedOutcome/(blocks|verify|run)_(paraboloid_s|closed_ring|min_force_near_one)|BulletAgainstLp\.')
else
  dir=build
  exclude=()
fi
bash scripts/configure.sh "$dir"
cmake --build "$dir" -j 2
ctest --test-dir "$dir" -j 2 --output-on-failure --timeout 600 "${exclude[@]}"
