"""Landmark pose (SPEC Sec. 6, Eqs. 19-23, 45) on projected diamond corners with known truth."""
import dataclasses
import math

import cv2
import numpy as np
import pytest

from agv_common import textures
from agv_common.angles import angle_diff
from agv_common.device import T_base_camera, T_map_landmark, diamond_inner_corners_local
from agv_common.transforms import T_from_pose2d, inv_T, make_T

from agv_aruco import landmarks
from aruco_testutil import project


def T_cam_landmark(pose, theta_p, landmark, hardware):
    return inv_T(T_from_pose2d(pose) @ T_base_camera(theta_p, hardware)) @ T_map_landmark(landmark)


def observe(pose, theta_p, landmark, lms, hardware, K, D, noise_px, seed=0):
    T = T_cam_landmark(pose, theta_p, landmark, hardware)
    inner = project(T, diamond_inner_corners_local(lms), K, D, noise_px, seed)
    local = landmarks.diamond_marker_corners_local(lms, landmark.marker_ids)
    marker_px = {m: project(T, local[i], K, D, noise_px, seed + 1 + i) for i, m in enumerate(landmark.marker_ids)}
    return inner, marker_px


def test_diamond_marker_layout_matches_texture(scenario):
    lms = scenario.landmarks
    lm = lms.items[1]
    d = textures.dictionary(lms.dictionary)
    image, side_m = textures.diamond_texture(d, lm.marker_ids, lms.square_length_m, lms.marker_length_m, 100)
    corners, ids, _ = cv2.aruco.ArucoDetector(d).detectMarkers(image)
    m_per_px = side_m / image.shape[0]
    local = landmarks.diamond_marker_corners_local(lms, lm.marker_ids)
    for c, marker_id in zip(corners, ids.reshape(-1)):
        pts = c.reshape(4, 2)
        xy = np.column_stack([(pts[:, 0] + 0.5 - image.shape[1] / 2) * m_per_px,
                              (image.shape[0] / 2 - pts[:, 1] - 0.5) * m_per_px])
        assert np.allclose(xy, local[list(lm.marker_ids).index(int(marker_id))][:, :2], atol=0.004)


@pytest.mark.parametrize("planar", [False, True])
@pytest.mark.parametrize("pose,theta_p", [((1.0, 1.2, 0.1), 1.3), ((2.4, 1.0, math.pi - 0.2), -1.2),
                                          ((1.6, 1.7, math.pi / 2), 0.2)])
def test_robot_pose_from_landmark(planar, pose, theta_p, scenario, hardware, camera, params):
    K, D = camera
    lms = scenario.landmarks
    lm = lms.items[2]       # x = 2.0 on the +y wall
    p = dataclasses.replace(params, landmark=dataclasses.replace(params.landmark, planar_refine=planar))
    inner, marker_px = observe(pose, theta_p, lm, lms, hardware, K, D, 0.1, seed=4)
    est = landmarks.estimate_landmark(lm, lms, inner, marker_px, theta_p, hardware, K, D, p)
    assert math.hypot(est.robot_pose[0] - pose[0], est.robot_pose[1] - pose[1]) < 0.015
    assert math.degrees(abs(angle_diff(est.robot_pose[2], pose[2]))) < 0.5
    assert est.distance_m == pytest.approx(np.linalg.norm(T_cam_landmark(pose, theta_p, lm, hardware)[:3, 3]),
                                           rel=0.02)
    assert est.reprojection_error_px < 0.5


def test_exact_chain_noise_free(scenario, hardware):
    lm = scenario.landmarks.items[0]
    pose, theta_p = (0.9, 1.4, 0.35), 1.1
    got = landmarks.robot_pose_from_landmark(T_cam_landmark(pose, theta_p, lm, hardware), lm, theta_p, hardware)
    assert np.allclose(got[:2], pose[:2], atol=1e-12) and abs(angle_diff(got[2], pose[2])) < 1e-12


@pytest.mark.parametrize("case", ["along_plus_x", "along_minus_x"])
def test_eq45_equals_exact_chain(case, scenario, hardware):
    """Eq. 45 on the paper's two cases: robot driving along +x with the camera turned left to the
    +y wall, and along -x with it turned right."""
    lm = scenario.landmarks.items[3]
    assert landmarks.wall_offset(lm) == pytest.approx(math.pi / 2)
    for dx in (-0.8, 0.0, 0.6):
        for dtheta in (-0.2, 0.0, 0.15):
            if case == "along_plus_x":
                pose, theta_p = (lm.x + dx, 1.2, 0.0 + dtheta), math.pi / 2 - dtheta
            else:
                pose, theta_p = (lm.x + dx, 1.9, math.pi + dtheta), -math.pi / 2 - dtheta
            T = T_cam_landmark(pose, theta_p, lm, hardware)
            exact = landmarks.robot_pose_from_landmark(T, lm, theta_p, hardware)[2]
            assert abs(angle_diff(landmarks.heading_eq45(T, lm, theta_p), exact)) < 1e-9
            assert abs(angle_diff(exact, pose[2])) < 1e-9


