#!/usr/bin/env python3
"""Tabulates the Bullet accuracy study of the screening preset (issues 13, 18).

Reads the summary.csv of the sweeps benchmarks/sweeps/arch_step_{iterations,fine,tilt}.json and
writes one Markdown report:
  - per time step x iterations: the fraction of the 8 seeded (mu, rho) samples that collapse after
    formwork removal, per arch thickness; the 50 % point (linear interpolation at the first
    crossing from >= 1/2 to < 1/2, thin to thick) and its error against limit analysis (0.1075);
    the thickest arch that still collapsed in some sample (false collapses above the 50 % point);
  - per setting: the critical tilt factor against the rigid-block LP's horizontal load factor of
    the same arch (`masonry verify --load tilt`, run here), median and range over the samples;
  - optional: CPU seconds per simulated second of a large shell per setting, from a
    bench_sim_scenes JSON (--shell).

Usage: arch_solver_study.py --masonry build/masonry --iterations DIR --fine DIR --tilt DIR
                            [--shell teaser.json [--shell-load-rate 0.25]] --out REPORT.md
"""
import argparse
import collections
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile

LIMIT = 0.1075  # the 20-voussoir semicircular arch's minimum t/R by limit analysis (Heyman)


def rows(folder):
    path = os.path.join(folder, "summary.csv")
    with open(path, newline="") as f:
        out = [r for r in csv.DictReader(f)]
    bad = [r for r in out if r["status"] != "ok"]
    if bad:
        sys.exit(f"{path}: {len(bad)} jobs not ok (first: {bad[0]['scene']} {bad[0]['error']})")
    return out


def order(rs):
    seen = []
    for r in rs:
        if r["scene"] not in seen:
            seen.append(r["scene"])
    return seen


def fragility(rs):
    frac = collections.defaultdict(lambda: [0, 0])
    for r in rs:
        t = round(float(r["assembly.arch.thickness"]), 6)
        frac[(r["scene"], t)][0] += r["stable"] != "true"
        frac[(r["scene"], t)][1] += 1
    return frac


def crossing(fr, scene, ts):
    f = [fr[(scene, t)][0] / fr[(scene, t)][1] for t in ts]
    for i in range(1, len(ts)):
        if f[i - 1] >= 0.5 > f[i]:
            return ts[i - 1] + (f[i - 1] - 0.5) / (f[i - 1] - f[i]) * (ts[i] - ts[i - 1])
    return None


def fragility_table(title, rs):
    fr = fragility(rs)
    scenes = order(rs)
    ts = sorted({k[1] for k in fr})
    lines = [f"### {title}", "", "Collapsed samples of 8 per thickness t/R:", "",
             "| setting | " + " | ".join(f"{t:g}" for t in ts) + " | 50 % point | error | thickest collapse |",
             "|---|" + "---|" * (len(ts) + 3)]
    for s in scenes:
        c = crossing(fr, s, ts)
        tail = max((t for t in ts if fr[(s, t)][0] > 0), default=None)
        lines.append(f"| {s} | " + " | ".join(str(fr[(s, t)][0]) for t in ts) + " | " +
                     (f"{c:.4f} | {100 * (c / LIMIT - 1):+.1f} %" if c else "— | —") + " | " +
                     (f"{tail:g} ({100 * (tail / LIMIT - 1):+.0f} %)" if tail else "—") + " |")
    return lines + [""]


def lp_tilt(masonry, t):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "v")
        scene = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenes", "arch.json")
        subprocess.run([masonry, "verify", scene, "--out", out, "-q", "--load", "tilt", "--set",
                        f"assembly.arch.thickness={t}"], check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(out, "report.json")) as f:
            return json.load(f)["static_load_factor"]


def tilt_table(rs, masonry):
    scenes = order(rs)
    ts = sorted({round(float(r["assembly.arch.thickness"]), 6) for r in rs})
    lp = {t: lp_tilt(masonry, t) for t in ts}
    err = collections.defaultdict(list)
    for r in rs:
        t = round(float(r["assembly.arch.thickness"]), 6)
        f = r["critical_tilt_factor"]
        err[(r["scene"], t)].append(100 * (float(f) / lp[t] - 1) if f else None)
    lines = ["### Critical tilt factor against the LP", "",
             "LP horizontal load factor: " + ", ".join(f"t/R {t:g}: {lp[t]:.4f}" for t in ts) + ".",
             "Bullet's error [%], median (min … max) over the 8 samples:", "",
             "| setting | " + " | ".join(f"t/R {t:g}" for t in ts) + " | median of the medians |", "|---|" + "---|" * (len(ts) + 1)]
    for s in scenes:
        cells, meds = [], []
        for t in ts:
            v = [x for x in err[(s, t)] if x is not None]
            none = len(err[(s, t)]) - len(v)
            if not v:
                cells.append("no factor")
                continue
            m = statistics.median(v)
            meds.append(m)
            cells.append(f"{m:+.1f} ({min(v):+.1f} … {max(v):+.1f})" + (f", {none} without" if none else ""))
        lines.append(f"| {s} | " + " | ".join(cells) + f" | {statistics.median(meds):+.1f} |")
    return lines + [""]


def shell_table(path, load_rate):
    with open(path) as f:
        j = json.load(f)
    lines = [f"### Cost on a shell ({j['scene']}, point-load protocol, bench_sim_scenes, one run each)", "",
             f"Simulated time = the release's (gravity ramp and settle) + the load ramp's (collapse load / {load_rate:g} W/s).", "",
             "| setting | CPU s | simulated s | CPU s per simulated s | relative | stands | collapse load / weight |",
             "|---|---|---|---|---|---|---|"]
    base = None
    for r in j["rows"]:
        sim = r["simulated_s"] + r["collapse_load_factor"] / load_rate
        rate = r["cpu_s_median"] / sim
        base = base or rate
        lines.append(f"| {r['variant']} | {r['cpu_s_median']:.1f} | {sim:.2f} | {rate:.2f} | {rate / base:.2f} | "
                     f"{'yes' if r['stands'] else 'no'} | {r['collapse_load_factor']:.3g} |")
    return lines + [""]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--masonry", required=True)
    ap.add_argument("--iterations", required=True, help="output folder of arch_step_iterations.json")
    ap.add_argument("--fine", required=True, help="output folder of arch_step_fine.json")
    ap.add_argument("--tilt", required=True, help="output folder of arch_step_tilt.json")
    ap.add_argument("--shell", help="bench_sim_scenes JSON with one variant per setting")
    ap.add_argument("--shell-load-rate", type=float, default=0.25, help="the shell scene's simulation.load_rate [W/s] (Teaser: 0.25)")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    lines = ["# Screening preset: time step × solver iterations on the arch", "",
             "Generated by benchmarks/tools/arch_solver_study.py from the sweeps benchmarks/sweeps/arch_step_*.json",
             "(`masonry sweep FILE --out DIR`). Setting = rate × solver iterations per step (the screening preset",
             "was 240 Hz × 50 when this was measured; this study made it 480 Hz × 30). Every other key is the",
             "screening preset's.", ""]
    lines += fragility_table("Critical thickness, coarse grid", rows(a.iterations))
    lines += fragility_table("Critical thickness, fine grid", rows(a.fine))
    lines += tilt_table(rows(a.tilt), a.masonry)
    if a.shell:
        lines += shell_table(a.shell, a.shell_load_rate)
    with open(a.out, "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
