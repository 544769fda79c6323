#!/usr/bin/env python3
"""G-code and mesh measurements for slice_check.sh (standard library only).

  slice_metrics.py bounds GCODE
      extent of the extruding moves: "xmin xmax ymin ymax zmax"
  slice_metrics.py first-layer GCODE MODEL.stl|MODEL.3mf
      one line per object: "INDEX NAME first_layer_mm2 footprint_mm2 lowest_z"
  slice_metrics.py footprint MODEL.stl|MODEL.3mf
      one line per object: "INDEX NAME footprint_mm2"

First-layer area: PrusaSlicer tags its G-code with ;LAYER_CHANGE, ;Z:, ;HEIGHT:, ;WIDTH: and ;TYPE:,
and with --gcode-label-objects wraps each object's moves in "; printing object NAME id:N copy 0" /
"; stop printing object ...". On the first layer (the first ;Z:) each extruding move of an object
contributes length x spacing, spacing = width - height (1 - pi/4): the slicer's own distance
between neighbouring extrusions, so that a solid region of area A sums to about A (and the sum
equals extruded volume / layer height). Skirt, brim, support and wipe tower are not counted.

Footprint: area of the union of the mesh's triangles projected onto the bed (x, y), by scan lines
(exact along x, 2000 rows along y), in the frame the slicer uses (3MF build transforms applied;
translation does not change it, rotation does).
"""
import math
import re
import struct
import sys
import zipfile
import xml.etree.ElementTree as ET

NOT_PART = ("Skirt", "Brim", "Skirt/Brim", "Support material", "Support material interface", "Wipe tower", "Custom")


def gcode_moves(path):
    """Yields (x0, y0, x1, y1, z, e, type, width, height, label) for every G0/G1 move."""
    x = y = z = 0.0
    e = 0.0
    rel_e = False
    typ, width, height, label = None, None, None, None
    word = re.compile(r"([XYZEF])(-?\d*\.?\d+)")
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith(";"):
                if line.startswith(";TYPE:"):
                    typ = line[6:].strip()
                elif line.startswith(";WIDTH:"):
                    width = float(line[7:])
                elif line.startswith(";HEIGHT:"):
                    height = float(line[8:])
                elif line.startswith("; printing object "):
                    label = line[len("; printing object "):].strip()
                elif line.startswith("; stop printing object"):
                    label = None
                continue
            code = line.split(";", 1)[0].strip()
            if not code:
                continue
            head = code.split(None, 1)[0]
            if head == "M82":
                rel_e = False
            elif head == "M83":
                rel_e = True
            elif head == "G92":
                for k, v in word.findall(code):
                    if k == "E":
                        e = float(v)
            elif head in ("G0", "G1"):
                nx, ny, nz, de = x, y, z, 0.0
                for k, v in word.findall(code):
                    v = float(v)
                    if k == "X":
                        nx = v
                    elif k == "Y":
                        ny = v
                    elif k == "Z":
                        nz = v
                    elif k == "E":
                        de = v if rel_e else v - e
                        e = e + v if rel_e else v
                yield (x, y, nx, ny, nz, de, typ, width, height, label)
                x, y, z = nx, ny, nz


def bounds(path):
    b = [math.inf, -math.inf, math.inf, -math.inf, -math.inf]
    for x0, y0, x1, y1, z, de, *_ in gcode_moves(path):
        if de > 0 and (x0 != x1 or y0 != y1):
            b[0] = min(b[0], x0, x1); b[1] = max(b[1], x0, x1)
            b[2] = min(b[2], y0, y1); b[3] = max(b[3], y0, y1)
            b[4] = max(b[4], z)
    return b


def first_layer(path):
    """{object index: (name, area_mm2, lowest extruding z)}; the first layer is the first ;Z: value."""
    z_first = None
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith(";Z:"):
                z_first = float(line[3:])
                break
    area, lowest, names = {}, {}, {}
    for x0, y0, x1, y1, z, de, typ, w, h, label in gcode_moves(path):
        if de <= 0 or label is None or typ in NOT_PART or (x0 == x1 and y0 == y1):
            continue
        m = re.match(r"(.*) id:(\d+) copy \d+$", label)
        idx, name = (int(m.group(2)), m.group(1)) if m else (0, label)
        names[idx] = name
        lowest[idx] = min(lowest.get(idx, math.inf), z)
        if z_first is not None and abs(z - z_first) < 1e-6 and w:
            spacing = w - (h or z_first) * (1 - math.pi / 4)
            area[idx] = area.get(idx, 0.0) + math.hypot(x1 - x0, y1 - y0) * spacing
    return {i: (names[i], area.get(i, 0.0), lowest[i]) for i in names}, z_first


