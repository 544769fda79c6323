#!/usr/bin/env bash
# Sets up, builds and runs every test. `--sanitize` builds with ASan + UBSan in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-asan
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  exclude=(-LE slow_client)  # the Teaser kit's slicing checks the slicer's view of the files: once is enough
else
  dir=build
  exclude=()
fi
bash scripts/configure.sh "$dir"
cmake --build "$dir" -j 2
ctest --test-dir "$dir" -j 2 --output-on-failure --timeout 600 "${exclude[@]}"
