"""``scripts/compare_suites``: two or more suite runs (summary.json of ``make suite``) side by side, run by run.

The suites are labelled (e.g. ``risk=results/suite-A/summary.json closest=results/suite-B/summary.json``,
agv_bt's ``target_policy`` of each) and matched by (scenario, seed): issue 22's "closest against risk on the
same runs". Per run and label: the smallest centre distance of any pair and of two moving robots, the
robot-robot contact events, each moving robot's final distance to its virtual robot, its tracking RMSE and its EKF
position RMSE,
how long before each moving pair came within R each robot had last detected the other (``seen_before_R_s``;
never = not within the BT's memory before), the share of the evaluated time each moving robot spent on
robots / landmarks / searching (agv_bt's actions), and the acceptance checks. A per-label total follows,
counting the acceptance checks (their bounds are evaluation.yaml's, as judged in each run's report) by kind.
"""
import argparse
import json
import math
import sys

from agv_lab.suite import check_kind

# agv_bt's action names (bt/active) -> column of the time-share cell
SHARE_ACTIONS = (("robots", "Look towards Closest Robot"), ("landmarks", "Look towards Landmarks"),
                 ("search", "Look towards Unseen Sector"))


def _num(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def load_labelled(pairs):
    """["label=path", ...] -> [(label, summary dict)]; ValueError on a malformed pair or file."""
    out = []
    for pair in pairs:
        label, sep, path = pair.partition("=")
        if not sep or not label or not path:
            raise ValueError("expected LABEL=PATH/summary.json, got %r" % pair)
        with open(path) as stream:
            summary = json.load(stream)
        if not isinstance(summary, dict) or not isinstance(summary.get("runs"), list):
            raise ValueError("%s is not a suite summary.json (no 'runs' list)" % path)
        out.append((label, summary))
    return out


def run_figures(run):
    """The comparison's figures of one run record (suite.run_record), or None when it did not run."""
    metrics = run.get("metrics")
    if run.get("exit_code") != 0 or not metrics:
        return None
    robots = metrics["robots"]
    moving = sorted(name for name, r in robots.items() if r.get("moving"))
    pair_min = [r.get("min_distance_m") for r in robots.values()]
    moving_min = [d for name in moving for other, d in robots[name].get("min_distance_to_m", {}).items()
                  if other in moving]
    seen = {name: dict(robots[name].get("seen_before_R_s") or {}) for name in moving}
    encounters = [(name, other) for name in moving for other in sorted(seen[name])]
    failing = sorted(n for n, c in run["checks"].items() if not c["ok"])
    return {"min_any_m": min([d for d in pair_min if _num(d)], default=None),
            "min_moving_m": min([d for d in moving_min if _num(d)], default=None),
            "contacts": sum(int(r.get("contacts", 0)) for r in robots.values()) // 2,
            "moving": moving,
            "final_m": [robots[n].get("track_final_m") for n in moving],
            "track_rmse_m": [robots[n].get("track_rmse_m") for n in moving],
            "ekf_rmse_m": [robots[n].get("ekf_rmse_xy_m") for n in moving],
            "seen": [(n, o, seen[n][o]) for n, o in encounters],
            "share": [[(robots[n].get("phase_time_share") or {}).get(action, 0.0) for _, action in SHARE_ACTIONS]
                      for n in moving],
            "checks_passed": len(run["checks"]) - len(failing), "checks": len(run["checks"]), "failing": failing,
            "checks_by_kind": _checks_by_kind(run["checks"])}


def _checks_by_kind(checks):
    """check kind (suite.CHECK_KINDS) -> [passed, total] of one run's acceptance checks."""
    out = {}
    for name, check in checks.items():
        counts = out.setdefault(check_kind(name), [0, 0])
        counts[0] += int(bool(check["ok"]))
        counts[1] += 1
    return out


def _fmt(value, scale=1.0, digits=3):
    return ("%." + str(digits) + "f") % (scale * value) if _num(value) else "-"


def _seen_cell(seen):
    return ", ".join("%s->%s %s" % (n.replace("robot", ""), o.replace("robot", ""),
                                    "**never**" if lead is None else "%.1f s" % lead) for n, o, lead in seen) or "-"


def row(scenario, seed, label, f):
    if f is None:
        return "| %s | %d | %s | did not run | | | | | | | | | |" % (scenario, seed, label)
    return "| %s | %d | %s | %s | %s | %d | %s | %s | %s | %s | %s | %d/%d | %s |" % (
        scenario, seed, label, _fmt(f["min_any_m"]), _fmt(f["min_moving_m"]), f["contacts"],
        " / ".join(_fmt(v, 100.0, 1) for v in f["final_m"]) or "-",
        " / ".join(_fmt(v, 100.0, 1) for v in f["track_rmse_m"]) or "-",
        " / ".join(_fmt(v, 100.0, 1) for v in f["ekf_rmse_m"]) or "-", _seen_cell(f["seen"]),
        " / ".join(", ".join("%.2f" % s for s in share) for share in f["share"]) or "-",
        f["checks_passed"], f["checks"], "; ".join(f["failing"]) or "-")


# the per-label totals' check columns: (heading, check kind of suite.CHECK_KINDS)
TOTAL_KINDS = (("min distance >= r", "min distance"), ("final tracking error", "final tracking error"),
               ("EKF RMSE", "EKF RMSE"), ("saw the other before R", "seen before R"))


def totals(figures):
    """Per-label totals over its runs' figures (None entries: runs that did not run); the bounds are the
    acceptance checks' own (evaluation.yaml through report.md), counted per kind as passed / total."""
    ran = [f for f in figures if f is not None]
    shares = [s for f in ran for s in f["share"]]
    kinds = {}
    for f in ran:
        for kind, (passed, total) in f["checks_by_kind"].items():
            counts = kinds.setdefault(kind, [0, 0])
            counts[0] += passed
            counts[1] += total
    return {"runs": len(figures), "ran": len(ran),
            "passed": sum(1 for f in ran if not f["failing"]),
            "contacts": sum(f["contacts"] for f in ran),
            "runs_with_contact": sum(1 for f in ran if f["contacts"]),
            "min_any_m": min([f["min_any_m"] for f in ran if _num(f["min_any_m"])], default=None),
            "kinds": kinds,
            "share_mean": [sum(s[k] for s in shares) / len(shares) if shares else None
                           for k in range(len(SHARE_ACTIONS))]}


def compare_markdown(labelled):
    """The run-by-run table and the per-label totals of [(label, summary)]."""
    keys = []
    indexed = []
    for label, summary in labelled:
        runs = {(r["scenario"], int(r["seed"])): r for r in summary["runs"]}
        indexed.append((label, runs))
        keys += [k for k in runs if k not in keys]
    keys.sort()
    lines = ["| scenario | seed | policy | min any pair [m] | moving pair [m] | contacts | final error [cm] | "
             "tracking RMSE [cm] | EKF RMSE [cm] | saw the other before R | share robots, landmarks, search | checks | "
             "failing |", "|" + "---|" * 13]
    per_label = {label: [] for label, _ in indexed}
    for scenario, seed in keys:
        for label, runs in indexed:
            if (scenario, seed) not in runs:
                continue
            f = run_figures(runs[(scenario, seed)])
            per_label[label].append(f)
            lines.append(row(scenario, seed, label, f))
    lines += ["", "| policy | runs (ran) | passed every check | contact events (runs) | min any pair [m] | " +
              " | ".join("%s checks passed" % heading for heading, _ in TOTAL_KINDS) +
              " | mean share robots, landmarks, search |", "|" + "---|" * (6 + len(TOTAL_KINDS))]
    for label, _ in indexed:
        t = totals(per_label[label])
        lines.append("| %s | %d (%d) | %d | %d (%d) | %s | %s | %s |" % (
            label, t["runs"], t["ran"], t["passed"], t["contacts"], t["runs_with_contact"], _fmt(t["min_any_m"]),
            " | ".join("%d / %d" % tuple(t["kinds"].get(kind, (0, 0))) for _, kind in TOTAL_KINDS),
            ", ".join(_fmt(s, 1.0, 2) for s in t["share_mean"])))
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description="Suite runs side by side (e.g. target_policy risk vs closest), matched "
                                             "by scenario and seed; markdown on stdout or into --out.")
    ap.add_argument("suites", nargs="+", metavar="LABEL=SUMMARY_JSON")
    ap.add_argument("--out", default=None, help="write the markdown here")
    args = ap.parse_args(argv)
    try:
        labelled = load_labelled(args.suites)
    except (OSError, ValueError) as e:
        print("compare_suites: %s" % e, file=sys.stderr)
        return 2
    text = compare_markdown(labelled)
    if args.out:
        with open(args.out, "w") as stream:
            stream.write(text)
    else:
        sys.stdout.write(text)
    return 0
