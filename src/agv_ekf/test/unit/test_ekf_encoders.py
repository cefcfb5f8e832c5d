"""TickConverter: cumulative ticks to checked encoder intervals (Eqs. 37-43)."""
import math

import numpy as np
import pytest

from agv_ekf import encoders
from agv_ekf.encoders import TickConverter
from agv_ekf.params import DriveGeometry

DRIVE = DriveGeometry(wheel_radius_m=0.035, wheel_separation_m=0.24, ticks_per_revolution=4096,
                      max_wheel_speed_m_s=0.4)


def ticks_for(distance_m):
    return int(round(distance_m / (2 * math.pi * DRIVE.wheel_radius_m) * DRIVE.ticks_per_revolution))


def converter():
    return TickConverter(DRIVE, jump_margin=1.5, jump_slack_ticks=4)


def test_interval_speeds():
    c = converter()
    assert c.push(10.0, 0, 0).status == encoders.FIRST
    left, right = ticks_for(0.002), ticks_for(0.004)   # 2 mm and 4 mm in 20 ms
    result = c.push(10.02, left, right)
    assert result.status == encoders.OK
    step = 2 * math.pi * DRIVE.wheel_radius_m / DRIVE.ticks_per_revolution
    v_left, v_right = left * step / 0.02, right * step / 0.02
    assert result.interval.t_start_s == 10.0
    assert result.interval.t_end_s == 10.02
    assert result.interval.v_m_s == pytest.approx(0.5 * (v_left + v_right))
    assert result.interval.omega_rad_s == pytest.approx((v_right - v_left) / 0.24)
    assert result.interval.v_m_s == pytest.approx(0.15, abs=0.003)


def test_counter_wrap_is_a_normal_step():
    c = converter()
    c.push(1.0, 2 ** 31 - 20, -2 ** 31 + 3)
    result = c.push(1.02, -2 ** 31 + 20, 2 ** 31 - 3)   # +40 left, -6 right
    assert result.status == encoders.OK
    step = 2 * math.pi * DRIVE.wheel_radius_m / DRIVE.ticks_per_revolution
    assert result.interval.v_m_s == pytest.approx(0.5 * (40 - 6) * step / 0.02)


def test_impossible_jump_rejected_then_rebased():
    c = converter()
    c.push(1.0, 0, 0)
    assert c.push(1.02, 5000, 0).status == encoders.JUMP        # 5000 ticks in 20 ms: 13 m/s
    result = c.push(1.04, 5010, 10)                               # continues from the new reading
    assert result.status == encoders.OK
    assert result.interval.t_start_s == 1.02
    assert c.counters["ticks_rejected_jump"] == 1
    assert c.counters["ticks_accepted"] == 1


def test_fastest_legal_step_accepted():
    c = converter()
    c.push(1.0, 0, 0)
    legal = ticks_for(0.4 * 0.02)    # the wheel speed limit itself
    assert c.push(1.02, legal, -legal).status == encoders.OK


def test_out_of_order_and_duplicate_stamps_rejected():
    c = converter()
    c.push(1.0, 0, 0)
    assert c.push(1.0, 5, 5).status == encoders.OUT_OF_ORDER
    assert c.push(0.98, 5, 5).status == encoders.OUT_OF_ORDER
    assert c.push(1.02, 5, 5).interval.t_start_s == 1.0
    assert c.counters["ticks_rejected_out_of_order"] == 2


@pytest.mark.parametrize("stamp, left, right", [
    (float("nan"), 0, 0), (float("inf"), 0, 0), (1.02, 1.5, 0), (1.02, 0, None), (1.02, 2 ** 31, 0),
])
def test_non_finite_or_malformed_rejected(stamp, left, right):
    c = converter()
    c.push(1.0, 0, 0)
    assert c.push(stamp, left, right).status == encoders.NONFINITE
    assert c.counters["ticks_rejected_nonfinite"] == 1
    assert c.push(1.04, 1, 1).status == encoders.OK   # the reference reading survived


