#!/usr/bin/env python3
"""`masonry sweep` end to end (issue 16), one case per ctest test:

  same       -j 1, -j 2 and (when built with MPI) mpirun -np 2 give the same results line for line
             after sorting by job id (timings, host and rank removed); the grid is the full product;
             each job's report equals the one `masonry verify`/`simulate` writes when run by hand
             with the same --set values; the LP's verdicts bracket the arch's t/R = 0.1075.
  failures   a bad override value and a job over job_timeout_s are recorded, the sweep completes.
  resume     a sweep stopped by SIGTERM (plus a line cut mid-write) resumes: finished jobs kept
             byte for byte, only the missing ones run; another sweep's folder is refused.
  bad_input  unknown key path, empty list/range, samples ≤ 0, unreadable scene, a folder that holds
             results: exit 3, one line naming the file and the key, no jobs run.
  no_mpi     (a build without MPI) an mpirun launch is refused with exit 2 and a clear message.
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

MASONRY, DATA, WORK, CASE = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
MPIRUN = sys.argv[5] if len(sys.argv) > 5 else ""
REPO = os.path.abspath(os.path.join(DATA, "..", "..", ".."))
ARCH = os.path.join(REPO, "scenes", "arch.json")
TIMING = re.compile(r"wall|^time_(?!step_s$|to_failure_s$)|solve_s$")
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def fresh(name):
    d = os.path.join(WORK, CASE, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(os.path.dirname(d), exist_ok=True)
    return d


def write_sweep(name, body):
    os.makedirs(os.path.join(WORK, CASE), exist_ok=True)
    p = os.path.join(WORK, CASE, name + ".json")
    body.setdefault("scenes", [ARCH])
    with open(p, "w") as f:
        json.dump(body, f)
    return p


def run(args, env=None, **kw):
    e = dict(os.environ)
    e.update(env or {})
    return subprocess.run(args, capture_output=True, text=True, env=e, **kw)


def results(d):
    with open(os.path.join(d, "results.jsonl")) as f:
        return [json.loads(l) for l in f]


def norm(o):
    if isinstance(o, dict):
        return {k: norm(v) for k, v in o.items() if not TIMING.search(k) and k not in ("cpu_s", "host", "rank")}
    if isinstance(o, list):
        return [norm(v) for v in o]
    return o


def sorted_norm(d):
    return [json.dumps(norm(x), sort_keys=True) for x in sorted(results(d), key=lambda x: x["job"])]


def case_same():
    sweep = os.path.join(DATA, "arch_small.json")
    outs = {}
    for label, cmd in [("j1", [MASONRY, "sweep", sweep, "-j", "1", "-q"]), ("j2", [MASONRY, "sweep", sweep, "-j", "2", "-q"])]:
        d = fresh(label)
        r = run(cmd + ["--out", d])
        check(r.returncode == 0, f"{label}: exit {r.returncode}: {r.stderr[-400:]}")
        outs[label] = d
    if MPIRUN:
        d = fresh("mpi2")
        env = {"ASAN_OPTIONS": os.environ.get("ASAN_OPTIONS", "") + ":detect_leaks=0"}  # OpenMPI's own allocations at exit
        r = run([MPIRUN, "--allow-run-as-root", "--oversubscribe", "-np", "2", MASONRY, "sweep", sweep, "--out", d, "-q"], env=env)
        check(r.returncode == 0, f"mpirun -np 2: exit {r.returncode}: {r.stderr[-600:]}")
        outs["mpi2"] = d
        if r.returncode == 0:
            check(sorted({x["rank"] for x in results(d)}) == [0, 1], "mpirun -np 2: both ranks ran jobs")
            info = json.load(open(os.path.join(d, "run.json")))
            check(info["ranks"] == 2 and info["mpi"] is True, "run.json records 2 ranks")
    base = sorted_norm(outs["j1"])
    check(len(base) == 12, f"12 jobs (3 thicknesses × 2 friction × 2 stages), got {len(base)}")
    for label, d in outs.items():
        if os.path.exists(os.path.join(d, "results.jsonl")):
            check(sorted_norm(d) == base, f"{label}: sorted results equal -j 1's")
    lines = sorted(results(outs["j1"]), key=lambda x: x["job"])
    combos = {(x["stage"], x["params"]["assembly.arch.thickness"], x["params"]["simulation.friction"]) for x in lines}
    check(len(combos) == 12, "every (stage, thickness, friction) once")
    check(all(x["status"] == "ok" for x in lines), "all jobs ok")
    # the LP (limit analysis: t/R = 0.1075) stands at 0.12 and 0.15, fails at 0.10
    for x in lines:
        if x["stage"] == "verify:tilt":
            t = x["params"]["assembly.arch.thickness"]
            check(x["report"]["static_equilibrium"] == (t > 0.1075), f"job {x['job']}: LP verdict at t = {t}")
    # each job = the command run by hand
    for x in (lines[1], lines[-1]):
        d = fresh(f"by-hand-{x['job']}")
        cmd = [MASONRY, "verify", ARCH, "--load", "tilt"] if x["stage"] == "verify:tilt" else [MASONRY, "simulate", ARCH, "--protocol", "tilt"]
        for k, v in x["params"].items():
            cmd += ["--set", f"{k}={json.dumps(v)}"]
        r = run(cmd + ["--out", d, "-q"])
        check(r.returncode == 0, f"by hand: {' '.join(cmd)}: exit {r.returncode}")
        if r.returncode == 0:
            by_hand = json.load(open(os.path.join(d, "report.json")))
            check(norm(by_hand) == norm(x["report"]), f"job {x['job']}: report equals the command run by hand")
    for f in ("summary.csv", "summary.md", "plan.json", "run.json", "fragility_assembly.arch.thickness.svg"):
        check(os.path.exists(os.path.join(outs["j1"], f)), f"writes {f}")
    csv = open(os.path.join(outs["j1"], "summary.csv")).read().splitlines()
    check(len(csv) == 13 and csv[0].startswith("job,scene,stage,assembly.arch.thickness,simulation.friction"), "summary.csv: header + 12 rows")
    md = open(os.path.join(outs["j1"], "summary.md")).read()
    check("| arch · verify:tilt | 1 (2) | 0 (2) | 0 (2) |" in md, "summary.md: LP fragility 1, 0, 0 over t = 0.10, 0.12, 0.15")


def case_failures():
    p = write_sweep("failures", {"stages": [{"command": "verify"}], "parameters": {"assembly.arch.thickness": [0.15, -0.1]}})
    d = fresh("out")
    r = run([MASONRY, "sweep", p, "--out", d, "-j", "2"])
    check(r.returncode == 0, f"the sweep completes: exit {r.returncode}: {r.stderr[-400:]}")
    lines = {x["params"]["assembly.arch.thickness"]: x for x in results(d)}
    check(len(lines) == 2, "2 jobs recorded")
    ok, bad = lines.get(0.15), lines.get(-0.1)
    check(ok is not None and ok["status"] == "ok", f"verify at t = 0.15: ok ({ok and ok['status']}: {ok and ok['error']})")
    check(bad is not None and bad["status"] == "failed" and bad["exit_code"] == 3 and "thickness" in bad["error"],
          f"verify at t = -0.1: failed, exit 3, error names the key: {bad and bad['error']}")
    md = open(os.path.join(d, "summary.md")).read()
    check("## Failed jobs" in md, "summary.md lists the failed jobs")
    check(not os.path.exists(os.path.join(d, ".work")), "no job folders left behind")
    # a job over its time limit: Bullet's reference preset needs ~1 s of CPU, the limit is 10 ms
    p = write_sweep("timeout", {"stages": [{"command": "simulate", "protocol": "formwork", "preset": "reference"}],
                                "parameters": {"assembly.arch.thickness": [0.15, 0.16]}, "job_timeout_s": 0.01})
    d = fresh("timeout-out")
    r = run([MASONRY, "sweep", p, "--out", d, "-j", "2"])
    check(r.returncode == 0, f"the sweep with timeouts completes: exit {r.returncode}: {r.stderr[-400:]}")
    lines = results(d)
    check(len(lines) == 2 and all(x["status"] == "timeout" and x["wall_s"] < 5 for x in lines),
          f"both jobs killed at the limit: {[(x['status'], round(x['wall_s'], 2)) for x in lines]}")
    check("timeout" in open(os.path.join(d, "summary.md")).read(), "summary.md lists the timed-out jobs")
    check(not os.path.exists(os.path.join(d, ".work")), "no job folders left behind after a kill")


def case_resume():
    p = write_sweep("resume", {"stages": [{"command": "simulate", "protocol": "formwork"}],
                               "parameters": {"assembly.arch.thickness": {"from": 0.10, "to": 0.15, "step": 0.005}}})
    d = fresh("out")
    proc = subprocess.Popen([MASONRY, "sweep", p, "--out", d, "-j", "1", "-q"], stderr=subprocess.PIPE, text=True)
    res = os.path.join(d, "results.jsonl")
    deadline = time.time() + 300
    while time.time() < deadline:
        if os.path.exists(res) and sum(1 for _ in open(res)) >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    check(proc.returncode != 0 and "--resume" in err, f"SIGTERM: exit {proc.returncode}, says --resume: {err[-300:]}")
    before = open(res).read()
    k = before.count("\n")
    check(3 <= k < 11, f"stopped part way: {k} of 11 jobs")
    with open(res, "a") as f:
        f.write('{"job": 10, "scene": "cut mid-wr')  # a line cut by a kill
    r = run([MASONRY, "sweep", p, "--out", d, "-q"])
    check(r.returncode == 3 and "--resume" in r.stderr, f"without --resume: exit 3 naming --resume ({r.returncode}: {r.stderr.strip()})")
    r = run([MASONRY, "sweep", p, "--out", d, "--resume", "-j", "2", "-q"])
    check(r.returncode == 0, f"--resume: exit {r.returncode}: {r.stderr[-300:]}")
    after = open(res).read()
    check(after.startswith(before), "finished lines kept byte for byte")
    ids = [x["job"] for x in results(d)]
    check(sorted(ids) == list(range(11)), f"every job once: {sorted(ids)}")
    info = json.load(open(os.path.join(d, "run.json")))
    check(info["run"] == 11 - k and info["skipped"] == k, f"resume ran {info['run']} jobs, skipped {info['skipped']} (expected {11 - k}, {k})")
    r = run([MASONRY, "sweep", p, "--out", d, "--resume", "-q"])
    check(r.returncode == 0 and json.load(open(os.path.join(d, "run.json")))["run"] == 0, "resuming a finished sweep runs nothing")
    lines = open(res).read().splitlines(True)
    open(res, "w").write(lines[0] + '{"job": "two"}\n' + "".join(lines[1:]))  # a line edited by hand
    r = run([MASONRY, "sweep", p, "--out", d, "--resume", "-q"])
    check(r.returncode == 3 and "results.jsonl:2: not a sweep results line" in r.stderr,
          f"a corrupted complete line: exit 3 naming results.jsonl:2 ({r.returncode}: {r.stderr.strip()})")
    check(open(res).read().count("\n") == 12, "the corrupted file is left as it was")
    q = write_sweep("other", {"stages": ["verify"], "parameters": {"assembly.arch.thickness": [0.2]}})
    r = run([MASONRY, "sweep", q, "--out", d, "--resume", "-q"])
    check(r.returncode == 3 and "another sweep" in r.stderr, f"another sweep's folder: exit 3 ({r.returncode}: {r.stderr.strip()})")


def case_bad_input():
    cases = [
        ("unknown_key", {"stages": ["verify"], "parameters": {"simulation.frictoin": [0.5]}}, "/parameters/simulation.frictoin"),
        ("unknown_nested", {"stages": ["verify"], "parameters": {"assembly.arch.thicknes": [0.5]}}, "/parameters/assembly.arch.thicknes"),
        ("empty_list", {"stages": ["verify"], "parameters": {"simulation.friction": []}}, "/parameters/simulation.friction"),
        ("empty_range", {"stages": ["verify"], "parameters": {"simulation.friction": {"from": 0.9, "to": 0.5, "step": 0.1}}},
         "/parameters/simulation.friction"),
        ("zero_samples", {"stages": ["verify"], "samples": {"count": 0, "parameters": {"simulation.friction": {"uniform": [0.5, 0.9]}}}},
         "/samples/count"),
        ("no_scene", {"scenes": ["does-not-exist.json"], "stages": ["verify"]}, "/scenes/0"),
        ("bad_stage", {"stages": [{"command": "verify", "protocol": "tilt"}]}, "/stages/0/protocol"),
        ("unknown_top", {"stages": ["verify"], "paramters": {}}, "/paramters"),
    ]
    for name, body, key in cases:
        p = write_sweep(name, body)
        d = fresh(name + "-out")
        r = run([MASONRY, "sweep", p, "--out", d, "-q"])
        lines = [l for l in r.stderr.splitlines() if l.strip()]
        check(r.returncode == 3, f"{name}: exit {r.returncode}, expected 3 ({r.stderr.strip()})")
        check(len(lines) == 1 and p in lines[0] and key in lines[0], f"{name}: one line naming {p} and {key}: {lines}")
        check(not os.path.exists(d), f"{name}: no output folder")
    p = write_sweep("malformed", {})
    open(p, "w").write('{"stages": [')
    r = run([MASONRY, "sweep", p, "--out", fresh("malformed-out"), "-q"])
    check(r.returncode == 3 and len(r.stderr.strip().splitlines()) == 1, f"malformed JSON: exit 3, one line ({r.stderr.strip()})")


def case_no_mpi():
    p = os.path.join(DATA, "arch_small.json")
    d = fresh("out")
    r = run([MASONRY, "sweep", p, "--out", d], env={"OMPI_COMM_WORLD_SIZE": "2"})
    check(r.returncode == 2 and "built without MPI" in r.stderr, f"mpirun launch without MPI: exit 2 ({r.returncode}: {r.stderr.strip()})")
    check(not os.path.exists(d), "no output folder")


{"same": case_same, "failures": case_failures, "resume": case_resume, "bad_input": case_bad_input, "no_mpi": case_no_mpi}[CASE]()
if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print(f"sweep_test {CASE}: all checks passed")
