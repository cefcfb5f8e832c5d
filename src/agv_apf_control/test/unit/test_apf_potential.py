"""APF of Eqs. 50-52 and 56: values, analytic gradient against finite differences, saturation."""
import math

import numpy as np
import pytest

from agv_apf_control.potential import (Obstacle, bump, gradient, potential, potential_slope,
                                       potential_slope_saturated, total_gradient)

r, R = 0.45, 1.0


def test_bump_values_and_limits():
    assert bump(0.7, r, R) == pytest.approx(math.exp(-0.25 / 0.3))       # 0.434598
    assert bump(0.7, r, R) == pytest.approx(0.434598, abs=1e-6)
    assert bump(r, r, R) == 1.0
    assert bump(R - 1e-6, r, R) < 1e-12
    assert bump(0.3, r, R) == 0.0 and bump(R, r, R) == 0.0 and bump(2.0, r, R) == 0.0
    values = [bump(x, r, R) for x in np.linspace(r, R - 1e-3, 200)]
    assert all(a > b for a, b in zip(values, values[1:]))                 # strictly decreasing


def test_potential_values():
    # V = B / (1 - B) with B(0.7) = 0.434598: 0.434598 / 0.565402 = 0.768654
    assert potential(0.7, r, R) == pytest.approx(0.768654, abs=1e-6)
    assert potential(0.9, r, R) == pytest.approx(math.exp(-4.5) / (1.0 - math.exp(-4.5)))
    assert potential(r, r, R) == math.inf
    assert potential(1.2, r, R) == 0.0
    assert potential(r + 1e-4, r, R) > 1e3


@pytest.mark.parametrize("l_m", np.linspace(0.47, 0.99, 27))
def test_slope_matches_finite_difference(l_m):
    h = 1e-6
    numeric = (potential(l_m + h, r, R) - potential(l_m - h, r, R)) / (2.0 * h)
    assert potential_slope(l_m, r, R) == pytest.approx(numeric, rel=1e-5, abs=1e-9)
    assert potential_slope(l_m, r, R) < 0.0


def test_slope_hand_value():
    # dV/dl(0.7) = B (r - R) / ((l - R)^2 (1 - B)^2) = 0.434598 * -0.55 / (0.09 * 0.319679) = -8.308
    assert potential_slope(0.7, r, R) == pytest.approx(-8.3080, abs=1e-3)


@pytest.mark.parametrize("xy", [(0.3, 0.5), (-0.6, 0.1), (0.2, -0.7), (0.0, 0.95), (0.5, 0.5)])
def test_gradient_matches_finite_difference_2d(xy):
    obstacle = Obstacle(3, 0.1, -0.2, r, R)
    robot = (obstacle.x_m + xy[0], obstacle.y_m + xy[1])
    gain = 0.02

    def V(x, y):
        return gain * potential(math.hypot(x - obstacle.x_m, y - obstacle.y_m), r, R)

    h = 1e-6
    gx = (V(robot[0] + h, robot[1]) - V(robot[0] - h, robot[1])) / (2 * h)
    gy = (V(robot[0], robot[1] + h) - V(robot[0], robot[1] - h)) / (2 * h)
    analytic = gradient(robot, obstacle, max_slope_per_m=1e9, gain=gain)
    assert analytic == pytest.approx((gx, gy), rel=1e-5, abs=1e-9)


def test_gradient_points_at_obstacle_so_eq56_pushes_away():
    gx, gy = gradient((0.0, 0.7), Obstacle(4, 0.0, 0.0, r, R), 50.0)
    assert gx == pytest.approx(0.0) and gy == pytest.approx(-8.3080, abs=1e-3)


def test_saturation_near_and_inside_r():
    cap = 50.0
    assert potential_slope_saturated(r + 1e-6, r, R, cap) == -cap
    assert potential_slope_saturated(0.3, r, R, cap) == -cap          # in collision: full push out
    assert potential_slope_saturated(0.7, r, R, cap) == pytest.approx(-8.3080, abs=1e-3)
    assert potential_slope_saturated(0.7, r, R, cap, gain=0.5) == pytest.approx(-4.1540, abs=1e-3)
    assert potential_slope_saturated(R, r, R, cap) == 0.0
    g = gradient((0.0, 0.0), Obstacle(1, 0.0, 0.0, r, R), cap)             # coincident: finite
    assert all(math.isfinite(v) for v in g) and math.hypot(*g) == pytest.approx(cap)
    assert math.hypot(*gradient((0.2, 0.0), Obstacle(1, 0.0, 0.0, r, R), cap)) == pytest.approx(cap)


def test_total_gradient_sums_active_obstacles():
    robot = (0.0, 0.0)
    obstacles = [Obstacle(2, 0.7, 0.0, r, R), Obstacle(-1, 0.0, -0.7, 0.3, 0.9), Obstacle(3, 3.0, 0.0, r, R)]
    gx, gy, active = total_gradient(robot, obstacles, 50.0)
    assert active == [2, -1]
    assert gx == pytest.approx(8.3080, abs=1e-3)
    assert gy == pytest.approx(potential_slope(0.7, 0.3, 0.9))                      # towards -y obstacle
    assert gy < 0.0
