#!/usr/bin/env python3
"""Pattern and joint metrics of the generated blocks (issue 18) on the paper scenes: runs
`masonry blocks SCENE --formats glb` per scene and writes OUT/pattern_metrics.md and .json from
the report's `tessellation` keys.

  benchmarks/static/pattern_metrics.py --masonry build/masonry --out /tmp/pm [scene ...]
"""
import argparse, json, os, subprocess, sys, time

DEFAULT = ["teaser", "stairs_bottom", "stairs_top", "bumps", "spiral_stairs", "tristar", "double_torus", "jeronimos"]
KEYS = ["blocks", "hexagons", "interior_blocks", "interior_hexagons", "interior_area_min_over_median",
        "interior_area_max_over_median", "max_sliding_chain_blocks", "completion_merges", "small_merges", "coloring_conflicts",
        "removals_skipped", "joint_lean_deg", "joint_lean_p95_deg", "joint_twist_max"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--masonry", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("scenes", nargs="*")
    a = ap.parse_args()
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for s in a.scenes or DEFAULT:
        d = os.path.join(a.out, s)
        t0 = time.time()
        p = subprocess.run([a.masonry, "blocks", os.path.join(root, "scenes", s + ".json"), "--out", d, "-q", "--formats", "glb"],
                           capture_output=True, text=True)
        print(f"[pattern_metrics] {s}: exit {p.returncode}, {time.time() - t0:.1f} s", file=sys.stderr)
        row = {"scene": s, "exit": p.returncode}
        if p.returncode == 0:
            t = json.load(open(os.path.join(d, "report.json")))["tessellation"]
            row.update({k: t.get(k) for k in KEYS})
        else:
            row["error"] = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
        rows.append(row)
    json.dump(rows, open(os.path.join(a.out, "pattern_metrics.json"), "w"), indent=1)
    lines = ["| scene | blocks | interior hexagons | interior areas / median | sliding chain | completion merges "
             "| small merges | colouring conflicts | lean max / p95 [°] | twist / t |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "blocks" not in r:
            lines.append(f"| {r['scene']} | {r.get('error', '')} |||||||||")
            continue
        share = 100 * r["interior_hexagons"] / max(1, r["interior_blocks"])
        lines.append(f"| {r['scene']} | {r['blocks']} | {r['interior_hexagons']} / {r['interior_blocks']} ({share:.0f} %) | "
                     f"{r['interior_area_min_over_median']:.2f}–{r['interior_area_max_over_median']:.2f} | "
                     f"{r['max_sliding_chain_blocks']} | {r['completion_merges']} | {r['small_merges']} | {r['coloring_conflicts']} | "
                     f"{r['joint_lean_deg']:.1f} / {r['joint_lean_p95_deg']:.1f} | {r['joint_twist_max']:.0e} |")
    open(os.path.join(a.out, "pattern_metrics.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
