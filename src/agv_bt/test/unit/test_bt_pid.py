"""The platform PID (SPEC Sec. 8): unit behaviour, anti-windup, and the closed loop through the tree.

The closed loop is simulated here: a servo that turns at its speed limit (robot.yaml), a camera at
its rate (robot.yaml) whose detections arrive with a latency, the tree ticked at 10 Hz by a fake
clock, and the bearing computed with the real camera chain (agv_common.device).
"""
import math
import random

import numpy as np
import pytest

from agv_bt import behaviours
from agv_bt.aiming import aim_angle, camera_bearing
from agv_bt.inputs import DeviceSighting
from agv_bt.params import BtParams, PidGains
from agv_bt.pid import PlatformPid, servo_limits_rad
from agv_bt.tree import PerceptionTree
from agv_common.config import default_paths, load_robot, load_scenario

HW = load_robot(default_paths()["robot"])
SCENARIO = load_scenario(default_paths()["scenario"])
LIMITS = servo_limits_rad(HW.servo)


def test_servo_limits_from_robot_yaml():
    assert LIMITS == pytest.approx((math.radians(-150.0), math.radians(150.0)))
    assert servo_limits_rad(HW.servo, 0.1)[1] == pytest.approx(math.radians(150.0) - 0.1)


def test_proportional_step_sign_and_size():
    pid = PlatformPid(PidGains(kp=0.8, ki=0.0), *LIMITS)
    # device right of the optical axis (bearing > 0): turn clockwise, by kp * bearing
    assert pid.update(0.2, 0.5, 1.0) == pytest.approx(0.5 - 0.8 * 0.2)


def test_same_image_is_not_counted_twice():
    pid = PlatformPid(PidGains(kp=0.8, ki=0.6), *LIMITS)
    first = pid.update(-0.05, 0.0, 1.0)
    assert pid.update(-0.05, 0.3, 1.0) == first           # same stamp: same goal
    assert pid.update(-0.05, 0.0, 0.9) == first           # older stamp: ignored
    assert pid.update(-0.05, 0.0, 1.1) == pytest.approx(0.8 * 0.05 + 0.6 * 0.05 * 0.1)


def test_integral_only_inside_band_and_limited():
    gains = PidGains(kp=0.5, ki=1.0, integral_limit_rad_s=0.02, integral_band_rad=0.1)
    pid = PlatformPid(gains, *LIMITS)
    pid.update(-0.5, 0.0, 0.0)
    pid.update(-0.5, 0.0, 0.1)                            # |e| = 0.5 outside the band: no integral
    assert pid.integral_rad_s == 0.0
    for k in range(2, 20):
        pid.update(-0.05, 0.0, 0.1 * k)
    assert pid.integral_rad_s == pytest.approx(0.02)      # clamped at the limit, not 18 * 0.005
    assert pid.last_goal_rad == pytest.approx(0.5 * 0.05 + 0.02)


def test_anti_windup_at_servo_limit_and_clamped_output():
    pid = PlatformPid(PidGains(kp=1.0, ki=1.0, integral_band_rad=0.2), -1.0, 1.0)
    for k in range(10):
        goal = pid.update(-0.1, 1.0, 0.1 * k)             # target beyond +1 rad: pinned at the limit
        assert goal == 1.0
    assert pid.integral_rad_s == 0.0                      # did not wind up while saturated
    assert pid.update(0.05, 0.95, 1.0) == pytest.approx(0.95 - 0.05 - 0.05 * 0.1)   # leaves the limit at once


def test_gap_restarts_the_pid():
    pid = PlatformPid(PidGains(kp=0.5, ki=1.0, kd=0.1, max_dt_s=0.5), *LIMITS)
    pid.update(-0.05, 0.0, 0.0)
    pid.update(-0.05, 0.0, 0.1)
    assert pid.integral_rad_s == pytest.approx(0.005)
    assert pid.update(-0.05, 0.0, 2.0) == pytest.approx(0.5 * 0.05)      # after a 1.9 s gap: P only
    assert pid.integral_rad_s == 0.0


