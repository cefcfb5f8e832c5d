"""Localizer: prediction, encoder-only dead reckoning, landmark gains and gate, stamp order, bad input."""
import dataclasses
import math

import numpy as np
import pytest

from agv_ekf import filter as ekf_filter
from agv_ekf.encoders import EncoderInterval
from agv_ekf.filter import Localizer
from agv_ekf.models import OMEGA, THETA, V, X, Y, dead_reckon, process_noise, unicycle_jacobian, unicycle_step
from agv_ekf.params import load_default_params

DT = 0.02
R_FIX = np.diag([0.02 ** 2, 0.02 ** 2, 0.02 ** 2])


def params(**changes):
    return dataclasses.replace(load_default_params(), **changes)


def started(pose=(1.0, 1.0, 0.0), **changes):
    loc = Localizer(params(**changes))
    loc.reset_prior(0.0, pose)
    return loc


def drive(loc, speeds, k0=0):
    """Feed one encoder interval per (v, omega) pair, DT apart, starting at step k0."""
    for k, (v, omega) in enumerate(speeds, start=k0):
        assert loc.add_encoder(EncoderInterval(k * DT, (k + 1) * DT, v, omega)) == ekf_filter.ACCEPTED


def test_prediction_matches_kinematics():
    loc = started()
    drive(loc, [(0.2, 0.5)])
    t0, x0, P0 = loc.estimate(0.0)   # the state right after the encoder update at the interval start
    assert t0 == 0.0
    t, x, P = loc.estimate(t0 + 0.1)
    assert t == pytest.approx(t0 + 0.1)
    assert np.allclose(x, unicycle_step(x0, 0.1), atol=1e-12)
    F = unicycle_jacobian(x0, 0.1)
    assert np.allclose(P, F @ P0 @ F.T + process_noise(load_default_params().process_noise_density, 0.1),
                       atol=1e-15)
    assert x[V] == pytest.approx(0.2, abs=1e-3)
    assert x[OMEGA] == pytest.approx(0.5, abs=2e-3)


def test_encoder_only_equals_dead_reckoning():
    rng = np.random.default_rng(3)
    n = 1500   # 30 s
    v = 0.15 + 0.05 * np.sin(np.arange(n) * DT * 0.7) + rng.normal(0, 0.003, n)
    omega = 0.4 * np.sin(np.arange(n) * DT * 0.3) + rng.normal(0, 0.01, n)
    loc = started(pose=(0.5, 1.2, 0.1))
    drive(loc, zip(v, omega))
    pose = (0.5, 1.2, 0.1)
    for vk, wk in zip(v, omega):
        pose = dead_reckon(pose, vk, wk, DT)
    t, x, P = loc.estimate()
    assert t == pytest.approx(n * DT)
    # a gain of 0.999 on v and 0.997 on omega: within a millimetre / milliradian after 30 s and ~5 m
    assert math.hypot(x[X] - pose[0], x[Y] - pose[1]) < 1e-3
    assert abs(x[THETA] - pose[2]) < 1e-3
    # and the uncertainty of the pose only grows without landmarks
    assert P[X, X] > 0.1 ** 2 and P[THETA, THETA] > 0.1 ** 2


def test_landmark_update_follows_the_gain():
    loc = started(pose=(1.0, 1.0, 0.0))
    drive(loc, [(0.1, 0.0)] * 10)
    t, x_prior, P_prior = loc.estimate()
    z = np.array([1.05, 1.03, 0.02])
    assert loc.add_landmark(t, z, R_FIX) == ekf_filter.ACCEPTED
    _, x_post, P_post = loc.estimate()
    H = np.eye(5)[:3]
    K = P_prior @ H.T @ np.linalg.inv(H @ P_prior @ H.T + R_FIX)
    assert np.allclose(x_post, x_prior + K @ (z - x_prior[:3]), atol=1e-12)
    I_KH = np.eye(5) - K @ H
    assert np.allclose(P_post, I_KH @ P_prior @ I_KH.T + K @ R_FIX @ K.T, atol=1e-14)
    # prior std 0.1 m against 0.02 m: the estimate moves about 96 % of the way to the fix
    assert (x_post[X] - x_prior[X]) / (z[0] - x_prior[X]) == pytest.approx(0.1 ** 2 / (0.1 ** 2 + 0.02 ** 2),
                                                                           abs=0.01)


