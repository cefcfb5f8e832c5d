"""calibrate_mount on a simulated bag with known mount and servo zero errors recovers the camera chain."""
import math

import numpy as np

from calibration_sim import HW, SCENARIO, lab, run_on_wall_bag

from agv_common import config, device
from agv_common.transforms import make_T, rot_z

POSITION_BOUND_M = 0.002      # the optical centre on the platform within 2 mm of the truth
ROTATION_BOUND_RAD = 0.003    # its rotation within 0.17 deg
CAMERA_ONLY = dict(distortion_mean=(0.0,) * 5, distortion_std=(0.0,) * 5, focal_std_frac=0.0,
                   principal_point_std_px=0.0, landmark_xyz_std_m=0.0, landmark_yaw_std_rad=0.0, marker_xyz_std_m=0.0,
                   marker_rpy_std_rad=0.0, wheel_radius_std_frac=0.0, wheel_separation_std_frac=0.0)
POSES = [(x, y, math.pi / 2) for x in (1.0, 2.0, 2.8) for y in (1.9, 2.4)]
ANGLES = tuple(np.linspace(-0.6, 0.6, 7))


def _rotation_angle(R):
    return math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))


def test_recovers_injected_mount_and_servo_zero_from_a_bag(tmp_path):
    block = lab(seed=8, mount_xyz_std_m=0.006, mount_rpy_std_rad=0.02, servo_zero_std_rad=0.03, **CAMERA_ONLY)
    out, robot = run_on_wall_bag(tmp_path, "calibrate_mount", block, POSES, ANGLES)
    calibrated = config.load_robot(out)
    # the truth seen from the reported platform angle: servo zero turns the whole mount
    truth = make_T(rot_z(robot.truth.servo_zero_rad), np.zeros(3)) @ device.T_platform_camera(robot.truth.hardware)
    nominal, got = device.T_platform_camera(HW), device.T_platform_camera(calibrated)
    assert _rotation_angle(nominal[:3, :3].T @ truth[:3, :3]) > 5 * ROTATION_BOUND_RAD   # the errors are real
    assert np.linalg.norm(got[:3, 3] - truth[:3, 3]) < POSITION_BOUND_M
    assert _rotation_angle(got[:3, :3].T @ truth[:3, :3]) < ROTATION_BOUND_RAD
    assert calibrated.camera.fx_px == HW.camera.fx_px and SCENARIO.landmarks.items
    # the fitted sum split by a known zero (calibrate_device measures it): the mount alone
    import dataclasses
    from agv_lab.calibration import mount
    xyz, rpy = mount.without_servo_zero(calibrated.camera.mount_xyz_m, calibrated.camera.mount_rpy_rad,
                                        robot.truth.servo_zero_rad)
    alone = device.T_platform_camera(dataclasses.replace(calibrated, camera=dataclasses.replace(
        calibrated.camera, mount_xyz_m=xyz, mount_rpy_rad=rpy)))
    true_mount = device.T_platform_camera(robot.truth.hardware)
    assert np.linalg.norm(alone[:3, 3] - true_mount[:3, 3]) < POSITION_BOUND_M
    assert _rotation_angle(alone[:3, :3].T @ true_mount[:3, :3]) < ROTATION_BOUND_RAD
    assert _rotation_angle(got[:3, :3].T @ true_mount[:3, :3]) > 5 * ROTATION_BOUND_RAD     # the zero was in it
