#!/usr/bin/env python3
"""Compare the tessellation metrics of two sets of `masonry blocks` runs of the same scenes
(e.g. a scene key switched off and on): blocks, convex splits, bent joints straightened,
corners moved, narrowest / median plan width, smallest interior block / median area. Prints a markdown table and the summary.

  tessellation_compare.py DIR SUFFIX_A SUFFIX_B
    DIR/<scene>_<SUFFIX_A>/report.json against DIR/<scene>_<SUFFIX_B>/report.json
"""
import json, os, sys


def metrics(path):
    if not os.path.exists(path):
        return None
    r = json.load(open(path))
    t = r.get("tessellation")
    if not t:
        return None
    return (r.get("blocks"), t.get("nonconvex_split"), t.get("bent_joints_straightened", 0),
            t.get("reflex_corners_moved", 0), t.get("min_width_over_median"), t.get("interior_area_min_over_median"))


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    d, a, b = sys.argv[1:]
    scenes = sorted({n[: -len(a) - 1] for n in os.listdir(d) if n.endswith("_" + a) and os.path.isdir(os.path.join(d, n))})
    print(f"| scene | blocks {a} → {b} | splits {a} → {b} | joints straightened | corners moved | narrowest / median width {a} → {b} | smallest interior / median area {a} → {b} |")
    print("|---|---|---|---|---|---|---|")
    better = worse = same = 0
    larger = smaller = 0
    for s in scenes:
        ma, mb = metrics(os.path.join(d, f"{s}_{a}", "report.json")), metrics(os.path.join(d, f"{s}_{b}", "report.json"))
        if not ma or not mb:
            continue
        wa, wb = ma[4], mb[4]
        if wb > wa * (1 + 1e-9):
            better += 1
        elif wb < wa * (1 - 1e-9):
            worse += 1
        else:
            same += 1
        aa, ab = ma[5], mb[5]
        if aa is not None and ab is not None:
            larger += ab > aa * (1 + 1e-9)
            smaller += ab < aa * (1 - 1e-9)
        area = f"{aa:.3f} → {ab:.3f}" if aa is not None and ab is not None else "–"
        print(f"| {s} | {ma[0]} → {mb[0]} | {ma[1]} → {mb[1]} | {mb[2]} | {mb[3]} | {wa:.3f} → {wb:.3f} | {area} |")
    print(f"\nnarrowest / median width: wider on {better}, the same on {same}, narrower on {worse}")
    print(f"smallest interior block / median area: larger on {larger}, smaller on {smaller}")


if __name__ == "__main__":
    main()
