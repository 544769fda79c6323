#!/usr/bin/env python3
"""Bullet's contact forces (bench_sim_scenes --contacts) against the rigid-block LP's interface
forces (interfaces.json of `masonry run` / `verify` on the same scene, full gravity, scaled by
the gravity fraction of each dump): per dump, the share of
loaded contact points at the friction limit, the support reactions against the ramped weight,
Bullet's normal force per block pair over the LP's, and for the chosen blocks every pair's
force, friction use and opening.

  benchmarks/tools/contacts_report.py --lp RUN/interfaces.json --parts RUN/parts.json \\
      --blocks 719,755,767 --ramp 3.4641 DUMP.json [DUMP.json ...] > report.md

--ramp: the gravity ramp in model seconds (smoothstep 0 -> g), for the weight at each dump.
"""
import argparse, collections, json, math, statistics


def name(x):
    if isinstance(x, dict):
        return x["block"] if "block" in x else "S%d(%s)" % (x["support"], x["model_block"])
    return x


def is_block(x):
    return isinstance(x, dict) and "block" in x


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lp", required=True)
    ap.add_argument("--parts", required=True)
    ap.add_argument("--blocks", default="")
    ap.add_argument("--ramp", type=float, required=True)
    ap.add_argument("dumps", nargs="+")
    a = ap.parse_args()
    lp = json.load(open(a.lp))
    parts = {p["id"]: p for p in json.load(open(a.parts))["parts"]}
    weight = sum(p["mass_kg"] for p in parts.values() if not p["supported"]) * 9.81
    lp_pair = collections.defaultdict(float)
    for i in lp["interfaces"]:
        if i["a"] is not None and i["b"] is not None:
            lp_pair[tuple(sorted((i["a"], i["b"])))] += i["normal_N"]
    focus = [int(b) for b in a.blocks.split(",") if b]
    for path in a.dumps:
        print(f"## {path}\n")
        for d in json.load(open(path)):
            t = d["model_time_s"]
            x = min(1.0, t / a.ramp)
            g = x * x * (3 - 2 * x)
            uses, reaction, pair = [], 0.0, collections.defaultdict(float)
            for c in d["contacts"]:
                ft = math.sqrt(sum(v * v for v in c["friction_N"]))
                if c["normal_N"] > 1e-9:
                    uses.append(ft / (c["mu"] * c["normal_N"]))
                if is_block(c["a"]) and is_block(c["b"]):
                    pair[tuple(sorted((c["a"]["block"], c["b"]["block"])))] += c["normal_N"]
                else:
                    f = [c["normal_N"] * n + t_ for n, t_ in zip(c["normal_on_b"], c["friction_N"])]
                    reaction += (1 if is_block(c["a"]) else -1) * f[2]
            uses.sort()
            ratio = sorted(pair[k] / (g * lp_pair[k]) for k in lp_pair if k in pair and lp_pair[k] > 1)
            at_limit = sum(u >= 0.999 for u in uses)
            print(f"### t = {t:.2f} s ({d['stage']}, gravity {g:.3f} g)\n")
            print(f"- {len(d['contacts'])} contact points, {len(uses)} loaded; at the friction limit: {at_limit} "
                  f"({100 * at_limit / max(1, len(uses)):.0f} %); friction use p50 {uses[len(uses) // 2]:.2f}")
            print(f"- support reactions on the blocks (z): {reaction:.1f} N against the ramped weight {weight * g:.1f} N")
            if ratio:
                print(f"- Bullet / (LP × gravity fraction) normal force per block pair ({len(ratio)} pairs in both): median "
                      f"{statistics.median(ratio):.2f}, p10 {ratio[len(ratio) // 10]:.2f}, p90 {ratio[9 * len(ratio) // 10]:.2f}")
            for B in focus:
                rows, total = collections.defaultdict(list), [0.0, 0.0, 0.0]
                for c in d["contacts"]:
                    ca, cb = name(c["a"]), name(c["b"])
                    if B not in (ca, cb):
                        continue
                    sign, other = (1, cb) if ca == B else (-1, ca)
                    f = [sign * (c["normal_N"] * n + t_) for n, t_ in zip(c["normal_on_b"], c["friction_N"])]
                    total = [u + v for u, v in zip(total, f)]
                    ft = math.sqrt(sum(v * v for v in c["friction_N"]))
                    rows[other].append((c["normal_N"], ft / (c["mu"] * c["normal_N"]) if c["normal_N"] > 0 else None, c["distance_m"]))
                w = parts[B]["mass_kg"] * 9.81
                print(f"- block {B} ({w:.1f} N; {w * g:.1f} N now): contacts give {[round(v, 1) for v in total]} N")
                for other, rs in sorted(rows.items(), key=lambda kv: str(kv[0])):
                    use = " ".join("—" if u is None else f"{u:.2f}" for _, u, _ in rs)
                    lpN = lp_pair.get(tuple(sorted((B, other))), None) if isinstance(other, int) else None
                    lps = f", LP × {g:.3f}: {g * lpN:.0f} N" if lpN else ""
                    print(f"  - with {other}: {len(rs)} points, N {sum(r[0] for r in rs):.1f} N{lps}; friction use {use}; "
                          f"gap {min(r[2] for r in rs) * 1e3:.3f} … {max(r[2] for r in rs) * 1e3:.3f} mm")
            print()


if __name__ == "__main__":
    main()
