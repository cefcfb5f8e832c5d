"""One control step: virtual robot, APF and tracking law together (SPEC Secs. 9-10, Eqs. 50-63).

ROS-free: the node feeds the EKF pose, the time since the start signal and the obstacles.
"""
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from agv_apf_control.params import ControlParams
from agv_apf_control.potential import Obstacle, total_gradient
from agv_apf_control.tracking import TrackingError, scale_velocity, tracking_error, tracking_law
from agv_apf_control.virtual_robot import Reference, VirtualRobot


@dataclass(frozen=True)
class ControlOutput:
    """Everything one step computed: the command and the internals for ``control/state``."""
    reference: Reference
    error: TrackingError
    apf_gradient: Tuple[float, float]     # Eq. 56 sum, global frame
    v_m_s: float                          # commanded, after scaling
    omega_rad_s: float
    active_obstacles: List[int]           # robot ids, -k for static obstacle k, inside R


class Controller:
    """Virtual-leader tracking with APF collision avoidance for one robot."""

    def __init__(self, params: ControlParams, virtual_robot: VirtualRobot, fixed_obstacles: Sequence[Obstacle] = ()):
        self.params = params
        self.virtual_robot = virtual_robot
        self.fixed_obstacles = list(fixed_obstacles)

    def step(self, robot_pose, t_s: Optional[float], moving_obstacles: Sequence[Obstacle] = ()) -> ControlOutput:
        """Command for ``robot_pose`` (x_m, y_m, theta_rad, map) at ``t_s`` s after the start.

        ``t_s`` None means the start signal has not come: the virtual robot waits at its start pose
        and the command is zero (the robot holds still).
        """
        p = self.params
        reference = self.virtual_robot.reference(t_s)
        gx, gy, active = total_gradient(robot_pose[:2], list(self.fixed_obstacles) + list(moving_obstacles),
                                        p.max_slope_per_m, p.apf_gain)
        error = tracking_error(reference.pose, robot_pose, (gx, gy), p.max_position_error_m)
        if t_s is None:
            return ControlOutput(reference, error, (gx, gy), 0.0, 0.0, active)
        v, omega = tracking_law(error, reference.v_m_s, reference.omega_rad_s, p.k1, p.k2, p.k3)
        v, omega = scale_velocity(v, omega, p.max_v_m_s, p.max_omega_rad_s, p.max_wheel_speed_m_s,
                                  p.wheel_separation_m)
        return ControlOutput(reference, error, (gx, gy), v, omega, active)
