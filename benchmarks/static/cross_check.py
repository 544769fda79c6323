#!/usr/bin/env python3
"""Cross-check of the static verdicts on generated blocks (issue 18): for each scene, `masonry
verify` (pipeline to blocks, then the rigid-block LP and the quasi-static contact model) and,
with --bullet, `masonry run` (the same blocks in Bullet). Writes OUT/cross_check.md and .json.

  benchmarks/static/cross_check.py --masonry build/masonry --out /tmp/xc [--bullet [--run-only]] [scene ...]

Scenes are names in scenes/ (default: the paper scenes and the Fig. 4/6/8 scenes) or paths to
scene files (e.g. a generated generality suite). --run-only: one `masonry run` per scene, the
static columns read from its report (run computes the same static verdicts as verify).
"""
import argparse, json, os, subprocess, sys, time

DEFAULT = ["teaser", "stairs_bottom", "stairs_top", "bumps", "spiral_stairs", "tristar", "double_torus",
           "fig4_bumps_grid", "fig6_heuristics", "fig8_far", "dome", "paraboloid"]


def run(cmd):
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p.returncode, time.time() - t0, p.stderr


def collected(folder):
    """(exit code, wall, message) of an earlier run from its report: 0 with static verdicts, 6 when it
    stopped after the fit (no blocks), 3 without a report."""
    path = os.path.join(folder, "report.json")
    if not os.path.exists(path):
        return 3, 0.0, "no report"
    r = json.load(open(path))
    if "static" not in r:
        return 6, 0.0, f"stopped after the fit: status {r.get('status')}, no blocks"
    return 0, 0.0, ""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--masonry", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--bullet", action="store_true", help="also run Bullet (masonry run; minutes per scene)")
    ap.add_argument("--run-only", action="store_true", help="with --bullet: no separate verify, the static columns from run's report")
    ap.add_argument("--collect", action="store_true", help="read OUT/SCENE/{verify,run}/report.json of earlier runs")
    ap.add_argument("scenes", nargs="*")
    a = ap.parse_args()
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    os.makedirs(a.out, exist_ok=True)
    rows = []
    if a.run_only and not a.bullet:
        ap.error("--run-only needs --bullet")
    for s in a.scenes or DEFAULT:
        if s.endswith(".json") and os.path.exists(s):
            scene, s = os.path.abspath(s), os.path.splitext(os.path.basename(s))[0]
        else:
            scene = os.path.join(root, "scenes", s + ".json")
        vdir = os.path.join(a.out, s, "run" if a.run_only else "verify")
        cmd = "run" if a.run_only else "verify"
        code, wall, err = collected(vdir) if a.collect else run([a.masonry, cmd, scene, "--out", vdir, "-q"])
        print(f"[cross_check] {s}: {cmd} exit {code}, {wall:.1f} s", file=sys.stderr)
        row = {"scene": s, "verify_exit": code, "verify_wall_s": wall}
        if code == 0:
            r = json.load(open(os.path.join(vdir, "report.json")))
            st, t = r["static"], r["tessellation"]
            row.update(blocks=r["blocks"], joint_twist_max=t["joint_twist_max"], joint_lean_deg=t["joint_lean_deg"],
                       joint_lean_p95_deg=t.get("joint_lean_p95_deg"), hexagons=t["hexagons"],
                       interior_blocks=t.get("interior_blocks"), interior_hexagons=t.get("interior_hexagons"))
            if "error" in st:
                row["static_error"] = st["error"]
            else:
                lp, c = st["lp"], st["contact"]
                row.update(lp_feasible=lp["feasible"], lp_reversed_feasible=lp["reversed_gravity_feasible"],
                           lp_certifies=lp["certifies"], lp_load_factor=lp["load_factor"], lp_s=lp["time_s"],
                           contact=c["status"], contact_load_factor=c["load_factor"], contact_load_status=c["load_status"],
                           contact_first_moving=c["first_moving_blocks"][:4] if not c["stands"] else [],
                           contact_collapse_blocks=c["collapse_blocks"][:4], contact_max_disp=c["max_displacement_rel"],
                           contact_s=c["time_s"], reversed=st["contact_reversed_gravity"]["status"], sanity=st["sanity"],
                           load_block=st["load_block"], min_friction=st.get("min_friction"),
                           friction_margin_blocks=st.get("friction_margin_blocks", [])[:4])
        else:
            row["error"] = err.strip().splitlines()[-1] if err.strip() else ""
        if a.bullet:
            rdir = os.path.join(a.out, s, "run")
            code, wall, err = collected(rdir) if a.collect or a.run_only else run([a.masonry, "run", scene, "--out", rdir, "-q"])
            print(f"[cross_check] {s}: run exit {code}, {wall:.1f} s", file=sys.stderr)
            if code == 0:
                r = json.load(open(os.path.join(rdir, "report.json")))
                sim = r.get("simulation", {})
                row.update(bullet_stable=r["stable"], bullet_collapse_load=r["collapse_load_factor"],
                           bullet_max_disp=r["max_displacement"], bullet_s=r["time_simulation_s"],
                           startup_push_m=sim.get("startup_push_m"), startup_push_50ms_m=sim.get("startup_push_50ms_m"),
                           compound_blocks=sim.get("compound_blocks"), bullet_load_block=r.get("load_block"))
        rows.append(row)
        json.dump(rows, open(os.path.join(a.out, "cross_check.json"), "w"), indent=1)

    def f(x, p=3):
        return "—" if x is None else (f"{x:.{p}g}" if isinstance(x, float) else str(x))

    def mm(x):
        return "—" if x is None else f"{1e3 * x:.2g}"
    lines = ["| scene | blocks | interior hexagons | lean max / p95 ° | LP feasible | LP, g reversed | contact | contact λ (status) "
             "| contact min μ | first moving | Bullet | Bullet λ | Bullet max disp. / span | start-up push [mm] (50 ms) | compounds "
             "| contact s | Bullet s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    yes = {True: "yes", False: "no"}
    for r in rows:
        if "lp_feasible" not in r:
            lines.append(f"| {r['scene']} | {r.get('blocks', '—')} | | | {r.get('static_error', r.get('error', ''))} |||||||||||||")
            continue
        bullet = "—" if "bullet_stable" not in r else ("stands" if r["bullet_stable"] else "collapses")
        hexa = "—" if r.get("interior_blocks") in (None, 0) else \
            f"{r['interior_hexagons']} / {r['interior_blocks']} ({100 * r['interior_hexagons'] / r['interior_blocks']:.0f} %)"
        lines.append(f"| {r['scene']} | {r['blocks']} | {hexa} | {r['joint_lean_deg']:.1f} / {f(r.get('joint_lean_p95_deg'), 2)} | "
                     f"{yes[r['lp_feasible']]} | {yes[r['lp_reversed_feasible']]} | {r['contact']} | {f(r['contact_load_factor'])} "
                     f"({r['contact_load_status']}) | {f(r.get('min_friction'))} | {r['contact_first_moving']} | {bullet} | "
                     f"{f(r.get('bullet_collapse_load'))} | {f(r.get('bullet_max_disp'), 2)} | {mm(r.get('startup_push_m'))} "
                     f"({mm(r.get('startup_push_50ms_m'))}) | {f(r.get('compound_blocks'))} | {r['contact_s']:.1f} | "
                     f"{f(r.get('bullet_s'), 3)} |")
    open(os.path.join(a.out, "cross_check.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
