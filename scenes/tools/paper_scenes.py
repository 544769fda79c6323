#!/usr/bin/env python3
"""Generator of the paper's scenes (scenes/teaser.json ... scenes/fig4_bumps_grid.json).

Not needed to use the scenes (the JSON files are committed); kept so that the polygons and
target expressions can be regenerated or varied. Every constant can be overridden through the
environment for experiments (e.g. `D=0.3 python3 paper_scenes.py teaser`); without overrides the
output is byte-identical to the committed files. OUT=DIR writes elsewhere.
Usage: python3 paper_scenes.py [NAME ...]
"""
import json, math, os, sys

OUT = os.environ.get("OUT") or os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
E = lambda k, d: float(os.environ.get(k, d))

def r4(v): return round(v, 4) + 0.0
def pts(P): return [[r4(x), r4(y)] for x, y in P]
def superellipse(a, b, n, N, cx=0, cy=0, phase=0.0):
    P = []
    for k in range(N):
        t = phase + 2*math.pi*k/N
        c, s = math.cos(t), math.sin(t)
        P.append((cx + a*math.copysign(abs(c)**(2/n), c), cy + b*math.copysign(abs(s)**(2/n), s)))
    return P
def ellipse(cx, cy, a, b, N, phase=0.0):
    return [(cx + a*math.cos(phase + 2*math.pi*k/N), cy + b*math.sin(phase + 2*math.pi*k/N)) for k in range(N)]
# Bullet settings of `masonry run` shared by all these scenes (the screening preset, a 3 s settle
# after the gravity ramp, point load ramped at 0.25 weights per second).
SIMULATION = {"preset": "screening", "friction": 0.8, "settle": 3.0, "load_rate": 0.25}


def dump(path, scene):
    scene = dict(scene, simulation=SIMULATION)
    with open(path, "w") as f:
        f.write(json.dumps(scene, indent=2, ensure_ascii=False) + "\n")


def teaser():
    n = E("N", 2.6); D = E("D", 0.2); R = E("R", 1.5); Y0 = E("Y0", 0.85); CL = E("CL", 0.15)
    HA = E("HA", 0.6); HB = E("HB", 0.75); HX = E("HX", 1.55); T = E("T", 0.12); H0 = E("H0", 1.0)
    V = 840
    SG = E("SG", 0.05)   # sagitta of the interior supports (0: straight)
    def colpoly(y0):
        if SG == 0: return [(-CL, y0), (CL, y0)]
        M = 8; sgn = 1 if y0 > 0 else -1
        return [(-CL + 2*CL*k/M, y0 + sgn*SG*(1 - (2*k/M - 1)**2)) for k in range(M + 1)]
    outer = superellipse(2.75, 2.0, n, 128)
    holes = [ellipse(-HX, 0.0, HA, HB, 64), ellipse(HX, 0.0, HA, HB, 64)]
    col = lambda y0: f"{D:g}*max(0, 1 - sqrt(max(abs(x)-{CL:g}, 0)^2 + (y-({y0:g}))^2)/{R:g})^2"
    f = f"{H0:g}*(1 - abs(x/2.75)^{n:g} - abs(y/2)^{n:g}) - {col(Y0)} - {col(-Y0)}"
    scene = {
     "name": "teaser",
     "description": "Paper Fig. 1 (Teaser, Table 1 row 1): a freeform vault over a 5.5 m x 4 m superelliptic plan, 1 m high with nearly horizontal parts, supported on the whole outer boundary and on two short (0.3 m, slightly curved) interior support edges (the paper's plexiglas columns) where the shell dips down to about 0.7 m; two wide elliptical holes are unsupported (open edges). Paper: |E_U| 1436, 248 blocks, d_H 0.01.",
     "target": {"function": f},
     "domain": {"outer": pts(outer), "holes": [pts(h) for h in holes]},
     "supports": [{"boundary": "outer"}] + [{"polyline": pts(colpoly(sg*Y0))} for sg in (1, -1)],
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "form_diagram": {"generate": {"vertices": V}},
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 0.01)},
     "blocks": {"count": int(E("CNT", 240)), "thickness": T}
    }
    dump(OUT + '/teaser.json', scene)


