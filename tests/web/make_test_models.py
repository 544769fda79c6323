#!/usr/bin/env python3
"""Writes small fixtures for slice_check.sh into OUT_DIR (standard library only):

  cube.stl           20 mm cube on its face             (first layer ~ footprint)
  tilted.stl         the cube turned 30 deg about x, resting on an edge  (first layer ~ 0)
  big.stl            300 mm cube: larger than a 250 x 210 bed
  tall.stl           20 x 20 x 250 mm: taller than the 210 mm build height
  plate_ok.3mf       two cubes laid out on the bed (one turned 30 deg about x)
  plate_offbed.3mf   a cube at x = 300 mm, off the bed

usage: make_test_models.py OUT_DIR
"""
import math
import os
import sys
import zipfile


def box(sx, sy, sz, rx_deg=0.0):
    """Triangles of an axis-aligned box turned rx_deg about x, lowest point on z = 0."""
    q = [((0, 0, 0), (0, sy, 0), (sx, sy, 0), (sx, 0, 0)), ((0, 0, sz), (sx, 0, sz), (sx, sy, sz), (0, sy, sz)),
         ((0, 0, 0), (sx, 0, 0), (sx, 0, sz), (0, 0, sz)), ((0, sy, 0), (0, sy, sz), (sx, sy, sz), (sx, sy, 0)),
         ((0, 0, 0), (0, 0, sz), (0, sy, sz), (0, sy, 0)), ((sx, 0, 0), (sx, sy, 0), (sx, sy, sz), (sx, 0, sz))]
    a = math.radians(rx_deg)
    rot = lambda p: (p[0], p[1] * math.cos(a) - p[2] * math.sin(a), p[1] * math.sin(a) + p[2] * math.cos(a))
    tris = []
    for f in q:
        f = [rot(p) for p in f]
        tris += [(f[0], f[1], f[2]), (f[0], f[2], f[3])]
    zmin = min(p[2] for t in tris for p in t)
    return [tuple((p[0], p[1], p[2] - zmin) for p in t) for t in tris]


def write_stl(path, tris, name):
    with open(path, "w") as o:
        o.write("solid %s\n" % name)
        for t in tris:
            u = [t[1][k] - t[0][k] for k in range(3)]
            v = [t[2][k] - t[0][k] for k in range(3)]
            n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
            l = math.sqrt(sum(c * c for c in n))
            o.write("facet normal %g %g %g\n outer loop\n" % tuple(c / l for c in n))
            for p in t:
                o.write("  vertex %.6f %.6f %.6f\n" % p)
            o.write(" endloop\nendfacet\n")
        o.write("endsolid %s\n" % name)


def write_3mf(path, objects):
    """objects: [(name, triangles, (tx, ty, tz))], one build item each (translation only)."""
    res, build = [], []
    for i, (name, tris, t) in enumerate(objects, 1):
        vs, idx, faces = [], {}, []
        for tri in tris:
            f = []
            for p in tri:
                key = tuple(round(c, 6) for c in p)
                if key not in idx:
                    idx[key] = len(vs)
                    vs.append(key)
                f.append(idx[key])
            faces.append(f)
        res.append('  <object id="%d" type="model" name="%s"><mesh><vertices>%s</vertices><triangles>%s</triangles></mesh></object>' % (
            i, name, "".join('<vertex x="%g" y="%g" z="%g"/>' % v for v in vs),
            "".join('<triangle v1="%d" v2="%d" v3="%d"/>' % tuple(f) for f in faces)))
        build.append('  <item objectid="%d" transform="1 0 0 0 1 0 0 0 1 %g %g %g"/>' % ((i,) + tuple(t)))
    model = ('<?xml version="1.0" encoding="UTF-8"?>\n<model unit="millimeter" xml:lang="en-US" '
             'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">\n <resources>\n%s\n </resources>\n'
             ' <build>\n%s\n </build>\n</model>\n') % ("\n".join(res), "\n".join(build))
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("[Content_Types].xml", '<?xml version="1.0" encoding="UTF-8"?>\n<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
                   '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
                   '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>\n')
        z.writestr("_rels/.rels", '<?xml version="1.0" encoding="UTF-8"?>\n<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
                   '<Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>\n')
        z.writestr("3D/3dmodel.model", model)


def main():
    if len(sys.argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    write_stl(os.path.join(out, "cube.stl"), box(20, 20, 20), "cube")
    write_stl(os.path.join(out, "tilted.stl"), box(20, 20, 20, 30), "tilted")
    write_stl(os.path.join(out, "big.stl"), box(300, 300, 300), "big")
    write_stl(os.path.join(out, "tall.stl"), box(20, 20, 250), "tall")
    write_3mf(os.path.join(out, "plate_ok.3mf"), [("B0000", box(20, 20, 20), (40, 40, 0)),
                                                  ("B0001", box(20, 20, 20, 30), (120, 100, 0))])
    write_3mf(os.path.join(out, "plate_offbed.3mf"), [("B0000", box(20, 20, 20), (40, 40, 0)),
                                                      ("B0001", box(20, 20, 20), (300, 40, 0))])
    return 0


if __name__ == "__main__":
    sys.exit(main())
