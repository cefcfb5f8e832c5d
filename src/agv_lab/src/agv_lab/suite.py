"""``make suite`` / ``scripts/run_suite``: every suite scenario (agv_description/config/scenarios/) for SEEDS seeds.

Each run is ``runner.run_scenario`` (check, generated launch, record, evaluate) into
``results/suite-<UTC time>/<scenario>-seed<k>/`` with the simulator's noise seed k (sensor and
placement noise); its console output goes to that folder's ``run.out``, the terminal gets one
progress line per run. Then ``summary.json`` (per run: the metrics of metrics.json, pass/fail per
acceptance check; ``aggregate`` over all runs) and ``summary.md`` (the scenario x check table), both
also copied to ``results/suite/`` (the newest suite run). Failing checks are findings, not errors:
the exit code is 0 when every run ran to its end, 3 when one did not.
"""
import argparse
import contextlib
import datetime
import math
import os
import re
import shutil
import sys
import time

from agv_lab import report, runner

# The acceptance checks by kind: the text after "robotN " in a check's name (evaluation.check_done_criteria).
CHECK_KINDS = ("EKF RMSE", "final tracking error", "contacts", "min distance", "stall", "landmark phase fixes",
               "tracked robot kept", "seen before R")


def check_kind(name):
    kind = name.split(" ", 1)[1] if " " in name else name
    return "seen before R" if kind.startswith("saw ") and kind.endswith(" before R") else kind   # one per pair


def _finite(values):
    return [v for v in values if v is not None and isinstance(v, (int, float)) and math.isfinite(v)]


def aggregate(runs):
    """The suite's aggregate: runs, runs_passed, the worst figures over every run's robots (None: no value)."""
    robots = [m for r in runs if r["metrics"] for m in r["metrics"]["robots"].values()]
    moving = [m for m in robots if m["moving"]]

    def worst(fn, values):
        values = _finite(values)
        return fn(values) if values else None
    return {"runs": len(runs),
            "runs_passed": sum(1 for r in runs if r["passed"]),
            "runs_failed_to_run": sum(1 for r in runs if r["exit_code"] != 0),
            "min_pair_distance_m": worst(min, [m.get("min_distance_m") for m in robots]),
            "track_final_max_m": worst(max, [m.get("track_final_m") for m in moving]),
            "ekf_rmse_xy_max_m": worst(max, [m.get("ekf_rmse_xy_m") for m in robots]),
            # robot-robot contact events: each robot counts its own, so a pair's event is in both robots' counts
            "contacts_total": sum(int(m.get("contacts", 0)) for m in robots) // 2,
            "stall_s_max": worst(max, [m.get("stall_s") for m in moving])}


def run_record(scenario_name, seed, result, wall_s):
    """One run's entry of summary.json."""
    checks = {name: {"ok": bool(ok), "text": text} for name, ok, text in (result.checks or [])}
    return {"scenario": scenario_name, "seed": seed, "folder": result.out, "exit_code": result.code,
            "wall_s": round(wall_s, 1), "passed": result.code == 0 and all(c["ok"] for c in checks.values()),
            "checks": checks, "metrics": result.metrics}


def _cell(run, kind):
    """One cell of the scenario x check table: PASS, FAIL with the failing robots' figures, - (no such check)."""
    if run["exit_code"] != 0:
        return "did not run (exit %d)" % run["exit_code"]
    mine = {name: c for name, c in run["checks"].items() if check_kind(name) == kind}
    if not mine:
        return "-"
    bad = ["%s %s" % (name.split(" ")[0], re.split(r" (?:<=|>=|==) ", c["text"])[0])     # robot and its value
           for name, c in sorted(mine.items()) if not c["ok"]]
    return "PASS" if not bad else "FAIL: " + ", ".join(bad)


def summary_markdown(summary):
    runs = summary["runs"]
    a = summary["aggregate"]
    lines = ["# Scenario suite %s" % summary["started_utc"], "",
             "Command: `%s`; seeds %s; %d runs, %d passed every check." % (
                 summary["command"], summary["seeds"], a["runs"], a["runs_passed"]), "",
             "| scenario | seed | " + " | ".join(CHECK_KINDS) + " | min dist [m] | track final max [m] | "
             "EKF RMSE max [cm] | stall max [s] | wall [s] |",
             "|" + "---|" * (len(CHECK_KINDS) + 7)]
    for run in runs:
        m = run["metrics"] or {"robots": {}}
        robots = list(m["robots"].values())
        moving = [r for r in robots if r["moving"]]

        def fmt(values, fn, scale=1.0, digits=3):
            values = _finite(values)
            return ("%." + str(digits) + "f") % (scale * fn(values)) if values else "-"
        lines.append("| %s | %d | %s | %s | %s | %s | %s | %.0f |" % (
            run["scenario"], run["seed"], " | ".join(_cell(run, k) for k in CHECK_KINDS),
            fmt([r.get("min_distance_m") for r in robots], min), fmt([r.get("track_final_m") for r in moving], max),
            fmt([r.get("ekf_rmse_xy_m") for r in robots], max, 100.0, 1),
            fmt([r.get("stall_s") for r in moving], max, 1.0, 1), run["wall_s"]))
    lines += ["", "Aggregate: " + ", ".join("%s %s" % (k, "-" if v is None else (
        "%.3f" % v if isinstance(v, float) else v)) for k, v in a.items()), ""]
    return "\n".join(lines)