def test_numpy_integers_accepted():
    c = converter()
    c.push(1.0, np.int32(0), np.int32(0))
    assert c.push(1.02, np.int32(7), np.int32(7)).status == encoders.OK


# ---------------------------------------------------------------- acceleration (issue 20)

ACCEL_DRIVE = DriveGeometry(0.035, 0.24, 4096, 0.4, max_wheel_accel_m_s2=0.8)


def drive_profile(c, speeds_m_s, dt=0.02, glitch=None):
    """Push readings of wheels at ``speeds_m_s`` (one per period, both wheels); ``glitch``: (index,
    ticks) added to that one reading only. Returns the statuses and the distance the intervals cover."""
    c.push(0.0, 0, 0)
    travelled, statuses, covered = 0.0, [], 0.0
    for k, v in enumerate(speeds_m_s):
        travelled += v * dt
        extra = glitch[1] if glitch is not None and glitch[0] == k else 0
        result = c.push((k + 1) * dt, ticks_for(travelled) + extra, ticks_for(travelled) + extra)
        statuses.append(result.status)
        if result.status == encoders.OK:
            covered += result.interval.v_m_s * result.interval.dt_s
    return statuses, covered


def test_acceleration_at_the_drive_limit_passes():
    c = TickConverter(ACCEL_DRIVE, 1.5, 4)
    speeds = [min(0.4, 0.8 * 0.02 * (k + 1)) for k in range(40)] + [0.4] * 10
    statuses, _ = drive_profile(c, speeds)
    assert set(statuses) == {encoders.OK}
    assert c.counters["ticks_rejected_accel"] == 0


def test_a_step_beyond_the_acceleration_limit_is_refused_and_counted():
    """0 -> 0.3 m/s in one 20 ms reading is 15 m/s^2 (the drive does 0.8): below the jump limit
    (1.5 x 0.4 m/s), but no wheel does it."""
    c = TickConverter(ACCEL_DRIVE, 1.5, 4)
    statuses, _ = drive_profile(c, [0.0] * 5 + [0.3] * 5)
    assert statuses[5] == encoders.ACCEL
    assert c.counters["ticks_rejected_accel"] >= 1
    assert c.counters["ticks_rejected_jump"] == 0


def test_a_single_glitched_reading_costs_one_reading_not_its_motion():
    c = TickConverter(ACCEL_DRIVE, 1.5, 4)
    speeds = [0.2] * 20
    statuses, covered = drive_profile(c, speeds, glitch=(10, 40))   # 40 ticks = 2 mm, below the jump limit
    assert statuses[10] == encoders.ACCEL and statuses.count(encoders.ACCEL) == 1
    assert statuses[11] == encoders.OK
    # the first interval is the reference's; every later metre is covered by an accepted interval
    assert covered == pytest.approx(0.2 * 0.02 * 20, abs=3e-4)


def test_a_real_counter_move_restarts_the_reference_after_two_readings():
    c = TickConverter(ACCEL_DRIVE, 1.5, 4)
    c.push(0.0, 0, 0)
    for k in range(1, 6):
        assert c.push(0.02 * k, 100 * k, 100 * k).status == encoders.OK
    offset = 60   # the counters jump by 60 ticks and stay (below the jump limit of ~230)
    assert c.push(0.12, 600 + offset, 600 + offset).status == encoders.ACCEL
    assert c.push(0.14, 700 + offset, 700 + offset).status == encoders.ACCEL   # still off: restart here
    assert c.push(0.16, 800 + offset, 800 + offset).status == encoders.OK
    assert c.push(0.18, 900 + offset, 900 + offset).status == encoders.OK


def test_without_an_acceleration_limit_nothing_changes():
    c = TickConverter(DRIVE, 1.5, 4)   # max_wheel_accel_m_s2 = inf
    statuses, _ = drive_profile(c, [0.0] * 5 + [0.3] * 5)
    assert set(statuses) == {encoders.OK}
