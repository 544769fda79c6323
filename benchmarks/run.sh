#!/usr/bin/env bash
# Builds (Release) and runs the benchmarks; JSON results go to benchmarks/results/<machine>/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/configure.sh build
cmake --build build -j 2 --target bench_tna
machine="$(nproc)core-$(uname -m)"
mkdir -p "benchmarks/results/$machine"
./build/benchmarks/bench_tna --benchmark_repetitions="${REPS:-3}" --benchmark_report_aggregates_only=true \
  --benchmark_out="benchmarks/results/$machine/bench_tna.json" --benchmark_out_format=json "$@"
cmake --build build -j 2 --target bench_sim
./build/benchmarks/bench_sim "benchmarks/results/$machine" ${SIM_QUICK:+--quick}
cmake --build build -j 2 --target bench_verify
./build/benchmarks/bench_verify "benchmarks/results/$machine"
cmake --build build -j 2 --target bench_form
./build/benchmarks/bench_form "benchmarks/results/$machine" scenes ${FORM_QUICK:+--quick}
cmake --build build -j 2 --target bench_blocks
./build/benchmarks/bench_blocks "benchmarks/results/$machine" scenes ${FORM_QUICK:+--quick}
cmake --build build -j 2 --target bench_table1
./build/benchmarks/bench_table1 scenes benchmarks/results
cmake --build build -j 2 --target bench_speed_error
./build/benchmarks/bench_speed_error benchmarks/results scenes ${FORM_QUICK:+--quick}
