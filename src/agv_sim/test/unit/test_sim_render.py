"""The renderer draws what a camera at a known pose sees: poses recovered from its frames by
cv2.aruco + solvePnP match the truth, and hidden, outside or turned-away markers are absent."""
import dataclasses
import math
import time

import cv2
import numpy as np
import pytest

from agv_common import device
from agv_common.transforms import inv_T, make_T, upright_face_rotation

from agv_sim.params import RenderParams
from agv_sim.render import CameraRenderer, camera_pose_in_map
from sim_vision_helpers import (area_sampled_marker, aruco_detector, detected_ids, diamond_pose, marker_pose,
                                marker_poses, refine_quad, rotation_error_deg)


@pytest.fixture(scope="module")
def renderer(hw, scenario):
    return CameraRenderer(hw, scenario)


def K_D(hw):
    return device.camera_matrix(hw.camera)


def camera_at(x, y, z, yaw):
    """An optical frame at (x, y, z) in map looking horizontally along heading ``yaw``."""
    R_map_base = np.array([[math.cos(yaw), -math.sin(yaw), 0.0], [math.sin(yaw), math.cos(yaw), 0.0], [0, 0, 1.0]])
    return make_T(R_map_base @ device.R_PLATFORM_OPTICAL, (x, y, z))


def heading_error_deg(R, R_true):
    """Error of the face normal's heading about the camera's vertical axis (psi_n of SPEC Sec. 5),
    the orientation the planar system uses (Eqs. 7, 18, 45)."""
    psi = lambda M: math.atan2(-M[0, 2], M[2, 2])
    return abs(math.degrees(math.remainder(psi(R) - psi(R_true), 2.0 * math.pi)))


def wall_marker(position, normal_yaw):
    return make_T(upright_face_rotation(normal_yaw), position)


# ----------------------------------------------------------------------------- geometry of the image

def test_refine_quad_is_exact_on_an_exactly_area_sampled_marker():
    """The tests' instrument: corners from the edge fit on an exact image (each pixel the area
    average of a face-on marker) are right to 0.005 px at any sub-pixel phase and module size
    (3.5 px: an 8 cm diamond marker at 2 m; 4.4 px: a 5 cm marker at 1 m). A profile reaching 0.8
    module into the border (as it did) reads the data bits' transition: 0.1-0.6 px off."""
    worst, worst_deep = 0.0, 0.0
    for module_px in (3.5, 4.43, 6.0):
        for phase in ((0.0, 0.5), (0.27, 0.81), (0.5, 0.13), (0.74, 0.36)):
            for marker_id in (42, 7):
                image, truth = area_sampled_marker(marker_id, (300.0 + phase[0], 200.0 + phase[1]), module_px,
                                                   (480, 640))
                image = np.round(image).astype(np.uint8)
                corners, ids, _ = aruco_detector().detectMarkers(image)
                assert ids.ravel().tolist() == [marker_id]
                worst = max(worst, np.abs(refine_quad(image, corners[0]) - truth).max())
                deep = refine_quad(image, corners[0], inside_modules=0.8, min_inside_px=2.0)
                worst_deep = max(worst_deep, np.abs(deep - truth).max())
    assert worst < 0.005                                     # px
    assert worst_deep > 0.4


def _dark_edges_px(image, corners, white, black):
    """Positions (left, right, top, bottom) of a face-on, axis-aligned marker's outer black edges
    from exact pixel sums (dark length = sum of the normalised darkness of 5 pixels across the
    edge), averaged over the edge's middle rows/columns. Independent of refine_quad."""
    dark = (white - image.astype(np.float64)) / (white - black)
    (left, top), (right, _), (_, bottom) = corners[0], corners[1], corners[2]
    rows = np.arange(int(top + 8), int(bottom - 8))
    cols = np.arange(int(left + 8), int(right - 8))
    a, b = int(round(left)), int(round(right))
    c, d = int(round(top)), int(round(bottom))
    return np.array([a + 2.5 - dark[rows, a - 2:a + 3].sum(axis=1).mean(),
                     b - 2.5 + dark[rows, b - 2:b + 3].sum(axis=1).mean(),
                     c + 2.5 - dark[c - 2:c + 3, cols].sum(axis=0).mean(),
                     d - 2.5 + dark[d - 2:d + 3, cols].sum(axis=0).mean()])


