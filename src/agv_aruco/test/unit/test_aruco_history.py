"""Platform-angle history interpolated to an image stamp."""
import math

from agv_aruco.history import AngleHistory, FrameGate


def test_interpolates_between_samples():
    h = AngleHistory(2.0)
    for t, a in ((10.0, 0.0), (10.1, 0.2), (10.2, 0.3)):
        assert h.add(t, a)
    assert abs(h.at(10.05, 0.25) - 0.1) < 1e-12
    assert abs(h.at(10.15, 0.25) - 0.25) < 1e-12


def test_nearest_sample_outside_and_gaps():
    h = AngleHistory(2.0)
    h.add(10.0, 0.5)
    assert h.at(10.2, 0.25) == 0.5          # within the allowed gap after the last sample
    assert h.at(10.3, 0.25) is None         # too far: the frame must be skipped
    assert h.at(9.9, 0.25) == 0.5
    assert AngleHistory(1.0).at(0.0, 1.0) is None


def test_rejects_nan_and_out_of_order_and_forgets_old():
    h = AngleHistory(1.0)
    assert h.add(5.0, 0.1)
    assert not h.add(4.0, 0.2)
    assert not h.add(6.0, math.nan)
    for i in range(30):
        h.add(5.1 + 0.1 * i, 0.0)
    assert h.times[0] >= h.times[-1] - 1.0 - 1e-9


def test_frame_gate_rejects_old_and_counts_dropped():
    gate = FrameGate()
    assert gate.accept(1.0, 10) == (True, 0)
    assert gate.accept(1.1, 11) == (True, 0)
    assert gate.accept(1.5, 15) == (True, 3)       # 12, 13, 14 never arrived
    assert gate.accept(1.2, 16) == (False, 0)      # older than the last: skipped
    assert gate.accept(1.5, 17) == (True, 0)       # same stamp again is not older


def test_platform_rate_around_a_stamp():
    """50 Hz samples: still at 0 until t = 1, then a turn at 3 rad/s until t = 1.5, then still."""
    h = AngleHistory(5.0)
    times = [0.02 * k for k in range(126)]
    for t in times:
        h.add(t, 3.0 * min(max(t - 1.0, 0.0), 0.5))
    assert h.rate(0.5, 0.1, 0.25) == 0.0                       # at rest
    assert abs(h.rate(1.25, 0.1, 0.25) - 3.0) < 1e-9            # mid-turn
    assert abs(h.rate(1.05, 0.1, 0.25) - 3.0) < 1e-9            # turn just started: the window after sees it
    assert abs(h.rate(1.55, 0.1, 0.25) - 1.5) < 1e-9            # turn ended 0.05 s before: half the window
    assert abs(h.rate(2.0, 0.1, 0.25)) < 1e-12                  # still again
    newest = AngleHistory(5.0)                                  # image newer than every sample: the window
    for t in times[:56]:                                        # before the stamp still shows the turn
        newest.add(t, 3.0 * max(t - 1.0, 0.0))
    assert abs(newest.rate(1.12, 0.1, 0.25) - (3.0 * 0.1 - 3.0 * 0.02) / 0.1) < 1e-9
    assert AngleHistory(1.0).rate(1.0, 0.1, 0.25) == 0.0        # empty history: nothing to say
    assert abs(h.timing_sigma(1.25, 0.03, 0.1, 0.25) - 0.09) < 1e-9   # 30 ms of timing at 3 rad/s
    assert h.timing_sigma(0.5, 0.03, 0.1, 0.25) == 0.0          # a still platform: no timing error
