"""One robot's simulated hardware: base, encoders, servo, camera and their output schedule (no ROS).

``SimRobot.advance_to(t)`` integrates the drive (and the modelled servo) in fixed physics steps up
to t; it never skips a step, however late it is called. ``due_outputs(t)`` says which sensors
publish at t (each at its own rate). ``render(t)`` draws the camera image at t: this robot's own
true pose and platform angle at t, the other robots extrapolated from their last known states to
t (held after ``others_max_extrapolation_s``), so an image shows the scene of its own stamp.
"""
import math

import numpy as np

from agv_common.transforms import T_from_pose2d

from agv_sim import imperfections as imp_mod
from agv_sim.drive import DiffDrive
from agv_sim.occlusion import Occlusions
from agv_sim.render import CameraRenderer
from agv_sim.servo import AX12Servo
from agv_sim.world import RobotState, extrapolate

TICKS, ANGLE, CAMERA = "wheel_ticks", "platform_angle", "camera"


def true_start_pose(initial_pose, std_xy_m, std_theta_rad, rng):
    """Scenario initial pose plus the placement error (the scenario pose is not ground truth)."""
    x, y, theta = initial_pose
    dx, dy = rng.normal(0.0, std_xy_m, size=2) if std_xy_m > 0.0 else (0.0, 0.0)
    dth = rng.normal(0.0, std_theta_rad) if std_theta_rad > 0.0 else 0.0
    return (x + float(dx), y + float(dy), theta + float(dth))


def cmd_vel_problem(v_m_s, omega_rad_s, drive, reject_factor):
    """Why a cmd_vel (v in m/s, omega in rad/s) is malformed, or None when it may be applied.

    Non-finite values, and magnitudes beyond ``reject_factor`` times what the wheels can reach
    (|v| <= max_wheel_speed_m_s, |omega| <= 2 max_wheel_speed_m_s / wheel_separation_m,
    ``drive``: config.Drive), are malformed. Anything below is a real (maybe saturating) command,
    which the drive model clips to the wheel speed limit."""
    if not (math.isfinite(v_m_s) and math.isfinite(omega_rad_s)):
        return "non-finite (%r, %r)" % (v_m_s, omega_rad_s)
    v_max = reject_factor * drive.max_wheel_speed_m_s
    omega_max = reject_factor * 2.0 * drive.max_wheel_speed_m_s / drive.wheel_separation_m
    if abs(v_m_s) > v_max or abs(omega_rad_s) > omega_max:
        return "(%r m/s, %r rad/s) beyond |v| <= %.3g m/s, |omega| <= %.3g rad/s" % (v_m_s, omega_rad_s, v_max,
                                                                                 omega_max)
    return None


class Schedule:
    """Fires at a fixed rate in simulated time; after a gap it resumes without bursts."""

    def __init__(self, rate_hz, start_s=0.0):
        self.period_s = 1.0 / rate_hz
        self.next_s = start_s

    def due(self, t_s):
        if t_s + 1e-9 < self.next_s:
            return False
        self.next_s += self.period_s
        if self.next_s <= t_s:
            self.next_s = t_s + self.period_s
        return True


