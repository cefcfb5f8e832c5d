"""Tests of the plausibility rules (agv_common.plausibility, issue 20): each absurd-but-finite case."""
import math

import pytest

from agv_common import config, plausibility as pl


@pytest.fixture(scope="module")
def bounds():
    paths = config.default_paths()
    return pl.bounds_from(config.load_robot(paths["robot"]), config.load_scenario(paths["scenario"]))


def test_bounds_come_from_the_robot_and_the_scenario(bounds):
    robot = config.load_robot(config.default_paths()["robot"])
    assert bounds.platform_range_rad[1] == pytest.approx(math.radians(robot.servo.max_angle_deg)
                                                         + robot.servo.rad_per_step)
    assert bounds.max_v_m_s == pytest.approx(min(robot.drive.max_v_m_s, robot.drive.max_wheel_speed_m_s))
    assert bounds.max_omega_rad_s <= robot.drive.max_omega_rad_s
    assert bounds.max_image_pixels == robot.camera.width_px * robot.camera.height_px


def test_pose_far_outside_the_arena_is_refused(bounds):
    assert pl.position_problem(1e6, -1e6, bounds)[0] == pl.OUTSIDE_ARENA
    assert pl.position_problem(1.0, 1.0, bounds) is None
    x_max = bounds.x_range_m[1]
    assert pl.position_problem(x_max - 0.01, 1.0, bounds) is None
    assert pl.position_problem(x_max + 0.01, 1.0, bounds) is not None


def test_zero_unnormalised_and_tilted_quaternions_are_refused():
    tol = pl.Tolerances()
    assert pl.quaternion_problem(0.0, 0.0, 0.0, 0.0, tol)[0] == pl.BAD_QUATERNION
    assert pl.quaternion_problem(0.0, 0.0, 0.0, 2.0, tol)[0] == pl.BAD_QUATERNION
    assert pl.quaternion_problem(math.sin(0.5), 0.0, 0.0, math.cos(0.5), tol)[0] == pl.BAD_QUATERNION   # 57 deg roll
    assert pl.quaternion_problem(0.0, 0.0, math.sin(1.2), math.cos(1.2), tol) is None
    assert pl.quaternion_problem(float("nan"), 0.0, 0.0, 1.0, tol) is not None


def test_platform_angle_beyond_the_servo_limits_is_refused(bounds):
    assert pl.platform_angle_problem(1e30, bounds)[0] == pl.OUTSIDE_SERVO_RANGE
    assert pl.platform_angle_problem(-4.0, bounds) is not None
    assert pl.platform_angle_problem(math.radians(150.0), bounds) is None
    assert pl.platform_angle_problem(0.0, bounds) is None


def test_stamps_within_and_beyond_each_tolerance():
    tol = pl.Tolerances(future_tolerance_s=0.02, max_age_s=1.0)
    assert pl.stamp_problem(100.01, 100.0, tol) is None
    assert pl.stamp_problem(100.05, 100.0, tol)[0] == pl.STAMP_FUTURE
    assert pl.stamp_problem(1e5 + 100.0, 100.0, tol)[0] == pl.STAMP_FUTURE
    assert pl.stamp_problem(99.5, 100.0, tol) is None
    assert pl.stamp_problem(98.9, 100.0, tol)[0] == pl.STAMP_OLD


def test_commands_are_clamped_to_the_drive_limits(bounds):
    v, w, clamped = pl.clamp_command(3.9, 30.0, bounds)
    assert clamped and v == bounds.max_v_m_s and w == bounds.max_omega_rad_s
    v, w, clamped = pl.clamp_command(-3.9, -30.0, bounds)
    assert clamped and v == -bounds.max_v_m_s and w == -bounds.max_omega_rad_s
    assert pl.clamp_command(0.1, -0.2, bounds) == (0.1, -0.2, False)


def test_oversized_images_and_arrays_are_refused(bounds):
    assert pl.image_problem(4000, 3000, bounds)[0] == pl.TOO_LARGE
    assert pl.image_problem(640, 480, bounds) is None
    assert pl.size_problem(20000, pl.Tolerances().max_array_length, "observations")[0] == pl.TOO_LARGE
    assert pl.size_problem(10, pl.Tolerances().max_array_length, "observations") is None


