"""Metrics of agv_lab.evaluation on synthetic runs whose answers are known by construction."""
import math
import os

import numpy as np
import pytest
from synthetic_run import (EKF_HEADING_OFFSET_RAD, EKF_OFFSET_M, FINAL_LAG_M, SETTLE_S, START_S, expected_min_distance,
                           moving_robot,
                           perception_run, static_robot, two_robot_run)

from agv_lab import evaluation
from agv_lab.evaluation import EvalParams, Frames, PoseSeries

PARAMS = EvalParams(body_radius_m=0.2, sample_dt_s=0.05)


def test_interpolation_wraps_heading_across_pi():
    s = PoseSeries.from_rows([(0.0, 0.0, 0.0, math.pi - 0.1), (1.0, 1.0, 2.0, -math.pi + 0.1)])
    x, y, th = s.at([0.5, 2.0])
    assert x[0] == pytest.approx(0.5) and y[0] == pytest.approx(1.0)
    assert abs(th[0]) == pytest.approx(math.pi)      # through pi, not through 0
    assert math.isnan(x[1])                          # outside the span


def test_from_rows_sorts_and_drops_duplicates_and_nan():
    s = PoseSeries.from_rows([(2.0, 2, 0, 0), (1.0, 1, 0, 0), (1.0, 9, 0, 0), (3.0, float("nan"), 0, 0)])
    assert list(s.t) == [1.0, 2.0] and list(s.x) == [1.0, 2.0]


def test_metrics_of_the_synthetic_run():
    m = evaluation.evaluate(two_robot_run(), PARAMS, real_time_factor=0.8)
    r1 = m["robots"]["robot1"]
    assert m["duration_s"] == pytest.approx(60.0)
    assert m["real_time_factor"] == pytest.approx(0.8)
    assert r1["ekf_rmse_xy_m"] == pytest.approx(math.hypot(*EKF_OFFSET_M), abs=1e-9)
    assert r1["ekf_max_xy_m"] == pytest.approx(math.hypot(*EKF_OFFSET_M), abs=1e-9)
    assert r1["ekf_rmse_theta_deg"] == pytest.approx(math.degrees(EKF_HEADING_OFFSET_RAD), abs=1e-9)
    assert r1["track_final_m"] == pytest.approx(FINAL_LAG_M, abs=1e-9)
    assert r1["track_rmse_m"] == pytest.approx(FINAL_LAG_M, abs=1e-9)
    assert r1["min_distance_m"] == pytest.approx(expected_min_distance(), abs=2e-3)
    assert r1["min_distance_to_m"]["robot4"] == pytest.approx(expected_min_distance(), abs=2e-3)
    assert r1["contacts"] == 0
    assert r1["landmark_detections"] == 3 and r1["robot_detections"] == 2     # the one at t = 1 s is before the start
    assert "landmark_phases" not in r1          # no perception parameters: no phase metrics
    r4 = m["robots"]["robot4"]
    assert r4["moving"] is False and "track_rmse_m" not in r4
    assert r4["ekf_rmse_xy_m"] == pytest.approx(0.0)


def test_contacts_count_entries_below_two_radii():
    d = np.array([1.0, 0.5, 0.39, 0.35, 0.41, 0.38, 0.6])
    assert evaluation.count_contacts(d, 0.4) == 2
    assert evaluation.count_contacts(np.array([0.1, 0.1]), 0.4) == 1
    assert evaluation.count_contacts(np.array([]), 0.4) == 0


def test_a_collision_is_a_contact_and_fails_the_criteria():
    run = two_robot_run()
    truth = run.robots[4].truth
    truth.y[:] = 1.25                   # robot 4 now stands on robot 1's path (0.05 m beside it)
    m = evaluation.evaluate(run, PARAMS)
    assert m["robots"]["robot1"]["contacts"] == 1
    assert m["robots"]["robot1"]["min_distance_m"] == pytest.approx(0.05, abs=1e-6)
    checks = evaluation.check_done_criteria(m, {"ekf_rmse_xy_m": 0.03, "track_final_m": 0.05,
                                                "min_distance_m": 0.45})
    failed = [name for name, ok, _ in checks if not ok]
    assert failed == ["robot1 contacts", "robot1 min distance"]


