"""Gate lock-out recovery: a confidently wrong filter comes back; outliers still cannot move it."""
import dataclasses
import math

import numpy as np
import pytest

from agv_common.angles import angle_diff
from agv_common.transforms import compose2d
from agv_ekf import filter as ekf_filter
from agv_ekf.encoders import EncoderInterval
from agv_ekf.filter import Localizer
from agv_ekf.models import THETA, X, Y, dead_reckon
from agv_ekf.params import load_default_params
from agv_ekf.recovery import GatedFix, LockoutMonitor, composition_jacobian, transported

DT = 0.02             # encoder period, s
FIX_EVERY = 3         # a landmark fix every 3 encoder steps: ~17 Hz
FIX_STD = np.array([0.005, 0.005, 0.004])   # m, m, rad: what the simulated fixes' noise is and what R says
R_FIX = np.diag(FIX_STD ** 2)
TRUE_START = (1.0, 2.0, 0.3)
SMALL_P = np.diag([0.003 ** 2, 0.003 ** 2, math.radians(0.9) ** 2])   # "0.9 deg uncertainty"


def params(**changes):
    return dataclasses.replace(load_default_params(), **changes)


def run(loc, seconds, v=0.12, omega=0.15, outliers=(), seed=5, fix_delay_steps=2, landmarks=(1, 2)):
    """Drive the true unicycle; feed encoders and fixes (late by fix_delay_steps); return (truth, statuses).

    ``outliers``: {fix index: (dx, dy, dtheta)} added to that fix. Fixes are delivered
    ``fix_delay_steps`` encoder steps after their stamp, as images are; the fixes come from
    ``landmarks`` in turn.
    """
    rng = np.random.default_rng(seed)
    truth, truths, statuses, pending, n_fix = TRUE_START, [], [], [], 0
    outliers = dict(outliers)
    for k in range(int(round(seconds / DT))):
        t0 = k * DT
        if k % FIX_EVERY == 0:
            z = np.array(truth) + rng.normal(0.0, FIX_STD) + np.array(outliers.get(n_fix, (0.0, 0.0, 0.0)))
            pending.append((k + fix_delay_steps, t0, z, landmarks[n_fix % len(landmarks)]))
            n_fix += 1
        assert loc.add_encoder(EncoderInterval(t0, t0 + DT, v, omega)) == ekf_filter.ACCEPTED
        truth = dead_reckon(truth, v, omega, DT)
        truths.append((t0 + DT, truth))
        while pending and pending[0][0] <= k:
            _, t_fix, z, landmark_id = pending.pop(0)
            statuses.append(loc.add_landmark(t_fix, z, R_FIX, landmark_id))
    return truths, statuses


def errors(loc, truth):
    _, x, _ = loc.estimate()
    return math.hypot(x[X] - truth[0], x[Y] - truth[1]), abs(math.remainder(x[THETA] - truth[2], 2 * math.pi))


def wrong_filter(**changes):
    """A filter 30 cm and 15 deg off with a small pose covariance (the locked-out robot of the report)."""
    loc = Localizer(params(**changes))
    loc.reset(0.0, (TRUE_START[0] + 0.30, TRUE_START[1], TRUE_START[2] + math.radians(15.0)), SMALL_P)
    return loc


def test_wrong_confident_filter_recovers_within_a_second():
    loc = wrong_filter()
    truths, statuses = run(loc, 4.0)
    first = statuses.index(ekf_filter.RECOVERED)
    p = loc.params
    period_s = FIX_EVERY * DT
    needed = max(p.recovery_min_fixes, math.ceil(p.recovery_min_span_s / period_s - 1e-9) + 1)
    assert first == needed - 1   # the first fix that completes min_fixes over min_span_s (10 with the defaults)
    assert set(statuses[:first]) == {ekf_filter.REJECTED_GATE}
    assert first * period_s < 1.0
    assert statuses.count(ekf_filter.RECOVERED) == 1
    after = statuses[first + 1:]
    assert after.count(ekf_filter.ACCEPTED) >= 0.95 * len(after)   # afterwards the fixes are used again
    assert loc.counters["landmark_recovered"] == 1
    exy, eth = errors(loc, truths[-1][1])
    assert exy < 0.005 and eth < math.radians(0.3)
    consensus, before = loc.last_recovery
    assert consensus.n_fixes >= p.recovery_min_fixes
    assert abs(math.remainder(before[2] - consensus.pose[2], 2 * math.pi)) == pytest.approx(math.radians(15),
                                                                                             abs=math.radians(1))


