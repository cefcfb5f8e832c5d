"""robot_tracker: a constant-velocity Kalman filter per other robot (issue 22)."""
import math

import numpy as np
import pytest

from agv_apf_control.obstacles import tracked_obstacles
from agv_apf_control.robot_tracker import RobotTracker, TrackerParams, compose_covariance, largest_sigma_m

PARAMS = TrackerParams(accel_sigma_m_s2=0.3, max_speed_m_s=0.25, memory_s=6.0, n_sigma=2.0, max_margin_m=1.0,
                       min_sigma_m=0.01)
SMALL = np.eye(2) * 0.02 ** 2


def tracker(static_ids=()):
    return RobotTracker(own_id=1, known_ids=[1, 2, 3, 4], static_ids=static_ids, params=PARAMS)


def test_a_moving_target_is_predicted_along_its_velocity():
    t = tracker()
    for k in range(31):                     # robot 2 drives at +0.1 m/s in x, seen at 10 Hz for 3 s
        assert t.update(2, 1.0 + 0.1 * 0.1 * k, 2.0, SMALL, 0.1 * k) is None
    e = t.estimates(3.0)[2]
    assert e.vx_m_s == pytest.approx(0.1, abs=0.01) and abs(e.vy_m_s) < 0.01
    ahead = t.estimates(5.0)[2]             # 2 s unseen: predicted 0.2 m further on
    assert ahead.x_m == pytest.approx(1.3 + 0.2, abs=0.03)
    assert ahead.age_s == pytest.approx(2.0)


def test_covariance_grows_while_unseen_and_shrinks_when_seen():
    t = tracker()
    for k in range(11):
        t.update(2, 1.0, 2.0, SMALL, 0.1 * k)
    sigmas = [t.estimates(1.0 + dt)[2].sigma_m for dt in (0.0, 1.0, 2.0, 4.0)]
    assert all(b > a for a, b in zip(sigmas, sigmas[1:]))
    margins = [t.estimates(1.0 + dt)[2].margin_m for dt in (0.0, 4.0)]
    assert margins[0] == pytest.approx(2.0 * sigmas[0])
    assert margins[1] > margins[0] + 0.1
    t.update(2, 1.0, 2.0, SMALL, 5.0)
    assert t.estimates(5.0)[2].sigma_m < sigmas[-1] / 3.0


def test_a_new_target_has_the_reachable_set_of_its_unknown_speed():
    t = tracker()
    t.update(2, 1.0, 2.0, SMALL, 0.0)
    e = t.estimates(2.0)[2]
    assert e.sigma_m >= PARAMS.max_speed_m_s * 2.0          # velocity std = max speed: at least max_v x t
    assert t.estimates(5.9)[2].margin_m == PARAMS.max_margin_m   # capped


def test_speed_is_clamped_to_the_robots_limit():
    t = tracker()
    t.update(2, 0.0, 0.0, SMALL, 0.0)
    t.update(2, 1.0, 0.0, SMALL, 0.1)        # a 10 m/s jump (a wrong detection)
    e = t.estimates(0.1)[2]
    assert math.hypot(e.vx_m_s, e.vy_m_s) <= PARAMS.max_speed_m_s + 1e-9


def test_static_targets_neither_move_nor_grow():
    t = tracker(static_ids=[3])
    t.update(3, 2.7, 2.1, SMALL, 0.0)
    t.update(3, 2.72, 2.1, SMALL, 0.5)
    now, later = t.estimates(0.5)[3], t.estimates(5.5)[3]
    assert (later.x_m, later.y_m) == pytest.approx((now.x_m, now.y_m))
    assert later.sigma_m == pytest.approx(now.sigma_m)
    assert (later.vx_m_s, later.vy_m_s) == (0.0, 0.0) and later.static
    assert 3 in t.estimates(600.0)                                  # never forgotten: it cannot have moved


def test_memory_forgets_and_a_new_sighting_restarts():
    t = tracker()
    t.update(2, 1.0, 2.0, SMALL, 0.0)
    assert 2 in t.estimates(6.0) and 2 not in t.estimates(6.1)
    t.update(2, 3.0, 2.0, SMALL, 10.0)     # seen again far away: a new track there, no jump velocity
    e = t.estimates(10.0)[2]
    assert (e.x_m, e.vx_m_s) == pytest.approx((3.0, 0.0), abs=1e-6)


def test_rejections_name_the_reason():
    t = tracker()
    assert "own id" in t.update(1, 0.0, 0.0, SMALL, 1.0)
    assert "unknown" in t.update(7, 0.0, 0.0, SMALL, 1.0)
    assert "non-finite" in t.update(2, math.nan, 0.0, SMALL, 1.0)
    assert "covariance" in t.update(2, 0.0, 0.0, np.full((2, 2), math.nan), 1.0)
    assert "covariance" in t.update(2, 0.0, 0.0, -np.eye(2), 1.0)
    assert t.estimates(1.0) == {}


def test_zero_measurement_covariance_gets_the_floor():
    t = tracker()
    t.update(2, 1.0, 2.0, np.zeros((2, 2)), 0.0)
    assert t.estimates(0.0)[2].sigma_m == pytest.approx(PARAMS.min_sigma_m)


def test_compose_covariance_adds_the_observers_heading_error_across_the_line_of_sight():
    rel = np.eye(2) * 0.01 ** 2
    no_heading = compose_covariance((0.0, 0.0, 0.0), np.zeros((3, 3)), (2.0, 0.0), rel)
    assert no_heading == pytest.approx(rel)
    cov = compose_covariance((0.0, 0.0, 0.0), np.diag([0.0, 0.0, 0.01 ** 2]), (2.0, 0.0), rel)
    assert cov[1, 1] == pytest.approx(0.01 ** 2 + (2.0 * 0.01) ** 2)   # lever arm 2 m x 0.01 rad
    assert cov[0, 0] == pytest.approx(0.01 ** 2)
    turned = compose_covariance((0.0, 0.0, math.pi / 2), np.zeros((3, 3)), (2.0, 0.0), np.diag([0.04, 0.0001]))
    assert turned[1, 1] == pytest.approx(0.04) and turned[0, 0] == pytest.approx(0.0001)   # rotated into map
    assert largest_sigma_m(cov) == pytest.approx(math.sqrt(0.0001 + 0.0004))


def test_tracked_obstacles_grow_r_and_R_by_the_margin():
    t = tracker()
    t.update(2, 1.0, 2.0, SMALL, 0.0)
    est = t.estimates(1.0)
    (o,) = tracked_obstacles(est, 0.45, 1.0)
    assert (o.key, o.x_m, o.y_m) == (2, est[2].x_m, est[2].y_m)
    assert o.r_m == pytest.approx(0.45 + est[2].margin_m) and o.R_m - o.r_m == pytest.approx(0.55)
