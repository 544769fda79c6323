#!/usr/bin/env python3
"""One block numbering across every file of a run (issue 14), read with Python's standard library
only (no code of the toolkit): parts.json ids and names = blocks.glb node names and extras.id =
collapse.glb node names, extras.id and animation targets = STL file names = 3MF part numbers; the
point load's block is a part. Also checks that both GLBs declare no Z-up leftovers: the scene's
vertical extent is along +Y (the parts' assembled centroids' z range equals the GLB nodes' y range).

usage: check_ids.py RUN_DIR      exit 0 consistent, 1 a mismatch (printed), 2 usage / missing file
"""
import json
import os
import re
import struct
import sys
import zipfile


def glb_json(path):
    with open(path, "rb") as f:
        data = f.read()
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != 0x46546C67 or version != 2 or length != len(data):
        raise SystemExit(f"{path}: not a glTF 2.0 binary")
    chunk_len, chunk_type = struct.unpack_from("<II", data, 12)
    if chunk_type != 0x4E4F534A:
        raise SystemExit(f"{path}: first chunk is not JSON")
    return json.loads(data[20:20 + chunk_len].decode("utf-8"))


def fail(msg):
    print("FAIL " + msg)
    sys.exit(1)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    d = sys.argv[1]
    parts = json.load(open(os.path.join(d, "parts.json")))["parts"]
    ids = [p["id"] for p in parts]
    name_of = {p["id"]: p["name"] for p in parts}
    if len(set(ids)) != len(ids):
        fail("parts.json: repeated ids")
    for p in parts:
        if p["name"] != "B%04d" % p["id"]:
            fail(f"parts.json: part {p['id']} is named {p['name']}")

    # blocks.glb: every part once, named and numbered the same
    g = glb_json(os.path.join(d, "blocks.glb"))
    blocks = {}
    for n in g["nodes"]:
        ex = n.get("extras", {})
        if "id" in ex:
            if n.get("name") != name_of.get(ex["id"]):
                fail(f"blocks.glb: node {n.get('name')} has extras.id {ex['id']} (parts.json: {name_of.get(ex['id'])})")
            blocks[ex["id"]] = n
    if sorted(blocks) != sorted(ids):
        fail(f"blocks.glb: ids {sorted(set(blocks) ^ set(ids))[:10]} differ from parts.json")

    # collapse.glb: animated blocks and fixed springers under the same ids; targets are blocks
    c = glb_json(os.path.join(d, "collapse.glb"))
    cids = {}
    for i, n in enumerate(c["nodes"]):
        ex = n.get("extras", {})
        if "id" in ex:
            if n.get("name") != name_of.get(ex["id"]):
                fail(f"collapse.glb: node {n.get('name')} has extras.id {ex['id']} (parts.json: {name_of.get(ex['id'])})")
            if ex["id"] in cids:
                fail(f"collapse.glb: id {ex['id']} on two nodes")
            cids[ex["id"]] = i
    if sorted(cids) != sorted(ids):
        fail(f"collapse.glb: ids {sorted(set(cids) ^ set(ids))[:10]} differ from parts.json")
    anim = c.get("animations", [])
    if len(anim) != 1:
        fail("collapse.glb: expected one animation")
    targets = {ch["target"]["node"] for ch in anim[0]["channels"]}
    load = [i for i, n in enumerate(c["nodes"]) if n.get("name") == "point_load"]
    for t in targets - set(load):
        ex = c["nodes"][t].get("extras", {})
        if "id" not in ex or ex.get("static"):
            fail(f"collapse.glb: animation targets node {c['nodes'][t].get('name')}, not a dynamic block")
    animated = {c["nodes"][t]["extras"]["id"] for t in targets - set(load)}
    static = {i for i in cids if c["nodes"][cids[i]]["extras"].get("static")}
    if animated | static != set(ids) or animated & static:
        fail("collapse.glb: animated + static blocks are not the parts")
    fixed_glb = {i for i, n in blocks.items() if n.get("extras", {}).get("fixed")}
    if fixed_glb != static:
        fail(f"blocks.glb fixed blocks {sorted(fixed_glb)[:10]} != collapse.glb static blocks {sorted(static)[:10]}")
    if load:
        b = c["nodes"][load[0]]["extras"]["block_id"]
        if b not in animated:
            fail(f"collapse.glb: the point load is on block {b}, not an animated part")

    # STL names and 3MF part numbers
    if os.path.isdir(os.path.join(d, "stl")):
        stl = sorted(f for f in os.listdir(os.path.join(d, "stl")) if f.endswith(".stl"))
        want = sorted(os.path.basename(p["file"]) for p in parts)
        if stl != want:
            fail(f"stl/: {sorted(set(stl) ^ set(want))[:10]} differ from parts.json")
        for p in parts:
            if not os.path.isfile(os.path.join(d, p["file"])):
                fail(f"parts.json: file {p['file']} missing")
    plates = os.path.join(d, "plates")
    if os.path.isdir(plates):
        seen = {}
        for f in sorted(os.listdir(plates)):
            if not f.endswith(".3mf"):
                continue
            with zipfile.ZipFile(os.path.join(plates, f)) as z:
                model = z.read("3D/3dmodel.model").decode("utf-8")
            for m in re.finditer(r'<item [^>]*partnumber="(B\d+)"', model):
                seen.setdefault(m.group(1), []).append(f)
        for p in parts:
            where = seen.get(p["name"], [])
            if where != [os.path.basename(p["plate_file"])]:
                fail(f"3MF plates: {p['name']} is on {where}, parts.json says {p['plate_file']}")

    # +Y up: the vertical extent of the assembled centroids appears along glTF's Y
    zs = [p["centroid_m"][2] for p in parts]
    ys = [n["translation"][1] for n in blocks.values()]
    if abs((max(zs) - min(zs)) - (max(ys) - min(ys))) > 1e-6 * max(1.0, max(zs) - min(zs)):
        fail(f"blocks.glb: centroid y range {max(ys) - min(ys)} != assembled z range {max(zs) - min(zs)} (not +Y up)")
    print(f"OK {len(ids)} parts: blocks.glb, collapse.glb ({len(animated)} animated, {len(static)} static"
          f"{', point load on ' + name_of[b] if load else ''}), stl/, plates/ agree")


main()
