"""Test fixtures made in code: a tiny renderer of agv_common textures through a pinhole camera.

Only for agv_aruco's own tests (the simulator's renderer is agv_sim.render). Each textured
square is warped with the homography of its projected corners, far faces first; faces turned
away from the camera are skipped.
"""
import cv2
import numpy as np

from agv_common import textures
from agv_common.device import T_base_camera, T_base_face, T_map_landmark, camera_matrix, device_faces
from agv_common.transforms import T_from_pose2d, inv_T


def project(T_cam_obj, pts_obj, K, D):
    """Pixel coordinates (N, 2) of points (N, 3) given in a frame posed at T_cam_obj."""
    T = np.asarray(T_cam_obj)
    rvec, _ = cv2.Rodrigues(T[:3, :3])
    out, _ = cv2.projectPoints(np.asarray(pts_obj, dtype=float), rvec, T[:3, 3], K, D)
    return out.reshape(-1, 2)


def _warp(image, texture, corners_px):
    h, w = texture.shape
    src = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=np.float32) - 0.5   # pixel edges
    H = cv2.getPerspectiveTransform(src, corners_px.astype(np.float32))
    size = (image.shape[1], image.shape[0])
    warped = cv2.warpPerspective(texture, H, size, flags=cv2.INTER_AREA)
    mask = cv2.warpPerspective(np.full_like(texture, 255), H, size, flags=cv2.INTER_NEAREST)
    image[mask > 0] = warped[mask > 0]


class Scene:
    """Textured squares (marker faces and diamonds) placed in the observer's camera frame."""

    def __init__(self, hardware, scenario):
        self.hardware = hardware
        self.scenario = scenario
        self.K, self.D = camera_matrix(hardware.camera)
        self.dict = textures.dictionary(scenario.landmarks.dictionary)
        self.items = []   # (T_cam_square, texture, side_m)

    def add_device(self, robot_id, T_cam_base, theta_p_other=0.0):
        for face in device_faces(robot_id, self.hardware):
            tex, scale = textures.marker_texture(self.dict, face.marker_id)
            T = T_cam_base @ T_base_face(face, theta_p_other, self.hardware)
            self.items.append((T, tex, face.marker_size_m * scale))

    def add_landmark(self, landmark, T_cam_map):
        lms = self.scenario.landmarks
        tex, side = textures.diamond_texture(self.dict, landmark.marker_ids, lms.square_length_m, lms.marker_length_m)
        self.items.append((T_cam_map @ T_map_landmark(landmark), tex, side))

    def render(self, noise_px=0.0, seed=0, background=128):
        cam = self.hardware.camera
        image = np.full((cam.height_px, cam.width_px), background, dtype=np.uint8)
        for T, tex, side in sorted(self.items, key=lambda it: -it[0][2, 3]):
            if T[2, 3] <= 0.05 or T[:3, 2] @ T[:3, 3] >= 0.0:   # behind the camera or facing away
                continue
            _warp(image, tex, project(T, textures.texture_corners_local(side), self.K, self.D))
        if noise_px > 0.0:
            noisy = image.astype(float) + np.random.default_rng(seed).normal(0.0, noise_px, image.shape)
            image = np.clip(noisy, 0, 255).astype(np.uint8)
        return image


def camera_in_map(observer_pose, theta_p, hardware):
    """T_map_camera of an observer at planar pose (x, y, theta) with platform angle theta_p."""
    return T_from_pose2d(observer_pose) @ T_base_camera(theta_p, hardware)


def T_cam_other_base(observer_pose, theta_p, other_pose, hardware):
    """Another robot's base_link in the observer's camera frame (both poses in map)."""
    return inv_T(camera_in_map(observer_pose, theta_p, hardware)) @ T_from_pose2d(other_pose)