def test_covariance_grows_with_distance(scenario, hardware, camera, params):
    K, D = camera
    lms = scenario.landmarks
    lm = lms.items[2]
    sig = []
    for y in (2.0, 1.0):     # 1 m then 2 m from the wall
        inner, marker_px = observe((lm.x, y, math.pi / 2), 0.0, lm, lms, hardware, K, D, 0.0)
        est = landmarks.estimate_landmark(lm, lms, inner, marker_px, 0.0, hardware, K, D, params)
        sig.append(np.sqrt(np.diag(est.covariance)))
    assert np.all(sig[1] > sig[0])
    assert np.allclose(est.covariance, est.covariance.T) and np.all(np.linalg.eigvalsh(est.covariance) > 0.0)


def test_landmark_covariance_couples_heading_and_lateral_position(params):
    """A rotation phi about the diamond moves base by phi * z x (base - landmark): with the lever
    (0, -2) m (robot 2 m in front of a +y-wall diamond), phi moves x by +2 phi and y not at all."""
    from agv_aruco.covariance import landmark_covariance
    cp, model = params.covariance, params.covariance.landmark
    head_on = landmark_covariance(model, cp, 2.0, math.pi / 2, 3600.0, 0.3, 0.0, 0.18, (0.0, -2.0))
    oblique = landmark_covariance(model, cp, 2.0, math.pi / 2, 3600.0, 0.3, 0.6, 0.18, (0.0, -2.0))
    sigma_phi = math.sqrt(head_on[2, 2])
    s = 0.3 / 60.0
    expected = model.inflation * (model.heading_gain * s / (0.18 / 2.0) + model.heading_floor_rad)
    assert sigma_phi == pytest.approx(expected)
    assert head_on[0, 2] == pytest.approx(2.0 * sigma_phi ** 2)
    assert head_on[1, 2] == pytest.approx(0.0, abs=1e-12)
    assert head_on[0, 0] > 4.0 * sigma_phi ** 2 and np.all(np.linalg.eigvalsh(head_on) > 0.0)
    assert oblique[2, 2] < head_on[2, 2] / 4.0                  # sin(0.6) = 0.56 >> 0.09
    gap = landmark_covariance(model, cp, 2.0, math.pi / 2, 3600.0, 0.3, 0.6, 0.18, (0.0, -2.0), 0.03)
    assert gap[2, 2] == pytest.approx(0.03 ** 2)


def test_planar_candidates_are_chosen_by_rms_only(hardware):
    """After the planar refinement the upright tilt means nothing (both ~0): the lower RMS wins even
    when the other one is a bit more upright (it picked a 100 deg wrong mirror pose before)."""
    from agv_aruco.landmarks import choose_candidate
    c, s = math.cos(0.05), math.sin(0.05)
    tilted = make_T(np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]), (0.0, 0.0, 2.0))
    upright = make_T(np.eye(3), (0.0, 0.0, 2.0))
    good, mirror = (tilted, (1.0, 1.0, 0.0), 0.76), (upright, (4.9, 1.2, 1.8), 0.99)
    assert choose_candidate([mirror, good], 0.6, 0.0, hardware, planar=True) is good


def test_inflation_scales_every_sigma(params):
    """covariance.<model>.inflation k multiplies every sigma (the covariance by k^2), below the caps."""
    import dataclasses
    from agv_aruco.covariance import landmark_covariance, planar_covariance
    cp = params.covariance
    for model in (cp.device_paper, cp.device_rigid):
        wide = dataclasses.replace(model, inflation=2.0)
        base = planar_covariance(dataclasses.replace(model, inflation=1.0), cp, 2.0, 0.3, 400.0, 0.4)
        assert np.allclose(planar_covariance(wide, cp, 2.0, 0.3, 400.0, 0.4), 4.0 * base)
    lm = dataclasses.replace(cp.landmark, inflation=1.0)
    args = (cp, 2.0, math.pi / 2, 3600.0, 0.3, 0.6, 0.18, (0.0, -2.0))
    assert np.allclose(landmark_covariance(dataclasses.replace(lm, inflation=3.0), *args),
                       9.0 * landmark_covariance(lm, *args))
