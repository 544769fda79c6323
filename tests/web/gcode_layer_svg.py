#!/usr/bin/env python3
"""First layer of a PrusaSlicer G-code as an SVG (the extruding moves, bed outline), so a person
can see a plate as the slicer will print it. usage: gcode_layer_svg.py FILE.gcode OUT.svg [BED_X BED_Y]"""
import re
import sys

src, dst = sys.argv[1], sys.argv[2]
bx, by = (float(sys.argv[3]), float(sys.argv[4])) if len(sys.argv) > 4 else (250.0, 210.0)
x = y = 0.0
e_abs = False
layer = 0
paths, cur = [], []
for line in open(src, encoding="utf-8", errors="replace"):
    if line.startswith(";LAYER_CHANGE"):
        layer += 1
        if layer > 1:
            break
        continue
    if line.startswith("M82"):
        e_abs = True
    code = line.split(";", 1)[0].strip()
    if not code.startswith(("G1 ", "G0 ")):
        continue
    w = dict((m.group(1), float(m.group(2))) for m in re.finditer(r"([XYZEF])(-?[\d.]+)", code))
    nx, ny = w.get("X", x), w.get("Y", y)
    extruding = layer == 1 and "E" in w and w["E"] > 0 and ("X" in w or "Y" in w)
    if extruding:
        if not cur:
            cur = [(x, y)]
        cur.append((nx, ny))
    elif cur:
        paths.append(cur)
        cur = []
    x, y = nx, ny
if cur:
    paths.append(cur)
s = 4.0  # px per mm
out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{bx * s + 20:.0f}" height="{by * s + 40:.0f}">',
       f'<rect x="10" y="10" width="{bx * s:.1f}" height="{by * s:.1f}" fill="#f4f4f0" stroke="#333"/>']
for p in paths:
    pts = " ".join(f"{10 + px * s:.1f},{10 + (by - py) * s:.1f}" for px, py in p)
    out.append(f'<polyline points="{pts}" fill="none" stroke="#c0392b" stroke-width="{0.45 * s:.2f}" stroke-linejoin="round"/>')
out.append(f'<text x="10" y="{by * s + 32:.0f}" font-size="14" font-family="sans-serif">first layer of {src.split("/")[-1]}: '
           f'{len(paths)} extrusion paths, bed {bx:g} x {by:g} mm</text></svg>')
open(dst, "w").write("\n".join(out) + "\n")
