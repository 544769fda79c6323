#!/usr/bin/env python3
"""Generality suite: "scenes nobody tuned" for the masonry toolkit.

Usage:
    python3 scenes/generality/generate.py --seed 19 --out DIR [--list]

Writes DIR/<name>.json (one scene per file, format of scenes/README.md), the target files they
reference (DIR/targets/<name>.obj|.stl|.ply|.png, written with the standard library only) and
DIR/index.json (every scene with its tags, its expectation and the plausibility figures the
generator measured on the target).  The same seed always gives byte-identical files; the seed
moves polygon corners, bump positions, rises and noise, never the kind of each scene, so the
list of scenes (and their tags) does not depend on it.  `--list` prints one line per scene.

What varies is what a user varies: plan shape (rectangle, convex polygon, L, U, star, disk,
annulus, notched polygon), 0-3 rectangular or round holes, supports (whole boundary, some edges
as polylines, corner points, interior walls, interior pillars as points or as small supported
holes), straight and curved open edges, creases (min / max of two surfaces, abs()), synclastic,
anticlastic and flat parts, the target kind (function, OBJ / ascii STL / ascii PLY mesh - one
noisy, one non-uniformly sampled, one without a domain key - and 8 / 16-bit PNG heightmaps),
plan sizes from 0.1 m to 100 m (heights and thickness ~ span/60 scaled alike) and
form_diagram.generate.vertices from 200 to 2000.  Fit settings are the defaults on purpose.

Targets of the "stand" scenes are plausible vaults: H * S(x, y) * M(x, y), where S is a smooth
distance-to-support factor and M > 0 a dome / cosh / sine-bump / saddle / crease modulation,
scaled so that the rise is 0.15-0.4 of the span.  S is a product of tanh(d_k / c) over the
support elements k (d_k the distance to an edge line of a convex plan, to a point or to a
circle), tanh of a smooth minimum of the distances to the support segments on non-convex plans
(a product there would make a bowl at every re-entrant corner), or a closed form such as
1 - r^2/R^2.  For every scene the generator samples the target on the plan and records in
index.json ("checks"): rise / span, the lowest interior height above the lowest support, the
fraction of the plan where the target is a bowl (both curvatures positive: it needs tension
there) and the largest slope kink; index.json also keeps the analytic target expression that
mesh and heightmap files were sampled from.  It refuses to write a "stand" scene whose target
is below its supports, whose rise is outside 0.15-0.4 of the span or that is a bowl over more
than 15 % of the plan.  These checks catch gross scene faults, not all of them: open edges must
also arch in elevation (a level, straight free edge is a cantilever), which is why the U plan
has only its arm ends open.  Two scenes are deliberately impossible (expect "not_reachable"): a
cantilever drooping from its only support line and an inverted bowl.

The first five scenes are the cases of a user report: (a) a 4 x 3 m freeform with a crease, a
rectangular hole and the outer boundary supported; (b) an L-shaped plan supported on all but one
edge; (c) a disk with two round holes supported on the outer circle; (d) a plain 4 x 5 m barrel
vault, long edges supported, open ends, parabolic section, blocks.count 150; (e) a triangle
supported at its three corner points only.

Run the suite with benchmarks/generality/run.py.
"""
import argparse
import hashlib
import json
import math
import os
import random
import struct
import zlib

# ----------------------------------------------------------------------------------------------
# Expressions: strings valid both for muparser (the toolkit) and, after '^' -> '**', for Python,
# so the generator can sample exactly the target the toolkit will see.  No unary minus in front
# of a power is ever written (negative literals are parenthesised).

def num(v):
    """A numeric literal (10 significant digits), parenthesised when negative."""
    s = format(float(v), ".10g")
    return "(" + s + ")" if s.startswith("-") else s


def sq(e):
    return "(" + e + ")^2"


def xm(c):
    """x - c, y - c as strings."""
    return "(x - " + num(c) + ")" if c else "x"


def ym(c):
    return "(y - " + num(c) + ")" if c else "y"


def point_dist(p):
    return "sqrt(" + sq(xm(p[0])) + " + " + sq(ym(p[1])) + ")"


def seg_dist(p, q):
    """Euclidean distance to the segment pq (>= 0 everywhere, smooth off the segment)."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    l2 = dx * dx + dy * dy
    t = ("min(max((" + xm(p[0]) + "*" + num(dx) + " + " + ym(p[1]) + "*" + num(dy) + ")/" + num(l2) +
         ", 0), 1)")
    return ("sqrt(" + sq(xm(p[0]) + " - " + t + "*" + num(dx)) + " + " +
            sq(ym(p[1]) + " - " + t + "*" + num(dy)) + ")")


def line_dist(p, q):
    """Signed distance to the line pq, positive on its left (the inside of a CCW polygon)."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    L = math.hypot(dx, dy)
    return "(" + num(dx / L) + "*" + ym(p[1]) + " - " + num(dy / L) + "*" + xm(p[0]) + ")"


def circle_dist(c, r):
    return "abs(" + point_dist(c) + " - " + num(r) + ")"


def box_dist(c, a, b):
    """Distance to the axis-aligned box |x - cx| <= a, |y - cy| <= b (0 inside it)."""
    return ("sqrt(max(abs(" + xm(c[0]) + ") - " + num(a) + ", 0)^2 + max(abs(" + ym(c[1]) + ") - " +
            num(b) + ", 0)^2)")


def tanh_factor(d, c):
    return "tanh(" + d + "/" + num(c) + ")"


def product(factors):
    return "*".join("(" + f + ")" for f in factors) if factors else "1"


def gauss(c, s, amp):
    return num(amp) + "*exp(0 - (" + sq(xm(c[0])) + " + " + sq(ym(c[1])) + ")/" + num(s * s) + ")"


_NS = {"sqrt": math.sqrt, "tanh": math.tanh, "cosh": math.cosh, "exp": math.exp, "sin": math.sin,
       "cos": math.cos, "abs": abs, "min": min, "max": max, "pi": math.pi, "__builtins__": {}}


def compile_expr(e):
    code = compile(e.replace("^", "**"), "<target>", "eval")
    return lambda x, y: eval(code, _NS, {"x": x, "y": y})


# ----------------------------------------------------------------------------------------------
# Plan geometry

def rnd(v):
    return float(format(v, ".9g")) + 0.0


def pts(P):
    return [[rnd(x), rnd(y)] for x, y in P]


def area(P):
    return 0.5 * sum(P[i][0] * P[(i + 1) % len(P)][1] - P[(i + 1) % len(P)][0] * P[i][1] for i in range(len(P)))


def ccw(P):
    return list(P) if area(P) > 0 else list(reversed(P))


