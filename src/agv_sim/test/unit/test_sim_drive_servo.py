"""Drive, encoder and AX-12A models: unicycle motion within the lag, ticks back to distance
within the slip model, servo limits, speed and quantization."""
import math

import numpy as np
import pytest

from agv_common import config

from agv_sim.drive import DiffDrive, unicycle_step, wrap_int32
from agv_sim.params import DriveParams, ServoParams
from agv_sim.servo import AX12Servo, angle_to_raw, raw_to_angle

IDEAL = DriveParams(wheel_radius_error=(0.0, 0.0), wheel_separation_error=0.0, slip_mean=0.0, slip_std=0.0,
                    cmd_timeout_s=100.0)


@pytest.fixture(scope="module")
def hw():
    return config.load_robot(config.default_paths()["robot"])


def run(drive, seconds):
    for _ in range(int(round(seconds / drive.dt_s))):
        drive.step()


def test_unicycle_step_is_exact_on_a_circle():
    pose = (1.0, 2.0, 0.3)
    p = pose
    for _ in range(100):
        p = unicycle_step(p, 0.2, 0.5, 0.01)
    radius = 0.2 / 0.5
    centre = (1.0 - radius * math.sin(0.3), 2.0 + radius * math.cos(0.3))
    assert math.hypot(p[0] - centre[0], p[1] - centre[1]) == pytest.approx(radius, abs=1e-12)
    assert p[2] == pytest.approx(0.3 + 0.5, abs=1e-12)


def fit_circle(points):
    """Least-squares circle (centre, radius) through points (N, 2) (Kasa fit)."""
    A = np.column_stack([2.0 * points, np.ones(len(points))])
    b = (points ** 2).sum(axis=1)
    cx, cy, c = np.linalg.lstsq(A, b, rcond=None)[0]
    return np.array([cx, cy]), math.sqrt(c + cx * cx + cy * cy)


def test_constant_cmd_vel_moves_like_the_unicycle_within_the_lag(hw):
    v, omega, seconds = 0.10, 0.30, 8.0
    start = (0.5, 1.0, 0.2)
    drive = DiffDrive(hw.drive, IDEAL, start)
    drive.set_cmd(v, omega)
    run(drive, 1.0)
    points = []
    for _ in range(70):
        run(drive, 0.1)
        points.append(drive.pose[:2])
    assert drive.v_m_s == pytest.approx(v, abs=1e-9) and drive.omega_rad_s == pytest.approx(omega, abs=1e-9)
    centre, radius = fit_circle(np.array(points))
    assert radius == pytest.approx(v / omega, abs=1e-6)                  # Eq. 53: a circle of v / omega
    ideal_centre = (start[0] - v / omega * math.sin(start[2]), start[1] + v / omega * math.cos(start[2]))
    assert np.linalg.norm(centre - ideal_centre) < 0.005                 # the start transient shifts it by mm
    # the first-order lag delays the motion by tau (plus a little for the acceleration limit)
    delay = seconds - (drive.pose[2] - start[2]) / omega
    assert IDEAL.lag_time_constant_s - 0.005 < delay < IDEAL.lag_time_constant_s + 0.05


def test_wheel_speed_limit_and_cmd_timeout(hw):
    p = DriveParams(wheel_radius_error=(0.0, 0.0), slip_mean=0.0, slip_std=0.0, cmd_timeout_s=1.5)
    drive = DiffDrive(hw.drive, p, (0, 0, 0))
    drive.set_cmd(1.0, 0.0)
    run(drive, 1.4)
    assert drive.v_m_s == pytest.approx(hw.drive.max_wheel_speed_m_s, abs=1e-5)
    run(drive, 2.0)                      # no new command for longer than cmd_timeout_s
    assert abs(drive.v_m_s) < 1e-6


def test_ticks_integrate_back_to_distance_exactly_without_slip(hw):
    drive = DiffDrive(hw.drive, IDEAL, (0, 0, 0))
    drive.set_cmd(0.2, 0.4)
    run(drive, 5.0)
    per_tick = 2.0 * math.pi * hw.drive.wheel_radius_m / hw.drive.ticks_per_revolution
    for ticks, ground in zip(drive.ticks(), drive.ground_distance):
        assert abs(ticks * per_tick - ground) <= per_tick


def test_ticks_integrate_back_to_distance_within_the_slip_model(hw):
    p = DriveParams()
    seconds = 30.0
    drive = DiffDrive(hw.drive, p, (0, 0, 0), np.random.default_rng(3))
    for _ in range(int(seconds / 0.5)):
        drive.set_cmd(0.2, 0.0)
        run(drive, 0.5)
    per_tick = 2.0 * math.pi * hw.drive.wheel_radius_m / hw.drive.ticks_per_revolution
    odometry = np.array(drive.ticks()) * per_tick                 # what the EKF integrates (nominal radius)
    true_scale = 1.0 + np.array(p.wheel_radius_error)
    kept = drive.ground_distance / (odometry * true_scale)        # 1 - mean slip over the run
    # the mean of an Ornstein-Uhlenbeck slip over T has std slip_std * sqrt(2 tau / T)
    bound = 4.0 * p.slip_std * math.sqrt(2.0 * p.slip_correlation_s / seconds) + 1e-3
    assert np.all(np.abs(kept - (1.0 - p.slip_mean)) < bound)
    assert np.all(np.abs(drive.ground_distance - odometry) > 1e-3)   # dead reckoning does drift


def test_tick_counters_wrap_like_int32():
    assert wrap_int32(2 ** 31) == -2 ** 31
    assert wrap_int32(-2 ** 31 - 1) == 2 ** 31 - 1
    assert wrap_int32(12345) == 12345


def test_servo_mapping_and_clamping(hw):
    s = hw.servo
    assert angle_to_raw(0.0, s) == 512 and raw_to_angle(512, s) == 0.0
    assert angle_to_raw(math.radians(200.0), s) == 1023          # +150 deg is raw 1024, past the register
    assert angle_to_raw(math.radians(-200.0), s) == 0
    assert raw_to_angle(0, s) == pytest.approx(math.radians(-150.0))
    assert math.degrees(s.rad_per_step) == pytest.approx(300.0 / 1024.0)


def test_servo_moves_at_its_speed_to_a_quantized_goal(hw):
    servo = AX12Servo(hw.servo, ServoParams())
    servo.set_goal(math.radians(90.0))
    for _ in range(25):
        servo.step(0.01)
    assert servo.theta_rad == pytest.approx(0.25 * hw.servo.max_speed_rad_s, abs=1e-9)   # speed-limited
    for _ in range(100):
        servo.step(0.01)
    goal_raw = round(512 + math.radians(90.0) / hw.servo.rad_per_step)
    assert servo.feedback_raw() == goal_raw
    assert servo.feedback_rad() == pytest.approx((goal_raw - 512) * hw.servo.rad_per_step)
    servo.set_goal(math.radians(400.0))            # clamped, never wrapped
    for _ in range(200):
        servo.step(0.01)
    assert servo.feedback_rad() == pytest.approx((1023 - 512) * hw.servo.rad_per_step)


def test_servo_feedback_is_quantized(hw):
    servo = AX12Servo(hw.servo, ServoParams(), theta_rad=math.radians(10.1))
    step = hw.servo.rad_per_step
    assert servo.feedback_rad() / step == pytest.approx(round(servo.feedback_rad() / step))
    assert abs(servo.feedback_rad() - math.radians(10.1)) <= step / 2.0