def test_tolerances_from_a_partial_dict_and_bad_keys():
    assert pl.tolerances_from_dict({"future_tolerance_s": 0.03}).future_tolerance_s == 0.03
    assert pl.tolerances_from_dict(None) == pl.Tolerances()
    with pytest.raises(pl.PlausibilityError, match="future_tolerans_s"):
        pl.tolerances_from_dict({"future_tolerans_s": 0.03})
    with pytest.raises(pl.PlausibilityError, match="max_age_s"):
        pl.tolerances_from_dict({"max_age_s": -1})


def test_rejections_are_counted_by_reason_and_logged_throttled():
    lines, now = [], [0.0]
    r = pl.Rejections(lines.append, lambda: now[0], throttle_s=5.0)
    for _ in range(10):
        assert not r.check("set_pose", (pl.OUTSIDE_ARENA, "far"))
    assert r.check("set_pose", None)
    r.reject("set_pose", pl.BAD_QUATERNION, "zero")
    assert r.counts == {"set_pose/outside_arena": 10, "set_pose/bad_quaternion": 1}
    assert len(lines) == 2
    now[0] = 6.0
    r.reject("set_pose", pl.OUTSIDE_ARENA, "far")
    assert len(lines) == 3 and r.total() == 12


def test_future_hold_keeps_order_and_releases_when_the_clock_passes():
    tol = pl.Tolerances(future_tolerance_s=0.05, future_hold_s=0.25, max_age_s=1.0)
    hold = pl.FutureHold(tol, max_items=3)
    assert hold.offer(10.00, 10.0, "a") == (True, None)            # within the tolerance: now
    assert hold.offer(10.10, 10.0, "b") == (False, None)           # 0.1 s ahead: held
    assert hold.offer(10.04, 10.0, "c") == (True, None)            # before the held one: still now
    assert hold.offer(10.12, 10.0, "d") == (False, None)           # after a held one: held (order)
    assert hold.offer(10.30, 10.0, "e")[1][0] == pl.STAMP_FUTURE   # beyond the hold: refused
    assert hold.offer(8.90, 10.0, "f")[1][0] == pl.STAMP_OLD
    assert hold.due(10.10) == []                                   # the clock has not passed 10.10 yet
    assert hold.due(10.11) == ["b"] and len(hold) == 1
    assert hold.due(10.2) == ["d"] and len(hold) == 0
    for k in range(3):
        hold.offer(10.3 + 0.01 * k, 10.2, k)
    assert hold.offer(10.4, 10.2, "full")[1][0] == pl.TOO_LARGE    # bounded memory


def test_limit_acceleration_keeps_the_curvature_and_the_wheel_limit():
    robot = config.load_robot(config.default_paths()["robot"])
    bounds = pl.bounds_from(robot, None)
    v, w, limited = pl.limit_acceleration(0.25, 1.0, (0.0, 0.0), 0.05, bounds)
    assert limited and w == pytest.approx(4.0 * v)
    half = 0.5 * robot.drive.wheel_separation_m
    assert max(abs(v - w * half), abs(v + w * half)) == pytest.approx(robot.drive.max_wheel_accel_m_s2 * 0.05)
    assert pl.limit_acceleration(0.01, 0.0, (0.0, 0.0), 0.05, bounds) == (0.01, 0.0, False)
    assert pl.limit_acceleration(0.25, 0.0, None, 0.05, bounds) == (0.25, 0.0, False)


def test_pop_publishers_resolves_names_in_the_robots_namespace_and_takes_the_key_out():
    private = {"devices_publishers": ["aruco", "/lab/relay"], "k1": 1.0}
    sources = pl.pop_publishers(private, "devices_publishers", "/robot2/")
    assert sources == {"/robot2/aruco", "/lab/relay"} and private == {"k1": 1.0}
    assert pl.source_problem("/robot2/aruco", sources) is None
    assert pl.source_problem("/fuzz_attack", sources)[0] == pl.WRONG_SOURCE
    assert pl.pop_publishers({}, "devices_publishers", "/robot2/") == frozenset()   # any
    with pytest.raises(ValueError, match="'~devices_publishers'"):
        pl.pop_publishers({"devices_publishers": "aruco"}, "devices_publishers", "/robot2/")