def test_face_on_marker_edges_lie_where_their_pixel_area_puts_them(hw):
    """Renderer against an independent truth: the outer edges of a face-on 5 cm marker, measured
    by exact pixel sums, lie where cv2.projectPoints puts its corners, to 0.015 px at every sub-pixel
    phase from 0.5 to 1.2 m (texture resampled to one texel per fine pixel: its bilinear tent is
    then a partition of unity; a fixed mip level gave up to 0.054 px)."""
    p = RenderParams()
    T_mc = camera_at(0.0, 0.0, 0.3, 0.0)
    K, D = K_D(hw)
    worst = 0.0
    for distance_m in (0.5, 0.7, 1.0, 1.2):
        for lateral in np.linspace(0.0, 0.0016, 4) * distance_m:        # 0 .. 1 px of sub-pixel phase
            T_map_marker = wall_marker((distance_m, lateral, 0.3 + 0.02 * distance_m + lateral / 3.0), math.pi)
            T_cm = inv_T(T_mc) @ T_map_marker
            truth, _ = cv2.projectPoints(device.marker_corners_local(0.05), cv2.Rodrigues(T_cm[:3, :3])[0],
                                         T_cm[:3, 3], K, D)
            truth = truth.reshape(4, 2)
            image = CameraRenderer(hw, None, wall_markers=[(42, T_map_marker, 0.05)]).render(T_mc, [])
            measured = _dark_edges_px(image, truth, p.white_level, p.black_level)
            expected = np.array([truth[0, 0], truth[1, 0], truth[0, 1], truth[2, 1]])
            worst = max(worst, np.abs(measured - expected).max())
    assert worst < 0.015                                      # px


@pytest.mark.parametrize("distance_m, tolerance_px", [(0.25, 0.05), (0.5, 0.02), (1.0, 0.02)])
@pytest.mark.parametrize("yaw", [0.0, 0.2, 0.5])
def test_marker_corners_land_where_projectPoints_puts_them(hw, distance_m, tolerance_px, yaw):
    """Within 0.02 px (measured <= 0.01) where the texture is drawn minified (from 0.37 m on for a
    5 cm marker); at 0.25 m it is magnified 1.5x, and corners are within 0.04 px."""
    T_mc = camera_at(0.0, 0.0, 0.3, 0.0)
    T_map_marker = wall_marker((distance_m, 0.02, 0.31), math.pi + yaw)
    image = CameraRenderer(hw, None, wall_markers=[(7, T_map_marker, 0.05)]).render(T_mc, [])
    corners, ids, _ = aruco_detector().detectMarkers(image)
    assert ids is not None and ids.ravel().tolist() == [7]
    T_cm = inv_T(T_mc) @ T_map_marker
    K, D = K_D(hw)
    expected, _ = cv2.projectPoints(device.marker_corners_local(0.05), cv2.Rodrigues(T_cm[:3, :3])[0], T_cm[:3, 3],
                                    K, D)
    error = refine_quad(image, corners[0]) - expected.reshape(4, 2)
    assert np.abs(error).max() < tolerance_px                 # px, each corner


def test_render_equals_a_four_times_finer_render_averaged(hw, scenario):
    """Pixel-centre conventions: the frame matches an area-averaged 4x finer render of the scene."""
    cam = hw.camera
    fine_cam = dataclasses.replace(cam, width_px=4 * cam.width_px, height_px=4 * cam.height_px, fx_px=4 * cam.fx_px,
                                   fy_px=4 * cam.fy_px, cx_px=4 * cam.cx_px + 1.5, cy_px=4 * cam.cy_px + 1.5)
    lm = scenario.landmarks.items[2]
    T_mc = camera_pose_in_map((lm.x + 0.05, lm.y - 1.5, math.pi / 2 + 0.1), 0.0, hw)
    robots = [(2, (lm.x + 0.1, lm.y - 0.8, 0.7), 0.3)]
    coarse = CameraRenderer(hw, scenario).render(T_mc, robots).astype(np.float64)
    fine = CameraRenderer(dataclasses.replace(hw, camera=fine_cam), scenario).render(T_mc, robots)
    fine = cv2.resize(fine, (cam.width_px, cam.height_px), interpolation=cv2.INTER_AREA).astype(np.float64)
    shift, _ = cv2.phaseCorrelate(coarse, fine, cv2.createHanningWindow((cam.width_px, cam.height_px), cv2.CV_64F))
    assert abs(shift[0]) < 0.03 and abs(shift[1]) < 0.03      # px
    assert np.abs(coarse - fine).mean() < 0.5                # gray levels


