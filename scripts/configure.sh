#!/usr/bin/env bash
# Configures a build folder with the project's one set of flags per folder, so that
# scripts/run.sh and scripts/test.sh share build/ and neither recompiles what the other built:
#   build/       Release, warnings as errors (the main binary, tests, benchmarks)
#   build-asan/  clang, RelWithDebInfo, ASan + UBSan and libFuzzer's coverage on every library,
#                warnings as errors, no benchmarks: the sanitizer tests (scripts/test.sh --sanitize)
#                and the fuzz targets (scripts/fuzz.sh) from one build
# Usage: scripts/configure.sh build|build-asan
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-build}" in
  build) cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMASONRY_WERROR=ON > /dev/null ;;
  build-asan) cmake -S . -B build-asan -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
                    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMASONRY_FUZZ=ON -DMASONRY_BUILD_BENCHMARKS=OFF -DMASONRY_WERROR=ON > /dev/null ;;
  *) echo "usage: scripts/configure.sh build|build-asan" >&2; exit 2 ;;
esac
