"""EkfPipeline: initialisation modes, odom dead reckoning, the map->odom->base_link chain, bad input."""
import dataclasses
import math

import numpy as np
import pytest

from agv_common import plausibility
from agv_common.config import load_robot, load_scenario, default_paths
from agv_common.transforms import compose2d, quaternion_from_yaw
from agv_ekf import filter as ekf_filter
from agv_ekf.params import drive_from_robot, load_default_params
from agv_ekf.pipeline import REJECTED_MALFORMED, REJECTED_UNKNOWN_ID, EkfPipeline, LandmarkFix

SCENARIO = load_scenario(default_paths()["scenario"])
ROBOT = load_robot(default_paths()["robot"])
DRIVE = drive_from_robot(ROBOT)
BOUNDS = plausibility.bounds_from(ROBOT, SCENARIO)
START = SCENARIO.robot(1).initial_pose
IDS = [lm.id for lm in SCENARIO.landmarks.items]
COV = (4e-4, 0, 0, 0, 4e-4, 0, 0, 0, 4e-4)
DT = 0.02


def ticks_per_step(v_m_s):
    return int(round(v_m_s * DT / (2 * math.pi * DRIVE.wheel_radius_m) * DRIVE.ticks_per_revolution))


def pipeline(**changes):
    return EkfPipeline(dataclasses.replace(load_default_params(), **changes), DRIVE, START, IDS, BOUNDS)


def feed(p, steps, left_step, right_step, k0=0, left0=0, right0=0):
    for k in range(k0, k0 + steps):
        p.on_ticks(k * DT, left0 + (k - k0) * left_step, right0 + (k - k0) * right_step)


def test_scenario_init_and_straight_drive():
    p = pipeline()
    assert p.output() is None
    step = ticks_per_step(0.1)
    feed(p, 51, step, step)     # 1 s at ~0.1 m/s
    out = p.output()
    distance = 50 * step * 2 * math.pi * DRIVE.wheel_radius_m / DRIVE.ticks_per_revolution
    assert out.t_s == pytest.approx(1.0)
    assert out.odom_pose == pytest.approx((distance, 0.0, 0.0), abs=1e-12)
    assert out.x[0] == pytest.approx(START[0] + distance, abs=1e-4)
    assert out.x[1] == pytest.approx(START[1], abs=1e-9)
    assert out.map_to_odom == pytest.approx(START, abs=1e-4)


def test_chain_equals_fused_pose_after_landmark():
    p = pipeline()
    step = ticks_per_step(0.1)
    feed(p, 26, step, step + 3)   # a gentle left turn
    odom_before = p.output().odom_pose
    fused = p.output().x
    statuses = p.on_landmarks(0.4, [LandmarkFix(2, (fused[0] + 0.05, fused[1] - 0.04, fused[2] + 0.03), COV)], "map")
    assert statuses == [ekf_filter.ACCEPTED]
    out = p.output()
    assert out.odom_pose == odom_before    # odom stays encoder-only
    assert compose2d(out.map_to_odom, out.odom_pose) == pytest.approx(tuple(out.x[:3]), abs=1e-12)
    assert out.x[0] > fused[0] + 0.02     # pulled towards the fix


def test_landmark_init_waits_for_first_fix():
    p = pipeline(init_from="landmark")
    feed(p, 10, 5, 5)
    assert p.output() is None
    assert p.on_landmarks(0.15, [LandmarkFix(1, (2.0, 1.0, 0.5), (1e-4, 0, 0, 0, -1, 0, 0, 0, 1e-4))], "map") == [
        ekf_filter.REJECTED_COVARIANCE]
    assert p.output() is None
    assert p.on_landmarks(0.17, [LandmarkFix(1, (2.0, 1.0, 0.5), COV)], "map") == [ekf_filter.ACCEPTED]
    feed(p, 5, 0, 0, k0=10, left0=45, right0=45)   # standing still
    out = p.output()
    assert out.x[:3] == pytest.approx((2.0, 1.0, 0.5), abs=1e-9)
    assert out.P[0, 0] == pytest.approx(4e-4, rel=0.01)