# ----------------------------------------------------------------------------- recovered poses

def signed_heading_error_deg(R, R_true):
    psi = lambda M: math.atan2(-M[0, 2], M[2, 2])
    return math.degrees(math.remainder(psi(R) - psi(R_true), 2.0 * math.pi))


@pytest.mark.parametrize("lateral_m", [0.013, -0.2])
def test_5cm_marker_at_1m_facing_the_camera(hw, lateral_m):
    """Noise-free: position within 5 mm, heading within 1 deg (measured 0.1 deg; asserted 0.3)
    exactly face-on (lateral 0.013 m) and 11 deg off-axis (-0.2 m)."""
    T_mc = camera_at(0.0, 0.0, 0.3, 0.0)
    T_map_marker = wall_marker((1.0, lateral_m, 0.32), math.pi)
    image = CameraRenderer(hw, None, wall_markers=[(42, T_map_marker, 0.05)]).render(T_mc, [])
    R, t = marker_pose(image, 42, 0.05, *K_D(hw))
    T_true = inv_T(T_mc) @ T_map_marker
    assert np.linalg.norm(t - T_true[:3, 3]) <= 0.005
    assert heading_error_deg(R, T_true[:3, :3]) <= 0.3
    assert rotation_error_deg(R, T_true[:3, :3]) <= 1.0


@pytest.mark.parametrize("lateral_m", [0.013, -0.2])
def test_5cm_marker_at_1m_with_sensor_noise(hw, lateral_m):
    """20 noisy frames (default noise, each frame on its own): position within 5 mm in every one.
    Heading: 11 deg off-axis within 1 deg in every frame (200 seeds: max 0.5 deg). Exactly
    face-on the heading is noise-bound: 1 deg moves the edge heights by only 0.03 px, and the edge
    fit has 0.011 px of noise per corner (200 seeds: |error| median 0.8 deg, 90 % 1.8 deg, max
    3.8 deg); it must be unbiased (mean within 0.75 deg; the old renderer/helper were 1.5 deg
    off noise-free) with an rms within 1.5 deg (measured 1.0-1.1)."""
    T_mc = camera_at(0.0, 0.0, 0.3, 0.0)
    T_map_marker = wall_marker((1.0, lateral_m, 0.32), math.pi)
    T_true = inv_T(T_mc) @ T_map_marker
    r = CameraRenderer(hw, None, wall_markers=[(42, T_map_marker, 0.05)])
    headings = []
    for seed in range(20):
        R, t = marker_pose(r.render(T_mc, [], rng=np.random.default_rng(seed)), 42, 0.05, *K_D(hw))
        assert np.linalg.norm(t - T_true[:3, 3]) <= 0.005
        assert rotation_error_deg(R, T_true[:3, :3]) <= 6.0
        headings.append(signed_heading_error_deg(R, T_true[:3, :3]))
    headings = np.array(headings)
    if abs(lateral_m) > 0.1:
        assert np.abs(headings).max() <= 1.0
    else:
        assert abs(headings.mean()) <= 0.75
        assert np.sqrt(np.mean(headings ** 2)) <= 1.5


@pytest.mark.parametrize("noisy", [False, True])
@pytest.mark.parametrize("yaw", [0.0, 0.3, -0.3])
def test_diamond_at_2m(hw, scenario, renderer, noisy, yaw):
    lm = scenario.landmarks.items[2]
    T_mc = camera_pose_in_map((lm.x + 0.1, lm.y - 2.0, math.pi / 2 + yaw), 0.0, hw)
    image = renderer.render(T_mc, [], rng=np.random.default_rng(9) if noisy else None)
    R, t = diamond_pose(image, lm, scenario.landmarks, *K_D(hw))
    T_true = inv_T(T_mc) @ device.T_map_landmark(lm)
    assert 1.9 < np.linalg.norm(T_true[:3, 3]) < 2.1
    assert np.linalg.norm(t - T_true[:3, 3]) <= 0.002      # measured <= 0.44 mm (1.2 before the fixes)
    assert heading_error_deg(R, T_true[:3, :3]) <= 0.3      # measured <= 0.07 deg (0.6 before)
    assert rotation_error_deg(R, T_true[:3, :3]) <= 2.0


