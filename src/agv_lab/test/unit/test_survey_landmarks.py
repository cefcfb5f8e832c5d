"""survey_landmarks on a simulated bag with known landmark pose errors recovers the true poses."""
import math

import numpy as np

import pytest
import yaml

from calibration_sim import HW, SCENARIO, imperfections, lab, run_on_wall_bag, script_main, wall_views, write_view_bag

from agv_common import config

POSITION_BOUND_M = 0.004     # each surveyed landmark centre within 4 mm of the truth
YAW_BOUND_RAD = 0.01         # its normal heading within 0.57 deg
ZERO_CAMERA = dict(distortion_mean=(0.0,) * 5, distortion_std=(0.0,) * 5, focal_std_frac=0.0,
                   principal_point_std_px=0.0, mount_xyz_std_m=0.0, mount_rpy_std_rad=0.0, servo_zero_std_rad=0.0,
                   wheel_radius_std_frac=0.0, wheel_separation_std_frac=0.0)
POSES = [(x, y, math.pi / 2) for x in (0.8, 1.5, 2.2, 2.9) for y in (1.7, 2.2)]
ANGLES = (-0.35, 0.0, 0.35)


def test_recovers_injected_landmark_poses_from_a_bag(tmp_path):
    block = lab(seed=5, landmark_xyz_std_m=0.02, landmark_yaw_std_rad=0.04, **ZERO_CAMERA)
    out, _ = run_on_wall_bag(tmp_path, "survey_landmarks", block, POSES, ANGLES)
    surveyed = config.load_scenario(out)
    truth = imperfections.true_scenario(block, SCENARIO)
    nominal_err = [math.dist((a.x, a.y, a.z), (b.x, b.y, b.z)) for a, b in zip(SCENARIO.landmarks.items,
                                                                             truth.landmarks.items)]
    assert max(nominal_err) > 5 * POSITION_BOUND_M                      # the injected errors are real
    for got, true in zip(surveyed.landmarks.items, truth.landmarks.items):
        assert got.id == true.id and got.marker_ids == true.marker_ids
        assert math.dist((got.x, got.y, got.z), (true.x, true.y, true.z)) < POSITION_BOUND_M
        assert abs(got.normal_yaw - true.normal_yaw) < YAW_BOUND_RAD
    assert surveyed.robots == SCENARIO.robots                          # the rest of the scenario is kept
    assert np.isfinite(surveyed.duration_s)


def _camera_file(path, hardware):
    """robot.yaml with ``hardware``'s camera (K, D, mount): a robot whose camera is calibrated."""
    d = config.load_yaml(config.default_paths()["robot"])
    cam = hardware.camera
    d["camera"].update(fx_px=cam.fx_px, fy_px=cam.fy_px, cx_px=cam.cx_px, cy_px=cam.cy_px,
                       distortion=list(cam.distortion), mount_xyz_m=list(cam.mount_xyz_m),
                       mount_rpy_rad=list(cam.mount_rpy_rad))
    path.write_text(yaml.safe_dump(d))
    return str(path)


def test_two_robots_each_with_its_own_camera_file(tmp_path):
    """--robot-yaml once per --robot: each robot's views through its own K, D and mount. Both
    robots' lenses and mounts differ (the default spreads); each file holds its robot's camera."""
    block = lab(seed=6, landmark_xyz_std_m=0.02, landmark_yaw_std_rad=0.04, servo_zero_std_rad=0.0,
                wheel_radius_std_frac=0.0, wheel_separation_std_frac=0.0)
    bag = str(tmp_path / "two.bag")
    files = []
    for k, (rid, poses) in enumerate(((1, POSES[::2]), (2, POSES[1::2]))):
        views, robot = wall_views(rid, block, poses, ANGLES)
        views = [(t + 100.0 * k, image, theta_p, pose) for t, image, theta_p, pose in views]
        write_view_bag(bag, rid, views, HW.camera, mode="a" if k else "w")
        files.append(_camera_file(tmp_path / ("robot%d.yaml" % rid), robot.truth.hardware))
    out = str(tmp_path / "surveyed.yaml")
    main = script_main("survey_landmarks")
    assert main([bag, "--robot", "1", "--robot", "2", "--robot-yaml", files[0], "--robot-yaml", files[1],
                 "--out", out]) == 0
    truth = imperfections.true_scenario(block, SCENARIO)
    for got, true in zip(config.load_scenario(out).landmarks.items, truth.landmarks.items):
        assert math.dist((got.x, got.y, got.z), (true.x, true.y, true.z)) < POSITION_BOUND_M
        assert abs(got.normal_yaw - true.normal_yaw) < YAW_BOUND_RAD
    with pytest.raises(SystemExit):     # three files for two robots: which is whose?
        main([bag, "--robot", "1", "--robot", "2", "--robot-yaml", files[0], "--robot-yaml", files[1],
              "--robot-yaml", files[0], "--out", out])
