"""Degenerate and NaN corners at every numerical step: nothing raises, the detection is dropped
and counted, the rest of the frame is still reported."""
import math

import numpy as np

from agv_common.device import T_base_camera, diamond_inner_corners_local, robot_of_marker
from agv_common.transforms import inv_T

from agv_aruco import landmarks as landmarks_module
from agv_aruco import pipeline as pipeline_module
from agv_aruco.landmarks import estimate_landmark
from agv_aruco.markers import ippe_solutions, marker_pose
from agv_aruco.planar import MAP_POINTS, base_camera, fit_planar
from agv_aruco.refine import refine_corners

NAN_CORNERS = np.array([[10.0, 10.0], [np.nan, 10.0], [30.0, 30.0], [10.0, 30.0]])
POINT_CORNERS = np.full((4, 2), 320.0)                                       # all four corners equal
LINE_CORNERS = np.array([[100.0, 100.0], [120.0, 100.0], [140.0, 100.0], [160.0, 100.0]])   # collinear


def test_marker_pose_of_degenerate_corners_is_none_or_finite(camera):
    K, D = camera
    assert marker_pose(5, NAN_CORNERS, 0.05, K, D, 0.6) is None
    assert ippe_solutions(NAN_CORNERS, 0.05, K, D) == []
    for corners in (POINT_CORNERS, LINE_CORNERS):
        pose = marker_pose(5, corners, 0.05, K, D, 0.6)
        assert pose is None or (np.all(np.isfinite(pose.R)) and np.all(np.isfinite(pose.t)))


def test_fit_planar_on_nan_and_degenerate_points_returns_an_infinite_error(camera, hardware):
    K, D = camera
    T_bc = T_base_camera(0.0, hardware)
    pts = np.array([[2.0, 0.1, 0.3], [2.0, -0.1, 0.3], [2.0, -0.1, 0.1], [2.0, 0.1, 0.1]])
    img = np.array([[300.0, 200.0], [340.0, 200.0], [340.0, 240.0], [300.0, 240.0]])
    pose, rms = fit_planar(MAP_POINTS, pts, T_bc, np.where(np.eye(4, 2) > 0, np.nan, img), K, D, (0.0, 0.0, 0.0),
                           5, 1e-6)
    assert rms == math.inf and pose == (0.0, 0.0, 0.0)
    # every point at the camera centre: the Jacobian is zero -> singular normal equations, no LinAlgError
    cam = inv_T(T_bc)
    at_camera = np.tile(np.linalg.inv(cam)[:3, 3], (4, 1))
    pose, rms = fit_planar(MAP_POINTS, at_camera, T_bc, img, K, D, (0.0, 0.0, 0.0), 5, 1e-6)
    assert rms == math.inf or np.isfinite(rms)
    assert all(np.isfinite(pose))


def test_base_camera_is_the_exact_chain_and_read_only(hardware):
    T = base_camera(0.7, hardware)
    assert np.allclose(T, T_base_camera(0.7, hardware))
    assert not T.flags.writeable


def test_refine_keeps_nan_corners_without_raising():
    gray = np.full((60, 60), 128, np.uint8)
    out = refine_corners(gray, [NAN_CORNERS, POINT_CORNERS * 0.1], 7, 2, (0.2, 0.8), 8, 20.0, (-0.5, 1.0, 13))
    assert np.isnan(out[0][1, 0]) and np.array_equal(out[0][[0, 2, 3]], NAN_CORNERS[[0, 2, 3]])
    assert np.array_equal(out[1], POINT_CORNERS * 0.1)


def test_landmark_with_nan_or_degenerate_corners_is_none(scenario, hardware, params, camera):
    K, D = camera
    lm = scenario.landmarks.items[0]
    marker_px = {m: NAN_CORNERS for m in lm.marker_ids}
    assert estimate_landmark(lm, scenario.landmarks, NAN_CORNERS, marker_px, 0.0, hardware, K, D, params) is None
    inner = np.full((4, 2), 200.0)
    est = estimate_landmark(lm, scenario.landmarks, inner, {}, 0.0, hardware, K, D, params)
    assert est is None or not est.reprojection_error_px <= params.max_reprojection_error_px or \
        np.all(np.isfinite(est.robot_pose))
    assert diamond_inner_corners_local(scenario.landmarks).shape == (4, 3)