def test_one_metre_outlier_rejected():
    loc = started(pose=(1.0, 1.0, 0.0))
    drive(loc, [(0.1, 0.0)] * 10)
    # converge on a few good fixes first
    for k in range(5):
        t = loc.estimate()[0]
        assert loc.add_landmark(t, loc.estimate()[1][:3] + [0.005, -0.005, 0.0], R_FIX) == ekf_filter.ACCEPTED
        drive(loc, [(0.1, 0.0)], k0=10 + k)
    t, x_before, P_before = loc.estimate()
    assert loc.add_landmark(t, x_before[:3] + [1.0, 0.0, 0.0], R_FIX) == ekf_filter.REJECTED_GATE
    assert loc.last_mahalanobis_sq > 16.266
    t2, x_after, P_after = loc.estimate()
    assert np.array_equal(x_after, x_before) and np.array_equal(P_after, P_before)
    assert loc.counters["landmark_rejected_gate"] == 1
    # a 3 cm offset is within the gate
    assert loc.add_landmark(t, x_before[:3] + [0.03, 0.0, 0.0], R_FIX) == ekf_filter.ACCEPTED


def test_gate_value_is_chi_square_999_for_3_dof():
    scipy_stats = pytest.importorskip("scipy.stats")
    assert load_default_params().gate_chi2 == pytest.approx(scipy_stats.chi2.ppf(0.999, 3), abs=1e-3)


def test_late_landmark_equals_in_order_processing():
    """A fix delivered 5 encoder steps late, stamped mid-interval, gives the in-order result exactly."""
    speeds = [(0.1 + 0.01 * k, 0.05 * k) for k in range(20)]
    t_fix, z = 8.5 * DT, np.array([1.02, 1.01, 0.05])
    in_order, late = started(), started()
    drive(in_order, speeds[:9])
    assert in_order.add_landmark(t_fix, z, R_FIX) == ekf_filter.ACCEPTED
    drive(in_order, speeds[9:], k0=9)
    drive(late, speeds[:14])
    assert late.add_landmark(t_fix, z, R_FIX) == ekf_filter.ACCEPTED
    drive(late, speeds[14:], k0=14)
    (t1, x1, P1), (t2, x2, P2) = in_order.estimate(), late.estimate()
    assert t1 == t2 == pytest.approx(20 * DT)
    assert np.allclose(x1, x2, atol=1e-12) and np.allclose(P1, P2, atol=1e-15)
    assert late.counters["landmark_out_of_sequence"] == 1
    assert late.counters["replayed_updates"] >= 5
    # applying it as if it were new would give a different (wrong) answer
    naive = started()
    drive(naive, speeds[:14])
    naive.add_landmark(14 * DT, z, R_FIX)
    drive(naive, speeds[14:], k0=14)
    assert not np.allclose(naive.estimate()[1], x1, atol=1e-4)


def test_landmark_older_than_history_dropped():
    loc = started(history_s=0.1)
    drive(loc, [(0.1, 0.0)] * 50)   # 1 s of data
    _, x_before, _ = loc.estimate()
    assert loc.add_landmark(0.5, x_before[:3], R_FIX) == ekf_filter.REJECTED_TOO_OLD
    assert loc.counters["landmark_rejected_too_old"] == 1
    assert np.array_equal(loc.estimate()[1], x_before)
    assert loc.add_landmark(50 * DT - 0.05, x_before[:3], R_FIX) == ekf_filter.ACCEPTED


@pytest.mark.parametrize("z, R, status", [
    ([np.nan, 1.0, 0.0], R_FIX, ekf_filter.REJECTED_NONFINITE),
    ([1.0, np.inf, 0.0], R_FIX, ekf_filter.REJECTED_NONFINITE),
    ([1.0, 1.0, 0.0], np.diag([1e-4, -1e-4, 1e-4]), ekf_filter.REJECTED_COVARIANCE),
    ([1.0, 1.0, 0.0], np.zeros((3, 3)), ekf_filter.REJECTED_COVARIANCE),
    ([1.0, 1.0, 0.0], np.array([[1e-4, 1e-3, 0], [0, 1e-4, 0], [0, 0, 1e-4]]), ekf_filter.REJECTED_COVARIANCE),
    ([1.0, 1.0, 0.0], np.full((3, 3), np.nan), ekf_filter.REJECTED_COVARIANCE),
])
def test_bad_landmarks_rejected_and_filter_stays_finite(z, R, status):
    loc = started()
    drive(loc, [(0.1, 0.0)] * 5)
    _, x_before, _ = loc.estimate()
    assert loc.add_landmark(4 * DT, z, R) == status
    assert loc.counters["landmark_" + status] == 1
    _, x, P = loc.estimate()
    assert np.array_equal(x, x_before) and np.all(np.isfinite(P))


