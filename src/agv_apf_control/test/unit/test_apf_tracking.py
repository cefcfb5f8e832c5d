"""Error transform (Eqs. 54-59), tracking law (Eqs. 60-63) and velocity scaling."""
import math

import pytest

from agv_apf_control.tracking import TrackingError, scale_velocity, sinc, tracking_error, tracking_law


def test_sinc():
    assert sinc(0.0) == 1.0
    assert sinc(math.pi / 2) == pytest.approx(2 / math.pi)
    assert sinc(1e-8) == pytest.approx(1.0)
    assert sinc(-0.5) == pytest.approx(math.sin(0.5) / 0.5)


def test_zero_error_gives_desired_velocities():
    v, omega = tracking_law(TrackingError(0.0, 0.0, 0.0), 0.05, 0.12, k1=0.7, k2=90.0, k3=1.3)
    assert (v, omega) == pytest.approx((0.05, 0.12))
    pose = (1.0, 2.0, 0.4)
    assert tracking_error(pose, pose) == TrackingError(0.0, 0.0, 0.0)


def test_error_is_rotated_into_robot_frame():
    # robot at (1, 1) facing +y, virtual robot 1 m ahead of it and turned 0.3 rad left
    e = tracking_error((1.0, 2.0, math.pi / 2 + 0.3), (1.0, 1.0, math.pi / 2))
    assert (e.e_x_m, e.e_y_m, e.e_theta_rad) == pytest.approx((1.0, 0.0, 0.3))
    # a point 1 m along -x of map is on the robot's left (+y of base_link)
    e = tracking_error((0.0, 1.0, math.pi / 2), (1.0, 1.0, math.pi / 2))
    assert (e.e_x_m, e.e_y_m) == pytest.approx((0.0, 1.0))


def test_apf_gradient_is_subtracted_and_heading_untouched():
    # gradient (0.5, 0) (obstacle towards +x): P_x = 0 - 0.5, seen from a robot facing +y -> on its left
    e = tracking_error((1.0, 1.0, 2.0), (1.0, 1.0, math.pi / 2), apf_gradient=(0.5, 0.0))
    assert e.e_x_m == pytest.approx(0.0, abs=1e-12)
    assert e.e_y_m == pytest.approx(0.5)
    assert e.e_theta_rad == pytest.approx(2.0 - math.pi / 2)


def test_heading_error_is_wrapped():
    e = tracking_error((0.0, 0.0, math.radians(179)), (0.0, 0.0, math.radians(-179)))
    assert e.e_theta_rad == pytest.approx(math.radians(-2))


def test_law_hand_values():
    e = TrackingError(0.1, 0.2, 0.3)
    v, omega = tracking_law(e, 0.05, 0.1, k1=0.5, k2=100.0, k3=0.5)
    # v = 0.05 cos 0.3 + 0.5 * 0.1 = 0.097767; omega = 0.1 + 100 * 0.05 * sinc(0.3) * 0.2 + 0.15 = 1.235067
    assert v == pytest.approx(0.0977668, abs=1e-6)
    assert omega == pytest.approx(0.1 + 1.0 * math.sin(0.3) / 0.3 + 0.15)
    assert omega == pytest.approx(1.235067, abs=1e-6)


@pytest.mark.parametrize("v, omega", [(0.6, 0.9), (-0.4, 3.0), (0.1, -4.0), (0.5, 0.0), (0.0, -2.0)])
def test_scaling_keeps_turning_radius(v, omega):
    vs, ws = scale_velocity(v, omega, 0.25, 1.5)
    assert abs(vs) <= 0.25 + 1e-12 and abs(ws) <= 1.5 + 1e-12
    assert max(abs(vs) / 0.25, abs(ws) / 1.5) == pytest.approx(1.0)        # one limit is reached
    assert vs * omega == pytest.approx(ws * v, abs=1e-12)                   # same omega / v
    assert math.copysign(1, vs) == math.copysign(1, v) or vs == 0.0


def test_scaling_leaves_small_commands_alone():
    assert scale_velocity(0.1, -0.5, 0.25, 1.5) == (0.1, -0.5)
    # clipping each would give (0.25, 1.5) with radius 0.167 m; scaling keeps the 0.5 m radius
    vs, ws = scale_velocity(1.0, 2.0, 0.25, 1.5)
    assert (vs, ws) == pytest.approx((0.25, 0.5))


def test_position_error_limit_keeps_direction_and_spares_the_apf():
    # virtual robot 3 m ahead (+x), limit 0.5 m; APF gradient (0, 0.2) subtracted after the limit
    e = tracking_error((3.0, 0.0, 0.0), (0.0, 0.0, 0.0), apf_gradient=(0.0, 0.2), max_position_error_m=0.5)
    assert (e.e_x_m, e.e_y_m) == pytest.approx((0.5, -0.2))
    e = tracking_error((0.3, 0.4, 0.0), (0.0, 0.0, 0.0), max_position_error_m=0.25)
    assert (e.e_x_m, e.e_y_m) == pytest.approx((0.15, 0.2))
    e = tracking_error((0.3, 0.4, 0.0), (0.0, 0.0, 0.0), max_position_error_m=0.6)   # under the limit
    assert (e.e_x_m, e.e_y_m) == pytest.approx((0.3, 0.4))


def test_scaling_respects_wheel_speed():
    # v 0.25, omega 1.5 would need 0.25 + 1.5 * 0.12 = 0.43 m/s on the outer wheel (limit 0.40)
    vs, ws = scale_velocity(0.25, 1.5, 0.25, 1.5, max_wheel_speed_m_s=0.40, wheel_separation_m=0.24)
    assert abs(vs) + abs(ws) * 0.12 == pytest.approx(0.40)
    assert ws / vs == pytest.approx(6.0)
    assert scale_velocity(0.2, -1.0, 0.25, 1.5, 0.40, 0.24) == (0.2, -1.0)     # 0.32 m/s: untouched
