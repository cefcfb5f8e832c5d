"""Landmark aiming (SPEC Sec. 11): the camera chain puts the chosen diamond on the optical axis."""
import dataclasses
import math

import numpy as np
import pytest

from agv_bt.aiming import aim_angle, camera_bearing, candidate_aims, landmark_aim, point_in_base
from agv_bt.pid import servo_limits_rad
from agv_common.config import default_paths, load_robot, load_scenario

HW = load_robot(default_paths()["robot"])
LANDMARKS = load_scenario(default_paths()["scenario"]).landmarks.items
LIMITS = servo_limits_rad(HW.servo, 0.05)


def off_axis_hardware():
    """A camera mounted 4 cm left of the platform axis and an axis 2 cm ahead of the axle."""
    camera = dataclasses.replace(HW.camera, mount_xyz_m=(0.03, 0.04, 0.08))
    return dataclasses.replace(HW, camera=camera, axis_xy_m=(0.02, 0.0))


def test_point_in_base():
    p = point_in_base((1.0, 2.0, math.pi / 2), (1.0, 3.0, 0.3))
    assert p == pytest.approx([1.0, 0.0, 0.3], abs=1e-12)


def test_camera_bearing_sign_matches_device_detection():
    assert camera_bearing(np.array([1.0, -0.1, 0.3]), 0.0, HW) > 0.0   # right of the axis: > 0
    assert camera_bearing(np.array([1.0, 0.1, 0.3]), 0.0, HW) < 0.0


@pytest.mark.parametrize("hardware", [HW, off_axis_hardware()])
@pytest.mark.parametrize("point", [(1.0, 0.5, 0.3), (-0.4, 1.0, 0.5), (0.3, -2.0, 0.2)])
def test_aim_angle_puts_point_on_optical_axis(hardware, point):
    theta = aim_angle(np.array(point), hardware)
    assert abs(camera_bearing(np.array(point), theta, hardware)) < 1e-6


def test_off_axis_mount_changes_the_angle():
    point = np.array([0.5, 0.5, 0.3])
    assert abs(aim_angle(point, off_axis_hardware()) - math.pi / 4) > 0.02
    assert aim_angle(point, HW) == pytest.approx(math.pi / 4, abs=1e-9)   # mount on the axis: the azimuth


def test_landmark_aim_numbers():
    aim = landmark_aim((0.5, 1.2, 0.0), LANDMARKS[0], HW)     # landmark 1 at (0.6, 3.0, 0.33)
    assert aim.theta_p_rad == pytest.approx(math.atan2(1.8, 0.1), abs=1e-9)
    camera = np.array([0.5 + 0.03 * math.cos(aim.theta_p_rad), 1.2 + 0.03 * math.sin(aim.theta_p_rad), 0.33])
    assert aim.distance_m == pytest.approx(np.linalg.norm(np.array([0.6, 3.0, 0.33]) - camera), abs=1e-9)
    assert aim.view_angle_rad == pytest.approx(math.atan2(0.1, 1.8), abs=2e-3)


def test_best_landmark_is_the_squarest_in_range():
    aims = candidate_aims((0.5, 1.2, 0.0), LANDMARKS, HW, LIMITS, 5.0, 1.05)
    assert aims[0].landmark_id == 1                             # almost straight ahead of the wall
    assert [a.landmark_id for a in aims][:3] == [1, 2, 3]
    assert all(a.view_angle_rad <= 1.05 for a in aims)
    # robot 2's start, heading -x: the wall is on its right, landmark 5 squarely there
    aims = candidate_aims((3.5, 1.9, math.pi), LANDMARKS, HW, LIMITS, 5.0, 1.05)
    assert aims[0].landmark_id == 5
    assert aims[0].theta_p_rad == pytest.approx(-math.pi / 2 + math.atan2(0.1, 1.1), abs=1e-6)


def test_out_of_servo_range_and_far_landmarks_are_not_candidates():
    # facing away from the wall (-y), 2.8 m from it: every landmark within 27 deg of straight behind,
    # beyond the servo's +-147 deg (150 minus the margin)
    assert candidate_aims((2.0, 0.2, -math.pi / 2), LANDMARKS, HW, LIMITS, 5.0, 1.05) == []
    wide = servo_limits_rad(HW.servo, 0.0)
    assert [a.landmark_id for a in candidate_aims((2.0, 0.2, -math.pi / 2), LANDMARKS, HW, wide, 5.0, 1.05)] == []
    # facing -y but at 45 deg left: landmarks on the left-behind within range only
    aims = candidate_aims((2.0, 1.0, -math.pi / 4), LANDMARKS, HW, LIMITS, 5.0, 1.05)
    assert aims and all(LIMITS[0] <= a.theta_p_rad <= LIMITS[1] for a in aims)
    near = candidate_aims((0.5, 1.2, 0.0), LANDMARKS, HW, LIMITS, 2.0, 1.05)
    assert [a.landmark_id for a in near] == [1, 2]


def test_a_diamond_too_close_to_fit_the_image_is_not_a_candidate():
    from agv_bt.aiming import diamond_corners_map, diamond_fits
    from agv_common.device import diamond_side_m
    side = diamond_side_m(load_scenario(default_paths()["scenario"]).landmarks)
    lm3 = [lm for lm in LANDMARKS if lm.id == 3][0]                    # (2.0, 3.0), facing -y
    corners = diamond_corners_map(lm3, side)
    assert np.ptp(corners[:, 0]) == pytest.approx(side) and np.ptp(corners[:, 2]) == pytest.approx(side)
    assert np.allclose(corners[:, 1], 3.0)                             # in the wall plane
    near, far = (2.0, 2.63, math.pi / 2), (2.0, 1.5, math.pi / 2)      # 0.37 m and 1.5 m from the wall, facing it
    assert not diamond_fits(near, lm3, landmark_aim(near, lm3, HW).theta_p_rad, HW, side, 4.0)
    assert diamond_fits(far, lm3, landmark_aim(far, lm3, HW).theta_p_rad, HW, side, 4.0)
    without = [a.landmark_id for a in candidate_aims(near, LANDMARKS, HW, LIMITS, 5.0, 1.05)]
    checked = [a.landmark_id for a in candidate_aims(near, LANDMARKS, HW, LIMITS, 5.0, 1.05, side, 4.0)]
    assert without[0] == 3 and 3 not in checked                        # the square one is cut by the border
    assert checked == [i for i in without if i != 3]                    # the oblique ones further away stay
    assert [a.landmark_id for a in candidate_aims(far, LANDMARKS, HW, LIMITS, 5.0, 1.05, side, 4.0)][0] == 3
