"""Per-marker geometry (SPEC Sec. 3, Eqs. 3-13, 18) on projected corners with known truth."""
import math

import cv2
import numpy as np
import pytest

from agv_common.angles import angle_diff
from agv_common.device import device_faces, marker_corners_local
from agv_common.transforms import make_T, rot_z, upright_face_rotation

from agv_aruco import markers
from aruco_testutil import project

# A level camera: optical frame axes in a "world" frame with z up (z_opt = +x, x_opt = -y, y_opt = -z).
R_WORLD_CAM = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def upright_marker_in_camera(distance_m, bearing_rad, pitch_rad, height_m=0.0):
    """An upright face in front of a level camera: its pose (R, t) in the optical frame.

    ``pitch_rad`` turns the face about the vertical; 0 = face parallel to the image plane."""
    p_world = np.array([distance_m * math.cos(bearing_rad), distance_m * math.sin(bearing_rad), height_m])
    normal_yaw = math.pi + pitch_rad
    R_world_face = upright_face_rotation(normal_yaw)
    return R_WORLD_CAM.T @ R_world_face, R_WORLD_CAM.T @ p_world


def test_shoelace_area_square_and_quad():
    assert markers.shoelace_area([[0, 0], [10, 0], [10, 10], [0, 10]]) == pytest.approx(100.0)
    assert markers.shoelace_area([[0, 0], [0, 10], [10, 10], [10, 0]]) == pytest.approx(100.0)   # either winding
    assert markers.shoelace_area([[0, 0], [4, 0], [4, 3], [1, 3]]) == pytest.approx(10.5)         # trapezoid


def test_shoelace_areas_is_the_batched_shoelace_area():
    quads = np.array([[[0, 0], [10, 0], [10, 10], [0, 10]], [[0, 0], [0, 10], [10, 10], [10, 0]],
                      [[0, 0], [4, 0], [4, 3], [1, 3]], [[5, 5], [5, 5], [5, 5], [5, 5]]], dtype=float)
    rng = np.random.default_rng(4)
    quads = np.concatenate([quads, rng.uniform(0.0, 640.0, (20, 4, 2))])
    assert np.allclose(markers.shoelace_areas(quads), [markers.shoelace_area(q) for q in quads], rtol=1e-12, atol=1e-9)
    assert markers.shoelace_areas(quads[:3]).tolist() == pytest.approx([100.0, 100.0, 10.5])


def test_rodrigues_matches_opencv():
    for rvec in ([0.3, -0.2, 1.1], [1e-14, 0.0, 0.0], [-2.0, 0.5, 0.1]):
        R_cv, _ = cv2.Rodrigues(np.array(rvec))
        assert np.allclose(markers.rodrigues(rvec), R_cv, atol=1e-12)


def test_marker_pose_recovers_known_pose(camera):
    K, D = camera
    R, t = upright_marker_in_camera(0.8, 0.1, math.radians(35.0), height_m=-0.05)
    corners = project(make_T(R, t), marker_corners_local(0.05), K, D, noise_px=0.05, seed=3)
    pose = markers.marker_pose(11, corners, 0.05, K, D, 0.6)
    assert np.linalg.norm(pose.t - t) < 0.005
    assert math.degrees(abs(angle_diff(markers.face_pitch(pose.R), math.radians(35.0)))) < 2.0
    assert pose.area_px == pytest.approx(markers.shoelace_area(corners))
    assert not pose.ambiguous and pose.reprojection_error_px < 0.2


def test_sqpnp_backs_up_inexact_ippe_only_above_the_threshold(camera):
    """A close, very oblique face (78 deg): OpenCV 4.10's IPPE_SQUARE misses the noise-free corners by
    ~3 px, SQPnP fits them exactly. Above the threshold SQPnP's pose is taken; a threshold above
    IPPE's error keeps IPPE's (SQPnP is not run)."""
    K, D = camera
    R, t = upright_marker_in_camera(0.4, -0.28, 1.37)
    corners = project(make_T(R, t), marker_corners_local(0.05), K, D)
    ippe = markers.solve_pnp_all(marker_corners_local(0.05), corners.reshape(4, 1, 2), K, D, cv2.SOLVEPNP_IPPE_SQUARE)
    ippe_rms = min(s[2] for s in ippe)
    assert ippe_rms > 1.0
    exact = markers.marker_pose(11, corners, 0.05, K, D, 0.6, sqpnp_above_rms_px=0.3)
    assert exact.reprojection_error_px < 1e-4 and np.linalg.norm(exact.t - t) < 1e-6
    assert markers.marker_pose(11, corners, 0.05, K, D, 0.6).reprojection_error_px < 1e-4   # default: always
    kept = markers.marker_pose(11, corners, 0.05, K, D, 0.6, sqpnp_above_rms_px=ippe_rms + 0.1)
    assert kept.reprojection_error_px == pytest.approx(ippe_rms)


def test_ambiguous_far_marker_flagged_and_resolved_by_upright_prior(camera):
    """A small fronto-parallel marker: both IPPE solutions fit the noisy corners about equally well
    (ambiguous); the upright prior picks the one whose normal is horizontal."""
    K, D = camera
    R, t = upright_marker_in_camera(2.5, 0.0, math.radians(8.0))
    flagged = 0
    for seed in range(10):
        corners = project(make_T(R, t), marker_corners_local(0.05), K, D, noise_px=0.15, seed=seed)
        pose = markers.marker_pose(11, corners, 0.05, K, D, 0.6, up_camera=np.array([0.0, -1.0, 0.0]))
        if pose.ambiguous:
            flagged += 1
            assert abs(pose.R[1, 2]) <= abs(pose.R_second[1, 2])      # chosen normal is the more horizontal
    assert flagged >= 5


