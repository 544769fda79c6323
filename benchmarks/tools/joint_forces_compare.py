#!/usr/bin/env python3
"""Joint by joint: Bullet's contact forces against the contact verdict's (issue 18's diagnosis of
a disagreement). Bullet's contact points are summed per pair of bodies (the force on body a:
normal_N along normal_on_b plus friction_N), the contact verdict's per-interface forces
(interfaces.json, key "contact", written by `masonry verify` / `masonry run` on a target scene)
per pair of bodies too, both as the force on the pair's first body (blocks by their parts id,
supports after blocks). Prints a markdown summary: the supports' total vertical reaction in
both (Bullet's sample may be taken before gravity is fully on: its forces are scaled by the
ratio, printed), how Bullet's normal forces compare (ratio quantiles over the joints the
contact verdict loads, the correlation of their logarithms), the joints where they differ most,
and optionally one block's joints side by side. With --svg, a log-log scatter of the normal
forces.

  joint_forces_compare.py INTERFACES.json CONTACTS.json [--time T] [--block ID] [--svg OUT.svg]

CONTACTS.json: `bench_sim_scenes SCENE OUT.json --contacts T,... FILE.json` (a list of samples);
--time picks the sample nearest T (default: the last).
"""
import argparse
import json
import math
import sys


def key_of(body):
    """A body of either file as a sortable key: ("b", id) for a block, ("s", id) for a support."""
    if isinstance(body, dict) and "block" in body:
        return ("b", int(body["block"]))
    if isinstance(body, dict) and "model_block" in body:
        return ("s", int(body["model_block"]))
    return None


def add(d, k, v):
    d[k] = [x + y for x, y in zip(d.get(k, [0.0, 0.0, 0.0]), v)]


def quantile(xs, q):
    xs = sorted(xs)
    if not xs:
        return float("nan")
    i = q * (len(xs) - 1)
    lo = int(math.floor(i))
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (i - lo)


def name(k):
    return f"{'block' if k[0] == 'b' else 'support'} {k[1]}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("interfaces")
    ap.add_argument("contacts")
    ap.add_argument("--time", type=float)
    ap.add_argument("--block", type=int)
    ap.add_argument("--svg")
    a = ap.parse_args()
    inter = json.load(open(a.interfaces))
    if "contact" not in inter:
        sys.exit(f"{a.interfaces}: no 'contact' key (written by masonry verify / run on a target scene since 5de07a4)")
    samples = json.load(open(a.contacts))
    if not samples:
        sys.exit(f"{a.contacts}: no samples")
    s = min(samples, key=lambda x: abs(x["model_time_s"] - a.time)) if a.time is not None else samples[-1]

    # the contact verdict: force on the pair's first body, and the pair's normal (first body's side)
    model, normal = {}, {}
    for f in inter["interfaces"]:
        ka = ("b", int(f["a"]))
        kb = ("b", int(f["b"])) if f["b"] is not None else ("s", int(f["support"]))
        r = f["contact"]["resultant_N"]
        n = f["normal"]  # from b into a
        pair = tuple(sorted((ka, kb)))
        sign = 1.0 if pair[0] == ka else -1.0
        add(model, pair, [sign * x for x in r])
        normal.setdefault(pair, [sign * x for x in n])
    # Bullet: the same per pair
    bullet = {}
    for c in s["contacts"]:
        ka, kb = key_of(c["a"]), key_of(c["b"])
        if ka is None or kb is None or ka == kb:
            continue
        f = [c["normal_N"] * n + t for n, t in zip(c["normal_on_b"], c["friction_N"])]
        pair = tuple(sorted((ka, kb)))
        sign = 1.0 if pair[0] == ka else -1.0
        add(bullet, pair, [sign * x for x in f])

    def up(forces):  # vertical reaction of the supports on the blocks
        tot = 0.0
        for (p, q), f in forces.items():
            if p[0] == "s" and q[0] == "b":
                tot -= f[2]  # force on the support p; the blocks get the opposite
            elif q[0] == "s" and p[0] == "b":
                tot += f[2]
        return tot

    w_model, w_bullet = up(model), up(bullet)
    scale = w_model / w_bullet if w_bullet > 0 else 1.0

    def along(f, n):
        return sum(x * y for x, y in zip(f, n))

    rows = []
    loads = sorted(abs(along(f, normal[p])) for p, f in model.items())
    floor = 0.01 * quantile(loads, 0.5)
    for p, f in model.items():
        n = normal[p]
        nm = along(f, n)
        nb = scale * along(bullet.get(p, [0.0, 0.0, 0.0]), n)
        rows.append((p, nm, nb))
    loaded = [r for r in rows if r[1] > floor]
    ratios = [r[2] / r[1] for r in loaded]
    logs = [(math.log(r[1]), math.log(r[2])) for r in loaded if r[2] > floor]
    corr = float("nan")
    if len(logs) > 2:
        mx = sum(x for x, _ in logs) / len(logs)
        my = sum(y for _, y in logs) / len(logs)
        sxy = sum((x - mx) * (y - my) for x, y in logs)
        sxx = sum((x - mx) ** 2 for x, _ in logs)
        syy = sum((y - my) ** 2 for _, y in logs)
        corr = sxy / math.sqrt(sxx * syy) if sxx > 0 and syy > 0 else float("nan")
    only_bullet = [p for p in bullet if p not in model]
    print(f"Bullet sample: t = {s['model_time_s']:.3f} s ({s['stage']}), {len(s['contacts'])} contact points; "
          f"contact verdict: {inter['contact']['status']} (gravity {inter['contact']['gravity_reached']:g})\n")
    print(f"- supports' vertical reaction: contact verdict {w_model:.1f} N, Bullet {w_bullet:.1f} N "
          f"(Bullet's forces below × {scale:.4f})")
    print(f"- body pairs: {len(model)} in the contact verdict's interfaces, {len(bullet)} touching in Bullet "
          f"({len(only_bullet)} of them not an interface)")
    print(f"- joints the contact verdict loads (N > 1 % of the median, {floor:.3g} N): {len(loaded)}; Bullet / contact "
          f"normal force: p10 {quantile(ratios, 0.1):.3f}, median {quantile(ratios, 0.5):.3f}, p90 {quantile(ratios, 0.9):.3f}; "
          f"below 0.1 on {sum(x < 0.1 for x in ratios)}, above 10 on {sum(x > 10 for x in ratios)}; "
          f"correlation of log forces {corr:.3f} (over the {len(logs)} Bullet loads too)")
    print("\nLargest differences (|N_Bullet − N_contact|):\n")
    print("| joint | contact verdict N [N] | Bullet N [N] | ratio |")
    print("|---|---|---|---|")
    for p, nm, nb in sorted(rows, key=lambda r: -abs(r[2] - r[1]))[:12]:
        print(f"| {name(p[0])} – {name(p[1])} | {nm:.1f} | {nb:.1f} | {nb / nm if nm > floor else float('nan'):.3f} |")
    if a.block is not None:
        kb = ("b", a.block)
        print(f"\nThe joints of block {a.block}:\n")
        print("| joint | contact verdict N [N] | Bullet N [N] | contact shear [N] | Bullet shear [N] |")
        print("|---|---|---|---|---|")
        for p, nm, nb in rows:
            if kb not in p:
                continue
            n = normal[p]
            fm, fb = model[p], [scale * x for x in bullet.get(p, [0.0, 0.0, 0.0])]
            sm = math.sqrt(max(sum(x * x for x in fm) - along(fm, n) ** 2, 0.0))
            sb = math.sqrt(max(sum(x * x for x in fb) - along(fb, n) ** 2, 0.0))
            print(f"| {name(p[0])} – {name(p[1])} | {nm:.1f} | {nb:.1f} | {sm:.1f} | {sb:.1f} |")
    if a.svg:
        write_svg(a.svg, rows, floor, a.block, s["model_time_s"])


