#!/usr/bin/env python3
"""Markdown table of bench_pieces' JSON (straight corners folded vs made flat, per scene).

Usage: python3 benchmarks/tools/pieces_table.py PIECES.json [PIECES.json ...] > OUT.md
"""
import json
import os
import statistics
import sys


def main():
    rows = []
    for path in sys.argv[1:]:
        with open(path) as f:
            rows += json.load(f)["rows"]
    print("| scene | blocks | compounds folded → flat | shapes folded → flat | corners made flat (left folded) |"
          " move / median edge: median, p90, max | max joint lean (p95) folded → flat [°] | twist flat [t] |"
          " invalid solids |")
    print("|---|---|---|---|---|---|---|---|---|")
    ratios, errors = [], []
    for r in rows:
        name = os.path.splitext(os.path.basename(r["scene"]))[0]
        if "error" in r:
            errors.append((name, r["error"]))
            continue
        f, g = r["folded"], r["flat"]
        ratios.append(g["compounds"] / max(1, g["blocks"]))
        print("| %s | %d | %d → %d | %d → %d | %d (%d) | %.3f, %.3f, %.3f | %.1f (%.1f) → %.1f (%.1f) | %.0e | %d → %d |" % (
            name, g["blocks"], f["compounds"], g["compounds"], f["shapes"], g["shapes"], g["straight_corners"],
            g["straight_folded"], g["move_over_edge_median"], g["move_over_edge_p90"], g["move_over_edge_max"],
            f["joint_lean_deg"], f["joint_lean_p95_deg"], g["joint_lean_deg"], g["joint_lean_p95_deg"],
            g["joint_twist_max"], f["invalid_solids"], g["invalid_solids"]))
    if ratios:
        print("\n%d scenes; compounds per block with straight corners flat: median %.3f, max %.3f." % (
            len(ratios), statistics.median(ratios), max(ratios)))
    for name, e in errors:
        print("\n- %s: not tessellated (%s)" % (name, e))


if __name__ == "__main__":
    main()