class LoopSim:
    """Servo + camera + tree, stepped in sim time; the target is a device at base-frame azimuth phi(t)."""

    def __init__(self, tree, phi, distance_m=1.0, latency_s=0.04, noise_rad=0.003, seed=3):
        self.tree, self.phi, self.distance_m = tree, phi, distance_m
        self.latency_s, self.noise_rad = latency_s, noise_rad
        self.rng = random.Random(seed)
        self.theta = 0.0
        self.goal = 0.0
        self.log = []                                      # (t, active, true aim error rad)

    def target(self, t):
        a = self.phi(t)
        return np.array([self.distance_m * math.cos(a), self.distance_m * math.sin(a), HW.cube.center_z_m])

    def run(self, t_end_s, dt_s=0.002, tick_s=0.1):
        pending, t, next_image, next_tick = [], 0.0, 0.0, 0.0
        while t < t_end_s:
            if t >= next_image:
                bearing = camera_bearing(self.target(t), self.theta, HW) + self.rng.gauss(0.0, self.noise_rad)
                pending.append((t + self.latency_s, DeviceSighting(4, t, bearing, self.distance_m, self.theta)))
                next_image += 1.0 / HW.camera.rate_hz
            while pending and pending[0][0] <= t:
                self.tree.inputs.add_sighting(pending.pop(0)[1])
            if t >= next_tick - 1e-9:
                goal, active = self.tree.tick(t)
                self.goal = self.goal if goal is None else goal
                self.log.append((t, active, aim_angle(self.target(t), HW) - self.theta))
                next_tick += tick_s
            step = HW.servo.max_speed_rad_s * dt_s
            self.theta += min(max(self.goal - self.theta, -step), step)
            self.tree.inputs.set_platform_angle(self.theta)
            t += dt_s
        return self.log


def tracking_errors(log):
    start = next(t for t, active, _ in log if active == behaviours.LOOK_CLOSEST_ROBOT)
    return start, [(t - start, e) for t, active, e in log if active == behaviours.LOOK_CLOSEST_ROBOT]


@pytest.mark.parametrize("phi, initial_min", [(-0.5, 1.9), (0.8, 0.6)])
def test_closed_loop_step_converges_without_overshoot(phi, initial_min):
    """After 5 s on landmark 1 (theta_p ~ 1.5 rad) the tree tracks a robot standing at azimuth phi."""
    tree = PerceptionTree(BtParams(target_policy="closest"), SCENARIO.landmarks.items, HW)
    tree.inputs.set_pose(0.5, 1.2, 0.0)
    log = LoopSim(tree, phi=lambda t: phi).run(9.5)
    start, errors = tracking_errors(log)
    assert start == pytest.approx(5.0, abs=0.11)
    initial = errors[0][1]
    assert initial < -initial_min                           # a large step, negative direction
    overshoot = max(e for _, e in errors)                   # error of the opposite sign
    assert overshoot < 0.025                                # camera noise is 0.003 rad (1 sigma)
    settled = [abs(e) for t, e in errors if t >= 1.0]
    assert max(settled) < 0.02
    assert len(settled) >= 30


def test_closed_loop_follows_a_turning_robot():
    """A robot circling the observer at 0.4 rad/s, 0.5 m away: a small lag once the integral has built up.

    The goal changes only at the 10 Hz tick while the robot moves 0.04 rad per tick, so single
    samples see up to that much; the mean lag is what the integral removes.
    """
    params = BtParams(landmarks_duration_s=0.5, track_duration_s=5.0, target_policy="closest")
    tree = PerceptionTree(params, SCENARIO.landmarks.items, HW)
    tree.inputs.set_pose(0.5, 1.2, 0.0)
    log = LoopSim(tree, phi=lambda t: -1.0 + 0.4 * t, distance_m=0.5).run(5.4)
    _, errors = tracking_errors(log)
    lag = [abs(e) for t, e in errors if t >= 2.0]
    assert len(lag) >= 20
    assert np.mean(lag) < 0.02
    assert max(lag) < 0.045


def test_closed_loop_without_integral_lags_more():
    """The integral is what removes the lag: with ki = 0 the same turning robot is followed worse."""
    results = []
    for ki in (0.0, 1.0):
        params = BtParams(landmarks_duration_s=0.5, pid=PidGains(ki=ki), target_policy="closest")
        tree = PerceptionTree(params, SCENARIO.landmarks.items, HW)
        tree.inputs.set_pose(0.5, 1.2, 0.0)
        _, errors = tracking_errors(LoopSim(tree, phi=lambda t: -1.0 + 0.4 * t, distance_m=0.5).run(5.4))
        results.append(np.mean([abs(e) for t, e in errors if t >= 2.0]))
    assert results[0] > 0.07
    assert results[1] < 0.3 * results[0]