def test_bad_landmark_messages_counted():
    p = pipeline()
    feed(p, 5, 5, 5)
    fix = LandmarkFix(1, tuple(p.output().x[:3]), COV)
    assert p.on_landmarks(0.05, [fix, fix], "robot1/base_link") == [REJECTED_MALFORMED] * 2
    assert p.on_landmarks(0.05, [LandmarkFix(99, fix.pose, COV)], "map") == [REJECTED_UNKNOWN_ID]
    assert p.on_landmarks(0.05, [LandmarkFix(1, fix.pose, COV[:4])], "map") == [REJECTED_MALFORMED]
    assert p.on_landmarks(0.05, [LandmarkFix(1, (math.nan, 1.0, 0.0), COV)], "map") == [
        ekf_filter.REJECTED_NONFINITE]
    assert p.rejection_count() == 5
    assert p.counters["landmark_rejected_malformed"] == 3


def test_param_covariance_ignores_message():
    p = pipeline(landmark_covariance="param", landmark_std=(0.5, 0.5, 0.5))
    feed(p, 5, 5, 5)
    x = p.output().x
    # the message claims a negative variance, but the param R is used: accepted, and a weak pull
    assert p.on_landmarks(0.06, [LandmarkFix(1, (x[0] + 0.1, x[1], x[2]), (-1, 0, 0, 0, -1, 0, 0, 0, -1))],
                          "map") == [ekf_filter.ACCEPTED]
    assert p.output().x[0] - x[0] == pytest.approx(0.1 * 0.01 / (0.01 + 0.25), rel=0.05)


def test_set_pose_reinitialises_and_rejects_bad_covariance():
    p = pipeline()
    feed(p, 10, 5, 5)
    assert p.on_set_pose(0.0, (1.0, 1.0), quaternion_from_yaw(0.0), np.diag([1e-4, -1e-4, 1e-4])) is not None
    assert p.on_set_pose(0.0, (3.0, 2.0), quaternion_from_yaw(-1.0), np.diag([1e-4, 1e-4, 1e-4])) is None
    out = p.output()
    assert out.x[:3] == pytest.approx((3.0, 2.0, -1.0))
    assert compose2d(out.map_to_odom, out.odom_pose) == pytest.approx((3.0, 2.0, -1.0), abs=1e-12)
    assert p.counters["set_pose_rejected"] == 1 and p.counters["set_pose_accepted"] == 1


def test_tick_glitch_rejected_and_estimate_stays_finite():
    p = pipeline()
    feed(p, 10, 5, 5)
    p.on_ticks(10 * DT, 2 ** 30, 45)   # a wild jump
    p.on_ticks(11 * DT, 50, 50)        # back to normal: a jump again relative to the glitch
    p.on_ticks(12 * DT, 55, 55)
    assert p.counters["ticks_rejected_jump"] == 2
    out = p.output()
    assert np.all(np.isfinite(out.x)) and np.all(np.isfinite(out.P))
    assert out.odom_pose[0] == pytest.approx(10 * 5 * 2 * math.pi * DRIVE.wheel_radius_m / 4096, rel=1e-9)


def test_scenario_init_requires_initial_pose():
    with pytest.raises(ValueError, match="initial_pose"):
        EkfPipeline(load_default_params(), DRIVE, None, IDS)


def test_message_covariance_scaled():
    p1, p4 = pipeline(), pipeline(landmark_covariance_scale=4.0)
    for p in (p1, p4):
        feed(p, 5, 5, 5)
    x, P = p1.output().x, p1.output().P
    fix = [LandmarkFix(1, (x[0] + 0.02, x[1], x[2]), COV)]
    assert p1.on_landmarks(0.06, fix, "map") == p4.on_landmarks(0.06, fix, "map") == [ekf_filter.ACCEPTED]
    pull1, pull4 = p1.output().x[0] - x[0], p4.output().x[0] - x[0]
    assert pull1 == pytest.approx(0.02 * P[0, 0] / (P[0, 0] + 4e-4), rel=0.02)
    assert pull4 == pytest.approx(0.02 * P[0, 0] / (P[0, 0] + 16e-4), rel=0.02)


def test_restart_starts_over():
    p = pipeline()
    feed(p, 20, 10, 10)
    p.on_landmarks(0.2, [LandmarkFix(1, (1.0, 1.0, 0.0), COV)], "map")
    p.restart()
    assert p.output() is None
    feed(p, 3, 10, 10, left0=7, right0=7)   # the counters do not restart with the clock
    out = p.output()
    assert out.t_s == pytest.approx(2 * DT)
    assert out.x[1] == pytest.approx(START[1]) and out.odom_pose[1] == 0.0
    assert p.counters["time_jumps"] == 1 and p.counters["landmark_accepted"] == 0