class SimRobot:
    """``hardware``: config.RobotHardware (nominal); ``scenario``: config.Scenario; ``params``:
    SimParams; ``imperfections``: agv_sim.imperfections.Imperfections (the lab's errors; none by
    default). The drive, servo and camera follow the TRUE robot (``self.truth``), every output is
    what the real sensors would report."""

    def __init__(self, robot_id, hardware, scenario, params, start_s=0.0, render=True, imperfections=None):
        self.robot_id, self.hardware, self.params = robot_id, hardware, params
        self.imperfections = imperfections or imp_mod.Imperfections()
        truths = {r.id: imp_mod.draw_robot(self.imperfections, r.id, hardware) for r in scenario.robots}
        self.truth = truths.get(robot_id) or imp_mod.draw_robot(self.imperfections, robot_id, hardware)
        seeds = np.random.SeedSequence(params.hardware.seed * 1000 + robot_id).spawn(4)
        self.rng_place, rng_drive, rng_servo, self.rng_camera = (np.random.default_rng(s) for s in seeds)
        hp = params.hardware
        pose = true_start_pose(scenario.robot(robot_id).initial_pose, hp.placement_std_xy_m,
                               hp.placement_std_theta_rad, self.rng_place)
        self.drive = DiffDrive(hardware.drive, imp_mod.true_drive_params(params.drive, self.truth), pose, rng_drive)
        self.servo = AX12Servo(hardware.servo, params.servo, 0.0, rng_servo)
        self.external_servo = hp.servo == "external"
        self.t_s = start_s
        self.renderer = CameraRenderer(self.truth.hardware, imp_mod.true_scenario(self.imperfections, scenario),
                                       params.render, {rid: t.hardware for rid, t in truths.items()}) \
            if render else None
        self.others = {}
        self.occlusions = Occlusions()
        self.schedules = {TICKS: Schedule(hp.ticks_rate_hz), ANGLE: Schedule(hp.angle_rate_hz),
                          CAMERA: Schedule(hardware.camera.rate_hz)}
        self.start_at(start_s)
        self.applied_push_stamps = set()

    def start_at(self, t_s):
        """Set the simulated time of the first step (the node's first clock reading)."""
        self.t_s = t_s
        for schedule in self.schedules.values():
            schedule.next_s = t_s
        # the first frame one period in: by then the world has told us where the others are
        self.schedules[CAMERA].next_s = t_s + self.schedules[CAMERA].period_s

    # ------------------------------------------------------------------ inputs

    def cmd_problem(self, v_m_s, omega_rad_s):
        """Why a cmd_vel must be rejected (cmd_vel_problem), or None."""
        return cmd_vel_problem(v_m_s, omega_rad_s, self.hardware.drive, self.params.hardware.cmd_reject_factor)

    def set_cmd(self, v_m_s, omega_rad_s):
        self.drive.set_cmd(v_m_s, omega_rad_s)

    def set_goal_angle(self, goal_rad):
        self.servo.set_goal(goal_rad)

    def set_external_angle(self, theta_rad):
        """servo: external - the firmware's platform/joint_states is the true platform angle."""
        self.servo.theta_rad = float(theta_rad)

    def set_occlusions(self, occlusions):
        """agv_sim.occlusion.Occlusions: landmarks and robots this camera must not see from now on."""
        self.occlusions = occlusions

    def update_others(self, states):
        """World state: the other robots' states, and the push the world applied to this one."""
        for s in states:
            if s.robot_id != self.robot_id:
                if s.robot_id not in self.others or s.stamp_s >= self.others[s.robot_id].stamp_s:
                    self.others[s.robot_id] = s
            elif (s.push_x or s.push_y) and s.stamp_s not in self.applied_push_stamps:
                self.applied_push_stamps = {s.stamp_s}
                self.drive.displace(s.push_x, s.push_y)

    # ------------------------------------------------------------------ time

    def advance_to(self, t_s):
        """Integrate fixed physics steps until t_s; returns the number of steps taken."""
        dt = self.drive.dt_s
        n = int(math.floor((t_s - self.t_s) / dt + 1e-6))
        for _ in range(max(n, 0)):
            self.drive.step()
            if not self.external_servo:
                self.servo.step(dt)
            self.t_s += dt
        return max(n, 0)

    def due_outputs(self, t_s):
        return [name for name in (TICKS, ANGLE, CAMERA)
                if not (name == ANGLE and self.external_servo) and self.schedules[name].due(t_s)]

    # ------------------------------------------------------------------ outputs

    def true_platform_angle(self):
        """The platform's true angle: the servo's own (reported) angle plus its zero offset, rad."""
        return self.servo.theta_rad + self.truth.servo_zero_rad

    def state(self, stamp_s):
        x, y, theta = self.drive.pose
        return RobotState(self.robot_id, stamp_s, x, y, theta, self.drive.v_m_s, self.drive.omega_rad_s,
                          self.true_platform_angle(), self.servo.rate_rad_s)

    def others_at(self, t_s):
        """[(robot_id, pose2d, theta_p)] of the other robots extrapolated to t_s."""
        max_s = self.params.hardware.others_max_extrapolation_s
        return [(rid,) + extrapolate(s, t_s, max_s) for rid, s in sorted(self.others.items())]

    def T_map_camera(self):
        """The true optical frame in map (true pose, platform angle and camera mount)."""
        return T_from_pose2d(self.drive.pose) @ self.truth.T_base_camera(self.true_platform_angle())

    def render(self, t_s, noisy=True):
        """The camera frame at t_s, without the landmarks and robots occluded for this robot."""
        hidden_landmarks, hidden_robots = self.occlusions.hidden_for(self.robot_id)
        others = [o for o in self.others_at(t_s) if o[0] not in hidden_robots]
        image = self.renderer.render(self.T_map_camera(), others, self.rng_camera if noisy else None,
                                     hidden_landmarks=hidden_landmarks)
        yaw_rate = self.drive.omega_rad_s + self.servo.rate_rad_s
        return imp_mod.motion_blur(image, yaw_rate, self.truth.hardware.camera.fx_px,
                                   self.imperfections.motion_blur_exposure_s)