def test_criteria_catch_large_estimation_error():
    run = two_robot_run()
    run.robots[1].ekf.x[:] += 0.05
    m = evaluation.evaluate(run, PARAMS)
    assert m["robots"]["robot1"]["ekf_rmse_xy_m"] == pytest.approx(0.07, abs=1e-9)
    checks = dict((n, ok) for n, ok, _ in evaluation.check_done_criteria(
        m, {"ekf_rmse_xy_m": 0.03, "track_final_m": 0.05, "min_distance_m": 0.1}))
    assert checks == {"robot1 EKF RMSE": False, "robot1 final tracking error": True, "robot1 contacts": True,
                      "robot1 min distance": True}


def test_static_robot_with_one_truth_sample_stands_still():
    a = PoseSeries.from_rows([(0.0, 0.0, 0.0, 0.0), (10.0, 10.0, 0.0, 0.0)])
    b = PoseSeries.from_rows([(3.0, 5.0, 1.0, 0.0)])
    t, d = evaluation.pairwise_distance(a, b, 0.0, 10.0, 0.5)
    assert len(t) == 21 and np.min(d) == pytest.approx(1.0)


def test_summary_table_has_every_robot():
    rows = evaluation.summary_rows(evaluation.evaluate(two_robot_run(), PARAMS))
    assert [r[0] for r in rows] == ["robot1", "robot4"]
    assert rows[0][2] == "2.0" and rows[0][6] == "3.0" and rows[1][5] == "-"
    text = evaluation.format_table(rows)
    assert text.splitlines()[0].startswith("robot") and len(text.splitlines()) == 4


def test_bad_params_fail_clearly():
    with pytest.raises(ValueError, match="body_radius_m"):
        EvalParams(body_radius_m=float("nan"), sample_dt_s=0.05)


def test_a_run_without_ground_truth_gives_undefined_metrics_not_a_crash():
    run = two_robot_run()
    for robot in run.robots.values():
        robot.truth = PoseSeries.from_rows([])
    m = evaluation.evaluate(run, PARAMS)
    r1 = m["robots"]["robot1"]
    assert math.isnan(r1["ekf_rmse_xy_m"]) and math.isnan(r1["track_final_m"]) and math.isnan(r1["min_distance_m"])
    assert r1["contacts"] == 0 and r1["landmark_detections"] == 3
    checks = evaluation.check_done_criteria(m, {"ekf_rmse_xy_m": 0.03, "track_final_m": 0.05, "min_distance_m": 0.45})
    assert [ok for _, ok, _ in checks] == [False, False, True, False]     # undefined never passes
    assert evaluation.summary_rows(m)[0][2] == "-"


def test_figures_of_a_run_without_ground_truth(tmp_path):
    from agv_lab import figures
    run = two_robot_run()
    for robot in run.robots.values():
        robot.truth = PoseSeries.from_rows([])
    ctx = figures.FigureContext(0.45, 1.0, 0.2, [(1, 0.6, 3.0)], (0.0, 4.0, 0.0, 3.0), 40)
    paths = figures.write_figures(run, ctx, str(tmp_path))
    # one moving robot: a-d, e-k, s, t and the combined figure
    assert sorted(os.path.basename(p) for p in paths) == sorted(
        ["fig8.png"] + ["fig8_%s.png" % c for c in "abcdefghijkst"])


PERCEPTION = evaluation.PerceptionParams("L", "T", "S", SETTLE_S, 10.0)
BOUNDS_7 = {"ekf_rmse_xy_m": 0.03, "track_final_m": 0.05, "min_distance_m": 0.1,
            "landmark_phase_fix_fraction": 0.8, "tracking_target_fraction": 0.8}


def test_bt_phases_merge_repeats_and_end_at_the_window():
    phases = evaluation.bt_phases([(5.0, "T"), (0.0, "L"), (7.0, "T"), (9.0, "L")], 12.0)
    assert [(p.name, p.t0, p.t1) for p in phases] == [("L", 0.0, 5.0), ("T", 5.0, 9.0), ("L", 9.0, 12.0)]
    assert evaluation.bt_phases([], 12.0) == []


def test_perception_metrics_of_a_scripted_run():
    run = perception_run()
    m = evaluation.perception_metrics(run, run.robots[1], PERCEPTION)
    assert (m["landmark_phases"], m["tracking_phases"], m["straight_phases"]) == (3, 2, 1)
    assert m["landmark_phase_frames"] == 435
    assert m["landmark_phase_fix_fraction"] == pytest.approx(425 / 435)
    assert m["tracking_phase_frames"] == 90
    assert m["tracking_target_fraction"] == pytest.approx(70 / 90)
    assert m["tracked_robots"] == [4, 4]        # robot 3 is closer at 5 s but was not seen before
    # window [5, 65]: landmarks 5 + 5 + 35 s, tracking 5 + 5 s, straight 5 s
    assert m["phase_time_share"] == pytest.approx({"L": 45 / 60, "T": 10 / 60, "S": 5 / 60})