def test_device_face_gives_device_centre(hw, renderer):
    """Hexagon face 1 of robot 2 at 1 m: the centre c = t - d_z R[:, 2] (SPEC Eq. 11) is right.

    A near face-on 5 cm face has two IPPE solutions about 7 deg apart; with sensor noise the
    wrong one sometimes has the lower reprojection error (the vision node's ``ambiguous`` flag),
    so the test checks that one of the two is right in every noisy frame."""
    T_mc = camera_pose_in_map((1.0, 1.0, 0.0), 0.0, hw)
    other = (T_mc[0, 3] + 1.0, 1.0 + 0.01, 0.05)
    true_centre = (inv_T(T_mc) @ np.array([other[0], other[1], hw.hexagon.center_z_m, 1.0]))[:3]
    for seed in range(6):
        image = renderer.render(T_mc, [(2, other, 0.4)], rng=np.random.default_rng(seed))
        poses = marker_poses(image, 11, hw.hexagon.marker_size_m, *K_D(hw))
        errors = [np.linalg.norm(t - hw.hexagon.apothem_m * R[:, 2] - true_centre) for R, t in poses]
        assert min(errors) < 0.003


# ----------------------------------------------------------------------------- what must be absent

def test_robot_outside_the_field_of_view_is_absent(hw, renderer):
    T_mc = camera_pose_in_map((1.0, 1.0, 0.0), 0.0, hw)
    ahead = [(2, (2.0, 1.0, 0.0), 0.0)]
    assert {11, 17} <= detected_ids(renderer.render(T_mc, ahead))
    for pose in ((1.0, 2.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, math.pi)):   # left, behind, right
        drawn = []
        assert detected_ids(renderer.render(T_mc, [(2, pose, 0.0)], drawn=drawn)) == set()
        assert drawn == []


def test_faces_turned_away_are_absent(hw, renderer):
    T_mc = camera_pose_in_map((1.0, 1.0, 0.0), 0.0, hw)
    for yaw in np.linspace(-math.pi, math.pi, 9):
        ids = detected_ids(renderer.render(T_mc, [(2, (1.9, 1.0, yaw), 0.0)]))
        for face in device.device_faces(2, hw):
            if face.marker_id in ids:
                normal_map = yaw + face.normal_yaw
                assert math.cos(normal_map - math.pi) > 0.0      # its normal points back to the camera
    back = wall_marker((1.0, 0.0, 0.3), 0.0)                         # normal +x, camera at x = 0 looks +x
    r = CameraRenderer(hw, None, wall_markers=[(42, back, 0.05)])
    assert detected_ids(r.render(camera_at(0.0, 0.0, 0.3, 0.0), [])) == set()


def test_landmark_seen_from_behind_the_wall_is_absent(hw, scenario, renderer):
    lm = scenario.landmarks.items[2]
    front = camera_at(lm.x, lm.y - 1.5, lm.z, math.pi / 2)
    behind = camera_at(lm.x, lm.y + 1.5, lm.z, -math.pi / 2)
    assert set(lm.marker_ids) <= detected_ids(renderer.render(front, []))
    assert detected_ids(renderer.render(behind, [])) == set()


def test_device_behind_another_device_is_absent(hw, renderer):
    """A camera at device height: robot 3 behind robot 2 on the line of sight is hidden."""
    T_mc = camera_at(0.0, 1.0, hw.hexagon.center_z_m, 0.0)
    far = (3, (1.6, 1.0, 0.0), 0.0)
    alone = detected_ids(renderer.render(T_mc, [far]))
    assert 21 in alone                                                # robot 3's face 1, unoccluded
    both = detected_ids(renderer.render(T_mc, [far, (2, (1.0, 1.0, 0.0), 0.0)]))
    assert 11 in both and not any(21 <= i <= 26 for i in both)       # robot 2 hides robot 3's hexagon


def test_landmark_behind_a_robot_is_absent(hw, scenario, renderer):
    lm = scenario.landmarks.items[2]
    T_mc = camera_at(lm.x, lm.y - 2.0, hw.hexagon.center_z_m, math.pi / 2)
    assert set(lm.marker_ids) <= detected_ids(renderer.render(T_mc, []))
    blocked = detected_ids(renderer.render(T_mc, [(2, (lm.x, lm.y - 1.6, 0.0), 0.0)]))
    assert not set(lm.marker_ids) <= blocked


