"""calibrate_intrinsics on rendered checkerboards (bag) recovers the injected K and lens distortion."""
import numpy as np
import pytest
import yaml

from calibration_sim import HW, checkerboard_views, imperfections, lab, script_main

from agv_common import config, device

from agv_lab import bag_io
from agv_lab.calibration import intrinsics

PATTERN, SQUARE_M = (8, 6), 0.03
FOCAL_BOUND_FRAC = 0.003      # fx, fy within 0.3 %
CENTRE_BOUND_PX = 2.0         # cx, cy within 2 px
MODEL_BOUND_PX = 3.0          # the recovered model puts every pixel's ray within 3 px of the truth's


def test_checkerboard_bitmap_has_the_pattern_it_says():
    image, n = intrinsics.checkerboard_image(PATTERN, px_per_square=20)
    assert image.shape == (20 * n, 20 * n)
    assert intrinsics.find_corners(image, PATTERN) is not None


def test_recovers_injected_intrinsics_and_distortion_from_a_bag(tmp_path):
    block = lab(seed=3, distortion_mean=(-0.1, 0.05, 0.0, 0.0, 0.0), focal_std_frac=0.02, principal_point_std_px=5.0)
    true_cam = imperfections.draw_robot(block, 1, HW).hardware.camera
    views = checkerboard_views(imperfections.draw_robot(block, 1, HW).hardware, PATTERN, SQUARE_M, 20)
    bag = str(tmp_path / "checkerboard.bag")
    bag_io.write_mono8_bag(bag, 1, views)
    out = str(tmp_path / "robot1.yaml")
    assert script_main("calibrate_intrinsics")(["--bag", bag, "--robot", "1", "--size", "8x6", "--square",
                                                 str(SQUARE_M), "--out", out]) == 0
    cam = config.load_robot(out).camera
    K_true, D_true = device.camera_matrix(true_cam)
    K_cal, D_cal = device.camera_matrix(cam)
    K_nom, D_nom = device.camera_matrix(HW.camera)
    size = (true_cam.width_px, true_cam.height_px)
    assert intrinsics.max_distortion_difference_px(K_true, D_true, K_nom, D_nom, size) > 5 * MODEL_BOUND_PX
    assert abs(cam.fx_px / true_cam.fx_px - 1.0) < FOCAL_BOUND_FRAC
    assert abs(cam.fy_px / true_cam.fy_px - 1.0) < FOCAL_BOUND_FRAC
    assert abs(cam.cx_px - true_cam.cx_px) < CENTRE_BOUND_PX and abs(cam.cy_px - true_cam.cy_px) < CENTRE_BOUND_PX
    assert intrinsics.max_distortion_difference_px(K_true, D_true, K_cal, D_cal, size) < MODEL_BOUND_PX
    assert cam.mount_xyz_m == HW.camera.mount_xyz_m                        # only the intrinsics changed


def test_converts_camera_calibrations_ost_yaml(tmp_path):
    ost = {"image_width": 640, "image_height": 480, "camera_name": "robot1",
           "camera_matrix": {"rows": 3, "cols": 3, "data": [610.0, 0, 318.0, 0, 612.0, 242.0, 0, 0, 1]},
           "distortion_model": "plumb_bob",
           "distortion_coefficients": {"rows": 1, "cols": 5, "data": [-0.08, 0.06, 0.0002, -0.0008, 0.0]}}
    path = tmp_path / "ost.yaml"
    path.write_text(yaml.safe_dump(ost))
    out = str(tmp_path / "robot.yaml")
    assert script_main("calibrate_intrinsics")(["--from-ost", str(path), "--out", out]) == 0
    cam = config.load_robot(out).camera
    assert (cam.fx_px, cam.fy_px, cam.cx_px, cam.cy_px) == (610.0, 612.0, 318.0, 242.0)
    assert cam.distortion == pytest.approx((-0.08, 0.06, 0.0002, -0.0008, 0.0))
    assert np.isfinite(cam.rate_hz)


def test_ross_camera_calibration_detects_the_rendered_board_and_its_ost_yaml_recovers_the_camera(tmp_path):
    """The documented path (docs/CALIBRATION.md step 2) with ROS's own calibrator (Debian
    python3-camera-calibration, installed by scripts/setup.sh): its MonoCalibrator finds the
    checkerboard the renderer draws and calibrates the injected lens; its ost.yaml, converted by
    calibrate_intrinsics --from-ost, holds the true camera within the bounds of the bag path."""
    import cv2
    from camera_calibration.calibrator import ChessboardInfo, MonoCalibrator
    block = lab(seed=4, distortion_mean=(-0.1, 0.05, 0.0, 0.0, 0.0), focal_std_frac=0.02, principal_point_std_px=5.0)
    true_cam = imperfections.draw_robot(block, 1, HW).hardware.camera
    views = checkerboard_views(imperfections.draw_robot(block, 1, HW).hardware, PATTERN, SQUARE_M, 32, seed=4)
    calibrator = MonoCalibrator([ChessboardInfo("chessboard", PATTERN[0], PATTERN[1], SQUARE_M)],
                                flags=cv2.CALIB_FIX_K3, name="robot1")
    border_px = 8     # camera_calibration refuses a board with a corner this close to the image's edge
    inside = []
    for view in views:
        corners = intrinsics.find_corners(view, PATTERN)
        inside.append(corners is not None and bool(np.all((corners[:, 0] > border_px)
                                                          & (corners[:, 0] < [[true_cam.width_px - border_px,
                                                                                true_cam.height_px - border_px]]))))
    found = [bool(calibrator.get_corners(view)[0]) for view in views]
    assert found == inside and sum(found) >= 12, (found, inside)
    calibrator.cal(views)
    ost = tmp_path / "ost.yaml"
    ost.write_text(calibrator.yaml())
    out = str(tmp_path / "robot1.yaml")
    assert script_main("calibrate_intrinsics")(["--from-ost", str(ost), "--out", out]) == 0
    cam = config.load_robot(out).camera
    K_true, D_true = device.camera_matrix(true_cam)
    K_cal, D_cal = device.camera_matrix(cam)
    assert abs(cam.fx_px / true_cam.fx_px - 1.0) < FOCAL_BOUND_FRAC
    assert abs(cam.fy_px / true_cam.fy_px - 1.0) < FOCAL_BOUND_FRAC
    assert abs(cam.cx_px - true_cam.cx_px) < CENTRE_BOUND_PX and abs(cam.cy_px - true_cam.cy_px) < CENTRE_BOUND_PX
    assert intrinsics.max_distortion_difference_px(K_true, D_true, K_cal, D_cal,
                                                   (true_cam.width_px, true_cam.height_px)) < MODEL_BOUND_PX
