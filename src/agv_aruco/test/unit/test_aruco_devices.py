"""Device averaging and relative pose (SPEC Secs. 4-5, Eqs. 14-18) on projected corners."""
import dataclasses
import math

import numpy as np
import pytest

from agv_common.angles import angle_diff
from agv_common.device import T_base_camera, T_base_face, device_faces, marker_corners_local
from agv_common.transforms import T_from_pose2d, inv_T

from agv_aruco import devices
from agv_aruco.markers import marker_pose
from aruco_testutil import project

UP = np.array([0.0, -1.0, 0.0])


def visible_faces(relative, other_theta_p, theta_p, hardware, K, D, noise_px, seed):
    """FaceObservations of robot 2 at ``relative`` (x, y, theta) in the observer's base_link."""
    T_cam_other = inv_T(T_base_camera(theta_p, hardware)) @ T_from_pose2d(relative)
    out = []
    for face in device_faces(2, hardware):
        T = T_cam_other @ T_base_face(face, other_theta_p, hardware)
        if T[:3, 2] @ T[:3, 3] / np.linalg.norm(T[:3, 3]) > -0.2:      # turned away or edge-on
            continue
        corners = project(T, marker_corners_local(face.marker_size_m), K, D, noise_px, seed + face.index)
        pose = marker_pose(face.marker_id, corners, face.marker_size_m, K, D, 0.6, UP)
        out.append(devices.observe_face(pose, face))
    return out


def test_area_weighted_centre_numbers():
    centres = [[0.0, 0.0, 1.0], [0.1, 0.0, 1.2], [0.0, 0.3, 1.0]]
    c = devices.area_weighted_centre(centres, [100.0, 300.0, 100.0])
    assert np.allclose(c, [0.06, 0.06, 1.12])


def test_relative_position_exact_equals_paper_form(hardware):
    for centre in ([0.1, 0.02, 1.3], [-0.4, -0.05, 2.2], [0.0, 0.0, 0.6]):
        for theta_p in (0.0, 0.8, -2.0):
            exact = devices.relative_position(centre, theta_p, hardware)
            paper = devices.relative_position_paper(centre, theta_p, hardware)
            assert np.allclose(exact, paper, atol=1e-12)
    # forward 1.3 m and 0.1 m to the right of a forward-looking camera
    x, y = devices.relative_position([0.1, 0.0, 1.3], 0.0, hardware)
    assert x == pytest.approx(1.3 + hardware.camera.mount_xyz_m[0]) and y == pytest.approx(-0.1)


@pytest.mark.parametrize("method", ["paper", "rigid"])
@pytest.mark.parametrize("relative,theta_p", [((1.0, 0.1, 0.4), 0.0), ((0.2, 1.2, -2.5), 1.4),
                                              ((-1.5, -0.3, 1.0), -2.9)])
def test_relative_pose_recovered(method, relative, theta_p, hardware, camera, params):
    K, D = camera
    faces = visible_faces(relative, 0.6, theta_p, hardware, K, D, 0.05, 1)
    assert any(f.face.part == "hexagon" for f in faces)
    if method == "paper":
        est = devices.estimate_paper(2, faces, theta_p, hardware, params)
    else:
        est = devices.estimate_rigid(2, faces, theta_p, hardware, K, D, params)
    assert est.heading_valid and est.method == method
    assert math.hypot(est.relative[0] - relative[0], est.relative[1] - relative[1]) < 0.01
    assert math.degrees(abs(angle_diff(est.relative[2], relative[2]))) < 3.0
    assert est.bearing == pytest.approx(math.atan2(est.centre_camera[0], est.centre_camera[2]))
    assert np.all(np.linalg.eigvalsh(est.covariance) > 0.0)


def test_cube_only_gives_centre_without_heading(hardware, camera, params):
    K, D = camera
    faces = [f for f in visible_faces((1.0, 0.0, 0.3), 0.5, 0.0, hardware, K, D, 0.05, 2) if f.face.part == "cube"]
    for est in (devices.estimate_paper(2, faces, 0.0, hardware, params),
                devices.estimate_rigid(2, faces, 0.0, hardware, K, D, params)):
        assert not est.heading_valid
        assert math.hypot(est.relative[0] - 1.0, est.relative[1]) < 0.01
        assert est.covariance[2, 2] == pytest.approx(params.covariance.max_sigma_rad ** 2)