def test_fixes_of_one_landmark_alone_cannot_reinitialise():
    """Issue 20: a wrong platform angle (1e30) made one landmark's fixes agree with each other, and the
    recovery turned the heading 139 deg wrong. Fixes of a single landmark never outvote the filter."""
    loc = wrong_filter()
    _, statuses = run(loc, 4.0, landmarks=(1,))
    assert set(statuses) == {ekf_filter.REJECTED_GATE}
    assert loc.counters["landmark_recovered"] == 0
    loc = wrong_filter(recovery_min_landmarks=1)   # the parameter is what decides it
    _, statuses = run(loc, 4.0, landmarks=(1,))
    assert ekf_filter.RECOVERED in statuses


def test_recovered_heading_variance_covers_the_fixes_spread():
    """The consensus is never trusted beyond the agreeing fixes' own heading spread."""
    m = LockoutMonitor(min_fixes=3, window_s=1.0, min_span_s=0.0, consensus_chi2=1e9, min_landmarks=2)
    x = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    headings = (0.50, 0.56, 0.62)
    consensus = None
    for i, heading in enumerate(headings):
        consensus = m.add(GatedFix(0.1 * i, np.array([1.0, 1.0, heading]), R_FIX, x, landmark_id=i % 2))
    assert consensus is not None and consensus.n_landmarks == 2
    spread = max(abs(h - consensus.pose[2]) for h in headings)
    assert consensus.covariance[2, 2] >= spread ** 2 > R_FIX[2, 2]


def test_without_recovery_the_same_filter_stays_locked_out():
    loc = wrong_filter(recovery_min_fixes=10 ** 6)
    truths, statuses = run(loc, 4.0)
    assert set(statuses) == {ekf_filter.REJECTED_GATE}
    exy, eth = errors(loc, truths[-1][1])
    assert exy > 0.2 and eth > math.radians(14)   # still 15 deg off; driven 48 cm with it


def test_single_outlier_rejected_and_no_recovery():
    loc = Localizer(params())
    loc.reset(0.0, TRUE_START, SMALL_P)
    truths, statuses = run(loc, 4.0, outliers={30: (1.0, 0.0, 0.0)})
    assert statuses[30] == ekf_filter.REJECTED_GATE
    assert loc.counters["landmark_recovered"] == 0
    assert statuses.count(ekf_filter.ACCEPTED) >= len(statuses) - 4
    exy, eth = errors(loc, truths[-1][1])
    assert exy < 0.005 and eth < math.radians(0.3)


def test_agreeing_outliers_between_accepted_fixes_never_trigger():
    """Every other fix 1 m off (consistently): accepted fixes in between keep resetting the count."""
    loc = Localizer(params())
    loc.reset(0.0, TRUE_START, SMALL_P)
    truths, statuses = run(loc, 4.0, outliers={i: (1.0, 0.0, 0.2) for i in range(1, 80, 2)})
    assert statuses[1::2].count(ekf_filter.REJECTED_GATE) == len(statuses[1::2])
    assert loc.counters["landmark_recovered"] == 0
    exy, _ = errors(loc, truths[-1][1])
    assert exy < 0.005


def test_burst_shorter_than_min_span_does_not_trigger():
    """recovery_min_fixes agreeing wrong fixes, but all within one frame's time: no recovery."""
    loc = Localizer(params())
    loc.reset(0.0, TRUE_START, SMALL_P)
    for k in range(10):
        loc.add_encoder(EncoderInterval(k * DT, (k + 1) * DT, 0.0, 0.0))
    z = np.array(TRUE_START) + [0.5, 0.0, 0.3]
    statuses = [loc.add_landmark(0.1 + 0.001 * i, z, R_FIX) for i in range(loc.params.recovery_min_fixes + 2)]
    assert set(statuses) == {ekf_filter.REJECTED_GATE}
    assert loc.counters["landmark_recovered"] == 0


