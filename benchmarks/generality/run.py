#!/usr/bin/env python3
"""Run the generality suite (scenes/generality/generate.py) through `masonry blocks`.

Usage:
    python3 scenes/generality/generate.py --seed 19 --out /tmp/gen19
    python3 benchmarks/generality/run.py --masonry BIN --suite /tmp/gen19 --out OUTDIR \
        [--only NAME[,NAME...]] [-j 1] [--timeout 300] [--set KEY=VALUE ...] [--no-refit]

For every scene of SUITE/index.json it runs `BIN blocks SCENE --out OUTDIR/NAME` (blocks runs
the form diagram and the fit first; after a fit that is not self-supporting it stops with exit 6
and writes the fit's report.json) with a timeout (the process group is killed on expiry), then
reads OUTDIR/NAME/report.json and the stderr log (OUTDIR/logs/NAME.stderr) to tell which stage
was reached:

  form    the "form diagram:" progress line (or a report) exists
  fit     the fit status (report.json, else the "status:" progress line)
  blocks  exit 0 with a block count in the report

A failed run of the toolkit leaves no output folder, so when `blocks` fails after a finished fit
(e.g. "blocks are not valid solids") the fit is re-run alone (`BIN fit SCENE --out
OUTDIR/NAME.fit`) to get its Err and d_H; --no-refit skips that.  --set is passed through to
every run (e.g. --set fit.max_angle_deg=1e-8); the baseline uses none.

A scene passes when
  expect "stand":         status converged or iteration_cap, self_supporting true,
                          Err (max_relative_residual) <= 1e-10, blocks produced, exit 0;
  expect "not_reachable": status not_reachable_in_compression.

Writes OUTDIR/results.jsonl (one object per scene, suite order), OUTDIR/table.md (markdown
table and the failure groups) and OUTDIR/run.json (binary, suite, date), and prints
"N/M pass".  Exit status 0 whatever the outcome (the table is the result).
"""
import argparse
import concurrent.futures
import datetime
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

ERR_LIMIT = 1e-10
PASS_STATUSES = ("converged", "iteration_cap")


def first_error_line(text):
    """The first line of stderr that reports an error (progress and CHOLMOD warnings skipped)."""
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    for l in lines:
        low = l.lower()
        if "warning" in low and "error" not in low:
            continue
        if (low.startswith("error") or " error" in low or "terminate" in low or "what()" in low or
                "assert" in low or "segmentation" in low or "exception" in low or "floating point" in low):
            return l
    return ""


def last_line(text):
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    return lines[-1] if lines else ""


def run_cmd(cmd, log_path, timeout):
    """Runs cmd in its own process group; returns (exit code or None on timeout, stderr, seconds)."""
    t0 = time.monotonic()
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log, start_new_session=True)
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)  # the group of the process started here, by its id
            p.wait()
            rc = None
    dt = time.monotonic() - t0
    with open(log_path, errors="replace") as f:
        return rc, f.read(), dt


