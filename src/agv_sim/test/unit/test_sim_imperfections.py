"""The imperfect lab: the block's parsing, its seeded draws, and every injected error in the outputs."""
import dataclasses
import math

import cv2
import numpy as np
import pytest

from agv_common import config, device, textures
from agv_common.transforms import T_from_pose2d, inv_T

from sim_vision_helpers import aruco_detector, refine_quad

from agv_sim import imperfections as imp
from agv_sim.hardware import SimRobot
from agv_sim.params import SimParamError, SimParams
from agv_sim.render import CameraRenderer

HW = config.load_robot(config.default_paths()["robot"])
SCENARIO = config.load_scenario(config.default_paths()["scenario"])
ZERO = {f.name: (0.0,) * 5 if f.name.startswith("distortion") else 0.0 for f in dataclasses.fields(imp.Spreads)}


def only(**spreads):
    """An enabled block with every spread zero but ``spreads`` (one error at a time)."""
    values = dict(ZERO, **spreads)
    return imp.imperfections_from_scenario({"imperfections": {"enabled": True, "seed": 3, "spreads": values}})


def test_absent_or_disabled_block_is_the_nominal_lab():
    for d in ({}, {"imperfections": {"enabled": False, "spreads": {"focal_std_frac": 0.1}}}):
        block = imp.imperfections_from_scenario(d)
        truth = imp.draw_robot(block, 1, HW)
        assert truth.hardware is HW and truth.servo_zero_rad == 0.0
        assert imp.true_scenario(block, SCENARIO) is SCENARIO


def test_bad_blocks_are_rejected_naming_the_key():
    with pytest.raises(SimParamError, match="focal"):
        imp.imperfections_from_scenario({"imperfections": {"spreads": {"focal_std_frac": -1}}})
    with pytest.raises(SimParamError, match="bogus"):
        imp.imperfections_from_scenario({"imperfections": {"bogus": 1}})
    with pytest.raises(SimParamError, match="camera_info"):
        imp.imperfections_from_scenario({"imperfections": {"camera_info": "maybe"}})
    with pytest.raises(SimParamError, match="distortion_std"):
        imp.imperfections_from_scenario({"imperfections": {"spreads": {"distortion_std": [1, 2]}}})


def test_draws_are_seeded_per_robot_and_follow_the_stated_spreads():
    block = imp.imperfections_from_scenario({"imperfections": {"enabled": True, "seed": 5}})
    a, b = imp.draw_robot(block, 1, HW), imp.draw_robot(block, 1, HW)
    assert a == b                                           # every node draws the same lab
    assert imp.draw_robot(block, 2, HW).hardware.camera != a.hardware.camera
    truths = [imp.draw_robot(block, rid, HW) for rid in range(1, 401)]
    s = block.spreads
    fx = np.array([t.hardware.camera.fx_px / HW.camera.fx_px - 1.0 for t in truths])
    k1 = np.array([t.hardware.camera.distortion[0] for t in truths])
    zero = np.array([t.servo_zero_rad for t in truths])
    mount = np.array([t.hardware.camera.mount_rpy_rad for t in truths])
    markers = np.array([o for t in truths for _, o in t.hardware.marker_offsets])
    for sample, std in ((fx, s.focal_std_frac), (k1 - s.distortion_mean[0], s.distortion_std[0]),
                        (zero, s.servo_zero_std_rad), (mount.ravel(), s.mount_rpy_std_rad),
                        (markers[:, 0], s.marker_xyz_std_m), (markers[:, 5], s.marker_rpy_std_rad)):
        assert abs(np.std(sample) / std - 1.0) < 0.15 and abs(np.mean(sample)) < 4 * std / math.sqrt(len(sample))


def _marker_corners_map(landmark, landmarks):
    """{marker id: (4, 3) corners in map} of a diamond (CharucoBoard layout: origin top-left, y down)."""
    board = cv2.aruco.CharucoBoard((3, 3), landmarks.square_length_m, landmarks.marker_length_m,
                                   textures.dictionary(landmarks.dictionary),
                                   np.asarray(landmark.marker_ids, dtype=np.int32))
    half = 1.5 * landmarks.square_length_m
    T = device.T_map_landmark(landmark)
    out = {}
    for mid, obj in zip(landmark.marker_ids, board.getObjPoints()):
        local = np.column_stack([np.asarray(obj)[:, 0] - half, half - np.asarray(obj)[:, 1], np.zeros(4)])
        out[mid] = local @ T[:3, :3].T + T[:3, 3]
    return out


def _residual_px(image, T_map_camera, camera, scenario):
    """Median distance (px) of the detected diamond-marker corners from those projected with
    the camera pose, camera (config.Camera) and landmarks given."""
    corners, ids, _ = aruco_detector(scenario.landmarks.dictionary).detectMarkers(image)
    corners = [refine_quad(image, c) for c in corners]
    assert ids is not None and len(ids) >= 4
    truth = {}
    for lm in scenario.landmarks.items:
        truth.update(_marker_corners_map(lm, scenario.landmarks))
    K, D = device.camera_matrix(camera)
    T_cam_map = inv_T(T_map_camera)
    errors = []
    for c, mid in zip(corners, ids.ravel()):
        p = truth[int(mid)] @ T_cam_map[:3, :3].T + T_cam_map[:3, 3]
        px, _ = cv2.projectPoints(p, np.zeros(3), np.zeros(3), K, D)
        errors.extend(np.linalg.norm(px.reshape(4, 2) - c.reshape(4, 2), axis=1))
    return float(np.median(errors))