def test_device_centre_exact_equals_paper_form_for_upright_faces():
    """Eqs. 8-11: rotate by the pitch, add d along the rotated axis == t - d R[:, 2]."""
    for distance, bearing, pitch in ((0.7, 0.2, 0.4), (1.5, -0.3, -1.1), (2.0, 0.0, 0.0), (1.0, 0.4, 1.4)):
        R, t = upright_marker_in_camera(distance, bearing, pitch)
        exact = markers.device_centre(R, t, 0.04808)
        paper = markers.device_centre_paper(t, markers.face_pitch(R), 0.04808)
        assert np.allclose(exact, paper, atol=1e-12)
        # and the centre lies d behind the face along its inward normal
        assert np.linalg.norm(exact - t) == pytest.approx(0.04808)
        assert markers.face_pitch(R) == pytest.approx(pitch)


def test_device_centre_paper_form_differs_when_face_tilts():
    R, t = upright_marker_in_camera(1.0, 0.0, 0.5)
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(0.3), -math.sin(0.3)], [0.0, math.sin(0.3), math.cos(0.3)]])
    R_tilted = tilt @ R
    gap = np.linalg.norm(markers.device_centre(R_tilted, t, 0.04808)
                         - markers.device_centre_paper(t, markers.face_pitch(R_tilted), 0.04808))
    assert gap > 1e-3


@pytest.mark.parametrize("index", range(1, 11))
def test_region_table_equals_closed_form_for_every_face(index, hardware):
    """Eq. 18: pitch + theta_o(face) + theta_p == wrap(psi_n - alpha_k) + theta_p, for the six
    hexagon faces and the four cube faces, over the visible range of pitches."""
    face = device_faces(1, hardware)[index - 1]
    for device_heading in np.linspace(-math.pi, math.pi, 25):
        # a device at heading `device_heading` (in the camera's horizontal frame) seen straight ahead
        normal_yaw = device_heading + face.normal_yaw          # the face normal in that frame
        pitch = angle_diff(normal_yaw, math.pi)                 # 0 when the face looks at the camera
        if abs(pitch) >= math.radians(85.0):
            continue                                            # face not visible
        R = R_WORLD_CAM.T @ upright_face_rotation(normal_yaw)
        for theta_p in (0.0, 0.7, -1.2):
            paper = markers.heading_paper(markers.face_pitch(R), index, theta_p)
            closed = markers.heading_closed_form(R, face.normal_yaw, theta_p)
            assert abs(angle_diff(paper, closed)) < 1e-9
            assert abs(angle_diff(closed, device_heading + theta_p)) < 1e-9


@pytest.mark.parametrize("index", (1, 3, 6))
def test_heading_in_base_is_the_closed_form_on_the_designed_camera_and_turns_with_the_chain(index, hardware):
    """Eq. 18 on the exact chain: for the designed camera (T_base_camera = the platform turned by
    theta_p, level) the face normal in base_link gives the closed form's heading; a camera turned by
    a further delta about the vertical (a calibrated mount yaw or servo zero) turns it by delta."""
    face = device_faces(1, hardware)[index - 1]
    for device_heading in np.linspace(-2.5, 2.5, 11):
        normal_yaw = device_heading + face.normal_yaw
        if abs(angle_diff(normal_yaw, math.pi)) >= math.radians(85.0):
            continue
        R = R_WORLD_CAM.T @ upright_face_rotation(normal_yaw)
        for theta_p in (0.0, 0.7, -1.2):
            R_base_cam = rot_z(theta_p) @ R_WORLD_CAM
            closed = markers.heading_closed_form(R, face.normal_yaw, theta_p)
            assert abs(angle_diff(markers.heading_in_base(R, face.normal_yaw, R_base_cam), closed)) < 1e-9
            turned = (make_T(rot_z(0.03), np.zeros(3)) @ make_T(R_base_cam, np.zeros(3)))[:3, :3]
            assert abs(angle_diff(markers.heading_in_base(R, face.normal_yaw, turned), closed + 0.03)) < 1e-9


def test_region_offsets_of_the_paper():
    assert markers.region_offset(1, 0.3) == 0.0
    assert markers.region_offset(2, 0.0) == pytest.approx(math.radians(-60.0))
    assert markers.region_offset(6, 0.0) == pytest.approx(math.radians(60.0))
    assert markers.region_offset(4, 0.2) == pytest.approx(-math.pi)
    assert markers.region_offset(4, -0.2) == pytest.approx(math.pi)
    with pytest.raises(ValueError):
        markers.region_offset(11, 0.0)


def test_face_pitch_sign(hardware):
    """Positive pitch: the face normal turns towards the image's right (+x of the camera)."""
    R, _ = upright_marker_in_camera(1.0, 0.0, 0.3)
    assert R[0, 2] > 0.0 and markers.face_pitch(R) == pytest.approx(0.3)
    assert rot_z(0.0).shape == (3, 3)