def test_the_tracked_robot_without_earlier_sightings():
    run = perception_run(seen_before_start=False)       # recording started late: the robot seen in the phase
    m = evaluation.perception_metrics(run, run.robots[1], PERCEPTION)
    assert m["tracked_robots"] == [4, 4] and m["tracking_target_fraction"] == pytest.approx(70 / 90)
    run = perception_run(blind=True)                    # nothing seen at all: the closest of all
    m = evaluation.perception_metrics(run, run.robots[1], PERCEPTION)
    assert m["tracked_robots"] == [3, 4] and m["tracking_target_fraction"] == pytest.approx(0.0)


def test_the_tracked_robot_when_the_recording_missed_the_first_images():
    """The BT saw robot 4 in images the recording lost (a late subscriber); the recording saw only far robot 2
    before the phase: robot 4, seen in the phase and the closest, is the target, not robot 2."""
    run = perception_run()
    run.robots[2] = static_robot(2, (3.5, 2.8))
    r1 = run.robots[1]
    keep = r1.device_frames.t >= 1.0
    t = r1.device_frames.t[keep]
    kept_ids = [i for i, k in zip(r1.device_frames.ids, keep) if k]
    ids = [frozenset([2]) if tk < START_S else i for tk, i in zip(t, kept_ids)]
    r1.device_frames = Frames(t, ids)
    m = evaluation.perception_metrics(run, r1, PERCEPTION)
    assert m["tracked_robots"] == [4, 4] and m["tracking_target_fraction"] == pytest.approx(70 / 90)


def test_settle_time_drops_the_first_images_of_each_phase():
    run = perception_run()
    m = evaluation.perception_metrics(run, run.robots[1], evaluation.PerceptionParams("L", "T", "S", 0.0, 10.0))
    assert m["landmark_phase_frames"] == 50 + 50 + 350 and m["tracking_phase_frames"] == 100


def test_a_robot_without_phases_gets_undefined_fractions():
    run = perception_run()
    m = evaluation.perception_metrics(run, run.robots[4], PERCEPTION)
    assert (m["landmark_phases"], m["tracking_phases"], m["landmark_phase_frames"]) == (0, 0, 0)
    assert math.isnan(m["landmark_phase_fix_fraction"]) and m["tracked_robots"] == []


def test_issue7_checks_and_table():
    run = perception_run()
    metrics = evaluation.evaluate(run, EvalParams(0.2, 0.05, PERCEPTION))
    checks = {n: ok for n, ok, _ in evaluation.check_done_criteria(metrics, BOUNDS_7)}
    assert checks["robot1 landmark phase fixes"] is True
    assert checks["robot1 tracked robot kept"] is False         # 0.78 < 0.8
    assert checks["robot4 landmark phase fixes"] is False       # no landmark image at all never passes
    assert "robot4 tracked robot kept" not in checks            # robot 4 never tracked
    assert checks["robot1 EKF RMSE"] is True
    rows = evaluation.perception_rows(metrics)
    assert rows[0][:8] == ["robot1", "3", "435", "0.977", "2", "90", "0.778", "4 4"]
    loose = dict(BOUNDS_7, tracking_target_fraction=0.7)
    assert {n: ok for n, ok, _ in evaluation.check_done_criteria(metrics, loose)}["robot1 tracked robot kept"]


def test_perception_params_fail_clearly():
    with pytest.raises(ValueError, match="settle_s"):
        evaluation.PerceptionParams("L", "T", "S", -1.0, 10.0)
    with pytest.raises(ValueError, match="memory_s"):
        evaluation.PerceptionParams("L", "T", "S", 0.5, 0.0)
    with pytest.raises(ValueError, match="tracking"):
        evaluation.PerceptionParams("L", "", "S", 0.5, 10.0)


def test_configured_action_names_are_the_trees():
    from agv_bt import behaviours

    from agv_lab import report
    cfg = report.load_evaluation_config()
    assert (cfg.perception.landmarks, cfg.perception.tracking, cfg.perception.straight) == (
        behaviours.LOOK_LANDMARKS, behaviours.LOOK_CLOSEST_ROBOT, behaviours.LOOK_STRAIGHT)
    assert cfg.perception.memory_s == pytest.approx(10.0)      # agv_bt/config/bt.yaml detection_memory_s
    assert cfg.bounds["landmark_phase_fix_fraction"] == pytest.approx(0.8)