def write_svg(path, rows, floor, block, t):
    pts = [(nm, max(nb, floor * 0.1), block is not None and ("b", block) in p) for p, nm, nb in rows if nm > floor]
    if not pts:
        return
    lo = math.log10(min(min(x, y) for x, y, _ in pts))
    hi = math.log10(max(max(x, y) for x, y, _ in pts))
    lo, hi = math.floor(lo), math.ceil(hi)
    W, M = 420, 50

    def sx(v):
        return M + (math.log10(v) - lo) / (hi - lo) * (W - 2 * M)

    def sy(v):
        return W - M - (math.log10(v) - lo) / (hi - lo) * (W - 2 * M)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{W}" font-family="sans-serif" font-size="11">',
           f'<rect width="{W}" height="{W}" fill="white"/>',
           f'<line x1="{sx(10 ** lo)}" y1="{sy(10 ** lo)}" x2="{sx(10 ** hi)}" y2="{sy(10 ** hi)}" stroke="#999" stroke-dasharray="4 3"/>']
    for e in range(lo, hi + 1):
        out.append(f'<text x="{sx(10 ** e)}" y="{W - M + 15}" text-anchor="middle">1e{e}</text>')
        out.append(f'<text x="{M - 5}" y="{sy(10 ** e) + 4}" text-anchor="end">1e{e}</text>')
    for x, y, mine in sorted(pts, key=lambda q: q[2]):
        out.append(f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="{3.5 if mine else 1.6}" fill="{"#d62728" if mine else "#1f77b4"}" fill-opacity="{1 if mine else 0.5}"/>')
    out.append(f'<text x="{W / 2}" y="{W - 12}" text-anchor="middle">contact verdict: joint normal force [N]</text>')
    out.append(f'<text x="14" y="{W / 2}" text-anchor="middle" transform="rotate(-90 14 {W / 2})">Bullet (t = {t:.2f} s) [N]</text>')
    if block is not None:
        out.append(f'<text x="{M}" y="20" fill="#d62728">● joints of block {block}</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
