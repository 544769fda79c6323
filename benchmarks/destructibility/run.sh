#!/usr/bin/env bash
# The destructibility benchmark (issue 16): suite.json (validation assemblies) and vaults.json (a
# generated vault) through `masonry sweep` (Bullet's screening and reference presets against
# references from independent truth), then the assets a game engine needs to run the same
# benchmark under OUT/assets/: each assembly's recorded GLB (blocks as meshes at their start poses,
# our collapse as an animation to compare with) and the vault's blocks.glb.
# Usage: benchmarks/destructibility/run.sh [MASONRY] [OUT]   (defaults: build/masonry,
#        benchmarks/results/2core-x86_64/destructibility); ~3 min + ~8 min (vaults) on 2 cores.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
masonry="${1:-$root/build/masonry}"
out="${2:-$root/benchmarks/results/2core-x86_64/destructibility}"
rm -rf "$out"
mkdir -p "$out/assets"
for suite in suite vaults; do
  "$masonry" sweep "$here/$suite.json" --out "$out/$suite"
  python3 - "$out/$suite" "$out/assets" <<'PY'
import filecmp, json, os, shutil, sys
out, assets = sys.argv[1], sys.argv[2]
for line in open(os.path.join(out, "results.jsonl")):
    j = json.loads(line)
    if j["params"].get("simulation.preset") != "reference":
        continue
    # assemblies: the recorded collapse.glb (~0.1–1.4 MB); generated vaults: blocks.glb only (their
    # collapse.glb is ~6 MB)
    for name in (("blocks.glb",) if os.path.exists(os.path.join(out, "jobs", str(j["job"]), "blocks.glb")) else ("collapse.glb",)):
        src = os.path.join(out, "jobs", str(j["job"]), name)
        if os.path.exists(src) and not any(filecmp.cmp(src, os.path.join(assets, f), shallow=False) for f in os.listdir(assets)):
            shutil.copy(src, os.path.join(assets, j["scene"] + ("" if name == "collapse.glb" else "-blocks") + ".glb"))
shutil.rmtree(os.path.join(out, "jobs"))  # sequence files, frames, exports: MBs per job
PY
done
ls -la "$out/assets"