def _frame_with(pipeline, renderer, extra):
    """The test frame of test_pipeline (2 devices, landmarks 2 and 3) with ``extra`` (id, corners)
    appended to the detected markers."""
    obs, theta_p = (1.65, 1.2, math.pi / 2.0), 0.0
    robots = [(2, (1.25, 2.23, 0.4), 0.0), (3, (2.05, 2.23, 2.6), 0.3)]
    image = renderer.render_from_pose(obs, theta_p, robots, rng=np.random.default_rng(3))
    corners, ids, _ = pipeline.detect(image)
    detect = lambda gray, *_a: (corners + [c for _, c in extra], ids + [i for i, _ in extra], "full")   # noqa: E731
    return image, obs, theta_p, detect


def test_pipeline_drops_nan_and_degenerate_markers_and_counts_them(pipeline, hardware, renderer, monkeypatch):
    lm_id = pipeline.landmarks.items[0].marker_ids[0]                 # a landmark marker not in view
    device_id = min(m for m in pipeline.faces if robot_of_marker(m, hardware.ids_per_robot)[0] == 2)
    image, obs, theta_p, detect = _frame_with(pipeline, renderer, [])
    baseline = pipeline.process(image, renderer.K, renderer.D, theta_p, obs).rejections.get("small_marker", 0)
    extra = [(device_id, NAN_CORNERS), (device_id, POINT_CORNERS), (device_id, LINE_CORNERS),
             (lm_id, NAN_CORNERS), (lm_id, LINE_CORNERS)]
    image, obs, theta_p, detect = _frame_with(pipeline, renderer, extra)
    monkeypatch.setattr(pipeline, "detect", detect)
    result = pipeline.process(image, renderer.K, renderer.D, theta_p, obs)
    assert result.rejections["bad_corners"] == 2
    assert result.rejections["small_marker"] == baseline + 3
    assert sorted(d.robot_id for d in result.devices) == [2, 3]
    assert sorted(lm.landmark_id for lm in result.landmarks) == [2, 3]


def test_pipeline_survives_a_linalg_error_in_one_landmark(pipeline, renderer, monkeypatch):
    image, obs, theta_p, _ = _frame_with(pipeline, renderer, [])
    calls = []

    def failing(landmark, *args):
        calls.append(landmark.id)
        if landmark.id == 2:
            raise np.linalg.LinAlgError("SVD did not converge")
        return landmarks_module.estimate_landmark(landmark, *args)

    monkeypatch.setattr(pipeline_module, "estimate_landmark", failing)
    result = pipeline.process(image, renderer.K, renderer.D, theta_p, obs)
    assert sorted(calls) == [2, 3]
    assert [lm.landmark_id for lm in result.landmarks] == [3]
    assert result.rejections["numerical_error"] == 1
    assert sorted(d.robot_id for d in result.devices) == [2, 3]


def test_pipeline_survives_a_failing_device_estimate(pipeline, renderer, monkeypatch):
    image, obs, theta_p, _ = _frame_with(pipeline, renderer, [])

    def failing(robot_id, *args):
        raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.setattr(pipeline_module, "estimate_paper", failing)
    result = pipeline.process(image, renderer.K, renderer.D, theta_p, obs)
    assert result.devices == [] and result.rejections["numerical_error"] == 2
    assert sorted(lm.landmark_id for lm in result.landmarks) == [2, 3]


def test_non_finite_estimates_are_dropped(pipeline, renderer, monkeypatch):
    image, obs, theta_p, _ = _frame_with(pipeline, renderer, [])
    real = pipeline_module.estimate_paper

    def nan_heading(*args):
        est = real(*args)
        est.relative = (est.relative[0], est.relative[1], float("nan"))
        return est

    monkeypatch.setattr(pipeline_module, "estimate_paper", nan_heading)
    result = pipeline.process(image, renderer.K, renderer.D, theta_p, obs)
    assert result.devices == [] and result.rejections["non_finite_device"] == 2
