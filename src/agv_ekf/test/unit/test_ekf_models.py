"""Models of SPEC Sec. 7: unicycle step and Jacobian, encoder conversion, landmark residual."""
import math

import numpy as np
import pytest

from agv_ekf import models
from agv_ekf.models import OMEGA, THETA, V, X, Y
from agv_ekf.params import DriveGeometry


def test_unicycle_step_straight_and_turning():
    x = np.array([1.0, 2.0, math.pi / 2, 0.5, 0.2])
    out = models.unicycle_step(x, 0.1)
    # heading pi/2: all motion along +y; theta advances by omega dt; speeds unchanged (Eq. 25)
    assert out[X] == pytest.approx(1.0, abs=1e-12)
    assert out[Y] == pytest.approx(2.05, abs=1e-12)
    assert out[THETA] == pytest.approx(math.pi / 2 + 0.02, abs=1e-12)
    assert (out[V], out[OMEGA]) == (0.5, 0.2)
    assert x[Y] == 2.0  # input untouched


def test_unicycle_step_wraps_heading():
    out = models.unicycle_step(np.array([0.0, 0.0, math.pi - 0.01, 0.0, 1.0]), 0.02)
    assert out[THETA] == pytest.approx(-math.pi + 0.01, abs=1e-12)


def test_unicycle_converges_to_exact_arc():
    """Many small Euler steps of Eq. 25 follow the exact circle of radius v / omega."""
    v, omega, T, n = 0.2, 0.5, 2.0, 20000
    x = np.array([0.0, 0.0, 0.0, v, omega])
    for _ in range(n):
        x = models.unicycle_step(x, T / n)
    radius = v / omega
    assert x[X] == pytest.approx(radius * math.sin(omega * T), abs=1e-5)
    assert x[Y] == pytest.approx(radius * (1.0 - math.cos(omega * T)), abs=1e-5)
    assert x[THETA] == pytest.approx(omega * T, abs=1e-9)


def test_jacobian_matches_finite_differences():
    x = np.array([0.3, -0.7, 2.5, 0.4, -0.3])
    dt, eps = 0.05, 1e-6
    F = models.unicycle_jacobian(x, dt)
    numeric = np.zeros((5, 5))
    for j in range(5):
        dx = np.zeros(5)
        dx[j] = eps
        numeric[:, j] = (models.unicycle_step(x + dx, dt) - models.unicycle_step(x - dx, dt)) / (2 * eps)
    assert np.allclose(F, numeric, atol=1e-8)


def test_process_noise_scales_with_dt():
    Q = models.process_noise([1.0, 2.0, 3.0, 4.0, 5.0], 0.02)
    assert np.allclose(np.diag(Q), [0.02, 0.04, 0.06, 0.08, 0.10])
    assert np.count_nonzero(Q - np.diag(np.diag(Q))) == 0


@pytest.mark.parametrize("previous, current, expected", [
    (100, 164, 64),
    (164, 100, -64),
    (2 ** 31 - 10, -2 ** 31 + 5, 15),     # forward through the int32 wrap
    (-2 ** 31 + 5, 2 ** 31 - 10, -15),    # backwards through it
])
def test_tick_delta_handles_wrap(previous, current, expected):
    assert models.tick_delta(previous, current) == expected


def test_encoder_speeds_eqs_37_to_42():
    drive = DriveGeometry(0.035, 0.24, 4096, 0.4)
    # one revolution of each wheel in 2 s: w = pi rad/s, v = r pi, no turn
    w = models.wheel_angular_speed(4096, drive.ticks_per_revolution, 2.0)
    assert w == pytest.approx(math.pi)
    v, omega = models.body_velocity(w, w, drive.wheel_radius_m, drive.wheel_separation_m)
    assert v == pytest.approx(0.035 * math.pi)
    assert omega == pytest.approx(0.0)
    # wheels opposite: turn on the spot, omega = 2 r w / L, counter-clockwise when the right wheel goes forward
    v, omega = models.body_velocity(-w, w, drive.wheel_radius_m, drive.wheel_separation_m)
    assert v == pytest.approx(0.0)
    assert omega == pytest.approx(2 * 0.035 * math.pi / 0.24)


def test_max_tick_step():
    drive = DriveGeometry(0.035, 0.24, 4096, 0.4)
    # 1.5 * 0.4 m/s * 0.02 s = 0.012 m of wheel travel = 0.012 / (2 pi 0.035) rev
    expected = 0.012 / (2 * math.pi * 0.035) * 4096 + 4
    assert models.max_tick_step(drive, 0.02, 1.5, 4) == pytest.approx(expected)


def test_landmark_residual_wraps_heading_only():
    y = models.landmark_residual(np.array([1.0, 2.0, 3.1]), np.array([0.5, 2.5, -3.1]))
    assert y[0] == pytest.approx(0.5)
    assert y[1] == pytest.approx(-0.5)
    assert y[2] == pytest.approx(6.2 - 2 * math.pi)


def test_measurement_matrices():
    x = np.array([1.0, 2.0, 0.3, 0.4, 0.5])
    assert np.allclose(models.H_ENCODER @ x, models.encoder_h(x))
    assert np.allclose(models.H_LANDMARK @ x, models.landmark_h(x))
    assert np.allclose(models.encoder_h(x), [0.4, 0.5])


def test_dead_reckon_equals_unicycle_pose_part():
    pose = (1.0, -1.0, 0.7)
    x = np.array([*pose, 0.3, -0.4])
    assert np.allclose(models.dead_reckon(pose, 0.3, -0.4, 0.05), models.unicycle_step(x, 0.05)[:3])