def test_axis_offset_is_removed_with_the_heading(hardware, camera, params):
    """With the device axis off the body origin, the body position = axis - R(heading) axis_xy."""
    hw = dataclasses.replace(hardware, axis_xy_m=(0.03, 0.01))
    K, D = camera
    relative = (1.1, -0.2, 2.0)
    faces = visible_faces(relative, 0.0, 0.0, hw, K, D, 0.0, 0)
    est = devices.estimate_paper(2, faces, 0.0, hw, params)
    assert math.hypot(est.relative[0] - relative[0], est.relative[1] - relative[1]) < 0.005


def test_heading_face_prefers_largest_unambiguous(hardware, camera, params):
    K, D = camera
    faces = visible_faces((0.8, 0.0, 0.5), 0.0, 0.0, hardware, K, D, 0.0, 0)
    hexagon = [f for f in faces if f.face.part == "hexagon"]
    best = devices.heading_face(faces, ambiguous_heading=True)
    assert best.pose.area_px == max(f.pose.area_px for f in hexagon)
    hexagon_sorted = sorted(hexagon, key=lambda f: -f.pose.area_px)
    hexagon_sorted[0].pose.ambiguous = True
    assert devices.heading_face(faces, ambiguous_heading=False) is hexagon_sorted[1]


@pytest.mark.parametrize("dist,turn", [(2.0, 0.35), (2.8, 0.35), (2.8, 0.5)])
def test_rigid_fit_leaves_a_flipped_start(dist, turn, hardware, camera, params):
    """One far hexagon face turned by ``turn`` from the camera; every start the old fit had (6-DOF pose,
    the face's IPPE branch) is the mirrored pose (heading -turn), a local minimum of the planar fit. With
    no heading seeds the fit stays there (the flip); with ``rigid_yaw_seeds`` the true heading is found and
    any other minimum fits clearly worse (no widening)."""
    K, D = camera
    rel = (dist, 0.05, turn)
    faces = [f for f in visible_faces(rel, 0.0, 0.0, hardware, K, D, 0.0, 1) if f.face.part == "hexagon"]
    face = max(faces, key=lambda f: f.pose.area_px)
    T_cam_mirror = inv_T(T_base_camera(0.0, hardware)) @ T_from_pose2d((dist, 0.05, -turn))
    T_face = T_cam_mirror @ face.face.T_part_face
    flipped = dataclasses.replace(face, pose=dataclasses.replace(face.pose, R=T_face[:3, :3], t=T_face[:3, 3],
                                                                 R_second=None, t_second=None))
    old = devices.fit_rigid_planar([flipped], T_cam_mirror, 0.0, hardware, K, D, 5, 1e-3, 0, params.ambiguity_ratio)
    assert abs(angle_diff(old.pose[2], turn)) > 0.3              # the fixture is a flip for the old starts
    new = devices.fit_rigid_planar([flipped], T_cam_mirror, 0.0, hardware, K, D, 5, 1e-3, params.rigid_yaw_seeds,
                                   params.ambiguity_ratio)
    assert math.degrees(abs(angle_diff(new.pose[2], turn))) < 0.5
    assert math.hypot(new.pose[0] - dist, new.pose[1] - 0.05) < 1e-3
    assert new.second_heading is not None and new.rms_px < params.ambiguity_ratio * new.second_rms_px
    est = devices.estimate_rigid(2, [flipped], 0.0, hardware, K, D, params)
    assert math.degrees(abs(angle_diff(est.relative[2], turn))) < 0.5


def test_rigid_ambiguous_minimum_widens_the_covariance(hardware, camera, params):
    """A far, nearly head-on face with noisy corners: the mirrored minimum fits about as well, so the
    covariance holds the step to it (heading variance at least the squared heading gap)."""
    K, D = camera
    widened = 0
    for seed in range(8):
        faces = [f for f in visible_faces((2.8, 0.0, 0.1), 0.0, 0.0, hardware, K, D, 0.4, seed)
                 if f.face.part == "hexagon"]
        faces = [max(faces, key=lambda f: f.pose.area_px)]
        T0, _ = devices.rigid_part_pose(faces, K, D)
        fit = devices.fit_rigid_planar(faces, T0, 0.0, hardware, K, D, 5, 1e-3, params.rigid_yaw_seeds,
                                       params.ambiguity_ratio)
        est = devices.estimate_rigid(2, faces, 0.0, hardware, K, D, params)
        if fit.second_heading is not None and fit.rms_px > params.ambiguity_ratio * fit.second_rms_px:
            widened += 1
            gap = angle_diff(fit.second_heading, fit.pose[2])
            assert est.covariance[2, 2] >= gap * gap
    assert widened >= 4
