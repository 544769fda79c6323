#!/usr/bin/env python3
"""Robustness in the counts (issue 19): one scene through `masonry blocks` at every form-diagram
vertex count and every block count of a range, with the success matrix as markdown.

    python3 benchmarks/generality/count_sweep.py --masonry build/masonry --scene scenes/teaser.json \
        --out /tmp/sweep [--vertices 250:1500:50] [--counts 100:1000:50]

Two sweeps, not their product (494 runs would take hours here):
  1. form_diagram.generate.vertices over --vertices, each a full `masonry blocks` (form, fit,
     blocks at the scene's blocks.count);
  2. blocks.count over --counts, each `masonry blocks --fit-from` the fit at the scene's own vertex
     count (the fit does not depend on the block count).
A run succeeds when it exits 0 with a report whose status gives a surface, self_supporting is
true, Err <= 1e-10 and blocks were written. Writes OUT/sweep.jsonl and OUT/sweep.md; prints
"N/M succeed".
"""
import argparse
import json
import os
import subprocess
import sys
import time


def rng(text):
    a, b, s = (int(x) for x in text.split(":"))
    return list(range(a, b + 1, s))


def run(cmd, out, timeout):
    t0 = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        code, err = p.returncode, p.stderr
    except subprocess.TimeoutExpired:
        code, err = -1, "timeout"
    wall = time.time() - t0
    rep = {}
    try:
        with open(os.path.join(out, "report.json")) as f:
            rep = json.load(f)
    except (OSError, ValueError):
        pass
    fit = rep.get("fit", rep)
    row = {"exit_code": code, "wall_s": round(wall, 2), "status": fit.get("status"),
           "self_supporting": fit.get("self_supporting"), "err": fit.get("max_relative_residual"),
           "d_h": fit.get("hausdorff"), "vertices": fit.get("vertices"), "blocks": rep.get("blocks")}
    row["ok"] = (code == 0 and row["status"] in ("converged", "iteration_cap") and row["self_supporting"] is True
                 and row["err"] is not None and row["err"] <= 1e-10 and bool(row["blocks"]))
    if not row["ok"]:
        lines = [l for l in err.splitlines() if l.startswith("error") or "stopped" in l]
        row["error"] = (lines[-1] if lines else err.strip().splitlines()[-1] if err.strip() else "")[:200]
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--masonry", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--vertices", default="250:1500:50")
    ap.add_argument("--counts", default="100:1000:50")
    ap.add_argument("--timeout", type=float, default=600)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for v in rng(a.vertices):
        out = os.path.join(a.out, "v%d" % v)
        r = run([a.masonry, "blocks", a.scene, "--out", out, "-q", "--set", "form_diagram.generate.vertices=%d" % v], out,
                a.timeout)
        r.update(sweep="vertices", value=v)
        rows.append(r)
        print("vertices %5d: %s" % (v, "ok" if r["ok"] else "FAIL " + r.get("error", "")), file=sys.stderr, flush=True)
    base = os.path.join(a.out, "base")
    rb = run([a.masonry, "blocks", a.scene, "--out", base, "-q"], base, a.timeout)
    for c in rng(a.counts):
        out = os.path.join(a.out, "c%d" % c)
        r = run([a.masonry, "blocks", a.scene, "--out", out, "-q", "--fit-from", base, "--count", str(c)], out, a.timeout)
        if r["status"] is None:  # a --fit-from report may not repeat the fit figures
            r.update({k: rb[k] for k in ("status", "self_supporting", "err", "d_h", "vertices")})
            r["ok"] = r["exit_code"] == 0 and rb["ok"] and bool(r["blocks"])
        r.update(sweep="counts", value=c)
        rows.append(r)
        print("count %5d: %s" % (c, "ok" if r["ok"] else "FAIL " + r.get("error", "")), file=sys.stderr, flush=True)
    with open(os.path.join(a.out, "sweep.jsonl"), "w") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    n = sum(r["ok"] for r in rows)
    with open(os.path.join(a.out, "sweep.md"), "w") as f:
        f.write("# Count sweep: %s\n\n%d/%d succeed.\n\n" % (os.path.basename(a.scene), n, len(rows)))
        f.write("| sweep | value | ok | status | Err | d_H | |V| | blocks | wall [s] | error |\n|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write("| %s | %d | %s | %s | %s | %s | %s | %s | %.1f | %s |\n" % (
                r["sweep"], r["value"], "yes" if r["ok"] else "**no**", r["status"],
                "%.1e" % r["err"] if r["err"] is not None else "—", "%.4f" % r["d_h"] if r["d_h"] is not None else "—",
                r["vertices"], r["blocks"], r["wall_s"], r.get("error", "")))
    print("%d/%d succeed" % (n, len(rows)))


if __name__ == "__main__":
    main()