def read_stl(path):
    data = open(path, "rb").read()
    tris = []
    if len(data) >= 84:
        n = struct.unpack_from("<I", data, 80)[0]
        if 84 + 50 * n == len(data):
            for i in range(n):
                v = struct.unpack_from("<9f", data, 84 + 50 * i + 12)
                tris.append((v[0:3], v[3:6], v[6:9]))
            return tris
    pts = [tuple(map(float, m.groups())) for m in re.finditer(
        rb"vertex\s+(\S+)\s+(\S+)\s+(\S+)", data)]
    return [tuple(pts[i:i + 3]) for i in range(0, len(pts) - 2, 3)]


def read_3mf(path):
    """[(name, triangles)] per build item, build transforms (and component transforms) applied."""
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    with zipfile.ZipFile(path) as z:
        model = next(n for n in z.namelist() if n.lower().endswith(".model") and n.startswith("3D/"))
        root = ET.fromstring(z.read(model))

    def mat(s):
        if not s:
            return None
        v = list(map(float, s.split()))
        return [v[0:3], v[3:6], v[6:9], v[9:12]]  # rows: x axis, y axis, z axis, translation

    def apply(m, p):
        if m is None:
            return p
        return tuple(p[0] * m[0][k] + p[1] * m[1][k] + p[2] * m[2][k] + m[3][k] for k in range(3))

    objects = {o.get("id"): o for o in root.iter("{%s}object" % ns["m"])}

    def tris_of(oid, chain):
        o = objects[oid]
        out = []
        mesh = o.find("m:mesh", ns)
        if mesh is not None:
            vs = [(float(v.get("x")), float(v.get("y")), float(v.get("z"))) for v in mesh.find("m:vertices", ns)]
            for t in mesh.find("m:triangles", ns):
                tri = tuple(vs[int(t.get(k))] for k in ("v1", "v2", "v3"))
                for m in chain:
                    tri = tuple(apply(m, p) for p in tri)
                out.append(tri)
        comps = o.find("m:components", ns)
        if comps is not None:
            for c in comps:
                out += tris_of(c.get("objectid"), [mat(c.get("transform"))] + chain)
        return out

    items = []
    for it in root.find("m:build", ns):
        o = objects[it.get("objectid")]
        items.append((o.get("name") or it.get("partnumber") or it.get("objectid"),
                      tris_of(it.get("objectid"), [mat(it.get("transform"))])))
    return items


def load_model(path):
    if path.lower().endswith(".3mf"):
        return read_3mf(path)
    return [(path.rsplit("/", 1)[-1], read_stl(path))]


def projected_area(tris, rows=2000):
    tris2 = [((a[0], a[1]), (b[0], b[1]), (c[0], c[1])) for a, b, c in tris]
    tris2 = [t for t in tris2 if abs((t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1])) > 1e-12]
    if not tris2:
        return 0.0
    y0 = min(p[1] for t in tris2 for p in t)
    y1 = max(p[1] for t in tris2 for p in t)
    if y1 <= y0:
        return 0.0
    dy = (y1 - y0) / rows
    spans = [[] for _ in range(rows)]
    for t in tris2:
        lo = max(0, int(math.floor((min(p[1] for p in t) - y0) / dy - 0.5)))
        hi = min(rows - 1, int(math.ceil((max(p[1] for p in t) - y0) / dy - 0.5)))
        for r in range(lo, hi + 1):
            yc = y0 + (r + 0.5) * dy
            xs = []
            for (ax, ay), (bx, by) in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                if (ay <= yc < by) or (by <= yc < ay):
                    xs.append(ax + (yc - ay) * (bx - ax) / (by - ay))
            if len(xs) >= 2:
                spans[r].append((min(xs), max(xs)))
    area = 0.0
    for s in spans:
        if not s:
            continue
        s.sort()
        a, b = s[0]
        for c, d in s[1:]:
            if c > b:
                area += b - a
                a, b = c, d
            elif d > b:
                b = d
        area += b - a
    return area * dy


def main(argv):
    if len(argv) >= 2 and argv[0] == "bounds":
        print(" ".join("%.3f" % v for v in bounds(argv[1])))
    elif len(argv) >= 3 and argv[0] == "first-layer":
        layer, z_first = first_layer(argv[1])
        model = load_model(argv[2])
        for i, (name, tris) in enumerate(model):
            gname, area, low = layer.get(i, (name, 0.0, math.inf))
            print("%d %s %.2f %.2f %s" % (i, name.replace(" ", "_"), area, projected_area(tris), "%.2f" % low if low < math.inf else "none"))
    elif len(argv) >= 2 and argv[0] == "footprint":
        for i, (name, tris) in enumerate(load_model(argv[1])):
            print("%d %s %.2f" % (i, name.replace(" ", "_"), projected_area(tris)))
    else:
        sys.stderr.write(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
