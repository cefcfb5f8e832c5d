"""compare_suites (agv_lab.compare) on suite summaries made in code: runs matched by scenario and seed, the
moving pair's distance, the seen-before-R leads, and the per-policy totals counted from the checks."""
import json

import pytest

from agv_lab import compare


def _robot(moving, min_d, to, contacts=0, final=None, rmse=0.002, seen=None, share=None):
    r = {"moving": moving, "min_distance_m": min_d, "min_distance_to_m": to, "contacts": contacts,
         "ekf_rmse_xy_m": rmse}
    if moving:
        r.update({"track_final_m": final, "seen_before_R_s": seen or {},
                  "phase_time_share": share or {"Look towards Closest Robot": 0.6, "Look towards Landmarks": 0.4}})
    return r


def _run(scenario, seed, robots, checks, code=0):
    return {"scenario": scenario, "seed": seed, "exit_code": code, "metrics": {"robots": robots} if code == 0 else None,
            "checks": {n: {"ok": ok, "text": ""} for n, ok in checks}}


def _suites():
    risk = {"runs": [
        _run("head_on", 1, {"robot1": _robot(True, 0.52, {"robot3": 0.58, "robot4": 0.52}, final=0.01,
                                             seen={"robot3": 0.2}),
                            "robot3": _robot(True, 0.58, {"robot1": 0.58}, final=0.02, seen={"robot1": 0.0}),
                            "robot4": _robot(False, 0.52, {"robot1": 0.52})},
             [("robot1 min distance", True), ("robot1 saw robot3 before R", True),
              ("robot3 saw robot1 before R", True)]),
        _run("six_robots", 1, {}, [], code=3)]}
    closest = {"runs": [
        _run("head_on", 1, {"robot1": _robot(True, 0.40, {"robot3": 0.40}, contacts=2, final=0.3,
                                             seen={"robot3": None}),
                            "robot3": _robot(True, 0.40, {"robot1": 0.40}, contacts=2, final=0.04,
                                             seen={"robot1": 1.5})},
             [("robot1 min distance", False), ("robot1 saw robot3 before R", False),
              ("robot3 saw robot1 before R", True), ("robot1 final tracking error", False)])]}
    return risk, closest


def test_runs_are_matched_and_the_moving_pair_is_apart_from_any_pair():
    risk, closest = _suites()
    text = compare.compare_markdown([("risk", risk), ("closest", closest)])
    rows = [ln for ln in text.splitlines() if ln.startswith("| head_on")]
    assert [r.split(" | ")[2] for r in rows] == ["risk", "closest"]          # same run, side by side
    cells = rows[0].split(" | ")
    assert cells[3] == "0.520" and cells[4] == "0.580"                       # static robot 4 is the closest
    assert "1->3 0.2 s" in rows[0] and "3->1 0.0 s" in rows[0]
    assert "1->3 **never**" in rows[1] and rows[1].split(" | ")[5] == "2"    # a pair event counted once
    assert cells[7] == "- / -" and cells[6] == "1.0 / 2.0"               # no tracking RMSE in these metrics
    assert "| six_robots | 1 | risk | did not run" in text


def test_totals_count_the_runs_own_checks_by_kind():
    risk, closest = _suites()
    text = compare.compare_markdown([("risk", risk), ("closest", closest)])
    totals = {ln.split(" | ")[0][2:]: ln.split(" | ") for ln in text.splitlines()
              if ln.startswith("| risk | ") or ln.startswith("| closest | ")}
    assert totals["risk"][1] == "2 (1)" and totals["risk"][2] == "1"       # one run did not run
    assert totals["closest"][2] == "0" and totals["closest"][3] == "2 (1)"
    heads = [h for h, _ in compare.TOTAL_KINDS]
    assert totals["closest"][5 + heads.index("saw the other before R")] == "1 / 2"
    assert totals["closest"][5 + heads.index("min distance >= r")] == "0 / 1"
    assert totals["risk"][5 + heads.index("saw the other before R")] == "2 / 2"


def test_a_malformed_argument_or_file_is_refused(tmp_path, capsys):
    bad = tmp_path / "x.json"
    bad.write_text(json.dumps({"no": "runs"}))
    assert compare.main(["risk=%s" % bad]) == 2
    assert "not a suite summary.json" in capsys.readouterr().err
    with pytest.raises(ValueError):
        compare.load_labelled(["no-label-here"])
    good = tmp_path / "s.json"
    good.write_text(json.dumps(_suites()[0]))
    out = tmp_path / "t.md"
    assert compare.main(["risk=%s" % good, "--out", str(out)]) == 0
    assert "| head_on | 1 | risk |" in out.read_text()