def _robot(block, pose=(1.0, 2.1, math.pi / 2 + 0.25), theta_p=0.0):
    robot = SimRobot(1, HW, SCENARIO, SimParams(), imperfections=block)
    robot.drive.pose = pose
    robot.servo.theta_rad = theta_p
    return robot


@pytest.mark.parametrize("spreads", [
    {"distortion_mean": (-0.25, 0.1, 0.0, 0.0, 0.0)}, {"focal_std_frac": 0.03}, {"principal_point_std_px": 8.0},
    {"mount_xyz_std_m": 0.01}, {"mount_rpy_std_rad": 0.02}, {"landmark_xyz_std_m": 0.02},
    {"landmark_yaw_std_rad": 0.1}, {"servo_zero_std_rad": 0.03}])
def test_each_camera_and_landmark_error_shows_in_the_image(spreads):
    """The rendered diamonds sit where the TRUE camera, mount, servo zero and landmarks put them,
    and measurably off where the nominal numbers put them."""
    block = only(**spreads)
    robot = _robot(block)
    image = robot.render(0.0, noisy=False)
    true_scenario = imp.true_scenario(block, SCENARIO)
    assert _residual_px(image, robot.T_map_camera(), robot.truth.hardware.camera, true_scenario) < 0.2
    nominal = _robot(None)
    assert _residual_px(image, nominal.T_map_camera(), HW.camera, SCENARIO) > 0.5


def test_marker_placement_errors_move_the_rendered_device_markers():
    block = only(marker_xyz_std_m=0.004, marker_rpy_std_rad=0.03)
    observer = _robot(None, pose=(1.0, 1.0, 0.0))
    target = SimRobot(2, HW, SCENARIO, SimParams(), imperfections=block)
    truth2 = target.truth.hardware
    det = aruco_detector()
    K, D = device.camera_matrix(HW.camera)

    def corners_error(hardware, robots_hw):
        renderer = CameraRenderer(HW, None, observer.params.render, robots_hw)
        image = renderer.render(observer.T_map_camera(), [(2, (1.6, 1.0, math.pi + 0.3), 0.2)])
        corners, ids, _ = det.detectMarkers(image)
        assert ids is not None
        corners = [refine_quad(image, c) for c in corners]
        T_cam_map = inv_T(observer.T_map_camera())
        T_map_base = T_from_pose2d((1.6, 1.0, math.pi + 0.3))
        errors = []
        for face in device.device_faces(2, hardware):
            for c, mid in zip(corners, ids.ravel()):
                if int(mid) != face.marker_id:
                    continue
                T = T_cam_map @ T_map_base @ device.T_base_face(face, 0.2, hardware)
                p = device.marker_corners_local(face.marker_size_m) @ T[:3, :3].T + T[:3, 3]
                px, _ = cv2.projectPoints(p, np.zeros(3), np.zeros(3), K, D)
                errors.extend(np.linalg.norm(px.reshape(4, 2) - c.reshape(4, 2), axis=1))
        assert errors
        return float(np.median(errors))

    assert corners_error(truth2, {2: truth2}) < 0.5          # drawn where the true offsets put them
    assert corners_error(HW, {2: truth2}) > 1.0              # ... not where the design does
    assert corners_error(HW, {2: HW}) < 0.5                  # the nominal device is drawn as designed


def test_wheel_errors_show_in_the_odometry():
    """Encoder-based odometry with the nominal numbers drifts from the truth by the drawn errors."""
    params = SimParams()
    params = dataclasses.replace(params, drive=dataclasses.replace(params.drive, slip_mean=0.0, slip_std=0.0,
                                                                   wheel_radius_error=(0.0, 0.0),
                                                                   wheel_separation_error=0.0))
    block = only(wheel_radius_std_frac=0.02, wheel_separation_std_frac=0.03)
    robot = SimRobot(1, HW, SCENARIO, params, render=False, imperfections=block)
    robot.drive.pose = (0.0, 0.0, 0.0)
    robot.set_cmd(0.1, 0.3)
    robot.advance_to(5.0)
    left, right = robot.drive.ground_distance
    d = HW.drive
    ticks = np.array(robot.drive.ticks(), dtype=float)
    nominal = ticks / d.ticks_per_revolution * 2.0 * math.pi * d.wheel_radius_m
    ratio = np.array([left, right]) / nominal
    expected = 1.0 + np.array(robot.truth.wheel_radius_error)
    assert np.allclose(ratio, expected, atol=2e-3) and np.all(np.abs(expected - 1.0) > 1e-3)
    assert robot.drive.true_separation == pytest.approx(d.wheel_separation_m * (1 + robot.truth.wheel_separation_error))


def test_motion_blur_smears_a_turning_camera_only():
    image = np.zeros((20, 40), dtype=np.uint8)
    image[:, 20:] = 255
    still = imp.motion_blur(image, 0.0, 615.0, 0.01)
    assert np.array_equal(still, image)
    turning = imp.motion_blur(image, 1.0, 615.0, 0.01)          # 6 px of smear
    ramp = np.count_nonzero((turning[10] > 10) & (turning[10] < 245))
    assert 4 <= ramp <= 7
