#!/usr/bin/env bash
# Installs every Debian 12 package the build, tests and benchmarks need. Idempotent.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libsuitesparse-dev libmuparser-dev libassimp-dev libpng-dev
  nlohmann-json3-dev libcli11-dev libtinygltf-dev libstb-dev libminizip-dev
  libbullet-dev libbullet-extras-dev coinor-libclp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin  # masonry sweep under mpirun (issue 16)
  libcpp-httplib-dev  # masonry view: the viewer served on 127.0.0.1 (issue 17)
  python3  # scenes/generality/generate.py and benchmarks/generality/run.py (generality_suite.* tests)
  chromium prusa-slicer  # real clients of the exports (tests/web: three.js in headless Chromium, slicing the print kit)
  clang libfuzzer-14-dev libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer targets of tests/fuzz
)
command -v node > /dev/null 2>&1 || packages+=(nodejs npm)  # glTF validator tests
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present" >&2
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# Khronos glTF-Validator, three.js and playwright-core for the export tests (npm registry; pinned
# by package-lock.json)
here="$(cd "$(dirname "$0")/.." && pwd)"
nm="$here/tests/web/node_modules"
if [ ! -d "$nm/gltf-validator" ] || [ ! -d "$nm/three" ] || [ ! -d "$nm/playwright-core" ]; then
  (cd "$here/tests/web" && npm ci --no-audit --no-fund --loglevel=error)
fi
# the browser viewer (web/): three.js and esbuild, which bundles them into build/web/viewer.js
if [ ! -x "$here/web/node_modules/.bin/esbuild" ] || [ ! -d "$here/web/node_modules/three" ]; then
  (cd "$here/web" && npm ci --no-audit --no-fund --loglevel=error)
fi
