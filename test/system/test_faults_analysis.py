"""The fault figures (faults_analysis) on synthetic records with known answers."""
import math

import pytest

import faults_analysis as fa


def truth_line(v_m_s, t_stop_s=math.inf, t_end_s=10.0, dt_s=0.05):
    """A robot driving along x at v until t_stop_s, then standing."""
    out, x = [], 0.0
    n = int(round(t_end_s / dt_s))
    for k in range(n + 1):
        t = k * dt_s
        out.append((t, x, 1.0, 0.0))
        x += v_m_s * dt_s if t < t_stop_s else 0.0
    return out


def test_position_error_against_interpolated_truth():
    truth = truth_line(0.1)
    odom = [(t, 0.0, x + 0.03, 1.0 + 0.04, 0.0) for t, x, _, _ in truth[::3]]
    assert fa.max_error(odom, truth, 0.0, 10.0) == pytest.approx(0.05, abs=1e-9)
    assert fa.mean_error(odom, truth, 2.0, 3.0) == pytest.approx(0.05, abs=1e-9)
    assert math.isnan(fa.max_error(odom, truth, 20.0, 30.0))


def test_landmark_gap_and_intervals():
    lms = [(1.0, 1.0, [2]), (2.0, 2.0, []), (3.0, 3.0, [1, 2]), (7.5, 7.6, [1])]
    stamps = fa.landmark_stamps(lms)
    assert stamps == [1.0, 3.0, 7.5]
    assert fa.landmark_stamps(lms, 2) == [1.0, 3.0]
    assert fa.update_gap(stamps, 4.0) == (3.0, 7.5, 4.5)
    assert math.isnan(fa.update_gap(stamps, 8.0)[2])
    assert fa.max_interval([0.0, 0.02, 0.04, 0.5, 0.52], 0.0, 1.0) == pytest.approx(0.46)


def test_zero_command_and_stop_time():
    cmd = [(t / 20.0, 0.05 if t / 20.0 < 5.5 else 0.0, 0.0) for t in range(200)]
    cmd[90] = (4.5, 0.0, 0.0)                  # a zero before the stop does not count
    assert fa.first_zero_command(cmd, 5.0) == pytest.approx(5.5)
    truth = truth_line(0.05, t_stop_s=5.7)
    assert fa.stop_time(truth, 5.0, 0.002) == pytest.approx(5.725, abs=0.03)
    assert fa.distance_travelled(truth, 5.0, 10.0) == pytest.approx(0.05 * 0.7, abs=0.003)
    t, v = fa.speeds(truth)
    assert max(v[t < 5.0]) == pytest.approx(0.05)


def test_behaviour_episodes():
    bt = [(1.0, "Look towards Landmarks"), (3.0, "Look towards Closest Robot"), (5.0, "Look straight"),
          (10.0, "Look towards Closest Robot")]
    assert fa.episodes(bt, "Look towards Closest Robot", 12.0) == [(3.0, 5.0), (10.0, 12.0)]
    assert fa.episodes(bt, "Look straight", 12.0) == [(5.0, 10.0)]