def stairs(which):
    V = None
    T = E("T", 0.08); h = E("HS", 0.3); Z = E("Z", 1.8)
    if which == "top":
        c = E("C", 0.35); hw = Z - 3.6*c
        sg = E("SAG", 0.0); M = 24
        e2 = [(1.8 + sg*math.sin(math.pi*k/M), 3 - 1.8*k/M) for k in range(1, M)]      # (1.8,3) -> (1.8,1.2)
        e1 = [(1.8 - 1.8*k/M, 1.2 - sg*math.sin(math.pi*k/M)) for k in range(1, M)]    # (1.8,1.2) -> (0,1.2)
        outer = [(0,0),(3,0),(3,3),(1.8,3)] + (e2 if sg else []) + [(1.8,1.2)] + (e1 if sg else []) + [(0,1.2)]
        sup = [(0,1.2),(0,0),(3,0),(3,3),(1.8,3)]
        k = E("K", 0.15)
        z1 = f"{c:g}*x + {h:g}*y/1.2" + (f" + {k:g}*x*(1.8-x)" if k else "")
        z2 = f"{1.8*c+hw:g} + {c:g}*(y-1.2) + {h:g}*(3-x)/1.2" + (f" + {k:g}*(y-1.2)*(3-y)" if k else "")
        zw = f"{1.8*c:g} + {hw:g}*atan2(x-1.8, 1.2-y)/(pi/2) + {h:g}*(1 - max(1.2-y, x-1.8)/1.2)"
        f = f"x < 1.8 ? {z1} : (y > 1.2 ? {z2} : {zw})"
        desc = ("Paper Fig. 12 top (Stairs (t), Table 1 row 2): a Guastavino-style quarter-turn stair vault in a 3 m x 3 m stairwell, "
                "rising 1.8 m: two straight flights (slightly arched along their length) joined by winders fanning from the re-entrant corner; across the flight the vault rises linearly "
                "from the wall to the free edge. Supported on the two walls and the bottom and top end lines; the straight inner edges are open. "
                "The design has sharp creases (flight/winder junctions, winder diagonal). fit.move_form is off: it fits closer (d_H 0.058 against 0.073 with it on) and keeps the open edges in place (with it, earlier builds pulled them up to 0.6 m into the plan and the blocks, cut from the scene domain, were invalid). Paper: |E_U| 518, 131 blocks, d_H 0.05.")
        Vd = 305; cnt = 106
    else:
        p = E("P", 4); Ri = 1.8
        arc = [(Ri*math.cos(math.pi/2 - k*(math.pi/2)/48), 3 - Ri*math.sin(math.pi/2 - k*(math.pi/2)/48)) for k in range(49)]
        wall = []
        for k in range(1, 64):
            t = k*(math.pi/2)/64
            wall.append((3*math.cos(t)**(2/p), 3 - 3*math.sin(t)**(2/p)))
        outer = [(0,0)] + arc + [(3,3)] + wall
        sup = [(0,1.2),(0,0)] + wall[::-1] + [(3,3),(1.8,3)]
        rho = "sqrt(x^2 + (3-y)^2)"
        rw = f"3*{rho}/(x^{p:g} + (3-y)^{p:g})^(1/{p:g})"
        u = f"min(1, max(0, ({rw} - {rho})/({rw} - {Ri:g})))"
        f = f"{Z:g}*(1 - atan2(3-y, x)/(pi/2)) + {h:g}*(1 - (1 - {u})^2)"
        desc = ("Paper Fig. 12 bottom (Stairs (b), Table 1 row 3): the same quarter-turn stair vault (3 m x 3 m stairwell, 1.8 m rise) with smooth edges and supports: "
                "the wall is a superellipse with a rounded corner, the free edge a circular arc (radius 1.8 m about the stairwell corner), the height rises linearly "
                "with the angle about that corner and the section is a half parabola rising from the wall to the free edge. Supported on the wall and the two end lines; "
                "the curved inner edge is open. Paper: |E_U| 871, 148 blocks, d_H 0.04.")
        Vd = 505; cnt = 130
    scene = {
     "name": "stairs-" + which,
     "description": desc,
     "target": {"function": f},
     "domain": {"outer": pts(outer)},
     "supports": [{"polyline": pts(sup)}],
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "form_diagram": {"generate": {"vertices": V or Vd}},
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 1e-6), **({"patience": int(E("PAT", 30)), "move_form": False} if which == "top" else {})},
     "blocks": {"count": int(E("CNT", cnt)), "thickness": T}
    }
    dump(f'{OUT}/stairs_{which}.json', scene)