def test_set_pose_far_outside_the_arena_or_with_a_zero_quaternion_is_refused():
    """Issue 20: (1e6, -1e6) with a zero quaternion was accepted and held the EKF 1000 km away."""
    p = pipeline()
    feed(p, 10, 5, 5)
    before = p.output().x.copy()
    cov = np.diag([1e-4, 1e-4, 1e-4])
    assert "outside_arena" in p.on_set_pose(0.0, (1e6, -1e6), quaternion_from_yaw(0.0), cov)
    assert "bad_quaternion" in p.on_set_pose(0.0, (1.0, 1.0), (0.0, 0.0, 0.0, 0.0), cov)
    assert "bad_quaternion" in p.on_set_pose(0.0, (1.0, 1.0), (0.0, 0.0, 0.0, 3.0), cov)
    assert p.output().x == pytest.approx(before)       # the node keeps what it had
    assert p.counters["set_pose_rejected_outside_arena"] == 1
    assert p.counters["set_pose_rejected_bad_quaternion"] == 2
    # a good pose stamped 1e5 s ahead would reset the filter there and make every later tick too old
    assert "stamp_future" in p.on_set_pose(1e5, (1.0, 1.0), quaternion_from_yaw(0.0), cov, now_s=0.2)
    assert p.output().x == pytest.approx(before)
    assert p.on_set_pose(0.18, (1.0, 1.0), quaternion_from_yaw(0.0), cov, now_s=0.2) is None


def test_ticks_stamped_ahead_of_the_clock_cannot_lock_out_the_real_ones():
    """Issue 20: ticks stamped up to 1 s ahead made every real tick out of order (a 2 Hz stream held the robot)."""
    p = pipeline()
    step = ticks_per_step(0.1)
    accepted = 0
    for k in range(100):
        t = k * DT
        if k % 25 == 5:   # 2 Hz of forged readings 0.5 s ahead of the node's clock
            result = p.on_ticks(t + 0.5, 0, 0, now_s=t)
            assert result.status == "implausible" and "stamp_future" in result.detail
        accepted += p.on_ticks(t, k * step, k * step, now_s=t).status == "ok"
    assert accepted == 99
    assert p.output().t_s == pytest.approx(99 * DT)       # never stamped ahead of the clock
    assert p.counters["ticks_rejected_stamp_future"] == 4
    # within the tolerance: accepted (clock steps between hosts), and older than the age limit: refused
    assert p.on_ticks(100 * DT + 0.01, 100 * step, 100 * step, now_s=100 * DT).status == "ok"
    assert p.on_ticks(101 * DT, 101 * step, 101 * step, now_s=101 * DT + 5.0).status == "implausible"
    assert p.counters["ticks_rejected_stamp_old"] == 1


def test_landmark_messages_oversized_or_future_are_rejected_whole():
    p = pipeline()
    feed(p, 10, 5, 5)
    x = p.output().x
    fix = LandmarkFix(IDS[0], (x[0], x[1], x[2]), COV)
    limit = plausibility.Tolerances().max_array_length
    assert set(p.on_landmarks(0.18, [fix] * (limit + 1), "map", now_s=0.18)) == {"rejected_too_large"}
    assert p.on_landmarks(0.18 + 1e5, [fix], "map", now_s=0.18) == ["rejected_stamp_future"]
    assert p.counters["landmark_rejected_too_large"] == 1 and p.counters["landmark_rejected_stamp_future"] == 1
    assert p.on_landmarks(0.18, [fix], "map", now_s=0.18) == [ekf_filter.ACCEPTED]


def test_wheel_ticks_of_another_publisher_are_refused_and_counted():
    p = EkfPipeline(load_default_params(), DRIVE, START, IDS, BOUNDS, wheel_ticks_sources=("/robot1/hardware",))
    step = ticks_per_step(0.1)
    for k in range(20):
        assert p.on_ticks(k * DT, k * step, k * step, caller="/robot1/hardware").status in ("first", "ok")
        forged = p.on_ticks(k * DT + 0.01, 10 ** 6, 0, caller="/intruder")
        assert forged.status == "implausible" and "wrong_source" in forged.detail
    assert p.counters["ticks_rejected_wrong_source"] == 20
    assert p.counters["ticks_accepted"] == 19
    assert p.output().odom_pose[0] == pytest.approx(19 * step * 2 * math.pi * DRIVE.wheel_radius_m / 4096, rel=1e-9)


