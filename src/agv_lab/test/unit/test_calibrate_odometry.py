"""calibrate_odometry on a simulated bag with known wheel errors recovers them."""
import math

import numpy as np
import pytest

from calibration_sim import HW, drive_path, effective_radii, lab, script_main, write_bag

from agv_common import config

from agv_lab.calibration import odometry

RADIUS_BOUND_FRAC = 0.002       # recovered effective radius within 0.2 % of the truth
SEPARATION_BOUND_FRAC = 0.005   # separation within 0.5 %


def test_unwrap_ticks_crosses_the_int32_edge():
    counts = [2 ** 31 - 2, 2 ** 31 - 1, -2 ** 31, -2 ** 31 + 3]
    assert list(odometry.unwrap_ticks(counts)) == [2 ** 31 - 2, 2 ** 31 - 1, 2 ** 31, 2 ** 31 + 3]


def test_a_straight_run_alone_is_refused():
    t = np.arange(0, 10, 0.02)
    ticks = np.column_stack([t, t * 1000, t * 1000])
    truth = np.column_stack([t, 0.05 * t, 0 * t, 0 * t])
    with pytest.raises(odometry.CalibrationError, match="separable"):
        odometry.fit_odometry(ticks, truth, 4096)


def test_recovers_injected_wheel_errors_from_a_bag(tmp_path):
    block = lab(seed=7, wheel_radius_std_frac=0.01, wheel_separation_std_frac=0.02)
    ticks, truth, robot = drive_path(2, block)
    bag = str(tmp_path / "odom.bag")
    write_bag(bag, 2, ticks, truth)
    out = str(tmp_path / "robot2.yaml")
    assert script_main("calibrate_odometry")([bag, "--robot", "2", "--out", out]) == 0
    calibrated = config.load_robot(out)
    cal = odometry.fit_odometry(ticks, truth, HW.drive.ticks_per_revolution)
    r_left, r_right = effective_radii(robot)
    nominal_err = abs(HW.drive.wheel_separation_m / robot.drive.true_separation - 1.0)
    assert nominal_err > 3 * SEPARATION_BOUND_FRAC                          # the injected error is real
    assert abs(cal.wheel_radius_left_m / r_left - 1.0) < RADIUS_BOUND_FRAC
    assert abs(cal.wheel_radius_right_m / r_right - 1.0) < RADIUS_BOUND_FRAC
    assert abs(cal.wheel_separation_m / robot.drive.true_separation - 1.0) < SEPARATION_BOUND_FRAC
    assert calibrated.drive.wheel_radius_m == pytest.approx(cal.wheel_radius_m, abs=1e-6)
    assert calibrated.drive.wheel_separation_m == pytest.approx(cal.wheel_separation_m, abs=1e-6)
    assert calibrated.camera == HW.camera                                     # nothing else changed
    assert math.isfinite(cal.std[2]) and cal.std[2] < 0.002