def bumps(which):
    V = 260
    A = E("A", 0.3); S = E("S", 0.5); B = E("B", 1.0); H0 = E("H0", 1.0); T = E("T", 0.1)
    bump = lambda cx, cy: f"exp(-((x-({cx:g}))^2 + (y-({cy:g}))^2)/{S*S:g})"
    SHAPE = os.environ.get("SHAPE", "square")
    base = f"{H0:g}*(1 - (x/2)^2)*(1 - (y/2)^2)" if SHAPE == "square" else f"{H0:g}*(1 - (x^2 + y^2)/4)"
    outer = [[-2,-2],[2,-2],[2,2],[-2,2]] if SHAPE == "square" else pts(ellipse(0, 0, 2, 2, 96))
    f = base + f" + {A:g}*(" + " + ".join(bump(sx*B, sy*B) for sx in (1,-1) for sy in (1,-1)) + ")"
    scene = {
     "name": "bumps" if which == "gen" else "fig4-bumps-grid",
     "target": {"function": f},
     "domain": {"outer": outer},
     "supports": [{"boundary": "outer"}],
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 1e-6)},
     "blocks": {"count": int(E("CNT", 42 if which == "gen" else 46)), "thickness": T}
    }
    if which == "gen":
        scene["description"] = ("Paper Table 1 row 4 (Bumps; the target of Fig. 4): a 4 m x 4 m vault, 1 m high, with four round bumps (0.3 m high, radius ~0.5 m) on a smooth dome, supported on the whole boundary; "
            "generated, structurally informed form diagram (paper §4). Compare fig4_bumps_grid.json (same target, regular grid). Paper: |E_U| 418, 49 blocks, d_H 0.02.")
        scene["form_diagram"] = {"generate": {"vertices": V}}
    else:
        n = int(E("NG", 15))
        scene["description"] = ("Paper Fig. 4: the bumps target of bumps.json fitted with a non-optimised form diagram, a regular %d x %d grid; the grid cannot describe the equilibrium of the bumps "
            "and the paper's least-squares fit removes most of them (paper: d_H 0.042). Same target, supports and thickness as bumps.json, about the same number of blocks (50)." % (n, n))
        scene["form_diagram"] = {"grid": {"nx": n, "ny": n}}
    dump(OUT + '/bumps.json' if which == "gen" else OUT + '/fig4_bumps_grid.json', scene)


def tristar():
    V = 255
    Rt = E("RT", 2.5); w = E("W", 0.6); rm = E("RM", 0.9); h = E("H", 1.2); T = E("T", 0.12); M = 40
    def circ3(a, b, c):
        ax, ay = a; bx, by = b; cx, cy = c
        d = 2*(ax*(by-cy) + bx*(cy-ay) + cx*(ay-by))
        ux = ((ax*ax+ay*ay)*(by-cy) + (bx*bx+by*by)*(cy-ay) + (cx*cx+cy*cy)*(ay-by))/d
        uy = ((ax*ax+ay*ay)*(cx-bx) + (bx*bx+by*by)*(ax-cx) + (cx*cx+cy*cy)*(bx-ax))/d
        return (ux, uy), math.hypot(ax-ux, ay-uy)
    outer = []; sups = []
    angs = [math.pi/2 + 2*math.pi*k/3 for k in range(3)]
    for k in range(3):
        a = angs[k]; d = (math.cos(a), math.sin(a)); n = (-d[1], d[0])
        L = (Rt*d[0] - w*n[0], Rt*d[1] - w*n[1]); R = (Rt*d[0] + w*n[0], Rt*d[1] + w*n[1])   # ccw: right end first
        a2 = angs[(k+1) % 3]; d2 = (math.cos(a2), math.sin(a2)); n2 = (-d2[1], d2[0])
        L2 = (Rt*d2[0] - w*n2[0], Rt*d2[1] - w*n2[1])
        am = a + math.pi/3; Mp = (rm*math.cos(am), rm*math.sin(am))
        (ux, uy), r = circ3(R, Mp, L2)
        t0 = math.atan2(R[1]-uy, R[0]-ux); t1 = math.atan2(L2[1]-uy, L2[0]-ux)
        # go the short way through Mp (clockwise about the arc centre, which lies outside)
        dt = t1 - t0
        while dt > 0: dt -= 2*math.pi
        if dt < -math.pi: dt += 2*math.pi
        tm = math.atan2(Mp[1]-uy, Mp[0]-ux)
        outer += [L, R] + [(ux + r*math.cos(t0 + dt*j/M), uy + r*math.sin(t0 + dt*j/M)) for j in range(1, M)]
        sups.append([L, R])
    R2 = Rt*Rt + w*w
    f = f"{h:g}*(1 - (x^2 + y^2)/{R2:g})"
    scene = {
     "name": "tristar",
     "description": ("Paper Table 1 row 5 (Tristar): a three-armed star vault, 1.2 m high, standing on three straight 1.2 m feet at the arm tips (4.3 m apart); "
       "between the feet the boundary is a circular arc curving in to 0.9 m from the centre, unsupported (three open, arched edges). The target is a "
       "paraboloid of revolution cut by the star plan. Paper: |E_U| 444, 358 blocks, d_H 0.02."),
     "target": {"function": f},
     "domain": {"outer": pts(outer)},
     "supports": [{"polyline": pts(s)} for s in sups],
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "form_diagram": {"generate": {"vertices": V}},
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 1e-6)},
     "blocks": {"count": int(E("CNT", 350)), "thickness": T}
    }
    dump(OUT + '/tristar.json', scene)