def rect(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def circle(c, r, n, phase=0.0):
    return [(c[0] + r * math.cos(phase + 2 * math.pi * k / n), c[1] + r * math.sin(phase + 2 * math.pi * k / n))
            for k in range(n)]


def inside_poly(P, x, y):
    inside = False
    n = len(P)
    for i in range(n):
        (x1, y1), (x2, y2) = P[i], P[(i + 1) % n]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def d_seg(p, q, x, y):
    dx, dy = q[0] - p[0], q[1] - p[1]
    t = max(0.0, min(1.0, ((x - p[0]) * dx + (y - p[1]) * dy) / (dx * dx + dy * dy)))
    return math.hypot(x - p[0] - t * dx, y - p[1] - t * dy)


def edges(P):
    return [(P[i], P[(i + 1) % len(P)]) for i in range(len(P))]


class Plan:
    def __init__(self, outer, holes=()):
        self.outer = ccw(outer)
        self.holes = [ccw(h) for h in holes]
        xs = [p[0] for p in self.outer]
        ys = [p[1] for p in self.outer]
        self.bbox = (min(xs), min(ys), max(xs), max(ys))
        self.span = max(self.bbox[2] - self.bbox[0], self.bbox[3] - self.bbox[1])

    def contains(self, x, y):
        return inside_poly(self.outer, x, y) and not any(inside_poly(h, x, y) for h in self.holes)

    def boundary_dist(self, x, y):
        return min(d_seg(p, q, x, y) for loop in [self.outer] + self.holes for p, q in edges(loop))


def support_elements(plan, supports):
    """Geometric support elements (segments and points) of the scene's support list."""
    segs, points = [], []
    for s in supports:
        if "boundary" in s:
            loops = [plan.outer] + (plan.holes if s["boundary"] == "all" else [])
            for loop in loops:
                segs += edges(loop)
        elif "polyline" in s:
            P = s["polyline"]
            segs += [(P[i], P[i + 1]) for i in range(len(P) - 1)]
        else:
            points.append(s["point"])
    return segs, points


# ----------------------------------------------------------------------------------------------
# Plausibility figures of a target on its plan (recorded in index.json).

def measure(plan, supports, zf, n=72):
    """rise / span, lowest interior height above the lowest support, support height range, the
    fraction of the plan where the target is a bowl (both principal curvatures above 5 % of
    rise / span^2: it needs tension there) and the largest slope kink between half-cells."""
    x0, y0, x1, y1 = plan.bbox
    span = plan.span
    h = 1e-3 * span
    half = 0.5 * max(x1 - x0, y1 - y0) / n
    segs, points = support_elements(plan, supports)
    zs = []
    for p, q in segs:
        for k in range(9):
            t = k / 8
            zs.append(zf(p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    zs += [zf(p[0], p[1]) for p in points]
    samples = []
    for i in range(n):
        for j in range(n):
            x = x0 + (i + 0.5) * (x1 - x0) / n
            y = y0 + (j + 0.5) * (y1 - y0) / n
            if plan.contains(x, y):
                samples.append((x, y, zf(x, y)))
    zin = [s[2] for s in samples]
    rise = max(zin) - max(zs)
    tol = 0.05 * max(abs(rise), 1e-300) / (span * span)
    bowl, tested, kink = 0, 0, 0.0
    for x, y, z in samples:
        near = min([plan.boundary_dist(x, y)] + [d_seg(p, q, x, y) for p, q in segs] +
                   [math.hypot(x - p[0], y - p[1]) for p in points])
        if near < 2.5 * half:
            continue
        tested += 1
        zxx = (zf(x + h, y) - 2 * z + zf(x - h, y)) / (h * h)
        zyy = (zf(x, y + h) - 2 * z + zf(x, y - h)) / (h * h)
        zxy = (zf(x + h, y + h) - zf(x + h, y - h) - zf(x - h, y + h) + zf(x - h, y - h)) / (4 * h * h)
        tr, det = zxx + zyy, zxx * zyy - zxy * zxy
        if 0.5 * tr - math.sqrt(max(0.0, 0.25 * tr * tr - det)) > tol:
            bowl += 1
        for dx, dy in ((1, 0), (0, 1), (0.7071, 0.7071), (0.7071, -0.7071)):
            a = math.atan((z - zf(x - dx * half, y - dy * half)) / half)
            b = math.atan((zf(x + dx * half, y + dy * half) - z) / half)
            kink = max(kink, abs(a - b))
    return {
        "rise_over_span": round(rise / span, 4),
        "lowest_interior_above_supports_over_span": round((min(zin) - min(zs)) / span, 5),
        "support_height_range_over_span": round((max(zs) - min(zs)) / span, 5),
        "bowl_fraction": round(bowl / max(1, tested), 4),
        "max_kink_deg": round(math.degrees(kink), 1),
    }


# ----------------------------------------------------------------------------------------------
# Target files (standard library only)

def fmt(v):
    return format(v, ".9g")


def grid_mesh(bbox, nx, ny, zf, rng=None, jitter=0.0, noise=0.0, xs=None, ys=None, random_diagonals=False):
    """Triangulated grid over bbox; optional xy jitter (fraction of a cell), z noise (absolute),
    graded coordinates xs / ys (lists in [0, 1]) and random diagonal directions."""
    x0, y0, x1, y1 = bbox
    xs = xs or [i / nx for i in range(nx + 1)]
    ys = ys or [j / ny for j in range(ny + 1)]
    V, F = [], []
    for j, v in enumerate(ys):
        for i, u in enumerate(xs):
            x, y = x0 + u * (x1 - x0), y0 + v * (y1 - y0)
            if jitter and 0 < i < len(xs) - 1 and 0 < j < len(ys) - 1:
                x += jitter * (rng.random() - 0.5) * (x1 - x0) / nx
                y += jitter * (rng.random() - 0.5) * (y1 - y0) / ny
            z = zf(x, y)
            if noise:
                z += noise * (2 * rng.random() - 1)
            V.append((x, y, z))
    W = len(xs)
    for j in range(len(ys) - 1):
        for i in range(W - 1):
            a, b, c, d = j * W + i, j * W + i + 1, (j + 1) * W + i + 1, (j + 1) * W + i
            if random_diagonals and rng.random() < 0.5:
                F += [(a, b, d), (b, c, d)]
            else:
                F += [(a, b, c), (a, c, d)]
    return V, F


def fan_mesh(P, K, zf):
    """Exact triangulation of a convex polygon: each fan triangle (centroid, p_i, p_i+1)
    subdivided K x K; shared vertices merged.  Its xy boundary is the polygon itself."""
    cx = sum(p[0] for p in P) / len(P)
    cy = sum(p[1] for p in P) / len(P)
    index, V, F = {}, [], []

    def vid(x, y):
        key = (round(x, 9), round(y, 9))
        if key not in index:
            index[key] = len(V)
            V.append((x, y, zf(x, y)))
        return index[key]

    for (p, q) in edges(P):
        def at(a, b):  # a steps towards p, b towards q, a + b <= K
            return vid(cx + (a * (p[0] - cx) + b * (q[0] - cx)) / K, cy + (a * (p[1] - cy) + b * (q[1] - cy)) / K)
        for a in range(K):
            for b in range(K - a):
                F.append((at(a, b), at(a + 1, b), at(a, b + 1)))
                if a + b + 2 <= K:
                    F.append((at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)))
    return V, F


def polar_mesh(c, r0, r1, nr, nt, zf):
    V, F = [], []
    for i in range(nr + 1):
        r = r0 + (r1 - r0) * i / nr
        for k in range(nt):
            t = 2 * math.pi * k / nt
            x, y = c[0] + r * math.cos(t), c[1] + r * math.sin(t)
            V.append((x, y, zf(x, y)))
    for i in range(nr):
        for k in range(nt):
            a, b = i * nt + k, i * nt + (k + 1) % nt
            cc, d = (i + 1) * nt + (k + 1) % nt, (i + 1) * nt + k
            F += [(a, cc, b), (a, d, cc)]
    return V, F


def write_obj(path, V, F, comment):
    with open(path, "w") as f:
        f.write("# " + comment + "\n")
        for v in V:
            f.write("v " + " ".join(fmt(c) for c in v) + "\n")
        for t in F:
            f.write("f " + " ".join(str(i + 1) for i in t) + "\n")


def write_stl(path, V, F, name):
    with open(path, "w") as f:
        f.write("solid " + name + "\n")
        for t in F:
            a, b, c = (V[i] for i in t)
            u = [b[k] - a[k] for k in range(3)]
            w = [c[k] - a[k] for k in range(3)]
            n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
            L = math.sqrt(sum(e * e for e in n)) or 1.0
            f.write("  facet normal " + " ".join(fmt(e / L) for e in n) + "\n    outer loop\n")
            for p in (a, b, c):
                f.write("      vertex " + " ".join(fmt(e) for e in p) + "\n")
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid " + name + "\n")


def write_ply(path, V, F, comment):
    with open(path, "w") as f:
        f.write("ply\nformat ascii 1.0\ncomment " + comment + "\n")
        f.write("element vertex %d\nproperty float x\nproperty float y\nproperty float z\n" % len(V))
        f.write("element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(F))
        for v in V:
            f.write(" ".join(fmt(c) for c in v) + "\n")
        for t in F:
            f.write("3 " + " ".join(str(i) for i in t) + "\n")


def write_png_gray(path, rows, bitdepth):
    h, w = len(rows), len(rows[0])
    if bitdepth == 16:
        raw = b"".join(b"\x00" + struct.pack(">%dH" % w, *r) for r in rows)
    else:
        raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bitdepth, 0, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def heightmap(path, size, px, zf, bitdepth):
    """Image over [0, sx] x [0, sy], pixel centres as the toolkit samples them (row 0 at y = sy).
    Returns the height of white."""
    sx, sy = size
    w, h = px
    Z = [[max(0.0, zf((i + 0.5) * sx / w, sy - (j + 0.5) * sy / h)) for i in range(w)] for j in range(h)]
    top = max(max(r) for r in Z)
    full = 65535 if bitdepth == 16 else 255
    rows = [[min(full, int(round(z / top * full))) for z in r] for r in Z]
    write_png_gray(path, rows, bitdepth)
    return top


# ----------------------------------------------------------------------------------------------
# Scene assembly

class Suite:
    def __init__(self, seed, out):
        self.seed, self.out = seed, out
        self.scenes = []
        self.written = []  # paths relative to out, for the digest

    def rng(self, name):
        return random.Random("%d/%s" % (self.seed, name))

    def add(self, name, description, plan, supports, shape, *, rise, vertices, blocks, tags, expect="stand",
            kind="function", mesh=None, image=None, domain_from_target=False, thickness=None):
        """shape: un-normalised target expression; scaled here so that its rise is rise * span."""
        span = plan.span
        f0 = compile_expr(shape)
        m0 = measure(plan, supports, f0, n=40)
        raw_rise = m0["rise_over_span"] * span
        if expect == "stand":
            scale = rise * span / raw_rise
        else:  # impossible scenes: scale the sagging / inverted shape by its depth instead
            scale = rise * span / max(1e-12, -m0["lowest_interior_above_supports_over_span"] * span)
        expr = num(scale) + "*" + shape
        zf = compile_expr(expr)
        checks = measure(plan, supports, zf)
        if expect == "stand":
            problems = []
            if not 0.15 <= checks["rise_over_span"] <= 0.4:
                problems.append("rise/span %.3f outside [0.15, 0.4]" % checks["rise_over_span"])
            if checks["lowest_interior_above_supports_over_span"] < -1e-3:
                problems.append("target below its supports")
            if checks["bowl_fraction"] > 0.15:
                problems.append("bowl-shaped (tension) over %.0f%% of the plan" % (100 * checks["bowl_fraction"]))
            if problems:
                raise SystemExit("scene %s is not a plausible vault: %s" % (name, "; ".join(problems)))
        t = thickness or float(format(span / 60, ".3g"))
        os.makedirs(os.path.join(self.out, "targets"), exist_ok=True)
        if kind == "function":
            target = {"function": expr}
        elif kind == "mesh":
            fmt_, builder = mesh
            V, F = builder(zf)
            rel = "targets/%s.%s" % (name, fmt_)
            path = os.path.join(self.out, rel)
            comment = "generality suite %s, seed %d: target height field" % (name, self.seed)
            if fmt_ == "stl":
                write_stl(path, V, F, name)
            else:
                (write_obj if fmt_ == "obj" else write_ply)(path, V, F, comment)
            target = {"mesh": rel}
            self.written.append(rel)
        else:
            size, px, bitdepth = image
            rel = "targets/%s.png" % name
            top = heightmap(os.path.join(self.out, rel), size, px, zf, bitdepth)
            target = {"heightmap": rel, "size": [rnd(size[0]), rnd(size[1])], "height": rnd(top)}
            self.written.append(rel)
        scene = {"name": name, "description": description, "target": target}
        if not domain_from_target:
            scene["domain"] = {"outer": pts(plan.outer), "holes": [pts(h) for h in plan.holes]}
        scene["supports"] = supports
        scene["material"] = {"density": 2000, "thickness": t}
        scene["loads"] = "surface"
        scene["form_diagram"] = {"generate": {"vertices": vertices}}
        scene["blocks"] = {"count": blocks}
        with open(os.path.join(self.out, name + ".json"), "w") as f:
            f.write(json.dumps(scene, indent=2) + "\n")
        self.written.append(name + ".json")
        tagd = {"plan": tags["plan"], "holes": len(plan.holes), "hole_kinds": tags.get("hole_kinds", []),
                "supports": tags["supports"], "open_edges": tags.get("open_edges", "none"),
                "features": tags.get("features", []), "target": kind,
                "target_file": (scene["target"].get("mesh") or scene["target"].get("heightmap")),
                "scale_m": rnd(span), "vertices": vertices, "blocks_count": blocks, "expect": expect}
        self.scenes.append({"name": name, "file": name + ".json", "description": description, "expect": expect,
                            "tags": tagd, "checks": checks, "target_expression": expr})


def sup_poly(P):
    return {"polyline": pts(P)}


def sup_point(p):
    return {"point": [rnd(p[0]), rnd(p[1])]}


def jitter_poly(rng, n, R, rjit, ajit, c=(0.0, 0.0), phase=0.0):
    """Convex-ish polygon: n corners at radius R*(1 - rjit*u), angles jittered by ajit of a step."""
    P = []
    for k in range(n):
        a = phase + 2 * math.pi * (k + ajit * (rng.random() - 0.5)) / n
        r = R * (1 - rjit * rng.random())
        P.append((c[0] + r * math.cos(a), c[1] + r * math.sin(a)))
    return convex_hull(P)


def convex_hull(P):
    P = sorted(P)
    lower, upper = [], []
    for p in P:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(P):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_factor(P, c):
    """Distance-to-boundary factor of a convex polygon: product of tanh(edge-line distance / c)."""
    return product([tanh_factor(line_dist(p, q), c) for p, q in edges(ccw(P))])


def softmin_factor(elems, eps):
    """tanh(D), D = (sum_k ((d_k + eps) / c_k)^-2)^(-1/2): a smooth minimum of the scaled
    distances d_k / c_k to the support elements (segments, points), so a re-entrant corner
    rises as a cone instead of the bowl a product of per-edge factors gives.  eps (1e-9 of the
    span) keeps the powers finite; the support heights stay within 1e-9 of the rise."""
    terms = ["((" + d + " + " + num(eps) + ")/" + num(c) + ")^(-2)" for d, c in elems]
    return "tanh((" + " + ".join(terms) + ")^(-0.5))"


def seg_factor(segs, c, span, extra=()):
    """Smooth distance-to-support factor of support segments (each with length scale c) plus
    extra (distance expression, length scale) elements."""
    return softmin_factor([(seg_dist(p, q), c) for p, q in segs] + list(extra), 1e-9 * span)


def arc(p, q, sag, n):
    """Points from p to q (q excluded) on a circular arc bulging by `sag` to the left of p->q."""
    mx, my = (p[0] + q[0]) / 2, (p[1] + q[1]) / 2
    dx, dy = q[0] - p[0], q[1] - p[1]
    L = math.hypot(dx, dy)
    nx, ny = -dy / L, dx / L
    P = []
    for k in range(n):
        t = k / n
        s = sag * (1 - (2 * t - 1) ** 2)  # parabolic arc, close to circular for small sags
        P.append((p[0] + t * dx + s * nx, p[1] + t * dy + s * ny))
    return P


# ----------------------------------------------------------------------------------------------
# The scenes

def build(suite):
    S = suite

    # (a) user report: 4 x 3 m freeform, crease, rectangular hole, outer boundary supported.
    r = S.rng("a")
    plan = Plan(rect(-2, -1.5, 2, 1.5), [rect(0.6, -0.95, 1.4, -0.35)])
    x0 = -0.5 + 0.2 * (r.random() - 0.5)
    M = ("(1.2 - 0.32*abs(x - " + num(x0) + " - 0.15*y) + " + gauss((-1.2, 0.6), 0.6, 0.12 + 0.05 * r.random()) +
         " + " + gauss((1.0, 0.8), 0.5, 0.1) + ")")
    S.add("a_freeform_crease_rect_hole",
          "User report (a): a 4 m x 3 m freeform vault with a slanted ridge crease (abs()) and two bumps, a "
          "0.8 m x 0.6 m rectangular hole (open edge) and the outer boundary supported.",
          plan, [{"boundary": "outer"}], convex_factor(plan.outer, 1.3) + "*" + M,
          rise=0.22 + 0.04 * r.random(), vertices=800, blocks=250,
          tags={"plan": "rectangle", "hole_kinds": ["rect"], "supports": ["boundary_outer"],
                "open_edges": "hole", "features": ["crease_ridge_abs", "bumps", "user_report"]})

    # (b) user report: L-shaped plan supported on all but one edge.
    r = S.rng("b")
    L = [(0, 0), (5, 0), (5, 2), (2, 2), (2, 5), (0, 5)]
    plan = Plan(L)
    sup = [(5, 2), (2, 2), (2, 5), (0, 5), (0, 0), (5, 0)]   # all edges but x = 5 (end of the arm)
    M = "(1 + " + gauss((1.0, 1.0), 1.4, 0.25 + 0.1 * r.random()) + ")"
    S.add("b_L_all_but_one_edge",
          "User report (b): an L-shaped plan (5 m arms, 2 m wide) supported on every edge but the end of one "
          "arm, which is a straight open edge (the arm ends as an open barrel).",
          plan, [sup_poly(sup)], seg_factor(list(zip(sup[:-1], sup[1:])), 0.9, 5) + "*" + M,
          rise=0.2 + 0.04 * r.random(), vertices=600, blocks=200,
          tags={"plan": "L", "supports": ["polyline_edges"], "open_edges": "straight",
                "features": ["reentrant_corner", "user_report"]})

    # (c) user report: disk with two round holes, supported on the outer circle.
    r = S.rng("c")
    R = 3.0
    h1 = ((-1.2 + 0.2 * (r.random() - 0.5), 0.4), 0.6)
    h2 = ((1.1, -0.6 + 0.2 * (r.random() - 0.5)), 0.45)
    plan = Plan(circle((0, 0), R, 64), [circle(h1[0], h1[1], 40), circle(h2[0], h2[1], 32)])
    shape = "(1 - (x^2 + y^2)/" + num(R * R) + ")*(1 + 0.1*cos(" + num(math.pi / R) + "*x)*sin(" + num(math.pi / R) + "*y))"
    S.add("c_disk_two_round_holes",
          "User report (c): a disk of radius 3 m (64-gon) with two round holes (open edges, radii 0.6 m and "
          "0.45 m), supported on the outer circle; paraboloid dome with a gentle sine ripple.",
          plan, [{"boundary": "outer"}], shape, rise=0.18 + 0.04 * r.random(), vertices=900, blocks=300,
          tags={"plan": "disk", "hole_kinds": ["round", "round"], "supports": ["boundary_outer"],
                "open_edges": "hole_curved", "features": ["synclastic", "user_report"]})

    # (d) user report: plain barrel vault 4 x 5 m, long edges supported, open ends, parabolic section.
    plan = Plan(rect(-2, -2.5, 2, 2.5))
    S.add("d_barrel_4x5_open_ends",
          "User report (d): a plain barrel vault over 4 m x 5 m, the two 5 m edges supported, the two ends open "
          "(straight open edges), parabolic section with a 1.2 m rise.",
          plan, [sup_poly([(-2, -2.5), (-2, 2.5)]), sup_poly([(2, -2.5), (2, 2.5)])], "(1 - (x/2)^2)",
          rise=1.2 / 5, vertices=400, blocks=150,
          tags={"plan": "rectangle", "supports": ["polyline_edges"], "open_edges": "straight",
                "features": ["cylindrical", "user_report"]})

    # (e) user report: triangle supported at its three corner points only.
    r = S.rng("e")
    T = [(0, 0), (4, 0), (2, 2 * math.sqrt(3))]
    plan = Plan(T)
    shape = product([tanh_factor(point_dist(p), 1.6) for p in T]) + "*(1 + 0.15*" + gauss((2, 1.155), 1.5, 1) + ")"
    S.add("e_triangle_corner_points",
          "User report (e): an equilateral triangle plan (4 m sides) supported at its three corner points only; "
          "the three straight edges are open and arch between the corners.",
          plan, [sup_point(p) for p in T], shape, rise=0.2 + 0.04 * r.random(), vertices=400, blocks=200,
          tags={"plan": "triangle", "supports": ["points_corners"], "open_edges": "straight",
                "features": ["user_report"]})

    # Impossible 1: a cantilever drooping from its only support line toward a free edge.
    plan = Plan(rect(0, -1, 3, 1))
    S.add("x_cantilever_droop",
          "Deliberately impossible: a 3 m x 2 m plate supported only along x = 0 whose target droops below the "
          "support line toward the free edge at x = 3 (a cantilever; no compression-only surface exists).",
          plan, [sup_poly([(0, -1), (0, 1)])], "(0 - (x/3)^2*(1 + 0.1*(y)^2))", rise=0.25, vertices=300,
          blocks=120, expect="not_reachable",
          tags={"plan": "rectangle", "supports": ["polyline_edges"], "open_edges": "straight",
                "features": ["cantilever", "impossible"]})

    # Impossible 2: an inverted bowl (target below the supports in the middle).
    plan = Plan(rect(-2, -2, 2, 2))
    S.add("x_inverted_bowl",
          "Deliberately impossible: a 4 m x 4 m plan supported on its boundary whose target hangs below the "
          "supports in the middle (an inverted bowl, a tension shape).",
          plan, [{"boundary": "outer"}], "(0 - (1 - (x/2)^2)*(1 - (y/2)^2))", rise=0.25, vertices=400, blocks=150,
          expect="not_reachable",
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["bowl", "impossible"]})

    # --- plan scale extremes ---------------------------------------------------------------
    r = S.rng("tiny")
    plan = Plan(rect(0, 0, 0.1, 0.07))
    shape = ("(x/0.1)*(1 - x/0.1)*(y/0.07)*(1 - y/0.07)*(1 + " + num(0.3 * r.random()) + "*x/0.1)")
    S.add("rect_0p1m_paraboloid",
          "A 10 cm x 7 cm model vault (plan scale 0.1 m, 1.7 mm thick): product of two parabolas, slightly tilted, "
          "supported on the whole boundary.",
          plan, [{"boundary": "outer"}], shape, rise=0.25, vertices=300, blocks=120,
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["synclastic", "scale_small"]})

    r = S.rng("big")
    plan = Plan(rect(-50, -50, 50, 50))
    bx, by = 25 * (r.random() - 0.5), 25 * (r.random() - 0.5)
    shape = ("cos(pi*x/100)*cos(pi*y/100)*(1 + " + gauss((bx, by), 18, 0.25) + " + " + gauss((-bx, -by), 14, 0.15) + ")")
    S.add("square_100m_sine_dome",
          "A 100 m x 100 m dome (plan scale 100 m, 1.67 m thick): cosine dome with two broad bumps, supported on "
          "the whole boundary.",
          plan, [{"boundary": "outer"}], shape, rise=0.22, vertices=1200, blocks=300,
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["synclastic", "bumps", "scale_large"]})

    # --- convex polygons ---------------------------------------------------------------------
    r = S.rng("hepta")
    P = jitter_poly(r, 7, 2.5, 0.15, 0.3)
    plan = Plan(P)
    shape = convex_factor(P, 1.4) + "*(1 + " + gauss((0.5 * (r.random() - 0.5), 0.5 * (r.random() - 0.5)), 1.2, 0.2) + ")"
    S.add("heptagon_obj_domain_from_mesh",
          "A convex heptagon (about 5 m across) with a domed target given as an OBJ mesh that covers exactly the "
          "plan; the scene has no domain key, so the domain is the mesh's xy boundary.",
          plan, [{"boundary": "outer"}], shape, rise=0.2 + 0.05 * r.random(), vertices=500, blocks=220,
          kind="mesh", mesh=("obj", lambda zf, P=P: fan_mesh(P, 14, zf)), domain_from_target=True,
          tags={"plan": "convex_polygon", "supports": ["boundary_outer"], "features": ["synclastic", "domain_from_mesh"]})

    r = S.rng("quad")
    Q = [(0, 0), (7, 0.4), (6.2 + 0.6 * r.random(), 5.5), (0.5, 6.0)]
    plan = Plan(Q)
    Q = plan.outer
    shape = (tanh_factor(seg_dist(Q[0], Q[1]), 2.0) + "*" + tanh_factor(point_dist(Q[2]), 2.0) + "*" +
             tanh_factor(point_dist(Q[3]), 2.0) + "*(1 + " + gauss((3.5, 3), 2.5, 0.3) + ")")
    S.add("quad_wall_and_two_piers",
          "A convex quadrilateral (about 7 m) supported on one wall (its first edge, a polyline) and two point piers "
          "at the opposite corners; the other three edges are open and straight.",
          plan, [sup_poly([Q[0], Q[1]]), sup_point(Q[2]), sup_point(Q[3])], shape, rise=0.22, vertices=500,
          blocks=200,
          tags={"plan": "convex_polygon", "supports": ["polyline_edges", "points_corners"], "open_edges": "straight"})

    r = S.rng("hexalt")
    H6 = jitter_poly(r, 6, 3.0, 0.05, 0.1, phase=0.3)
    plan = Plan(H6)
    H6 = plan.outer
    alt = [(H6[i], H6[i + 1]) for i in (0, 2, 4)]
    shape = product([tanh_factor(line_dist(p, q), 1.8) for p, q in alt]) + "*(1 + 0.25*(1 - (x^2 + y^2)/9))"
    S.add("hexagon_alternate_edges",
          "A convex hexagon (about 6 m across) supported on three alternate edges (three polylines); the other three "
          "edges are straight open edges that arch between the walls.",
          plan, [sup_poly([p, q]) for p, q in alt], shape, rise=0.22 + 0.04 * r.random(), vertices=700, blocks=250,
          tags={"plan": "convex_polygon", "supports": ["polyline_edges"], "open_edges": "straight"})

    r = S.rng("nona")
    P9 = jitter_poly(r, 9, 6.0, 0.1, 0.3)
    plan = Plan(P9)
    shape = (convex_factor(P9, 3.0) + "*(1 + " + gauss((1.5, -1.0), 2.5, 0.2) + " + 0.08*((x^2 - y^2)/36))")
    S.add("nonagon_12m_2000v",
          "A convex nonagon 11-12 m across, whole boundary supported, dome with a bump and a slight saddle "
          "term; the largest form diagram of the suite (2000 vertices).",
          plan, [{"boundary": "outer"}], shape, rise=0.2, vertices=2000, blocks=400,
          tags={"plan": "convex_polygon", "supports": ["boundary_outer"], "features": ["synclastic", "many_vertices"]})

    # --- L, U, star, notched -----------------------------------------------------------------
    r = S.rng("Lbig")
    L = [(0.5, 0.5), (20.5, 0.5), (20.5, 8.5), (8.5, 8.5), (8.5, 16.5), (0.5, 16.5)]
    plan = Plan(L)
    shape = seg_factor(edges(plan.outer), 3.5, 20) + "*(1 + " + gauss((4.5, 4.5), 5, 0.2 + 0.1 * r.random()) + ")"
    S.add("L_20m_heightmap16_all",
          "An L-shaped hall 20 m x 16 m (8 m wide arms), supported on the whole boundary; target as a 16-bit PNG "
          "heightmap.",
          plan, [{"boundary": "outer"}], shape, rise=0.16 + 0.03 * r.random(), vertices=800, blocks=260,
          kind="heightmap", image=((21.0, 17.0), (252, 204), 16),
          tags={"plan": "L", "supports": ["boundary_outer"], "features": ["reentrant_corner"]})

    r = S.rng("U")
    U = [(0.25, 0.25), (9.25, 0.25), (9.25, 6.25), (6.25, 6.25), (6.25, 2.75), (3.25, 2.75), (3.25, 6.25), (0.25, 6.25)]
    plan = Plan(U)
    walls = [[(0.25, 6.25), (0.25, 0.25), (9.25, 0.25), (9.25, 6.25)], [(6.25, 6.25), (6.25, 2.75), (3.25, 2.75), (3.25, 6.25)]]
    segs = [(w[i], w[i + 1]) for w in walls for i in range(len(w) - 1)]
    shape = seg_factor(segs, 1.1, 9) + "*(1 + " + gauss((4.75, 1.5), 2, 0.15 * r.random()) + ")"
    # Not the courtyard edges open: with them open the target is level along those straight free edges
    # (a cantilever from the outer walls), which no compression surface can follow.
    S.add("U_heightmap16_open_arm_ends",
          "A U-shaped plan 9 m x 6 m (3 m wide arms around a 3 m x 3.5 m courtyard) supported on the outer and "
          "courtyard walls (two polylines); the two arm ends are straight open edges (the arms end as open "
          "barrels). 16-bit PNG heightmap.",
          plan, [sup_poly(w) for w in walls], shape, rise=0.18 + 0.04 * r.random(), vertices=700, blocks=260,
          kind="heightmap", image=((9.5, 6.5), (266, 182), 16),
          tags={"plan": "U", "supports": ["polyline_edges"], "open_edges": "straight", "features": ["reentrant_corner"]})

    r = S.rng("star5")
    star = [(3.0 * math.cos(math.pi / 2 + k * math.pi / 5) if k % 2 == 0 else 1.45 * math.cos(math.pi / 2 + k * math.pi / 5),
             3.0 * math.sin(math.pi / 2 + k * math.pi / 5) if k % 2 == 0 else 1.45 * math.sin(math.pi / 2 + k * math.pi / 5))
            for k in range(10)]
    plan = Plan(star)
    shape = seg_factor(edges(plan.outer), 0.9, 6) + "*(1 + 0.3*(1 - (x^2 + y^2)/9))"
    S.add("star5_ply_all",
          "A five-pointed star (tip radius 3 m, inner radius 1.45 m), whole boundary supported; target as an ascii PLY mesh on a "
          "regular grid over the bounding box.",
          plan, [{"boundary": "outer"}], shape, rise=0.17 + 0.03 * r.random(), vertices=700, blocks=250,
          kind="mesh", mesh=("ply", lambda zf, b=plan.bbox: grid_mesh(pad(b, 0.02), 90, 90, zf)),
          tags={"plan": "star", "supports": ["boundary_outer"], "features": ["reentrant_corner"]})

    r = S.rng("star6")
    tips = [(0.2 * math.cos(k * math.pi / 3), 0.2 * math.sin(k * math.pi / 3)) for k in range(6)]
    outer = []
    for k in range(6):
        p, q = tips[k], tips[(k + 1) % 6]
        # inward (concave) arcs: bulging to the left of p -> q, into a CCW outline
        outer += arc(p, q, 0.06, 10)
    plan = Plan(outer)
    shape = product([tanh_factor(point_dist(p), 0.09) for p in tips]) + "*(1 + 0.2*(1 - (x^2 + y^2)/0.04))"
    S.add("star6_0p4m_tip_points_curved",
          "A 40 cm six-armed star model (plan scale 0.4 m): six point supports at the tips, six inward-curving "
          "(concave) open edges between them.",
          plan, [sup_point(p) for p in tips], shape, rise=0.2 + 0.05 * r.random(), vertices=600, blocks=240,
          tags={"plan": "star", "supports": ["points_corners"], "open_edges": "curved", "features": ["scale_small"]})

    r = S.rng("notch")
    N = [(0, 0), (2, 0), (2, 1), (3, 1), (3, 0), (7, 0), (7, 2), (6.2, 2.5), (7, 3), (7, 5), (5.2, 5), (5.2, 4),
         (4.2, 4), (4.2, 5), (0, 5)]
    plan = Plan(N)
    shape = seg_factor(edges(plan.outer), 1.2, 7) + "*(1 + " + gauss((1.5, 3.0), 1.8, 0.25 * r.random()) + ")"
    S.add("notched_7x5_function_all",
          "A 7 m x 5 m plan with two rectangular notches and a V notch (non-convex, 15 edges), supported on the "
          "whole boundary; function target built on a smooth minimum of the 15 segment distances.",
          plan, [{"boundary": "outer"}], shape, rise=0.17 + 0.03 * r.random(), vertices=750, blocks=260,
          tags={"plan": "notched", "supports": ["boundary_outer"], "features": ["reentrant_corner"]})

    r = S.rng("notchwall")
    N = [(0, 0), (1.3, 0), (1.5, 0.35), (1.7, 0), (3, 0), (3, 2.2), (0, 2.2), (0, 1.3), (0.35, 1.1), (0, 0.9)]
    plan = Plan(N)
    wall = [(1.0, 1.6), (1.6, 1.1), (2.2, 1.35)]
    shape = (seg_factor(edges(plan.outer) + list(zip(wall[:-1], wall[1:])), 0.6, 3) +
             "*(1 + 0.1*sin(" + num(2 * math.pi / 3) + "*x))")
    S.add("notched_3m_ply_bent_wall",
          "A 3 m x 2.2 m plan with two V notches, supported on the outer boundary and on a bent interior wall "
          "(a 3-point polyline); ascii PLY mesh target.",
          plan, [{"boundary": "outer"}, sup_poly(wall)], shape, rise=0.17 + 0.03 * r.random(), vertices=500,
          blocks=220, kind="mesh", mesh=("ply", lambda zf, b=plan.bbox: grid_mesh(pad(b, 0.03), 75, 55, zf)),
          tags={"plan": "notched", "supports": ["boundary_outer", "polyline_interior_wall"],
                "features": ["reentrant_corner", "valley_on_wall"]})

    # --- disks and annuli ----------------------------------------------------------------------
    r = S.rng("disk8")
    c = (4.1, 4.1)
    plan = Plan(circle(c, 4.0, 48))
    shape = ("(1 - (" + sq(xm(c[0])) + " + " + sq(ym(c[1])) + ")/16)*(1 + 0.06*sin(" + num(math.pi / 2) + "*" +
             xm(c[0] + r.random()) + ")*sin(" + num(math.pi / 2) + "*" + ym(c[1]) + "))")
    S.add("disk48_heightmap8",
          "A disk of radius 4 m (48-gon), whole boundary supported; rippled paraboloid given as an 8-bit PNG "
          "heightmap (256 grey levels: terraced heights).",
          plan, [{"boundary": "outer"}], shape, rise=0.2, vertices=500, blocks=200,
          kind="heightmap", image=((8.2, 8.2), (200, 200), 8),
          tags={"plan": "disk", "supports": ["boundary_outer"], "features": ["synclastic", "quantised_8bit"]})

    plan = Plan(circle((0, 0), 5.0, 56), [circle((0, 0), 2.0, 36)])
    r = S.rng("torus")
    rr = "sqrt(x^2 + y^2)"
    shape = "(5 - " + rr + ")*(" + rr + " - 2)*(1 + " + num(0.15 * r.random()) + "*x/5)"
    S.add("annulus_torus_all",
          "An annulus (radii 2 m and 5 m), both circles supported: a torus-like ring vault whose inner half is "
          "anticlastic.",
          plan, [{"boundary": "all"}], shape, rise=0.17, vertices=900, blocks=300,
          tags={"plan": "annulus", "hole_kinds": ["round"], "supports": ["boundary_all"],
                "features": ["anticlastic", "synclastic"]})

    r = S.rng("oculus")
    plan = Plan(circle((0, 0), 15.0, 60), [circle((0, 0), 3.5, 40)])
    shape = "(1 - (x^2 + y^2)/225)*(1 + 0.05*cos(" + num(math.pi / 15) + "*x))"
    S.add("annulus_30m_oculus_stl",
          "A 30 m dome with a 7 m open oculus (curved open edge), supported on the outer circle; the target is an "
          "ascii STL mesh on a polar grid.",
          plan, [{"boundary": "outer"}], shape, rise=0.2 + 0.05 * r.random(), vertices=1000, blocks=300,
          kind="mesh", mesh=("stl", lambda zf: polar_mesh((0, 0), 3.3, 15.2, 24, 96, zf)),
          tags={"plan": "annulus", "hole_kinds": ["round"], "supports": ["boundary_outer"], "open_edges": "hole_curved",
                "features": ["synclastic"]})

    # --- holes as pillars, point pillars, interior walls ---------------------------------------
    r = S.rng("pillarholes")
    outer = rect(-4, -3, 4, 3)
    px = 1.6 + 0.3 * (r.random() - 0.5)
    holes = [rect(-px - 0.15, -0.15, -px + 0.15, 0.15), rect(px - 0.15, -0.15, px + 0.15, 0.15)]
    plan = Plan(outer, holes)
    shape = (convex_factor(outer, 2.0) + "*" + tanh_factor(box_dist((-px, 0), 0.15, 0.15), 0.9) + "*" +
             tanh_factor(box_dist((px, 0), 0.15, 0.15), 0.9))
    S.add("hall_8x6_pillar_holes_all",
          "An 8 m x 6 m hall on two 0.3 m square pillars modelled as small holes, every boundary (outer and both "
          "holes) supported: the shell dips onto the pillars.",
          plan, [{"boundary": "all"}], shape, rise=0.18, vertices=1000, blocks=320,
          tags={"plan": "rectangle", "hole_kinds": ["rect", "rect"], "supports": ["boundary_all", "pillar_holes"],
                "features": ["valley_on_pillar"]})

    r = S.rng("pillarpoints")
    outer = rect(-5, -3, 5, 3)
    plan = Plan(outer)
    pp = [(-2.5, 0.3 * (r.random() - 0.5)), (2.5, 0.3 * (r.random() - 0.5))]
    shape = (convex_factor(outer, 2.2) + "*" + product([tanh_factor(point_dist(p), 1.2) for p in pp]))
    S.add("hall_10x6_point_pillars",
          "A 10 m x 6 m hall supported on its boundary and on two interior point pillars, where the target comes "
          "down in cones.",
          plan, [{"boundary": "outer"}] + [sup_point(p) for p in pp], shape, rise=0.15 + 0.03 * r.random(),
          vertices=1100, blocks=300,
          tags={"plan": "rectangle", "supports": ["boundary_outer", "points_interior_pillars"],
                "features": ["cone_on_point"]})

    r = S.rng("wall")
    outer = rect(-3, -2, 3, 2)
    plan = Plan(outer)
    wall = [(-1.2, 0.1 * (r.random() - 0.5)), (1.2, 0.1 * (r.random() - 0.5))]
    shape = convex_factor(outer, 1.5) + "*" + tanh_factor(seg_dist(wall[0], wall[1]), 0.8)
    S.add("rect_6x4_interior_wall",
          "A 6 m x 4 m vault supported on its boundary and on a 2.4 m straight interior wall (a polyline inside "
          "the plan): two bays meeting in a valley on the wall.",
          plan, [{"boundary": "outer"}, sup_poly(wall)], shape, rise=0.15 + 0.03 * r.random(), vertices=800,
          blocks=260,
          tags={"plan": "rectangle", "supports": ["boundary_outer", "polyline_interior_wall"],
                "features": ["valley_on_wall"]})

    r = S.rng("threeholes")
    outer = rect(-3, -2.25, 3, 2.25)
    hr = [((-1.6, 0.8), 0.4), ((1.5, 1.0), 0.35)]
    hb = rect(-0.5, -1.5, 0.7, -0.9)
    plan = Plan(outer, [circle(c, rr_, 28) for c, rr_ in hr] + [hb])
    shape = convex_factor(outer, 1.6) + "*(1 + " + gauss((1.0 * (r.random() - 0.5), 0.0), 1.5, 0.2) + ")"
    S.add("rect_three_holes_open_obj",
          "A 6 m x 4.5 m vault with three open holes (two round, one rectangular), supported on the outer "
          "boundary only; OBJ mesh target on a regular grid.",
          plan, [{"boundary": "outer"}], shape, rise=0.18 + 0.04 * r.random(), vertices=900, blocks=300,
          kind="mesh", mesh=("obj", lambda zf, b=plan.bbox: grid_mesh(pad(b, 0.02), 80, 60, zf)),
          tags={"plan": "rectangle", "hole_kinds": ["round", "round", "rect"], "supports": ["boundary_outer"],
                "open_edges": "hole", "features": []})

    r = S.rng("threepillars")
    outer = rect(-6, -2.5, 6, 2.5)
    pc = [(-3.0, 0.0), (0.0, 0.2 * (r.random() - 0.5)), (3.0, 0.0)]
    plan = Plan(outer, [circle(c, 0.25, 20) for c in pc])
    shape = convex_factor(outer, 2.0) + "*" + product([tanh_factor(circle_dist(c, 0.25), 1.1) for c in pc])
    S.add("nave_12x5_three_round_pillars",
          "A 12 m x 5 m nave on three round pillars (0.5 m holes), every boundary supported.",
          plan, [{"boundary": "all"}], shape, rise=0.15 + 0.02 * r.random(), vertices=1400, blocks=350,
          tags={"plan": "rectangle", "hole_kinds": ["round", "round", "round"], "supports": ["boundary_all", "pillar_holes"],
                "features": ["valley_on_pillar"]})

    # --- mesh quality: noisy, non-uniform -------------------------------------------------------
    r = S.rng("noisy")
    outer = rect(0, 0, 5, 4)
    plan = Plan(outer)
    shape = "(x/5)*(1 - x/5)*(y/4)*(1 - y/4)*(1 + " + gauss((3.2, 2.4), 1.0, 0.25) + ")"
    rise_n = 0.2 + 0.04 * r.random()
    noise_amp = 0.003 * rise_n * 5
    S.add("rect_5x4_noisy_obj",
          "A 5 m x 4 m vault, whole boundary supported; OBJ mesh with xy jitter (+-10 % of a cell) and height noise "
          "(+-0.3 % of the rise), as from a scan.",
          plan, [{"boundary": "outer"}], shape, rise=rise_n, vertices=600, blocks=220, kind="mesh",
          mesh=("obj", lambda zf, r=r: grid_mesh((-0.05, -0.05, 5.05, 4.05), 64, 52, zf, rng=r, jitter=0.2,
                                                  noise=noise_amp)),
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["noisy_mesh"]})

    r = S.rng("graded")
    P6 = jitter_poly(r, 6, 1.5, 0.1, 0.3)
    plan = Plan(P6)
    xs = [(i / 40) ** 1.8 for i in range(41)]
    ys = [0.5 - 0.5 * math.cos(math.pi * j / 36) for j in range(37)]
    shape = convex_factor(P6, 0.9) + "*(1 + 0.2*cosh(" + xm(0.3) + "/1.5))"
    S.add("hexagon_3m_nonuniform_stl",
          "A convex hexagon about 3 m across, whole boundary supported (cosh-modulated dome); ascii STL triangle "
          "soup on a strongly graded grid (cells about 30x finer on one side than on the other, random diagonals).",
          plan, [{"boundary": "outer"}], shape, rise=0.2 + 0.05 * r.random(), vertices=400, blocks=180, kind="mesh",
          mesh=("stl", lambda zf, b=plan.bbox, r=r: grid_mesh(pad(b, 0.02), 40, 36, zf, rng=r, xs=xs, ys=ys,
                                                             random_diagonals=True)),
          tags={"plan": "convex_polygon", "supports": ["boundary_outer"], "features": ["nonuniform_mesh", "cosh"]})

    # --- anticlastic, creases, flat parts --------------------------------------------------------
    r = S.rng("saddle")
    sag = 0.5 + 0.2 * r.random()
    bot = arc((-2.5, -2.0), (2.5, -2.0), sag, 24) + [(2.5, -2.0)]
    top = arc((2.5, 2.0), (-2.5, 2.0), sag, 24) + [(-2.5, 2.0)]
    plan = Plan(bot + top)
    shape = "(1 - (x/2.5)^2)*(1 + 0.45*(y/2)^2)"
    S.add("saddle_curved_open_edges",
          "A 5 m x 4 m anticlastic vault: two straight supported edges (x = +-2.5) and two open edges curving "
          "inward (sagitta ~0.6 m); the section is a parabola across, rising toward the open edges.",
          plan, [sup_poly([(2.5, -2.0), (2.5, 2.0)]), sup_poly([(-2.5, 2.0), (-2.5, -2.0)])], shape, rise=0.2,
          vertices=600, blocks=220,
          tags={"plan": "curved_quad", "supports": ["polyline_edges"], "open_edges": "curved", "features": ["anticlastic"]})

    r = S.rng("groin")
    a, f = 2.5, 0.45
    # corners are the feet (chamfers, supported); sides between them curve inward
    corners = [((a - f, -a), (a, -a + f)), ((a, a - f), (a - f, a)), ((-a + f, a), (-a, a - f)), ((-a, -a + f), (-a + f, -a))]
    outer = []
    for k in range(4):
        p, q = corners[k]
        nxt = corners[(k + 1) % 4][0]
        outer += [p] + arc(q, nxt, 0.3, 16)
    plan = Plan(outer)
    shape = (product([tanh_factor(seg_dist(p, q), 1.3) for p, q in corners]) + "*max(1 - (x/3.2)^2, 1 - (y/3.2)^2)")
    S.add("groin_vault_corner_feet_max",
          "A 5 m groin vault: the upper envelope (max) of two crossing barrels, so creases (groins) run along the "
          "diagonals; supported on four short feet across the corners (polylines), open sides curving inward.",
          plan, [sup_poly([p, q]) for p, q in corners], shape, rise=0.22 + 0.04 * r.random(), vertices=700,
          blocks=240,
          tags={"plan": "curved_quad", "supports": ["polyline_edges"], "open_edges": "curved",
                "features": ["crease_valley_max"]})

    r = S.rng("cloister")
    cx, cy, ax, ay = 3.2, 2.45, 3.0, 2.25
    plan = Plan(rect(cx - ax, cy - ay, cx + ax, cy + ay))
    shape = "min(1 - (" + xm(cx) + "/" + num(ax) + ")^2, 1 - (" + ym(cy) + "/" + num(ay) + ")^2)"
    S.add("cloister_vault_min_heightmap16",
          "A 6 m x 4.5 m cloister (domical) vault: the lower envelope (min) of two barrels, ridges along the "
          "diagonals, whole boundary supported; 16-bit PNG heightmap.",
          plan, [{"boundary": "outer"}], shape, rise=0.2 + 0.05 * r.random(), vertices=650, blocks=240,
          kind="heightmap", image=((6.4, 4.9), (256, 196), 16),
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["crease_ridge_min"]})

    r = S.rng("twodomes")
    plan = Plan(rect(-4, -2, 4, 2))
    shape = (convex_factor(plan.outer, 1.5) + "*max(1 - (" + sq("x - 2") + " + y^2)/10.5, 1 - (" + sq("x + 2") +
             " + y^2)/" + num(10.5 + r.random()) + ")")
    S.add("two_domes_valley_ply",
          "An 8 m x 4 m vault made of two domes meeting in a valley crease (max of two paraboloids) across the "
          "middle, whole boundary supported; ascii PLY mesh.",
          plan, [{"boundary": "outer"}], shape, rise=0.15 + 0.03 * r.random(), vertices=900, blocks=300, kind="mesh",
          mesh=("ply", lambda zf, b=plan.bbox: grid_mesh(pad(b, 0.02), 100, 50, zf)),
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["crease_valley_max"]})

    r = S.rng("flat")
    plan = Plan(rect(-6, -6, 6, 6))
    shape = convex_factor(plan.outer, 1.5) + "*(1 + " + num(0.05 * r.random()) + "*x/6)"
    S.add("square_12m_flat_top",
          "A 12 m x 12 m vault with a nearly flat top: steep springings (tanh of the edge distance, c = 1.5 m), "
          "whole boundary supported.",
          plan, [{"boundary": "outer"}], shape, rise=0.16, vertices=1000, blocks=300,
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["flat_part"]})

    r = S.rng("ridge50")
    plan = Plan(rect(0, 0, 50, 30))
    shape = ("(x/50)*(1 - x/50)*(y/30)*(1 - y/30)*(1.3 - 0.6*abs(y/30 - 0.5) + " + gauss((15, 15), 8, 0.15 * r.random()) + ")")
    S.add("rect_50m_ridge_heightmap16",
          "A 50 m x 30 m vault with a ridge crease along its long axis (abs()), whole boundary supported; 16-bit "
          "PNG heightmap (the image covers exactly the plan).",
          plan, [{"boundary": "outer"}], shape, rise=0.17, vertices=900, blocks=300,
          kind="heightmap", image=((50.0, 30.0), (250, 150), 16),
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["crease_ridge_abs", "scale_large"]})

    r = S.rng("small1m")
    c = (0.5, 0.5)
    plan = Plan(circle(c, 0.5, 72), [rect(0.62, 0.35, 0.74, 0.47)])
    shape = "(1 - (" + sq(xm(0.5)) + " + " + sq(ym(0.5)) + ")/0.25)*(1 + 0.2*cosh(" + num(2 * r.random()) + "*" + xm(0.5) + "))"
    S.add("disk_1m_rect_hole_all",
          "A 1 m disk model (72-gon) with a small square hole, outer circle and hole both supported (a pillar "
          "off-centre); cosh-modulated paraboloid.",
          plan, [{"boundary": "all"}], shape + "*" + tanh_factor(box_dist((0.68, 0.41), 0.06, 0.06), 0.15),
          rise=0.2, vertices=450, blocks=180,
          tags={"plan": "disk", "hole_kinds": ["rect"], "supports": ["boundary_all", "pillar_holes"],
                "features": ["cosh", "valley_on_pillar"]})

    r = S.rng("lowrise")
    plan = Plan(rect(-1, -0.75, 1, 0.75))
    S.add("rect_2m_200v_shallow",
          "A 2 m x 1.5 m shallow vault (rise 0.15 of the span), smallest form diagram of the suite (200 vertices).",
          plan, [{"boundary": "outer"}], "(1 - x^2)*(1 - (y/0.75)^2)*(1 + " + num(0.2 * r.random()) + "*y)",
          rise=0.155, vertices=200, blocks=100,
          tags={"plan": "rectangle", "supports": ["boundary_outer"], "features": ["synclastic", "few_vertices"]})