def test_composition_jacobian_matches_finite_differences():
    a, b = np.array([0.4, -1.0, 2.5]), (0.3, 0.2, -0.7)
    J = composition_jacobian(a, b)
    eps = 1e-6
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps
        num = (np.array(compose2d(a + d, b)) - np.array(compose2d(a - d, b))) / (2 * eps)
        assert np.allclose(J[:, j], num, atol=1e-8)


def test_fix_carried_by_the_filter_motion_not_its_absolute_pose():
    """A fix at a true pose, carried by a filter that is 15 deg off, lands on the true later pose."""
    true_0, true_1 = (1.0, 2.0, 0.3), dead_reckon((1.0, 2.0, 0.3), 0.2, 0.5, 1.0)
    wrong = (1.4, 1.7, 0.3 + math.radians(15))
    motion_wrong_0 = np.array(wrong + (0.0, 0.0))
    motion_wrong_1 = np.array(dead_reckon(wrong, 0.2, 0.5, 1.0) + (0.0, 0.0))
    fix = GatedFix(0.0, np.array(true_0), R_FIX, motion_wrong_0)
    pose, C = transported(fix, motion_wrong_1)
    assert np.allclose(pose, true_1, atol=1e-12)
    assert C[0, 0] > R_FIX[0, 0]   # the heading uncertainty spreads into position over the lever arm


def test_monitor_window_forgets_old_fixes():
    m = LockoutMonitor(min_fixes=3, window_s=1.0, min_span_s=0.0, consensus_chi2=48.8, min_landmarks=1)
    x = np.array([1.0, 1.0, 0.0, 0.0, 0.0])
    z = np.array([1.5, 1.0, 0.0])
    assert m.add(GatedFix(0.0, z, R_FIX, x)) is None
    assert m.add(GatedFix(0.5, z, R_FIX, x)) is None
    assert m.add(GatedFix(2.0, z, R_FIX, x)) is None   # the first two are older than the window
    assert len(m) == 1
    assert m.add(GatedFix(2.2, z + [0.3, 0.0, 0.0], R_FIX, x)) is None   # disagrees with the others
    consensus = m.add(GatedFix(2.4, z, R_FIX, x))
    assert consensus is None   # newest agrees with 2.0 only (+ itself): 2 < 3
    consensus = m.add(GatedFix(2.6, z, R_FIX, x))
    assert consensus is not None and consensus.n_fixes == 3
    assert np.allclose(consensus.pose, z) and np.allclose(consensus.covariance, R_FIX)
    assert consensus.span_s == pytest.approx(0.6) and len(m) == 0


# ---------------------------------------------------------------- servo-confirmed path, heading cap (issue 20)

def run_confirmed(loc, seconds, confirmed):
    """``run`` with one landmark whose fixes carry ``confirmed`` as their servo confirmation."""
    original = loc.add_landmark
    loc.add_landmark = lambda t, z, R, lid: original(t, z, R, lid, servo_confirmed=confirmed)
    try:
        return run(loc, seconds, landmarks=(1,))
    finally:
        loc.add_landmark = original


def test_one_landmark_recovers_only_when_the_servo_confirms_its_angle():
    loc = wrong_filter()
    _, statuses = run_confirmed(loc, 4.0, confirmed=False)
    assert set(statuses) == {ekf_filter.REJECTED_GATE}
    loc = wrong_filter()
    truths, statuses = run_confirmed(loc, 4.0, confirmed=True)
    assert statuses.count(ekf_filter.RECOVERED) == 1
    assert loc.counters["landmark_recovered_servo_confirmed"] == 1
    consensus, _ = loc.last_recovery
    assert consensus.servo_confirmed and consensus.n_landmarks == 1
    exy, eth = errors(loc, truths[-1][1])
    assert exy < 0.005 and eth < math.radians(0.3)
    loc = wrong_filter(recovery_servo_confirmed=False)   # the path can be switched off
    _, statuses = run_confirmed(loc, 4.0, confirmed=True)
    assert set(statuses) == {ekf_filter.REJECTED_GATE}