# ----------------------------------------------------------------------------- noise and speed

def test_noise_is_seeded_and_optional(hw, scenario):
    T_mc = camera_pose_in_map((1.0, 1.0, 1.2), 0.0, hw)
    a = CameraRenderer(hw, scenario).render(T_mc, [], rng=np.random.default_rng(1))
    b = CameraRenderer(hw, scenario).render(T_mc, [], rng=np.random.default_rng(1))
    exact = CameraRenderer(hw, scenario).render(T_mc, [])
    assert np.array_equal(a, b)
    p = RenderParams()
    flat = exact == p.background_gray
    assert 1.0 < np.std(a[flat].astype(float)) < 3.0 * p.noise_std_gray + 1.0
    assert np.std(exact[flat].astype(float)) == 0.0


def test_render_time_of_a_busy_frame(hw, scenario, renderer):
    lm = scenario.landmarks.items[1]
    T_mc = camera_pose_in_map((lm.x + 0.35, lm.y - 1.8, math.pi / 2), 0.0, hw)
    robots = [(2, (lm.x + 0.1, lm.y - 0.9, 0.3), 0.2), (3, (lm.x + 0.6, lm.y - 1.0, -2.0), 1.0)]
    rng = np.random.default_rng(0)
    image = renderer.render(T_mc, robots, rng=rng)
    assert len(detected_ids(image)) >= 10          # two diamonds' markers and device faces
    times = []
    for _ in range(10):           # CPU time: on the shared machine, wall time also counts others' work
        start = time.process_time()
        renderer.render(T_mc, robots, rng=rng)
        times.append(time.process_time() - start)
    assert np.median(times) < 0.05                 # s; the bench measures the real figure


def test_lens_distortion_matches_a_remapped_pinhole_render(hw):
    """With k1, k2 != 0 a marker far off-axis has its corners where they are in a distortion-free
    render resampled through the lens model (cv2.undistortPointsIter per pixel), to about 0.1 px;
    one homography per face (no tiles) misses by more than 0.3 px. (Both are measured with the
    same straight-edge fit, whose bias on the curved edges cancels.)"""
    cam = dataclasses.replace(hw.camera, distortion=(-0.25, 0.08, 0.0, 0.0, 0.0))
    T_mc = camera_at(0.0, 0.0, 0.3, 0.0)
    T_map_marker = wall_marker((0.6, 0.25, 0.42), math.pi - 0.3)       # near the image's top-left corner
    wall = [(9, T_map_marker, 0.08)]
    big = dataclasses.replace(cam, distortion=(0.0,) * 5, width_px=2 * cam.width_px, height_px=2 * cam.height_px,
                              cx_px=cam.cx_px + cam.width_px / 2, cy_px=cam.cy_px + cam.height_px / 2)
    pinhole = CameraRenderer(dataclasses.replace(hw, camera=big), None, wall_markers=wall).render(T_mc, [])
    K, D = device.camera_matrix(cam)
    u, v = np.meshgrid(np.arange(cam.width_px, dtype=np.float64), np.arange(cam.height_px, dtype=np.float64))
    pixels = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-12)   # exact inverse of the lens model
    normal = cv2.undistortPointsIter(pixels, K, D, None, None, criteria).reshape(-1, 2)
    map_x = (normal[:, 0] * big.fx_px + big.cx_px).reshape(u.shape).astype(np.float32)
    map_y = (normal[:, 1] * big.fy_px + big.cy_px).reshape(u.shape).astype(np.float32)
    reference = cv2.remap(pinhole, map_x, map_y, cv2.INTER_LINEAR)
    corners, _, _ = aruco_detector().detectMarkers(reference)
    expected = refine_quad(reference, corners[0])
    errors = {}
    for tiles in (1, 4):
        image = CameraRenderer(dataclasses.replace(hw, camera=cam), None, RenderParams(distortion_tiles=tiles),
                               wall_markers=wall).render(T_mc, [])
        corners, ids, _ = aruco_detector().detectMarkers(image)
        assert ids is not None and ids.ravel().tolist() == [9]
        errors[tiles] = np.abs(refine_quad(image, corners[0]) - expected).max()
    assert expected[:, 0].max() < 200 and expected[:, 1].max() < 200        # far from the principal point
    assert errors[4] < 0.15 < 0.3 < errors[1]                               # px
