#!/usr/bin/env bash
# Sweep throughput (issue 16): throughput.json at -j 1, -j 2 and under mpirun -np 2 (one slot per
# rank), 3 runs each, median jobs/s and the sorted results compared across modes (timings aside).
# Usage: benchmarks/sweeps/throughput.sh [MASONRY] [OUT.md]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
masonry="${1:-$root/build/masonry}"
out="${2:-$root/benchmarks/results/2core-x86_64/sweep_throughput.md}"
work="$(mktemp -d)"
modes=("j1:$masonry sweep $here/throughput.json -j 1 -q" "j2:$masonry sweep $here/throughput.json -j 2 -q")
if command -v mpirun > /dev/null; then
  modes+=("mpi2:mpirun --allow-run-as-root --oversubscribe -np 2 $masonry sweep $here/throughput.json -q")
fi
for m in "${modes[@]}"; do
  name="${m%%:*}"; cmd="${m#*:}"
  for r in 1 2 3; do
    $cmd --out "$work/$name-$r"
  done
done
python3 - "$work" "$out" "${#modes[@]}" <<'PY'
import json, os, re, statistics, sys
work, out = sys.argv[1], sys.argv[2]
T = re.compile(r"wall|^time_(?!step_s$|to_failure_s$)|solve_s$")
def norm(o):
    if isinstance(o, dict):
        return {k: norm(v) for k, v in o.items() if not T.search(k) and k not in ("cpu_s", "host", "rank")}
    if isinstance(o, list):
        return [norm(v) for v in o]
    return o
rows, ref = [], None
for name, label in (("j1", "-j 1"), ("j2", "-j 2"), ("mpi2", "mpirun -np 2 (1 slot per rank)")):
    runs = [os.path.join(work, f"{name}-{r}") for r in (1, 2, 3)]
    if not os.path.exists(runs[0]):
        continue
    info = [json.load(open(os.path.join(d, "run.json"))) for d in runs]
    lines = [sorted((json.dumps(norm(json.loads(l)), sort_keys=True) for l in open(os.path.join(d, "results.jsonl")))) for d in runs]
    ref = ref or lines[0]
    cpu = [sum(json.loads(l)["cpu_s"] for l in open(os.path.join(d, "results.jsonl"))) for d in runs]
    rows.append((label, info[0]["jobs"], statistics.median(i["wall_s"] for i in info), statistics.median(i["jobs_per_s"] for i in info),
                 statistics.median(cpu), all(l == ref for l in lines)))
with open(out, "w") as f:
    f.write("# Sweep throughput (benchmarks/sweeps/throughput.sh)\n\n")
    f.write("40 jobs (benchmarks/sweeps/throughput.json: arch LP verdicts ~0.03 s, Bullet screening formwork ~0.2 s); "
            "median of 3 runs per mode on this 2-core machine. *Same results*: the sorted results lines equal -j 1's "
            "run 1 once timings, host and rank are removed.\n\n")
    f.write("| mode | jobs | wall s | jobs/s | Σ job CPU s | same results |\n|---|---|---|---|---|---|\n")
    for label, n, w, r, c, same in rows:
        f.write(f"| {label} | {n} | {w:.2f} | {r:.2f} | {c:.2f} | {'yes' if same else 'NO'} |\n")
print(open(out).read())
PY
rm -rf "$work"