def test_one_unconfirmed_fix_among_confirmed_ones_blocks_the_single_landmark_path():
    m = LockoutMonitor(min_fixes=3, window_s=1.0, min_span_s=0.0, consensus_chi2=48.8, min_landmarks=2,
                       servo_path=True)
    x = np.zeros(5)
    z = np.array([1.0, 1.0, 0.5])
    assert m.add(GatedFix(0.0, z, R_FIX, x, 1, servo_confirmed=True)) is None
    assert m.add(GatedFix(0.1, z, R_FIX, x, 1, servo_confirmed=False)) is None
    assert m.add(GatedFix(0.2, z, R_FIX, x, 1, servo_confirmed=True)) is None
    assert m.add(GatedFix(0.3, z, R_FIX, x, 2, servo_confirmed=False)) is not None   # two landmarks: allowed


def test_recovered_heading_never_leaves_the_fixes_heading_interval():
    """Fixes with strong x-theta correlations of opposite sign: their information-weighted mean puts the
    heading outside every fix's heading (here ~0.3 rad beyond them); the cap keeps it inside."""
    c = np.array([[1e-4, 0.0, 0.99e-4], [0.0, 1e-4, 0.0], [0.99e-4, 0.0, 1e-4]])
    c2 = c.copy()
    c2[0, 2] = c2[2, 0] = -0.99e-4
    fixes = [(np.array([1.00, 1.0, 0.50]), c), (np.array([1.02, 1.0, 0.52]), c2), (np.array([1.00, 1.0, 0.51]), c)]
    info = sum(np.linalg.inv(C) for _, C in fixes)
    raw = np.linalg.solve(info, sum(np.linalg.inv(C) @ (z - fixes[-1][0]) for z, C in fixes))[2] + 0.51
    assert not 0.50 <= raw <= 0.52   # the uncapped mean extrapolates
    m = LockoutMonitor(min_fixes=3, window_s=1.0, min_span_s=0.0, consensus_chi2=1e9, min_landmarks=1)
    x = np.zeros(5)
    consensus = None
    for i, (z, C) in enumerate(fixes):
        consensus = m.add(GatedFix(0.1 * i, z, C, x, landmark_id=1))
    assert consensus is not None
    assert 0.50 - 1e-12 <= consensus.pose[2] <= 0.52 + 1e-12


def test_fixes_that_disagree_on_heading_beyond_the_cap_do_not_recover():
    m = LockoutMonitor(min_fixes=3, window_s=1.0, min_span_s=0.0, consensus_chi2=1e9, min_landmarks=2,
                       max_heading_spread_rad=0.1)
    x = np.zeros(5)
    for i, heading in enumerate((0.3, 0.35, 0.45)):   # spread 0.15 rad > 0.1
        consensus = m.add(GatedFix(0.1 * i, np.array([1.0, 1.0, heading]), R_FIX, x, landmark_id=i % 2))
    assert consensus is None
    assert m.add(GatedFix(0.3, np.array([1.0, 1.0, 0.36]), R_FIX, x, landmark_id=1)) is None   # still 0.15 wide


def test_heading_jump_of_a_recovery_is_bounded_by_the_farthest_fix():
    loc = wrong_filter()
    run(loc, 4.0)
    consensus, before = loc.last_recovery
    jump = abs(angle_diff(consensus.pose[2], before[2]))
    assert jump <= math.radians(15.0) + 4 * FIX_STD[2] * 3   # the fixes' own distance from the filter


def test_servo_confirmation_needs_a_still_platform_from_the_hardware_alone():
    from agv_ekf.recovery import ServoConfirmation
    s = ServoConfirmation(window_s=0.1, tolerance_rad=0.006, history_s=1.0)
    for k in range(50):
        s.add(k * 0.02, 0.4, trusted=True)                         # still at 0.4 rad for 1 s
    assert s.confirmed(0.5)
    assert not s.confirmed(0.99)                                   # no reading after it yet
    moving = ServoConfirmation(0.1, 0.006, 1.0)
    for k in range(50):
        moving.add(k * 0.02, 0.4 + 0.5 * k * 0.02, trusted=True)   # turning at 0.5 rad/s
    assert not moving.confirmed(0.5)
    for k in range(50, 60):
        s.add(k * 0.02, 0.4, trusted=True)
    s.add(1.0, -0.9, trusted=False)                                # a foreign publisher on the topic
    assert not s.confirmed(1.05) and not s.confirmed(0.5)