def double_torus():
    V = 690
    R = E("R", 1.2); a = E("A", 0.6); c = E("C", 1.2); h = E("H", 0.6); T = E("T", 0.06); SM = os.environ.get("SM", "smooth")
    ro = R + a; ri = R - a
    # outer outline: the two outer circles outside each other
    yi = math.sqrt(ro*ro - c*c); ti = math.atan2(yi, c)      # intersection at (0, +-yi), seen from (-c, 0) at angle (pi - ...) etc.
    N = 80
    right = [(c + ro*math.cos(t), ro*math.sin(t)) for t in [-(math.pi - ti) + 2*(math.pi - ti)*k/N for k in range(N + 1)]]
    left = [(-c + ro*math.cos(t), ro*math.sin(t)) for t in [ti + 2*(math.pi - ti)*k/N for k in range(N + 1)]]
    outer = right[:-1] + left[:-1]
    holes = [ellipse(-c, 0, ri, ri, 64), ellipse(c, 0, ri, ri, 64)]
    z = lambda cx: f"{h:g}*(1 - ((sqrt((x-({cx:g}))^2 + y^2) - {R:g})/{a:g})^2)"
    f = f"max({z(-c)}, {z(c)})" if SM == "max" else f"({z(-c)} + {z(c)} + sqrt(({z(-c)} - {z(c)})^2 + {E('EPS',0.02):g}))/2"
    scene = {
     "name": "double-torus",
     "description": ("Paper Table 1 row 6 (Db. torus): the top of a double torus, two tubes of parabolic section (1.2 m span, 0.6 m rise) around centre circles of radius 1.2 m "
       "whose centres are 2.4 m apart, so the plan is two overlapping annuli (6 m x 3.6 m outline with two 1.2 m holes). Supported on all boundaries (outer outline and both holes); "
       "where the tubes meet the target is their upper envelope, rounded (smooth maximum, (a + b + sqrt((a - b)^2 + 0.02))/2) into a valley along x = 0 that rises to the crown at the centre. Paper: |E_U| 1151, 334 blocks, d_H 0.03."),
     "target": {"function": f},
     "domain": {"outer": pts(outer), "holes": [pts(hh) for hh in holes]},
     "supports": [{"boundary": "all"}],
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "form_diagram": {"generate": {"vertices": V}},
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 1e-6)},
     "blocks": {"count": int(E("CNT", 305)), "thickness": T}
    }
    dump(OUT + '/double_torus.json', scene)


def spiral_stairs():
    V = 160
    ri = E("RI", 1.0); ro = E("RO", 2.5); th = math.radians(E("TH", 150)); alpha = math.radians(E("ALPHA", 20)); h = E("H", 0.4); T = E("T", 0.06)
    c = 0.5*(ri + ro)*math.tan(alpha)
    No, Ni = 96, 64
    outer_arc = [(ro*math.cos(-th + 2*th*k/No), ro*math.sin(-th + 2*th*k/No)) for k in range(No + 1)]
    inner_arc = [(ri*math.cos(th - 2*th*k/Ni), ri*math.sin(th - 2*th*k/Ni)) for k in range(Ni + 1)]
    outer = outer_arc + inner_arc
    sup = [inner_arc[-1]] + outer_arc + [inner_arc[0]]
    f = f"{c:.6g}*(atan2(y, x) + {th:.6g}) + {h:g}*(1 - ((sqrt(x^2 + y^2) - {ri:g})/{ro-ri:g})^2)"
    scene = {
     "name": "spiral-stairs",
     "description": ("Paper Fig. 14 (Spiral, Table 1 row 7): a spiral stair vault, a half-parabolic section (0.4 m rise from the outer wall to a horizontal crown at the free inner edge) "
       "swept along a helix with a constant 20 degree climbing angle at mid-width (3.3 m rise over 300 degrees); plan an annular sector, radii 1 m and 2.5 m. Supported only on the outer "
       "edge and on the two end lines; the inner edge is open. Paper: |E_U| 249, 222 blocks, d_H 0.01."),
     "target": {"function": f},
     "domain": {"outer": pts(outer)},
     "supports": [{"polyline": pts(sup)}],
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "form_diagram": {"generate": {"vertices": V}},
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 1e-6)},
     "blocks": {"count": int(E("CNT", 170)), "thickness": T}
    }
    dump(OUT + '/spiral_stairs.json', scene)


