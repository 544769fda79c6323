#!/usr/bin/env bash
# Sets up, builds and runs every test. `--sanitize` builds with clang, ASan + UBSan in build-asan/
# (the same build scripts/fuzz.sh fuzzes: one sanitizer build instead of two).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-asan
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$PWD/tests/ubsan.supp"
  # Once is enough for: the Teaser kit's slicing (the slicer's view of the files), and the full
  # pipelines (blocks, verify, run) of the robustness test's valid scenes, which the Run/Verify
  # tests already take through the sanitizers, and Bullet's scatter against the LP (twelve arch
  # runs of physics; the separating-axis cache's memory paths run in SatCache.*); every bad input
  # and hostile path still runs here. Stairs (b) in the contact model (17 s in Release, over the
  # 600 s limit with clang's coverage instrumentation): the contact model's paths run under the
  # sanitizers in Verify.TargetScene* and Contact.*.
  exclude=(-LE slow_client -E 'Robustness\.DocumentedOutcome/(blocks|verify|run)_(paraboloid_s|closed_ring|min_force_near_one)|BulletAgainstLp\.|Verify\.StairsBottomStandsInTheContactModelAsPrinted')
else
  dir=build
  exclude=()
fi
bash scripts/configure.sh "$dir"
cmake --build "$dir" -j 2
ctest --test-dir "$dir" -j 2 --output-on-failure --timeout 600 "${exclude[@]}"