def pad(b, frac):
    m = frac * max(b[2] - b[0], b[3] - b[1])
    return (b[0] - m, b[1] - m, b[2] + m, b[3] + m)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=19)
    ap.add_argument("--out", required=True)
    ap.add_argument("--list", action="store_true", help="print one line per scene")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    suite = Suite(a.seed, a.out)
    build(suite)
    index = {"generator": "scenes/generality/generate.py", "seed": a.seed, "count": len(suite.scenes),
             "scenes": suite.scenes}
    with open(os.path.join(a.out, "index.json"), "w") as f:
        f.write(json.dumps(index, indent=2) + "\n")
    h = hashlib.sha256()  # digest of the files written (other files in DIR are ignored)
    for rel in sorted(suite.written + ["index.json"]):
        h.update(rel.encode() + b"\0")
        with open(os.path.join(a.out, rel), "rb") as f:
            h.update(f.read())
    if a.list:
        for s in suite.scenes:
            t = s["tags"]
            print("%-36s %-14s %-9s %6.1f m %5d v  %s" % (s["name"], t["plan"], t["target"], t["scale_m"], t["vertices"],
                                                         s["expect"]))
    print("%d scenes in %s (seed %d, sha256 of the files %s)" % (len(suite.scenes), a.out, a.seed, h.hexdigest()[:16]))


if __name__ == "__main__":
    main()