def write_summary(summary, out_dir, latest_dir):
    os.makedirs(latest_dir, exist_ok=True)
    for directory in (out_dir, latest_dir):
        report.write_metrics(summary, os.path.join(directory, "summary.json"))     # NaN -> null, strict JSON
        with open(os.path.join(directory, "summary.md"), "w") as stream:
            stream.write(summary_markdown(summary))


def run_suite(argv=None):
    ap = argparse.ArgumentParser(description="Run every suite scenario (agv_description/config/scenarios/) for "
                                             "SEEDS seeds; summary in results/suite-<time>/summary.json, summary.md.")
    ap.add_argument("--seeds", type=int, default=1, help="seeds 1..SEEDS per scenario (sensor and placement noise)")
    ap.add_argument("--scenarios", nargs="*", default=None, help="names or paths (default: the whole suite)")
    ap.add_argument("--duration", type=float, default=0.0, help="simulated s per run (default: each scenario's)")
    ap.add_argument("--wall-timeout", type=float, default=1200.0, help="stop one run after this many wall s")
    ap.add_argument("--out", default=None, help="results folder (default results/suite-<time>)")
    args = ap.parse_args(argv)
    paths = [runner.scenario_path(s) for s in args.scenarios] if args.scenarios else runner.suite_files()
    checked = [(p,) + runner.check_file(p) for p in paths]
    invalid = [(p, problems) for p, _, problems in checked if problems]
    for path, problems in invalid:
        runner.print_problems(path, problems)
    if invalid:
        return runner.EXIT_INVALID
    started = datetime.datetime.utcnow()
    out = os.path.abspath(args.out or os.path.join(runner.WS_DIR, "results", "suite-%s" % started.strftime(
        "%Y%m%d-%H%M%S")))
    os.makedirs(out, exist_ok=True)
    total = len(checked) * args.seeds
    command = "make suite SEEDS=%d" % args.seeds if not args.scenarios else " ".join(["run_suite"] + sys.argv[1:])
    print("[suite] %d scenarios x %d seed(s) = %d runs into %s" % (len(checked), args.seeds, total, out))
    runs = []
    for k, (path, scenario, _) in enumerate([c for c in checked for _ in range(args.seeds)]):
        seed = k % args.seeds + 1
        folder = os.path.join(out, "%s-seed%d" % (scenario.name, seed))
        os.makedirs(folder, exist_ok=True)
        t0 = time.monotonic()
        with open(os.path.join(folder, "run.out"), "w") as stream, contextlib.redirect_stdout(stream):
            result = runner.run_scenario(scenario, path, args.duration, folder, seed=seed,
                                         wall_timeout_s=args.wall_timeout)
            if result.code == 0:
                runner.print_summary(result.metrics, result.checks)
        runs.append(run_record(scenario.name, seed, result, time.monotonic() - t0))
        checks = runs[-1]["checks"]
        failed = sorted(n for n, c in checks.items() if not c["ok"])
        print("[suite] %d/%d %s seed %d: %s, %.0f s wall%s" % (
            k + 1, total, scenario.name, seed, "run FAILED (exit %d, see %s)" % (result.code, os.path.join(
                folder, "run.out")) if result.code else "%d/%d checks pass" % (len(checks) - len(failed), len(checks)),
            runs[-1]["wall_s"], ("; failing: " + ", ".join(failed)) if failed else ""))
        sys.stdout.flush()
        summary = {"started_utc": started.strftime("%Y-%m-%d %H:%M:%S"), "command": command, "seeds": args.seeds,
                   "runs": runs, "aggregate": aggregate(runs)}
        write_summary(summary, out, os.path.join(runner.WS_DIR, "results", "suite"))   # after every run: partial
    a = summary["aggregate"]
    print("[suite] done: %d/%d runs passed every check; %s" % (a["runs_passed"], a["runs"], os.path.join(
        out, "summary.md")))
    shutil.copy(os.path.join(out, "summary.json"), os.path.join(runner.WS_DIR, "results", "suite", "summary.json"))
    return runner.EXIT_RUN_FAILED if a["runs_failed_to_run"] else 0