def _head_on_run(seen_by_1, seen_by_2):
    """Robots 1 (y = 1.2, +x from x = 0.47) and 2 (y = 1.6, -x from x = 3.5), 0.05 m/s each, meet; each
    detects the other at the given times (s). Their distance first falls below R = 1 m at
    t = 5 + (3.03 - sqrt(1 - 0.4^2)) / 0.1 = 26.1 s."""
    r1, r2 = moving_robot(1, 1.2), moving_robot(2, 1.6)
    t = r2.truth.t
    x2 = 3.5 - 0.05 * np.clip(t - 5.0, 0.0, 60.0)
    r2.truth = evaluation.PoseSeries(t, x2, r2.truth.y, np.full_like(t, math.pi))
    r1.device_frames = Frames.from_rows([(ts, [2]) for ts in seen_by_1] + [(0.05, [])])
    r2.device_frames = Frames.from_rows([(ts, [1]) for ts in seen_by_2] + [(0.05, [])])
    return evaluation.RunData("head-on", 5.0, 65.0, {1: r1, 2: r2, 4: static_robot()})


def test_who_saw_whom_before_R():
    params = evaluation.EvalParams(0.2, 0.05, encounters=evaluation.EncounterParams(1.0, 6.0))
    m = evaluation.evaluate(_head_on_run([24.0], [10.0]), params)     # robot 2 saw robot 1 too long before
    t_R = 5.0 + (3.03 - math.sqrt(1.0 - 0.4 ** 2)) / 0.1
    assert m["robots"]["robot1"]["seen_before_R_s"]["robot2"] == pytest.approx(t_R - 24.0, abs=0.06)
    assert m["robots"]["robot2"]["seen_before_R_s"] == {"robot1": None}
    assert "seen_before_R_s" not in m["robots"]["robot4"]                 # static robots are not judged
    checks = {name: ok for name, ok, _ in evaluation.check_done_criteria(m, {
        "ekf_rmse_xy_m": 0.03, "track_final_m": 0.05, "min_distance_m": 0.3})}
    assert checks["robot1 saw robot2 before R"] and not checks["robot2 saw robot1 before R"]


def test_most_seen_robot_of_a_phase():
    frames = Frames.from_rows([(0.1, [3]), (0.2, [3, 4]), (0.3, [4]), (0.4, [4]), (0.5, [])])
    assert evaluation.most_seen_robot(frames, range(5)) == 4
    assert evaluation.most_seen_robot(frames, [0, 2]) is None                # a tie
    assert evaluation.most_seen_robot(frames, [4]) is None                   # nobody
    assert evaluation.most_seen_robots(frames, [1]) == {3, 4}                # both in the one image


def test_a_tie_of_two_robots_seen_together_is_no_miss():
    """Risk policy: the target and another robot behind it in every image of a phase (robot 2 of the
    paper scenario tracking robot 1 with static robot 4 in line): the target is one of the two, never
    a robot that was not in view (which made the phase count as 0 hits)."""
    run = perception_run()
    r1 = run.robots[1]
    tracking = [(5.0, 10.0), (25.0, 30.0)]                 # perception_run's tracking phases
    r1.device_frames = Frames(r1.device_frames.t, [frozenset([2, 4]) if any(a <= t < b for a, b in tracking)
                                                   else frozenset([3]) for t in r1.device_frames.t])
    m = evaluation.perception_metrics(run, r1, evaluation.PerceptionParams("L", "T", "S", SETTLE_S, 10.0, "risk"))
    assert m["tracking_target_fraction"] == pytest.approx(1.0)   # not robot 3: seen before, closer, not in view
    assert m["tracked_robots"] == [4, 4]                          # robot 2 has no recorded position


STALL = evaluation.StallParams(window_s=10.0, min_motion_m=0.02, leader_distance_m=0.3)
BOUNDS = {"ekf_rmse_xy_m": 0.03, "track_final_m": 0.05, "min_distance_m": 0.45, "stall_s": 0.0}


def _stopped_for(run, t_stop, duration_s):
    """Robot 1's true robot stands still for duration_s from t_stop (its virtual robot drives on), then
    jumps back onto its path (the synthetic truth lags the leader by FINAL_LAG_M)."""
    truth = run.robots[1].truth
    held = (truth.t >= t_stop) & (truth.t < t_stop + duration_s)
    truth.x[held] = np.interp(t_stop, truth.t, truth.x)
    return run