def test_a_lagging_clock_delays_ticks_but_loses_none():
    """Under load a node's /clock lags the simulator's stamps (0.06 s measured, beyond the 0.05 s
    tolerance): those readings are held until the clock passes them, none is refused, and the
    output is never stamped ahead of the node's clock."""
    p = pipeline()
    step = ticks_per_step(0.1)
    lag = 0.07
    ok = 0
    for k in range(100):
        now = k * DT - lag
        status = p.on_ticks(k * DT, k * step, k * step, now_s=now).status
        assert status in ("first", "ok", "held")
        ok += status == "ok"
        out = p.output()
        assert out is None or out.t_s <= now + 1e-9
    p.due(100 * DT)   # the clock catches up
    assert p.counters["ticks_accepted"] == 99
    assert p.counters["ticks_rejected_stamp_future"] == 0 and p.counters["ticks_held"] > 90
    assert p.output().odom_pose[0] == pytest.approx(99 * step * 2 * math.pi * DRIVE.wheel_radius_m / 4096, rel=1e-9)


def test_a_forged_reading_within_the_hold_costs_at_most_a_glitch():
    p = pipeline()
    step = ticks_per_step(0.1)
    for k in range(100):
        t = k * DT
        if k % 25 == 5:   # 2 Hz of forged readings 0.11 s ahead: held, then processed at their stamp
            assert p.on_ticks(t + 0.11, 0, 0, now_s=t).status == "held"
        p.on_ticks(t, k * step, k * step, now_s=t)
    assert p.counters["ticks_accepted"] >= 99 - 2 * 4
    assert p.output().t_s <= 99 * DT + 1e-9


def test_fixes_are_servo_confirmed_only_by_the_hardware_feedback_of_a_still_platform():
    p = EkfPipeline(load_default_params(), DRIVE, START, IDS, BOUNDS, joint_states_sources=("/robot1/hardware",))
    for k in range(30):
        assert p.on_joint_state(k * DT, 0.3, now_s=k * DT, caller="/robot1/hardware") is None
    assert p.servo_confirmed(10 * DT)
    assert "outside_servo_range" in p.on_joint_state(30 * DT, 1e30, now_s=30 * DT, caller="/robot1/hardware")
    assert "wrong_source" in p.on_joint_state(30 * DT, 0.3, now_s=30 * DT, caller="/intruder")
    assert not p.servo_confirmed(20 * DT)   # a foreign publisher within the history voids it
    assert p.counters["joint_states_rejected_wrong_source"] == 1
    anyone = pipeline()                     # no known publisher: never confirmed
    for k in range(30):
        anyone.on_joint_state(k * DT, 0.3, now_s=k * DT, caller="/robot1/hardware")
    assert not anyone.servo_confirmed(10 * DT)


def test_landmark_fixes_of_another_publisher_are_refused_whole():
    p = EkfPipeline(load_default_params(), DRIVE, START, IDS, BOUNDS, landmarks_sources=("/robot1/aruco",))
    feed(p, 10, 5, 5)
    x = p.output().x
    fix = LandmarkFix(IDS[0], (x[0], x[1], x[2]), COV)
    assert p.on_landmarks(0.18, [fix, fix], "map", now_s=0.18, caller="/intruder") == ["rejected_wrong_source"] * 2
    assert p.counters["landmark_rejected_wrong_source"] == 1
    assert p.on_landmarks(0.18, [fix], "map", now_s=0.18, caller="/robot1/aruco") == [ekf_filter.ACCEPTED]


def test_retune_keeps_the_state_and_gates_with_the_new_value():
    """dynamic_reconfigure of gate_chi2: the estimate, its covariance and the odometry survive the swap; the
    next fix meets the new gate (the same fix the old gate accepts)."""
    from agv_common.config import load_yaml
    from agv_ekf.params import default_params_path, retune
    step = ticks_per_step(0.1)
    old, new = pipeline(), pipeline()
    feed(old, 26, step, step + 3)
    feed(new, 26, step, step + 3)
    before = new.output()
    params, _, changed = retune(load_yaml(default_params_path()), {"gate_chi2": 0.5})
    assert changed == {"gate_chi2": (16.266, 0.5)} and params == dataclasses.replace(load_default_params(),
                                                                                     gate_chi2=0.5)
    new.retune(params)
    after = new.output()
    assert (after.t_s, after.odom_pose) == (before.t_s, before.odom_pose)
    assert np.array_equal(after.x, before.x) and np.array_equal(after.P, before.P)
    x = before.x
    fix = [LandmarkFix(2, (x[0] + 0.05, x[1] - 0.04, x[2] + 0.03), COV)]
    assert old.on_landmarks(0.4, fix, "map") == [ekf_filter.ACCEPTED]
    assert new.on_landmarks(0.4, fix, "map") == [ekf_filter.REJECTED_GATE]