def jeronimos():
    V = 600
    h = E("H", 0.8); PL = E("PL", 0); e = E("EPS", 0.2); T = E("T", 0.06)
    n = math.sqrt(1 + e*e) - e
    S = lambda t: f"(sqrt(sin({t})^2 + {e*e:g}) - {e:g})"
    X = "pi*(x+1)/2"; Y = "pi*y/2"
    f = f"{h/2/n:.6g}*({S(X)} + {S(Y)})"
    M = 12
    outer = ([(-3 + 6*k/(3*M), -2) for k in range(3*M)] + [(3, -2 + 4*k/(2*M)) for k in range(2*M)] +
             [(3 - 6*k/(3*M), 2) for k in range(3*M)] + [(-3, 2 - 4*k/(2*M)) for k in range(2*M)])
    scene = {
     "name": "jeronimos",
     "description": ("Paper Fig. 15 (Jeronimos, Table 1 row 8): a section of the hall vault of the Jeronimos monastery, Lisbon: 6 m x 4 m, two rows of three 2 m x 2 m domical bays "
       "(0.8 m crown) separated by transverse arches (0.4 m) that spring from the nodes. Supported on the whole boundary (walls and the cuts through the neighbouring bays, "
       "which carry the arched section of the vault) and on the two central pillars (point supports at (-1, 0) and (1, 0)). The generated form diagram is aligned with the boundary, "
       "so its edges meet the boundary at right angles, as in the paper. Paper: |E_U| 1004, 1164 blocks, d_H 0.02."),
     "target": {"function": f},
     "domain": {"outer": pts(outer)},
     "supports": [{"boundary": "outer"}] + ([{"point": [-1, 0]}, {"point": [1, 0]}] if PL == 0 else
                  [{"polyline": [[px - PL, 0], [px + PL, 0]]} for px in (-1, 1)]),
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "form_diagram": {"generate": {"vertices": V}},
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 1e-6)},
     "blocks": {"count": int(E("CNT", 1150)), "thickness": T}
    }
    dump(OUT + '/jeronimos.json', scene)


def fig8_far():
    V = 300
    kind = os.environ.get("KIND", "mix"); T = E("T", 0.1)
    fs = {"bowl": "0.3 + 0.4*((x/2)^2 + (y/2)^2)",
          "egg": "0.5 + 0.3*sin(pi*x)*sin(pi*y)",
          "mix": f"0.8*(1 - (x/2)^2)*(1 - (y/2)^2) - {E('DIP',0.7):g}*exp(-2*(x^2 + y^2)) + {E('EGG',0.35):g}*sin(pi*x)*sin(pi*y)"}
    scene = {
     "name": "fig8-far",
     "description": ("Paper Fig. 8: a target far from self-supporting, a 4 m x 4 m vault supported on its boundary whose 0.8 m dome is pushed down to a 0.1 m crater at the centre "
       "and rippled by a +-0.35 m egg-crate wave (valleys, bowls and saddles everywhere). The best fit still finds a self-supporting surface, far from the input (large d_H). "
       "patience 50: the default 5 stops after ~20 steps at d_H 0.08."),
     "target": {"function": fs[kind]},
     "domain": {"outer": [[-2,-2],[2,-2],[2,2],[-2,2]]},
     "supports": [{"boundary": "outer"}],
     "material": {"density": 2000, "thickness": T},
     "loads": "surface",
     "form_diagram": {"generate": {"vertices": V}},
     "fit": {"max_angle_deg": E("MA", 1e-8), "beta": 0.01, "max_iterations": 3000, "min_force_density_rel": E("MF", 1e-6), "patience": int(E("PAT", 50))},
     "blocks": {"count": int(E("CNT", 200)), "thickness": T}
    }
    dump(OUT + '/fig8_far.json', scene)


SCENES = {
    "teaser": teaser,
    "stairs_top": lambda: stairs("top"),
    "stairs_bottom": lambda: stairs("bottom"),
    "bumps": lambda: bumps("gen"),
    "tristar": tristar,
    "double_torus": double_torus,
    "spiral_stairs": spiral_stairs,
    "jeronimos": jeronimos,
    "fig8_far": fig8_far,
    "fig4_bumps_grid": lambda: bumps("grid"),
}

if __name__ == "__main__":
    for name in sys.argv[1:] or SCENES:
        SCENES[name]()
        print(f"wrote {OUT}/{name}.json")