def test_a_robot_held_while_its_leader_drives_on_is_stalled_for_that_time():
    run = _stopped_for(two_robot_run(), 20.0, 15.0)
    m = evaluation.evaluate(run, EvalParams(0.2, 0.05, stall=STALL))["robots"]["robot1"]
    # windows [t-10, t] ending in [30, 35] s, and those reaching 0.4 s before the stop (the robot drove less than
    # 2 cm at the synthetic 0.05 m/s in them)
    lead_s = STALL.min_motion_m / 0.05
    assert m["stall_s"] == pytest.approx(15.0 + lead_s, abs=0.15)
    (a, b), = m["stall_intervals_s"]
    assert a == pytest.approx(20.0 - lead_s - START_S, abs=0.15) and b == pytest.approx(35.0 - START_S, abs=0.1)
    failed = [name for name, ok, _ in evaluation.check_done_criteria(
        evaluation.evaluate(run, EvalParams(0.2, 0.05, stall=STALL)), BOUNDS) if not ok]
    assert "robot1 stall" in failed


def test_a_short_stop_or_standing_at_the_leader_is_no_stall():
    short = _stopped_for(two_robot_run(), 20.0, 8.0)          # less than the 10 s window
    assert evaluation.evaluate(short, EvalParams(0.2, 0.05, stall=STALL))["robots"]["robot1"]["stall_s"] == 0.0
    run = two_robot_run()                                      # the synthetic robot follows its leader closely
    m = evaluation.evaluate(run, EvalParams(0.2, 0.05, stall=STALL))
    assert m["robots"]["robot1"]["stall_s"] == 0.0 and "stall_s" not in m["robots"]["robot4"]   # static: none
    assert [ok for name, ok, _ in evaluation.check_done_criteria(m, BOUNDS) if name == "robot1 stall"] == [True]


def test_a_lone_robot_has_no_distance_check():
    run = two_robot_run()
    del run.robots[4]
    m = evaluation.evaluate(run, PARAMS)
    names = [name for name, _, _ in evaluation.check_done_criteria(m, BOUNDS)]
    assert "robot1 min distance" not in names and "robot1 contacts" in names


def test_a_leader_still_on_its_way_at_the_end_is_named_in_the_final_error_check():
    t = np.arange(0.0, 20.0, 0.1)
    ended = PoseSeries(t, np.minimum(0.05 * t, 0.5), np.zeros_like(t), np.zeros_like(t))   # stops at 10 s
    moving = PoseSeries(t, 0.05 * t, np.zeros_like(t), np.zeros_like(t))                   # 0.05 m/s to the end
    assert evaluation.leader_final_speed(ended, 1.0) == pytest.approx(0.0)
    assert evaluation.leader_final_speed(moving, 1.0) == pytest.approx(0.05)
    assert math.isnan(evaluation.leader_final_speed(PoseSeries.from_rows([(0.0, 0.0, 0.0, 0.0)]), 1.0))
    with pytest.raises(ValueError):
        evaluation.LeaderEndParams(0.0, 0.002)
    base = {"moving": True, "ekf_rmse_xy_m": 0.001, "track_final_m": 0.08, "contacts": 0}
    bounds = {"ekf_rmse_xy_m": 0.03, "track_final_m": 0.05, "min_distance_m": 0.45}
    for ended_flag, says in ((False, True), (True, False), (None, False)):
        checks = evaluation.check_done_criteria({"robots": {"robot1": dict(base, leader_ended=ended_flag,
                                                                                leader_final_speed_m_s=0.04)}}, bounds)
        text = [c[2] for c in checks if c[0] == "robot1 final tracking error"][0]
        assert ("still moving" in text) == says


def test_a_tracking_phase_is_split_where_the_tree_switched_its_target():
    phase = evaluation.Phase("Look towards Closest Robot", 10.0, 15.0)
    changes = [(2.0, -1), (10.02, 3), (12.0, 7), (15.01, -1)]
    parts = evaluation.target_segments(phase, changes)
    assert [(p.t0, p.t1, rid) for p, rid in parts] == [(10.0, 12.0, 3), (12.0, 15.0, 7)]
    assert evaluation.target_segments(phase, []) == []
    assert evaluation.target_segments(phase, [(1.0, -1)]) == []        # nobody followed: no part