def test_bad_encoder_intervals_rejected():
    loc = started()
    assert loc.add_encoder(EncoderInterval(0.0, DT, float("nan"), 0.0)) == ekf_filter.REJECTED_NONFINITE
    assert loc.add_encoder(EncoderInterval(DT, DT, 0.1, 0.0)) == ekf_filter.REJECTED_NONFINITE
    assert np.all(np.isfinite(loc.estimate()[1]))
    assert loc.counters["encoder_rejected_nonfinite"] == 2


def test_nothing_applied_before_initialisation():
    loc = Localizer(load_default_params())
    assert loc.add_encoder(EncoderInterval(0.0, DT, 0.1, 0.0)) == ekf_filter.REJECTED_NOT_INITIALISED
    assert loc.add_landmark(0.0, [1.0, 1.0, 0.0], R_FIX) == ekf_filter.REJECTED_NOT_INITIALISED
    assert not loc.initialised


def test_angle_innovation_wrapped_across_pi():
    loc = started(pose=(1.0, 1.0, math.pi - 0.01))
    _, x_prior, P_prior = loc.estimate()
    assert loc.add_landmark(0.0, [1.0, 1.0, -math.pi + 0.01], R_FIX) == ekf_filter.ACCEPTED
    _, x, _ = loc.estimate()
    # the fix is 0.02 rad away (through pi), not 6.26 rad: theta moves ~0.0192 rad counter-clockwise and wraps
    k_theta = P_prior[THETA, THETA] / (P_prior[THETA, THETA] + R_FIX[2, 2])
    assert x[THETA] == pytest.approx(-math.pi + (0.02 * k_theta - 0.01), abs=1e-9)


def test_heading_stays_wrapped_while_spinning():
    loc = started()
    drive(loc, [(0.0, 3.0)] * 200)   # 12 rad
    thetas = [loc.estimate(k * DT)[1][THETA] for k in range(200, 201)]
    assert all(-math.pi < th <= math.pi for th in thetas)
    assert thetas[0] == pytest.approx(math.remainder(12.0, 2 * math.pi), abs=0.05)


def test_reset_clears_history_and_sets_pose():
    loc = started()
    drive(loc, [(0.1, 0.0)] * 10)
    cov = np.diag([0.01, 0.02, 0.03])
    loc.reset(10 * DT, (2.0, 3.0, 1.0), cov)
    t, x, P = loc.estimate()
    assert t == pytest.approx(10 * DT)
    assert np.allclose(x, [2.0, 3.0, 1.0, 0.0, 0.0])
    assert np.allclose(P[:3, :3], cov)
    # a fix from before the reset is too old; the next encoder interval continues from the new pose
    assert loc.add_landmark(5 * DT, [1.0, 1.0, 0.0], R_FIX) == ekf_filter.REJECTED_TOO_OLD
    drive(loc, [(0.1, 0.0)], k0=10)
    assert loc.estimate()[1][X] == pytest.approx(2.0 + 0.1 * DT * math.cos(1.0), abs=1e-5)


def test_covariance_stays_symmetric_positive_definite():
    loc = started()
    rng = np.random.default_rng(0)
    for k in range(300):
        drive(loc, [(0.1, 0.1)], k0=k)
        if k % 5 == 0:
            _, x, _ = loc.estimate()
            loc.add_landmark((k + 1) * DT, x[:3] + rng.normal(0, 0.001, 3), np.diag([1e-8, 1e-8, 1e-8]))
    _, _, P = loc.estimate()
    assert np.array_equal(P, P.T)
    assert np.min(np.linalg.eigvalsh(P)) > 0.0
