#!/usr/bin/env bash
# Style checks of the project's own C++ (not third-party code):
#   scripts/lint.sh            reformat every file in place (clang-format, .clang-format)
#   scripts/lint.sh --check    fail when a file is not formatted (CI)
#   scripts/lint.sh --tidy     clang-tidy (.clang-tidy) over the sources, using build/compile_commands.json
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.h')
case "${1:-}" in
  --check)
    clang-format --dry-run -Werror "${files[@]}"
    echo "lint: ${#files[@]} files formatted" ;;
  --tidy)
    [ -f build/compile_commands.json ] || { echo "lint: configure build/ first (scripts/configure.sh build)" >&2; exit 2; }
    mapfile -t srcs < <(git ls-files '*.cpp' | grep -v '^tests/\|^benchmarks/')
    clang-tidy -p build --quiet "${srcs[@]}" ;;
  "") clang-format -i "${files[@]}" ;;
  *) echo "usage: scripts/lint.sh [--check|--tidy]" >&2; exit 2 ;;
esac