def load_report(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def report_warnings(rep):
    """The report's warnings and its form diagram's (the top-level list usually repeats them)."""
    out = []
    for w in ((rep or {}).get("warnings") or []) + (((rep or {}).get("form_diagram") or {}).get("warnings") or []):
        if w not in out:
            out.append(w)
    return out


def run_scene(entry, args):
    name = entry["name"]
    scene = os.path.join(args.suite, entry["file"])
    out = os.path.join(args.out, name)
    logs = os.path.join(args.out, "logs")
    for d in (out, out + ".fit"):
        if os.path.exists(d):
            shutil.rmtree(d)
    sets = []
    for s in args.set:
        sets += ["--set", s]
    cmd = [args.masonry, "blocks", scene, "--out", out] + sets
    rc, err, dt = run_cmd(cmd, os.path.join(logs, name + ".stderr"), args.timeout)
    rep = load_report(os.path.join(out, "report.json"))

    r = {"scene": name, "expect": entry.get("expect", "stand"), "tags": entry.get("tags", {}),
         "command": " ".join(cmd), "exit_code": rc, "timeout": rc is None, "time_s": round(dt, 2)}
    form_done = rep is not None or "] form diagram:" in err
    m = re.search(r"\] status: (\S+) after (\d+) steps", err)
    status = rep.get("status") if rep else (m.group(1) if m else None)
    fit_done = status is not None
    blocks_done = rc == 0 and rep is not None and bool(rep.get("blocks"))
    r["stage_reached"] = "blocks" if blocks_done else "fit" if fit_done else "form" if form_done else "none"
    r["form"] = "ok" if form_done else ("timeout" if rc is None else "fail")
    r["status"] = status
    r["self_supporting"] = rep.get("self_supporting") if rep else None
    r["max_relative_residual"] = rep.get("max_relative_residual") if rep else None
    r["hausdorff"] = rep.get("hausdorff") if rep else None
    r["iterations"] = rep.get("iterations") if rep else (int(m.group(2)) if m else None)
    r["stop_rule"] = rep.get("stop_rule") if rep else None
    r["stopped_after"] = rep.get("stopped_after") if rep else None
    r["blocks"] = rep.get("blocks") if rep else None
    tess = (rep or {}).get("tessellation") or {}
    r["invalid_solids"] = tess.get("invalid_solids")
    mi = re.search(r"(\d+) blocks? (?:is|are) not (?:a )?valid solids?", err)
    if r["invalid_solids"] is None and mi:
        r["invalid_solids"] = int(mi.group(1))
    r["unsupported_edges"] = rep.get("unsupported_edges") if rep else None
    r["warnings"] = report_warnings(rep)
    creases = (((rep or {}).get("form_diagram") or {}).get("heuristics") or {}).get("creases")
    r["creases"] = len(creases) if isinstance(creases, list) else None
    r["error"] = first_error_line(err) or ("" if rc == 0 else last_line(err))
    for prefix in (os.path.abspath(args.out) + os.sep, os.path.abspath(args.suite) + os.sep):
        r["error"] = r["error"].replace(prefix, "")
    r["fit_report_from"] = "blocks" if rep else None

    # blocks failed after a finished fit: the folder is gone, re-run the fit alone for its figures
    if rep is None and fit_done and not args.no_refit and rc is not None:
        frc, ferr, fdt = run_cmd([args.masonry, "fit", scene, "--out", out + ".fit"] + sets,
                                 os.path.join(logs, name + ".fit.stderr"), args.timeout)
        frep = load_report(os.path.join(out + ".fit", "report.json"))
        r["refit_exit_code"], r["refit_time_s"] = frc, round(fdt, 2)
        if frep:
            r["fit_report_from"] = "refit"
            for k in ("self_supporting", "max_relative_residual", "hausdorff", "iterations", "stop_rule",
                      "unsupported_edges"):
                r[k] = frep.get(k)
            r["status"] = frep.get("status", r["status"])
            r["warnings"] = report_warnings(frep)
            c = ((frep.get("form_diagram") or {}).get("heuristics") or {}).get("creases")
            r["creases"] = len(c) if isinstance(c, list) else None

    if r["stage_reached"] == "blocks":
        r["blocks_stage"] = "ok"
    elif fit_done and r["stopped_after"] == "fit":
        r["blocks_stage"] = "skipped"
    elif fit_done:
        r["blocks_stage"] = "fail"
    else:
        r["blocks_stage"] = "-"
    r["pass"], r["failure"] = judge(r)
    return r


def judge(r):
    """(pass, failure kind) - the kind groups the failures in table.md."""
    if r["expect"] == "not_reachable":
        if r["status"] == "not_reachable_in_compression":
            return True, ""
        if r["timeout"]:
            return False, "timeout"
        if r["status"]:
            return False, "impossible scene not detected (status %s)" % r["status"]
        return False, failure_before_status(r)
    if r["timeout"]:
        return False, "timeout (%s stage)" % next_stage(r)
    if r["status"] is None:
        return False, failure_before_status(r)
    if r["status"] not in PASS_STATUSES or r["self_supporting"] is not True:
        return False, "fit: %s%s" % (r["status"], "" if r["self_supporting"] else " (not self-supporting)")
    problems = []
    err = r["max_relative_residual"]
    if err is None or not err <= ERR_LIMIT:
        problems.append("fit: Err above 1e-10")
    if r["blocks_stage"] != "ok":
        problems.append("blocks: " + blocks_error_kind(r["error"], r["exit_code"]))
    if problems:
        return False, " + ".join(problems)
    return True, ""


def next_stage(r):
    return {"none": "form", "form": "fit", "fit": "blocks"}.get(r["stage_reached"], "?")


def failure_before_status(r):
    rc, e = r["exit_code"], r["error"]
    if rc is not None and rc < 0:
        return "crash: signal %d in the %s stage" % (-rc, next_stage(r))
    if rc == 1:
        return "internal error in the %s stage" % next_stage(r)
    if rc == 5:
        return "solver error in the %s stage" % next_stage(r)
    if rc == 3:
        where = re.search(r"json: (/[^:]*)", e)
        return "input rejected, exit 3 (%s)" % (where.group(1) if where else "no JSON path")
    return "exit %s in the %s stage" % (rc, next_stage(r))


def blocks_error_kind(e, rc):
    low = (e or "").lower()
    if "not valid solids" in low or "not a valid solid" in low:
        return "invalid block solids"
    if "height field" in low:
        return "fitted surface not a height field"
    if "no form-diagram vertex" in low:
        return "support lost in the block mesh"
    if "radius of curvature" in low or "thickness" in low:
        return "thickness vs curvature"
    if rc is not None and rc < 0:
        return "crash (signal %d)" % -rc
    if rc == 5:
        return "solver error"
    return "exit %s" % rc


def fmt_num(v, spec):
    return "—" if v is None else format(v, spec)


def write_table(results, path):
    npass = sum(r["pass"] for r in results)
    out = ["| scene | expect | form | fit | blocks | Err | d_H | #blocks | time [s] | outcome |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        fit = r["status"] or ("fail" if r["form"] == "ok" else "—")
        if r["status"] and r["self_supporting"] is False and r["status"] in PASS_STATUSES:
            fit += " (not s.-s.)"
        blocks = r["blocks_stage"]
        if r["invalid_solids"]:
            blocks += " (%d invalid)" % r["invalid_solids"]
        outcome = "pass" if r["pass"] else "FAIL: " + r["failure"]
        out.append("| `%s` | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["scene"], r["expect"], r["form"], fit, blocks, fmt_num(r["max_relative_residual"], ".1e"),
            fmt_num(r["hausdorff"], ".4f"), fmt_num(r["blocks"], "d"),
            ("timeout" if r["timeout"] else "%.1f" % r["time_s"]), outcome))
    out.append("")
    out.append("**%d/%d pass.** Err and d_H of a scene whose `blocks` failed after the fit come from a "
               "re-run of `masonry fit` (column values marked in results.jsonl as `fit_report_from: refit`)."
               % (npass, len(results)))
    groups = {}
    for r in results:
        if not r["pass"]:
            groups.setdefault(r["failure"], []).append(r)
    if groups:
        out += ["", "### Failures by kind", ""]
        for kind in sorted(groups, key=lambda k: (-len(groups[k]), k)):
            out.append("- **%s** (%d): %s" % (kind, len(groups[kind]), ", ".join("`%s`" % r["scene"] for r in groups[kind])))
        out += ["", "### First stderr error line of each failing scene", ""]
        for r in results:
            if not r["pass"] and r["error"]:
                out.append("- `%s` (exit %s): %s" % (r["scene"], r["exit_code"], r["error"].replace("|", "\\|")))
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")
    return npass


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def main():
    ap = argparse.ArgumentParser(description="Run the generality suite through masonry blocks.")
    ap.add_argument("--masonry", default=os.environ.get("MASONRY"), help="the masonry binary (default $MASONRY)")
    ap.add_argument("--suite", required=True, help="folder written by scenes/generality/generate.py")
    ap.add_argument("--out", required=True)
    ap.add_argument("--only", action="append", default=[], help="scene name(s), comma separated, repeatable")
    ap.add_argument("-j", "--jobs", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per run (default 300)")
    ap.add_argument("--set", action="append", default=[], help="KEY=VALUE passed to masonry --set (repeatable)")
    ap.add_argument("--no-refit", action="store_true", help="do not re-run the fit after a failed blocks stage")
    ap.add_argument("--require-pass", action="store_true", help="exit 1 unless every scene run passes (for ctest)")
    args = ap.parse_args()
    if not args.masonry:
        ap.error("--masonry (or $MASONRY) is required")
    args.masonry = os.path.abspath(args.masonry)
    args.suite, args.out = os.path.abspath(args.suite), os.path.abspath(args.out)
    with open(os.path.join(args.suite, "index.json")) as f:
        index = json.load(f)
    entries = index["scenes"]
    only = {n for o in args.only for n in o.split(",") if n}
    if only:
        unknown = only - {e["name"] for e in entries}
        if unknown:
            ap.error("unknown scene(s): " + ", ".join(sorted(unknown)))
        entries = [e for e in entries if e["name"] in only]
    os.makedirs(os.path.join(args.out, "logs"), exist_ok=True)
    ver = subprocess.run([args.masonry, "--version"], capture_output=True, text=True).stdout.strip()
    meta = {"masonry": args.masonry, "masonry_sha256": sha256(args.masonry), "masonry_version": ver,
            "suite": os.path.abspath(args.suite), "suite_seed": index.get("seed"),
            "suite_index_sha256": sha256(os.path.join(args.suite, "index.json")),
            "date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
            "jobs": args.jobs, "timeout_s": args.timeout, "set": args.set, "cpus": os.cpu_count()}
    with open(os.path.join(args.out, "run.json"), "w") as f:
        f.write(json.dumps(meta, indent=2) + "\n")

    lock = threading.Lock()
    done = {}
    partial = open(os.path.join(args.out, "results.partial.jsonl"), "w")

    def one(e):
        r = run_scene(e, args)
        with lock:
            done[e["name"]] = r
            partial.write(json.dumps(r) + "\n")
            partial.flush()
            print("[%d/%d] %-38s %-5s %s" % (len(done), len(entries), e["name"], "pass" if r["pass"] else "FAIL",
                                             r["failure"] or ""), file=sys.stderr, flush=True)
        return r

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
        list(ex.map(one, entries))
    partial.close()
    results = [done[e["name"]] for e in entries]
    with open(os.path.join(args.out, "results.jsonl"), "w") as f:
        for r in results:
            f.write(json.dumps(r) + "\n")
    os.remove(os.path.join(args.out, "results.partial.jsonl"))
    npass = write_table(results, os.path.join(args.out, "table.md"))
    print("%d/%d pass" % (npass, len(results)))
    if args.require_pass and npass != len(results):
        sys.exit(1)


if __name__ == "__main__":
    main()
