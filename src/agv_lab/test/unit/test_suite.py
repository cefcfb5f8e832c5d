"""make suite's summary (agv_lab.suite) from run records made in code: the aggregate's worst figures and
the scenario x check table; a run that did not run counts as not passed."""
from agv_lab import suite
from agv_lab.runner import RunResult


def _metrics(min_d, final, rmse, stall, contacts=0):
    return {"robots": {"robot2": {"moving": True, "min_distance_m": min_d, "track_final_m": final,
                                  "ekf_rmse_xy_m": rmse, "stall_s": stall, "contacts": contacts},
                       "robot7": {"moving": False, "min_distance_m": min_d, "ekf_rmse_xy_m": rmse / 2.0,
                                  "contacts": contacts}}}


def _runs():
    good = RunResult("/r/a", 0, _metrics(0.61, 0.01, 0.004, 0.0),
                     [("robot2 stall", True, "0.0 s == 0 s"), ("robot2 min distance", True, "0.610 m >= 0.450 m")])
    bad = RunResult("/r/b", 0, _metrics(0.38, 0.42, 0.02, 12.5, contacts=1),
                    [("robot2 stall", False, "12.5 s == 0 s"), ("robot2 contacts", False, "1 == 0"),
                     ("robot2 min distance", False, "0.380 m >= 0.450 m")])
    dead = RunResult("/r/c", 3)
    return [suite.run_record("crossing_90", 1, good, 100.0), suite.run_record("head_on", 1, bad, 120.0),
            suite.run_record("six_robots", 1, dead, 30.0)]


def test_aggregate_takes_the_worst_over_all_runs():
    a = suite.aggregate(_runs())
    assert (a["runs"], a["runs_passed"], a["runs_failed_to_run"]) == (3, 1, 1)
    assert a["min_pair_distance_m"] == 0.38 and a["track_final_max_m"] == 0.42
    assert a["ekf_rmse_xy_max_m"] == 0.02 and a["stall_s_max"] == 12.5
    assert a["contacts_total"] == 1                      # one pair event, counted by both robots


def test_summary_table_has_a_row_per_run_and_a_cell_per_check_kind():
    runs = _runs()
    text = suite.summary_markdown({"started_utc": "t", "command": "make suite SEEDS=1", "seeds": 1, "runs": runs,
                                   "aggregate": suite.aggregate(runs)})
    rows = [ln for ln in text.splitlines() if ln.startswith("| ") and not ln.startswith("| scenario")]
    assert len(rows) == 3
    head_on = rows[1].split(" | ")
    kinds = list(suite.CHECK_KINDS)
    assert head_on[2 + kinds.index("stall")] == "FAIL: robot2 12.5 s"
    assert head_on[2 + kinds.index("min distance")] == "FAIL: robot2 0.380 m"
    assert head_on[2 + kinds.index("EKF RMSE")] == "-"
    assert "PASS" in rows[0] and "did not run (exit 3)" in rows[2]
    assert suite.check_kind("robot2 saw robot5 before R") == "seen before R"
    assert "make suite SEEDS=1" in text
