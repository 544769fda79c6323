#!/usr/bin/env bash
# Fuzzes the input readers with libFuzzer (issue "Hostile and careless input"):
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# builds tests/fuzz in build-asan/ (clang, ASan + UBSan + coverage on every library: the build of
# scripts/test.sh --sanitize, configured by scripts/configure.sh build-asan), then runs
# each target (default: all six) for SECONDS (default 60) on its seed corpus: the committed
# entries of tests/fuzz/corpus/<target>/ (seeds and every crash found so far: they replay first)
# plus the matching files of scenes/ and tests/data/. Fails on any crash, leak, timeout (20 s per
# input), out-of-memory (3 GB) or non-input-error exception; the reproducer is left in
# build-asan/fuzz/findings/<target>/ (copy it into tests/fuzz/corpus/<target>/ once fixed).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_scene fuzz_form_file fuzz_mesh fuzz_heightmap fuzz_assembly fuzz_sweep)
bash scripts/setup.sh
bash scripts/configure.sh build-asan
cmake --build build-asan -j 2 --target fuzzers
out=build-asan/fuzz

seeds() {  # the read-only seed folders and files of one target
  case "$1" in
    fuzz_scene) ls scenes/*.json tests/data/scenes/*.json tests/data/bad-input/*.json tests/data/bad/*.json 2>/dev/null | grep -v '\.form\.json$' ;;
    fuzz_form_file) ls tests/data/peer-cases/*.json tests/data/bad-input/*.form.json tests/data/bad/*_form.json 2>/dev/null | grep -v session ;;
    fuzz_mesh) ;;  # format byte + file: only the committed corpus
    fuzz_heightmap) ls tests/data/bad-input/*.png ;;
    fuzz_assembly) grep -l '"assembly"' scenes/*.json tests/data/bad-input/*.json 2>/dev/null ;;
    fuzz_sweep) ;;  # sweeps name their scenes by path: only the committed corpus (scenes arch.json, vault.json)
  esac
}

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:symbolize=1 UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$PWD/tests/ubsan.supp"
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"
failed=0
summary=()
for t in "${targets[@]}"; do
  work="$out/corpus/$t" findings="$out/findings/$t" seed="$out/seeds/$t"
  mkdir -p "$work" "$findings" "$seed" "tests/fuzz/corpus/$t"
  rm -f "$seed"/*
  while read -r f; do [ -n "$f" ] && cp "$f" "$seed/$(echo "$f" | tr / _)"; done < <(seeds "$t")
  echo "== $t: ${seconds} s ($(ls "tests/fuzz/corpus/$t" | wc -l) committed + $(ls "$seed" | wc -l) seed inputs) ==" >&2
  log="$out/$t.log"
  set +e
  "build-asan/tests/fuzz/$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=3000 -max_len=65536 \
      -dict=tests/fuzz/json.dict -artifact_prefix="$findings/" -print_final_stats=1 \
      "$work" "tests/fuzz/corpus/$t" "$seed" > "$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  if [ $rc -ne 0 ]; then
    failed=1
    summary+=("$t: FAILED (exit $rc) after ${runs:-0} runs; reproducer: $(ls -t "$findings" | head -1)")
    grep -E "ERROR|SUMMARY|fuzz: not an input error|runtime error|==[0-9]+==" "$log" | head -20 >&2 || true
  else
    summary+=("$t: ${runs:-0} runs, coverage ${cov:-0} edges, 0 crashes")
  fi
done
echo "== fuzzing summary (${seconds} s per target) ==" >&2
printf '%s\n' "${summary[@]}" >&2
exit $failed
